//! Closed loops in-process on a plan: the physics core's hybrid plant, the sensor, the
//! estimator and the trackers of `quadload-control` (no FMI), each controller flying on the
//! truth, on the raw readings (what the trackers' measurement noise does today) and on the
//! estimate, over seeds; prints the estimator's error and consistency and the flights' RMS
//! tracking and goal errors, against the noise-free flight.
//!
//! ```sh
//! quadload plan scenarios/window.toml --out out/plans/window
//! cargo run --release -p quadload-estimation --example window_flights -- \
//!     out/plans/window/reference.csv out/plans/window/corridor.csv \
//!     [--level 1] [--seeds 10] [--after 2] [--gust 0.3 --gust-time 1.0] \
//!     [--tracker-observer] [--estimated-forces]
//! ```
//!
//! `--tracker-observer` keeps the trackers' own force observer (`offset_free`) on whatever
//! they fly on; by default it is off, the estimator being the one home of the forces.
//! `--estimated-forces` gives the trackers the estimator's force on the load and mass error
//! as their disturbance when they fly on the estimate. A gust is `1 - cos` on the load along
//! `+y`, 0.5 s long, as `scenarios/sweeps/disturbances.toml`'s.

use std::path::Path;

use nalgebra::{SMatrix, SVector, Vector2};
use quadload_control::mpc::Mpc;
use quadload_control::offset_free::LoadForceObserver;
use quadload_control::{Disturbance, Schedule, TrackerSettings};
use quadload_estimation::model::LOAD_CHANNELS;
use quadload_estimation::{Estimator, FilterSettings, Reading, Sensor, SensorSettings};
use quadload_physics::integrator::Settings;
use quadload_physics::taut::Forces;
use quadload_physics::{HybridPlant, Params};
use quadload_reference::corridor::Corridor;
use quadload_reference::Reference;

#[derive(Clone, Copy, PartialEq, Debug)]
enum Feed {
    Truth,
    Raw,
    Estimate,
}

struct Options {
    level: f64,
    seeds: i32,
    after: f64,
    gust: f64,
    gust_time: f64,
    tracker_observer: bool,
    estimated_forces: bool,
}

#[derive(Default)]
struct Outcome {
    rms_tracking: f64,
    goal_error: f64,
    rms_estimate: f64,
    state_rms: [f64; 8],
    mean_nees: f64,
    mean_nis: f64,
    nis_dof: f64,
    slack_samples: usize,
    refused: bool,
}

fn truth_channels(plant: &HybridPlant) -> Vec<f64> {
    let x = plant.state();
    let (q, v) = (plant.quad_position(), plant.quad_velocity());
    let mut c: Vec<f64> = x.iter().copied().collect();
    c.extend([q[0], q[1], v[0], v[1]]);
    c
}

fn gust_at(o: &Options, t: f64) -> f64 {
    let s = t - o.gust_time;
    if (0.0..0.5).contains(&s) {
        0.5 * o.gust * (1.0 - (std::f64::consts::TAU * s / 0.5).cos())
    } else {
        0.0
    }
}

fn fly(
    schedule: &Schedule,
    horizon: Option<usize>,
    feed: Feed,
    sensor: SensorSettings,
    o: &Options,
    steps: usize,
) -> Outcome {
    let settings: &TrackerSettings = &schedule.settings;
    let dt = settings.dt;
    let mut plant = HybridPlant::new(
        settings.params,
        schedule.x[0],
        schedule.t0,
        Settings::with_tolerance(1e-8),
    );
    let mut sensor_model = Sensor::new(sensor, &LOAD_CHANNELS);
    let filter = FilterSettings {
        sensor,
        ..FilterSettings::default()
    };
    let mut estimator = Estimator::new(settings.params, filter).expect("valid settings");
    let mut mpc = horizon.map(Mpc::<8, 2>::new);
    let mut observer = LoadForceObserver::<8, 2>::default();
    let mut out = Outcome::default();
    let (mut tracking, mut nees, mut nis, mut dof) = (0.0, 0.0, 0.0, 0.0);
    for j in 0..steps {
        plant.set_forces(Forces::new(gust_at(o, j as f64 * dt), 0.0, 0.0, 0.0));
        let x = plant.state();
        let reading: Reading = sensor_model.take(&truth_channels(&plant)).clone();
        let estimate = estimator.sample(&reading).clone();
        let x_hat = SVector::<f64, 8>::from_fn(|i, _| estimate.state[i]);
        let measured = match feed {
            Feed::Truth => x,
            Feed::Raw => SVector::<f64, 8>::from_fn(|i, _| reading.values[i]),
            Feed::Estimate => x_hat,
        };
        let disturbance = if o.estimated_forces && feed == Feed::Estimate {
            Disturbance {
                force: Vector2::new(estimate.forces[0], estimate.forces[1]),
                mass_error: estimate.mass_error,
            }
        } else {
            observer.disturbance(schedule, j, &measured)
        };
        let u = match &mut mpc {
            Some(mpc) => mpc.command_to(schedule, j, &measured, &disturbance).u,
            None => schedule.lqr_to(j, &measured, &disturbance.moving_target(schedule, j)),
        };
        observer.applied(j, &measured, &u);
        estimator.applied(u.as_slice());
        let r = schedule.tracked_reference(j);
        tracking += (x[0] - r[0]).powi(2) + (x[1] - r[1]).powi(2);
        for (i, v) in out.state_rms.iter_mut().enumerate() {
            *v += (x_hat[i] - x[i]).powi(2);
        }
        if let Some(f) = &estimator.filter {
            let p = SMatrix::<f64, 8, 8>::from_fn(|a, b| f.p[(a, b)]);
            let e = x_hat - x;
            if let Some(inverse) = p.try_inverse() {
                nees += (e.transpose() * inverse * e)[0];
            }
        }
        nis += estimate.update.nis;
        dof += f64::from(estimate.update.taken);
        out.slack_samples += usize::from(plant.is_slack());
        if let Err(e) = plant.advance(&u, dt) {
            eprintln!("the plant refused a step: {e}");
            out.refused = true;
            break;
        }
    }
    let n = steps as f64;
    out.rms_tracking = (tracking / n).sqrt();
    out.rms_estimate = ((out.state_rms[0] + out.state_rms[1]) / n).sqrt();
    for v in out.state_rms.iter_mut() {
        *v = (*v / n).sqrt();
    }
    (out.mean_nees, out.mean_nis, out.nis_dof) = (nees / n, nis / n, dof / n);
    let x = plant.state();
    let goal = schedule.tracked_reference(schedule.len() - 1);
    out.goal_error = (x[0] - goal[0]).hypot(x[1] - goal[1]);
    out
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let value = |flag: &str, default: f64| {
        args.iter()
            .position(|a| a == flag)
            .and_then(|i| args.get(i + 1))
            .map_or(default, |v| {
                v.parse().unwrap_or_else(|_| panic!("{flag}: a number"))
            })
    };
    let o = Options {
        level: value("--level", 1.0),
        seeds: value("--seeds", 10.0) as i32,
        after: value("--after", 2.0),
        gust: value("--gust", 0.0),
        gust_time: value("--gust-time", 1.0),
        tracker_observer: args.iter().any(|a| a == "--tracker-observer"),
        estimated_forces: args.iter().any(|a| a == "--estimated-forces"),
    };
    let (Some(reference_path), Some(corridor_path)) = (args.first(), args.get(1)) else {
        eprintln!("usage: window_flights REFERENCE.csv CORRIDOR.csv [options]");
        std::process::exit(2);
    };
    let reference = Reference::<8, 2>::load_for::<Params>(Path::new(reference_path))
        .unwrap_or_else(|e| panic!("{reference_path}: {e}"));
    let corridor =
        Corridor::load(Path::new(corridor_path)).unwrap_or_else(|e| panic!("{corridor_path}: {e}"));
    let settings = TrackerSettings {
        offset_free: o.tracker_observer,
        ..TrackerSettings::default()
    };
    let lqr = Schedule::new(&reference, settings.clone()).expect("the LQR's schedule");
    let mpc = Schedule::with_corridor(&reference, settings, Some(&corridor)).expect("the MPC's");
    let steps = ((reference.end_time() - reference.start_time() + o.after) / 0.01).round() as usize;
    println!(
        "noise level {} ({} seeds), gust {} N at {} s, tracker observer {}, estimated forces to the trackers {}",
        o.level, o.seeds, o.gust, o.gust_time, o.tracker_observer, o.estimated_forces
    );
    for (name, schedule, horizon) in [("LQR", &lqr, None), ("MPC", &mpc, Some(20))] {
        let quiet = Options { gust: 0.0, ..o };
        let clean = fly(
            schedule,
            horizon,
            Feed::Truth,
            SensorSettings::default(),
            &quiet,
            steps,
        );
        println!(
            "{name}, noise-free, no gust: RMS tracking {:.5} m, goal error {:.5} m",
            clean.rms_tracking, clean.goal_error
        );
        for feed in [Feed::Truth, Feed::Raw, Feed::Estimate] {
            let runs: Vec<Outcome> = (0..o.seeds)
                .map(|seed| {
                    let sensor = SensorSettings {
                        seed,
                        ..SensorSettings::noise_level(o.level)
                    };
                    fly(schedule, horizon, feed, sensor, &o, steps)
                })
                .collect();
            let n = runs.len() as f64;
            let mean = |f: &dyn Fn(&Outcome) -> f64| runs.iter().map(f).sum::<f64>() / n;
            let max = |f: &dyn Fn(&Outcome) -> f64| runs.iter().map(f).fold(0.0, f64::max);
            println!(
                "{name} on {feed:?}: RMS tracking mean {:.5} max {:.5} m ({:+.0} % of noise-free), goal error mean {:.5} max {:.5} m, slack samples {}, refusals {}",
                mean(&|r| r.rms_tracking),
                max(&|r| r.rms_tracking),
                100.0 * (mean(&|r| r.rms_tracking) / clean.rms_tracking - 1.0),
                mean(&|r| r.goal_error),
                max(&|r| r.goal_error),
                runs.iter().map(|r| r.slack_samples).sum::<usize>(),
                runs.iter().filter(|r| r.refused).count(),
            );
            let per: Vec<String> = (0..8)
                .map(|i| format!("{:.4}", mean(&|r| r.state_rms[i])))
                .collect();
            println!(
                "    estimator: RMS position error mean {:.5} max {:.5} m; NEES {:.2} (8 states), NIS {:.2} over {:.2} channels; RMS error per state {}",
                mean(&|r| r.rms_estimate),
                max(&|r| r.rms_estimate),
                mean(&|r| r.mean_nees),
                mean(&|r| r.mean_nis),
                mean(&|r| r.nis_dof),
                per.join(" ")
            );
        }
    }
}
