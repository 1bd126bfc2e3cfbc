//! Offset-free tracking: a force on the tracked point (the load of the load vehicle, the
//! centre of the plain quadrotor), estimated from the measured states, and the steady-state
//! target that cancels it; for any vehicle.
//!
//! The controllers' model is the vehicle's with an external force `d` on its tracked point
//! (`quadload_physics::Vehicle::tracked_force_jacobian`; the load vehicle's is
//! `quadload_physics::taut::load_force_jacobian`). A model error such as a heavier load is
//! exactly such a force (its extra weight and inertia, `-dm (a_L + g e_z)`), so estimating `d`
//! and compensating it leaves no steady offset, where the paper's controllers keep one. The
//! vehicle says which states are its tracked point and their rates (`Vehicle::TRACKED`,
//! `Vehicle::KINEMATIC`), the mass there and gravity; nothing here names a state.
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
//!   still estimated). The estimate is kept within [`MAX_FORCE_SHARE`] of the tracked mass's
//!   weight and [`MAX_MASS_SHARE`] of that mass, so that a slack cable, a collision or a reset in the
//!   plant cannot drive it away.
//! - [`Target`]: the state and input offsets `(dx_s, du_s)` around the reference sample at
//!   which the linearized model with the force is at rest, `A_c dx_s + B_c du_s + G d = 0`,
//!   with the tracked position unchanged (`dx_s` has zero `y_L`, `z_L`): the reference, shifted
//!   so that it holds under the force. Because it is a continuous-time equilibrium it is one of
//!   the sampled model as well (`(A_d - I) dx_s + B_d du_s + Gamma d = 0`). Both controllers
//!   track the shifted reference: the MPC with the shift of every predicted sample, the LQR
//!   with the current one and the rates of its shifted coordinates
//!   ([`Disturbance::moving_target`]: on the window
//!   with a 10% heavier load, 1.8 mm RMS against 2.6 mm without the rates).
//!
//! What must hold (tests): with a plant whose load (or plain quadrotor) is heavier than the
//! model's, hovering under offset-free LQR or MPC converges to the reference position;
//! without it, it keeps the offset that the paper's controllers show; the target is an
//! equilibrium of the linearized model with the force.

use nalgebra::{DMatrix, DVector, Matrix3, SMatrix, SVector, Vector2, Vector3};
use quadload_physics::rk4::vehicle_step;
use quadload_physics::vehicle::tracked_rates;
use quadload_physics::Vehicle;

use crate::schedule::Schedule;
pub use crate::schedule::Target;

/// The constant force's estimate stays within this share of the tracked mass's weight.
pub const MAX_FORCE_SHARE: f64 = 1.0;
/// The mass error's estimate stays within this share of the model's tracked mass.
pub const MAX_MASS_SHARE: f64 = 1.0;

impl<const NX: usize, const NU: usize> Target<NX, NU> {
    /// The equilibrium shift at sample `j` for a force `force` on the tracked point (see the
    /// module documentation); no shift if the equations are singular there.
    pub fn for_force<V: Vehicle<NX, NU>>(
        s: &Schedule<V, NX, NU>,
        j: usize,
        force: &Vector2<f64>,
    ) -> Self {
        if force.iter().all(|f| *f == 0.0) {
            return Self::none();
        }
        let j = j.min(s.len() - 1);
        let p = &s.settings.params;
        let (a, b) = p.jacobians(&s.x[j], &s.u[j]);
        let g = p.tracked_force_jacobian(&s.x[j]);
        // Unknowns (dx, du); rows: the NX state derivatives, then the tracked position's
        // offsets, which are zero. Square for two inputs (else solved in the least-squares
        // sense, by the SVD).
        let (rows, columns) = (NX + 2, NX + NU);
        let mut m = DMatrix::<f64>::zeros(rows, columns);
        m.view_mut((0, 0), (NX, NX)).copy_from(&a);
        m.view_mut((0, NX), (NX, NU)).copy_from(&b);
        m[(NX, V::TRACKED[0])] = 1.0;
        m[(NX + 1, V::TRACKED[1])] = 1.0;
        let mut rhs = DVector::<f64>::zeros(rows);
        rhs.rows_mut(0, NX).copy_from(&(-(g * force)));
        let solution = if rows == columns {
            m.lu().solve(&rhs)
        } else {
            m.svd(true, true).solve(&rhs, 1e-12).ok()
        };
        match solution {
            Some(sol) if sol.iter().all(|v| v.is_finite()) => Self {
                dx: SVector::from_fn(|i, _| sol[i]),
                du: SVector::from_fn(|i, _| sol[NX + i]),
            },
            _ => Self::none(),
        }
    }
}

/// A force on the tracked point made of a constant part and a mass error there: at an
/// acceleration `a` of the tracked point it is `force - mass_error (a + g e_z)` (a heavier
/// load by `dm` is `mass_error = dm`: its extra weight and inertia).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Disturbance {
    /// The constant part `(f_y, f_z)` (N).
    pub force: Vector2<f64>,
    /// The tracked point's mass in the plant minus the model's (kg).
    pub mass_error: f64,
}

/// The tracked point's acceleration `(a_y, a_z)` at `(x, u)` of vehicle `V`.
fn tracked_acceleration<V: Vehicle<NX, NU>, const NX: usize, const NU: usize>(
    vehicle: &V,
    x: &SVector<f64, NX>,
    u: &SVector<f64, NU>,
) -> Vector2<f64> {
    // A vehicle that lists no rates for its tracked point has no mass-error regressor.
    let Some([vy, vz]) = tracked_rates::<V, NX, NU>() else {
        return Vector2::zeros();
    };
    let dx = vehicle.derivative_f64(x, u);
    Vector2::new(dx[vy], dx[vz])
}

impl Disturbance {
    /// No disturbance: the paper's controllers.
    pub fn none() -> Self {
        Self::default()
    }

    pub fn is_none(&self) -> bool {
        *self == Self::none()
    }

    /// The force at tracked-point acceleration `a` (gravity `g`).
    pub fn force_at(&self, a: &Vector2<f64>, g: f64) -> Vector2<f64> {
        self.force - self.mass_error * Vector2::new(a[0], a[1] + g)
    }

    /// The force along the reference, at sample `j`.
    pub fn force_on_reference<V: Vehicle<NX, NU>, const NX: usize, const NU: usize>(
        &self,
        s: &Schedule<V, NX, NU>,
        j: usize,
    ) -> Vector2<f64> {
        if self.is_none() {
            return Vector2::zeros();
        }
        let j = j.min(s.len() - 1);
        let p = &s.settings.params;
        self.force_at(&tracked_acceleration(p, &s.x[j], &s.u[j]), p.gravity())
    }

    /// The shifted reference at sample `j` under this disturbance.
    pub fn target<V: Vehicle<NX, NU>, const NX: usize, const NU: usize>(
        &self,
        s: &Schedule<V, NX, NU>,
        j: usize,
    ) -> Target<NX, NU> {
        if self.is_none() {
            return Target::none();
        }
        Target::for_force(s, j, &self.force_on_reference(s, j))
    }

    /// [`Disturbance::target`] with the rates of the shift: the shifted coordinates change
    /// along the reference (the force follows its accelerations), and a shifted reference
    /// whose coordinates move has those rates too (forward difference over one sample; the
    /// tracked position is not shifted, so its rates are left alone).
    pub fn moving_target<V: Vehicle<NX, NU>, const NX: usize, const NU: usize>(
        &self,
        s: &Schedule<V, NX, NU>,
        j: usize,
    ) -> Target<NX, NU> {
        let mut target = self.target(s, j);
        if self.is_none() {
            return target;
        }
        let next = self.target(s, j + 1);
        let dt = s.settings.dt;
        for &(q, dq) in V::KINEMATIC.iter().filter(|(q, _)| !V::TRACKED.contains(q)) {
            target.dx[dq] = (next.dx[q] - target.dx[q]) / dt;
        }
        target
    }

    /// The disturbance kept within [`MAX_FORCE_SHARE`] of the weight of a tracked mass
    /// `mass` (gravity `g`) and its mass error within [`MAX_MASS_SHARE`] of `mass`: what a
    /// slack cable, a collision or a reset cannot push an estimate beyond.
    pub fn within_limits(mut self, mass: f64, g: f64) -> Self {
        let limit = MAX_FORCE_SHARE * mass * g;
        let norm = self.force.norm();
        if norm > limit {
            self.force *= limit / norm;
        }
        self.mass_error = self
            .mass_error
            .clamp(-MAX_MASS_SHARE * mass, MAX_MASS_SHARE * mass);
        self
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

/// The estimate of the tracked point's [`Disturbance`] (see the module documentation):
/// recursive least squares with exponential forgetting over the one-sample prediction errors.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LoadForceObserver<const NX: usize = 8, const NU: usize = 2> {
    /// The current estimate.
    pub estimate: Disturbance,
    /// The information matrix of the estimate `(f_y, f_z, mass_error)`.
    pub information: Matrix3<f64>,
    /// The last sample's number, measured state and the command applied from it.
    pub last: Option<(usize, SVector<f64, NX>, SVector<f64, NU>)>,
}

impl<const NX: usize, const NU: usize> Default for LoadForceObserver<NX, NU> {
    fn default() -> Self {
        Self {
            estimate: Disturbance::none(),
            information: Matrix3::zeros(),
            last: None,
        }
    }
}

impl<const NX: usize, const NU: usize> LoadForceObserver<NX, NU> {
    /// Takes the measured state `x` at sample `j`: if the previous sample was `j - 1`, the
    /// prediction error from it updates the estimate.
    pub fn measure<V: Vehicle<NX, NU>>(
        &mut self,
        s: &Schedule<V, NX, NU>,
        j: usize,
        x: &SVector<f64, NX>,
    ) {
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
        let a = tracked_acceleration(p, &x_prev, &u_prev);
        let mut basis = SMatrix::<f64, 2, 3>::zeros();
        basis[(0, 0)] = 1.0;
        basis[(1, 1)] = 1.0;
        basis[(0, 2)] = -a[0];
        basis[(1, 2)] = -(a[1] + p.gravity());
        let h = gamma * basis;
        let theta = self.estimate.as_vector();
        let error = x - vehicle_step(p, &x_prev, &u_prev, set.dt) - h * theta;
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
        self.estimate =
            Disturbance::from_vector(&updated).within_limits(p.tracked_mass(), p.gravity());
    }

    /// The disturbance to compensate at sample `j` for measured state `x`: the estimate
    /// updated by `x` when `TrackerSettings::offset_free` is set, none otherwise. Call
    /// [`LoadForceObserver::applied`] with the command then applied.
    pub fn disturbance<V: Vehicle<NX, NU>>(
        &mut self,
        s: &Schedule<V, NX, NU>,
        j: usize,
        x: &SVector<f64, NX>,
    ) -> Disturbance {
        if !s.settings.offset_free {
            return Disturbance::none();
        }
        self.measure(s, j, x);
        self.estimate
    }

    /// Records the command applied from sample `j` at measured state `x`.
    pub fn applied(&mut self, j: usize, x: &SVector<f64, NX>, u: &SVector<f64, NU>) {
        self.last = Some((j, *x, *u));
    }

    /// Number of values in [`LoadForceObserver::to_array`]: 14 plus the state and input.
    pub const ARRAY_LEN: usize = 14 + NX + NU;

    /// The observer as numbers (for FMU states; [`LoadForceObserver::ARRAY_LEN`] of them):
    /// the estimate (3), the information matrix (9, column-major), whether there is a last
    /// sample (0 or 1), its number, state (`NX`) and command (`NU`).
    pub fn to_array(&self) -> Vec<f64> {
        let mut v = vec![0.0; Self::ARRAY_LEN];
        v[..3].copy_from_slice(self.estimate.as_vector().as_slice());
        v[3..12].copy_from_slice(self.information.as_slice());
        if let Some((j, x, u)) = &self.last {
            v[12] = 1.0;
            v[13] = *j as f64;
            v[14..14 + NX].copy_from_slice(x.as_slice());
            v[14 + NX..].copy_from_slice(u.as_slice());
        }
        v
    }

    /// The observer from [`LoadForceObserver::to_array`]'s numbers; `None` if they are not
    /// such numbers (not [`LoadForceObserver::ARRAY_LEN`] of them, not finite, a sample
    /// number that is not a whole number >= 0).
    pub fn from_array(v: &[f64]) -> Option<Self> {
        if v.len() != Self::ARRAY_LEN
            || v.iter().any(|x| !x.is_finite())
            || !(v[12] == 0.0 || v[12] == 1.0)
        {
            return None;
        }
        let last = if v[12] == 1.0 {
            let j = v[13];
            if j < 0.0 || j.fract() != 0.0 || j > u32::MAX as f64 {
                return None;
            }
            Some((
                j as usize,
                SVector::from_column_slice(&v[14..14 + NX]),
                SVector::from_column_slice(&v[14 + NX..]),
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
