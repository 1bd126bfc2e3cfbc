//! Each vehicle's closed loops as data ([`Rig`]): its plant FMU, what sits between the plant
//! and the tracker, its two tracker FMUs, what is recorded and which parameters hold the
//! load mass and the link. Everything else about a closed loop (connections by name,
//! bindings, the experiment) is written once for all rigs in [`super::wiring`] and
//! [`super::ClosedLoop`]; a third vehicle adds a rig, a component in every loop adds an
//! entry to each rig's [`Rig::between`]. Every loop flies plant -> sensor -> estimator ->
//! tracker by default ([`Estimation::Estimate`]); for comparison a loop may feed the tracker
//! the sensor's readings ([`Rig::readings`]) or the plant's true state (no part between).

use quadload_fmu_controller::{lqr_description, mpc_description, quadrotor_lqr_description};
use quadload_fmu_quadrotor::model_description as quadrotor_description;
use quadload_model_description::{ModelInfo, Start};
use quadload_physics::quadrotor::QuadrotorParams;
use quadload_physics::taut::STATE_NAMES;
use quadload_physics::{Params, Vehicle};
use quadload_plant::model_description as plant_description;

use super::wiring::{Part, Role};
use crate::error::ExperimentError;
use crate::package::{self, FmuSpec};

/// The tracking controllers the project ships, for each vehicle ([`Rig`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[cfg_attr(feature = "clap", derive(clap::ValueEnum))]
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

/// What the tracker flies on: the estimator's estimate (every loop by default), the
/// sensor's raw readings, or the plant's true state (the loop before the sensor and the
/// estimator existed).
#[derive(
    Clone, Copy, Debug, Default, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize,
)]
#[cfg_attr(feature = "clap", derive(clap::ValueEnum))]
#[serde(rename_all = "lowercase")]
pub enum Estimation {
    /// plant -> sensor -> estimator -> tracker.
    #[default]
    Estimate,
    /// plant -> sensor -> tracker: the tracker on the noisy readings.
    Readings,
    /// plant -> tracker: the tracker on the truth (noise has nowhere to enter).
    Truth,
}

impl Estimation {
    pub const ALL: [Estimation; 3] = [
        Estimation::Estimate,
        Estimation::Readings,
        Estimation::Truth,
    ];

    /// The name in sweep files, tables and file names (`estimate`, `readings`, `truth`).
    pub fn name(self) -> &'static str {
        match self {
            Estimation::Estimate => "estimate",
            Estimation::Readings => "readings",
            Estimation::Truth => "truth",
        }
    }

    /// Whether the loop has a sensor (noise is the sensor's).
    pub fn has_sensor(self) -> bool {
        self != Estimation::Truth
    }
}

impl std::fmt::Display for Estimation {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

impl std::fmt::Display for Controller {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// One vehicle's closed loop as data: its plant FMU, the parts between the plant and the
/// tracker, its tracker FMUs and what is recorded.
#[derive(Debug)]
pub struct Rig {
    /// The vehicle (`Vehicle::NAME`) whose reference tables the controllers read.
    pub vehicle: &'static str,
    /// Its states in the reference's order, named as the plant's outputs: the plant starts
    /// at the reference's first knot of them.
    pub states: &'static [&'static str],
    pub plant: FmuSpec,
    /// Plant outputs recorded beyond the connected state (unconnected output connectors).
    pub plant_recorded: &'static [&'static str],
    /// Plant inputs that no part feeds, left at their start values unless driven (the
    /// disturbance forces).
    pub plant_open_inputs: &'static [&'static str],
    /// The parts between the plant and the tracker, in signal order: the sensor and the
    /// estimator, whose estimate the tracker reads under its inputs' names.
    pub between: &'static [Part],
    /// The parts between when the tracker flies on the sensor's readings: the sensor alone,
    /// offering its readings under the tracker's inputs' names.
    pub readings: &'static [Part],
    /// The LQR's and the MPC's FMU, in [`Controller::ALL`]'s order.
    pub controllers: [FmuSpec; 2],
    /// The closed loops' system names, the `.ssp` files' stems, in the same order.
    pub system_names: [&'static str; 2],
    /// Controller outputs recorded beyond the commands: the reference's tracked position
    /// (`y`, `z`) and the tracking error; both controllers of a rig name them alike.
    pub controller_recorded: [&'static str; 3],
    /// Controller inputs the loop may leave unfed, at their start values (0: no effect):
    /// the estimator's force on the tracked point and mass error, which only a loop with
    /// the estimator feeds (by name: the estimator's outputs are named alike).
    pub controller_open_inputs: &'static [&'static str],
    /// The plant's load-mass parameter, when it has a load.
    pub load_mass: Option<&'static str>,
    /// The plant's Boolean choosing a rigid rod over a cable, when it has a link.
    pub rigid_rod: Option<&'static str>,
}

/// The load plant's outputs recorded beyond the connected state.
pub const PLANT_RECORDED: [&str; 4] = [
    plant_description::RealVariable::Y_Q.name(),
    plant_description::RealVariable::Z_Q.name(),
    plant_description::RealVariable::T.name(),
    plant_description::BooleanVariable::CABLE_SLACK.name(),
];

/// The load plant's disturbance inputs: forces on the load and on the quadrotor.
pub const PLANT_DISTURBANCES: [&str; 4] = [
    plant_description::RealVariable::F_LY.name(),
    plant_description::RealVariable::F_LZ.name(),
    plant_description::RealVariable::F_QY.name(),
    plant_description::RealVariable::F_QZ.name(),
];

/// The load trackers' inputs of the estimator's force on the load and its mass error (both
/// trackers name them alike, as the estimator's outputs).
pub const LOAD_FORCE_INPUTS: [&str; 3] = {
    use lqr_description::RealVariable as V;
    [
        V::F_LY_EST.name(),
        V::F_LZ_EST.name(),
        V::MASS_ERROR_EST.name(),
    ]
};

/// The plain quadrotor trackers' inputs of the estimator's force and mass error.
pub const QUADROTOR_FORCE_INPUTS: [&str; 3] = {
    use quadrotor_lqr_description::RealVariable as V;
    [
        V::F_Y_EST.name(),
        V::F_Z_EST.name(),
        V::MASS_ERROR_EST.name(),
    ]
};

/// The MPC's solve-time output, recorded on request.
pub const QP_SOLVE_TIME: &str = mpc_description::RealVariable::QP_SOLVE_TIME.name();

/// The estimator's outputs recorded beyond the estimate the tracker reads: the normalized
/// innovation (both estimators name it alike).
pub const ESTIMATOR_RECORDED: [&str; 1] = ["nis"];

const QUADROTOR_STATES: [&str; 6] = <QuadrotorParams as Vehicle<6, 2>>::STATE_NAMES;

/// The estimator's and the sensor's outputs of each state, in the vehicle's state order:
/// the state's name with `_est` and with `_meas` (their descriptions name them so; a test
/// checks each against them).
pub const LOAD_ESTIMATES: [&str; 8] = [
    "y_L_est",
    "z_L_est",
    "phi_L_est",
    "phi_Q_est",
    "dy_L_est",
    "dz_L_est",
    "dphi_L_est",
    "dphi_Q_est",
];
pub const LOAD_READINGS: [&str; 8] = [
    "y_L_meas",
    "z_L_meas",
    "phi_L_meas",
    "phi_Q_meas",
    "dy_L_meas",
    "dz_L_meas",
    "dphi_L_meas",
    "dphi_Q_meas",
];
pub const QUADROTOR_ESTIMATES: [&str; 6] =
    ["y_est", "z_est", "phi_est", "dy_est", "dz_est", "dphi_est"];
pub const QUADROTOR_READINGS: [&str; 6] = [
    "y_meas",
    "z_meas",
    "phi_meas",
    "dy_meas",
    "dz_meas",
    "dphi_meas",
];

/// `(output, state)` pairs: each output offered downstream under its state's name.
const fn offers<const N: usize>(
    states: &[&'static str; N],
    outputs: &[&'static str; N],
) -> [(&'static str, &'static str); N] {
    let mut pairs = [("", ""); N];
    let mut i = 0;
    while i < N {
        pairs[i] = (outputs[i], states[i]);
        i += 1;
    }
    pairs
}

/// The quadrotor with a load: QuadLoadPlant with LqrTracker or MpcTracker.
pub static LOAD_RIG: Rig = Rig {
    vehicle: <Params as Vehicle<8, 2>>::NAME,
    states: &STATE_NAMES,
    plant: package::PLANT,
    plant_recorded: &PLANT_RECORDED,
    plant_open_inputs: &PLANT_DISTURBANCES,
    between: &[
        Part::new(Role::Sensor, &package::LOAD_SENSOR),
        Part {
            recorded: &ESTIMATOR_RECORDED,
            offers: &offers::<8>(&STATE_NAMES, &LOAD_ESTIMATES),
            ..Part::new(Role::Estimator, &package::LOAD_ESTIMATOR)
        },
    ],
    readings: &[Part {
        offers: &offers::<8>(&STATE_NAMES, &LOAD_READINGS),
        ..Part::new(Role::Sensor, &package::LOAD_SENSOR)
    }],
    controllers: [package::LQR, package::MPC],
    system_names: ["QuadLoadLqr", "QuadLoadMpc"],
    controller_recorded: {
        use lqr_description::RealVariable as V;
        [
            V::Y_L_REF.name(),
            V::Z_L_REF.name(),
            V::TRACKING_ERROR.name(),
        ]
    },
    controller_open_inputs: &LOAD_FORCE_INPUTS,
    load_mass: Some(plant_description::RealVariable::M_L.name()),
    rigid_rod: Some(plant_description::BooleanVariable::RIGID_ROD.name()),
};

/// The plain quadrotor: QuadrotorPlant with QuadrotorLqr or QuadrotorMpc.
pub static QUADROTOR_RIG: Rig = Rig {
    vehicle: <QuadrotorParams as Vehicle<6, 2>>::NAME,
    states: &QUADROTOR_STATES,
    plant: package::QUADROTOR,
    plant_recorded: &[
        quadrotor_description::RealVariable::F.name(),
        quadrotor_description::RealVariable::M.name(),
    ],
    plant_open_inputs: &[],
    between: &[
        Part::new(Role::Sensor, &package::QUADROTOR_SENSOR),
        Part {
            recorded: &ESTIMATOR_RECORDED,
            offers: &offers::<6>(&QUADROTOR_STATES, &QUADROTOR_ESTIMATES),
            ..Part::new(Role::Estimator, &package::QUADROTOR_ESTIMATOR)
        },
    ],
    readings: &[Part {
        offers: &offers::<6>(&QUADROTOR_STATES, &QUADROTOR_READINGS),
        ..Part::new(Role::Sensor, &package::QUADROTOR_SENSOR)
    }],
    controllers: [package::QUADROTOR_LQR, package::QUADROTOR_MPC],
    system_names: ["QuadrotorLqr", "QuadrotorMpc"],
    controller_recorded: {
        use quadrotor_lqr_description::RealVariable as V;
        [V::Y_REF.name(), V::Z_REF.name(), V::TRACKING_ERROR.name()]
    },
    controller_open_inputs: &QUADROTOR_FORCE_INPUTS,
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

    /// The parts of the loop tracked by `controller` flying on `estimation`, in signal
    /// order: the plant, the parts [`Rig::between`] (or [`Rig::readings`], or none), the
    /// tracker.
    pub fn parts(&'static self, controller: Controller, estimation: Estimation) -> Vec<Part> {
        let between = match estimation {
            Estimation::Estimate => self.between,
            Estimation::Readings => self.readings,
            Estimation::Truth => &[],
        };
        let plant = Part {
            recorded: self.plant_recorded,
            open_inputs: self.plant_open_inputs,
            ..Part::new(Role::Plant, &self.plant)
        };
        let tracker = Part {
            recorded: &self.controller_recorded,
            open_inputs: self.controller_open_inputs,
            ..Part::new(Role::Tracker, self.controller(controller))
        };
        std::iter::once(plant)
            .chain(between.iter().copied())
            .chain(std::iter::once(tracker))
            .collect()
    }
}

/// The declared start value of `model`'s Real variable `name`.
pub(crate) fn real_start(model: &ModelInfo, name: &str) -> Result<f64, ExperimentError> {
    match model.variable_by_name(name).map(|v| &v.start) {
        Some(Start::Real(v)) => Ok(*v),
        _ => Err(ExperimentError::ModelDescription {
            model: model.model_identifier.to_string(),
            message: format!("no Real {name} with a start value"),
        }),
    }
}

/// The sample period of the trackers (both vehicles' name it alike), the sensor's and the
/// estimator's unless set.
pub const SAMPLE_PERIOD: &str = lqr_description::RealVariable::SAMPLE_PERIOD.name();

/// The controllers' parameters holding the thrust limits (both vehicles' controllers name
/// them alike).
pub const LIMIT_NAMES: (&str, &str) = (
    lqr_description::RealVariable::F_MIN.name(),
    lqr_description::RealVariable::F_MAX.name(),
);
