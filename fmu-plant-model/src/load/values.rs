//! The plant's Real variables over the link coordinates (`quadload_physics::link_coordinates`:
//! `y_L .. dphi_Q`, the distance `r` and its rate `dr`) and their exact directional
//! derivatives in both interfaces. Pure functions of a point (mode, states, inputs: the
//! thrusts `F1, F2` and the external forces `F_Ly .. F_Qz`, parameters).
//!
//! What must hold: every Real value and every directional derivative comes from one
//! function over dual numbers, [`real_generic`], so that a derivative is the exact
//! derivative of the value the host reads (tests compare them with central differences
//! through the C API).

use nalgebra::{Const, SVector, U1};
use num_dual::{Derivative, DualNum, DualSVec64};
use quadload_fmi_export::ModelError;
use quadload_physics::hybrid::Mode;
use quadload_physics::link_coordinates::{self as link, lidx, LinkState};
use quadload_physics::taut::{self, idx};
use quadload_physics::{Forces, Input, Params};

use crate::load_description::RealVariable;

/// Real variable `v` at the link state `w` in `mode` with thrusts `u` and external forces
/// `f`, over any number type; `None` for a parameter (a constant here).
pub fn real_generic<D: DualNum<Primitive = f64> + Copy>(
    p: &Params,
    v: RealVariable,
    mode: Mode,
    w: &[D; 10],
    u: &[D; 2],
    f: &[D; 4],
) -> Option<D> {
    pick(
        v,
        w,
        (u, f),
        &|i| link::derivative_generic(p, mode, w, u, f)[i],
        &|i| link::quadrotor_generic(w)[i],
        &|| tension(p, mode, w, u, f),
    )
}

fn tension<D: DualNum<Primitive = f64> + Copy>(
    p: &Params,
    mode: Mode,
    w: &[D; 10],
    u: &[D; 2],
    f: &[D; 4],
) -> D {
    match mode {
        Mode::Taut => {
            let x: [D; 8] = std::array::from_fn(|i| w[i]);
            taut::forced_tension_generic(p, &x, u, f)
        }
        Mode::Slack => D::from(0.0),
    }
}

/// Variable `v` from the states, the inputs and the three computed groups (the state
/// derivatives, the quadrotor's position and velocity, the tension), each asked only if `v`
/// needs it; `None` for a parameter.
fn pick<D: Copy>(
    v: RealVariable,
    w: &[D; 10],
    (u, f): (&[D; 2], &[D; 4]),
    derivative: &dyn Fn(usize) -> D,
    quadrotor: &dyn Fn(usize) -> D,
    tension: &dyn Fn() -> D,
) -> Option<D> {
    use RealVariable as V;
    Some(match v {
        V::Y_L => w[idx::Y_L],
        V::Z_L => w[idx::Z_L],
        V::PHI_L => w[idx::PHI_L],
        V::PHI_Q => w[idx::PHI_Q],
        V::DY_L => w[idx::DY_L],
        V::DZ_L => w[idx::DZ_L],
        V::DPHI_L => w[idx::DPHI_L],
        V::DPHI_Q => w[idx::DPHI_Q],
        V::R => w[lidx::R],
        V::DR => w[lidx::DR],
        V::Y_Q => quadrotor(0),
        V::Z_Q => quadrotor(1),
        V::DY_Q => quadrotor(2),
        V::DZ_Q => quadrotor(3),
        V::T => tension(),
        V::F1 => u[0],
        V::F2 => u[1],
        V::F_LY => f[0],
        V::F_LZ => f[1],
        V::F_QY => f[2],
        V::F_QZ => f[3],
        V::DER_Y_L_ => derivative(idx::Y_L),
        V::DER_Z_L_ => derivative(idx::Z_L),
        V::DER_PHI_L_ => derivative(idx::PHI_L),
        V::DER_PHI_Q_ => derivative(idx::PHI_Q),
        V::DER_DY_L_ => derivative(idx::DY_L),
        V::DER_DZ_L_ => derivative(idx::DZ_L),
        V::DER_DPHI_L_ => derivative(idx::DPHI_L),
        V::DER_DPHI_Q_ => derivative(idx::DPHI_Q),
        V::DER_R_ => derivative(lidx::R),
        V::DER_DR_ => derivative(lidx::DR),
        V::M_Q | V::M_L | V::L | V::J_Q | V::L_Q | V::G | V::RTOL => return None,
    })
}

/// The knowns: the 10 link states, the 2 thrusts and the 4 external forces.
const KNOWNS: usize = 16;

/// Every derivative of every Real variable by the 10 link states and the 6 inputs at one
/// point, from one forward pass of 16-direction dual numbers. A host takes a Jacobian one
/// seed column per `fmi2GetDirectionalDerivative` call at the same point; the first call
/// fills this and the others read it. It is keyed by the whole point (mode, states, inputs,
/// parameters), so it can never be stale, only recomputed.
#[derive(Clone, Debug, Default)]
pub struct JacobianCache {
    key: Option<(Mode, [f64; 10], [f64; 6], Params)>,
    derivative: [[f64; KNOWNS]; 10],
    quadrotor: [[f64; KNOWNS]; 4],
    tension: [f64; KNOWNS],
}

/// One row of the identity: the derivatives of a state or input by all knowns.
const fn unit_row(slot: usize) -> [f64; KNOWNS] {
    let mut row = [0.0; KNOWNS];
    row[slot] = 1.0;
    row
}

/// The rows of the knowns themselves, the 10 states and the 6 inputs (the identity), built
/// at compile time rather than on every `fmi2GetDirectionalDerivative` call.
const STATE_ROWS: [[f64; KNOWNS]; 10] = {
    let mut rows = [[0.0; KNOWNS]; 10];
    let mut k = 0;
    while k < 10 {
        rows[k] = unit_row(k);
        k += 1;
    }
    rows
};
const INPUT_ROWS: [[f64; KNOWNS]; 2] = [unit_row(10), unit_row(11)];
const FORCE_ROWS: [[f64; KNOWNS]; 4] = [unit_row(12), unit_row(13), unit_row(14), unit_row(15)];

impl JacobianCache {
    fn refresh(&mut self, p: &Params, mode: Mode, w: &LinkState, u: &Input, f: &Forces) {
        let key = (mode, w.data.0[0], [u[0], u[1], f[0], f[1], f[2], f[3]], *p);
        if self.key.as_ref() == Some(&key) {
            return;
        }
        let seeded = |value: f64, slot: usize| {
            DualSVec64::<KNOWNS>::new(value, Derivative::some(SVector::from(unit_row(slot))))
        };
        let wd: [DualSVec64<KNOWNS>; 10] = std::array::from_fn(|i| seeded(w[i], i));
        let ud: [DualSVec64<KNOWNS>; 2] = std::array::from_fn(|i| seeded(u[i], 10 + i));
        let fd: [DualSVec64<KNOWNS>; 4] = std::array::from_fn(|i| seeded(f[i], 12 + i));
        let row = |d: &DualSVec64<KNOWNS>| -> [f64; KNOWNS] {
            let e = d.eps.unwrap_generic(Const, U1);
            std::array::from_fn(|k| e[k])
        };
        let der = link::derivative_generic(p, mode, &wd, &ud, &fd);
        let quad = link::quadrotor_generic(&wd);
        self.derivative = std::array::from_fn(|i| row(&der[i]));
        self.quadrotor = std::array::from_fn(|i| row(&quad[i]));
        self.tension = row(&tension(p, mode, &wd, &ud, &fd));
        self.key = Some(key);
    }
}

/// `sensitivity = (d unknowns / d knowns) seed` at `(mode, w, u)`, read from `cache` (filled
/// at this point first if it is not).
pub fn directional_derivative(
    p: &Params,
    (mode, w, u, f): (Mode, &LinkState, &Input, &Forces),
    cache: &mut JacobianCache,
    unknowns: &[u32],
    knowns: &[u32],
    seed: &[f64],
    sensitivity: &mut [f64],
) -> Result<(), ModelError> {
    let mut direction = [0.0; KNOWNS];
    for (&vr, &s) in knowns.iter().zip(seed) {
        let v = RealVariable::try_from(vr)?;
        let slot = known_slot(v).ok_or_else(|| {
            ModelError::Invalid(format!(
                "{} is no state or input: directional derivatives are taken with respect to \
                 the continuous states (y_L .. dphi_Q, r, dr) and the inputs F1, F2, F_Ly, \
                 F_Lz, F_Qy, F_Qz",
                v.name()
            ))
        })?;
        direction[slot] += s;
    }
    cache.refresh(p, mode, w, u, f);
    let along = |row: &[f64; KNOWNS]| row.iter().zip(&direction).map(|(a, b)| a * b).sum::<f64>();
    for (out, &vr) in sensitivity.iter_mut().zip(unknowns) {
        let v = RealVariable::try_from(vr)?;
        let row = pick(
            v,
            &STATE_ROWS,
            (&INPUT_ROWS, &FORCE_ROWS),
            &|i| cache.derivative[i],
            &|i| cache.quadrotor[i],
            &|| cache.tension,
        )
        .ok_or_else(|| {
            ModelError::Invalid(format!(
                "{} is a parameter: it has no derivative with respect to states or inputs",
                v.name()
            ))
        })?;
        *out = along(&row);
    }
    Ok(())
}

/// Which entry of `(w, u, f)` a known variable is: the 10 link states, the 2 thrusts, the 4
/// external forces.
fn known_slot(v: RealVariable) -> Option<usize> {
    use RealVariable as V;
    Some(match v {
        V::Y_L => idx::Y_L,
        V::Z_L => idx::Z_L,
        V::PHI_L => idx::PHI_L,
        V::PHI_Q => idx::PHI_Q,
        V::DY_L => idx::DY_L,
        V::DZ_L => idx::DZ_L,
        V::DPHI_L => idx::DPHI_L,
        V::DPHI_Q => idx::DPHI_Q,
        V::R => lidx::R,
        V::DR => lidx::DR,
        V::F1 => 10,
        V::F2 => 11,
        V::F_LY => 12,
        V::F_LZ => 13,
        V::F_QY => 14,
        V::F_QZ => 15,
        _ => return None,
    })
}
