//! A closed loop, plant + tracking controller, as a value: which controller, the reference it
//! tracks, the plant's and the controller's parameters, the link, and what is recorded. It
//! writes the SSP 1.0 package that `quadload ssp` ships and `quadload demo` flies.
//!
//! What must hold:
//! - the connectors, their kinds and types come from the model descriptions: every controller
//!   input is connected from the plant output of the same name, every plant input the
//!   controller outputs from that output; the others (the disturbance forces) are left at
//!   their start values, 0, or declared free connectors for the master to drive
//!   ([`ClosedLoop::free_inputs`]); a name that is not in a description is an error here,
//!   never a connector the master would refuse later;
//! - the controller's connections come first, so that Gauss-Seidel (connection order) steps
//!   the controller first and its command reaches the plant without delay;
//! - the reference is parsed once ([`ReferenceTable`]) and written once, into the controller
//!   FMU's resources, as the same text;
//! - the SSD validates against the SSP 1.0 schema that fmpy ships, and
//!   `fmpy.ssp.simulation.simulate_ssp` runs the package unchanged.

use std::fmt::Write as _;
use std::io::Write;
use std::path::{Path, PathBuf};

use quadload_fmu_controller::{lqr_description, mpc_description, quadrotor_lqr_description};
use quadload_fmu_quadrotor::model_description as quadrotor_description;
use quadload_master::ssd::EXPERIMENT_ANNOTATION;
use quadload_model_description::{Causality, ModelInfo, Start, ValueType};
use quadload_physics::quadrotor::QuadrotorParams;
use quadload_physics::taut::STATE_NAMES;
use quadload_physics::{Link, Params, Vehicle};
use quadload_plant::model_description as plant_description;
use quadload_reference::corridor::Corridor;
use quadload_reference::Reference;
use zip::write::SimpleFileOptions;

use crate::error::CliError;
use crate::package::{self, FmuSpec};

/// The tracking controllers the project ships, for each vehicle ([`Rig`]).
#[derive(
    clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize,
)]
#[serde(rename_all = "lowercase")]
pub enum Controller {
    /// LqrTracker.fmu (paper eqs. 7-9), QuadrotorLqr.fmu.
    Lqr,
    /// MpcTracker.fmu (paper eq. 10), QuadrotorMpc.fmu.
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

    fn index(self) -> usize {
        match self {
            Controller::Lqr => 0,
            Controller::Mpc => 1,
        }
    }
}

/// One vehicle's closed loop as data: its plant FMU, its controller FMUs and what is
/// recorded. Everything else about a closed loop (connections by name, bindings, the
/// experiment) is written once for all rigs; a third vehicle adds a rig.
#[derive(Debug)]
pub struct Rig {
    /// The vehicle (`Vehicle::NAME`) whose reference tables the controllers read.
    pub vehicle: &'static str,
    /// Its states in the reference's order, named as the plant's outputs.
    pub states: &'static [&'static str],
    pub plant: FmuSpec,
    /// The LQR's and the MPC's FMU, in [`Controller::ALL`]'s order.
    pub controllers: [FmuSpec; 2],
    /// The closed loops' system names, the `.ssp` files' stems, in the same order.
    pub system_names: [&'static str; 2],
    /// Plant outputs recorded beyond the connected state (unconnected output connectors).
    pub plant_recorded: &'static [&'static str],
    /// Controller outputs recorded beyond the commands: the reference's tracked position
    /// (`y`, `z`) and the tracking error; both controllers of a rig name them alike.
    pub controller_recorded: [&'static str; 3],
    /// The plant's load-mass parameter, when it has a load.
    pub load_mass: Option<&'static str>,
    /// The plant's Boolean choosing a rigid rod over a cable, when it has a link.
    pub rigid_rod: Option<&'static str>,
}

/// The quadrotor with a load: QuadLoadPlant with LqrTracker or MpcTracker.
pub static LOAD_RIG: Rig = Rig {
    vehicle: <Params as Vehicle<8, 2>>::NAME,
    states: &STATE_NAMES,
    plant: package::PLANT,
    controllers: [package::LQR, package::MPC],
    system_names: ["QuadLoadLqr", "QuadLoadMpc"],
    plant_recorded: &PLANT_RECORDED,
    controller_recorded: {
        use lqr_description::RealVariable as V;
        [
            V::Y_L_REF.name(),
            V::Z_L_REF.name(),
            V::TRACKING_ERROR.name(),
        ]
    },
    load_mass: Some(plant_description::RealVariable::M_L.name()),
    rigid_rod: Some(plant_description::BooleanVariable::RIGID_ROD.name()),
};

/// The plain quadrotor: QuadrotorPlant with QuadrotorLqr or QuadrotorMpc.
pub static QUADROTOR_RIG: Rig = Rig {
    vehicle: <QuadrotorParams as Vehicle<6, 2>>::NAME,
    states: &<QuadrotorParams as Vehicle<6, 2>>::STATE_NAMES,
    plant: package::QUADROTOR,
    controllers: [package::QUADROTOR_LQR, package::QUADROTOR_MPC],
    system_names: ["QuadrotorLqr", "QuadrotorMpc"],
    plant_recorded: &[
        quadrotor_description::RealVariable::F.name(),
        quadrotor_description::RealVariable::M.name(),
    ],
    controller_recorded: {
        use quadrotor_lqr_description::RealVariable as V;
        [V::Y_REF.name(), V::Z_REF.name(), V::TRACKING_ERROR.name()]
    },
    load_mass: None,
    rigid_rod: None,
};

/// A vehicle that flies in closed loops: its [`Rig`].
pub trait RigVehicle<const NX: usize, const NU: usize>: Vehicle<NX, NU> {
    fn rig() -> &'static Rig;
}

impl RigVehicle<8, 2> for Params {
    fn rig() -> &'static Rig {
        &LOAD_RIG
    }
}

impl RigVehicle<6, 2> for QuadrotorParams {
    fn rig() -> &'static Rig {
        &QUADROTOR_RIG
    }
}

impl Rig {
    /// The FMU of `controller`.
    pub fn controller(&self, controller: Controller) -> &FmuSpec {
        &self.controllers[controller.index()]
    }

    /// The closed loop's system name (`QuadLoadLqr`), the stem of the `.ssp` file.
    pub fn system_name(&self, controller: Controller) -> &'static str {
        self.system_names[controller.index()]
    }
}

/// The declared start value of `model`'s Real variable `name`.
fn real_start(model: &ModelInfo, name: &str) -> Result<f64, CliError> {
    match model.variable_by_name(name).map(|v| &v.start) {
        Some(Start::Real(v)) => Ok(*v),
        _ => Err(CliError::ModelDescription {
            model: model.model_identifier.to_string(),
            message: format!("no Real {name} with a start value"),
        }),
    }
}

/// The controllers' parameters holding the thrust limits (both vehicles' controllers name
/// them alike).
const LIMIT_NAMES: (&str, &str) = (
    lqr_description::RealVariable::F_MIN.name(),
    lqr_description::RealVariable::F_MAX.name(),
);

impl std::fmt::Display for Controller {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// A reference of vehicle `V` parsed once, with the table text that its controller FMUs
/// embed, and the plan's corridor (the MPC's obstacle rows) when there is one. By default the
/// load vehicle's.
#[derive(Clone, Debug)]
pub struct ReferenceTable<const NX: usize = 8, const NU: usize = 2> {
    /// The closed loop of the vehicle whose states the table holds: only that vehicle's
    /// controllers embed it.
    pub rig: &'static Rig,
    pub reference: Reference<NX, NU>,
    pub csv: String,
    /// The text of the plan's `corridor.csv` (checked), embedded in the MPC beside the
    /// reference.
    pub corridor: Option<String>,
}

impl ReferenceTable {
    /// A load vehicle's `reference.csv` ([`ReferenceTable::load_for`]).
    pub fn load(path: &Path) -> Result<Self, CliError> {
        Self::load_for::<Params>(path)
    }
}

impl<const NX: usize, const NU: usize> ReferenceTable<NX, NU> {
    /// Vehicle `V`'s `reference.csv` file: parsed (and so checked) once; its text is embedded
    /// unchanged. The `corridor.csv` that `quadload plan` writes beside it comes along when
    /// it exists.
    pub fn load_for<V: RigVehicle<NX, NU>>(path: &Path) -> Result<Self, CliError> {
        let csv = std::fs::read_to_string(path).map_err(|e| CliError::io(path, e))?;
        let reference = Reference::parse_for::<V>(&csv, &path.display().to_string())?;
        let beside = path.with_file_name(CORRIDOR_FILE);
        let table = Self {
            rig: V::rig(),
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

    /// A reference held in memory (a plan just solved); `vehicle` is the planner's model,
    /// which gives the table's derived columns (the load vehicle's tension).
    pub fn from_reference<V: RigVehicle<NX, NU>>(
        reference: Reference<NX, NU>,
        vehicle: &V,
    ) -> Self {
        let csv = reference.to_csv(vehicle);
        Self {
            rig: V::rig(),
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

    /// The files a controller FMU embeds under `resources/`: none for an FMU of another
    /// vehicle, whose controllers could not read this table.
    pub fn resources(&self, spec: &FmuSpec) -> Vec<(String, Vec<u8>)> {
        let mut files = Vec::new();
        if spec.vehicle != self.rig.vehicle {
            return files;
        }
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

/// The load plant's outputs recorded beyond the connected state.
pub const PLANT_RECORDED: [&str; 4] = [
    plant_description::RealVariable::Y_Q.name(),
    plant_description::RealVariable::Z_Q.name(),
    plant_description::RealVariable::T.name(),
    plant_description::BooleanVariable::CABLE_SLACK.name(),
];
/// The MPC's solve-time output, recorded on request.
pub const QP_SOLVE_TIME: &str = mpc_description::RealVariable::QP_SOLVE_TIME.name();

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
    pub fn validate(&self) -> Result<(), CliError> {
        let bad = |option, value: f64, expected: &str| CliError::BadOption {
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
            return Err(CliError::NotApplicable {
                option: "--rigid-rod",
                reason: "applies to a plant with a load only",
            });
        }
        for (option, value) in [("--f-max", self.f_max), ("--f-min", self.f_min)] {
            if !value.is_finite() {
                return Err(bad(option, value, "must be finite"));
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

    /// The text of `SystemStructure.ssd`.
    pub fn system_structure(&self) -> Result<String, CliError> {
        let rig = self.rig();
        let plant = rig.plant.model;
        let tracker = self.controller_fmu().model;
        let measured = names_with(tracker, Causality::Input);
        // The plant's inputs the controller commands (the rotor thrusts; not the
        // disturbance forces, which stay at their start values unless driven).
        let tracker_outputs = names_with(tracker, Causality::Output);
        let commands: Vec<String> = names_with(plant, Causality::Input)
            .into_iter()
            .filter(|name| tracker_outputs.contains(name))
            .collect();

        let mut plant_connectors = Vec::new();
        for name in measured
            .iter()
            .map(String::as_str)
            .chain(rig.plant_recorded.iter().copied())
        {
            plant_connectors.push(connector(plant, name)?);
        }
        for name in &commands {
            plant_connectors.push(connector(plant, name)?);
        }
        for name in &self.free_inputs {
            if commands.contains(name) || !names_with(plant, Causality::Input).contains(name) {
                return Err(CliError::ModelDescription {
                    model: plant.model_identifier.to_string(),
                    message: format!("{name} is not an input the controller leaves free"),
                });
            }
            plant_connectors.push(connector(plant, name)?);
        }
        let mut tracker_connectors = Vec::new();
        for name in measured.iter().chain(&commands) {
            tracker_connectors.push(connector(tracker, name)?);
        }
        for name in rig
            .controller_recorded
            .into_iter()
            .chain(self.extra_outputs.iter().map(String::as_str))
        {
            tracker_connectors.push(connector(tracker, name)?);
        }

        let x0 = &self.reference.reference.states[0];
        let mut plant_values = Vec::new();
        if let (Some(name), Some(m)) = (rig.load_mass, self.plant_m_l) {
            plant_values.push((name.to_string(), Bound::Real(m)));
        }
        // The plant's state outputs that the controller measures start at the reference's
        // first knot.
        for name in &measured {
            let k = rig.states.iter().position(|s| s == name).ok_or_else(|| {
                CliError::ModelDescription {
                    model: tracker.model_identifier.to_string(),
                    message: format!("input {name} is not a state of the plant"),
                }
            })?;
            plant_values.push((name.clone(), Bound::Real(x0[k])));
        }
        if let (Link::RigidRod, Some(name)) = (self.link, rig.rigid_rod) {
            plant_values.push((name.to_string(), Bound::Boolean(true)));
        }
        let tracker_id = &tracker.model_identifier;
        let (f_min_name, f_max_name) = LIMIT_NAMES;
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
        // The variants name their parameters once for both vehicles' controllers: each must
        // be one of this controller's, or the master would refuse the package later.
        for (name, _) in &controller_values {
            if tracker.variable_by_name(name).is_none() {
                return Err(CliError::ModelDescription {
                    model: tracker_id.to_string(),
                    message: format!("no parameter {name} to bind"),
                });
            }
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
        let step = real_start(tracker, "sample_period")?;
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
        let spec = self.controller_fmu();
        let embedded = self.reference.resources(spec);
        let plant_fmu = package::write_fmu(&self.rig().plant, lib_dirs, scratch.path(), &[])?;
        let tracker_fmu = package::write_fmu(spec, lib_dirs, scratch.path(), &embedded)?;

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

    fn quadrotor_loop_of(controller: Controller) -> ClosedLoop<6, 2> {
        let vehicle = QuadrotorParams::default();
        let x = vehicle.hover_state(0.5, 1.0);
        let u = vehicle.hover_input();
        let reference = Reference {
            times: vec![0.0, 3.0],
            states: vec![x, x],
            inputs: vec![u, u],
        };
        ClosedLoop::new(
            controller,
            ReferenceTable::from_reference(reference, &vehicle),
        )
    }

    #[test]
    fn the_plain_quadrotor_flies_its_own_plant_and_controllers_with_every_variant() {
        for controller in Controller::ALL {
            for variant in [None, Some(Variant::Paper), Some(Variant::Ours)] {
                let mut closed_loop = quadrotor_loop_of(controller);
                closed_loop.variant = variant;
                closed_loop.validate().unwrap();
                let ssd = closed_loop.system_structure().unwrap();
                let tracker = &closed_loop.controller_fmu().model.model_identifier;
                assert!(
                    ssd.contains("source=\"resources/QuadrotorPlant.fmu\""),
                    "{ssd}"
                );
                assert!(ssd.contains(&format!("source=\"resources/{tracker}.fmu\"")));
                for state in <QuadrotorParams as Vehicle<6, 2>>::STATE_NAMES {
                    assert!(ssd.contains(&format!(
                        "startElement=\"plant\" startConnector=\"{state}\" endElement=\"controller\" endConnector=\"{state}\""
                    )));
                }
                // The plant starts at the reference's first knot; it has no load to bind.
                assert!(ssd.contains(
                    "<ssv:Parameter name=\"y\"><ssv:Real value=\"0.5\"/></ssv:Parameter>"
                ));
                assert!(!ssd.contains("m_L") && !ssd.contains("rigid_rod"));
                assert!(ssd.contains("<ssd:Connector name=\"y_ref\" kind=\"output\">"));
            }
        }
        assert_eq!(
            quadrotor_loop_of(Controller::Mpc).system_name(),
            "QuadrotorMpc"
        );
    }

    #[test]
    fn a_load_mass_or_a_rod_for_the_plain_quadrotor_is_refused_naming_the_option() {
        let mut closed_loop = quadrotor_loop_of(Controller::Lqr);
        closed_loop.plant_m_l = Some(0.1);
        let e = closed_loop.validate().unwrap_err().to_string();
        assert!(
            e.contains("--plant-m-L") && e.contains("QuadrotorPlant"),
            "{e}"
        );
        let mut closed_loop = quadrotor_loop_of(Controller::Lqr);
        closed_loop.link = Link::RigidRod;
        let e = closed_loop.validate().unwrap_err().to_string();
        assert!(e.contains("--rigid-rod"), "{e}");
    }

    #[test]
    fn every_rig_declares_its_limits_and_sample_period() {
        for rig in [&LOAD_RIG, &QUADROTOR_RIG] {
            for spec in &rig.controllers {
                for name in [LIMIT_NAMES.0, LIMIT_NAMES.1, "sample_period"] {
                    real_start(spec.model, name).unwrap();
                }
                assert_eq!(spec.vehicle, rig.vehicle);
            }
            assert_eq!(rig.plant.vehicle, rig.vehicle);
        }
    }
}
