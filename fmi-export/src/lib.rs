//! # quadload-fmi-export
//!
//! The thin FMI 2.0 Co-Simulation layer shared by every quadload FMU, in the spirit of the
//! Modelica Reference-FMUs' `fmi2Functions.c`: a model implements [`Model`] (values,
//! initialization, one step, state serialization) and
//! [`export_fmi2_cs!`] emits the 34 C functions that fmpy and other hosts load by name.
//! [`export_fmi3!`] emits the 75 functions of FMI 3.0 in the same library, over the same model
//! and the same instance machinery ([`fmi3`]): one library serves both archives.
//!
//! The layer owns everything that is not the model's physics: the state machine, checks of
//! value references and of when a variable may be set (from the model description), finite
//! and `min`/`max` checks of Real values, communication-point checks, FMU-state copies and
//! serialization, the host's logger, and `catch_unwind` around every call.
//!
//! Errors are typed ([`error`]): a model returns [`ModelError`], the layer's own checks
//! [`CallError`]; their messages are what the host's logger receives.

pub mod api;
pub mod error;
pub mod ffi;
pub mod fmi3;
pub mod instance;
pub mod logger;
pub mod me_api;
pub mod model;
pub mod registry;
pub mod state;
pub mod tolerance;
pub mod uri;

pub use error::{CallError, LogCategoryError, ModelError, StateError, UriError};
pub use fmi3::FMI3_FUNCTIONS;
pub use logger::Logger;
pub use me_api::FMI2_ME_FUNCTIONS;
pub use model::{Environment, EventUpdate, Interface, Model, ModelExchange, StepError};
pub use state::{FieldListed, Reader, StateFields, StateWriter};
pub use tolerance::{first_non_finite, Tolerance};

/// The number of FMI 2.0 Co-Simulation functions [`export_fmi2_cs!`] exports.
pub const FMI2_CS_FUNCTION_COUNT: usize = 34;

/// The names of the functions [`export_fmi2_cs!`] exports, for tests of the symbol table.
pub const FMI2_CS_FUNCTIONS: [&str; FMI2_CS_FUNCTION_COUNT] = [
    "fmi2GetTypesPlatform",
    "fmi2GetVersion",
    "fmi2SetDebugLogging",
    "fmi2Instantiate",
    "fmi2FreeInstance",
    "fmi2SetupExperiment",
    "fmi2EnterInitializationMode",
    "fmi2ExitInitializationMode",
    "fmi2Terminate",
    "fmi2Reset",
    "fmi2GetReal",
    "fmi2GetInteger",
    "fmi2GetBoolean",
    "fmi2GetString",
    "fmi2SetReal",
    "fmi2SetInteger",
    "fmi2SetBoolean",
    "fmi2SetString",
    "fmi2GetFMUstate",
    "fmi2SetFMUstate",
    "fmi2FreeFMUstate",
    "fmi2SerializedFMUstateSize",
    "fmi2SerializeFMUstate",
    "fmi2DeSerializeFMUstate",
    "fmi2GetDirectionalDerivative",
    "fmi2SetRealInputDerivatives",
    "fmi2GetRealOutputDerivatives",
    "fmi2DoStep",
    "fmi2CancelStep",
    "fmi2GetStatus",
    "fmi2GetRealStatus",
    "fmi2GetIntegerStatus",
    "fmi2GetBooleanStatus",
    "fmi2GetStringStatus",
];

/// Exports the FMI 2.0 Co-Simulation C API for a [`Model`] type. Use once per `cdylib`.
#[macro_export]
macro_rules! export_fmi2_cs {
    ($model:ty) => {
        #[allow(non_snake_case, clippy::missing_safety_doc)]
        mod fmi2_exports {
            use super::*;
            use $crate::api;
            use $crate::ffi::*;
            type M = $model;

            #[no_mangle]
            pub extern "C" fn fmi2GetTypesPlatform() -> fmi2String {
                api::get_types_platform()
            }
            #[no_mangle]
            pub extern "C" fn fmi2GetVersion() -> fmi2String {
                api::get_version()
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2SetDebugLogging(
                c: fmi2Component,
                on: fmi2Boolean,
                n: usize,
                cats: *const fmi2String,
            ) -> fmi2Status {
                api::set_debug_logging::<M>(c, on, n, cats)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2Instantiate(
                name: fmi2String,
                kind: fmi2Type,
                guid: fmi2String,
                resources: fmi2String,
                functions: *const fmi2CallbackFunctions,
                visible: fmi2Boolean,
                logging_on: fmi2Boolean,
            ) -> fmi2Component {
                api::instantiate::<M>(name, kind, guid, resources, functions, visible, logging_on)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2FreeInstance(c: fmi2Component) {
                api::free_instance::<M>(c)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2SetupExperiment(
                c: fmi2Component,
                tol_defined: fmi2Boolean,
                tol: fmi2Real,
                start: fmi2Real,
                stop_defined: fmi2Boolean,
                stop: fmi2Real,
            ) -> fmi2Status {
                api::setup_experiment::<M>(c, tol_defined, tol, start, stop_defined, stop)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2EnterInitializationMode(c: fmi2Component) -> fmi2Status {
                api::enter_initialization_mode::<M>(c, "fmi2EnterInitializationMode")
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2ExitInitializationMode(c: fmi2Component) -> fmi2Status {
                api::exit_initialization_mode::<M>(c, "fmi2ExitInitializationMode")
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2Terminate(c: fmi2Component) -> fmi2Status {
                api::terminate::<M>(c, "fmi2Terminate")
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2Reset(c: fmi2Component) -> fmi2Status {
                api::reset::<M>(c, "fmi2Reset")
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetReal(
                c: fmi2Component,
                vr: *const fmi2ValueReference,
                n: usize,
                v: *mut fmi2Real,
            ) -> fmi2Status {
                api::get_real::<M>(c, vr, n, v)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetInteger(
                c: fmi2Component,
                vr: *const fmi2ValueReference,
                n: usize,
                v: *mut fmi2Integer,
            ) -> fmi2Status {
                api::get_integer::<M>(c, vr, n, v)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetBoolean(
                c: fmi2Component,
                vr: *const fmi2ValueReference,
                n: usize,
                v: *mut fmi2Boolean,
            ) -> fmi2Status {
                api::get_boolean::<M>(c, vr, n, v)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetString(
                c: fmi2Component,
                vr: *const fmi2ValueReference,
                n: usize,
                v: *mut fmi2String,
            ) -> fmi2Status {
                api::get_string::<M>(c, vr, n, v)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2SetReal(
                c: fmi2Component,
                vr: *const fmi2ValueReference,
                n: usize,
                v: *const fmi2Real,
            ) -> fmi2Status {
                api::set_real::<M>(c, vr, n, v)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2SetInteger(
                c: fmi2Component,
                vr: *const fmi2ValueReference,
                n: usize,
                v: *const fmi2Integer,
            ) -> fmi2Status {
                api::set_integer::<M>(c, vr, n, v)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2SetBoolean(
                c: fmi2Component,
                vr: *const fmi2ValueReference,
                n: usize,
                v: *const fmi2Boolean,
            ) -> fmi2Status {
                api::set_boolean::<M>(c, vr, n, v)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2SetString(
                c: fmi2Component,
                vr: *const fmi2ValueReference,
                n: usize,
                v: *const fmi2String,
            ) -> fmi2Status {
                api::set_string::<M>(c, vr, n, v)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetFMUstate(
                c: fmi2Component,
                s: *mut fmi2FMUstate,
            ) -> fmi2Status {
                api::get_fmu_state::<M>(c, s, "fmi2GetFMUstate")
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2SetFMUstate(
                c: fmi2Component,
                s: fmi2FMUstate,
            ) -> fmi2Status {
                api::set_fmu_state::<M>(c, s, "fmi2SetFMUstate")
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2FreeFMUstate(
                c: fmi2Component,
                s: *mut fmi2FMUstate,
            ) -> fmi2Status {
                api::free_fmu_state::<M>(c, s, "fmi2FreeFMUstate")
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2SerializedFMUstateSize(
                c: fmi2Component,
                s: fmi2FMUstate,
                size: *mut usize,
            ) -> fmi2Status {
                api::serialized_fmu_state_size::<M>(c, s, size, "fmi2SerializedFMUstateSize")
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2SerializeFMUstate(
                c: fmi2Component,
                s: fmi2FMUstate,
                bytes: *mut fmi2Byte,
                size: usize,
            ) -> fmi2Status {
                api::serialize_fmu_state::<M>(c, s, bytes, size, "fmi2SerializeFMUstate")
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2DeSerializeFMUstate(
                c: fmi2Component,
                bytes: *const fmi2Byte,
                size: usize,
                s: *mut fmi2FMUstate,
            ) -> fmi2Status {
                api::deserialize_fmu_state::<M>(c, bytes, size, s, "fmi2DeSerializeFMUstate")
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetDirectionalDerivative(
                c: fmi2Component,
                unknown: *const fmi2ValueReference,
                n_unknown: usize,
                known: *const fmi2ValueReference,
                n_known: usize,
                dv_known: *const fmi2Real,
                dv_unknown: *mut fmi2Real,
            ) -> fmi2Status {
                api::get_directional_derivative::<M>(
                    c, unknown, n_unknown, known, n_known, dv_known, dv_unknown,
                )
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2SetRealInputDerivatives(
                c: fmi2Component,
                _vr: *const fmi2ValueReference,
                _n: usize,
                _order: *const fmi2Integer,
                _value: *const fmi2Real,
            ) -> fmi2Status {
                api::unsupported::<M>(
                    c,
                    "fmi2SetRealInputDerivatives",
                    "canInterpolateInputs is false",
                )
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetRealOutputDerivatives(
                c: fmi2Component,
                _vr: *const fmi2ValueReference,
                _n: usize,
                _order: *const fmi2Integer,
                _value: *mut fmi2Real,
            ) -> fmi2Status {
                api::unsupported::<M>(
                    c,
                    "fmi2GetRealOutputDerivatives",
                    "maxOutputDerivativeOrder is 0",
                )
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2DoStep(
                c: fmi2Component,
                t: fmi2Real,
                h: fmi2Real,
                no_prior: fmi2Boolean,
            ) -> fmi2Status {
                api::do_step::<M>(c, t, h, no_prior)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2CancelStep(c: fmi2Component) -> fmi2Status {
                api::unsupported::<M>(c, "fmi2CancelStep", "steps are never asynchronous")
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetStatus(
                c: fmi2Component,
                kind: fmi2StatusKind,
                v: *mut fmi2Status,
            ) -> fmi2Status {
                api::get_status::<M>(c, kind, v)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetRealStatus(
                c: fmi2Component,
                kind: fmi2StatusKind,
                v: *mut fmi2Real,
            ) -> fmi2Status {
                api::get_real_status::<M>(c, kind, v)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetIntegerStatus(
                c: fmi2Component,
                kind: fmi2StatusKind,
                v: *mut fmi2Integer,
            ) -> fmi2Status {
                api::get_integer_status::<M>(c, kind, v)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetBooleanStatus(
                c: fmi2Component,
                kind: fmi2StatusKind,
                v: *mut fmi2Boolean,
            ) -> fmi2Status {
                api::get_boolean_status::<M>(c, kind, v)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetStringStatus(
                c: fmi2Component,
                kind: fmi2StatusKind,
                v: *mut fmi2String,
            ) -> fmi2Status {
                api::get_string_status::<M>(c, kind, v)
            }
        }
    };
}

/// Exports the 10 FMI 2.0 Model Exchange functions for a [`ModelExchange`] model, beside
/// [`export_fmi2_cs!`] of the same type (which exports the functions both interfaces share).
#[macro_export]
macro_rules! export_fmi2_me {
    ($model:ty) => {
        #[allow(non_snake_case, clippy::missing_safety_doc)]
        mod fmi2_me_exports {
            use super::*;
            use $crate::ffi::*;
            use $crate::me_api;
            type M = $model;

            #[no_mangle]
            pub unsafe extern "C" fn fmi2EnterEventMode(c: fmi2Component) -> fmi2Status {
                me_api::enter_event_mode::<M>(c, "fmi2EnterEventMode")
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2NewDiscreteStates(
                c: fmi2Component,
                info: *mut fmi2EventInfo,
            ) -> fmi2Status {
                me_api::new_discrete_states::<M>(c, info, "fmi2NewDiscreteStates")
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2EnterContinuousTimeMode(c: fmi2Component) -> fmi2Status {
                me_api::enter_continuous_time_mode::<M>(c, "fmi2EnterContinuousTimeMode")
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2CompletedIntegratorStep(
                c: fmi2Component,
                no_prior: fmi2Boolean,
                enter_event_mode: *mut fmi2Boolean,
                terminate: *mut fmi2Boolean,
            ) -> fmi2Status {
                me_api::completed_integrator_step::<M>(
                    c,
                    no_prior,
                    enter_event_mode,
                    terminate,
                    "fmi2CompletedIntegratorStep",
                )
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2SetTime(c: fmi2Component, time: fmi2Real) -> fmi2Status {
                me_api::set_time::<M>(c, time, "fmi2SetTime")
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2SetContinuousStates(
                c: fmi2Component,
                x: *const fmi2Real,
                nx: usize,
            ) -> fmi2Status {
                me_api::set_continuous_states::<M>(c, x, nx, "fmi2SetContinuousStates")
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetDerivatives(
                c: fmi2Component,
                dx: *mut fmi2Real,
                nx: usize,
            ) -> fmi2Status {
                me_api::get_derivatives::<M>(c, dx, nx, "fmi2GetDerivatives")
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetEventIndicators(
                c: fmi2Component,
                z: *mut fmi2Real,
                nz: usize,
            ) -> fmi2Status {
                me_api::get_event_indicators::<M>(c, z, nz, "fmi2GetEventIndicators")
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetContinuousStates(
                c: fmi2Component,
                x: *mut fmi2Real,
                nx: usize,
            ) -> fmi2Status {
                me_api::get_continuous_states::<M>(c, x, nx, "fmi2GetContinuousStates")
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetNominalsOfContinuousStates(
                c: fmi2Component,
                x: *mut fmi2Real,
                nx: usize,
            ) -> fmi2Status {
                me_api::get_nominals_of_continuous_states::<M>(
                    c,
                    x,
                    nx,
                    "fmi2GetNominalsOfContinuousStates",
                )
            }
        }
    };
}
