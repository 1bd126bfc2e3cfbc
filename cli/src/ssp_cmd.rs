//! `quadload ssp`: the closed loop plant + controller as an SSP 1.0 package.
//!
//! `quadload ssp --controller lqr|mpc --reference reference.csv --out DIR [--plant-m-L M]
//! [--f-min F] [--f-max F] [--rigid-rod] [--record-qp-time] [--estimation estimate|readings|truth]
//! [--sensor-period S] [--ssp-version 1|2]` writes `DIR/QuadLoadLqr.ssp` (or `QuadLoadMpc.ssp`):
//! `SystemStructure.ssd` and, under `resources/`, every part's FMU, the controller's with the
//! reference embedded in its resources. By default the loop is plant -> `sensor`
//! (QuadLoadSensor) -> `estimator` (QuadLoadEstimator) -> `controller` -> plant, wired by
//! name (`experiment/src/closed_loop/`): the sensor reads the plant's outputs, the estimator
//! the readings and the controller's `F1`, `F2`, the controller the estimate `*_est` under
//! its inputs' names; connections listed sensor's, estimator's, controller's, plant's, so
//! that Gauss-Seidel steps them in that order (no delay). `--estimation truth` gives the
//! loop plant + controller of before (connections controller `F1`, `F2` -> plant inputs
//! first, plant `y_L .. dphi_Q` -> controller inputs of the same names). The plant also
//! exposes `y_Q z_Q T cable_slack`, the controller `y_L_ref z_L_ref tracking_error`, the
//! estimator `nis` as (unconnected) output connectors, so that they are recorded. Parameter
//! values (inline ParameterBindings): the plant's load mass `m_L` and its
//! initial state (the reference's first row), the controller's `F_min` and `F_max`.
//! DefaultExperiment: start at the reference's start, stop 2 s after its end. `--rigid-rod`
//! adds the plant's Boolean `rigid_rod = true` to its binding (rod scenarios),
//! `--record-qp-time` the MPC's `qp_solve_time` output connector (ignored for the LQR),
//! `--variant paper|ours` the controller parameters of the paper's controller or ours
//! ([`Variant`]); without them the SSD is unchanged. `--ssp-version 2` writes SSP 2.0 over
//! the parts' FMI 3.0 archives (the same libraries; our master runs it, fmpy's
//! `simulate_ssp` only SSP 1.0). The package itself:
//! [`quadload_experiment::closed_loop`].

use std::path::PathBuf;

use quadload_master::ssd_write::SspVersion;
use quadload_physics::Link;

use quadload_experiment::closed_loop::{
    ClosedLoop, Controller, Estimation, ReferenceTable, Variant, QP_SOLVE_TIME,
};
use quadload_experiment::package::library_search_dirs;

use crate::error::CliError;

/// Arguments of `quadload ssp`.
#[derive(clap::Args, Debug, Clone)]
pub struct SspArgs {
    /// The tracking controller: lqr (LqrTracker.fmu) or mpc (MpcTracker.fmu).
    #[arg(long, value_enum)]
    pub controller: Controller,
    /// Reference table (reference.csv of `quadload plan`), embedded in the controller FMU.
    #[arg(long)]
    pub reference: PathBuf,
    /// Folder to write the .ssp into (created if missing).
    #[arg(long, default_value = "out/ssp")]
    pub out: PathBuf,
    /// The plant's load mass in kg (default: the plant's own, 0.08).
    #[arg(long = "plant-m-L", allow_negative_numbers = true)]
    pub plant_m_l: Option<f64>,
    /// The controller's upper rotor thrust limit in N (default: the controller's own).
    #[arg(long, allow_negative_numbers = true)]
    pub f_max: Option<f64>,
    /// The controller's lower rotor thrust limit in N (default: the controller's own).
    #[arg(long, allow_negative_numbers = true)]
    pub f_min: Option<f64>,
    /// Folder holding the compiled FMU libraries (default: next to this executable).
    #[arg(long)]
    pub lib_dir: Option<PathBuf>,
    /// Set the plant's `rigid_rod = true` (a rod instead of a cable; default: the plant's own,
    /// a cable, and no binding is written).
    #[arg(long)]
    pub rigid_rod: bool,
    /// Also record the MPC's `qp_solve_time` (an extra unconnected output connector; ignored
    /// for the LQR).
    #[arg(long)]
    pub record_qp_time: bool,
    /// Bind the controller's parameters of the paper's controller (per-rotor clipping, no
    /// force estimate, the LQR's per-point gains) or of ours (the moment first, offset-free
    /// tracking, the LQR's time-varying gains); default: the FMU's own start values, nothing
    /// bound.
    #[arg(long, value_enum)]
    pub variant: Option<Variant>,
    /// What the tracker flies on: the estimator's estimate (plant -> sensor -> estimator ->
    /// tracker), the sensor's readings (plant -> sensor -> tracker) or the plant's true state
    /// (plant -> tracker, the loop before the sensor and the estimator).
    #[arg(long, value_enum, default_value_t = Estimation::Estimate)]
    pub estimation: Estimation,
    /// The sensor's and the estimator's sample period in s (default: the tracker's).
    #[arg(long)]
    pub sensor_period: Option<f64>,
    /// The package's SSP version: 1 (SSP 1.0 over the FMI 2.0 archives, what fmpy's
    /// `simulate_ssp` runs) or 2 (SSP 2.0 over the FMI 3.0 archives of the same libraries).
    #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u8).range(1..=2))]
    pub ssp_version: u8,
}

/// The closed loop the arguments describe.
pub fn closed_loop(args: &SspArgs) -> Result<ClosedLoop, CliError> {
    let reference = ReferenceTable::load(&args.reference)?;
    let mut closed_loop = ClosedLoop::new(args.controller, reference);
    if let Some(m) = args.plant_m_l {
        closed_loop.plant_m_l = Some(m);
    }
    if let Some(f) = args.f_max {
        closed_loop.f_max = f;
    }
    if let Some(f) = args.f_min {
        closed_loop.f_min = f;
    }
    if args.rigid_rod {
        closed_loop.link = Link::RigidRod;
    }
    closed_loop.variant = args.variant;
    closed_loop.estimation = args.estimation;
    closed_loop.sensor_period = args.sensor_period;
    closed_loop.ssp_version = match args.ssp_version {
        2 => SspVersion::V2,
        _ => SspVersion::V1,
    };
    if args.record_qp_time && args.controller == Controller::Mpc {
        closed_loop.extra_outputs.push(QP_SOLVE_TIME.to_string());
    }
    closed_loop.validate()?;
    Ok(closed_loop)
}

/// Runs `quadload ssp`; returns the path written.
pub fn run(args: &SspArgs) -> Result<PathBuf, CliError> {
    let closed_loop = closed_loop(args)?;
    Ok(closed_loop.write_ssp(&args.out, &library_search_dirs(args.lib_dir.as_deref()))?)
}
