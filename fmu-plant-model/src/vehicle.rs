//! What a plant FMU needs of its vehicle beyond `quadload_physics::Vehicle` and its named
//! parameters: the roles of its description's variables, its inputs, the outputs it computes,
//! the FMU state's layout of its parameters, and the [`Flight`] that integrates it.
//!
//! What must hold: a vehicle maps every variable of its own description (the generated enums)
//! onto a role with an exhaustive `match` and no catch-all, so a variable added to the XML and
//! not handled is a compile error; nothing in `crate::plant` names a vehicle's variables,
//! states or parameters. A third vehicle is one more `impl PlantVehicle` with its description.

use std::fmt::Debug;

use nalgebra::SVector;
use quadload_fmi_export::Tolerance;
use quadload_fmi_export::{Interface, Logger, ModelError, StateError, StateFields, StepError};
use quadload_model_description::{ModelInfo, UnknownValueReference};
use quadload_physics::vehicle::{NamedParameters, Parameter};
use quadload_physics::Vehicle;

/// What a Real variable of a plant's description stands for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RealRole<O> {
    /// State `i` of the vehicle: an output with `initial="exact"`, whose value set before
    /// initialization is the initial state.
    State(usize),
    /// Input `i` of [`PlantVehicle::Inputs`], held over each step.
    Input(usize),
    /// A parameter of the vehicle's model.
    Parameter(Parameter),
    /// `rtol`, the integrator tolerance when the experiment gives none.
    Tolerance,
    /// A value the vehicle computes at the current point ([`PlantVehicle::output`]); not
    /// settable.
    Output(O),
}

/// The role of a variable of a type no plant has (Integer, String): the enum has no variant,
/// so a vehicle's `match` over its empty generated enum is exhaustive and one over a variable
/// added there does not compile.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum NoRole {}

/// The roles of a plant description's Real variables: the arms every plant description
/// shares (the rotor thrusts `F1`, `F2` as inputs 0 and 1, the parameters `m_Q`, `J_Q`,
/// `l_Q`, `g`, and `rtol`), then the vehicle's own. One `match`, exhaustive over the
/// description's `RealVariable`.
macro_rules! plant_real_roles {
    ($variable:expr, $V:ident { $($own:tt)* }) => {{
        use quadload_physics::vehicle::Parameter;
        use $crate::vehicle::RealRole;
        match $variable {
            $V::F1 => RealRole::Input(0),
            $V::F2 => RealRole::Input(1),
            $V::M_Q => RealRole::Parameter(Parameter::MQ),
            $V::J_Q => RealRole::Parameter(Parameter::JQ),
            $V::L_Q => RealRole::Parameter(Parameter::LQ),
            $V::G => RealRole::Parameter(Parameter::G),
            $V::RTOL => RealRole::Tolerance,
            $($own)*
        }
    }};
}

/// [`PlantVehicle::integer_role`] and [`PlantVehicle::string_role`] of a description without
/// Integer and String variables (`$description`, its generated module): a `match` on each
/// empty enum, so a variable added there does not compile.
macro_rules! no_integer_or_string_roles {
    ($description:path) => {
        fn integer_role(
            vr: u32,
        ) -> Result<$crate::vehicle::NoRole, quadload_model_description::UnknownValueReference> {
            use $description as d;
            match d::IntegerVariable::try_from(vr)? {}
        }

        fn string_role(
            vr: u32,
        ) -> Result<$crate::vehicle::NoRole, quadload_model_description::UnknownValueReference> {
            use $description as d;
            match d::StringVariable::try_from(vr)? {}
        }
    };
}

/// What a plant keeps before it flies, besides its initial state and inputs: the vehicle's
/// parameters, the integrator tolerance and the experiment's start time.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Setup<V> {
    pub params: V,
    pub tolerance: Tolerance,
    pub start_time: f64,
}

/// A plant at one moment, as its outputs are computed: before initialization its initial
/// state, then its flight.
pub struct Point<'a, V: PlantVehicle<NX, NU>, const NX: usize, const NU: usize> {
    pub setup: &'a Setup<V>,
    pub initial_state: &'a SVector<f64, NX>,
    pub inputs: &'a V::Inputs,
    pub flight: Option<&'a V::Flight>,
}

/// What integrates a vehicle from `fmi2ExitInitializationMode` on, and what an FMU state
/// keeps of it.
pub trait Flight<V: PlantVehicle<NX, NU>, const NX: usize, const NU: usize>:
    Clone + Debug + Sized
{
    /// What an FMU state keeps of a flight (the rest follows from the setup).
    type Saved;

    /// The flight from `initial_state`, the parameters already valid.
    fn start(
        setup: &Setup<V>,
        initial_state: &SVector<f64, NX>,
        inputs: &V::Inputs,
        interface: Interface,
        log: &Logger,
    ) -> Result<Self, ModelError>;

    /// One communication step from `t` by `h > 0`, the inputs held.
    fn advance(
        &mut self,
        params: &V,
        t: f64,
        h: f64,
        inputs: &V::Inputs,
        log: &Logger,
    ) -> Result<(), StepError>;

    /// As [`Flight::advance`], but stops at the first event of the vehicle's own strictly
    /// inside the step (the cable's switches) and returns its time; the default has none.
    fn advance_until_event(
        &mut self,
        params: &V,
        t: f64,
        h: f64,
        inputs: &V::Inputs,
        log: &Logger,
    ) -> Result<Option<f64>, StepError> {
        self.advance(params, t, h, inputs, log).map(|()| None)
    }

    /// The host set an input (the inputs are `inputs` now).
    fn inputs_changed(&mut self, _inputs: &V::Inputs) {}

    /// The vehicle's state now.
    fn state(&self) -> SVector<f64, NX>;

    fn save(&self) -> Self::Saved;

    /// The FMU state's fields of a flight, after the setup, initial state and inputs: one
    /// byte (0: not flying) and what a flight keeps; `saved` is `None` when not flying.
    fn saved_fields<F: StateFields>(
        saved: &mut Option<Self::Saved>,
        fields: &mut F,
    ) -> Result<(), StateError>;

    /// Why a restored flight is not one that initialization and steps could have made in an
    /// instance of `interface`, naming the field; `None` when it is.
    fn restored_error(saved: &Self::Saved, interface: Interface) -> Option<String>;

    /// The flight a restored state holds (checked by [`Flight::restored_error`]).
    fn restore(saved: Self::Saved, setup: &Setup<V>, inputs: &V::Inputs) -> Self;
}

/// A vehicle as a plant FMU: its description, the roles of its variables, and what differs
/// between plants.
pub trait PlantVehicle<const NX: usize, const NU: usize>:
    Vehicle<NX, NU> + NamedParameters + Copy + PartialEq + Debug
{
    /// What messages call an instance ("plant", "quadrotor").
    const NOUN: &'static str;
    /// The inputs' names, in the order of [`PlantVehicle::Inputs`].
    const INPUTS: &'static [&'static str];
    /// The inputs: the vehicle's own `NU` (its rotor thrusts) first, then any disturbance
    /// inputs.
    type Inputs: Copy + Debug + PartialEq + AsRef<[f64]> + AsMut<[f64]>;
    /// The Real outputs the vehicle computes.
    type Output: Copy + Debug;
    type Flight: Flight<Self, NX, NU>;
    /// What the vehicle keeps between calls to answer them faster (the load vehicle's
    /// Jacobian at the last point); never part of an FMU state.
    type Cache: Clone + Debug + Default;

    fn info() -> &'static ModelInfo;

    /// The description's start values.
    fn start() -> (Setup<Self>, SVector<f64, NX>, Self::Inputs);

    fn real_role(vr: u32) -> Result<RealRole<Self::Output>, UnknownValueReference>;
    fn integer_role(vr: u32) -> Result<NoRole, UnknownValueReference>;
    fn string_role(vr: u32) -> Result<NoRole, UnknownValueReference>;

    /// The FMU state's fields of the setup beyond the parameters and `rtol`, written after
    /// them and before the experiment's tolerance; none by default.
    fn setup_extra_fields<F: StateFields>(
        _setup: &mut Setup<Self>,
        _fields: &mut F,
    ) -> Result<(), StateError> {
        Ok(())
    }

    fn output(which: Self::Output, at: &Point<'_, Self, NX, NU>) -> f64;

    /// `fmi2GetBoolean` of variable `vr`.
    fn get_boolean(vr: u32, at: &Point<'_, Self, NX, NU>) -> Result<bool, ModelError>;

    /// `fmi2SetBoolean` of variable `vr` (only parameters are settable).
    fn set_boolean(vr: u32, value: bool, setup: &mut Setup<Self>) -> Result<(), ModelError>;

    /// `fmi2GetDirectionalDerivative` at `at` (see `quadload_fmi_export::Model`); by default
    /// refused, for a description that provides none.
    fn directional_derivative(
        _at: &Point<'_, Self, NX, NU>,
        _cache: &mut Self::Cache,
        _unknowns: &[u32],
        _knowns: &[u32],
        _seed: &[f64],
        _sensitivity: &mut [f64],
    ) -> Result<(), ModelError> {
        Err(ModelError::Invalid(
            "not supported: providesDirectionalDerivative is false".into(),
        ))
    }
}
