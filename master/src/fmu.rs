//! Opening an FMU of either version: archive checks, the `fmiVersion` dispatch (FMI 2.0 here:
//! a tolerant parse by the `fmi` crate; FMI 3.0 in [`crate::fmi3`]), a digest of the variables
//! with fmpy's defaults ([`crate::variable`]), and the binary's exported symbols. Nothing is
//! instantiated here; `fmi2` and `fmi3` do that.

use std::collections::HashSet;
use std::path::{Path, PathBuf};

use fmi::fmi2::import::Fmi2Import;
use fmi::fmi2::schema::{Causality, ScalarVariableElement, Variability};
use fmi::traits::FmiImport;

use crate::archive;
use crate::description_text::{has_element, root_attribute, tolerate};
use crate::error::MasterError;
use crate::fmi3::{Instance3, Kind};
use crate::variable::{default_initial, VarType, Variable};

/// The interface a run uses.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Interface {
    CoSimulation,
    ModelExchange,
}

impl Interface {
    /// As the standard names it.
    pub fn name(self) -> &'static str {
        match self {
            Interface::CoSimulation => "Co-Simulation",
            Interface::ModelExchange => "Model Exchange",
        }
    }
}

/// The FMI version of an FMU.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FmiVersion {
    Fmi2,
    Fmi3,
}

/// What instantiating an FMU of each version needs.
pub(crate) enum Backend {
    /// The `fmi` crate's import (it owns the extracted archive); boxed, as it is ten times
    /// the size of the FMI 3.0 parts.
    Fmi2(Box<Fmi2Import>),
    Fmi3(crate::fmi3::Fmi3Parts),
}

/// An opened FMU: extracted into a temporary folder (removed on drop), description parsed.
pub struct Fmu {
    pub path: PathBuf,
    pub(crate) backend: Backend,
    pub model_name: String,
    /// The interface it was opened for; `model_identifier`, `library` and the symbols are
    /// that interface's.
    pub interface: Interface,
    pub model_identifier: String,
    /// Model Exchange: `numberOfEventIndicators` (0 for Co-Simulation runs).
    pub number_of_event_indicators: usize,
    /// The continuous states (the elements of ModelStructure's derivatives).
    pub number_of_states: usize,
    /// FMI 3.0 Co-Simulation: `hasEventMode`.
    pub has_event_mode: bool,
    /// FMI 3.0 Co-Simulation: `mightReturnEarlyFromDoStep`.
    pub might_return_early: bool,
    /// FMI 3.0 Co-Simulation: `fixedInternalStepSize`.
    pub fixed_internal_step: Option<f64>,
    /// Model Exchange: the FMU needs no `fmi2CompletedIntegratorStep`.
    pub completed_integrator_step_not_needed: bool,
    pub can_handle_variable_step: bool,
    pub can_get_and_set_fmu_state: bool,
    pub variables: Vec<Variable>,
    /// 1-based indices (into `variables`) of the state derivatives (ModelStructure/Derivatives).
    pub derivatives: Vec<u32>,
    pub default_start: Option<f64>,
    pub default_stop: Option<f64>,
    pub default_tolerance: Option<f64>,
    pub default_step: Option<f64>,
    /// The binary, relative to the extracted archive.
    pub library: PathBuf,
    pub(crate) archive_dir: PathBuf,
    pub(crate) symbols: HashSet<&'static str>,
}

/// The FMI 2.0 Co-Simulation functions the master may call.
const FMI2_CS_FUNCTIONS: &[&str] = &[
    "fmi2Instantiate",
    "fmi2FreeInstance",
    "fmi2SetDebugLogging",
    "fmi2SetupExperiment",
    "fmi2EnterInitializationMode",
    "fmi2ExitInitializationMode",
    "fmi2Terminate",
    "fmi2DoStep",
    "fmi2GetReal",
    "fmi2GetInteger",
    "fmi2GetBoolean",
    "fmi2GetString",
    "fmi2SetReal",
    "fmi2SetInteger",
    "fmi2SetBoolean",
    "fmi2SetString",
    "fmi2GetRealStatus",
    "fmi2GetBooleanStatus",
];

/// The FMI 2.0 Model Exchange functions the master may call, beside the common ones.
const FMI2_ME_FUNCTIONS: &[&str] = &[
    "fmi2EnterEventMode",
    "fmi2NewDiscreteStates",
    "fmi2EnterContinuousTimeMode",
    "fmi2CompletedIntegratorStep",
    "fmi2SetTime",
    "fmi2SetContinuousStates",
    "fmi2GetDerivatives",
    "fmi2GetEventIndicators",
    "fmi2GetContinuousStates",
    "fmi2GetNominalsOfContinuousStates",
];

/// The largest modelDescription.xml read (large Modelica models reach tens of MB).
pub const MAX_DESCRIPTION_BYTES: u64 = 256 << 20;

impl Fmu {
    /// Open `path`: checks (in this order) that it exists, is a zip archive with a
    /// modelDescription.xml, is FMI 2.0 and supports Co-Simulation, and that its binary for
    /// this platform exists and exports `fmi2Instantiate` and `fmi2DoStep`. Nothing is
    /// instantiated.
    pub fn open(path: &Path) -> Result<Fmu, MasterError> {
        Fmu::open_within(path, archive::Limits::default()).map(|(fmu, _)| fmu)
    }

    /// As [`Fmu::open`] for `interface`; `None`: Co-Simulation when the FMU has it, else
    /// Model Exchange. For Model Exchange the binary must export the ME functions too.
    pub fn open_as(path: &Path, interface: Option<Interface>) -> Result<Fmu, MasterError> {
        Fmu::open_inner(path, archive::Limits::default(), interface).map(|(fmu, _)| fmu)
    }

    /// As [`Fmu::open`], unpacking within `limits`; also returns the bytes unpacked.
    pub fn open_within(path: &Path, limits: archive::Limits) -> Result<(Fmu, u64), MasterError> {
        Fmu::open_inner(path, limits, Some(Interface::CoSimulation))
    }

    /// As [`Fmu::open_within`] for `wanted` (`None`: Co-Simulation when the FMU has it,
    /// else Model Exchange).
    pub fn open_within_as(
        path: &Path,
        limits: archive::Limits,
        wanted: Option<Interface>,
    ) -> Result<(Fmu, u64), MasterError> {
        Fmu::open_inner(path, limits, wanted)
    }

    fn open_inner(
        path: &Path,
        limits: archive::Limits,
        wanted: Option<Interface>,
    ) -> Result<(Fmu, u64), MasterError> {
        if !path.exists() {
            return Err(MasterError::FmuNotFound(path.to_path_buf()));
        }
        let file = std::fs::File::open(path).map_err(|source| MasterError::Io {
            path: path.to_path_buf(),
            source,
        })?;
        let corrupt = |e: &dyn std::fmt::Display| MasterError::CorruptArchive {
            path: path.to_path_buf(),
            message: e.to_string(),
        };
        let mut archive = zip::ZipArchive::new(file).map_err(|e| corrupt(&e))?;
        let bad = |message: String| MasterError::BadModelDescription {
            path: path.to_path_buf(),
            message,
        };
        let xml = {
            let bytes =
                archive::read_entry(&mut archive, "modelDescription.xml", MAX_DESCRIPTION_BYTES)
                    .map_err(|e| corrupt(&e))?
                    .ok_or_else(|| bad("the archive has no modelDescription.xml".into()))?;
            String::from_utf8(bytes).map_err(|_| bad("modelDescription.xml is not UTF-8".into()))?
        };
        let version = root_attribute(&xml, "fmiVersion")
            .ok_or_else(|| bad("modelDescription.xml has no fmiVersion attribute".into()))?;
        let fmi3 = version == "3.0" || version.starts_with("3.0.");
        if !(fmi3 || version == "2.0" || version.starts_with("2.0.")) {
            return Err(MasterError::NotFmi2 {
                path: path.to_path_buf(),
                version,
            });
        }
        if fmi3 {
            let dir = extract_into_temporary(path, &mut archive, limits)?;
            let unpacked = dir.1;
            return open_fmi3(path, &xml, dir.0, wanted).map(|fmu| (fmu, unpacked));
        }
        let interface = match wanted {
            Some(i) => i,
            None if has_element(&xml, "CoSimulation") => Interface::CoSimulation,
            None if has_element(&xml, "ModelExchange") => Interface::ModelExchange,
            None => Interface::CoSimulation,
        };
        let missing = match interface {
            Interface::CoSimulation if !has_element(&xml, "CoSimulation") => {
                Some(MasterError::NoCoSimulation {
                    path: path.to_path_buf(),
                })
            }
            Interface::ModelExchange if !has_element(&xml, "ModelExchange") => {
                Some(MasterError::NoModelExchange {
                    path: path.to_path_buf(),
                })
            }
            _ => None,
        };
        if let Some(e) = missing {
            return Err(e);
        }
        let (dir, unpacked) = extract_into_temporary(path, &mut archive, limits)?;

        let patched = tolerate(&xml);
        let import = <Fmi2Import as FmiImport>::new(dir, &patched).map_err(|e| {
            bad(format!(
                "modelDescription.xml cannot be parsed as FMI 2.0 ({e}){}",
                if e.to_string().contains("unknown field") {
                    "; the fmi crate's parser accepts only the elements and attributes of \
                     the FMI 2.0 schema"
                } else {
                    ""
                }
            ))
        })?;
        let md = import.model_description();
        let (model_identifier, can_handle_variable_step, can_get_and_set_fmu_state) =
            match interface {
                Interface::CoSimulation => {
                    let cs =
                        md.co_simulation
                            .as_ref()
                            .ok_or_else(|| MasterError::NoCoSimulation {
                                path: path.to_path_buf(),
                            })?;
                    (
                        cs.model_identifier.clone(),
                        cs.can_handle_variable_communication_step_size == Some(true),
                        cs.can_get_and_set_fmu_state == Some(true),
                    )
                }
                Interface::ModelExchange => {
                    let me =
                        md.model_exchange
                            .as_ref()
                            .ok_or_else(|| MasterError::NoModelExchange {
                                path: path.to_path_buf(),
                            })?;
                    // The host chooses its own steps: any step size is fine.
                    (
                        me.model_identifier.clone(),
                        true,
                        me.can_get_and_set_fmu_state == Some(true),
                    )
                }
            };
        let (number_of_event_indicators, completed_integrator_step_not_needed) =
            match (interface, md.model_exchange.as_ref()) {
                (Interface::ModelExchange, Some(me)) => (
                    md.number_of_event_indicators.unwrap_or(0) as usize,
                    me.completed_integrator_step_not_needed == Some(true),
                ),
                _ => (0, false),
            };

        let mut variables = Vec::new();
        for sv in md.get_model_variables() {
            let ty = match &sv.elem {
                ScalarVariableElement::Real(_) => VarType::Real,
                ScalarVariableElement::Integer(_) => VarType::Integer,
                ScalarVariableElement::Boolean(_) => VarType::Boolean,
                ScalarVariableElement::String => VarType::String,
                ScalarVariableElement::Enumeration => VarType::Enumeration,
            };
            let variability = sv.variability.unwrap_or(Variability::Continuous);
            let initial = match &sv.initial {
                Some(i) => Some(i.clone()),
                None => default_initial(&sv.name, &sv.causality, variability)
                    .map_err(|e| bad(e.to_string()))?,
            };
            let derivative_of = match &sv.elem {
                ScalarVariableElement::Real(r) => r.derivative,
                _ => None,
            };
            variables.push(Variable {
                name: sv.name.clone(),
                vr: sv.value_reference,
                ty,
                causality: sv.causality.clone(),
                variability,
                initial,
                derivative_of,
                fmi3: None,
            });
        }
        let derivatives = md
            .model_structure
            .derivatives
            .unknowns
            .iter()
            .map(|u| u.index)
            .collect();
        let de = md.default_experiment.as_ref();

        let library_rel =
            import
                .shared_lib_path(&model_identifier)
                .map_err(|e| MasterError::Binary {
                    path: path.to_path_buf(),
                    library: PathBuf::from("binaries"),
                    message: e.to_string(),
                })?;
        let archive_dir = import.archive_path().to_path_buf();
        let library = archive_dir.join(&library_rel);
        let binary_error = |message: String| MasterError::Binary {
            path: path.to_path_buf(),
            library: library_rel.clone(),
            message,
        };
        if !library.is_file() {
            return Err(binary_error(
                "the archive has no binary for this platform".into(),
            ));
        }
        let mut symbols = HashSet::new();
        {
            // SAFETY: loading the FMU's library runs its initializers, as instantiating it would.
            let lib = unsafe { libloading::Library::new(&library) }
                .map_err(|e| binary_error(e.to_string()))?;
            let interface_functions = match interface {
                Interface::CoSimulation => &[][..],
                Interface::ModelExchange => FMI2_ME_FUNCTIONS,
            };
            for name in FMI2_CS_FUNCTIONS.iter().chain(interface_functions) {
                let cname = format!("{name}\0");
                // SAFETY: the symbol is only looked up, never called through this handle.
                if unsafe { lib.get::<unsafe extern "C" fn()>(cname.as_bytes()) }.is_ok() {
                    symbols.insert(*name);
                }
            }
        }
        let fmu = Fmu {
            path: path.to_path_buf(),
            model_name: md.model_name.clone(),
            interface,
            model_identifier,
            number_of_event_indicators,
            number_of_states: md.model_structure.derivatives.unknowns.len(),
            has_event_mode: false,
            might_return_early: false,
            fixed_internal_step: None,
            completed_integrator_step_not_needed,
            can_handle_variable_step,
            can_get_and_set_fmu_state,
            variables,
            derivatives,
            default_start: de.and_then(|d| d.start_time),
            default_stop: de.and_then(|d| d.stop_time),
            default_tolerance: de.and_then(|d| d.tolerance),
            default_step: de.and_then(|d| d.step_size),
            library,
            archive_dir,
            symbols,
            backend: Backend::Fmi2(Box::new(import)),
        };
        let required: &[&str] = match interface {
            Interface::CoSimulation => &["fmi2DoStep"],
            Interface::ModelExchange => FMI2_ME_FUNCTIONS,
        };
        for f in [
            "fmi2Instantiate",
            "fmi2FreeInstance",
            "fmi2SetupExperiment",
            "fmi2EnterInitializationMode",
            "fmi2ExitInitializationMode",
        ]
        .iter()
        .chain(required)
        {
            fmu.require(f)?;
        }
        Ok((fmu, unpacked))
    }

    /// Whether the binary exports `function`.
    pub fn exports(&self, function: &str) -> bool {
        self.symbols.contains(function)
    }

    /// An error naming the binary if it lacks `function`.
    pub fn require(&self, function: &str) -> Result<(), MasterError> {
        if self.exports(function) {
            Ok(())
        } else {
            Err(MasterError::Binary {
                path: self.path.clone(),
                library: self
                    .library
                    .strip_prefix(&self.archive_dir)
                    .unwrap_or(&self.library)
                    .to_path_buf(),
                message: format!("it does not export {function}"),
            })
        }
    }

    /// The FMI version of its model description.
    pub fn version(&self) -> FmiVersion {
        match self.backend {
            Backend::Fmi2(_) => FmiVersion::Fmi2,
            Backend::Fmi3(_) => FmiVersion::Fmi3,
        }
    }

    pub fn variable(&self, name: &str) -> Option<&Variable> {
        self.variables.iter().find(|v| v.name == name)
    }

    /// fmpy's default output variables: the outputs; else (up to 5) the continuous states;
    /// else the first 5 variables.
    pub fn default_outputs(&self) -> Vec<&Variable> {
        let outputs: Vec<&Variable> = self
            .variables
            .iter()
            .filter(|v| v.causality == Causality::Output)
            .collect();
        if !outputs.is_empty() {
            return outputs;
        }
        let states: Vec<&Variable> = self
            .derivatives
            .iter()
            .filter_map(|&i| self.variables.get((i as usize).checked_sub(1)?))
            .filter_map(|d| {
                self.variables
                    .get((d.derivative_of? as usize).checked_sub(1)?)
            })
            .take(5)
            .collect();
        if !states.is_empty() {
            return states;
        }
        self.variables.iter().take(5).collect()
    }
}

/// Opens an FMI 3.0 FMU whose description is `xml`, its archive extracted into `dir`.
fn open_fmi3(
    path: &Path,
    xml: &str,
    dir: tempfile::TempDir,
    wanted: Option<Interface>,
) -> Result<Fmu, MasterError> {
    let bad = |message: String| MasterError::BadModelDescription {
        path: path.to_path_buf(),
        message,
    };
    let d = crate::fmi3::description::parse(xml).map_err(bad)?;
    let interface = match wanted {
        Some(i) => i,
        None if d.co_simulation.is_some() => Interface::CoSimulation,
        None if d.model_exchange.is_some() => Interface::ModelExchange,
        None => Interface::CoSimulation,
    };
    let info = match interface {
        Interface::CoSimulation => {
            d.co_simulation
                .clone()
                .ok_or_else(|| MasterError::NoCoSimulation {
                    path: path.to_path_buf(),
                })?
        }
        Interface::ModelExchange => {
            d.model_exchange
                .clone()
                .ok_or_else(|| MasterError::NoModelExchange {
                    path: path.to_path_buf(),
                })?
        }
    };
    let platform = match (std::env::consts::ARCH, std::env::consts::OS) {
        ("x86_64", "linux") => "x86_64-linux",
        ("aarch64", "linux") => "aarch64-linux",
        ("x86_64", "macos") => "x86_64-darwin",
        ("aarch64", "macos") => "aarch64-darwin",
        ("x86_64", "windows") => "x86_64-windows",
        (arch, os) => {
            return Err(MasterError::Binary {
                path: path.to_path_buf(),
                library: PathBuf::from("binaries"),
                message: format!("no FMI 3.0 platform tuple for {arch}-{os}"),
            })
        }
    };
    let library_rel = PathBuf::from("binaries").join(platform).join(format!(
        "{}{}",
        info.model_identifier,
        std::env::consts::DLL_SUFFIX
    ));
    let binary_error = |message: String| MasterError::Binary {
        path: path.to_path_buf(),
        library: library_rel.clone(),
        message,
    };
    // A model identifier is a file name, never a path out of the archive.
    if info.model_identifier.is_empty()
        || info.model_identifier.contains(['/', '\\'])
        || info.model_identifier.contains("..")
    {
        return Err(bad(format!(
            "modelIdentifier \"{}\" is not a file name",
            info.model_identifier
        )));
    }
    let library_path = dir.path().join(&library_rel);
    if !library_path.is_file() {
        return Err(binary_error(
            "the archive has no binary for this platform".into(),
        ));
    }
    let library = crate::fmi3::library::Library::load(&library_path)
        .map_err(|e| binary_error(e.to_string()))?;
    let resources = format!(
        "{}{}",
        std::path::absolute(dir.path().join("resources"))
            .unwrap_or_else(|_| dir.path().join("resources"))
            .display(),
        std::path::MAIN_SEPARATOR
    );
    let symbols = crate::fmi3::library::Library::NAMES
        .iter()
        .copied()
        .filter(|n| library.exports(n))
        .collect();
    let fmu = Fmu {
        path: path.to_path_buf(),
        model_name: d.model_name.clone(),
        interface,
        model_identifier: info.model_identifier.clone(),
        number_of_states: d.number_of_states,
        number_of_event_indicators: match interface {
            Interface::ModelExchange => d.number_of_event_indicators,
            Interface::CoSimulation => 0,
        },
        completed_integrator_step_not_needed: !info.needs_completed_integrator_step,
        can_handle_variable_step: info.can_handle_variable_step,
        can_get_and_set_fmu_state: info.can_get_and_set_fmu_state,
        has_event_mode: info.has_event_mode,
        might_return_early: info.might_return_early,
        fixed_internal_step: info.fixed_internal_step,
        variables: d.variables,
        derivatives: d.derivatives,
        default_start: d.default_start,
        default_stop: d.default_stop,
        default_tolerance: d.default_tolerance,
        default_step: d.default_step,
        library: library_path.clone(),
        archive_dir: dir.path().to_path_buf(),
        symbols,
        backend: Backend::Fmi3(crate::fmi3::Fmi3Parts {
            library: std::sync::Arc::new(library),
            token: d.instantiation_token,
            resources,
            _dir: dir,
        }),
    };
    let interface_functions = match interface {
        Interface::CoSimulation => crate::fmi3::library::CO_SIMULATION,
        Interface::ModelExchange => crate::fmi3::library::MODEL_EXCHANGE,
    };
    for f in crate::fmi3::library::COMMON
        .iter()
        .chain(interface_functions)
    {
        fmu.require(f)?;
    }
    Ok(fmu)
}

impl Fmu {
    /// Instantiates this FMI 3.0 FMU as `kind`, named `name`.
    pub(crate) fn instantiate_fmi3(
        &self,
        name: &str,
        debug_logging: bool,
        kind: Kind,
    ) -> Result<Instance3, MasterError> {
        let fmu = self;
        let Backend::Fmi3(parts) = &fmu.backend else {
            unreachable!("an FMI 2.0 FMU is instantiated by crate::fmi2");
        };
        let call = match kind {
            Kind::ModelExchange => "fmi3InstantiateModelExchange",
            Kind::CoSimulation { .. } => "fmi3InstantiateCoSimulation",
        };
        Instance3::new(
            parts.library.clone(),
            name,
            &parts.token,
            &parts.resources,
            debug_logging,
            kind,
        )
        .ok_or_else(|| MasterError::Instantiate {
            component: name.to_string(),
            call,
        })
    }
}

/// A new temporary folder with `archive` extracted into it within `limits`, and the bytes
/// unpacked.
fn extract_into_temporary(
    path: &Path,
    archive: &mut zip::ZipArchive<std::fs::File>,
    limits: archive::Limits,
) -> Result<(tempfile::TempDir, u64), MasterError> {
    let dir = tempfile::Builder::new()
        .prefix("quadload-master")
        .tempdir()
        .map_err(|source| MasterError::Io {
            path: std::env::temp_dir(),
            source,
        })?;
    let unpacked =
        archive::extract(archive, dir.path(), limits).map_err(|e| MasterError::CorruptArchive {
            path: path.to_path_buf(),
            message: e.to_string(),
        })?;
    Ok((dir, unpacked))
}
