//! The sweep file (TOML): what is flown, what is varied, and what counts as success.
//!
//! ```toml
//! scenario = "../window.toml"        # planned first, relative to this file
//! # reference = "out/window/reference.csv"   # or fly this table (its corridor.csv beside)
//! controllers = ["lqr", "mpc"]       # default: both
//! estimation = ["estimate", "readings"]  # what the trackers fly on (default: ["estimate"]):
//!                                    # the estimator's estimate, the sensor's readings, or
//!                                    # "truth" (no sensor: noise has nowhere to enter)
//! tracker_observer = false           # the trackers' own force observer (offset_free) on the
//!                                    # estimate or readings (default false; on the truth it
//!                                    # stays on, as before the estimator)
//! estimated_forces = true            # the estimator's force estimate to the trackers on the
//!                                    # estimate (their use_estimated_forces; default: the
//!                                    # FMUs' own default)
//! after_reference = 2.0              # s flown past the reference's end (default 2)
//! step = 0.01                        # communication step, s (default 0.01)
//!
//! [grid]                             # every combination of the listed values
//! load_mass_factor = [1.0, 1.1, 1.2] # the plant's load mass over the controllers' model's
//! rotor_limit_factor = [1.0, 0.9]    # the controllers' F_max over the scenario's
//!
//! [random]                           # `runs` samples, uniform in each [low, high], seeded
//! runs = 20
//! seed = 7
//! start_offset_y = [-0.1, 0.1]       # m, added to the load's start
//! start_offset_z = [-0.05, 0.05]
//!
//! # noise_level, gust_amplitude (N), gust_time (s) may be varied too
//!
//! [noise]                            # the sensor's noise at noise_level = 1 (the estimator's
//!                                    # noise model takes the same values)
//! position = 0.01                    # m, standard deviations (these are the defaults)
//! angle = 0.01                       # rad
//! velocity = 0.05                    # m/s
//! rate = 0.05                        # rad/s
//!
//! [gust]                             # a disturbance force on the plant
//! body = "load"                      # or "quadrotor"
//! direction = 0.0                    # degrees from +y towards +z
//! duration = 0.5                     # s, of the 1 - cos gust (peak: gust_amplitude)
//! steady = 0.0                       # N, a steady wind for the whole run
//!
//! [success]                          # every criterion must hold
//! goal_tolerance = 0.05              # m: the load's final distance from the reference's end
//! min_clearance = 0.0                # m: every body's least clearance above this
//! max_slack_time = 0.2               # s: the cable slack at most this long
//! ```
//!
//! Every quantity may appear in `[grid]` or in `[random]` (not both). Runs are every
//! controller x every estimation x every grid point x every random sample; the samples are the same for every
//! controller and grid point (common random numbers), and sample `k` depends on the seed and
//! `k` only, so a table is the same whatever the number of threads.
//!
//! What must hold: a file that is not TOML, an unknown key, a factor that is not positive,
//! a range whose low end is above its high end, a quantity in both tables or a count of 0
//! is refused with a message naming the file, the field and what was expected.

use std::path::{Path, PathBuf};

use serde::Deserialize;

use crate::closed_loop::{Controller, Estimation};
use crate::error::ExperimentError;

/// The quantities a sweep can vary, in the order of the table's columns.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum Quantity {
    LoadMassFactor,
    RotorLimitFactor,
    StartOffsetY,
    StartOffsetZ,
    NoiseLevel,
    GustAmplitude,
    GustTime,
}

/// How many quantities a sweep can vary.
pub const QUANTITIES: usize = 7;

impl Quantity {
    pub const ALL: [Quantity; QUANTITIES] = [
        Quantity::LoadMassFactor,
        Quantity::RotorLimitFactor,
        Quantity::StartOffsetY,
        Quantity::StartOffsetZ,
        Quantity::NoiseLevel,
        Quantity::GustAmplitude,
        Quantity::GustTime,
    ];

    /// The key in the sweep file and the column in the table.
    pub fn name(self) -> &'static str {
        match self {
            Quantity::LoadMassFactor => "load_mass_factor",
            Quantity::RotorLimitFactor => "rotor_limit_factor",
            Quantity::StartOffsetY => "start_offset_y",
            Quantity::StartOffsetZ => "start_offset_z",
            Quantity::NoiseLevel => "noise_level",
            Quantity::GustAmplitude => "gust_amplitude",
            Quantity::GustTime => "gust_time",
        }
    }

    /// The value a run has when the sweep does not vary the quantity.
    pub fn nominal(self) -> f64 {
        match self {
            Quantity::LoadMassFactor | Quantity::RotorLimitFactor => 1.0,
            Quantity::StartOffsetY
            | Quantity::StartOffsetZ
            | Quantity::NoiseLevel
            | Quantity::GustAmplitude
            | Quantity::GustTime => 0.0,
        }
    }

    /// `None` when `v` is a value the quantity can take, else what was expected.
    fn refuses(self, v: f64) -> Option<String> {
        let (ok, expected) = match self {
            Quantity::LoadMassFactor | Quantity::RotorLimitFactor => {
                (v.is_finite() && v > 0.0, "positive finite factors")
            }
            Quantity::StartOffsetY | Quantity::StartOffsetZ => (
                v.is_finite() && v.abs() <= 10.0,
                "finite offsets of at most 10 m",
            ),
            Quantity::NoiseLevel => (
                v.is_finite() && (0.0..=100.0).contains(&v),
                "noise levels in [0, 100] (multiples of the [noise] standard deviations)",
            ),
            Quantity::GustAmplitude => (
                v.is_finite() && v.abs() <= 100.0,
                "gust amplitudes of at most 100 N",
            ),
            Quantity::GustTime => (
                v.is_finite() && (0.0..=1e4).contains(&v),
                "gust start times in [0, 10000] s after the reference's start",
            ),
        };
        (!ok).then(|| format!("{expected}, not {v}"))
    }
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Raw {
    scenario: PathBuf,
    reference: Option<PathBuf>,
    controllers: Option<Vec<String>>,
    estimation: Option<Vec<String>>,
    tracker_observer: Option<bool>,
    estimated_forces: Option<bool>,
    after_reference: Option<f64>,
    step: Option<f64>,
    grid: Option<RawQuantities<Vec<f64>>>,
    random: Option<RawRandom>,
    success: Option<RawSuccess>,
    noise: Option<RawNoise>,
    gust: Option<RawGust>,
}

#[derive(Deserialize, Default)]
#[serde(deny_unknown_fields)]
struct RawNoise {
    position: Option<f64>,
    angle: Option<f64>,
    velocity: Option<f64>,
    rate: Option<f64>,
}

#[derive(Deserialize, Default)]
#[serde(deny_unknown_fields)]
struct RawGust {
    body: Option<String>,
    direction: Option<f64>,
    duration: Option<f64>,
    steady: Option<f64>,
}

#[derive(Deserialize, Default)]
#[serde(deny_unknown_fields)]
struct RawQuantities<T> {
    load_mass_factor: Option<T>,
    rotor_limit_factor: Option<T>,
    start_offset_y: Option<T>,
    start_offset_z: Option<T>,
    noise_level: Option<T>,
    gust_amplitude: Option<T>,
    gust_time: Option<T>,
}

impl<T> RawQuantities<T> {
    fn take(self) -> Vec<(Quantity, T)> {
        [
            (Quantity::LoadMassFactor, self.load_mass_factor),
            (Quantity::RotorLimitFactor, self.rotor_limit_factor),
            (Quantity::StartOffsetY, self.start_offset_y),
            (Quantity::StartOffsetZ, self.start_offset_z),
            (Quantity::NoiseLevel, self.noise_level),
            (Quantity::GustAmplitude, self.gust_amplitude),
            (Quantity::GustTime, self.gust_time),
        ]
        .into_iter()
        .filter_map(|(q, v)| v.map(|v| (q, v)))
        .collect()
    }
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawRandom {
    runs: usize,
    seed: u64,
    load_mass_factor: Option<[f64; 2]>,
    rotor_limit_factor: Option<[f64; 2]>,
    start_offset_y: Option<[f64; 2]>,
    start_offset_z: Option<[f64; 2]>,
    noise_level: Option<[f64; 2]>,
    gust_amplitude: Option<[f64; 2]>,
    gust_time: Option<[f64; 2]>,
}

#[derive(Deserialize, Default)]
#[serde(deny_unknown_fields)]
struct RawSuccess {
    goal_tolerance: Option<f64>,
    min_clearance: Option<f64>,
    max_slack_time: Option<f64>,
}

/// What counts as a successful run.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Success {
    /// The load's final distance from the reference's last point at most this (m).
    pub goal_tolerance: f64,
    /// Every body's least clearance from every obstacle above this (m).
    pub min_clearance: f64,
    /// The cable slack for at most this long in total (s).
    pub max_slack_time: f64,
}

impl Default for Success {
    fn default() -> Self {
        Self {
            goal_tolerance: 0.05,
            min_clearance: 0.0,
            max_slack_time: f64::INFINITY,
        }
    }
}

/// The controllers' measurement noise at `noise_level` 1: the standard deviation of the
/// zero-mean Gaussian noise on each measured state, by kind (the controller FMUs' `sigma_*`
/// parameters; the level multiplies them).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct Noise {
    /// m (positions).
    pub position: f64,
    /// rad (angles).
    pub angle: f64,
    /// m/s.
    pub velocity: f64,
    /// rad/s.
    pub rate: f64,
}

impl Default for Noise {
    fn default() -> Self {
        Self {
            position: 0.01,
            angle: 0.01,
            velocity: 0.05,
            rate: 0.05,
        }
    }
}

/// The body a gust pushes.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum GustBody {
    Load,
    Quadrotor,
}

/// The disturbance force of every run: a steady wind plus a `1 - cos` gust of
/// `gust_amplitude` (N, the peak) starting `gust_time` after the reference's start, both
/// along `direction`.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct Gust {
    pub body: GustBody,
    /// Degrees from the +y axis towards +z (0: horizontal, along +y).
    pub direction: f64,
    /// s.
    pub duration: f64,
    /// N, for the whole run.
    pub steady: f64,
}

impl Default for Gust {
    fn default() -> Self {
        Self {
            body: GustBody::Load,
            direction: 0.0,
            duration: 0.5,
            steady: 0.0,
        }
    }
}

impl Gust {
    /// The force's magnitude along the direction at time `since_start` after the
    /// reference's start, for a gust of `amplitude` starting at `at`.
    pub fn magnitude(&self, amplitude: f64, at: f64, since_start: f64) -> f64 {
        let s = (since_start - at) / self.duration;
        let gust = if (0.0..=1.0).contains(&s) {
            0.5 * amplitude * (1.0 - (2.0 * std::f64::consts::PI * s).cos())
        } else {
            0.0
        };
        self.steady + gust
    }

    /// The unit vector of the force, (y, z).
    pub fn unit(&self) -> [f64; 2] {
        let (sin, cos) = self.direction.to_radians().sin_cos();
        [cos, sin]
    }
}

/// Random samples of some quantities.
#[derive(Clone, Debug, PartialEq)]
pub struct Random {
    pub runs: usize,
    pub seed: u64,
    pub ranges: Vec<(Quantity, [f64; 2])>,
}

impl SweepFile {
    /// Every closed loop the sweep flies: each controller on each estimation.
    pub fn loops(&self) -> Vec<(Controller, Estimation)> {
        self.controllers
            .iter()
            .flat_map(|&c| self.estimation.iter().map(move |&e| (c, e)))
            .collect()
    }
}

/// A checked sweep file.
#[derive(Clone, Debug, PartialEq)]
pub struct SweepFile {
    pub path: PathBuf,
    /// The file as written (a bundle carries it to other machines: [`super::bundle`]).
    pub text: String,
    /// Paths resolved against the file's folder.
    pub scenario: PathBuf,
    pub reference: Option<PathBuf>,
    pub controllers: Vec<Controller>,
    /// What the trackers fly on, each a closed loop of its own (default: the estimate).
    pub estimation: Vec<Estimation>,
    /// The trackers' own force observer (`offset_free`) in loops with a sensor.
    pub tracker_observer: bool,
    /// The trackers' `use_estimated_forces` in the loops on the estimate (`None`: their
    /// FMUs' default).
    pub estimated_forces: Option<bool>,
    pub after_reference: f64,
    pub step: f64,
    pub grid: Vec<(Quantity, Vec<f64>)>,
    pub random: Option<Random>,
    pub success: Success,
    pub noise: Noise,
    /// `None`: no disturbance (the closed loops are packaged without the plant's force
    /// inputs); `Some` when the file has `[gust]` or varies `gust_amplitude`.
    pub gust: Option<Gust>,
}

/// The most runs one sweep file may ask for (a typo of 10^9 must not allocate for hours).
pub const MAX_RUNS: usize = 10_000_000;

impl SweepFile {
    pub fn load(path: &Path) -> Result<SweepFile, ExperimentError> {
        let text = std::fs::read_to_string(path).map_err(|e| ExperimentError::io(path, e))?;
        SweepFile::parse(&text, path)
    }

    /// Parses and checks `text`, the sweep file at `path` (relative paths in it are read
    /// against `path`'s folder).
    pub fn parse(text: &str, path: &Path) -> Result<SweepFile, ExperimentError> {
        let bad = |field: &str, expected: String| ExperimentError::BadField {
            path: path.to_path_buf(),
            field: field.to_string(),
            expected,
        };
        let raw: Raw = toml::from_str(text).map_err(|e| ExperimentError::BadField {
            path: path.to_path_buf(),
            field: "(file)".to_string(),
            expected: format!("a sweep file (TOML): {}", e.to_string().trim_end()),
        })?;
        let dir = path.parent().unwrap_or(Path::new("."));
        let controllers = match raw.controllers {
            None => Controller::ALL.to_vec(),
            Some(names) if names.is_empty() => {
                return Err(bad(
                    "controllers",
                    "at least one of \"lqr\", \"mpc\"".into(),
                ))
            }
            Some(names) => names
                .iter()
                .map(|n| match n.as_str() {
                    "lqr" => Ok(Controller::Lqr),
                    "mpc" => Ok(Controller::Mpc),
                    other => Err(bad(
                        "controllers",
                        format!("\"lqr\" or \"mpc\", not \"{other}\""),
                    )),
                })
                .collect::<Result<_, _>>()?,
        };
        let estimation = match raw.estimation {
            None => vec![Estimation::Estimate],
            Some(names) if names.is_empty() => {
                return Err(bad(
                    "estimation",
                    "at least one of \"estimate\", \"readings\", \"truth\"".into(),
                ))
            }
            Some(names) => {
                let mut list: Vec<Estimation> = Vec::new();
                for n in &names {
                    let Some(e) = Estimation::ALL.into_iter().find(|e| e.name() == n) else {
                        return Err(bad(
                            "estimation",
                            format!("\"estimate\", \"readings\" or \"truth\", not \"{n}\""),
                        ));
                    };
                    if list.contains(&e) {
                        return Err(bad("estimation", format!("\"{n}\" once, not twice")));
                    }
                    list.push(e);
                }
                list
            }
        };
        let after_reference = raw.after_reference.unwrap_or(2.0);
        if !(after_reference.is_finite() && after_reference >= 0.0) {
            return Err(bad(
                "after_reference",
                format!("a finite number of seconds >= 0, not {after_reference}"),
            ));
        }
        let step = raw.step.unwrap_or(0.01);
        if !(step.is_finite() && step > 0.0 && step <= 1.0) {
            return Err(bad("step", format!("a step in (0, 1] s, not {step}")));
        }
        let check_value = |field: String, q: Quantity, v: f64| match q.refuses(v) {
            None => Ok(()),
            Some(expected) => Err(bad(&field, expected)),
        };
        let grid = raw.grid.unwrap_or_default().take();
        for (q, values) in &grid {
            let field = format!("grid.{}", q.name());
            if values.is_empty() {
                return Err(bad(&field, "a list of at least one value".into()));
            }
            for &v in values {
                check_value(field.clone(), *q, v)?;
            }
        }
        let random = match raw.random {
            None => None,
            Some(r) => {
                if r.runs == 0 {
                    return Err(bad("random.runs", "at least 1 run".into()));
                }
                let ranges = RawQuantities {
                    load_mass_factor: r.load_mass_factor,
                    rotor_limit_factor: r.rotor_limit_factor,
                    start_offset_y: r.start_offset_y,
                    start_offset_z: r.start_offset_z,
                    noise_level: r.noise_level,
                    gust_amplitude: r.gust_amplitude,
                    gust_time: r.gust_time,
                }
                .take();
                if ranges.is_empty() {
                    return Err(bad(
                        "random",
                        format!(
                            "at least one range [low, high] of {}",
                            Quantity::ALL.map(Quantity::name).join(", ")
                        ),
                    ));
                }
                for (q, [low, high]) in &ranges {
                    let field = format!("random.{}", q.name());
                    check_value(field.clone(), *q, *low)?;
                    check_value(field.clone(), *q, *high)?;
                    if low > high {
                        return Err(bad(
                            &field,
                            format!("[low, high] with low <= high, not [{low}, {high}]"),
                        ));
                    }
                    if grid.iter().any(|(g, _)| g == q) {
                        return Err(bad(
                            &field,
                            format!("{} in [grid] or in [random], not both", q.name()),
                        ));
                    }
                }
                Some(Random {
                    runs: r.runs,
                    seed: r.seed,
                    ranges,
                })
            }
        };
        let runs = grid
            .iter()
            .map(|(_, v)| v.len())
            .try_fold(controllers.len() * estimation.len(), |acc: usize, n| {
                acc.checked_mul(n)
            })
            .and_then(|n| n.checked_mul(random.as_ref().map_or(1, |r| r.runs)));
        if runs.is_none_or(|n| n > MAX_RUNS) {
            return Err(bad("grid", format!("at most {MAX_RUNS} runs in all")));
        }
        let s = raw.success.unwrap_or_default();
        let defaults = Success::default();
        let success = Success {
            goal_tolerance: s.goal_tolerance.unwrap_or(defaults.goal_tolerance),
            min_clearance: s.min_clearance.unwrap_or(defaults.min_clearance),
            max_slack_time: s.max_slack_time.unwrap_or(defaults.max_slack_time),
        };
        for (field, v) in [
            ("success.goal_tolerance", success.goal_tolerance),
            ("success.max_slack_time", success.max_slack_time),
        ] {
            if v.is_nan() || v < 0.0 {
                return Err(bad(field, format!("a number >= 0, not {v}")));
            }
        }
        if !success.min_clearance.is_finite() {
            return Err(bad(
                "success.min_clearance",
                format!("a finite distance (m), not {}", success.min_clearance),
            ));
        }
        let raw_noise_given = raw.noise.is_some();
        let noise = {
            let n = raw.noise.unwrap_or_default();
            let d = Noise::default();
            let noise = Noise {
                position: n.position.unwrap_or(d.position),
                angle: n.angle.unwrap_or(d.angle),
                velocity: n.velocity.unwrap_or(d.velocity),
                rate: n.rate.unwrap_or(d.rate),
            };
            for (field, v) in [
                ("noise.position", noise.position),
                ("noise.angle", noise.angle),
                ("noise.velocity", noise.velocity),
                ("noise.rate", noise.rate),
            ] {
                if !(v.is_finite() && v >= 0.0) {
                    return Err(bad(field, format!("a standard deviation >= 0, not {v}")));
                }
            }
            noise
        };
        let varies = |q: Quantity| {
            grid.iter().any(|(g, _)| *g == q)
                || random
                    .as_ref()
                    .is_some_and(|r| r.ranges.iter().any(|(g, _)| *g == q))
        };
        let gust = match raw.gust {
            None if !varies(Quantity::GustAmplitude) => None,
            given => {
                let g = given.unwrap_or_default();
                let d = Gust::default();
                let body = match g.body.as_deref() {
                    None | Some("load") => GustBody::Load,
                    Some("quadrotor") => GustBody::Quadrotor,
                    Some(other) => {
                        return Err(bad(
                            "gust.body",
                            format!("\"load\" or \"quadrotor\", not \"{other}\""),
                        ))
                    }
                };
                let gust = Gust {
                    body,
                    direction: g.direction.unwrap_or(d.direction),
                    duration: g.duration.unwrap_or(d.duration),
                    steady: g.steady.unwrap_or(d.steady),
                };
                if !(gust.direction.is_finite() && gust.direction.abs() <= 360.0) {
                    return Err(bad(
                        "gust.direction",
                        format!("degrees in [-360, 360], not {}", gust.direction),
                    ));
                }
                if !(gust.duration.is_finite() && gust.duration > 0.0 && gust.duration <= 100.0) {
                    return Err(bad(
                        "gust.duration",
                        format!("seconds in (0, 100], not {}", gust.duration),
                    ));
                }
                if !(gust.steady.is_finite() && gust.steady.abs() <= 100.0) {
                    return Err(bad(
                        "gust.steady",
                        format!("a force of at most 100 N, not {}", gust.steady),
                    ));
                }
                Some(gust)
            }
        };
        if raw_noise_given && !varies(Quantity::NoiseLevel) {
            return Err(bad(
                "noise",
                "a varied noise_level with the [noise] table (the level multiplies its \
                 deviations; without one every run is noise-free)"
                    .into(),
            ));
        }
        if gust.is_none() && varies(Quantity::GustTime) {
            return Err(bad(
                "gust_time",
                "a [gust] table or a varied gust_amplitude (a gust time alone moves nothing)"
                    .into(),
            ));
        }
        Ok(SweepFile {
            path: path.to_path_buf(),
            text: text.to_string(),
            scenario: dir.join(raw.scenario),
            reference: raw.reference.map(|r| dir.join(r)),
            controllers,
            estimation,
            tracker_observer: raw.tracker_observer.unwrap_or(false),
            estimated_forces: raw.estimated_forces,
            after_reference,
            step,
            grid,
            random,
            success,
            noise,
            gust,
        })
    }
}
