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
//! - a row after each step, with the step's *start* time (as fmpy), holding every connector
//!   (the system's own, then each component's in SSD order) named `component.connector`.
//!
//! Unlike fmpy's runner, the parameter values of the SSD's ParameterBindings are applied
//! (fmpy applies only its `parameter_set` argument).

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use fmi::fmi2::instance::{CoSimulation, Common, InstanceCS};
use fmi::fmi2::schema::Causality;
use fmi::fmi2::{Fmi2Error, Fmi2Res};

use crate::error::MasterError;
use crate::fmu::{set_value, status_name, CallError};
use crate::fmu::{Fmu, VarType};
use crate::result::{SimulationResult, StopReason};
use crate::single::{convert_value, Value};
use crate::ssd::{self, ParameterValue, SsdDocument};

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
}

/// The kind of a component connector.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ConnectorKind {
    Input,
    Output,
    Parameter,
    CalculatedParameter,
}

impl ConnectorKind {
    fn parse(kind: &str) -> Option<ConnectorKind> {
        Some(match kind {
            "input" => ConnectorKind::Input,
            "output" => ConnectorKind::Output,
            "parameter" => ConnectorKind::Parameter,
            "calculatedParameter" => ConnectorKind::CalculatedParameter,
            _ => return None,
        })
    }

    fn causality(self) -> Causality {
        match self {
            ConnectorKind::Input => Causality::Input,
            ConnectorKind::Output => Causality::Output,
            ConnectorKind::Parameter => Causality::Parameter,
            ConnectorKind::CalculatedParameter => Causality::CalculatedParameter,
        }
    }

    fn name(self) -> &'static str {
        match self {
            ConnectorKind::Input => "input",
            ConnectorKind::Output => "output",
            ConnectorKind::Parameter => "parameter",
            ConnectorKind::CalculatedParameter => "calculatedParameter",
        }
    }
}

/// A connector of a component, bound to its FMU variable.
#[derive(Clone, Debug)]
pub struct Connector {
    pub name: String,
    pub kind: ConnectorKind,
    /// Index into the component FMU's `variables`.
    pub variable: usize,
    pub ty: VarType,
}

/// A component: an FMU with its connectors and parameter values.
pub struct Component {
    pub name: String,
    /// The `source` attribute as written.
    pub source: String,
    pub fmu: Fmu,
    pub connectors: Vec<Connector>,
    /// (variable index, value), in the order of the bindings.
    pub parameters: Vec<(usize, Value)>,
}

/// A checked connection: (component, connector) indices.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Connection {
    pub from: (usize, usize),
    pub to: (usize, usize),
}

/// An opened and checked system; nothing is instantiated yet.
pub struct System {
    pub path: PathBuf,
    pub name: String,
    /// The system's own connectors (recorded, always 0.0: connections to them are refused).
    pub system_connectors: Vec<String>,
    pub components: Vec<Component>,
    /// In SSD order.
    pub connections: Vec<Connection>,
    pub default_start: Option<f64>,
    pub default_stop: Option<f64>,
    pub default_step: Option<f64>,
    /// Notes for the user (unconnected inputs).
    pub warnings: Vec<String>,
    _extracted: Option<tempfile::TempDir>,
}

/// Time spent in the stepping loop and inside FMU calls (from [`System::simulate_timed`]).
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

fn ssd_error(path: &Path, message: impl Into<String>) -> MasterError {
    MasterError::Ssd {
        path: path.to_path_buf(),
        message: message.into(),
    }
}

fn connection_error(path: &Path, connection: String, message: String) -> MasterError {
    MasterError::BadConnection {
        path: path.to_path_buf(),
        connection,
        message,
    }
}

impl System {
    /// Opens a `.ssp` archive or a `.ssd` file and checks it (see the module documentation).
    pub fn open(path: &Path) -> Result<System, MasterError> {
        if !path.exists() {
            return Err(ssd_error(path, "the file does not exist"));
        }
        let is_ssd = path
            .extension()
            .is_some_and(|e| e.eq_ignore_ascii_case("ssd"));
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
                use std::io::Read;
                let mut entry = archive.by_name("SystemStructure.ssd").map_err(|_| {
                    ssd_error(path, "the archive has no SystemStructure.ssd at its root")
                })?;
                let mut s = String::new();
                entry
                    .read_to_string(&mut s)
                    .map_err(|e| ssd_error(path, format!("SystemStructure.ssd: {e}")))?;
                s
            };
            let dir = tempfile::Builder::new()
                .prefix("quadload-ssp")
                .tempdir()
                .map_err(|source| MasterError::Io {
                    path: std::env::temp_dir(),
                    source,
                })?;
            archive
                .extract(dir.path())
                .map_err(|e| ssd_error(path, format!("cannot extract the archive ({e})")))?;
            (xml, dir.path().to_path_buf(), Some(dir))
        };
        let doc = ssd::parse_ssd(&xml)
            .map_err(|e| ssd_error(path, format!("SystemStructure.ssd cannot be read: {e}")))?;
        let mut system = System::from_document(path, &base, &doc)?;
        system._extracted = extracted;
        Ok(system)
    }

    fn from_document(path: &Path, base: &Path, doc: &SsdDocument) -> Result<System, MasterError> {
        if !doc.version.starts_with("1.") && !doc.version.starts_with("2.") {
            return Err(ssd_error(
                path,
                format!("SSD version \"{}\" is not supported (1.0)", doc.version),
            ));
        }
        let sys = &doc.system;
        let mut components_xml = Vec::new();
        for item in sys.elements.iter().flat_map(|e| &e.items) {
            match item {
                ssd::ElementItem::Component(c) => components_xml.push(c),
                ssd::ElementItem::System(_) => {
                    return Err(ssd_error(
                        path,
                        format!(
                            "system \"{}\" contains a nested <System>: nested systems are not \
                             supported",
                            sys.name
                        ),
                    ))
                }
                ssd::ElementItem::SignalDictionaryReference(_) => {
                    return Err(ssd_error(
                        path,
                        "signal dictionary references are not supported",
                    ))
                }
                ssd::ElementItem::Other => {}
            }
        }
        if components_xml.is_empty() {
            return Err(ssd_error(
                path,
                format!("system \"{}\" has no components", sys.name),
            ));
        }
        // Component names are unique.
        for (i, c) in components_xml.iter().enumerate() {
            if components_xml[..i].iter().any(|d| d.name == c.name) {
                return Err(ssd_error(
                    path,
                    format!("two components are named \"{}\"", c.name),
                ));
            }
            if let Some(t) = &c.component_type {
                if t != "application/x-fmu-sharedlibrary" {
                    return Err(ssd_error(
                        path,
                        format!(
                            "component \"{}\" has type \"{t}\": only FMUs \
                             (application/x-fmu-sharedlibrary) are supported",
                            c.name
                        ),
                    ));
                }
            }
        }
        // Connections: element names first (cheap, before any FMU is opened).
        let conns_xml: Vec<&ssd::ConnectionElement> = sys
            .connections
            .iter()
            .flat_map(|c| &c.connections)
            .collect();
        let names: Vec<&str> = components_xml.iter().map(|c| c.name.as_str()).collect();
        for c in &conns_xml {
            for (role, element) in [
                ("startElement", &c.start_element),
                ("endElement", &c.end_element),
            ] {
                match element {
                    None => {
                        return Err(connection_error(
                            path,
                            c.describe(),
                            format!(
                                "it has no {role}: connections to the system's own connectors \
                                 are not supported; expected a component name ({})",
                                names.join(", ")
                            ),
                        ))
                    }
                    Some(e) if !names.contains(&e.as_str()) => {
                        return Err(connection_error(
                            path,
                            c.describe(),
                            format!(
                                "{role} \"{e}\" is not a component of system \"{}\"; expected \
                                 one of: {}",
                                sys.name,
                                names.join(", ")
                            ),
                        ))
                    }
                    _ => {}
                }
            }
            if c.has_transformation() {
                return Err(connection_error(
                    path,
                    c.describe(),
                    "connection transformations are not supported".into(),
                ));
            }
        }

        // Open the FMUs (extracted, checked; not instantiated) and bind the connectors.
        let mut components = Vec::new();
        for c in &components_xml {
            let source = resolve_source(path, base, &c.source, &c.name)?;
            let fmu = Fmu::open(&source)?;
            let mut connectors: Vec<Connector> = Vec::new();
            for k in c.connectors.iter().flat_map(|k| &k.connectors) {
                let here = format!("component \"{}\", connector \"{}\"", c.name, k.name);
                if connectors.iter().any(|o| o.name == k.name) {
                    return Err(ssd_error(path, format!("{here}: declared twice")));
                }
                let kind = ConnectorKind::parse(&k.kind).ok_or_else(|| {
                    ssd_error(
                        path,
                        format!(
                            "{here}: kind \"{}\" is not supported for an FMU connector; expected \
                             input, output, parameter or calculatedParameter",
                            k.kind
                        ),
                    )
                })?;
                let (index, var) = fmu
                    .variables
                    .iter()
                    .enumerate()
                    .find(|(_, v)| v.name == k.name)
                    .ok_or_else(|| {
                        ssd_error(
                            path,
                            format!(
                                "{here}: {} ({}) has no variable \"{}\"",
                                c.source, fmu.model_name, k.name
                            ),
                        )
                    })?;
                if var.causality != kind.causality() {
                    return Err(ssd_error(
                        path,
                        format!(
                            "{here}: the connector is of kind \"{}\" but variable \"{}\" of {} \
                             has causality \"{}\"",
                            kind.name(),
                            var.name,
                            c.source,
                            var.causality
                        ),
                    ));
                }
                match k.declared_type() {
                    Err(t) => {
                        return Err(ssd_error(
                            path,
                            format!("{here}: connector type {t} is not supported"),
                        ))
                    }
                    Ok(Some(t)) if !same_type(t, var.ty) => {
                        return Err(ssd_error(
                            path,
                            format!(
                                "{here}: the connector is declared {} but variable \"{}\" of {} \
                                 is {}",
                                t.name(),
                                var.name,
                                c.source,
                                var.ty.name()
                            ),
                        ))
                    }
                    _ => {}
                }
                if var.ty == VarType::String && kind != ConnectorKind::Parameter {
                    return Err(ssd_error(
                        path,
                        format!("{here}: String connectors are not supported"),
                    ));
                }
                connectors.push(Connector {
                    name: k.name.clone(),
                    kind,
                    variable: index,
                    ty: var.ty,
                });
            }
            components.push(Component {
                name: c.name.clone(),
                source: c.source.clone(),
                fmu,
                connectors,
                parameters: Vec::new(),
            });
        }

        // Connections: connectors, causality, type.
        let mut connections = Vec::new();
        for c in &conns_xml {
            let describe = c.describe();
            let end_of = |element: &str, connector: &str, role: &str, expected: ConnectorKind| {
                let ci = components.iter().position(|k| k.name == element).unwrap();
                let comp = &components[ci];
                let Some(ki) = comp.connectors.iter().position(|k| k.name == connector) else {
                    let var_note = match comp.fmu.variable(connector) {
                        Some(v) => format!(
                            "its FMU has a variable \"{connector}\" (causality \"{}\"): declare \
                             it in the component's <Connectors>",
                            v.causality
                        ),
                        None => format!("and {} has no variable \"{connector}\"", comp.source),
                    };
                    return Err(connection_error(
                        path,
                        describe.clone(),
                        format!(
                            "{role} \"{connector}\" is not a connector of component \
                             \"{element}\"; {var_note}"
                        ),
                    ));
                };
                let k = &comp.connectors[ki];
                if k.kind != expected {
                    return Err(connection_error(
                        path,
                        describe.clone(),
                        format!(
                            "{role} {element}.{connector} is {} {} ({} causality \"{}\"); \
                             expected an {}",
                            if matches!(k.kind, ConnectorKind::Input | ConnectorKind::Output) {
                                "an"
                            } else {
                                "a"
                            },
                            k.kind.name(),
                            comp.source,
                            comp.fmu.variables[k.variable].causality,
                            expected.name()
                        ),
                    ));
                }
                Ok((ci, ki))
            };
            let from = end_of(
                c.start_element.as_deref().unwrap_or_default(),
                &c.start_connector,
                "startConnector",
                ConnectorKind::Output,
            )?;
            let to = end_of(
                c.end_element.as_deref().unwrap_or_default(),
                &c.end_connector,
                "endConnector",
                ConnectorKind::Input,
            )?;
            let (tf, tt) = (
                components[from.0].connectors[from.1].ty,
                components[to.0].connectors[to.1].ty,
            );
            if !same_type(tf, tt) {
                return Err(connection_error(
                    path,
                    describe,
                    format!(
                        "{}.{} is {} but {}.{} is {}; expected the same type",
                        components[from.0].name,
                        c.start_connector,
                        tf.name(),
                        components[to.0].name,
                        c.end_connector,
                        tt.name()
                    ),
                ));
            }
            if let Some(other) = connections.iter().find(|o: &&Connection| o.to == to) {
                let o = &components[other.from.0];
                return Err(connection_error(
                    path,
                    describe,
                    format!(
                        "input {}.{} is already connected to {}.{}; expected one connection per \
                         input",
                        components[to.0].name,
                        c.end_connector,
                        o.name,
                        o.connectors[other.from.1].name
                    ),
                ));
            }
            connections.push(Connection { from, to });
        }
        let mut warnings = Vec::new();
        for (ci, comp) in components.iter().enumerate() {
            for (ki, k) in comp.connectors.iter().enumerate() {
                if k.kind == ConnectorKind::Input && !connections.iter().any(|c| c.to == (ci, ki)) {
                    warnings.push(format!(
                        "input {}.{} is not connected: it is set to 0.0 every step (as fmpy)",
                        comp.name, k.name
                    ));
                }
            }
        }

        // Parameter values: the system's bindings (names "component.variable"), then each
        // component's own (names relative to the component).
        let mut params: Vec<Vec<ParameterValue>> = vec![Vec::new(); components.len()];
        for (where_, bindings) in std::iter::once(("system", sys.parameter_bindings.as_ref()))
            .chain(
                components_xml
                    .iter()
                    .map(|c| (c.name.as_str(), c.parameter_bindings.as_ref())),
            )
        {
            for b in bindings.iter().flat_map(|b| &b.bindings) {
                let values = binding_values(path, base, where_, b)?;
                if where_ == "system" {
                    for v in values {
                        let Some((ci, rest)) = components.iter().enumerate().find_map(|(i, c)| {
                            v.name
                                .strip_prefix(c.name.as_str())
                                .and_then(|r| r.strip_prefix('.'))
                                .map(|r| (i, r.to_string()))
                        }) else {
                            return Err(ssd_error(
                                path,
                                format!(
                                    "system parameter \"{}\" does not name a component's \
                                     variable (expected component.variable)",
                                    v.name
                                ),
                            ));
                        };
                        params[ci].push(ParameterValue { name: rest, ..v });
                    }
                } else {
                    let ci = components.iter().position(|c| c.name == where_).unwrap();
                    params[ci].extend(values);
                }
            }
        }
        for (comp, values) in components.iter_mut().zip(params) {
            for p in values {
                let model = format!("component \"{}\" ({})", comp.name, comp.source);
                let Some((index, var)) = comp
                    .fmu
                    .variables
                    .iter()
                    .enumerate()
                    .find(|(_, v)| v.name == p.name)
                else {
                    return Err(MasterError::UnknownVariable {
                        model,
                        role: "parameter",
                        name: p.name,
                    });
                };
                if !same_type(p.ty, var.ty) {
                    return Err(ssd_error(
                        path,
                        format!(
                            "{model}: parameter \"{}\" is given as {} but the variable is {}",
                            p.name,
                            p.ty.name(),
                            var.ty.name()
                        ),
                    ));
                }
                if !var.settable_in_instantiated() && !var.settable_in_initialization_mode() {
                    return Err(MasterError::NotSettable {
                        model,
                        name: p.name,
                        reason: format!(
                            "causality=\"{}\", variability=\"{}\"",
                            var.causality, var.variability
                        ),
                    });
                }
                let value = convert_value(var, &p.value)?;
                comp.parameters.push((index, value));
            }
        }

        // The binary must export what the run calls.
        for comp in &components {
            comp.fmu.require("fmi2Terminate")?;
            let mut tys: Vec<(VarType, bool)> = comp
                .connectors
                .iter()
                .filter_map(|k| match k.kind {
                    ConnectorKind::Input => Some((k.ty, true)),
                    ConnectorKind::Output => Some((k.ty, false)),
                    _ => None,
                })
                .collect();
            tys.extend(
                comp.parameters
                    .iter()
                    .map(|(i, _)| (comp.fmu.variables[*i].ty, true)),
            );
            for (ty, set) in tys {
                comp.fmu.require(accessor(ty, set))?;
            }
        }

        let system_connectors = sys
            .connectors
            .iter()
            .flat_map(|c| &c.connectors)
            .map(|c| c.name.clone())
            .collect();
        let de = doc.default_experiment.as_ref();
        Ok(System {
            path: path.to_path_buf(),
            name: sys.name.clone(),
            system_connectors,
            components,
            connections,
            default_start: de.and_then(|d| d.start_time),
            default_stop: de.and_then(|d| d.stop_time),
            default_step: sys
                .simulation_information
                .as_ref()
                .and_then(|s| s.fixed_step_master.as_ref())
                .map(|f| f.step_size),
            warnings,
            _extracted: None,
        })
    }

    /// The recorded column names (after `time`): the system's connectors, then
    /// `component.connector` for every component connector, in SSD order.
    pub fn column_names(&self) -> Vec<String> {
        let mut names = self.system_connectors.clone();
        for c in &self.components {
            for k in &c.connectors {
                names.push(format!("{}.{}", c.name, k.name));
            }
        }
        names
    }

    /// Start, stop and step: the options, else the SSD, else fmpy's defaults (0, 1, stop/100).
    pub fn experiment(&self, o: &SystemOptions) -> Result<(f64, f64, f64), MasterError> {
        let start = o.start_time.or(self.default_start).unwrap_or(0.0);
        let stop = o.stop_time.or(self.default_stop).unwrap_or(1.0);
        let step = o.step.or(self.default_step).unwrap_or(stop * 1e-2);
        if !start.is_finite() || !stop.is_finite() || stop < start {
            return Err(MasterError::Experiment(format!(
                "start time {start} and stop time {stop} must be finite, stop >= start"
            )));
        }
        if !(step > 0.0 && step.is_finite()) {
            return Err(MasterError::Experiment(format!(
                "the step {step} must be positive and finite"
            )));
        }
        Ok((start, stop, step))
    }

    /// Runs the system (see the module documentation).
    pub fn simulate(
        &self,
        options: &SystemOptions,
        progress: &mut dyn FnMut(f64, f64),
    ) -> Result<SimulationResult, MasterError> {
        self.run::<false>(options, progress).map(|(r, _)| r)
    }

    /// As [`System::simulate`], also timing the loop and the FMU calls in it.
    pub fn simulate_timed(
        &self,
        options: &SystemOptions,
    ) -> Result<(SimulationResult, Timing), MasterError> {
        self.run::<true>(options, &mut |_, _| {})
    }

    fn run<const TIMED: bool>(
        &self,
        options: &SystemOptions,
        progress: &mut dyn FnMut(f64, f64),
    ) -> Result<(SimulationResult, Timing), MasterError> {
        let (start, stop, h) = self.experiment(options)?;
        crate::logger::install();
        let mut timing = Timing::default();
        let names = self.column_names();
        let mut types = vec![VarType::Real; self.system_connectors.len()];
        for c in &self.components {
            types.extend(c.connectors.iter().map(|k| k.ty));
        }
        let mut result = SimulationResult::new(names, types);
        result.warnings = self.warnings.clone();
        let width = result.width();
        let expected_rows = ((stop - start) / h).ceil().max(0.0) as usize + 2;
        result.data.reserve(expected_rows.min(10_000_000) * width);

        // Global connector indices (into `values`).
        let mut offset = self.system_connectors.len();
        let mut base = Vec::with_capacity(self.components.len());
        for c in &self.components {
            base.push(offset);
            offset += c.connectors.len();
        }
        let mut values = vec![0.0f64; offset];
        let global = |(ci, ki): (usize, usize)| base[ci] + ki;
        let links: Vec<(usize, usize)> = self
            .connections
            .iter()
            .map(|c| (global(c.from), global(c.to)))
            .collect();

        // Instantiate and initialize each component in turn (as fmpy).
        let t_init = Instant::now();
        let mut runs: Vec<Run> = Vec::with_capacity(self.components.len());
        for (ci, comp) in self.components.iter().enumerate() {
            let inst = comp
                .fmu
                .import
                .instantiate_cs(&comp.name, false, options.debug_logging)
                .map_err(|e| match e {
                    fmi::Error::LibLoading { source } => MasterError::Binary {
                        path: comp.fmu.path.clone(),
                        library: comp.fmu.library.clone(),
                        message: source.to_string(),
                    },
                    _ => MasterError::Instantiate {
                        component: comp.name.clone(),
                        call: "fmi2Instantiate",
                    },
                })?;
            let mut run = Run::new(comp, inst, base[ci]);
            if let Err((call, e)) = run.initialize(comp, start) {
                let fatal = matches!(e, Fmi2Error::Fatal);
                if fatal {
                    std::mem::forget(run);
                }
                return Err(MasterError::Fmi {
                    component: comp.name.clone(),
                    call,
                    status: status_name(&e),
                    time: start,
                    partial: Some(Box::new(result)),
                });
            }
            runs.push(run);
        }
        timing.init_time = t_init.elapsed();

        // Step order and, for Gauss-Seidel, the connections leaving each component.
        let order: Vec<usize> = match options.stepping {
            Stepping::Jacobi => (0..runs.len()).collect(),
            Stepping::GaussSeidel => {
                let mut order = Vec::new();
                for c in &self.connections {
                    for ci in [c.from.0, c.to.0] {
                        if !order.contains(&ci) {
                            order.push(ci);
                        }
                    }
                }
                for ci in 0..runs.len() {
                    if !order.contains(&ci) {
                        order.push(ci);
                    }
                }
                order
            }
        };
        let outgoing: Vec<Vec<(usize, usize)>> = (0..runs.len())
            .map(|ci| {
                self.connections
                    .iter()
                    .zip(&links)
                    .filter(|(c, _)| c.from.0 == ci)
                    .map(|(_, l)| *l)
                    .collect()
            })
            .collect();
        let gauss_seidel = options.stepping == Stepping::GaussSeidel;

        let t_loop = Instant::now();
        let mut time = start;
        let mut failure: Option<(usize, &'static str, Fmi2Error)> = None;
        'steps: while time < stop {
            for &ci in &order {
                let run = &mut runs[ci];
                match run.step::<TIMED>(&mut values, time, h, &mut timing.fmu_time) {
                    Ok(()) => {}
                    Err((call, e)) => {
                        failure = Some((ci, call, e));
                        break 'steps;
                    }
                }
                if gauss_seidel {
                    for &(a, b) in &outgoing[ci] {
                        values[b] = values[a];
                    }
                }
            }
            if !gauss_seidel {
                for &(a, b) in &links {
                    values[b] = values[a];
                }
            }
            result.data.push(time);
            result.data.extend_from_slice(&values);
            timing.steps += 1;
            progress(time + h, stop);
            time += h;
        }
        timing.loop_time = t_loop.elapsed();

        if let Some((ci, call, e)) = failure {
            if matches!(e, Fmi2Error::Discard) {
                result.stop_reason = StopReason::Discarded {
                    last_successful_time: time,
                };
            } else {
                let fatal = matches!(e, Fmi2Error::Fatal);
                let name = self.components[ci].name.clone();
                if fatal {
                    // After fmi2Fatal no function of that FMU may be called.
                    let run = runs.swap_remove(ci);
                    std::mem::forget(run);
                }
                return Err(MasterError::Fmi {
                    component: name,
                    call,
                    status: status_name(&e),
                    time,
                    partial: Some(Box::new(result)),
                });
            }
        }
        for (run, comp) in runs.iter_mut().zip(&self.components) {
            run.inst.terminate().map_err(|e| MasterError::Fmi {
                component: comp.name.clone(),
                call: "fmi2Terminate",
                status: status_name(&e),
                time,
                partial: Some(Box::new(result.clone())),
            })?;
        }
        Ok((result, timing))
    }
}

fn same_type(a: VarType, b: VarType) -> bool {
    let norm = |t| match t {
        VarType::Enumeration => VarType::Integer,
        t => t,
    };
    norm(a) == norm(b)
}

fn accessor(ty: VarType, set: bool) -> &'static str {
    match (ty, set) {
        (VarType::Real, false) => "fmi2GetReal",
        (VarType::Integer | VarType::Enumeration, false) => "fmi2GetInteger",
        (VarType::Boolean, false) => "fmi2GetBoolean",
        (VarType::String, false) => "fmi2GetString",
        (VarType::Real, true) => "fmi2SetReal",
        (VarType::Integer | VarType::Enumeration, true) => "fmi2SetInteger",
        (VarType::Boolean, true) => "fmi2SetBoolean",
        (VarType::String, true) => "fmi2SetString",
    }
}

/// A component's `source`, relative to the SSD's folder (a `file:` URI prefix is accepted).
fn resolve_source(
    path: &Path,
    base: &Path,
    source: &str,
    component: &str,
) -> Result<PathBuf, MasterError> {
    let rel = source.strip_prefix("file:").unwrap_or(source);
    if rel.contains("://") {
        return Err(ssd_error(
            path,
            format!(
                "component \"{component}\": source \"{source}\" is not a relative path; only \
                 sources inside the package are supported"
            ),
        ));
    }
    let p = base.join(rel);
    if !p.is_file() {
        return Err(ssd_error(
            path,
            format!(
                "component \"{component}\": source \"{source}\" does not exist{}",
                if path.extension().is_some_and(|e| e == "ssd") {
                    format!(" (next to {})", path.display())
                } else {
                    " in the archive".to_string()
                }
            ),
        ));
    }
    Ok(p)
}

/// The values of one ParameterBinding (inline, or from its `.ssv` source), prefix removed.
fn binding_values(
    path: &Path,
    base: &Path,
    owner: &str,
    b: &ssd::ParameterBindingElement,
) -> Result<Vec<ParameterValue>, MasterError> {
    let here = if owner == "system" {
        "the system's parameter binding".to_string()
    } else {
        format!("component \"{owner}\", parameter binding")
    };
    if b.mapping.is_some() {
        return Err(ssd_error(
            path,
            format!("{here}: parameter mappings are not supported"),
        ));
    }
    if let Some(t) = &b.binding_type {
        if t != "application/x-ssp-parameter-set" {
            return Err(ssd_error(
                path,
                format!("{here}: type \"{t}\" is not supported (application/x-ssp-parameter-set)"),
            ));
        }
    }
    let mut values = Vec::new();
    let missing = |name: String| {
        ssd_error(
            path,
            format!("{here}: parameter \"{name}\" has no Real/Integer/Boolean/String value"),
        )
    };
    if let Some(src) = &b.source {
        let file = base.join(src.strip_prefix("file:").unwrap_or(src));
        let xml = std::fs::read_to_string(&file)
            .map_err(|e| ssd_error(path, format!("{here}: source \"{src}\": {e}")))?;
        let set = ssd::parse_ssv(&xml)
            .map_err(|e| ssd_error(path, format!("{here}: source \"{src}\": {e}")))?;
        values.extend(set.values().map_err(missing)?);
    }
    if let Some(set) = b.values.as_ref().and_then(|v| v.parameter_set.as_ref()) {
        values.extend(set.values().map_err(missing)?);
    }
    if let Some(prefix) = b.prefix.as_deref().filter(|p| !p.is_empty()) {
        for v in &mut values {
            if let Some(rest) = v.name.strip_prefix(prefix) {
                v.name = rest.to_string();
            }
        }
    }
    Ok(values)
}

/// One instantiated component with its value-reference tables.
struct Run {
    inst: InstanceCS,
    real_in: Io<f64>,
    int_in: Io<i32>,
    bool_in: Io<i32>,
    real_out: Io<f64>,
    int_out: Io<i32>,
    bool_out: Io<i32>,
}

/// Value references, the global connector index of each, and a buffer.
struct Io<T> {
    vrs: Vec<u32>,
    slots: Vec<usize>,
    buf: Vec<T>,
}

impl<T: Default + Clone> Io<T> {
    fn new(comp: &Component, base: usize, kind: ConnectorKind, tys: &[VarType]) -> Io<T> {
        let mut vrs = Vec::new();
        let mut slots = Vec::new();
        for (ki, k) in comp.connectors.iter().enumerate() {
            if k.kind == kind && tys.contains(&k.ty) {
                vrs.push(comp.fmu.variables[k.variable].vr);
                slots.push(base + ki);
            }
        }
        Io {
            buf: vec![T::default(); vrs.len()],
            vrs,
            slots,
        }
    }
}

#[inline(always)]
fn timed<const TIMED: bool, R>(acc: &mut Duration, f: impl FnOnce() -> R) -> R {
    if TIMED {
        let t0 = Instant::now();
        let r = f();
        *acc += t0.elapsed();
        r
    } else {
        f()
    }
}

impl Run {
    fn new(comp: &Component, inst: InstanceCS, base: usize) -> Run {
        use ConnectorKind::{Input, Output};
        let ints = [VarType::Integer, VarType::Enumeration];
        Run {
            inst,
            real_in: Io::new(comp, base, Input, &[VarType::Real]),
            int_in: Io::new(comp, base, Input, &ints),
            bool_in: Io::new(comp, base, Input, &[VarType::Boolean]),
            real_out: Io::new(comp, base, Output, &[VarType::Real]),
            int_out: Io::new(comp, base, Output, &ints),
            bool_out: Io::new(comp, base, Output, &[VarType::Boolean]),
        }
    }

    fn initialize(&mut self, comp: &Component, start: f64) -> Result<(), CallError> {
        let inst = &mut self.inst;
        inst.setup_experiment(None, start, None)
            .map_err(|e| ("fmi2SetupExperiment", e))?;
        let mut later = Vec::new();
        for (k, value) in &comp.parameters {
            let v = &comp.fmu.variables[*k];
            if v.settable_in_instantiated() {
                set_value(inst, v.vr, value)?;
            } else {
                later.push((v.vr, value));
            }
        }
        inst.enter_initialization_mode()
            .map_err(|e| ("fmi2EnterInitializationMode", e))?;
        for (vr, value) in later {
            set_value(inst, vr, value)?;
        }
        inst.exit_initialization_mode()
            .map_err(|e| ("fmi2ExitInitializationMode", e))?;
        Ok(())
    }

    #[inline]
    fn step<const TIMED: bool>(
        &mut self,
        values: &mut [f64],
        time: f64,
        h: f64,
        fmu_time: &mut Duration,
    ) -> Result<(), CallError> {
        let inst = &mut self.inst;
        if !self.real_in.vrs.is_empty() {
            let io = &mut self.real_in;
            for (b, &s) in io.buf.iter_mut().zip(&io.slots) {
                *b = values[s];
            }
            timed::<TIMED, _>(fmu_time, || inst.set_real(&io.vrs, &io.buf))
                .map_err(|e| ("fmi2SetReal", e))?;
        }
        if !self.int_in.vrs.is_empty() {
            let io = &mut self.int_in;
            for (b, &s) in io.buf.iter_mut().zip(&io.slots) {
                *b = values[s] as i32;
            }
            timed::<TIMED, _>(fmu_time, || inst.set_integer(&io.vrs, &io.buf))
                .map_err(|e| ("fmi2SetInteger", e))?;
        }
        if !self.bool_in.vrs.is_empty() {
            let io = &mut self.bool_in;
            for (b, &s) in io.buf.iter_mut().zip(&io.slots) {
                *b = (values[s] != 0.0) as i32;
            }
            timed::<TIMED, _>(fmu_time, || inst.set_boolean(&io.vrs, &io.buf))
                .map_err(|e| ("fmi2SetBoolean", e))?;
        }
        match timed::<TIMED, _>(fmu_time, || inst.do_step(time, h, true)) {
            Ok(Fmi2Res::OK) | Ok(Fmi2Res::Warning) => {}
            Ok(Fmi2Res::Pending) => return Err(("fmi2DoStep (asynchronous)", Fmi2Error::Error)),
            Err(e) => return Err(("fmi2DoStep", e)),
        }
        if !self.real_out.vrs.is_empty() {
            let io = &mut self.real_out;
            timed::<TIMED, _>(fmu_time, || inst.get_real(&io.vrs, &mut io.buf))
                .map_err(|e| ("fmi2GetReal", e))?;
            for (b, &s) in io.buf.iter().zip(&io.slots) {
                values[s] = *b;
            }
        }
        if !self.int_out.vrs.is_empty() {
            let io = &mut self.int_out;
            timed::<TIMED, _>(fmu_time, || inst.get_integer(&io.vrs, &mut io.buf))
                .map_err(|e| ("fmi2GetInteger", e))?;
            for (b, &s) in io.buf.iter().zip(&io.slots) {
                values[s] = *b as f64;
            }
        }
        if !self.bool_out.vrs.is_empty() {
            let io = &mut self.bool_out;
            timed::<TIMED, _>(fmu_time, || inst.get_boolean(&io.vrs, &mut io.buf))
                .map_err(|e| ("fmi2GetBoolean", e))?;
            for (b, &s) in io.buf.iter().zip(&io.slots) {
                values[s] = if *b != 0 { 1.0 } else { 0.0 };
            }
        }
        Ok(())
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
            let text = match v {
                Value::Real(x) => format!("{x:?}"),
                Value::Integer(i) => i.to_string(),
                Value::Boolean(b) => b.to_string(),
                Value::String(s) => s.clone(),
            };
            out.insert(format!("{}.{}", c.name, c.fmu.variables[*k].name), text);
        }
    }
    out
}
