//! [`export_fmi3!`](crate::export_fmi3): the 75 FMI 3.0 functions under their C names, each
//! checked at compile time against the standard's function type (`fmi3XTYPE` of
//! `fmi3FunctionTypes.h`, through `fmi-sys`). Every body is one call into `crate::fmi3`.

/// Exports the FMI 3.0 C API for a [`Model`](crate::Model) type, beside
/// [`export_fmi2_cs!`](crate::export_fmi2_cs) in the same library. `export_fmi3!(M)`: a
/// Co-Simulation unit (the Model Exchange functions refuse); `export_fmi3!(M, model_exchange)`:
/// Co-Simulation and Model Exchange of a [`ModelExchange`](crate::ModelExchange) model, whose
/// event indicators are also Float64 variables of the description.
#[macro_export]
macro_rules! export_fmi3 {
    ($model:ty) => {
        $crate::export_fmi3!(@common $model, None);
        #[allow(non_snake_case, clippy::missing_safety_doc)]
        mod fmi3_no_model_exchange {
            use super::*;
            use $crate::fmi3::types::*;
            use $crate::fmi3;
            type M = $model;
            const WHY: &str = "the FMU has no Model Exchange interface";
            #[no_mangle]
            pub unsafe extern "C" fn fmi3EnterEventMode(c: fmi3Instance) -> fmi3Status {
                fmi3::unsupported::<M>(c, "fmi3EnterEventMode", "hasEventMode is false")
            }
            const _: fmi3EnterEventModeTYPE = Some(fmi3EnterEventMode);
            #[no_mangle]
            pub unsafe extern "C" fn fmi3UpdateDiscreteStates(c: fmi3Instance, a: *mut fmi3Boolean, b: *mut fmi3Boolean, d: *mut fmi3Boolean, e: *mut fmi3Boolean, f: *mut fmi3Boolean, g: *mut fmi3Float64) -> fmi3Status {
                fmi3::unsupported::<M>(c, "fmi3UpdateDiscreteStates", "hasEventMode is false")
            }
            const _: fmi3UpdateDiscreteStatesTYPE = Some(fmi3UpdateDiscreteStates);
            #[no_mangle]
            pub unsafe extern "C" fn fmi3EnterContinuousTimeMode(c: fmi3Instance) -> fmi3Status {
                fmi3::unsupported::<M>(c, "fmi3EnterContinuousTimeMode", WHY)
            }
            const _: fmi3EnterContinuousTimeModeTYPE = Some(fmi3EnterContinuousTimeMode);
            #[no_mangle]
            pub unsafe extern "C" fn fmi3CompletedIntegratorStep(c: fmi3Instance, no_prior: fmi3Boolean, enter: *mut fmi3Boolean, terminate: *mut fmi3Boolean) -> fmi3Status {
                fmi3::unsupported::<M>(c, "fmi3CompletedIntegratorStep", WHY)
            }
            const _: fmi3CompletedIntegratorStepTYPE = Some(fmi3CompletedIntegratorStep);
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetTime(c: fmi3Instance, t: fmi3Float64) -> fmi3Status {
                fmi3::unsupported::<M>(c, "fmi3SetTime", WHY)
            }
            const _: fmi3SetTimeTYPE = Some(fmi3SetTime);
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetContinuousStates(c: fmi3Instance, x: *const fmi3Float64, nx: usize) -> fmi3Status {
                fmi3::unsupported::<M>(c, "fmi3SetContinuousStates", WHY)
            }
            const _: fmi3SetContinuousStatesTYPE = Some(fmi3SetContinuousStates);
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetContinuousStateDerivatives(c: fmi3Instance, dx: *mut fmi3Float64, nx: usize) -> fmi3Status {
                fmi3::unsupported::<M>(c, "fmi3GetContinuousStateDerivatives", WHY)
            }
            const _: fmi3GetContinuousStateDerivativesTYPE = Some(fmi3GetContinuousStateDerivatives);
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetEventIndicators(c: fmi3Instance, z: *mut fmi3Float64, nz: usize) -> fmi3Status {
                fmi3::unsupported::<M>(c, "fmi3GetEventIndicators", WHY)
            }
            const _: fmi3GetEventIndicatorsTYPE = Some(fmi3GetEventIndicators);
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetContinuousStates(c: fmi3Instance, x: *mut fmi3Float64, nx: usize) -> fmi3Status {
                fmi3::unsupported::<M>(c, "fmi3GetContinuousStates", WHY)
            }
            const _: fmi3GetContinuousStatesTYPE = Some(fmi3GetContinuousStates);
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetNominalsOfContinuousStates(c: fmi3Instance, x: *mut fmi3Float64, nx: usize) -> fmi3Status {
                fmi3::unsupported::<M>(c, "fmi3GetNominalsOfContinuousStates", WHY)
            }
            const _: fmi3GetNominalsOfContinuousStatesTYPE = Some(fmi3GetNominalsOfContinuousStates);
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetNumberOfEventIndicators(c: fmi3Instance, n: *mut usize) -> fmi3Status {
                fmi3::unsupported::<M>(c, "fmi3GetNumberOfEventIndicators", WHY)
            }
            const _: fmi3GetNumberOfEventIndicatorsTYPE = Some(fmi3GetNumberOfEventIndicators);
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetNumberOfContinuousStates(c: fmi3Instance, n: *mut usize) -> fmi3Status {
                fmi3::unsupported::<M>(c, "fmi3GetNumberOfContinuousStates", WHY)
            }
            const _: fmi3GetNumberOfContinuousStatesTYPE = Some(fmi3GetNumberOfContinuousStates);
        }
    };
    ($model:ty, model_exchange) => {
        $crate::export_fmi3!(@common $model, Some(|m: &mut $model, z: &mut [f64]| {
            <$model as $crate::ModelExchange>::event_indicators(m, z)
        }));
        #[allow(non_snake_case, clippy::missing_safety_doc)]
        mod fmi3_model_exchange {
            use super::*;
            use $crate::fmi3::types::*;
            use $crate::fmi3::exchange;
            type M = $model;
            #[no_mangle]
            pub unsafe extern "C" fn fmi3EnterEventMode(c: fmi3Instance) -> fmi3Status {
                exchange::enter_event_mode::<M>(c)
            }
            const _: fmi3EnterEventModeTYPE = Some(fmi3EnterEventMode);
            #[no_mangle]
            pub unsafe extern "C" fn fmi3UpdateDiscreteStates(c: fmi3Instance, a: *mut fmi3Boolean, b: *mut fmi3Boolean, d: *mut fmi3Boolean, e: *mut fmi3Boolean, f: *mut fmi3Boolean, g: *mut fmi3Float64) -> fmi3Status {
                exchange::update_discrete_states::<M>(c, a, b, d, e, f, g)
            }
            const _: fmi3UpdateDiscreteStatesTYPE = Some(fmi3UpdateDiscreteStates);
            #[no_mangle]
            pub unsafe extern "C" fn fmi3EnterContinuousTimeMode(c: fmi3Instance) -> fmi3Status {
                exchange::enter_continuous_time_mode::<M>(c)
            }
            const _: fmi3EnterContinuousTimeModeTYPE = Some(fmi3EnterContinuousTimeMode);
            #[no_mangle]
            pub unsafe extern "C" fn fmi3CompletedIntegratorStep(c: fmi3Instance, no_prior: fmi3Boolean, enter: *mut fmi3Boolean, terminate: *mut fmi3Boolean) -> fmi3Status {
                exchange::completed_integrator_step::<M>(c, no_prior, enter, terminate)
            }
            const _: fmi3CompletedIntegratorStepTYPE = Some(fmi3CompletedIntegratorStep);
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetTime(c: fmi3Instance, t: fmi3Float64) -> fmi3Status {
                exchange::set_time::<M>(c, t)
            }
            const _: fmi3SetTimeTYPE = Some(fmi3SetTime);
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetContinuousStates(c: fmi3Instance, x: *const fmi3Float64, nx: usize) -> fmi3Status {
                exchange::set_continuous_states::<M>(c, x, nx)
            }
            const _: fmi3SetContinuousStatesTYPE = Some(fmi3SetContinuousStates);
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetContinuousStateDerivatives(c: fmi3Instance, dx: *mut fmi3Float64, nx: usize) -> fmi3Status {
                exchange::get_continuous_state_derivatives::<M>(c, dx, nx)
            }
            const _: fmi3GetContinuousStateDerivativesTYPE = Some(fmi3GetContinuousStateDerivatives);
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetEventIndicators(c: fmi3Instance, z: *mut fmi3Float64, nz: usize) -> fmi3Status {
                exchange::get_event_indicators::<M>(c, z, nz)
            }
            const _: fmi3GetEventIndicatorsTYPE = Some(fmi3GetEventIndicators);
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetContinuousStates(c: fmi3Instance, x: *mut fmi3Float64, nx: usize) -> fmi3Status {
                exchange::get_continuous_states::<M>(c, x, nx)
            }
            const _: fmi3GetContinuousStatesTYPE = Some(fmi3GetContinuousStates);
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetNominalsOfContinuousStates(c: fmi3Instance, x: *mut fmi3Float64, nx: usize) -> fmi3Status {
                exchange::get_nominals_of_continuous_states::<M>(c, x, nx)
            }
            const _: fmi3GetNominalsOfContinuousStatesTYPE = Some(fmi3GetNominalsOfContinuousStates);
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetNumberOfEventIndicators(c: fmi3Instance, n: *mut usize) -> fmi3Status {
                exchange::get_count::<M>(c, "fmi3GetNumberOfEventIndicators", <M as $crate::Model>::info().number_of_event_indicators, n)
            }
            const _: fmi3GetNumberOfEventIndicatorsTYPE = Some(fmi3GetNumberOfEventIndicators);
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetNumberOfContinuousStates(c: fmi3Instance, n: *mut usize) -> fmi3Status {
                exchange::get_count::<M>(c, "fmi3GetNumberOfContinuousStates", <M as $crate::Model>::info().continuous_states.len(), n)
            }
            const _: fmi3GetNumberOfContinuousStatesTYPE = Some(fmi3GetNumberOfContinuousStates);
        }
    };
    (@common $model:ty, $indicators:expr) => {
        #[allow(non_snake_case, clippy::missing_safety_doc)]
        mod fmi3_exports {
            use super::*;
            use $crate::api;
            use $crate::fmi3::types::*;
            use $crate::fmi3::{self, values};
            type M = $model;
            const INDICATORS: values::Indicators<M> = $indicators;
            #[no_mangle]
            pub extern "C" fn fmi3GetVersion() -> *const ::std::ffi::c_char {
                fmi3::get_version()
            }
            const _: fmi3GetVersionTYPE = Some(fmi3GetVersion);
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetDebugLogging(c: fmi3Instance, on: fmi3Boolean, n: usize, cats: *const fmi3String) -> fmi3Status {
                fmi3::set_debug_logging::<M>(c, on, n, cats)
            }
            const _: fmi3SetDebugLoggingTYPE = Some(fmi3SetDebugLogging);
            #[no_mangle]
            pub unsafe extern "C" fn fmi3InstantiateCoSimulation(name: fmi3String, token: fmi3String, resources: fmi3String, _visible: fmi3Boolean, logging_on: fmi3Boolean, event_mode_used: fmi3Boolean, early_return_allowed: fmi3Boolean, _required: *const fmi3ValueReference, _n_required: usize, env: fmi3InstanceEnvironment, log: fmi3LogMessageCallback, _intermediate: fmi3IntermediateUpdateCallback) -> fmi3Instance {
                fmi3::instantiate_co_simulation::<M>(name, token, resources, logging_on, event_mode_used, early_return_allowed, env, log)
            }
            const _: fmi3InstantiateCoSimulationTYPE = Some(fmi3InstantiateCoSimulation);
            #[no_mangle]
            pub unsafe extern "C" fn fmi3InstantiateModelExchange(name: fmi3String, token: fmi3String, resources: fmi3String, _visible: fmi3Boolean, logging_on: fmi3Boolean, env: fmi3InstanceEnvironment, log: fmi3LogMessageCallback) -> fmi3Instance {
                fmi3::instantiate::<M>("fmi3InstantiateModelExchange", $crate::Interface::ModelExchange, name, token, resources, logging_on, env, log)
            }
            const _: fmi3InstantiateModelExchangeTYPE = Some(fmi3InstantiateModelExchange);
            #[no_mangle]
            pub unsafe extern "C" fn fmi3InstantiateScheduledExecution(name: fmi3String, _token: fmi3String, _resources: fmi3String, _visible: fmi3Boolean, _logging_on: fmi3Boolean, env: fmi3InstanceEnvironment, log: fmi3LogMessageCallback, _clock_update: fmi3ClockUpdateCallback, _lock: fmi3LockPreemptionCallback, _unlock: fmi3UnlockPreemptionCallback) -> fmi3Instance {
                fmi3::instantiate_scheduled_execution::<M>(name, env, log)
            }
            const _: fmi3InstantiateScheduledExecutionTYPE = Some(fmi3InstantiateScheduledExecution);
            #[no_mangle]
            pub unsafe extern "C" fn fmi3FreeInstance(c: fmi3Instance) {
                api::free_instance::<M>(c)
            }
            const _: fmi3FreeInstanceTYPE = Some(fmi3FreeInstance);
            #[no_mangle]
            pub unsafe extern "C" fn fmi3EnterInitializationMode(c: fmi3Instance, tol_defined: fmi3Boolean, tol: fmi3Float64, start: fmi3Float64, stop_defined: fmi3Boolean, stop: fmi3Float64) -> fmi3Status {
                fmi3::enter_initialization_mode::<M>(c, tol_defined, tol, start, stop_defined, stop)
            }
            const _: fmi3EnterInitializationModeTYPE = Some(fmi3EnterInitializationMode);
            #[no_mangle]
            pub unsafe extern "C" fn fmi3ExitInitializationMode(c: fmi3Instance) -> fmi3Status {
                fmi3::status(api::exit_initialization_mode::<M>(c, "fmi3ExitInitializationMode"))
            }
            const _: fmi3ExitInitializationModeTYPE = Some(fmi3ExitInitializationMode);
            #[no_mangle]
            pub unsafe extern "C" fn fmi3Terminate(c: fmi3Instance) -> fmi3Status {
                fmi3::status(api::terminate::<M>(c, "fmi3Terminate"))
            }
            const _: fmi3TerminateTYPE = Some(fmi3Terminate);
            #[no_mangle]
            pub unsafe extern "C" fn fmi3Reset(c: fmi3Instance) -> fmi3Status {
                fmi3::status(api::reset::<M>(c, "fmi3Reset"))
            }
            const _: fmi3ResetTYPE = Some(fmi3Reset);
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetFloat64(c: fmi3Instance, vr: *const fmi3ValueReference, n: usize, v: *mut fmi3Float64, nv: usize) -> fmi3Status {
                values::get_float64::<M>(c, vr, n, v, nv, INDICATORS)
            }
            const _: fmi3GetFloat64TYPE = Some(fmi3GetFloat64);
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetFloat64(c: fmi3Instance, vr: *const fmi3ValueReference, n: usize, v: *const fmi3Float64, nv: usize) -> fmi3Status {
                values::set_float64::<M>(c, vr, n, v, nv)
            }
            const _: fmi3SetFloat64TYPE = Some(fmi3SetFloat64);
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetInt32(c: fmi3Instance, vr: *const fmi3ValueReference, n: usize, v: *mut fmi3Int32, nv: usize) -> fmi3Status {
                values::get_int32::<M>(c, vr, n, v, nv)
            }
            const _: fmi3GetInt32TYPE = Some(fmi3GetInt32);
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetInt32(c: fmi3Instance, vr: *const fmi3ValueReference, n: usize, v: *const fmi3Int32, nv: usize) -> fmi3Status {
                values::set_int32::<M>(c, vr, n, v, nv)
            }
            const _: fmi3SetInt32TYPE = Some(fmi3SetInt32);
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetBoolean(c: fmi3Instance, vr: *const fmi3ValueReference, n: usize, v: *mut fmi3Boolean, nv: usize) -> fmi3Status {
                values::get_boolean::<M>(c, vr, n, v, nv)
            }
            const _: fmi3GetBooleanTYPE = Some(fmi3GetBoolean);
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetBoolean(c: fmi3Instance, vr: *const fmi3ValueReference, n: usize, v: *const fmi3Boolean, nv: usize) -> fmi3Status {
                values::set_boolean::<M>(c, vr, n, v, nv)
            }
            const _: fmi3SetBooleanTYPE = Some(fmi3SetBoolean);
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetString(c: fmi3Instance, vr: *const fmi3ValueReference, n: usize, v: *mut fmi3String, nv: usize) -> fmi3Status {
                values::get_string::<M>(c, vr, n, v, nv)
            }
            const _: fmi3GetStringTYPE = Some(fmi3GetString);
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetString(c: fmi3Instance, vr: *const fmi3ValueReference, n: usize, v: *const fmi3String, nv: usize) -> fmi3Status {
                values::set_string::<M>(c, vr, n, v, nv)
            }
            const _: fmi3SetStringTYPE = Some(fmi3SetString);
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetFloat32(c: fmi3Instance, vr: *const fmi3ValueReference, n: usize, _v: *mut fmi3Float32, _nv: usize) -> fmi3Status {
                values::no_variables_of_type::<M>(c, "fmi3GetFloat32", "Float32", vr, n)
            }
            const _: fmi3GetFloat32TYPE = Some(fmi3GetFloat32);
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetFloat32(c: fmi3Instance, vr: *const fmi3ValueReference, n: usize, _v: *const fmi3Float32, _nv: usize) -> fmi3Status {
                values::no_variables_of_type::<M>(c, "fmi3SetFloat32", "Float32", vr, n)
            }
            const _: fmi3SetFloat32TYPE = Some(fmi3SetFloat32);
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetInt8(c: fmi3Instance, vr: *const fmi3ValueReference, n: usize, _v: *mut fmi3Int8, _nv: usize) -> fmi3Status {
                values::no_variables_of_type::<M>(c, "fmi3GetInt8", "Int8", vr, n)
            }
            const _: fmi3GetInt8TYPE = Some(fmi3GetInt8);
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetInt8(c: fmi3Instance, vr: *const fmi3ValueReference, n: usize, _v: *const fmi3Int8, _nv: usize) -> fmi3Status {
                values::no_variables_of_type::<M>(c, "fmi3SetInt8", "Int8", vr, n)
            }
            const _: fmi3SetInt8TYPE = Some(fmi3SetInt8);
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetUInt8(c: fmi3Instance, vr: *const fmi3ValueReference, n: usize, _v: *mut fmi3UInt8, _nv: usize) -> fmi3Status {
                values::no_variables_of_type::<M>(c, "fmi3GetUInt8", "UInt8", vr, n)
            }
            const _: fmi3GetUInt8TYPE = Some(fmi3GetUInt8);
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetUInt8(c: fmi3Instance, vr: *const fmi3ValueReference, n: usize, _v: *const fmi3UInt8, _nv: usize) -> fmi3Status {
                values::no_variables_of_type::<M>(c, "fmi3SetUInt8", "UInt8", vr, n)
            }
            const _: fmi3SetUInt8TYPE = Some(fmi3SetUInt8);
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetInt16(c: fmi3Instance, vr: *const fmi3ValueReference, n: usize, _v: *mut fmi3Int16, _nv: usize) -> fmi3Status {
                values::no_variables_of_type::<M>(c, "fmi3GetInt16", "Int16", vr, n)
            }
            const _: fmi3GetInt16TYPE = Some(fmi3GetInt16);
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetInt16(c: fmi3Instance, vr: *const fmi3ValueReference, n: usize, _v: *const fmi3Int16, _nv: usize) -> fmi3Status {
                values::no_variables_of_type::<M>(c, "fmi3SetInt16", "Int16", vr, n)
            }
            const _: fmi3SetInt16TYPE = Some(fmi3SetInt16);
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetUInt16(c: fmi3Instance, vr: *const fmi3ValueReference, n: usize, _v: *mut fmi3UInt16, _nv: usize) -> fmi3Status {
                values::no_variables_of_type::<M>(c, "fmi3GetUInt16", "UInt16", vr, n)
            }
            const _: fmi3GetUInt16TYPE = Some(fmi3GetUInt16);
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetUInt16(c: fmi3Instance, vr: *const fmi3ValueReference, n: usize, _v: *const fmi3UInt16, _nv: usize) -> fmi3Status {
                values::no_variables_of_type::<M>(c, "fmi3SetUInt16", "UInt16", vr, n)
            }
            const _: fmi3SetUInt16TYPE = Some(fmi3SetUInt16);
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetUInt32(c: fmi3Instance, vr: *const fmi3ValueReference, n: usize, _v: *mut fmi3UInt32, _nv: usize) -> fmi3Status {
                values::no_variables_of_type::<M>(c, "fmi3GetUInt32", "UInt32", vr, n)
            }
            const _: fmi3GetUInt32TYPE = Some(fmi3GetUInt32);
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetUInt32(c: fmi3Instance, vr: *const fmi3ValueReference, n: usize, _v: *const fmi3UInt32, _nv: usize) -> fmi3Status {
                values::no_variables_of_type::<M>(c, "fmi3SetUInt32", "UInt32", vr, n)
            }
            const _: fmi3SetUInt32TYPE = Some(fmi3SetUInt32);
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetInt64(c: fmi3Instance, vr: *const fmi3ValueReference, n: usize, _v: *mut fmi3Int64, _nv: usize) -> fmi3Status {
                values::no_variables_of_type::<M>(c, "fmi3GetInt64", "Int64", vr, n)
            }
            const _: fmi3GetInt64TYPE = Some(fmi3GetInt64);
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetInt64(c: fmi3Instance, vr: *const fmi3ValueReference, n: usize, _v: *const fmi3Int64, _nv: usize) -> fmi3Status {
                values::no_variables_of_type::<M>(c, "fmi3SetInt64", "Int64", vr, n)
            }
            const _: fmi3SetInt64TYPE = Some(fmi3SetInt64);
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetUInt64(c: fmi3Instance, vr: *const fmi3ValueReference, n: usize, _v: *mut fmi3UInt64, _nv: usize) -> fmi3Status {
                values::no_variables_of_type::<M>(c, "fmi3GetUInt64", "UInt64", vr, n)
            }
            const _: fmi3GetUInt64TYPE = Some(fmi3GetUInt64);
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetUInt64(c: fmi3Instance, vr: *const fmi3ValueReference, n: usize, _v: *const fmi3UInt64, _nv: usize) -> fmi3Status {
                values::no_variables_of_type::<M>(c, "fmi3SetUInt64", "UInt64", vr, n)
            }
            const _: fmi3SetUInt64TYPE = Some(fmi3SetUInt64);
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetBinary(c: fmi3Instance, vr: *const fmi3ValueReference, n: usize, _sizes: *mut usize, _v: *mut fmi3Binary, _nv: usize) -> fmi3Status {
                values::no_variables_of_type::<M>(c, "fmi3GetBinary", "Binary", vr, n)
            }
            const _: fmi3GetBinaryTYPE = Some(fmi3GetBinary);
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetBinary(c: fmi3Instance, vr: *const fmi3ValueReference, n: usize, _sizes: *const usize, _v: *const fmi3Binary, _nv: usize) -> fmi3Status {
                values::no_variables_of_type::<M>(c, "fmi3SetBinary", "Binary", vr, n)
            }
            const _: fmi3SetBinaryTYPE = Some(fmi3SetBinary);
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetClock(c: fmi3Instance, vr: *const fmi3ValueReference, n: usize, _v: *mut fmi3Clock) -> fmi3Status {
                values::no_variables_of_type::<M>(c, "fmi3GetClock", "Clock", vr, n)
            }
            const _: fmi3GetClockTYPE = Some(fmi3GetClock);
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetClock(c: fmi3Instance, vr: *const fmi3ValueReference, n: usize, _v: *const fmi3Clock) -> fmi3Status {
                values::no_variables_of_type::<M>(c, "fmi3SetClock", "Clock", vr, n)
            }
            const _: fmi3SetClockTYPE = Some(fmi3SetClock);
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetNumberOfVariableDependencies(c: fmi3Instance, _vr: fmi3ValueReference, _n: *mut usize) -> fmi3Status {
                fmi3::unsupported::<M>(c, "fmi3GetNumberOfVariableDependencies", "the model description declares no dependencies")
            }
            const _: fmi3GetNumberOfVariableDependenciesTYPE = Some(fmi3GetNumberOfVariableDependencies);
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetVariableDependencies(c: fmi3Instance, _dependent: fmi3ValueReference, _e: *mut usize, _i: *mut fmi3ValueReference, _ei: *mut usize, _k: *mut fmi3DependencyKind, _n: usize) -> fmi3Status {
                fmi3::unsupported::<M>(c, "fmi3GetVariableDependencies", "the model description declares no dependencies")
            }
            const _: fmi3GetVariableDependenciesTYPE = Some(fmi3GetVariableDependencies);
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetFMUState(c: fmi3Instance, s: *mut fmi3FMUState) -> fmi3Status {
                fmi3::status(api::get_fmu_state::<M>(c, s, "fmi3GetFMUState"))
            }
            const _: fmi3GetFMUStateTYPE = Some(fmi3GetFMUState);
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetFMUState(c: fmi3Instance, s: fmi3FMUState) -> fmi3Status {
                fmi3::status(api::set_fmu_state::<M>(c, s, "fmi3SetFMUState"))
            }
            const _: fmi3SetFMUStateTYPE = Some(fmi3SetFMUState);
            #[no_mangle]
            pub unsafe extern "C" fn fmi3FreeFMUState(c: fmi3Instance, s: *mut fmi3FMUState) -> fmi3Status {
                fmi3::status(api::free_fmu_state::<M>(c, s, "fmi3FreeFMUState"))
            }
            const _: fmi3FreeFMUStateTYPE = Some(fmi3FreeFMUState);
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SerializedFMUStateSize(c: fmi3Instance, s: fmi3FMUState, size: *mut usize) -> fmi3Status {
                fmi3::status(api::serialized_fmu_state_size::<M>(c, s, size, "fmi3SerializedFMUStateSize"))
            }
            const _: fmi3SerializedFMUStateSizeTYPE = Some(fmi3SerializedFMUStateSize);
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SerializeFMUState(c: fmi3Instance, s: fmi3FMUState, bytes: *mut fmi3Byte, size: usize) -> fmi3Status {
                fmi3::status(api::serialize_fmu_state::<M>(c, s, bytes.cast(), size, "fmi3SerializeFMUState"))
            }
            const _: fmi3SerializeFMUStateTYPE = Some(fmi3SerializeFMUState);
            #[no_mangle]
            pub unsafe extern "C" fn fmi3DeserializeFMUState(c: fmi3Instance, bytes: *const fmi3Byte, size: usize, s: *mut fmi3FMUState) -> fmi3Status {
                fmi3::status(api::deserialize_fmu_state::<M>(c, bytes.cast(), size, s, "fmi3DeserializeFMUState"))
            }
            const _: fmi3DeserializeFMUStateTYPE = Some(fmi3DeserializeFMUState);
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetDirectionalDerivative(c: fmi3Instance, unknowns: *const fmi3ValueReference, n_unknowns: usize, knowns: *const fmi3ValueReference, n_knowns: usize, seed: *const fmi3Float64, n_seed: usize, sensitivity: *mut fmi3Float64, n_sensitivity: usize) -> fmi3Status {
                values::get_directional_derivative::<M>(c, unknowns, n_unknowns, knowns, n_knowns, seed, n_seed, sensitivity, n_sensitivity)
            }
            const _: fmi3GetDirectionalDerivativeTYPE = Some(fmi3GetDirectionalDerivative);
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetAdjointDerivative(c: fmi3Instance, unknowns: *const fmi3ValueReference, n_unknowns: usize, knowns: *const fmi3ValueReference, n_knowns: usize, seed: *const fmi3Float64, n_seed: usize, sensitivity: *mut fmi3Float64, n_sensitivity: usize) -> fmi3Status {
                values::get_adjoint_derivative::<M>(c, unknowns, n_unknowns, knowns, n_knowns, seed, n_seed, sensitivity, n_sensitivity)
            }
            const _: fmi3GetAdjointDerivativeTYPE = Some(fmi3GetAdjointDerivative);
            #[no_mangle]
            pub unsafe extern "C" fn fmi3EnterConfigurationMode(c: fmi3Instance) -> fmi3Status {
                fmi3::unsupported::<M>(c, "fmi3EnterConfigurationMode", "the FMU has no structural parameters")
            }
            const _: fmi3EnterConfigurationModeTYPE = Some(fmi3EnterConfigurationMode);
            #[no_mangle]
            pub unsafe extern "C" fn fmi3ExitConfigurationMode(c: fmi3Instance) -> fmi3Status {
                fmi3::unsupported::<M>(c, "fmi3ExitConfigurationMode", "the FMU has no structural parameters")
            }
            const _: fmi3ExitConfigurationModeTYPE = Some(fmi3ExitConfigurationMode);
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetIntervalDecimal(c: fmi3Instance, _vr: *const fmi3ValueReference, _n: usize, _i: *mut fmi3Float64, _q: *mut fmi3IntervalQualifier) -> fmi3Status {
                fmi3::unsupported::<M>(c, "fmi3GetIntervalDecimal", "the FMU has no clocks")
            }
            const _: fmi3GetIntervalDecimalTYPE = Some(fmi3GetIntervalDecimal);
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetIntervalFraction(c: fmi3Instance, _vr: *const fmi3ValueReference, _n: usize, _counters: *mut fmi3UInt64, _r: *mut fmi3UInt64, _q: *mut fmi3IntervalQualifier) -> fmi3Status {
                fmi3::unsupported::<M>(c, "fmi3GetIntervalFraction", "the FMU has no clocks")
            }
            const _: fmi3GetIntervalFractionTYPE = Some(fmi3GetIntervalFraction);
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetShiftDecimal(c: fmi3Instance, _vr: *const fmi3ValueReference, _n: usize, _s: *mut fmi3Float64) -> fmi3Status {
                fmi3::unsupported::<M>(c, "fmi3GetShiftDecimal", "the FMU has no clocks")
            }
            const _: fmi3GetShiftDecimalTYPE = Some(fmi3GetShiftDecimal);
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetShiftFraction(c: fmi3Instance, _vr: *const fmi3ValueReference, _n: usize, _counters: *mut fmi3UInt64, _r: *mut fmi3UInt64) -> fmi3Status {
                fmi3::unsupported::<M>(c, "fmi3GetShiftFraction", "the FMU has no clocks")
            }
            const _: fmi3GetShiftFractionTYPE = Some(fmi3GetShiftFraction);
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetIntervalDecimal(c: fmi3Instance, _vr: *const fmi3ValueReference, _n: usize, _i: *const fmi3Float64) -> fmi3Status {
                fmi3::unsupported::<M>(c, "fmi3SetIntervalDecimal", "the FMU has no clocks")
            }
            const _: fmi3SetIntervalDecimalTYPE = Some(fmi3SetIntervalDecimal);
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetIntervalFraction(c: fmi3Instance, _vr: *const fmi3ValueReference, _n: usize, _counters: *const fmi3UInt64, _r: *const fmi3UInt64) -> fmi3Status {
                fmi3::unsupported::<M>(c, "fmi3SetIntervalFraction", "the FMU has no clocks")
            }
            const _: fmi3SetIntervalFractionTYPE = Some(fmi3SetIntervalFraction);
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetShiftDecimal(c: fmi3Instance, _vr: *const fmi3ValueReference, _n: usize, _s: *const fmi3Float64) -> fmi3Status {
                fmi3::unsupported::<M>(c, "fmi3SetShiftDecimal", "the FMU has no clocks")
            }
            const _: fmi3SetShiftDecimalTYPE = Some(fmi3SetShiftDecimal);
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetShiftFraction(c: fmi3Instance, _vr: *const fmi3ValueReference, _n: usize, _counters: *const fmi3UInt64, _r: *const fmi3UInt64) -> fmi3Status {
                fmi3::unsupported::<M>(c, "fmi3SetShiftFraction", "the FMU has no clocks")
            }
            const _: fmi3SetShiftFractionTYPE = Some(fmi3SetShiftFraction);
            #[no_mangle]
            pub unsafe extern "C" fn fmi3EvaluateDiscreteStates(c: fmi3Instance) -> fmi3Status {
                fmi3::unsupported::<M>(c, "fmi3EvaluateDiscreteStates", "providesEvaluateDiscreteStates is false")
            }
            const _: fmi3EvaluateDiscreteStatesTYPE = Some(fmi3EvaluateDiscreteStates);
            #[no_mangle]
            pub unsafe extern "C" fn fmi3EnterStepMode(c: fmi3Instance) -> fmi3Status {
                fmi3::enter_step_mode::<M>(c)
            }
            const _: fmi3EnterStepModeTYPE = Some(fmi3EnterStepMode);
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetOutputDerivatives(c: fmi3Instance, _vr: *const fmi3ValueReference, _n: usize, _orders: *const fmi3Int32, _v: *mut fmi3Float64, _nv: usize) -> fmi3Status {
                fmi3::unsupported::<M>(c, "fmi3GetOutputDerivatives", "maxOutputDerivativeOrder is 0")
            }
            const _: fmi3GetOutputDerivativesTYPE = Some(fmi3GetOutputDerivatives);
            #[no_mangle]
            pub unsafe extern "C" fn fmi3DoStep(c: fmi3Instance, t: fmi3Float64, h: fmi3Float64, no_prior: fmi3Boolean, event: *mut fmi3Boolean, terminate: *mut fmi3Boolean, early: *mut fmi3Boolean, last: *mut fmi3Float64) -> fmi3Status {
                fmi3::do_step::<M>(c, t, h, no_prior, event, terminate, early, last)
            }
            const _: fmi3DoStepTYPE = Some(fmi3DoStep);
            #[no_mangle]
            pub unsafe extern "C" fn fmi3ActivateModelPartition(c: fmi3Instance, _clock: fmi3ValueReference, _t: fmi3Float64) -> fmi3Status {
                fmi3::unsupported::<M>(c, "fmi3ActivateModelPartition", "the FMU has no Scheduled Execution interface")
            }
            const _: fmi3ActivateModelPartitionTYPE = Some(fmi3ActivateModelPartition);
        }
    };
}
