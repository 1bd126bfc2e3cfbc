//! How a system is run ([`SystemOptions`], [`Stepping`]) and what a timed run measured
//! ([`Timing`]).

use std::time::Duration;

/// How the components exchange values within a communication step.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Stepping {
    /// All components step from the values of the previous step (fmpy's `simulate_ssp`).
    #[default]
    Jacobi,
    /// Components step one after the other in connection order, each seeing the outputs of
    /// those before it at the end of the step.
    GaussSeidel,
}

/// What to simulate; `None` fields take the SSD's values, else fmpy's defaults.
#[derive(Clone, Debug, Default)]
pub struct SystemOptions {
    /// Default: DefaultExperiment startTime, else 0.
    pub start_time: Option<f64>,
    /// Default: DefaultExperiment stopTime, else 1 (fmpy's default).
    pub stop_time: Option<f64>,
    /// Default: the system's FixedStepMaster stepSize, else stop * 1e-2 (fmpy's default).
    pub step: Option<f64>,
    pub stepping: Stepping,
    /// `loggingOn` of fmi2Instantiate.
    pub debug_logging: bool,
    /// Write each row to this CSV file as it is recorded instead of keeping the rows in
    /// memory (see [`crate::single::SimulateOptions::stream_to`]).
    pub stream_to: Option<std::path::PathBuf>,
}

/// Time spent in the stepping loop and inside FMU calls (from
/// [`crate::system::System::simulate_timed`]).
#[derive(Clone, Copy, Debug, Default)]
pub struct Timing {
    /// Communication steps done.
    pub steps: u64,
    /// Wall time of the stepping loop (all steps, rows included).
    pub loop_time: Duration,
    /// Time inside fmi2Set*/fmi2DoStep/fmi2Get* during the loop.
    pub fmu_time: Duration,
    /// Wall time of instantiation and initialization of all components.
    pub init_time: Duration,
}

impl Timing {
    /// (loop time - FMU time) / steps.
    pub fn overhead_per_step(&self) -> Duration {
        if self.steps == 0 {
            return Duration::ZERO;
        }
        self.loop_time.saturating_sub(self.fmu_time) / self.steps as u32
    }
}
