//! Opening an FMI 2.0 Co-Simulation FMU: archive checks, a tolerant model-description parse,
//! a digest of the variables with fmpy's defaults ([`crate::variable`]), and the binary's
//! exported symbols. Nothing is instantiated here; `instance` does that.

use std::collections::HashSet;
use std::path::{Path, PathBuf};

use fmi::fmi2::import::Fmi2Import;
use fmi::fmi2::schema::{Causality, ScalarVariableElement, Variability};
use fmi::traits::FmiImport;

use crate::archive;
use crate::error::MasterError;
use crate::variable::{default_initial, VarType, Variable};

/// The FMI 2.0 interface a run uses.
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

/// An opened FMU: extracted into a temporary folder (removed on drop), description parsed.
pub struct Fmu {
    pub path: PathBuf,
    pub import: Fmi2Import,
    pub model_name: String,
    /// The interface it was opened for; `model_identifier`, `library` and the symbols are
    /// that interface's.
    pub interface: Interface,
    pub model_identifier: String,
    /// Model Exchange: `numberOfEventIndicators` (0 for Co-Simulation runs).
    pub number_of_event_indicators: usize,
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
    pub library: PathBuf,
    symbols: HashSet<&'static str>,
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

/// Attributes of FMI 2.0.x descriptions that the `fmi` crate's strict parser rejects although
/// they are valid (schema namespaces on the root, FMI 2.0.4's ScalarVariable attribute).
const TOLERATED_ATTRIBUTES: &[&str] = &[
    "xmlns:xsi",
    "xsi:noNamespaceSchemaLocation",
    "canHandleMultipleSetPerTimeInstant",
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
        if !(version == "2.0" || version.starts_with("2.0.")) {
            return Err(MasterError::NotFmi2 {
                path: path.to_path_buf(),
                version,
            });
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
        let dir = tempfile::Builder::new()
            .prefix("quadload-master")
            .tempdir()
            .map_err(|source| MasterError::Io {
                path: std::env::temp_dir(),
                source,
            })?;
        let unpacked =
            archive::extract(&mut archive, dir.path(), limits).map_err(|e| corrupt(&e))?;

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
        let library = import.archive_path().join(&library_rel);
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
            symbols,
            import,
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
                    .strip_prefix(self.import.archive_path())
                    .unwrap_or(&self.library)
                    .to_path_buf(),
                message: format!("it does not export {function}"),
            })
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

/// The value of `attr` on the root element (`<fmiModelDescription ...>`).
fn root_attribute(xml: &str, attr: &str) -> Option<String> {
    let start = xml.find("<fmiModelDescription")?;
    let end = start + xml[start..].find('>')?;
    attribute_in(&xml[start..end], attr)
}

fn attribute_in(tag: &str, attr: &str) -> Option<String> {
    let mut from = 0;
    while let Some(pos) = tag[from..].find(attr) {
        let at = from + pos;
        let before_ok = at > 0 && tag[..at].ends_with(|c: char| c.is_whitespace());
        let rest = tag[at + attr.len()..].trim_start();
        if before_ok {
            if let Some(rest) = rest.strip_prefix('=') {
                let rest = rest.trim_start();
                let quote = rest.chars().next()?;
                if quote == '"' || quote == '\'' {
                    let value = &rest[1..];
                    return value.find(quote).map(|e| value[..e].to_string());
                }
            }
        }
        from = at + attr.len();
    }
    None
}

/// Whether an element `<name` (followed by whitespace, `>` or `/`) occurs.
fn has_element(xml: &str, name: &str) -> bool {
    let pat = format!("<{name}");
    xml.match_indices(&pat).any(|(i, _)| {
        xml[i + pat.len()..]
            .chars()
            .next()
            .is_some_and(|c| c.is_whitespace() || c == '>' || c == '/')
    })
}

/// Removes what the `fmi` crate's strict parser rejects but FMI 2.0 allows: the tolerated
/// attributes and `<Annotations>` blocks inside ScalarVariables.
pub(crate) fn tolerate(xml: &str) -> String {
    let mut out = xml.to_string();
    for attr in TOLERATED_ATTRIBUTES {
        out = remove_attribute(&out, attr);
    }
    remove_element(&out, "Annotations")
}

fn remove_attribute(xml: &str, attr: &str) -> String {
    let mut out = String::with_capacity(xml.len());
    let mut rest = xml;
    while let Some(pos) = rest.find(attr) {
        let (head, tail) = rest.split_at(pos);
        let after = &tail[attr.len()..];
        let preceded = head.ends_with(|c: char| c.is_whitespace());
        let value = after.trim_start().strip_prefix('=').map(str::trim_start);
        match (preceded, value) {
            (true, Some(v)) if v.starts_with('"') || v.starts_with('\'') => {
                let quote = v.as_bytes()[0] as char;
                match v[1..].find(quote) {
                    Some(end) => {
                        out.push_str(head);
                        rest = &v[1 + end + 1..];
                    }
                    None => {
                        out.push_str(rest);
                        rest = "";
                    }
                }
            }
            _ => {
                out.push_str(head);
                out.push_str(attr);
                rest = after;
            }
        }
    }
    out.push_str(rest);
    out
}

fn remove_element(xml: &str, name: &str) -> String {
    let open = format!("<{name}");
    let close = format!("</{name}>");
    let mut out = String::with_capacity(xml.len());
    let mut rest = xml;
    let starts = |rest: &str| {
        rest.match_indices(&open).map(|(i, _)| i).find(|&i| {
            rest[i + open.len()..]
                .chars()
                .next()
                .is_some_and(|c| c.is_whitespace() || c == '>' || c == '/')
        })
    };
    while let Some(pos) = starts(rest) {
        out.push_str(&rest[..pos]);
        let tail = &rest[pos..];
        let Some(gt) = tail.find('>') else {
            out.push_str(tail);
            return out;
        };
        if tail[..gt].ends_with('/') {
            rest = &tail[gt + 1..];
        } else if let Some(end) = tail.find(&close) {
            rest = &tail[end + close.len()..];
        } else {
            out.push_str(tail);
            return out;
        }
    }
    out.push_str(rest);
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tolerated_attributes_and_annotations_are_removed() {
        let xml = r#"<fmiModelDescription xmlns:xsi="http://x" fmiVersion="2.0" xsi:noNamespaceSchemaLocation='a.xsd'>
<ScalarVariable name="u" canHandleMultipleSetPerTimeInstant="true" causality="input"><Real/><Annotations><Tool name="x"/></Annotations></ScalarVariable>
<VendorAnnotations><Tool name="y"/></VendorAnnotations><Annotations/></fmiModelDescription>"#;
        let out = tolerate(xml);
        assert!(!out.contains("xmlns:xsi"), "{out}");
        assert!(!out.contains("xsi:noNamespace"), "{out}");
        assert!(!out.contains("canHandleMultiple"), "{out}");
        assert!(!out.contains("<Annotations"), "{out}");
        assert!(out.contains("<VendorAnnotations><Tool name=\"y\"/></VendorAnnotations>"));
        assert!(out.contains(r#"fmiVersion="2.0""#));
        assert!(
            out.contains(r#"name="u" "#) && out.contains(r#" causality="input""#),
            "{out}"
        );
        assert_eq!(root_attribute(xml, "fmiVersion").as_deref(), Some("2.0"));
        assert!(has_element(xml, "ScalarVariable"));
        assert!(!has_element(xml, "Scalar"));
    }
}
