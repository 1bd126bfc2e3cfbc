//! The sweep file (TOML): what is flown, what is varied, and what counts as success.
//!
//! ```toml
//! scenario = "../window.toml"        # planned first, relative to this file
//! # reference = "out/window/reference.csv"   # or fly this table (its corridor.csv beside)
//! controllers = ["lqr", "mpc"]       # default: both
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
//! [success]                          # every criterion must hold
//! goal_tolerance = 0.05              # m: the load's final distance from the reference's end
//! min_clearance = 0.0                # m: every body's least clearance above this
//! max_slack_time = 0.2               # s: the cable slack at most this long
//! ```
//!
//! Every quantity may appear in `[grid]` or in `[random]` (not both). Runs are every
//! controller x every grid point x every random sample; the samples are the same for every
//! controller and grid point (common random numbers), and sample `k` depends on the seed and
//! `k` only, so a table is the same whatever the number of threads.
//!
//! What must hold: a file that is not TOML, an unknown key, a factor that is not positive,
//! a range whose low end is above its high end, a quantity in both tables or a count of 0
//! is refused with a message naming the file, the field and what was expected.

use std::path::{Path, PathBuf};

use serde::Deserialize;

use crate::closed_loop::Controller;
use crate::error::CliError;

/// The quantities a sweep can vary, in the order of the table's columns.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum Quantity {
    LoadMassFactor,
    RotorLimitFactor,
    StartOffsetY,
    StartOffsetZ,
}

impl Quantity {
    pub const ALL: [Quantity; 4] = [
        Quantity::LoadMassFactor,
        Quantity::RotorLimitFactor,
        Quantity::StartOffsetY,
        Quantity::StartOffsetZ,
    ];

    /// The key in the sweep file and the column in the table.
    pub fn name(self) -> &'static str {
        match self {
            Quantity::LoadMassFactor => "load_mass_factor",
            Quantity::RotorLimitFactor => "rotor_limit_factor",
            Quantity::StartOffsetY => "start_offset_y",
            Quantity::StartOffsetZ => "start_offset_z",
        }
    }

    /// The value a run has when the sweep does not vary the quantity.
    pub fn nominal(self) -> f64 {
        match self {
            Quantity::LoadMassFactor | Quantity::RotorLimitFactor => 1.0,
            Quantity::StartOffsetY | Quantity::StartOffsetZ => 0.0,
        }
    }

    fn is_factor(self) -> bool {
        matches!(self, Quantity::LoadMassFactor | Quantity::RotorLimitFactor)
    }
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Raw {
    scenario: PathBuf,
    reference: Option<PathBuf>,
    controllers: Option<Vec<String>>,
    after_reference: Option<f64>,
    step: Option<f64>,
    grid: Option<RawQuantities<Vec<f64>>>,
    random: Option<RawRandom>,
    success: Option<RawSuccess>,
}

#[derive(Deserialize, Default)]
#[serde(deny_unknown_fields)]
struct RawQuantities<T> {
    load_mass_factor: Option<T>,
    rotor_limit_factor: Option<T>,
    start_offset_y: Option<T>,
    start_offset_z: Option<T>,
}

impl<T> RawQuantities<T> {
    fn take(self) -> Vec<(Quantity, T)> {
        [
            (Quantity::LoadMassFactor, self.load_mass_factor),
            (Quantity::RotorLimitFactor, self.rotor_limit_factor),
            (Quantity::StartOffsetY, self.start_offset_y),
            (Quantity::StartOffsetZ, self.start_offset_z),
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

/// Random samples of some quantities.
#[derive(Clone, Debug, PartialEq)]
pub struct Random {
    pub runs: usize,
    pub seed: u64,
    pub ranges: Vec<(Quantity, [f64; 2])>,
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
    pub after_reference: f64,
    pub step: f64,
    pub grid: Vec<(Quantity, Vec<f64>)>,
    pub random: Option<Random>,
    pub success: Success,
}

/// The most runs one sweep file may ask for (a typo of 10^9 must not allocate for hours).
pub const MAX_RUNS: usize = 10_000_000;

impl SweepFile {
    pub fn load(path: &Path) -> Result<SweepFile, CliError> {
        let text = std::fs::read_to_string(path).map_err(|e| CliError::io(path, e))?;
        SweepFile::parse(&text, path)
    }

    /// Parses and checks `text`, the sweep file at `path` (relative paths in it are read
    /// against `path`'s folder).
    pub fn parse(text: &str, path: &Path) -> Result<SweepFile, CliError> {
        let bad = |field: &str, expected: String| CliError::BadField {
            path: path.to_path_buf(),
            field: field.to_string(),
            expected,
        };
        let raw: Raw = toml::from_str(text).map_err(|e| CliError::BadField {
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
        let check_value = |field: String, q: Quantity, v: f64| {
            let ok = if q.is_factor() {
                v.is_finite() && v > 0.0
            } else {
                v.is_finite() && v.abs() <= 10.0
            };
            if ok {
                Ok(())
            } else {
                Err(bad(
                    &field,
                    if q.is_factor() {
                        format!("positive finite factors, not {v}")
                    } else {
                        format!("finite offsets of at most 10 m, not {v}")
                    },
                ))
            }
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
            .try_fold(controllers.len(), |acc: usize, n| acc.checked_mul(n))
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
        Ok(SweepFile {
            path: path.to_path_buf(),
            text: text.to_string(),
            scenario: dir.join(raw.scenario),
            reference: raw.reference.map(|r| dir.join(r)),
            controllers,
            after_reference,
            step,
            grid,
            random,
            success,
        })
    }
}
