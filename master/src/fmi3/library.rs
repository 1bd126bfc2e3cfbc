//! The FMI 3.0 functions of one FMU binary, resolved by name with `libloading`. The function
//! types are the standard's headers' (`fmi-sys`'s bindgen of `fmi3FunctionTypes.h`), so a
//! signature here cannot drift from the standard.
//!
//! What must hold: every function is optional here; a run checks for the ones it calls
//! before anything is instantiated ([`Library::exports`]), so a missing symbol is a message
//! naming it, never a crash. The library stays loaded while any instance of it lives.

use std::path::Path;

use fmi_sys::fmi3::*;

use crate::calls::{CallError, Status};

macro_rules! functions {
    ($($field:ident: $ty:ident = $name:literal,)*) => {
        /// The FMI 3.0 functions the binary exports (`None`: missing).
        pub(crate) struct Library {
            $(pub(crate) $field: $ty,)*
            /// Keeps the functions valid; dropped last.
            _library: libloading::Library,
        }

        impl Library {
            /// Loads the shared library at `path` and looks up every function.
            pub(crate) fn load(path: &Path) -> Result<Library, libloading::Error> {
                // SAFETY: loading runs the library's initializers, as instantiating it would.
                let library = unsafe { libloading::Library::new(path) }?;
                // SAFETY: each symbol is read as the standard's function type of its name;
                // a missing one is None.
                unsafe {
                    Ok(Library {
                        $($field: library
                            .get::<$ty>(concat!($name, "\0").as_bytes())
                            .ok()
                            .and_then(|s| *s),)*
                        _library: library,
                    })
                }
            }

            /// Whether the binary exports the function named `name`.
            pub(crate) fn exports(&self, name: &str) -> bool {
                match name {
                    $($name => self.$field.is_some(),)*
                    _ => false,
                }
            }

            /// The names of all functions the master knows, exported or not.
            pub(crate) const NAMES: &'static [&'static str] = &[$($name,)*];
        }
    };
}

functions! {
    instantiate_model_exchange: fmi3InstantiateModelExchangeTYPE = "fmi3InstantiateModelExchange",
    instantiate_co_simulation: fmi3InstantiateCoSimulationTYPE = "fmi3InstantiateCoSimulation",
    free_instance: fmi3FreeInstanceTYPE = "fmi3FreeInstance",
    set_debug_logging: fmi3SetDebugLoggingTYPE = "fmi3SetDebugLogging",
    enter_initialization_mode: fmi3EnterInitializationModeTYPE = "fmi3EnterInitializationMode",
    exit_initialization_mode: fmi3ExitInitializationModeTYPE = "fmi3ExitInitializationMode",
    enter_event_mode: fmi3EnterEventModeTYPE = "fmi3EnterEventMode",
    terminate: fmi3TerminateTYPE = "fmi3Terminate",
    reset: fmi3ResetTYPE = "fmi3Reset",
    get_float32: fmi3GetFloat32TYPE = "fmi3GetFloat32",
    get_float64: fmi3GetFloat64TYPE = "fmi3GetFloat64",
    get_int8: fmi3GetInt8TYPE = "fmi3GetInt8",
    get_uint8: fmi3GetUInt8TYPE = "fmi3GetUInt8",
    get_int16: fmi3GetInt16TYPE = "fmi3GetInt16",
    get_uint16: fmi3GetUInt16TYPE = "fmi3GetUInt16",
    get_int32: fmi3GetInt32TYPE = "fmi3GetInt32",
    get_uint32: fmi3GetUInt32TYPE = "fmi3GetUInt32",
    get_int64: fmi3GetInt64TYPE = "fmi3GetInt64",
    get_uint64: fmi3GetUInt64TYPE = "fmi3GetUInt64",
    get_boolean: fmi3GetBooleanTYPE = "fmi3GetBoolean",
    get_string: fmi3GetStringTYPE = "fmi3GetString",
    get_binary: fmi3GetBinaryTYPE = "fmi3GetBinary",
    set_float32: fmi3SetFloat32TYPE = "fmi3SetFloat32",
    set_float64: fmi3SetFloat64TYPE = "fmi3SetFloat64",
    set_int8: fmi3SetInt8TYPE = "fmi3SetInt8",
    set_uint8: fmi3SetUInt8TYPE = "fmi3SetUInt8",
    set_int16: fmi3SetInt16TYPE = "fmi3SetInt16",
    set_uint16: fmi3SetUInt16TYPE = "fmi3SetUInt16",
    set_int32: fmi3SetInt32TYPE = "fmi3SetInt32",
    set_uint32: fmi3SetUInt32TYPE = "fmi3SetUInt32",
    set_int64: fmi3SetInt64TYPE = "fmi3SetInt64",
    set_uint64: fmi3SetUInt64TYPE = "fmi3SetUInt64",
    set_boolean: fmi3SetBooleanTYPE = "fmi3SetBoolean",
    set_string: fmi3SetStringTYPE = "fmi3SetString",
    set_binary: fmi3SetBinaryTYPE = "fmi3SetBinary",
    get_fmu_state: fmi3GetFMUStateTYPE = "fmi3GetFMUState",
    set_fmu_state: fmi3SetFMUStateTYPE = "fmi3SetFMUState",
    free_fmu_state: fmi3FreeFMUStateTYPE = "fmi3FreeFMUState",
    serialized_fmu_state_size: fmi3SerializedFMUStateSizeTYPE = "fmi3SerializedFMUStateSize",
    serialize_fmu_state: fmi3SerializeFMUStateTYPE = "fmi3SerializeFMUState",
    deserialize_fmu_state: fmi3DeserializeFMUStateTYPE = "fmi3DeserializeFMUState",
    get_directional_derivative: fmi3GetDirectionalDerivativeTYPE = "fmi3GetDirectionalDerivative",
    update_discrete_states: fmi3UpdateDiscreteStatesTYPE = "fmi3UpdateDiscreteStates",
    enter_continuous_time_mode: fmi3EnterContinuousTimeModeTYPE = "fmi3EnterContinuousTimeMode",
    completed_integrator_step: fmi3CompletedIntegratorStepTYPE = "fmi3CompletedIntegratorStep",
    set_time: fmi3SetTimeTYPE = "fmi3SetTime",
    set_continuous_states: fmi3SetContinuousStatesTYPE = "fmi3SetContinuousStates",
    get_continuous_state_derivatives: fmi3GetContinuousStateDerivativesTYPE = "fmi3GetContinuousStateDerivatives",
    get_event_indicators: fmi3GetEventIndicatorsTYPE = "fmi3GetEventIndicators",
    get_continuous_states: fmi3GetContinuousStatesTYPE = "fmi3GetContinuousStates",
    get_number_of_continuous_states: fmi3GetNumberOfContinuousStatesTYPE = "fmi3GetNumberOfContinuousStates",
    get_number_of_event_indicators: fmi3GetNumberOfEventIndicatorsTYPE = "fmi3GetNumberOfEventIndicators",
    enter_step_mode: fmi3EnterStepModeTYPE = "fmi3EnterStepMode",
    do_step: fmi3DoStepTYPE = "fmi3DoStep",
}

/// The functions every FMI 3.0 run calls (fmpy loads them all too).
pub(crate) const COMMON: &[&str] = &[
    "fmi3FreeInstance",
    "fmi3EnterInitializationMode",
    "fmi3ExitInitializationMode",
    "fmi3Terminate",
];

/// The Co-Simulation functions a run calls.
pub(crate) const CO_SIMULATION: &[&str] = &["fmi3InstantiateCoSimulation", "fmi3DoStep"];

/// The Model Exchange functions a run calls.
pub(crate) const MODEL_EXCHANGE: &[&str] = &[
    "fmi3InstantiateModelExchange",
    "fmi3EnterEventMode",
    "fmi3UpdateDiscreteStates",
    "fmi3EnterContinuousTimeMode",
    "fmi3CompletedIntegratorStep",
    "fmi3SetTime",
    "fmi3SetContinuousStates",
    "fmi3GetContinuousStateDerivatives",
    "fmi3GetEventIndicators",
    "fmi3GetContinuousStates",
];

pub(crate) const OK: fmi3Status = fmi3Status_fmi3OK;
pub(crate) const WARNING: fmi3Status = fmi3Status_fmi3Warning;
pub(crate) const DISCARD: fmi3Status = fmi3Status_fmi3Discard;
const FATAL: fmi3Status = fmi3Status_fmi3Fatal;

/// A status as the master sees it (a code outside the standard's is an error).
pub(crate) fn check(call: &'static str, status: fmi3Status) -> Result<(), CallError> {
    match status {
        OK | WARNING => Ok(()),
        DISCARD => Err((call, Status::Discard)),
        FATAL => Err((call, Status::Fatal)),
        _ => Err((call, Status::Error)),
    }
}

/// A missing function, found when it is called (runs check before instantiating).
pub(crate) fn missing(call: &'static str) -> CallError {
    (call, Status::Error)
}

/// One instance's library and pointer: what a typed call needs.
pub(crate) struct Handle<'a> {
    pub(crate) library: &'a Library,
    pub(crate) ptr: fmi3Instance,
}
