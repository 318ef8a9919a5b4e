//! The FMI 2.0 front end: what only FMI 2.0 has (`fmi2Instantiate` with its callback struct,
//! `fmi2SetupExperiment`, the status queries, `fmi2EventInfo`), and `export_fmu!`'s FMI 2.0
//! half, which defines every `fmi2*` function, each checked at compile time against the
//! standard's function type from `fmi-sys` (`fmi2DoStepTYPE`, ...). What both versions share
//! is in [`crate::abi`]; the logic behind every call is [`crate::Instance`]'s.

use crate::abi::{call, Handle};
use crate::ffi::{self, cstr};
use crate::instance::{Error, Instance};
use crate::log::{Callback, Logger};
use crate::state_machine::Interface;
use crate::{FmuModel, InstantiateContext};
use model_description::FmiVersion;
use std::ffi::CStr;
use std::panic::{catch_unwind, AssertUnwindSafe};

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
    let result = catch_unwind(AssertUnwindSafe(|| {
        // SAFETY: C strings from the importer.
        let name = unsafe { cstr(instance_name) };
        let logger_name = name
            .map(CStr::to_owned)
            .unwrap_or_else(|| c"<NULL instance name>".to_owned());
        let logger = Logger::new(
            Callback::Fmi2(cb.logger, cb.componentEnvironment),
            logger_name,
            logging_on != 0,
        );
        let fail = |logger: Logger, msg: String| {
            logger.error(&format!("fmi2Instantiate: {msg}"));
            std::ptr::null_mut()
        };
        let name = match name.map(|n| n.to_string_lossy().into_owned()) {
            Some(n) if !n.is_empty() => n,
            _ => return fail(logger, "instanceName is NULL or empty".into()),
        };
        #[allow(non_upper_case_globals)]
        let interface = match fmu_type {
            sys::fmi2Type_fmi2ModelExchange => Interface::ModelExchange,
            sys::fmi2Type_fmi2CoSimulation => Interface::CoSimulation,
            other => {
                return fail(
                    logger,
                    format!("fmuType {other} is neither Model Exchange (0) nor Co-Simulation (1)"),
                )
            }
        };
        // SAFETY: C string from the importer.
        let guid = match unsafe { cstr(guid) } {
            Some(g) => g.to_string_lossy().into_owned(),
            None => return fail(logger, "fmuGUID is NULL".into()),
        };
        // SAFETY: C string from the importer.
        let resource_dir = match unsafe { cstr(resource_location) } {
            None => None,
            Some(uri) => match crate::uri::resource_dir_from_uri(&uri.to_string_lossy()) {
                Ok(d) => Some(d),
                Err(e) => return fail(logger, e),
            },
        };
        let ctx = InstantiateContext {
            instance_name: name,
            guid,
            resource_dir,
        };
        match Instance::<M>::new(ctx, interface, V, logger) {
            Ok(inst) => ffi::register(inst) as fmi2Component,
            Err((logger, msg)) => fail(logger, msg),
        }
    }));
    result.unwrap_or(std::ptr::null_mut())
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
            $crate::__fmi_fn!(fmi2, fmi2FreeInstance, fmi2FreeInstanceTYPE, (c: fmi2Component) -> () {
                unsafe { abi::free_instance::<M>(c, V) }
            });
            $crate::__fmi_fn!(fmi2, fmi2SetupExperiment, fmi2SetupExperimentTYPE, (c: fmi2Component, _tol_defined: fmi2Boolean, _tol: fmi2Real, t0: fmi2Real, stop_defined: fmi2Boolean, t1: fmi2Real) -> fmi2Status {
                unsafe { fmi2::setup_experiment::<M>(c, t0, stop_defined, t1) }
            });
            $crate::__fmi_fn!(fmi2, fmi2EnterInitializationMode, fmi2EnterInitializationModeTYPE, (c: fmi2Component) -> fmi2Status {
                unsafe { abi::simple::<M>(c, V, "fmi2EnterInitializationMode", I::enter_initialization_mode) }
            });
            $crate::__fmi_fn!(fmi2, fmi2ExitInitializationMode, fmi2ExitInitializationModeTYPE, (c: fmi2Component) -> fmi2Status {
                unsafe { abi::simple::<M>(c, V, "fmi2ExitInitializationMode", I::exit_initialization_mode) }
            });
            $crate::__fmi_fn!(fmi2, fmi2Terminate, fmi2TerminateTYPE, (c: fmi2Component) -> fmi2Status {
                unsafe { abi::simple::<M>(c, V, "fmi2Terminate", I::terminate) }
            });
            $crate::__fmi_fn!(fmi2, fmi2Reset, fmi2ResetTYPE, (c: fmi2Component) -> fmi2Status {
                unsafe { abi::simple::<M>(c, V, "fmi2Reset", I::reset) }
            });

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

            $crate::__fmi_fn!(fmi2, fmi2GetFMUstate, fmi2GetFMUstateTYPE, (c: fmi2Component, s: *mut fmi2FMUstate) -> fmi2Status {
                unsafe { abi::get_fmu_state::<M>(c, V, "fmi2GetFMUstate", s) }
            });
            $crate::__fmi_fn!(fmi2, fmi2SetFMUstate, fmi2SetFMUstateTYPE, (c: fmi2Component, s: fmi2FMUstate) -> fmi2Status {
                unsafe { abi::set_fmu_state::<M>(c, V, "fmi2SetFMUstate", s) }
            });
            $crate::__fmi_fn!(fmi2, fmi2FreeFMUstate, fmi2FreeFMUstateTYPE, (c: fmi2Component, s: *mut fmi2FMUstate) -> fmi2Status {
                unsafe { abi::free_fmu_state::<M>(c, V, "fmi2FreeFMUstate", s) }
            });
            $crate::__fmi_fn!(fmi2, fmi2SerializedFMUstateSize, fmi2SerializedFMUstateSizeTYPE, (c: fmi2Component, s: fmi2FMUstate, size: *mut usize) -> fmi2Status {
                unsafe { abi::serialized_fmu_state_size::<M>(c, V, "fmi2SerializedFMUstateSize", s, size) }
            });
            $crate::__fmi_fn!(fmi2, fmi2SerializeFMUstate, fmi2SerializeFMUstateTYPE, (c: fmi2Component, s: fmi2FMUstate, b: *mut fmi2Byte, size: usize) -> fmi2Status {
                unsafe { abi::serialize_fmu_state::<M>(c, V, "fmi2SerializeFMUstate", s, b.cast(), size) }
            });
            $crate::__fmi_fn!(fmi2, fmi2DeSerializeFMUstate, fmi2DeSerializeFMUstateTYPE, (c: fmi2Component, b: *const fmi2Byte, size: usize, s: *mut fmi2FMUstate) -> fmi2Status {
                unsafe { abi::deserialize_fmu_state::<M>(c, V, "fmi2DeSerializeFMUstate", b.cast(), size, s) }
            });
            $crate::__fmi_fn!(fmi2, fmi2GetDirectionalDerivative, fmi2GetDirectionalDerivativeTYPE, (c: fmi2Component, _u: Vr, _nu: usize, _k: Vr, _nk: usize, _dk: *const fmi2Real, _du: *mut fmi2Real) -> fmi2Status {
                unsafe { abi::unsupported::<M>(c, V, "fmi2GetDirectionalDerivative", "providesDirectionalDerivative is false") }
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

            // Model Exchange.
            $crate::__fmi_fn!(fmi2, fmi2EnterEventMode, fmi2EnterEventModeTYPE, (c: fmi2Component) -> fmi2Status {
                unsafe { abi::simple::<M>(c, V, "fmi2EnterEventMode", I::enter_event_mode) }
            });
            $crate::__fmi_fn!(fmi2, fmi2NewDiscreteStates, fmi2NewDiscreteStatesTYPE, (c: fmi2Component, info: *mut fmi2EventInfo) -> fmi2Status {
                unsafe { fmi2::new_discrete_states::<M>(c, info) }
            });
            $crate::__fmi_fn!(fmi2, fmi2EnterContinuousTimeMode, fmi2EnterContinuousTimeModeTYPE, (c: fmi2Component) -> fmi2Status {
                unsafe { abi::simple::<M>(c, V, "fmi2EnterContinuousTimeMode", I::enter_continuous_time_mode) }
            });
            $crate::__fmi_fn!(fmi2, fmi2CompletedIntegratorStep, fmi2CompletedIntegratorStepTYPE, (c: fmi2Component, _no_set_prior: fmi2Boolean, event: *mut fmi2Boolean, terminate: *mut fmi2Boolean) -> fmi2Status {
                unsafe { abi::completed_integrator_step::<M, fmi2Boolean>(c, V, "fmi2CompletedIntegratorStep", event, terminate) }
            });
            $crate::__fmi_fn!(fmi2, fmi2SetTime, fmi2SetTimeTYPE, (c: fmi2Component, t: fmi2Real) -> fmi2Status {
                unsafe { abi::set_time::<M>(c, V, "fmi2SetTime", t) }
            });
            $crate::__fmi_fn!(fmi2, fmi2SetContinuousStates, fmi2SetContinuousStatesTYPE, (c: fmi2Component, x: *const fmi2Real, n: usize) -> fmi2Status {
                unsafe { abi::set_continuous_states::<M>(c, V, "fmi2SetContinuousStates", x, n) }
            });
            $crate::__fmi_fn!(fmi2, fmi2GetDerivatives, fmi2GetDerivativesTYPE, (c: fmi2Component, x: *mut fmi2Real, n: usize) -> fmi2Status {
                unsafe { abi::get_array::<M>(c, V, "fmi2GetDerivatives", StateArray::Derivatives, x, n) }
            });
            $crate::__fmi_fn!(fmi2, fmi2GetEventIndicators, fmi2GetEventIndicatorsTYPE, (c: fmi2Component, z: *mut fmi2Real, n: usize) -> fmi2Status {
                unsafe { abi::get_array::<M>(c, V, "fmi2GetEventIndicators", StateArray::EventIndicators, z, n) }
            });
            $crate::__fmi_fn!(fmi2, fmi2GetContinuousStates, fmi2GetContinuousStatesTYPE, (c: fmi2Component, x: *mut fmi2Real, n: usize) -> fmi2Status {
                unsafe { abi::get_array::<M>(c, V, "fmi2GetContinuousStates", StateArray::ContinuousStates, x, n) }
            });
            $crate::__fmi_fn!(fmi2, fmi2GetNominalsOfContinuousStates, fmi2GetNominalsOfContinuousStatesTYPE, (c: fmi2Component, x: *mut fmi2Real, n: usize) -> fmi2Status {
                unsafe { abi::get_array::<M>(c, V, "fmi2GetNominalsOfContinuousStates", StateArray::Nominals, x, n) }
            });
        }
    };
}
