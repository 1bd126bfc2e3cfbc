//! Systems of connected FMUs described by SSP 1.0: a `.ssp` archive (`SystemStructure.ssd`
//! at its root, the FMUs usually under `resources/`) or an extracted `.ssd` next to its files.
//!
//! [`System::open`] reads the description ([`crate::ssd`]), opens every component's FMU and
//! checks, before anything is instantiated, that each connector names a variable of its FMU
//! with the matching causality (and type, when the connector declares one), that every
//! connection goes from an existing component's output connector to an existing component's
//! input connector of the same type (at most one connection per input), and that every
//! parameter value names a settable variable of its component and converts to its type.
//!
//! [`System::simulate`] steps with a fixed communication step, as
//! `fmpy.ssp.simulation.simulate_ssp` does:
//!
//! - every connector value starts at 0.0; each component in turn (in SSD order) is
//!   instantiated (instance name = component name), `fmi2SetupExperiment(no tolerance, start,
//!   no stop time)`, its parameter values set (those settable only in Initialization Mode after
//!   `fmi2EnterInitializationMode`), `fmi2EnterInitializationMode`,
//!   `fmi2ExitInitializationMode`;
//! - `time = start; while time < stop { step; time += h }` (the time is accumulated as fmpy
//!   does); a step in **Jacobi** mode (default): every component gets its inputs from its
//!   input connectors, does `fmi2DoStep(time, h)`, and its outputs are read into its output
//!   connectors; then every connection copies its start connector's value to its end
//!   connector; in **Gauss-Seidel** mode the components step in connection order (the order
//!   in which components first appear in the SSD's connections, start before end, then the
//!   others) and each one's outgoing connections are applied right after its step;
//! - in Gauss-Seidel mode every connection copies the initial outputs before the first step
//!   (Jacobi keeps fmpy's zeros);
//! - a first row with the initial state at the start time, then a row after each step with
//!   the time of the state it holds (fmpy labels it with the step's *start* time and records
//!   no initial row), holding every connector (the system's own, then each component's in SSD
//!   order) named `component.connector`.
//!
//! Unlike fmpy's runner, the parameter values of the SSD's ParameterBindings are applied
//! (fmpy applies only its `parameter_set` argument).
//!
//! Layout: [`structure`] holds the checked system (components, connectors, connections);
//! the checks of `System::open` are one module each, in the order they run:
//! `components` (elements, sources, FMUs, connectors), `connections`, `parameters`;
//! `run` steps a checked system; [`options`] holds what a run is given and measures.

mod components;
mod connections;
pub mod drive;
mod error;
pub mod options;
mod parameters;
mod run;
pub mod session;
pub mod structure;

use std::collections::HashMap;
use std::path::{Path, PathBuf};

use crate::archive;
use crate::error::MasterError;
use crate::result::SimulationResult;
use crate::ssd::{self, SsdDocument};
use crate::system::components::{component_elements, open_components, require_functions};
use crate::system::connections::{bind_connections, connection_elements, unconnected_inputs};
use crate::system::error::ssd_error;
use crate::system::parameters::bind_parameters;

pub use crate::system::options::{Stepping, SystemOptions, Timing};
pub use crate::system::session::{Override, Session};
pub use crate::system::structure::{Component, Connection, Connector, ConnectorKind, System};

/// The largest SystemStructure.ssd read from an archive.
pub const MAX_SSD_BYTES: u64 = 64 << 20;

impl System {
    /// Opens a `.ssp` archive or a `.ssd` file and checks it (see the module documentation).
    pub fn open(path: &Path) -> Result<System, MasterError> {
        System::open_within(path, archive::Limits::default())
    }

    /// As [`System::open`], the package and all its FMUs unpacking within one budget.
    pub fn open_within(path: &Path, limits: archive::Limits) -> Result<System, MasterError> {
        if !path.exists() {
            return Err(ssd_error(path, "the file does not exist"));
        }
        let is_ssd = path
            .extension()
            .is_some_and(|e| e.eq_ignore_ascii_case("ssd"));
        let mut limits = limits;
        let (xml, base, extracted) = if is_ssd {
            let xml = std::fs::read_to_string(path).map_err(|source| MasterError::Io {
                path: path.to_path_buf(),
                source,
            })?;
            let base = path
                .parent()
                .map(Path::to_path_buf)
                .unwrap_or_else(|| PathBuf::from("."));
            (xml, base, None)
        } else {
            let file = std::fs::File::open(path).map_err(|source| MasterError::Io {
                path: path.to_path_buf(),
                source,
            })?;
            let mut archive = zip::ZipArchive::new(file)
                .map_err(|e| ssd_error(path, format!("not a readable zip archive ({e})")))?;
            let xml = {
                let bytes = archive::read_entry(&mut archive, "SystemStructure.ssd", MAX_SSD_BYTES)
                    .map_err(|e| ssd_error(path, format!("SystemStructure.ssd: {e}")))?
                    .ok_or_else(|| {
                        ssd_error(path, "the archive has no SystemStructure.ssd at its root")
                    })?;
                String::from_utf8(bytes)
                    .map_err(|_| ssd_error(path, "SystemStructure.ssd is not UTF-8"))?
            };
            let dir = tempfile::Builder::new()
                .prefix("quadload-ssp")
                .tempdir()
                .map_err(|source| MasterError::Io {
                    path: std::env::temp_dir(),
                    source,
                })?;
            let unpacked = archive::extract(&mut archive, dir.path(), limits)
                .map_err(|e| ssd_error(path, format!("cannot extract the archive: {e}")))?;
            limits = limits.after(unpacked);
            (xml, dir.path().to_path_buf(), Some(dir))
        };
        let doc = ssd::parse_ssd(&xml)
            .map_err(|e| ssd_error(path, format!("SystemStructure.ssd cannot be read: {e}")))?;
        let mut system = System::from_document(path, &base, &doc, limits)?;
        system.extracted = extracted;
        Ok(system)
    }

    /// The checks in the order of the module documentation; the FMUs are opened after the
    /// cheap checks of the document itself.
    fn from_document(
        path: &Path,
        base: &Path,
        doc: &SsdDocument,
        limits: archive::Limits,
    ) -> Result<System, MasterError> {
        if !doc.version.starts_with("1.") && !doc.version.starts_with("2.") {
            return Err(ssd_error(
                path,
                format!("SSD version \"{}\" is not supported (1.0)", doc.version),
            ));
        }
        let system = &doc.system;
        let component_xml = component_elements(path, system)?;
        let names: Vec<&str> = component_xml.iter().map(|c| c.name.as_str()).collect();
        let connection_xml = connection_elements(path, system, &names)?;
        let mut components = open_components(path, base, &component_xml, limits)?;
        let connections = bind_connections(path, &connection_xml, &components)?;
        let warnings = unconnected_inputs(&components, &connections);
        bind_parameters(path, base, system, &component_xml, &mut components)?;
        require_functions(&components)?;

        let system_connectors = system
            .connectors
            .iter()
            .flat_map(|c| &c.connectors)
            .map(|c| c.name.clone())
            .collect();
        let experiment = doc.default_experiment.as_ref();
        Ok(System {
            path: path.to_path_buf(),
            name: system.name.clone(),
            system_connectors,
            components,
            connections,
            default_start: experiment.and_then(|d| d.start_time),
            default_stop: experiment.and_then(|d| d.stop_time),
            default_step: system
                .simulation_information
                .as_ref()
                .and_then(|s| s.fixed_step_master.as_ref())
                .map(|f| f.step_size)
                .or_else(|| experiment.and_then(|d| d.annotated_step())),
            warnings,
            extracted: None,
        })
    }
}

/// Opens and runs the system at `path` (`.ssp` or `.ssd`).
pub fn simulate_system(
    path: &Path,
    options: &SystemOptions,
) -> Result<SimulationResult, MasterError> {
    System::open(path)?.simulate(options, &mut |_, _| {})
}

/// Parameter values of the SSD by component: `component.variable` -> value text (what a
/// caller passes to fmpy's `simulate_ssp` as its `parameter_set`).
pub fn parameter_table(system: &System) -> HashMap<String, String> {
    let mut out = HashMap::new();
    for c in &system.components {
        for (k, v) in &c.parameters {
            out.insert(
                format!("{}.{}", c.name, c.fmu.variables[*k].name),
                v.to_text(),
            );
        }
    }
    out
}
