//! Everything the trackers need at each controller sample, computed once at initialization:
//! reference state and input, the discretized model, the model residual, LQR gains and
//! Riccati matrices; for any vehicle (`Schedule<V, NX, NU>`, by default the quadrotor with a
//! load).
//!
//! What must hold: nothing here names a vehicle's states; what differs between vehicles
//! comes from `quadload_physics::Vehicle` (its equations and Jacobians, its tracked point
//! and the force Jacobian there, its names for messages).

use nalgebra::{SMatrix, SVector};
use quadload_physics::bodies::BodyKind;
use quadload_physics::rk4::vehicle_step;
use quadload_physics::{Params, Vehicle};
use quadload_reference::Reference;

use crate::error::{ScheduleError, SettingsError};
use crate::linearize::discretize_with_tracked_force;
use crate::lqr::{self, Gain, RiccatiError};

/// Which LQR gains to use.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum LqrMode {
    /// The paper's choice: at each reference point, the infinite-horizon gain of the local
    /// linearization.
    PerPoint,
    /// The finite-horizon time-varying LQR: one backward Riccati recursion along the whole
    /// reference, ending in the infinite-horizon solution at the goal.
    TimeVarying,
}

/// How a command outside the rotor limits is brought inside them.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Saturation {
    /// The paper's: each rotor's thrust clipped on its own. When both rotors saturate on the
    /// same side the thrust difference, and with it the pitching moment, is lost.
    PerRotor,
    /// The pitching moment first: the thrust difference `F2 - F1` is kept (clipped only to
    /// the largest difference the limits allow), and the collective thrust gets what is left
    /// (clipped to the range that difference leaves). A command inside the limits is
    /// unchanged.
    KeepMoment,
}

/// The longest MPC horizon (samples), the `max` of `N` in `MpcTracker.xml`: the condensed
/// QP's prediction matrix holds `N^2` blocks, so a horizon read from an FMU state (which no
/// `min`/`max` check guards) must be refused before it is allocated.
pub const MAX_HORIZON: usize = 500;

/// Controller settings (SI units), with the controller's own model of vehicle `V` (`NX`
/// states, `NU` inputs; by default the quadrotor with a load).
#[derive(Clone, Debug, PartialEq)]
pub struct TrackerSettings<V = Params, const NX: usize = 8, const NU: usize = 2> {
    /// Nominal model of the controller (may differ from the plant).
    pub params: V,
    /// Sample period (s).
    pub dt: f64,
    /// State weights (diagonal of `Q`).
    pub q: [f64; NX],
    /// Input weights (diagonal of `R`).
    pub r: [f64; NU],
    pub f_min: f64,
    pub f_max: f64,
    /// MPC horizon (samples).
    pub horizon: usize,
    pub lqr_mode: LqrMode,
    /// MPC bound on the pitch `|x[V::PITCH]| <= phi_q_max` (`None`: no state bound).
    pub phi_q_max: Option<f64>,
    /// How commands are brought inside the rotor limits (default: the moment first).
    pub saturation: Saturation,
    /// Estimate a force on the tracked point and track the reference shifted to cancel it
    /// ([`crate::offset_free`]; default true; false: the paper's controllers).
    pub offset_free: bool,
    /// Keep the bodies on the free side of the corridor lines when a corridor is given
    /// ([`crate::obstacles`]; MPC only; default true).
    pub obstacle_constraints: bool,
    /// The distance the bodies' vertices keep from the corridor lines (m, >= 0; default 0.01).
    pub obstacle_margin: f64,
    /// The exact penalty on the obstacle rows' slacks, per metre of violation and constrained
    /// step (`crate::obstacles::constrained_steps`; > 0; default 1e3).
    pub obstacle_penalty: f64,
    /// The force estimate's forgetting factor per sample, in `(0, 1)`: a sample's information
    /// counts `observer_forgetting^k` after `k` samples (default 0.98: a memory of about 50
    /// samples).
    pub observer_forgetting: f64,
}

impl Default for TrackerSettings {
    /// The load vehicle's settings: [`TrackerSettings::new`] with [`Params::default`] and
    /// the load vehicle's weights.
    fn default() -> Self {
        Self::new(
            Params::default(),
            [10.0, 10.0, 2.0, 1.0, 1.0, 1.0, 0.5, 0.1],
        )
    }
}

impl<V: Vehicle<NX, NU>, const NX: usize, const NU: usize> TrackerSettings<V, NX, NU> {
    /// The settings for the controller's model `params` with state weights `q`, everything
    /// else at its default (10 ms samples, `R = 0.1`, rotor limits 0 to 5.7 N, N = 20, the
    /// per-point LQR, moment-first saturation, offset-free, obstacle rows on).
    pub fn new(params: V, q: [f64; NX]) -> Self {
        Self {
            params,
            dt: 0.01,
            q,
            r: [0.1; NU],
            f_min: 0.0,
            f_max: 5.7,
            horizon: 20,
            lqr_mode: LqrMode::PerPoint,
            phi_q_max: None,
            saturation: Saturation::KeepMoment,
            offset_free: true,
            observer_forgetting: 0.98,
            obstacle_constraints: true,
            obstacle_margin: 0.01,
            obstacle_penalty: 1e3,
        }
    }

    /// Checks the settings; the error names the setting and the allowed range.
    pub fn validate(&self) -> Result<(), SettingsError> {
        self.params.validate()?;
        if !(self.dt.is_finite() && self.dt > 0.0) {
            return Err(SettingsError::SamplePeriod(self.dt));
        }
        for (i, &value) in self.q.iter().enumerate() {
            if !(value.is_finite() && value >= 0.0) {
                return Err(SettingsError::StateWeight {
                    state: V::STATE_NAMES[i],
                    value,
                });
            }
        }
        for (i, &value) in self.r.iter().enumerate() {
            if !(value.is_finite() && value > 0.0) {
                return Err(SettingsError::InputWeight {
                    input: V::INPUT_NAMES[i],
                    value,
                });
            }
        }
        if !(self.f_min.is_finite() && self.f_max.is_finite() && self.f_min <= self.f_max) {
            return Err(SettingsError::Limits {
                f_min: self.f_min,
                f_max: self.f_max,
            });
        }
        if self.horizon == 0 || self.horizon > MAX_HORIZON {
            return Err(SettingsError::Horizon {
                value: self.horizon,
                max: MAX_HORIZON,
            });
        }
        if let Some(bound) = self.phi_q_max {
            if bound.is_nan() || bound <= 0.0 {
                return Err(SettingsError::PitchBound(bound));
            }
        }
        if !(self.obstacle_margin.is_finite() && self.obstacle_margin >= 0.0) {
            return Err(SettingsError::ObstacleMargin(self.obstacle_margin));
        }
        if !(self.obstacle_penalty.is_finite() && self.obstacle_penalty > 0.0) {
            return Err(SettingsError::ObstaclePenalty(self.obstacle_penalty));
        }
        if !(self.observer_forgetting > 0.0 && self.observer_forgetting < 1.0) {
            return Err(SettingsError::ObserverForgetting(self.observer_forgetting));
        }
        Ok(())
    }

    /// `u` brought inside the rotor limits by [`TrackerSettings::saturation`].
    pub fn saturate(&self, u: SVector<f64, NU>) -> SVector<f64, NU> {
        let clip = |u: SVector<f64, NU>| u.map(|v| v.clamp(self.f_min, self.f_max));
        match self.saturation {
            Saturation::PerRotor => clip(u),
            Saturation::KeepMoment if u.iter().all(|v| (self.f_min..=self.f_max).contains(v)) => u,
            Saturation::KeepMoment => {
                // The rotors' deviations from their mean (the moments), scaled to fit the
                // span of the limits; the mean gets the range they leave. With two rotors
                // this is `F2 - F1` clipped to +-span and `F1 + F2` to what is left.
                let n = NU as f64;
                let mean = u.sum() / n;
                let span = self.f_max - self.f_min;
                let mut deviation = u.map(|v| v - mean);
                let spread = deviation.max() - deviation.min();
                if spread > span {
                    deviation *= span / spread;
                }
                // A NaN command, or sums beyond f64's range, leave no moment to keep: each
                // rotor is clipped on its own.
                if !(mean.is_finite() && deviation.iter().all(|d| d.is_finite())) {
                    return clip(u);
                }
                let low = self.f_min - deviation.min();
                let high = self.f_max - deviation.max();
                // A scaled spread can exceed the span by rounding: then the range is a point.
                let mean = if low <= high {
                    mean.clamp(low, high)
                } else {
                    0.5 * (low + high)
                };
                // Clamped again: rounding must not leave a thrust outside the limits.
                clip(deviation.map(|d| mean + d))
            }
        }
    }
}

/// The shifted reference point of one sample (offsets to add to `x_ref`, `u_ref`): the
/// equilibrium under an estimated disturbance (`crate::offset_free`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Target<const NX: usize = 8, const NU: usize = 2> {
    pub dx: SVector<f64, NX>,
    pub du: SVector<f64, NU>,
}

impl<const NX: usize, const NU: usize> Default for Target<NX, NU> {
    fn default() -> Self {
        Self {
            dx: SVector::zeros(),
            du: SVector::zeros(),
        }
    }
}

impl<const NX: usize, const NU: usize> Target<NX, NU> {
    /// No shift: the paper's controllers, or no disturbance estimated.
    pub fn none() -> Self {
        Self::default()
    }
}

/// One linearized row `gradient . (x - x_ref) <= bound` of one schedule sample (`crate::obstacles`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ObstacleRow<const NX: usize = 8> {
    pub body: BodyKind,
    pub obstacle: usize,
    /// `n' dp_v/dx` at the reference.
    pub gradient: SVector<f64, NX>,
    /// `c - margin - n . p_v(x_ref)`: the row's room at the reference (m).
    pub bound: f64,
}

/// The per-sample data of vehicle `V` (by default the quadrotor with a load).
pub struct Schedule<V = Params, const NX: usize = 8, const NU: usize = 2> {
    pub settings: TrackerSettings<V, NX, NU>,
    pub t0: f64,
    pub x: Vec<SVector<f64, NX>>,
    pub u: Vec<SVector<f64, NU>>,
    pub a: Vec<SMatrix<f64, NX, NX>>,
    pub b: Vec<SMatrix<f64, NX, NU>>,
    /// `Phi_dt(x_j, u_j) - x_{j+1}`: what the controller's model says the reference misses.
    pub residual: Vec<SVector<f64, NX>>,
    pub k: Vec<SMatrix<f64, NU, NX>>,
    /// `int_0^dt exp(A s) ds G`: the effect over one sample of a constant force on the
    /// tracked point (columns `f_y`, `f_z`; `G` is `Vehicle::tracked_force_jacobian`), for
    /// offset-free tracking.
    pub load_force: Vec<SMatrix<f64, NX, 2>>,
    /// The obstacle rows of each sample (empty without a corridor; see [`crate::obstacles`]).
    pub obstacles: Vec<Vec<ObstacleRow<NX>>>,
    /// Infinite-horizon Riccati solution at each sample (MPC terminal cost).
    pub p: Vec<SMatrix<f64, NX, NX>>,
    pub q: SMatrix<f64, NX, NX>,
    pub r: SMatrix<f64, NU, NU>,
}

/// The most samples a schedule holds from the reference's start to its end: every sample
/// holds its linearization, gain and Riccati matrix (about 1.6 kB for the load vehicle) and
/// costs a Riccati solution at initialization, so a reference of 10^9 s or a sample period
/// of 10^-9 s must be refused before anything is allocated. 10^5 samples are 1000 s at the
/// default 10 ms.
pub const MAX_SAMPLES: usize = 100_000;

impl<V: Vehicle<NX, NU>, const NX: usize, const NU: usize> Schedule<V, NX, NU> {
    /// The number of samples the schedule for `reference` needs, checked against
    /// [`MAX_SAMPLES`] in floating point (a span of 1e12 s must not wrap or saturate).
    pub fn sample_count(
        reference: &Reference<NX, NU>,
        settings: &TrackerSettings<V, NX, NU>,
    ) -> Result<usize, ScheduleError> {
        let span = reference.end_time() - reference.start_time();
        let samples = (span / settings.dt).ceil() + settings.horizon as f64 + 3.0;
        if !(samples.is_finite() && samples <= MAX_SAMPLES as f64) {
            return Err(ScheduleError::TooManySamples {
                span,
                dt: settings.dt,
                horizon: settings.horizon,
                samples,
                max: MAX_SAMPLES,
            });
        }
        Ok(samples as usize)
    }

    /// Samples from the reference's start to its end plus one horizon (and a margin).
    pub fn new(
        reference: &Reference<NX, NU>,
        settings: TrackerSettings<V, NX, NU>,
    ) -> Result<Self, ScheduleError> {
        settings.validate()?;
        let dt = settings.dt;
        let p = &settings.params;
        let t0 = reference.start_time();
        let m = Self::sample_count(reference, &settings)? - 1;
        let (mut xs, mut us) = (Vec::with_capacity(m + 1), Vec::with_capacity(m + 1));
        for j in 0..=m {
            let (x, u) = reference.at(p, t0 + j as f64 * dt);
            xs.push(x);
            us.push(u);
        }
        let q = lqr::diag(&settings.q);
        let r = lqr::diag(&settings.r);
        let (mut a_all, mut b_all, mut res, mut p_all, mut k_all) =
            (Vec::new(), Vec::new(), Vec::new(), Vec::new(), Vec::new());
        let mut force_all = Vec::with_capacity(m + 1);
        let mut last: Option<(SVector<f64, NX>, SVector<f64, NU>, SMatrix<f64, NX, NX>)> = None;
        for j in 0..=m {
            let (a, b, force) = discretize_with_tracked_force(p, &xs[j], &us[j], dt);
            let finite = |m: &[f64]| m.iter().all(|v| v.is_finite());
            if !(finite(a.as_slice()) && finite(b.as_slice()) && finite(force.as_slice())) {
                return Err(ScheduleError::LinearizationOutOfRange {
                    time: t0 + j as f64 * dt,
                });
            }
            force_all.push(force);
            let next = if j < m { xs[j + 1] } else { xs[j] };
            res.push(vehicle_step(p, &xs[j], &us[j], dt) - next);
            // Points after the end repeat: reuse their Riccati solution.
            let pj = match &last {
                Some((x, u, pj)) if *x == xs[j] && *u == us[j] => *pj,
                _ => match lqr::dare(&a, &b, &q, &r) {
                    Ok(pj) => pj,
                    Err(RiccatiError::NoConvergence | RiccatiError::Singular) => match &last {
                        Some((_, _, prev)) => *prev,
                        None => {
                            return Err(ScheduleError::NoStabilizingGain {
                                time: t0 + j as f64 * dt,
                            })
                        }
                    },
                },
            };
            last = Some((xs[j], us[j], pj));
            p_all.push(pj);
            k_all.push(lqr::gain(&a, &b, &pj, &r)?);
            a_all.push(a);
            b_all.push(b);
        }
        if settings.lqr_mode == LqrMode::TimeVarying {
            let mut p_next = p_all[m];
            for j in (0..m).rev() {
                let (kj, pj) = lqr::riccati_step(&a_all[j], &b_all[j], &q, &r, &p_next)?;
                k_all[j] = kj;
                p_next = pj;
            }
        }
        Ok(Self {
            settings,
            t0,
            x: xs,
            u: us,
            a: a_all,
            b: b_all,
            residual: res,
            load_force: force_all,
            obstacles: Vec::new(),
            k: k_all,
            p: p_all,
            q,
            r,
        })
    }

    /// Whether any sample has obstacle rows (the MPC then adds them to its QP).
    pub fn has_obstacle_rows(&self) -> bool {
        self.obstacles.iter().any(|rows| !rows.is_empty())
    }

    pub fn len(&self) -> usize {
        self.x.len()
    }

    pub fn is_empty(&self) -> bool {
        self.x.is_empty()
    }

    /// The number of the sample at or just before `t`, counting on past the end of the
    /// schedule (communication times drift: rounded within 1e-6 of a sample). Every accessor
    /// takes such numbers; past the end they all give the final sample.
    pub fn index(&self, t: f64) -> usize {
        let s = (t - self.t0) / self.settings.dt;
        let j = if (s - s.round()).abs() < 1e-6 {
            s.round()
        } else {
            s.floor()
        };
        j.max(0.0) as usize
    }

    /// The LQR command at sample `j` for measured state `x`, brought inside the input limits.
    pub fn lqr(&self, j: usize, x: &SVector<f64, NX>) -> SVector<f64, NU> {
        self.lqr_to(j, x, &Target::none())
    }

    /// The LQR command at sample `j` tracking the reference shifted by `target`.
    pub fn lqr_to(
        &self,
        j: usize,
        x: &SVector<f64, NX>,
        target: &Target<NX, NU>,
    ) -> SVector<f64, NU> {
        let j = j.min(self.len() - 1);
        self.settings
            .saturate(self.u[j] + target.du - self.k[j] * (x - self.x[j] - target.dx))
    }

    /// Tracking error `|x - x_ref|_2` at sample `j`.
    pub fn error(&self, j: usize, x: &SVector<f64, NX>) -> f64 {
        (x - self.x[j.min(self.len() - 1)]).norm()
    }

    /// The reference's tracked point at sample `j` (`Vehicle::tracked_position`).
    pub fn tracked_reference(&self, j: usize) -> [f64; 2] {
        self.settings
            .params
            .tracked_position(&self.x[j.min(self.len() - 1)])
    }
}

/// `2 x 8` zero gain, handy for tests.
pub fn zero_gain() -> Gain {
    SMatrix::zeros()
}
