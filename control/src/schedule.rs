//! Everything the trackers need at each controller sample, computed once at initialization:
//! reference state and input, the discretized model, the model residual, LQR gains and
//! Riccati matrices.

use nalgebra::{SMatrix, SVector};
use quadload_physics::taut::{InputJacobian, StateJacobian};
use quadload_physics::{Input, Params, State};

use crate::error::{ScheduleError, SettingsError};
use crate::linearize::discretize_with_load_force;
use crate::lqr::{self, diag2, diag8, Gain, Mat2, Mat8, RiccatiError};
use quadload_physics::bodies::BodyKind;
use quadload_physics::rk4::step as rk4;
use quadload_reference::Reference;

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

/// Controller settings (SI units), with the controller's own model parameters.
#[derive(Clone, Debug, PartialEq)]
pub struct TrackerSettings {
    /// Nominal model of the controller (may differ from the plant).
    pub params: Params,
    /// Sample period (s).
    pub dt: f64,
    /// State weights (diagonal of `Q`).
    pub q: [f64; 8],
    /// Input weights (diagonal of `R`).
    pub r: [f64; 2],
    pub f_min: f64,
    pub f_max: f64,
    /// MPC horizon (samples).
    pub horizon: usize,
    pub lqr_mode: LqrMode,
    /// MPC bound `|phi_Q| <= phi_q_max` (`None`: no state bound).
    pub phi_q_max: Option<f64>,
    /// How commands are brought inside the rotor limits (default: the moment first).
    pub saturation: Saturation,
    /// Estimate a force on the load and track the reference shifted to cancel it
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
    fn default() -> Self {
        Self {
            params: Params::default(),
            dt: 0.01,
            q: [10.0, 10.0, 2.0, 1.0, 1.0, 1.0, 0.5, 0.1],
            r: [0.1, 0.1],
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
}

impl TrackerSettings {
    /// Checks the settings; the error names the setting and the allowed range.
    pub fn validate(&self) -> Result<(), SettingsError> {
        self.params.validate()?;
        if !(self.dt.is_finite() && self.dt > 0.0) {
            return Err(SettingsError::SamplePeriod(self.dt));
        }
        for (i, &value) in self.q.iter().enumerate() {
            if !(value.is_finite() && value >= 0.0) {
                return Err(SettingsError::StateWeight {
                    state: quadload_physics::taut::STATE_NAMES[i],
                    value,
                });
            }
        }
        for (i, &value) in self.r.iter().enumerate() {
            if !(value.is_finite() && value > 0.0) {
                return Err(SettingsError::InputWeight {
                    rotor: i + 1,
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
    pub fn saturate(&self, u: Input) -> Input {
        match self.saturation {
            Saturation::PerRotor => u.map(|v| v.clamp(self.f_min, self.f_max)),
            Saturation::KeepMoment if u.iter().all(|v| (self.f_min..=self.f_max).contains(v)) => u,
            Saturation::KeepMoment => {
                let span = self.f_max - self.f_min;
                let difference = (u[1] - u[0]).clamp(-span, span);
                let (low, high) = (
                    2.0 * self.f_min + difference.abs(),
                    2.0 * self.f_max - difference.abs(),
                );
                // A NaN command, or sums beyond f64's range, leave no moment to keep (and no
                // ordered range to clamp to): each rotor is clipped on its own.
                if low.is_nan() || high.is_nan() || low > high {
                    return u.map(|v| v.clamp(self.f_min, self.f_max));
                }
                let sum = (u[0] + u[1]).clamp(low, high);
                // The midpoint form keeps both thrusts inside the limits despite rounding.
                Input::new(
                    (0.5 * (sum - difference)).clamp(self.f_min, self.f_max),
                    (0.5 * (sum + difference)).clamp(self.f_min, self.f_max),
                )
            }
        }
    }
}

/// The shifted reference point of one sample (offsets to add to `x_ref`, `u_ref`): the
/// equilibrium under an estimated disturbance (`crate::offset_free`).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Target {
    pub dx: State,
    pub du: Input,
}

impl Target {
    /// No shift: the paper's controllers, or no disturbance estimated.
    pub fn none() -> Self {
        Self::default()
    }
}

/// One linearized row `gradient . (x - x_ref) <= bound` of one schedule sample (`crate::obstacles`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ObstacleRow {
    pub body: BodyKind,
    pub obstacle: usize,
    /// `n' dp_v/dx` at the reference.
    pub gradient: SVector<f64, 8>,
    /// `c - margin - n . p_v(x_ref)`: the row's room at the reference (m).
    pub bound: f64,
}

/// The per-sample data.
pub struct Schedule {
    pub settings: TrackerSettings,
    pub t0: f64,
    pub x: Vec<State>,
    pub u: Vec<Input>,
    pub a: Vec<StateJacobian>,
    pub b: Vec<InputJacobian>,
    /// `Phi_dt(x_j, u_j) - x_{j+1}`: what the controller's model says the reference misses.
    pub residual: Vec<State>,
    pub k: Vec<Gain>,
    /// `int_0^dt exp(A s) ds G`: the effect over one sample of a constant force on the load
    /// (columns `f_y`, `f_z`), for offset-free tracking.
    pub load_force: Vec<InputJacobian>,
    /// The obstacle rows of each sample (empty without a corridor; see [`crate::obstacles`]).
    pub obstacles: Vec<Vec<ObstacleRow>>,
    /// Infinite-horizon Riccati solution at each sample (MPC terminal cost).
    pub p: Vec<Mat8>,
    pub q: Mat8,
    pub r: Mat2,
}

/// The most samples a schedule holds from the reference's start to its end: every sample
/// holds its linearization, gain and Riccati matrix (about 1.6 kB) and costs a Riccati
/// solution at initialization, so a reference of 10^9 s or a sample period of 10^-9 s must
/// be refused before anything is allocated. 10^5 samples are 1000 s at the default 10 ms.
pub const MAX_SAMPLES: usize = 100_000;

impl Schedule {
    /// The number of samples the schedule for `reference` needs, checked against
    /// [`MAX_SAMPLES`] in floating point (a span of 1e12 s must not wrap or saturate).
    pub fn sample_count(
        reference: &Reference,
        settings: &TrackerSettings,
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
    pub fn new(reference: &Reference, settings: TrackerSettings) -> Result<Self, ScheduleError> {
        settings.validate()?;
        let dt = settings.dt;
        let p = settings.params;
        let t0 = reference.start_time();
        let m = Self::sample_count(reference, &settings)? - 1;
        let (mut xs, mut us) = (Vec::with_capacity(m + 1), Vec::with_capacity(m + 1));
        for j in 0..=m {
            let (x, u) = reference.at(&p, t0 + j as f64 * dt);
            xs.push(x);
            us.push(u);
        }
        let q = diag8(&settings.q);
        let r = diag2(&settings.r);
        let (mut a_all, mut b_all, mut res, mut p_all, mut k_all) =
            (Vec::new(), Vec::new(), Vec::new(), Vec::new(), Vec::new());
        let mut force_all = Vec::with_capacity(m + 1);
        let mut last: Option<(State, Input, Mat8)> = None;
        for j in 0..=m {
            let (a, b, force) = discretize_with_load_force(&p, &xs[j], &us[j], dt);
            let finite = |m: &[f64]| m.iter().all(|v| v.is_finite());
            if !(finite(a.as_slice()) && finite(b.as_slice()) && finite(force.as_slice())) {
                return Err(ScheduleError::LinearizationOutOfRange {
                    time: t0 + j as f64 * dt,
                });
            }
            force_all.push(force);
            let next = if j < m { xs[j + 1] } else { xs[j] };
            res.push(rk4(&p, &xs[j], &us[j], dt) - next);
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
    pub fn lqr(&self, j: usize, x: &State) -> Input {
        self.lqr_to(j, x, &Target::none())
    }

    /// The LQR command at sample `j` tracking the reference shifted by `target`.
    pub fn lqr_to(&self, j: usize, x: &State, target: &Target) -> Input {
        let j = j.min(self.len() - 1);
        self.settings
            .saturate(self.u[j] + target.du - self.k[j] * (x - self.x[j] - target.dx))
    }

    /// Tracking error `|x - x_ref|_2` at sample `j`.
    pub fn error(&self, j: usize, x: &State) -> f64 {
        (x - self.x[j.min(self.len() - 1)]).norm()
    }
}

/// `2 x 8` zero gain, handy for tests.
pub fn zero_gain() -> Gain {
    SMatrix::zeros()
}
