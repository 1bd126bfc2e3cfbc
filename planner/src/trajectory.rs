//! A planned trajectory: knot states, inputs held over each interval, and the time step.

use nalgebra::SVector;
use quadload_reference::Reference;

use crate::nlp::{Layout, ObcaNlp};

/// A trajectory of a vehicle with `NX` states and `NU` inputs (by default the quadrotor
/// with a load).
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Trajectory<const NX: usize = 8, const NU: usize = 2> {
    /// Uniform time step `h = T / N`.
    pub h: f64,
    /// `x_0 .. x_N`.
    pub states: Vec<SVector<f64, NX>>,
    /// `u_0 .. u_{N-1}`, `u_k` held over `[t_k, t_{k+1})`.
    pub inputs: Vec<SVector<f64, NU>>,
}

impl<const NX: usize, const NU: usize> Trajectory<NX, NU> {
    pub fn n(&self) -> usize {
        self.inputs.len()
    }

    pub fn final_time(&self) -> f64 {
        self.h * self.n() as f64
    }

    pub fn time(&self, k: usize) -> f64 {
        self.h * k as f64
    }

    /// The reference table of this trajectory (what the controllers track).
    pub fn reference(&self) -> Reference<NX, NU> {
        Reference::from_uniform_knots(self.h, &self.states, &self.inputs)
    }

    /// The primal part of the NLP variable vector.
    pub fn write_into(&self, layout: &Layout, z: &mut [f64]) {
        z[Layout::H] = self.h;
        for (k, x) in self.states.iter().enumerate() {
            z[layout.x(k, 0)..layout.x(k, 0) + NX].copy_from_slice(x.as_slice());
        }
        for (k, u) in self.inputs.iter().enumerate() {
            z[layout.u(k, 0)..layout.u(k, 0) + NU].copy_from_slice(u.as_slice());
        }
    }

    /// The trajectory held in an NLP variable vector.
    pub fn from_variables<V, const NR: usize>(nlp: &ObcaNlp<V, NX, NU, NR>, z: &[f64]) -> Self {
        let l = &nlp.layout;
        Self {
            h: z[Layout::H],
            states: (0..=l.n).map(|k| l.state(z, k)).collect(),
            inputs: (0..l.n).map(|k| l.input(z, k)).collect(),
        }
    }
}
