//! A closed loop, plant + tracking controller, as a value: which controller, the reference it
//! tracks, the plant's and the controller's parameters, the link, and what is recorded. It
//! writes the SSP 1.0 package that `quadload ssp` ships and `quadload demo` flies.
//!
//! What must hold:
//! - the connectors, their kinds and types come from the model descriptions: every controller
//!   input is connected from the plant output of the same name, every plant input from the
//!   controller output of the same name; a name that is not in a description is an error
//!   here, never a connector the master would refuse later;
//! - the controller's connections come first, so that Gauss-Seidel (connection order) steps
//!   the controller first and its command reaches the plant without delay;
//! - the reference is parsed once ([`ReferenceTable`]) and written once, into the controller
//!   FMU's resources, as the same text;
//! - the SSD validates against the SSP 1.0 schema that fmpy ships, and
//!   `fmpy.ssp.simulation.simulate_ssp` runs the package unchanged.

use std::fmt::Write as _;
use std::io::Write;
use std::path::{Path, PathBuf};

use quadload_fmu_controller::{lqr_description, mpc_description};
use quadload_master::ssd::EXPERIMENT_ANNOTATION;
use quadload_model_description::{Causality, ModelInfo, Start, ValueType};
use quadload_physics::taut::STATE_NAMES;
use quadload_physics::{Link, Params};
use quadload_plant::model_description as plant_description;
use quadload_reference::corridor::Corridor;
use quadload_reference::Reference;
use zip::write::SimpleFileOptions;

use crate::error::CliError;
use crate::package::{self, FmuSpec};

/// The tracking controllers the project ships.
#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Controller {
    /// LqrTracker.fmu (paper eqs. 7-9).
    Lqr,
    /// MpcTracker.fmu (paper eq. 10).
    Mpc,
}

impl Controller {
    pub const ALL: [Controller; 2] = [Controller::Lqr, Controller::Mpc];

    /// The name used on the command line and in file names (`lqr`, `mpc`).
    pub fn name(self) -> &'static str {
        match self {
            Controller::Lqr => "lqr",
            Controller::Mpc => "mpc",
        }
    }

    /// Its FMU.
    pub fn fmu(self) -> FmuSpec {
        match self {
            Controller::Lqr => package::LQR,
            Controller::Mpc => package::MPC,
        }
    }

    /// Its model description's generated table.
    pub fn model(self) -> &'static ModelInfo {
        self.fmu().model
    }

    /// Its declared thrust limits `(F_min, F_max)`.
    pub fn default_limits(self) -> (f64, f64) {
        match self {
            Controller::Lqr => (lqr_description::START.F_min, lqr_description::START.F_max),
            Controller::Mpc => (mpc_description::START.F_min, mpc_description::START.F_max),
        }
    }

    /// Its parameters holding the thrust limits, `(F_min, F_max)`.
    fn limit_names(self) -> (&'static str, &'static str) {
        match self {
            Controller::Lqr => (
                lqr_description::RealVariable::F_MIN.name(),
                lqr_description::RealVariable::F_MAX.name(),
            ),
            Controller::Mpc => (
                mpc_description::RealVariable::F_MIN.name(),
                mpc_description::RealVariable::F_MAX.name(),
            ),
        }
    }

    /// Outputs recorded beyond the connected commands: the reference's load position and
    /// the tracking error.
    pub fn recorded(self) -> [&'static str; 3] {
        match self {
            Controller::Lqr => {
                use lqr_description::RealVariable as V;
                [
                    V::Y_L_REF.name(),
                    V::Z_L_REF.name(),
                    V::TRACKING_ERROR.name(),
                ]
            }
            Controller::Mpc => {
                use mpc_description::RealVariable as V;
                [
                    V::Y_L_REF.name(),
                    V::Z_L_REF.name(),
                    V::TRACKING_ERROR.name(),
                ]
            }
        }
    }

    /// The closed loop's system name, also the `.ssp` file's stem (`QuadLoadLqr`).
    pub fn system_name(self) -> &'static str {
        match self {
            Controller::Lqr => "QuadLoadLqr",
            Controller::Mpc => "QuadLoadMpc",
        }
    }
}

impl std::fmt::Display for Controller {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// A reference parsed once, with the table text that the controller FMU embeds, and the
/// plan's corridor (the MPC's obstacle rows) when there is one.
#[derive(Clone, Debug)]
pub struct ReferenceTable {
    pub reference: Reference,
    pub csv: String,
    /// The text of the plan's `corridor.csv` (checked), embedded in the MPC beside the
    /// reference.
    pub corridor: Option<String>,
}

impl ReferenceTable {
    /// A `reference.csv` file: parsed (and so checked) once; its text is embedded unchanged.
    /// The `corridor.csv` that `quadload plan` writes beside it comes along when it exists.
    pub fn load(path: &Path) -> Result<Self, CliError> {
        let csv = std::fs::read_to_string(path).map_err(|e| CliError::io(path, e))?;
        let reference = Reference::parse(&csv, &path.display().to_string())?;
        let beside = path.with_file_name(CORRIDOR_FILE);
        let table = Self {
            reference,
            csv,
            corridor: None,
        };
        if beside.is_file() {
            table.with_corridor_file(&beside)
        } else {
            Ok(table)
        }
    }

    /// A reference held in memory (a plan just solved); `params` is the planner's model,
    /// which gives the table's tension column.
    pub fn from_reference(reference: Reference, params: &Params) -> Self {
        let csv = reference.to_csv(params);
        Self {
            reference,
            csv,
            corridor: None,
        }
    }

    /// With the corridor of `path` (parsed, and so checked, once).
    pub fn with_corridor_file(mut self, path: &Path) -> Result<Self, CliError> {
        let text = std::fs::read_to_string(path).map_err(|e| CliError::io(path, e))?;
        Corridor::parse(&text, &path.display().to_string())?;
        self.corridor = Some(text);
        Ok(self)
    }

    /// The files a controller FMU embeds under `resources/`.
    pub fn resources(&self, spec: &FmuSpec) -> Vec<(String, Vec<u8>)> {
        let mut files = Vec::new();
        if spec.takes_reference {
            files.push(("reference.csv".to_string(), self.csv.as_bytes().to_vec()));
        }
        if let (true, Some(corridor)) = (spec.takes_corridor, &self.corridor) {
            files.push((CORRIDOR_FILE.to_string(), corridor.as_bytes().to_vec()));
        }
        files
    }
}

/// The corridor's file name, beside the reference and in the MPC's resources.
pub const CORRIDOR_FILE: &str = "corridor.csv";

/// Plant outputs recorded beyond the connected state (unconnected output connectors).
pub const PLANT_RECORDED: [&str; 4] = [
    plant_description::RealVariable::Y_Q.name(),
    plant_description::RealVariable::Z_Q.name(),
    plant_description::RealVariable::T.name(),
    plant_description::BooleanVariable::CABLE_SLACK.name(),
];
/// The MPC's solve-time output, recorded on request.
pub const QP_SOLVE_TIME: &str = mpc_description::RealVariable::QP_SOLVE_TIME.name();

/// A closed loop to package.
#[derive(Clone, Debug)]
pub struct ClosedLoop {
    pub controller: Controller,
    pub reference: ReferenceTable,
    /// The plant's load mass (kg); the controllers' model keeps its own.
    pub plant_m_l: f64,
    /// The controller's rotor thrust limits (N).
    pub f_min: f64,
    pub f_max: f64,
    /// The plant's link; a rigid rod binds `rigid_rod = true`, a cable binds nothing.
    pub link: Link,
    /// Further controller outputs to record (e.g. the MPC's `qp_solve_time`); each must be an
    /// output of the controller's model description.
    pub extra_outputs: Vec<String>,
    /// The paper's controller or ours (their parameters bound); `None`: the FMU's own start
    /// values, and nothing bound.
    pub variant: Option<Variant>,
}

/// Start time of the closed loop's DefaultExperiment, and the time flown past the
/// reference's end.
pub const AFTER_REFERENCE: f64 = 2.0;

/// One `ssd:Connector`: name, kind, type.
struct Connector {
    name: String,
    kind: &'static str,
    value_type: ValueType,
}

fn connector(md: &ModelInfo, name: &str) -> Result<Connector, CliError> {
    let v = md
        .variable_by_name(name)
        .ok_or_else(|| CliError::ModelDescription {
            model: md.model_identifier.to_string(),
            message: format!("no variable {name}"),
        })?;
    let kind = match v.causality {
        Causality::Input => "input",
        Causality::Output => "output",
        other => {
            return Err(CliError::ModelDescription {
                model: md.model_identifier.to_string(),
                message: format!("{name} is a {other:?}, not an input or output"),
            })
        }
    };
    Ok(Connector {
        name: name.to_string(),
        kind,
        value_type: v.value_type,
    })
}

fn names_with(md: &ModelInfo, causality: Causality) -> Vec<String> {
    md.variables
        .iter()
        .filter(|v| v.causality == causality)
        .map(|v| v.name.to_string())
        .collect()
}

fn connectors_xml(list: &[Connector]) -> String {
    let mut s = String::from("      <ssd:Connectors>\n");
    for c in list {
        let _ = writeln!(
            s,
            "        <ssd:Connector name=\"{}\" kind=\"{}\"><ssc:{:?}/></ssd:Connector>",
            c.name, c.kind, c.value_type
        );
    }
    s.push_str("      </ssd:Connectors>\n");
    s
}

/// A parameter value bound inline in an SSD.
#[derive(Clone, Debug, PartialEq)]
pub enum Bound {
    Real(f64),
    Integer(i32),
    Boolean(bool),
}

/// One `ssd:ParameterBinding` with inline values.
fn binding_xml(set_name: &str, values: &[(String, Bound)]) -> String {
    let mut s = String::new();
    s.push_str("      <ssd:ParameterBindings>\n        <ssd:ParameterBinding>\n          <ssd:ParameterValues>\n");
    let _ = writeln!(
        s,
        "            <ssv:ParameterSet version=\"1.0\" name=\"{set_name}\">\n              <ssv:Parameters>"
    );
    for (name, value) in values {
        let (kind, text) = match value {
            Bound::Real(v) => ("Real", format!("{v:?}")),
            Bound::Integer(v) => ("Integer", v.to_string()),
            Bound::Boolean(v) => ("Boolean", v.to_string()),
        };
        let _ = writeln!(
            s,
            "                <ssv:Parameter name=\"{name}\"><ssv:{kind} value=\"{text}\"/></ssv:Parameter>"
        );
    }
    s.push_str("              </ssv:Parameters>\n            </ssv:ParameterSet>\n          </ssd:ParameterValues>\n        </ssd:ParameterBinding>\n      </ssd:ParameterBindings>\n");
    s
}

/// Which tracking controllers fly: the paper's, or ours.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Variant {
    /// The paper's: per-rotor clipping, no force estimate, the LQR's per-point gains, an
    /// obstacle-blind MPC.
    Paper,
    /// Ours: the moment first, offset-free tracking, the LQR's time-varying gains, the MPC's
    /// obstacle rows from the plan's corridor.
    Ours,
}

impl Variant {
    pub const ALL: [Variant; 2] = [Variant::Paper, Variant::Ours];

    /// The name in file names and the report (`paper`, `ours`).
    pub fn name(self) -> &'static str {
        match self {
            Variant::Paper => "paper",
            Variant::Ours => "ours",
        }
    }

    /// The controller parameters that make `controller` this variant.
    pub fn bindings(self, controller: Controller) -> Vec<(String, Bound)> {
        let ours = self == Variant::Ours;
        let (keep_moment, offset_free, lqr_mode) = match controller {
            Controller::Lqr => {
                use lqr_description::{BooleanVariable as B, IntegerVariable as I};
                (
                    B::KEEP_MOMENT.name(),
                    B::OFFSET_FREE.name(),
                    Some(I::LQR_MODE.name()),
                )
            }
            Controller::Mpc => {
                use mpc_description::BooleanVariable as B;
                (B::KEEP_MOMENT.name(), B::OFFSET_FREE.name(), None)
            }
        };
        let mut values = vec![
            (keep_moment.to_string(), Bound::Boolean(ours)),
            (offset_free.to_string(), Bound::Boolean(ours)),
        ];
        if controller == Controller::Mpc {
            // The paper's MPC is obstacle-blind; ours keeps the bodies inside the corridor.
            values.push((
                mpc_description::BooleanVariable::OBSTACLE_CONSTRAINTS
                    .name()
                    .to_string(),
                Bound::Boolean(ours),
            ));
        }
        if let Some(name) = lqr_mode {
            // 1: the paper's per-point gains; 2: the time-varying LQR along the reference.
            values.push((name.to_string(), Bound::Integer(if ours { 2 } else { 1 })));
        }
        values
    }
}

impl std::fmt::Display for Variant {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

impl ClosedLoop {
    /// The closed loop with the plant's and the controller's own defaults (load mass, thrust
    /// limits, a cable) and nothing extra recorded.
    pub fn new(controller: Controller, reference: ReferenceTable) -> Self {
        let (f_min, f_max) = controller.default_limits();
        Self {
            controller,
            reference,
            plant_m_l: plant_description::START.m_L,
            f_min,
            f_max,
            link: Link::Cable,
            extra_outputs: Vec::new(),
            variant: None,
        }
    }

    /// Checks the values a user gave; the message names the option.
    pub fn validate(&self) -> Result<(), CliError> {
        let bad = |option, value: f64, expected: &str| CliError::BadOption {
            option,
            value: value.to_string(),
            expected: expected.to_string(),
        };
        for (option, value) in [
            ("--plant-m-L", self.plant_m_l),
            ("--f-max", self.f_max),
            ("--f-min", self.f_min),
        ] {
            if !value.is_finite() {
                return Err(bad(option, value, "must be finite"));
            }
        }
        if self.plant_m_l <= 0.0 {
            return Err(bad("--plant-m-L", self.plant_m_l, "must be positive"));
        }
        // The values bound in the package must lie in the ranges the FMUs declare, or the
        // package fails at t = 0 when the FMU refuses them.
        let (f_min_name, f_max_name) = self.controller.limit_names();
        for (option, model, name, value) in [
            (
                "--plant-m-L",
                &plant_description::MODEL,
                plant_description::RealVariable::M_L.name(),
                self.plant_m_l,
            ),
            ("--f-min", self.controller.model(), f_min_name, self.f_min),
            ("--f-max", self.controller.model(), f_max_name, self.f_max),
        ] {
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
        self.controller.system_name()
    }

    /// The text of `SystemStructure.ssd`.
    pub fn system_structure(&self) -> Result<String, CliError> {
        let plant = &plant_description::MODEL;
        let tracker = self.controller.model();
        let measured = names_with(tracker, Causality::Input);
        let commands = names_with(plant, Causality::Input);

        let mut plant_connectors = Vec::new();
        for name in measured.iter().map(String::as_str).chain(PLANT_RECORDED) {
            plant_connectors.push(connector(plant, name)?);
        }
        for name in &commands {
            plant_connectors.push(connector(plant, name)?);
        }
        let mut tracker_connectors = Vec::new();
        for name in measured.iter().chain(&commands) {
            tracker_connectors.push(connector(tracker, name)?);
        }
        for name in self
            .controller
            .recorded()
            .into_iter()
            .chain(self.extra_outputs.iter().map(String::as_str))
        {
            tracker_connectors.push(connector(tracker, name)?);
        }

        let x0 = &self.reference.reference.states[0];
        let mut plant_values = vec![(
            plant_description::RealVariable::M_L.name().to_string(),
            Bound::Real(self.plant_m_l),
        )];
        // The plant's state outputs that the controller measures start at the reference's
        // first knot.
        for name in &measured {
            let k = STATE_NAMES.iter().position(|s| s == name).ok_or_else(|| {
                CliError::ModelDescription {
                    model: tracker.model_identifier.to_string(),
                    message: format!("input {name} is not a state of the plant"),
                }
            })?;
            plant_values.push((name.clone(), Bound::Real(x0[k])));
        }
        if self.link == Link::RigidRod {
            plant_values.push((
                plant_description::BooleanVariable::RIGID_ROD
                    .name()
                    .to_string(),
                Bound::Boolean(true),
            ));
        }
        let tracker_id = &tracker.model_identifier;
        let (f_min_name, f_max_name) = self.controller.limit_names();
        let start = self.reference.reference.start_time();
        let stop = self.reference.reference.end_time() + AFTER_REFERENCE;

        let mut s = String::new();
        s.push_str("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n");
        let _ = writeln!(
            s,
            "<ssd:SystemStructureDescription xmlns:ssc=\"http://ssp-standard.org/SSP1/SystemStructureCommon\" \
             xmlns:ssd=\"http://ssp-standard.org/SSP1/SystemStructureDescription\" \
             xmlns:ssv=\"http://ssp-standard.org/SSP1/SystemStructureParameterValues\" \
             version=\"1.0\" name=\"{}\" generationTool=\"quadload ssp\">",
            self.system_name()
        );
        let _ = writeln!(
            s,
            "  <ssd:System name=\"closed_loop\" description=\"{} tracked by {tracker_id}\">\n    <ssd:Elements>",
            plant.model_identifier
        );
        let _ = writeln!(
            s,
            "    <ssd:Component name=\"plant\" type=\"application/x-fmu-sharedlibrary\" source=\"resources/{}.fmu\">",
            plant.model_identifier
        );
        s.push_str(&connectors_xml(&plant_connectors));
        s.push_str(&binding_xml("plant", &plant_values));
        s.push_str("    </ssd:Component>\n");
        let _ = writeln!(
            s,
            "    <ssd:Component name=\"controller\" type=\"application/x-fmu-sharedlibrary\" source=\"resources/{tracker_id}.fmu\">"
        );
        s.push_str(&connectors_xml(&tracker_connectors));
        let mut controller_values = vec![
            (f_min_name.to_string(), Bound::Real(self.f_min)),
            (f_max_name.to_string(), Bound::Real(self.f_max)),
        ];
        if let Some(variant) = self.variant {
            controller_values.extend(variant.bindings(self.controller));
        }
        s.push_str(&binding_xml("controller", &controller_values));
        s.push_str("    </ssd:Component>\n    </ssd:Elements>\n    <ssd:Connections>\n");
        // The controller's connections first (see the module documentation).
        for name in &commands {
            let _ = writeln!(
                s,
                "      <ssd:Connection startElement=\"controller\" startConnector=\"{name}\" endElement=\"plant\" endConnector=\"{name}\"/>"
            );
        }
        for name in &measured {
            let _ = writeln!(
                s,
                "      <ssd:Connection startElement=\"plant\" startConnector=\"{name}\" endElement=\"controller\" endConnector=\"{name}\"/>"
            );
        }
        s.push_str("    </ssd:Connections>\n  </ssd:System>\n");
        // The communication step is the controller's sample period, recorded where SSP 1.0
        // (as fmpy validates it) allows: an annotation of the DefaultExperiment.
        let step = match tracker.variable_by_name("sample_period").map(|v| &v.start) {
            Some(Start::Real(dt)) => *dt,
            _ => {
                return Err(CliError::ModelDescription {
                    model: tracker.model_identifier.to_string(),
                    message: "no Real sample_period with a start value".into(),
                })
            }
        };
        let _ = writeln!(
            s,
            "  <ssd:DefaultExperiment startTime=\"{start:?}\" stopTime=\"{stop:?}\">\n    \
             <ssd:Annotations>\n      <ssc:Annotation type=\"{EXPERIMENT_ANNOTATION}\">\n        \
             <quadload:FixedStepMaster xmlns:quadload=\"urn:quadload:ssp\" stepSize=\"{step:?}\"/>\n      \
             </ssc:Annotation>\n    </ssd:Annotations>\n  </ssd:DefaultExperiment>"
        );
        s.push_str("</ssd:SystemStructureDescription>\n");
        Ok(s)
    }

    /// Writes `out/<system name>.ssp`: the SSD and, under `resources/`, the plant FMU and the
    /// controller FMU with the reference embedded. Returns the path written; on failure
    /// nothing valid-looking is left behind.
    pub fn write_ssp(&self, out: &Path, lib_dirs: &[PathBuf]) -> Result<PathBuf, CliError> {
        self.validate()?;
        let ssd = self.system_structure()?;
        // The FMUs, built into a scratch folder with the project's own packaging.
        let scratch = tempfile::Builder::new()
            .prefix("quadload-ssp")
            .tempdir()
            .map_err(|e| CliError::io(&std::env::temp_dir(), e))?;
        let spec = self.controller.fmu();
        let embedded = self.reference.resources(&spec);
        let plant_fmu = package::write_fmu(&package::PLANT, lib_dirs, scratch.path(), &[])?;
        let tracker_fmu = package::write_fmu(&spec, lib_dirs, scratch.path(), &embedded)?;

        std::fs::create_dir_all(out).map_err(|e| CliError::io(out, e))?;
        let name = format!("{}.ssp", self.system_name());
        let target = out.join(&name);
        let partial = out.join(format!(".{name}.partial"));
        let written = write_archive(&partial, &ssd, &[&plant_fmu, &tracker_fmu]);
        package::commit_partial(written, &partial, target)
    }
}

fn write_archive(path: &Path, ssd: &str, fmus: &[&Path]) -> Result<(), CliError> {
    let file = std::fs::File::create(path).map_err(|e| CliError::io(path, e))?;
    let mut zip = zip::ZipWriter::new(file);
    let opts = SimpleFileOptions::default().compression_method(zip::CompressionMethod::Deflated);
    let err = |e: zip::result::ZipError| CliError::io(path, e);
    let ioerr = |e: std::io::Error| CliError::io(path, e);
    zip.start_file("SystemStructure.ssd", opts).map_err(err)?;
    zip.write_all(ssd.as_bytes()).map_err(ioerr)?;
    zip.add_directory("resources/", opts).map_err(err)?;
    for fmu in fmus {
        let bytes = std::fs::read(fmu).map_err(|e| CliError::io(fmu, e))?;
        let name = fmu.file_name().and_then(|n| n.to_str()).unwrap_or("x.fmu");
        // FMUs are zip archives already: stored, not deflated again.
        zip.start_file(
            format!("resources/{name}"),
            SimpleFileOptions::default().compression_method(zip::CompressionMethod::Stored),
        )
        .map_err(err)?;
        zip.write_all(&bytes).map_err(ioerr)?;
    }
    zip.finish().map_err(err)?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use quadload_physics::State;

    fn loop_of(controller: Controller) -> ClosedLoop {
        let reference = Reference {
            times: vec![0.0, 3.0],
            states: vec![State::zeros(), State::zeros()],
            inputs: vec![Default::default(), Default::default()],
        };
        let table = ReferenceTable::from_reference(reference, &Params::default());
        ClosedLoop::new(controller, table)
    }

    #[test]
    fn extras_are_opt_in() {
        let plain = loop_of(Controller::Mpc).system_structure().unwrap();
        assert!(!plain.contains("rigid_rod") && !plain.contains("qp_solve_time"));
        let mut mpc = loop_of(Controller::Mpc);
        mpc.link = Link::RigidRod;
        mpc.extra_outputs.push("qp_solve_time".into());
        let mpc = mpc.system_structure().unwrap();
        assert!(mpc.contains(
            "<ssv:Parameter name=\"rigid_rod\"><ssv:Boolean value=\"true\"/></ssv:Parameter>"
        ));
        assert!(mpc.contains("<ssd:Connector name=\"qp_solve_time\" kind=\"output\">"));
        let mut lqr = loop_of(Controller::Lqr);
        lqr.link = Link::RigidRod;
        let lqr = lqr.system_structure().unwrap();
        assert!(lqr.contains("rigid_rod") && !lqr.contains("qp_solve_time"));
    }

    #[test]
    fn an_output_the_controller_lacks_is_refused_by_name() {
        let mut lqr = loop_of(Controller::Lqr);
        lqr.extra_outputs.push("qp_solve_time".into());
        let e = lqr.system_structure().unwrap_err().to_string();
        assert!(
            e.contains("LqrTracker") && e.contains("qp_solve_time"),
            "{e}"
        );
    }

    #[test]
    fn every_measurement_and_command_is_connected_by_name() {
        let ssd = loop_of(Controller::Lqr).system_structure().unwrap();
        for state in quadload_physics::taut::STATE_NAMES {
            assert!(ssd.contains(&format!(
                "startElement=\"plant\" startConnector=\"{state}\" endElement=\"controller\" endConnector=\"{state}\""
            )));
        }
        let first_connection = ssd.find("<ssd:Connection ").unwrap();
        assert!(ssd[first_connection..]
            .starts_with("<ssd:Connection startElement=\"controller\" startConnector=\"F1\""));
        assert!(ssd.contains("<ssd:Connector name=\"cable_slack\" kind=\"output\"><ssc:Boolean/>"));
        assert!(ssd.contains("stopTime=\"5.0\""));
    }
}
