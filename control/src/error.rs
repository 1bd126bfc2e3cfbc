//! Why tracker settings or a schedule are refused. Each message names the setting (as the
//! controller FMUs' variables are named) and what was expected; the FMUs log it as it is.

use quadload_physics::ParamError;
use thiserror::Error;

use crate::lqr::RiccatiError;

/// A tracker setting out of its range.
#[derive(Clone, Debug, PartialEq, Error)]
pub enum SettingsError {
    #[error(transparent)]
    Params(#[from] ParamError),
    #[error("sample_period = {0}: expected a number > 0")]
    SamplePeriod(f64),
    #[error("Q weight {state} = {value}: expected a number >= 0")]
    StateWeight { state: &'static str, value: f64 },
    #[error("R weight for {input} = {value}: expected a number > 0")]
    InputWeight { input: &'static str, value: f64 },
    #[error("F_min = {f_min} and F_max = {f_max}: expected finite numbers with F_min <= F_max")]
    Limits { f_min: f64, f_max: f64 },
    #[error("N = {value}: expected a horizon of 1 to {max} samples")]
    Horizon { value: usize, max: usize },
    #[error("phi_Q_max = {0}: expected a number > 0")]
    PitchBound(f64),
    #[error("obstacle_margin = {0}: expected a number >= 0")]
    ObstacleMargin(f64),
    #[error("obstacle_penalty = {0}: expected a number > 0")]
    ObstaclePenalty(f64),
    #[error("observer_forgetting = {0}: expected a number in (0, 1)")]
    ObserverForgetting(f64),
}

/// Why the per-sample schedule cannot be built.
#[derive(Clone, Debug, PartialEq, Error)]
pub enum ScheduleError {
    #[error(transparent)]
    Settings(#[from] SettingsError),
    #[error("no stabilizing LQR solution at t = {time}")]
    NoStabilizingGain { time: f64 },
    #[error(transparent)]
    Riccati(#[from] RiccatiError),
    #[error("the controller's model linearized at the reference at t = {time:?} is out of range (not finite, or changing too fast for the sample period): check the model parameters, the reference and sample_period")]
    LinearizationOutOfRange { time: f64 },
    #[error("the corridor lists the body {body}, which the {vehicle} does not have: use the corridor planned for this vehicle")]
    CorridorBody {
        body: &'static str,
        vehicle: &'static str,
    },
    #[error("the reference spans {span:.6} s: at sample_period = {dt:e} s with N = {horizon} the schedule would need {samples} samples, and at most {max} are built (about 1.6 kB each); use a longer sample_period or a shorter reference")]
    TooManySamples {
        span: f64,
        dt: f64,
        horizon: usize,
        samples: f64,
        max: usize,
    },
}
