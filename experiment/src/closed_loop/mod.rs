//! A closed loop as a value: which controller, the reference it tracks, the plant's and the
//! controller's parameters, the link, and what is recorded ([`ClosedLoop`]). It writes the
//! SSP 1.0 package that `quadload ssp` ships, the demo flies and the sweeps fly many times.
//!
//! Layout: [`rig`] holds each vehicle's loop as data (its FMUs, what sits between plant and
//! tracker, what is recorded); [`wiring`] turns a loop's parts into connections and
//! connectors, once for every loop; [`ssd`] writes them as SSP; [`variant`] holds the
//! paper's controllers and ours as parameter values; [`reference_table`] the reference the
//! trackers embed.
//!
//! What must hold:
//! - the loop is described once: the parts come from the rig ([`Rig::parts`]), the
//!   connections from their model descriptions by name ([`wiring`]), the parameter values
//!   from this module ([`ClosedLoop::bindings`]); the SSD and the in-process code that
//!   drives and reads flown loops (named by [`Role::component`]) use that description;
//! - the tracker's connections come first, so that Gauss-Seidel (connection order) steps
//!   the tracker first and its command reaches the plant without delay;
//! - the plant starts at the reference's first knot (every state of the vehicle bound);
//! - a value bound in the package lies in the range its FMU declares, and every bound name
//!   is a variable of its FMU, or [`ClosedLoop::validate`] and
//!   [`ClosedLoop::system_structure`] refuse it, naming the option or the variable: never a
//!   package the master would refuse at t = 0;
//! - the reference is parsed once ([`ReferenceTable`]) and written once, into the tracker
//!   FMU's resources, as the same text.

pub mod reference_table;
pub mod rig;
pub mod ssd;
pub mod variant;
pub mod wiring;

use std::path::{Path, PathBuf};

use quadload_master::ssd_write::SspVersion;
use quadload_physics::Link;

use crate::error::ExperimentError;
use crate::package::{self, FmuSpec};
pub use reference_table::{ReferenceTable, CORRIDOR_FILE};
use rig::{real_start, LIMIT_NAMES, SAMPLE_PERIOD};
pub use rig::{
    Controller, Estimation, Rig, RigVehicle, ESTIMATOR_RECORDED, LOAD_ESTIMATES, LOAD_READINGS,
    LOAD_RIG, PLANT_DISTURBANCES, PLANT_RECORDED, QP_SOLVE_TIME, QUADROTOR_ESTIMATES,
    QUADROTOR_READINGS, QUADROTOR_RIG,
};
pub use variant::{Bound, Variant};
pub use wiring::{LoopSpec, Part, Role, Wiring};

/// A closed loop to package, of the vehicle whose reference it tracks (by default the load
/// vehicle).
#[derive(Clone, Debug)]
pub struct ClosedLoop<const NX: usize = 8, const NU: usize = 2> {
    pub controller: Controller,
    pub reference: ReferenceTable<NX, NU>,
    /// The plant's load mass (kg), bound when given (only a plant with a load has one); the
    /// controllers' model keeps its own.
    pub plant_m_l: Option<f64>,
    /// The controller's rotor thrust limits (N).
    pub f_min: f64,
    pub f_max: f64,
    /// The plant's link; a rigid rod binds `rigid_rod = true`, a cable binds nothing.
    pub link: Link,
    /// Further controller outputs to record (e.g. the MPC's `qp_solve_time`); each must be an
    /// output of the controller's model description.
    pub extra_outputs: Vec<String>,
    /// Plant inputs that no connection drives, declared as connectors so that the master
    /// can drive them (a sweep's disturbance forces, `F_Ly`...); each must be an input of
    /// the plant that the controller does not command.
    pub free_inputs: Vec<String>,
    /// The paper's controller or ours (their parameters bound); `None`: the FMU's own start
    /// values, and nothing bound.
    pub variant: Option<Variant>,
    /// What the tracker flies on (by default the estimator's estimate).
    pub estimation: Estimation,
    /// The sensor's (and the estimator's) sample period (s); `None`: the tracker's.
    pub sensor_period: Option<f64>,
    /// The package's SSP version: 1.0 with the FMI 2.0 archives (the default, what fmpy's
    /// `simulate_ssp` runs), or 2.0 with the FMI 3.0 archives of the same libraries.
    pub ssp_version: SspVersion,
}

/// Start time of the closed loop's DefaultExperiment, and the time flown past the
/// reference's end.
pub const AFTER_REFERENCE: f64 = 2.0;

impl<const NX: usize, const NU: usize> ClosedLoop<NX, NU> {
    /// The closed loop with the plant's and the controller's own defaults (load mass when
    /// the plant has a load, thrust limits, a cable) and nothing extra recorded; the rig is
    /// the reference's vehicle's.
    pub fn new(controller: Controller, reference: ReferenceTable<NX, NU>) -> Self {
        let rig = reference.rig;
        // The declared starts exist (the descriptions are the crate's own; a test checks
        // them); a missing one would be refused by `validate` as non-finite.
        let start = |model, name| real_start(model, name).unwrap_or(f64::NAN);
        let tracker = rig.controller(controller).model;
        Self {
            controller,
            plant_m_l: rig.load_mass.map(|name| start(rig.plant.model, name)),
            f_min: start(tracker, LIMIT_NAMES.0),
            f_max: start(tracker, LIMIT_NAMES.1),
            reference,
            link: Link::Cable,
            extra_outputs: Vec::new(),
            free_inputs: Vec::new(),
            variant: None,
            estimation: Estimation::default(),
            sensor_period: None,
            ssp_version: SspVersion::V1,
        }
    }

    /// The vehicle's closed loop.
    pub fn rig(&self) -> &'static Rig {
        self.reference.rig
    }

    /// The controller's FMU.
    pub fn controller_fmu(&self) -> &'static FmuSpec {
        self.rig().controller(self.controller)
    }

    /// Checks the values a user gave; the message names the option.
    pub fn validate(&self) -> Result<(), ExperimentError> {
        let bad = |option, value: f64, expected: &str| ExperimentError::BadOption {
            option,
            value: value.to_string(),
            expected: expected.to_string(),
        };
        let rig = self.rig();
        let plant = rig.plant.model;
        let tracker = self.controller_fmu().model;
        let mut bound = vec![
            ("--f-min", tracker, LIMIT_NAMES.0, self.f_min),
            ("--f-max", tracker, LIMIT_NAMES.1, self.f_max),
        ];
        if let Some(m) = self.plant_m_l {
            let Some(name) = rig.load_mass else {
                return Err(bad(
                    "--plant-m-L",
                    m,
                    &format!("does not apply: {} has no load", plant.model_identifier),
                ));
            };
            if !m.is_finite() || m <= 0.0 {
                return Err(bad("--plant-m-L", m, "must be positive and finite"));
            }
            bound.push(("--plant-m-L", plant, name, m));
        }
        if self.link == Link::RigidRod && rig.rigid_rod.is_none() {
            return Err(ExperimentError::NotApplicable {
                option: "--rigid-rod",
                reason: "applies to a plant with a load only",
            });
        }
        for (option, value) in [("--f-max", self.f_max), ("--f-min", self.f_min)] {
            if !value.is_finite() {
                return Err(bad(option, value, "must be finite"));
            }
        }
        if let Some(period) = self.sensor_period {
            if !period.is_finite() || period <= 0.0 {
                return Err(bad(
                    "--sensor-period",
                    period,
                    "must be positive and finite",
                ));
            }
            if self.estimation.has_sensor() {
                for part in rig.between.iter().chain(rig.readings) {
                    bound.push(("--sensor-period", part.fmu.model, SAMPLE_PERIOD, period));
                }
            }
        }
        // The values bound in the package must lie in the ranges the FMUs declare, or the
        // package fails at t = 0 when the FMU refuses them.
        for (option, model, name, value) in bound {
            if let Some(variable) = model.variable_by_name(name) {
                let below = variable.min.is_some_and(|min| value < min);
                let above = variable.max.is_some_and(|max| value > max);
                if below || above {
                    let range = match (variable.min, variable.max) {
                        (Some(min), Some(max)) => format!("in [{min}, {max}]"),
                        (Some(min), None) => format!(">= {min}"),
                        (None, Some(max)) => format!("<= {max}"),
                        (None, None) => String::new(),
                    };
                    return Err(bad(
                        option,
                        value,
                        &format!(
                            "must be {range}, the range {}'s {name} declares",
                            model.model_identifier
                        ),
                    ));
                }
            }
        }
        if self.f_max <= self.f_min {
            return Err(bad(
                "--f-max",
                self.f_max,
                &format!("must exceed --f-min {}", self.f_min),
            ));
        }
        Ok(())
    }

    /// The system's name (`QuadLoadLqr`), the stem of the `.ssp` file.
    pub fn system_name(&self) -> &'static str {
        self.rig().system_name(self.controller)
    }

    /// The loop's parts and what this loop adds to them (see [`wiring`]).
    pub fn loop_spec(&self) -> LoopSpec {
        LoopSpec {
            parts: self.rig().parts(self.controller, self.estimation),
            extra_recorded: self
                .extra_outputs
                .iter()
                .map(|name| (Role::Tracker, name.clone()))
                .collect(),
            free_inputs: self
                .free_inputs
                .iter()
                .map(|name| (Role::Plant, name.clone()))
                .collect(),
        }
    }

    /// Each part's parameter values, in the parts' order: the plant's load mass (when
    /// given), its initial state (the reference's first knot) and its link; the sensor's and
    /// the estimator's sample period (the tracker's unless set: one sample a communication
    /// step), the estimator's link as the plant's; the tracker's thrust limits and its
    /// variant's parameters. The sensor's noise stays at its FMU's start values (none) unless
    /// a flight overrides it, on the sensor and the estimator alike (the estimator's noise
    /// model takes the sensor's parameter names and start values).
    pub fn bindings(&self, spec: &LoopSpec) -> Result<Vec<Vec<(String, Bound)>>, ExperimentError> {
        let rig = self.rig();
        let x0 = &self.reference.reference.states[0];
        spec.parts
            .iter()
            .map(|part| {
                let mut values = Vec::new();
                match part.role {
                    Role::Plant => {
                        if let (Some(name), Some(m)) = (rig.load_mass, self.plant_m_l) {
                            values.push((name.to_string(), Bound::Real(m)));
                        }
                        for (k, name) in rig.states.iter().enumerate() {
                            values.push((name.to_string(), Bound::Real(x0[k])));
                        }
                        if let (Link::RigidRod, Some(name)) = (self.link, rig.rigid_rod) {
                            values.push((name.to_string(), Bound::Boolean(true)));
                        }
                    }
                    Role::Tracker => {
                        let (f_min, f_max) = LIMIT_NAMES;
                        values.push((f_min.to_string(), Bound::Real(self.f_min)));
                        values.push((f_max.to_string(), Bound::Real(self.f_max)));
                        if let Some(variant) = self.variant {
                            values.extend(variant.bindings(self.controller));
                        }
                    }
                    // A part between that samples (the project's sensors and estimators
                    // do) samples at the tracker's period unless set.
                    Role::Sensor | Role::Estimator
                        if part.fmu.model.variable_by_name(SAMPLE_PERIOD).is_some() =>
                    {
                        let period = match self.sensor_period {
                            Some(period) => period,
                            None => real_start(self.controller_fmu().model, SAMPLE_PERIOD)?,
                        };
                        values.push((SAMPLE_PERIOD.to_string(), Bound::Real(period)));
                        if let (Role::Estimator, Link::RigidRod, Some(name)) =
                            (part.role, self.link, rig.rigid_rod)
                        {
                            values.push((name.to_string(), Bound::Boolean(true)));
                        }
                    }
                    Role::Sensor | Role::Estimator => {}
                }
                // The variants name their parameters once for both vehicles' controllers:
                // each must be one of this part's, or the master would refuse the package.
                let model = part.fmu.model;
                if let Some((name, _)) = values
                    .iter()
                    .find(|(n, _)| model.variable_by_name(n).is_none())
                {
                    return Err(ExperimentError::ModelDescription {
                        model: model.model_identifier.to_string(),
                        message: format!("no parameter {name} to bind"),
                    });
                }
                Ok(values)
            })
            .collect()
    }

    /// The text of `SystemStructure.ssd`.
    pub fn system_structure(&self) -> Result<String, ExperimentError> {
        let spec = self.loop_spec();
        let wiring = spec.wire()?;
        let bindings = self.bindings(&spec)?;
        let tracker = self.controller_fmu().model;
        let reference = &self.reference.reference;
        let info = ssd::SystemInfo {
            name: self.system_name(),
            description: format!(
                "{} tracked by {}",
                self.rig().plant.model.model_identifier,
                tracker.model_identifier
            ),
            start: reference.start_time(),
            stop: reference.end_time() + AFTER_REFERENCE,
            // The communication step is the tracker's sample period.
            step: real_start(tracker, "sample_period")?,
            version: self.ssp_version,
        };
        Ok(ssd::system_structure(&spec, &wiring, &bindings, &info))
    }

    /// Writes `out/<system name>.ssp`: the SSD and, under `resources/`, every part's FMU,
    /// the tracker's with the reference embedded. Returns the path written; on failure
    /// nothing valid-looking is left behind.
    pub fn write_ssp(&self, out: &Path, lib_dirs: &[PathBuf]) -> Result<PathBuf, ExperimentError> {
        self.validate()?;
        let ssd = self.system_structure()?;
        // The FMUs, built into a scratch folder with the project's own packaging.
        let scratch = tempfile::Builder::new()
            .prefix("quadload-ssp")
            .tempdir()
            .map_err(|e| ExperimentError::io(&std::env::temp_dir(), e))?;
        let fmus = self
            .loop_spec()
            .parts
            .iter()
            .map(|part| {
                let embedded = self.reference.resources(part.fmu);
                match self.ssp_version {
                    SspVersion::V1 => {
                        package::write_fmu(part.fmu, lib_dirs, scratch.path(), &embedded)
                    }
                    SspVersion::V2 => crate::package_fmi3::write_fmu3(
                        part.fmu,
                        lib_dirs,
                        scratch.path(),
                        &embedded,
                    ),
                }
            })
            .collect::<Result<Vec<_>, _>>()?;
        std::fs::create_dir_all(out).map_err(|e| ExperimentError::io(out, e))?;
        let name = format!("{}.ssp", self.system_name());
        let target = out.join(&name);
        let partial = out.join(format!(".{name}.partial"));
        let paths: Vec<&Path> = fmus.iter().map(PathBuf::as_path).collect();
        let written = ssd::write_archive(&partial, &ssd, &paths);
        package::commit_partial(written, &partial, target)
    }
}

#[cfg(test)]
mod tests;
