//! Flying a sweep's runs: one closed-loop package per controller (written once), and on
//! every thread one session per controller (the package opened and its FMUs instantiated
//! once, reset between runs: `quadload_master::system::Session`), the runs handed out one at
//! a time; a progress line with the time left, at most every second, to the caller's
//! [`Progress`].
//!
//! What must hold: the rows come back in run order whatever the threads did; a run whose
//! FMU fails is a row with its message (never dropped), and the session instantiates that
//! component again if its reset fails; the deterministic columns of a run do not depend on
//! the thread or on the runs before it in the session (tests/sweep.rs).

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;
use std::time::Instant;

use quadload_master::system::{Override, Session, Stepping, System, SystemOptions};
use quadload_master::SimulationResult;
use quadload_physics::taut::idx;
use quadload_planner::scenario::Scenario;

use crate::closed_loop::{Controller, Estimation, ReferenceTable, Role, PLANT_DISTURBANCES};
use crate::error::ExperimentError;
use crate::metrics::{column, estimate_errors, metrics, Metrics};
use crate::sweep::design::{self, RunSpec};
use crate::sweep::file::{Gust, GustBody, Quantity, Success, SweepFile};
use crate::Progress;

/// What one run gave.
#[derive(Clone, Debug, serde::Serialize, serde::Deserialize)]
pub struct RunOutcome {
    pub spec: RunSpec,
    /// The metrics and the load's final distance from the reference's end (m), or the
    /// master's message.
    pub flown: Result<(Metrics, f64), String>,
    pub success: bool,
    /// Wall time of the run (s).
    pub seconds: f64,
    /// The error of the load position the tracker was given against the plant's over time,
    /// `(t, m)` (`crate::metrics::estimate_errors`; `None` on the truth or when the run
    /// failed): what `crate::sweep::estimate_band` draws.
    #[serde(default)]
    pub estimate_error: Option<Vec<(f64, f64)>>,
}

/// A sweep's closed loop: its controller and what the controller flies on.
pub type LoopKey = (Controller, Estimation);

/// The closed loops a sweep flies: the scenario (obstacles, limits, model), the reference
/// table and each loop's package.
pub struct Prepared {
    pub scenario: Scenario,
    /// The scenario file's text as it was read (what a bundle carries).
    pub scenario_text: String,
    pub table: ReferenceTable,
    pub packages: Vec<(LoopKey, PathBuf)>,
}

impl Prepared {
    fn package(&self, key: LoopKey) -> &Path {
        self.packages
            .iter()
            .find(|(c, _)| *c == key)
            .map(|(_, p)| p.as_path())
            .unwrap_or(Path::new(""))
    }
}

/// The overrides of run `spec` in `system` (the closed loop's plant and controller).
fn overrides(
    system: &System,
    prepared: &Prepared,
    file: &SweepFile,
    spec: &RunSpec,
) -> Result<Vec<Override>, quadload_master::MasterError> {
    let sc = &prepared.scenario;
    let x0 = &prepared.table.reference.states[0];
    let real = |v: f64| format!("{v:?}");
    let (plant, tracker) = (Role::Plant.component(), Role::Tracker.component());
    let mut out = vec![
        system.parameter_override(
            plant,
            "m_L",
            &real(sc.params.m_l * spec.value(Quantity::LoadMassFactor)),
        )?,
        system.parameter_override(
            tracker,
            "F_max",
            &real(sc.bounds.f_max * spec.value(Quantity::RotorLimitFactor)),
        )?,
        system.parameter_override(
            plant,
            "y_L",
            &real(x0[idx::Y_L] + spec.value(Quantity::StartOffsetY)),
        )?,
        system.parameter_override(
            plant,
            "z_L",
            &real(x0[idx::Z_L] + spec.value(Quantity::StartOffsetZ)),
        )?,
    ];
    if !spec.estimation.has_sensor() {
        // On the truth noise has nowhere to enter: the trackers' own (deprecated) noise
        // stays at 0, and their observer as the package binds it.
        return Ok(out);
    }
    let observer = if file.tracker_observer {
        "true"
    } else {
        "false"
    };
    out.push(system.parameter_override(tracker, "offset_free", observer)?);
    if let (Some(fed), Estimation::Estimate) = (file.estimated_forces, spec.estimation) {
        let fed = if fed { "true" } else { "false" };
        out.push(system.parameter_override(tracker, "use_estimated_forces", fed)?);
    }
    // The sensor's noise, and the estimator's noise model alike; without noise the FMUs'
    // own defaults (none) stand.
    let level = spec.value(Quantity::NoiseLevel);
    if level > 0.0 {
        let n = &file.noise;
        let mut noisy = vec![Role::Sensor.component()];
        if spec.estimation == Estimation::Estimate {
            noisy.push(Role::Estimator.component());
        }
        for (name, sigma) in [
            ("sigma_position", n.position),
            ("sigma_angle", n.angle),
            ("sigma_velocity", n.velocity),
            ("sigma_rate", n.rate),
        ] {
            for part in &noisy {
                out.push(system.parameter_override(part, name, &real(level * sigma))?);
            }
        }
        let seed = design::noise_seed(file, spec).to_string();
        out.push(system.parameter_override(Role::Sensor.component(), "noise_seed", &seed)?);
    }
    Ok(out)
}

/// The plant's disturbance inputs of `gust` on its body (y, z).
pub fn gust_inputs(gust: &Gust) -> [&'static str; 2] {
    let [load_y, load_z, quadrotor_y, quadrotor_z] = PLANT_DISTURBANCES;
    match gust.body {
        GustBody::Load => [load_y, load_z],
        GustBody::Quadrotor => [quadrotor_y, quadrotor_z],
    }
}

/// The load's distance from the reference's last point at the end of the run.
fn goal_distance(prepared: &Prepared, r: &SimulationResult) -> Result<f64, ExperimentError> {
    let last = prepared
        .table
        .reference
        .states
        .last()
        .copied()
        .unwrap_or_default();
    let y = column(r, &Role::Plant.column("y_L"))?;
    let z = column(r, &Role::Plant.column("z_L"))?;
    match (y.last(), z.last()) {
        (Some(y), Some(z)) => Ok((y - last[idx::Y_L]).hypot(z - last[idx::Z_L])),
        _ => Err(ExperimentError::MissingColumn {
            column: Role::Plant.column("y_L"),
        }),
    }
}

/// Whether `m` (with the final distance `goal`) meets `success`.
pub fn succeeded(success: &Success, m: &Metrics, goal: f64) -> bool {
    let clear = m
        .clearance_by_body
        .is_none_or(|c| c.iter().all(|&d| d > success.min_clearance));
    m.completed && goal <= success.goal_tolerance && clear && m.slack_time <= success.max_slack_time
}

/// How every run of the sweep is stepped: Gauss-Seidel (the controller first) at the file's
/// step, from the reference's start until `after_reference` past its end.
pub fn run_options(file: &SweepFile, prepared: &Prepared) -> SystemOptions {
    let reference = &prepared.table.reference;
    SystemOptions {
        start_time: Some(reference.start_time()),
        stop_time: Some(reference.end_time() + file.after_reference),
        step: Some(file.step),
        stepping: Stepping::GaussSeidel,
        debug_logging: false,
        stream_to: None,
    }
}

/// Every closed-loop package of a sweep opened once (unpacked, its libraries loaded): what
/// one thread flies its runs with.
pub struct Systems(Vec<(LoopKey, System)>);

impl Systems {
    pub fn open(prepared: &Prepared) -> Result<Systems, ExperimentError> {
        prepared
            .packages
            .iter()
            .map(|(c, path)| {
                System::open(path)
                    .map(|s| (*c, s))
                    .map_err(|e| ExperimentError::Simulation {
                        path: path.clone(),
                        message: e.to_string(),
                    })
            })
            .collect::<Result<_, _>>()
            .map(Systems)
    }

    /// Flies `specs` one after the other in one session per controller (instantiated at its
    /// first run, reset between runs), handing each outcome and its slot to `done`.
    pub fn fly<'r>(
        &self,
        file: &SweepFile,
        prepared: &Prepared,
        specs: impl Iterator<Item = (usize, &'r RunSpec)>,
        mut done: impl FnMut(usize, RunOutcome),
    ) -> Result<(), ExperimentError> {
        let options = run_options(file, prepared);
        // Each controller's session is made when its first run comes.
        let mut sessions: Vec<Option<Session<'_>>> = self.0.iter().map(|_| None).collect();
        for (slot, spec) in specs {
            let key = (spec.controller, spec.estimation);
            let Some(k) = self.0.iter().position(|(c, _)| *c == key) else {
                return Err(ExperimentError::Simulation {
                    path: PathBuf::from(spec.controller.name()),
                    message: format!(
                        "run {} asks for a controller the sweep has no package of",
                        spec.index
                    ),
                });
            };
            let (key, system) = &self.0[k];
            let session = match &mut sessions[k] {
                Some(session) => session,
                empty => empty.insert(system.session(false).map_err(|e| {
                    ExperimentError::Simulation {
                        path: prepared.package(*key).to_path_buf(),
                        message: e.to_string(),
                    }
                })?),
            };
            done(
                slot,
                fly_one(system, session, prepared, file, spec, &options),
            );
        }
        Ok(())
    }
}

/// Flies every run of `runs` on `threads` threads (at least 1); rows in run order.
pub fn execute(
    file: &SweepFile,
    prepared: &Prepared,
    runs: &[RunSpec],
    threads: usize,
    progress: Progress<'_>,
) -> Result<Vec<RunOutcome>, ExperimentError> {
    let next = AtomicUsize::new(0);
    let done = AtomicUsize::new(0);
    let rows: Mutex<Vec<Option<RunOutcome>>> = Mutex::new(vec![None; runs.len()]);
    let started = Instant::now();
    let last_report = Mutex::new(Instant::now());
    let failure: Mutex<Option<ExperimentError>> = Mutex::new(None);
    let threads = threads.clamp(1, runs.len().max(1));
    std::thread::scope(|scope| {
        for _ in 0..threads {
            scope.spawn(|| {
                let flown = Systems::open(prepared).and_then(|systems| {
                    let handed_out = std::iter::from_fn(|| {
                        let i = next.fetch_add(1, Ordering::Relaxed);
                        runs.get(i).map(|spec| (i, spec))
                    });
                    systems.fly(file, prepared, handed_out, |i, outcome| {
                        rows.lock().unwrap_or_else(|e| e.into_inner())[i] = Some(outcome);
                        let finished = done.fetch_add(1, Ordering::Relaxed) + 1;
                        report(progress, &last_report, started, finished, runs.len());
                    })
                });
                if let Err(e) = flown {
                    failure
                        .lock()
                        .unwrap_or_else(|e| e.into_inner())
                        .get_or_insert(e);
                }
            });
        }
    });
    if let Some(e) = failure.into_inner().unwrap_or_else(|e| e.into_inner()) {
        return Err(e);
    }
    let rows = rows.into_inner().unwrap_or_else(|e| e.into_inner());
    // Every run was handed out once and every flown one stored: a hole is a bug, not a row
    // to leave out.
    rows.into_iter()
        .enumerate()
        .map(|(i, row)| {
            row.ok_or_else(|| ExperimentError::Simulation {
                path: PathBuf::from(runs[i].controller.name()),
                message: format!("run {} was never flown", runs[i].index),
            })
        })
        .collect()
}

/// A plant input as a function of time (a gust's force component).
type Signal = Box<dyn Fn(f64) -> f64 + Sync>;

/// One run in `session` (of `system`).
fn fly_one(
    system: &System,
    session: &mut Session<'_>,
    prepared: &Prepared,
    file: &SweepFile,
    spec: &RunSpec,
    options: &SystemOptions,
) -> RunOutcome {
    let t0 = Instant::now();
    let flown = (|| {
        let overrides = overrides(system, prepared, file, spec).map_err(|e| e.to_string())?;
        let start = prepared.table.reference.start_time();
        let (amplitude, at) = (
            spec.value(Quantity::GustAmplitude),
            spec.value(Quantity::GustTime),
        );
        // The gust's force along y and z, and the plant inputs they drive.
        let forces: Vec<(&str, Signal)> = match file.gust {
            None => Vec::new(),
            Some(gust) => gust_inputs(&gust)
                .into_iter()
                .zip(gust.unit())
                .map(|(name, u)| {
                    let force = move |t: f64| u * gust.magnitude(amplitude, at, t - start);
                    (name, Box::new(force) as Signal)
                })
                .collect(),
        };
        let drives = forces
            .iter()
            .map(|(name, f)| system.drive(Role::Plant.component(), name, f.as_ref()))
            .collect::<Result<Vec<_>, _>>()
            .map_err(|e| e.to_string())?;
        let result = session
            .simulate_driven(options, &overrides, &drives)
            .map_err(|e| e.to_string())?;
        let sc = &prepared.scenario;
        let f_max = sc.bounds.f_max * spec.value(Quantity::RotorLimitFactor);
        let m =
            metrics(sc, &result, (sc.bounds.f_min, f_max), file.step).map_err(|e| e.to_string())?;
        let goal = goal_distance(prepared, &result).map_err(|e| e.to_string())?;
        let trace = estimate_errors(&result, "y_L", "z_L").map_err(|e| e.to_string())?;
        Ok(((m, goal), trace))
    })();
    let (flown, estimate_error) = match flown {
        Ok((flown, trace)) => (Ok(flown), trace),
        Err(e) => (Err(e), None),
    };
    let success = match &flown {
        Ok((m, goal)) => succeeded(&file.success, m, *goal),
        Err(_) => false,
    };
    RunOutcome {
        spec: spec.clone(),
        flown,
        success,
        seconds: t0.elapsed().as_secs_f64(),
        estimate_error,
    }
}

/// A progress line at most every second: runs done, rate, time left.
fn report(
    progress: Progress<'_>,
    last: &Mutex<Instant>,
    started: Instant,
    done: usize,
    total: usize,
) {
    let mut last = last.lock().unwrap_or_else(|e| e.into_inner());
    if done < total && last.elapsed().as_secs_f64() < 1.0 {
        return;
    }
    *last = Instant::now();
    let elapsed = started.elapsed().as_secs_f64();
    let rate = done as f64 / elapsed.max(1e-9);
    let left = (total - done) as f64 / rate.max(1e-9);
    progress(&format!(
        "{done}/{total} runs ({:.0} %), {rate:.1} runs/s, about {left:.0} s left",
        100.0 * done as f64 / total as f64
    ));
}
