//! Offset-free tracking: a force on the load, estimated from the measured states, and the
//! steady-state target that cancels it.
//!
//! The controllers' model is the taut model with an external force `d` on the load
//! (`quadload_physics::taut::load_force_jacobian`). A model error such as a heavier load is
//! exactly such a force (its extra weight and inertia, `-dm (a_L + g e_z)`), so estimating `d`
//! and compensating it leaves no steady offset, where the paper's controllers keep one.
//!
//! - [`Disturbance`]: the force on the load as a constant part `(f_y, f_z)` (wind, a model
//!   error in the weight) plus a load-mass error `dm` that adds `-dm (a_L + g e_z)` (a heavier
//!   or lighter load than the model's: its weight and its inertia). Along a prediction the
//!   constant part stays and the mass part follows the reference's accelerations, so that a
//!   maneuver does not turn a mass error into a wrong force.
//! - [`LoadForceObserver`]: at every sample, the controllers' model predicts the measured
//!   state from the previous measured state and the command held since, plus the effect of
//!   the current estimate over that sample; recursive least squares with exponential
//!   forgetting (`TrackerSettings::observer_forgetting`) fits the three parameters to these
//!   prediction errors. A small prior keeps them defined while the data cannot separate them
//!   (at hover the constant vertical force and the mass error look alike; their sum is
//!   still estimated). The estimate is kept within [`MAX_FORCE_SHARE`] of the load's weight
//!   and [`MAX_MASS_SHARE`] of its mass, so that a slack cable, a collision or a reset in the
//!   plant cannot drive it away.
//! - [`Target`]: the state and input offsets `(dx_s, du_s)` around the reference sample at
//!   which the linearized model with the force is at rest, `A_c dx_s + B_c du_s + G d = 0`,
//!   with the load position unchanged (`dx_s` has zero `y_L`, `z_L`): the reference, shifted
//!   so that it holds under the force. Because it is a continuous-time equilibrium it is one of
//!   the sampled model as well (`(A_d - I) dx_s + B_d du_s + Gamma d = 0`). Both controllers
//!   track the shifted reference: the MPC with the shift of every predicted sample, the LQR
//!   with the current one and its angle rates ([`Disturbance::moving_target`]: on the window
//!   with a 10% heavier load, 1.8 mm RMS against 2.6 mm without the rates).
//!
//! What must hold (tests): with a plant whose load is heavier than the model's, hovering
//! under offset-free LQR or MPC converges to the reference position; without it, it keeps the
//! offset that the paper's controllers show.

use nalgebra::{Matrix3, SMatrix, SVector, Vector2, Vector3};
use quadload_physics::rk4::step as rk4;
use quadload_physics::taut::{self, idx};
use quadload_physics::{Input, State};

use crate::schedule::Schedule;
pub use crate::schedule::Target;

/// The constant force's estimate stays within this share of the load's weight `m_L g`.
pub const MAX_FORCE_SHARE: f64 = 1.0;
/// The mass error's estimate stays within this share of the model's load mass.
pub const MAX_MASS_SHARE: f64 = 1.0;

impl Target {
    /// The equilibrium shift at sample `j` for a force `force` on the load (see the module
    /// documentation); no shift if the equations are singular there.
    pub fn for_force(s: &Schedule, j: usize, force: &Vector2<f64>) -> Self {
        if force.iter().all(|f| *f == 0.0) {
            return Self::none();
        }
        let j = j.min(s.len() - 1);
        let p = &s.settings.params;
        let (a, b) = taut::jacobians(p, &s.x[j], &s.u[j]);
        let g = taut::load_force_jacobian(p, &s.x[j]);
        // Unknowns (dx, du); rows: the 8 state derivatives, then dy_L = dz_L = 0.
        let mut m = SMatrix::<f64, 10, 10>::zeros();
        m.fixed_view_mut::<8, 8>(0, 0).copy_from(&a);
        m.fixed_view_mut::<8, 2>(0, 8).copy_from(&b);
        m[(8, idx::Y_L)] = 1.0;
        m[(9, idx::Z_L)] = 1.0;
        let mut rhs = SVector::<f64, 10>::zeros();
        rhs.fixed_rows_mut::<8>(0).copy_from(&(-(g * force)));
        match m.lu().solve(&rhs) {
            Some(sol) if sol.iter().all(|v| v.is_finite()) => Self {
                dx: sol.fixed_rows::<8>(0).into_owned(),
                du: sol.fixed_rows::<2>(8).into_owned(),
            },
            _ => Self::none(),
        }
    }
}

/// A force on the load made of a constant part and a load-mass error: at a load acceleration
/// `a_L` it is `force - mass_error (a_L + g e_z)` (a heavier load by `dm` is `mass_error = dm`:
/// its extra weight and inertia).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Disturbance {
    /// The constant part `(f_y, f_z)` (N).
    pub force: Vector2<f64>,
    /// The load's mass in the plant minus the model's (kg).
    pub mass_error: f64,
}

impl Disturbance {
    /// No disturbance: the paper's controllers.
    pub fn none() -> Self {
        Self::default()
    }

    pub fn is_none(&self) -> bool {
        *self == Self::none()
    }

    /// The force at load acceleration `a_l` (gravity `g`).
    pub fn force_at(&self, a_l: &Vector2<f64>, g: f64) -> Vector2<f64> {
        self.force - self.mass_error * Vector2::new(a_l[0], a_l[1] + g)
    }

    /// The force along the reference, at sample `j`.
    pub fn force_on_reference(&self, s: &Schedule, j: usize) -> Vector2<f64> {
        if self.is_none() {
            return Vector2::zeros();
        }
        let j = j.min(s.len() - 1);
        let p = &s.settings.params;
        let dx = taut::derivative(p, &s.x[j], &s.u[j]);
        self.force_at(&Vector2::new(dx[idx::DY_L], dx[idx::DZ_L]), p.g)
    }

    /// The shifted reference at sample `j` under this disturbance.
    pub fn target(&self, s: &Schedule, j: usize) -> Target {
        if self.is_none() {
            return Target::none();
        }
        Target::for_force(s, j, &self.force_on_reference(s, j))
    }

    /// [`Disturbance::target`] with the angle rates of the shift: the shifted angles change
    /// along the reference (the force follows its accelerations), and a shifted reference
    /// whose angles move has those rates too (forward difference over one sample).
    pub fn moving_target(&self, s: &Schedule, j: usize) -> Target {
        let mut target = self.target(s, j);
        if self.is_none() {
            return target;
        }
        let next = self.target(s, j + 1);
        let dt = s.settings.dt;
        target.dx[idx::DPHI_L] = (next.dx[idx::PHI_L] - target.dx[idx::PHI_L]) / dt;
        target.dx[idx::DPHI_Q] = (next.dx[idx::PHI_Q] - target.dx[idx::PHI_Q]) / dt;
        target
    }

    fn as_vector(&self) -> Vector3<f64> {
        Vector3::new(self.force[0], self.force[1], self.mass_error)
    }

    fn from_vector(v: &Vector3<f64>) -> Self {
        Self {
            force: Vector2::new(v[0], v[1]),
            mass_error: v[2],
        }
    }
}

/// Weight of the prior that keeps the estimate defined where the data cannot tell the
/// constant force from the mass error (at hover both are vertical), relative to one sample's
/// information at hover.
const PRIOR_WEIGHT: f64 = 1e-3;

/// The estimate of the load's [`Disturbance`] (see the module documentation): recursive
/// least squares with exponential forgetting over the one-sample prediction errors.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LoadForceObserver {
    /// The current estimate.
    pub estimate: Disturbance,
    /// The information matrix of the estimate `(f_y, f_z, mass_error)`.
    pub information: Matrix3<f64>,
    /// The last sample's number, measured state and the command applied from it.
    pub last: Option<(usize, State, Input)>,
}

impl Default for LoadForceObserver {
    fn default() -> Self {
        Self {
            estimate: Disturbance::none(),
            information: Matrix3::zeros(),
            last: None,
        }
    }
}

impl LoadForceObserver {
    /// Takes the measured state `x` at sample `j`: if the previous sample was `j - 1`, the
    /// prediction error from it updates the estimate.
    pub fn measure(&mut self, s: &Schedule, j: usize, x: &State) {
        let Some((previous, x_prev, u_prev)) = self.last else {
            return;
        };
        if previous + 1 != j || previous >= s.len() {
            return;
        }
        let set = &s.settings;
        let p = &set.params;
        let gamma = s.load_force[previous];
        // The regressor: how (f_y, f_z, mass_error) move the state over the last sample.
        let dx = taut::derivative(p, &x_prev, &u_prev);
        let mut basis = SMatrix::<f64, 2, 3>::zeros();
        basis[(0, 0)] = 1.0;
        basis[(1, 1)] = 1.0;
        basis[(0, 2)] = -dx[idx::DY_L];
        basis[(1, 2)] = -(dx[idx::DZ_L] + p.g);
        let h = gamma * basis;
        let theta = self.estimate.as_vector();
        let error = x - rk4(p, &x_prev, &u_prev, set.dt) - h * theta;
        let forget = set.observer_forgetting;
        // The prior's scale: one sample's information about a vertical force at hover.
        let scale = (gamma.transpose() * gamma).trace().max(f64::MIN_POSITIVE);
        let prior = Matrix3::identity() * (PRIOR_WEIGHT * scale);
        let information = forget * self.information + h.transpose() * h + (1.0 - forget) * prior;
        let Some(covariance) = information.try_inverse() else {
            return;
        };
        let updated = theta + covariance * (h.transpose() * error);
        if updated.iter().any(|v| !v.is_finite()) {
            return;
        }
        self.information = information;
        let mut estimate = Disturbance::from_vector(&updated);
        let limit = MAX_FORCE_SHARE * p.m_l * p.g;
        let norm = estimate.force.norm();
        if norm > limit {
            estimate.force *= limit / norm;
        }
        estimate.mass_error = estimate
            .mass_error
            .clamp(-MAX_MASS_SHARE * p.m_l, MAX_MASS_SHARE * p.m_l);
        self.estimate = estimate;
    }

    /// The disturbance to compensate at sample `j` for measured state `x`: the estimate
    /// updated by `x` when `TrackerSettings::offset_free` is set, none otherwise. Call
    /// [`LoadForceObserver::applied`] with the command then applied.
    pub fn disturbance(&mut self, s: &Schedule, j: usize, x: &State) -> Disturbance {
        if !s.settings.offset_free {
            return Disturbance::none();
        }
        self.measure(s, j, x);
        self.estimate
    }

    /// Records the command applied from sample `j` at measured state `x`.
    pub fn applied(&mut self, j: usize, x: &State, u: &Input) {
        self.last = Some((j, *x, *u));
    }

    /// Number of values in [`LoadForceObserver::to_array`].
    pub const ARRAY_LEN: usize = 24;

    /// The observer as numbers (for FMU states): the estimate (3), the information matrix
    /// (9, column-major), whether there is a last sample (0 or 1), its number, state (8) and
    /// command (2).
    pub fn to_array(&self) -> [f64; Self::ARRAY_LEN] {
        let mut v = [0.0; Self::ARRAY_LEN];
        v[..3].copy_from_slice(self.estimate.as_vector().as_slice());
        v[3..12].copy_from_slice(self.information.as_slice());
        if let Some((j, x, u)) = &self.last {
            v[12] = 1.0;
            v[13] = *j as f64;
            v[14..22].copy_from_slice(x.as_slice());
            v[22..24].copy_from_slice(u.as_slice());
        }
        v
    }

    /// The observer from [`LoadForceObserver::to_array`]'s numbers; `None` if they are not
    /// such numbers (not finite, a sample number that is not a whole number >= 0).
    pub fn from_array(v: &[f64; Self::ARRAY_LEN]) -> Option<Self> {
        if v.iter().any(|x| !x.is_finite()) || !(v[12] == 0.0 || v[12] == 1.0) {
            return None;
        }
        let last = if v[12] == 1.0 {
            let j = v[13];
            if j < 0.0 || j.fract() != 0.0 || j > u32::MAX as f64 {
                return None;
            }
            Some((
                j as usize,
                State::from_column_slice(&v[14..22]),
                Input::from_column_slice(&v[22..24]),
            ))
        } else {
            None
        };
        Some(Self {
            estimate: Disturbance::from_vector(&Vector3::new(v[0], v[1], v[2])),
            information: Matrix3::from_column_slice(&v[3..12]),
            last,
        })
    }

    /// Forgets the estimate and the last sample (a reset).
    pub fn clear(&mut self) {
        *self = Self::default();
    }
}
