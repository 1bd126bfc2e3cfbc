//! `plant-state`, `lqr-state`, `mpc-state`: `Model::deserialize` of the FMU-state payload
//! (what `fmi2DeSerializeFMUstate` and `fmi2SetFMUstate` hand the model after the export
//! layer's envelope) of `QuadLoadPlant` and of both trackers, then what a host does next:
//! the state serialized again, every variable read, one communication step.
//!
//! What must hold: bytes the model refuses give an error; bytes it accepts make an instance
//! whose own serialization reads back to exactly the same bytes (serialization after one
//! read is a fixed point: a value the format normalizes, such as a NaN payload or a boolean
//! byte other than 0 and 1, is normalized once), and reading variables and stepping it
//! never panics. A tracker's payload names its reference file; the seeds name
//! `fixtures/reference.csv` relative to this crate's folder, the working directory of the
//! binary and of the tests.

use quadload_fmi_export::{Environment, Logger, Model};
use quadload_fmu_controller::{Lqr, MpcLaw, TrackerModel};
use quadload_model_description::ValueType;
use quadload_plant::PlantModel;

use super::{Format, Outcome, Target, TIME_LIMIT_SECONDS};

/// The communication step of the host's next call (the trackers' default sample period).
const STEP: f64 = 0.01;

const STATE_DICTIONARY: &[&str] = &[
    "fixtures/reference.csv",
    "fixtures/corridor.csv",
    "file:///",
    "/dev/zero",
    "/dev/null",
    "/proc/self/mem",
    "/",
    ".",
    "..",
    "\u{0}",
    "%",
];

/// An MPC state may hold any horizon up to `MAX_HORIZON` (500, the description's `max` of
/// `N`), and reading it back initializes the controller and solves its QP: near the largest
/// horizons that takes tens of seconds of CPU (the condensed QP grows with `N^3`), which is
/// slow but not a hang.
const MPC_TIME_LIMIT_SECONDS: u64 = 120;

pub const PLANT: Target = Target {
    name: "plant-state",
    about: "QuadLoadPlant's FMU-state payload (Model::deserialize), the re-serialization fixed point, every variable read, one step",
    format: Format::Binary,
    dictionary: STATE_DICTIONARY,
    time_limit_seconds: TIME_LIMIT_SECONDS,
    run: run_state::<PlantModel>,
};

pub const LQR: Target = Target {
    name: "lqr-state",
    about: "LqrTracker's FMU-state payload (Model::deserialize, which initializes again from the named reference), the fixed point, every variable read, one step",
    format: Format::Binary,
    dictionary: STATE_DICTIONARY,
    time_limit_seconds: TIME_LIMIT_SECONDS,
    run: run_state::<TrackerModel<Lqr>>,
};

pub const MPC: Target = Target {
    name: "mpc-state",
    about: "MpcTracker's FMU-state payload (Model::deserialize, which initializes again from the named reference and corridor), the fixed point, every variable read, one step",
    format: Format::Binary,
    dictionary: STATE_DICTIONARY,
    time_limit_seconds: MPC_TIME_LIMIT_SECONDS,
    run: run_state::<TrackerModel<MpcLaw>>,
};

/// The instance environment of a host that gave no resource location.
pub(crate) fn environment() -> Environment {
    Environment {
        instance_name: "fuzz".into(),
        resource_dir: None,
        interface: quadload_fmi_export::Interface::CoSimulation,
    }
}

fn run_state<M: Model>(bytes: &[u8]) -> Outcome {
    let log = Logger::silent();
    let env = environment();
    let mut model = M::instantiate(&env, &log).expect("a model instantiates");
    if let Err(error) = model.deserialize(bytes) {
        return Outcome::refused(error.to_string());
    }
    let once = serialized(&model);
    let mut again = M::instantiate(&env, &log).expect("a model instantiates");
    if let Err(error) = again.deserialize(&once) {
        panic!("the model's own serialization must read back: {error}");
    }
    assert!(
        serialized(&again) == once,
        "serializing a state read back must give the same bytes"
    );

    // A host's next calls on a restored instance.
    read_every_variable(&mut model);
    let _ = model.do_step(0.0, STEP, &log);
    read_every_variable(&mut model);
    let _ = serialized(&model);
    Outcome::Accepted
}

pub(crate) fn serialized<M: Model>(model: &M) -> Vec<u8> {
    let mut bytes = Vec::new();
    model.serialize(&mut bytes);
    bytes
}

fn read_every_variable<M: Model>(model: &mut M) {
    for variable in M::info().variables.iter() {
        let vr = variable.value_reference;
        match variable.value_type {
            ValueType::Real => {
                let _ = model.get_real(vr);
            }
            ValueType::Integer => {
                let _ = model.get_integer(vr);
            }
            ValueType::Boolean => {
                let _ = model.get_boolean(vr);
            }
            ValueType::String => {
                let _ = model.get_string(vr);
            }
        }
    }
}
