//! The FMI 2.0 front end: what only FMI 2.0 has (`fmi2Instantiate` with its callback struct,
//! `fmi2SetupExperiment`, the status queries, `fmi2EventInfo`), and `export_fmu!`'s FMI 2.0
//! half, which defines every `fmi2*` function, each checked at compile time against the
//! standard's function type from `fmi-sys` (`fmi2DoStepTYPE`, ...). What both versions share
//! is in [`crate::abi`]; the logic behind every call is [`crate::Instance`]'s.

use crate::abi::{call, Handle};
use crate::ffi::{self, cstr};
use crate::instance::{Error, Instance};
use crate::log::Callback;
use crate::state_machine::Interface;
use crate::FmuModel;
use model_description::FmiVersion;

pub use fmi_sys::fmi2 as sys;
pub use sys::{
    fmi2Boolean, fmi2Byte, fmi2CallbackFunctions, fmi2Component, fmi2EventInfo, fmi2FMUstate,
    fmi2Integer, fmi2Real, fmi2Status, fmi2StatusKind, fmi2String, fmi2Type, fmi2ValueReference,
};

/// This front end's version, for the shared calls.
pub const V: FmiVersion = FmiVersion::Fmi2;

/// # Safety
/// C caller contract of `fmi2Instantiate`.
pub unsafe fn instantiate<M: FmuModel>(
    instance_name: fmi2String,
    fmu_type: fmi2Type,
    guid: fmi2String,
    resource_location: fmi2String,
    functions: *const fmi2CallbackFunctions,
    logging_on: fmi2Boolean,
) -> fmi2Component {
    if functions.is_null() {
        return std::ptr::null_mut();
    }
    // SAFETY: checked for NULL; the importer owns the struct for the instance's lifetime.
    let cb = unsafe { &*functions };
    if cb.logger.is_none() {
        return std::ptr::null_mut();
    }
    let callback = Callback::Fmi2(cb.logger, cb.componentEnvironment);
    ffi::instantiate_guarded::<M>(callback, logging_on != 0, || {
        // SAFETY (all three): C strings from the importer.
        let name = unsafe { cstr(instance_name) };
        #[allow(non_upper_case_globals)]
        let interface = match fmu_type {
            sys::fmi2Type_fmi2ModelExchange => Ok(Interface::ModelExchange),
            sys::fmi2Type_fmi2CoSimulation => Ok(Interface::CoSimulation),
            other => Err(format!(
                "fmuType {other} is neither Model Exchange (0) nor Co-Simulation (1)"
            )),
        };
        let resources = match unsafe { cstr(resource_location) } {
            None => Ok(None),
            Some(uri) => crate::uri::resource_dir_from_uri(&uri.to_string_lossy()).map(Some),
        };
        ffi::Request {
            func: "fmi2Instantiate",
            interface,
            name,
            token: (unsafe { cstr(guid) }, "fmuGUID"),
            resources,
            version: V,
        }
    })
}

/// # Safety
/// C caller contract of `fmi2SetupExperiment`.
pub unsafe fn setup_experiment<M: FmuModel>(
    c: Handle,
    start_time: fmi2Real,
    stop_time_defined: fmi2Boolean,
    stop_time: fmi2Real,
) -> fmi2Status {
    let stop = (stop_time_defined != 0).then_some(stop_time);
    // SAFETY: the contract of this function.
    unsafe {
        call::<M>(c, V, "fmi2SetupExperiment", |i| {
            i.setup_experiment(start_time, stop)
        })
    }
}

/// `fmi2GetRealStatus` (`fmi2LastSuccessfulTime`) and `fmi2GetBooleanStatus`
/// (`fmi2Terminated`): the one kind of its type this FMU answers, `answer(instance)`; the
/// other kinds are Discard.
///
/// # Safety
/// C caller contract of the function `func`; `value` NULL or writable.
pub unsafe fn get_status<M: FmuModel, T>(
    c: Handle,
    func: &str,
    (kind, answered, type_name): (fmi2StatusKind, fmi2StatusKind, &str),
    value: *mut T,
    answer: fn(&Instance<M>) -> T,
) -> fmi2Status {
    // SAFETY: the contract of this function.
    unsafe {
        call::<M>(c, V, func, |i| {
            if kind != answered {
                return Err(Error::discard(format!(
                    "status kind {kind} has no {type_name} value"
                )));
            }
            if value.is_null() {
                return Err(Error::new("value is NULL"));
            }
            i.last_successful_time()?;
            *value = answer(i);
            Ok(())
        })
    }
}

/// # Safety
/// C caller contract of `fmi2NewDiscreteStates`.
pub unsafe fn new_discrete_states<M: FmuModel>(c: Handle, info: *mut fmi2EventInfo) -> fmi2Status {
    // SAFETY: the contract of this function.
    unsafe {
        call::<M>(c, V, "fmi2NewDiscreteStates", |i| {
            if info.is_null() {
                return Err(Error::new("fmi2EventInfo is NULL"));
            }
            let e = i.new_discrete_states()?;
            *info = fmi2EventInfo {
                newDiscreteStatesNeeded: e.new_discrete_states_needed.into(),
                terminateSimulation: e.terminate_simulation.into(),
                nominalsOfContinuousStatesChanged: e.nominals_changed.into(),
                valuesOfContinuousStatesChanged: e.values_changed.into(),
                nextEventTimeDefined: e.next_event_time.is_some().into(),
                nextEventTime: e.next_event_time.unwrap_or(0.0),
            };
            Ok(())
        })
    }
}

/// Defines the C function `$name` and checks it against the standard's `$ty` of the version
/// module `$v` (`fmi2`, `fmi3`).
#[doc(hidden)]
#[macro_export]
macro_rules! __fmi_fn {
    ($v:ident, $name:ident, $ty:ident, ($($arg:ident: $t:ty),*) -> $ret:ty $body:block) => {
        #[no_mangle]
        pub unsafe extern "C" fn $name($($arg: $t),*) -> $ret $body
        const _: $crate::$v::sys::$ty = Some($name);
    };
}

/// The `fmi2*` symbols of `$m`; each is checked against the standard's function type.
#[doc(hidden)]
#[macro_export]
macro_rules! __export_fmi2_functions {
    ($m:ty) => {
        mod __fmi2_exports {
            #![allow(non_snake_case, clippy::missing_safety_doc)]
            use super::*;
            use std::ffi::c_char;
            use $crate::abi::{self, call};
            use $crate::fmi2::sys::*;
            use $crate::fmi2::{self, V};
            use $crate::instance::{Instance, StateArray};
            use $crate::Value;
            type M = $m;
            type I = Instance<M>;
            type Vr = *const fmi2ValueReference;

            $crate::__fmi_fn!(fmi2, fmi2GetTypesPlatform, fmi2GetTypesPlatformTYPE, () -> *const c_char {
                fmi2TypesPlatform.as_ptr().cast()
            });
            $crate::__fmi_fn!(fmi2, fmi2GetVersion, fmi2GetVersionTYPE, () -> *const c_char {
                fmi2Version.as_ptr().cast()
            });
            $crate::__fmi_fn!(fmi2, fmi2SetDebugLogging, fmi2SetDebugLoggingTYPE, (c: fmi2Component, on: fmi2Boolean, n: usize, cats: *const fmi2String) -> fmi2Status {
                unsafe { abi::set_debug_logging::<M>(c, V, "fmi2SetDebugLogging", on != 0, n, cats) }
            });
            $crate::__fmi_fn!(fmi2, fmi2Instantiate, fmi2InstantiateTYPE, (name: fmi2String, ty: fmi2Type, guid: fmi2String, res: fmi2String, f: *const fmi2CallbackFunctions, _visible: fmi2Boolean, logging: fmi2Boolean) -> fmi2Component {
                unsafe { fmi2::instantiate::<M>(name, ty, guid, res, f, logging) }
            });
            $crate::__fmi_fn!(fmi2, fmi2SetupExperiment, fmi2SetupExperimentTYPE, (c: fmi2Component, _tol_defined: fmi2Boolean, _tol: fmi2Real, t0: fmi2Real, stop_defined: fmi2Boolean, t1: fmi2Real) -> fmi2Status {
                unsafe { fmi2::setup_experiment::<M>(c, t0, stop_defined, t1) }
            });

            $crate::__fmi_shared!(fmi2, fmi2Component, fmi2Status, fmi2Real, fmi2Boolean, fmi2FMUstate, fmi2Byte;
                simple: [
                    fmi2EnterInitializationMode fmi2EnterInitializationModeTYPE enter_initialization_mode,
                    fmi2ExitInitializationMode fmi2ExitInitializationModeTYPE exit_initialization_mode,
                    fmi2Terminate fmi2TerminateTYPE terminate,
                    fmi2Reset fmi2ResetTYPE reset,
                    fmi2EnterEventMode fmi2EnterEventModeTYPE enter_event_mode,
                    fmi2EnterContinuousTimeMode fmi2EnterContinuousTimeModeTYPE enter_continuous_time_mode,
                ];
                arrays: [
                    fmi2GetDerivatives fmi2GetDerivativesTYPE Derivatives,
                    fmi2GetEventIndicators fmi2GetEventIndicatorsTYPE EventIndicators,
                    fmi2GetContinuousStates fmi2GetContinuousStatesTYPE ContinuousStates,
                    fmi2GetNominalsOfContinuousStates fmi2GetNominalsOfContinuousStatesTYPE Nominals,
                ];
                fmi2SetTime fmi2SetTimeTYPE, fmi2SetContinuousStates fmi2SetContinuousStatesTYPE,
                fmi2CompletedIntegratorStep fmi2CompletedIntegratorStepTYPE, fmi2FreeInstance fmi2FreeInstanceTYPE;
                fmi2GetFMUstate fmi2GetFMUstateTYPE, fmi2SetFMUstate fmi2SetFMUstateTYPE,
                fmi2FreeFMUstate fmi2FreeFMUstateTYPE, fmi2SerializedFMUstateSize fmi2SerializedFMUstateSizeTYPE,
                fmi2SerializeFMUstate fmi2SerializeFMUstateTYPE, fmi2DeSerializeFMUstate fmi2DeSerializeFMUstateTYPE
            );

            $crate::__fmi_fn!(fmi2, fmi2GetReal, fmi2GetRealTYPE, (c: fmi2Component, vr: Vr, n: usize, v: *mut fmi2Real) -> fmi2Status {
                unsafe { abi::get_reals::<M>(c, V, "fmi2GetReal", vr, n, v, n) }
            });
            $crate::__fmi_fn!(fmi2, fmi2GetInteger, fmi2GetIntegerTYPE, (c: fmi2Component, vr: Vr, n: usize, v: *mut fmi2Integer) -> fmi2Status {
                unsafe { abi::get_values::<M, _>(c, V, "fmi2GetInteger", $crate::BaseType::Integer, vr, n, v, n, |x| match x { Value::Integer(i) => Some(*i), _ => None }) }
            });
            $crate::__fmi_fn!(fmi2, fmi2GetBoolean, fmi2GetBooleanTYPE, (c: fmi2Component, vr: Vr, n: usize, v: *mut fmi2Boolean) -> fmi2Status {
                unsafe { abi::get_values::<M, _>(c, V, "fmi2GetBoolean", $crate::BaseType::Boolean, vr, n, v, n, |x| match x { Value::Boolean(b) => Some(fmi2Boolean::from(*b)), _ => None }) }
            });
            // Returned strings would point into the instance's values; no variable of ours is a
            // String, so every reference fails the type check.
            $crate::__fmi_fn!(fmi2, fmi2GetString, fmi2GetStringTYPE, (c: fmi2Component, vr: Vr, n: usize, v: *mut fmi2String) -> fmi2Status {
                unsafe { abi::get_values::<M, _>(c, V, "fmi2GetString", $crate::BaseType::String, vr, n, v, n, |_| None) }
            });
            $crate::__fmi_fn!(fmi2, fmi2SetReal, fmi2SetRealTYPE, (c: fmi2Component, vr: Vr, n: usize, v: *const fmi2Real) -> fmi2Status {
                unsafe { abi::set_reals::<M>(c, V, "fmi2SetReal", vr, n, v, n) }
            });
            $crate::__fmi_fn!(fmi2, fmi2SetInteger, fmi2SetIntegerTYPE, (c: fmi2Component, vr: Vr, n: usize, v: *const fmi2Integer) -> fmi2Status {
                unsafe { abi::set_values::<M, _>(c, V, "fmi2SetInteger", vr, n, v, n, Value::Integer) }
            });
            $crate::__fmi_fn!(fmi2, fmi2SetBoolean, fmi2SetBooleanTYPE, (c: fmi2Component, vr: Vr, n: usize, v: *const fmi2Boolean) -> fmi2Status {
                unsafe { abi::set_values::<M, _>(c, V, "fmi2SetBoolean", vr, n, v, n, |b| Value::Boolean(b != 0)) }
            });
            $crate::__fmi_fn!(fmi2, fmi2SetString, fmi2SetStringTYPE, (c: fmi2Component, vr: Vr, n: usize, v: *const fmi2String) -> fmi2Status {
                unsafe { abi::set_strings::<M>(c, V, "fmi2SetString", vr, n, v) }
            });

            $crate::__fmi_fn!(fmi2, fmi2GetDirectionalDerivative, fmi2GetDirectionalDerivativeTYPE, (c: fmi2Component, u: Vr, nu: usize, k: Vr, nk: usize, dk: *const fmi2Real, du: *mut fmi2Real) -> fmi2Status {
                unsafe { abi::derivative::<M>(c, V, "fmi2GetDirectionalDerivative", false, (u, nu), (k, nk), (dk, nk), (du, nu)) }
            });

            // Co-Simulation.
            $crate::__fmi_fn!(fmi2, fmi2SetRealInputDerivatives, fmi2SetRealInputDerivativesTYPE, (c: fmi2Component, _vr: Vr, _n: usize, _o: *const fmi2Integer, _v: *const fmi2Real) -> fmi2Status {
                unsafe { abi::unsupported::<M>(c, V, "fmi2SetRealInputDerivatives", "canInterpolateInputs is false: inputs are held constant over a step") }
            });
            $crate::__fmi_fn!(fmi2, fmi2GetRealOutputDerivatives, fmi2GetRealOutputDerivativesTYPE, (c: fmi2Component, _vr: Vr, _n: usize, _o: *const fmi2Integer, _v: *mut fmi2Real) -> fmi2Status {
                unsafe { abi::unsupported::<M>(c, V, "fmi2GetRealOutputDerivatives", "maxOutputDerivativeOrder is 0") }
            });
            $crate::__fmi_fn!(fmi2, fmi2DoStep, fmi2DoStepTYPE, (c: fmi2Component, t: fmi2Real, h: fmi2Real, _no_set_prior: fmi2Boolean) -> fmi2Status {
                unsafe { call::<M>(c, V, "fmi2DoStep", |i| i.do_step(t, h)) }
            });
            $crate::__fmi_fn!(fmi2, fmi2CancelStep, fmi2CancelStepTYPE, (c: fmi2Component) -> fmi2Status {
                unsafe { abi::unsupported::<M>(c, V, "fmi2CancelStep", "fmi2DoStep is synchronous: there is never a step in progress to cancel") }
            });
            $crate::__fmi_fn!(fmi2, fmi2GetStatus, fmi2GetStatusTYPE, (c: fmi2Component, _k: fmi2StatusKind, _v: *mut fmi2Status) -> fmi2Status {
                unsafe { call::<M>(c, V, "fmi2GetStatus", |i| i.status_query()) }
            });
            $crate::__fmi_fn!(fmi2, fmi2GetRealStatus, fmi2GetRealStatusTYPE, (c: fmi2Component, k: fmi2StatusKind, v: *mut fmi2Real) -> fmi2Status {
                let kind = (k, fmi2StatusKind_fmi2LastSuccessfulTime, "Real");
                unsafe { fmi2::get_status::<M, _>(c, "fmi2GetRealStatus", kind, v, I::time) }
            });
            $crate::__fmi_fn!(fmi2, fmi2GetIntegerStatus, fmi2GetIntegerStatusTYPE, (c: fmi2Component, _k: fmi2StatusKind, _v: *mut fmi2Integer) -> fmi2Status {
                unsafe { call::<M>(c, V, "fmi2GetIntegerStatus", |i| i.status_query()) }
            });
            $crate::__fmi_fn!(fmi2, fmi2GetBooleanStatus, fmi2GetBooleanStatusTYPE, (c: fmi2Component, k: fmi2StatusKind, v: *mut fmi2Boolean) -> fmi2Status {
                let kind = (k, fmi2StatusKind_fmi2Terminated, "Boolean");
                unsafe { fmi2::get_status::<M, _>(c, "fmi2GetBooleanStatus", kind, v, |i| fmi2Boolean::from(i.terminated())) }
            });
            $crate::__fmi_fn!(fmi2, fmi2GetStringStatus, fmi2GetStringStatusTYPE, (c: fmi2Component, _k: fmi2StatusKind, _v: *mut fmi2String) -> fmi2Status {
                unsafe { call::<M>(c, V, "fmi2GetStringStatus", |i| i.status_query()) }
            });

            $crate::__fmi_fn!(fmi2, fmi2NewDiscreteStates, fmi2NewDiscreteStatesTYPE, (c: fmi2Component, info: *mut fmi2EventInfo) -> fmi2Status {
                unsafe { fmi2::new_discrete_states::<M>(c, info) }
            });
        }
    };
}
