//! The FMI 2.0 front end: every `fmi2*` function, generic over the model type. `export_fmi2!`
//! wraps these in `#[no_mangle] extern "C"` functions with the standard's names. What is the
//! same in both versions (the registry of live instances, pointer checks, `catch_unwind`) is
//! in the internal `ffi` module; the logic behind each call is [`Instance`]'s.

use crate::ffi::{self, cstr, fmu_state, slice, slice_mut};
use crate::instance::{Fail, Instance, Outcome};
use crate::log::{Callback, Logger};
use crate::state_machine::Interface;
use crate::{FmuModel, InstantiateContext};
use fmi_sys::fmi2 as sys;
use model_description::FmiVersion;
use model_description::{BaseType, Value};
use std::ffi::{c_char, CStr};
use std::panic::{catch_unwind, AssertUnwindSafe};

pub use sys::{
    fmi2Boolean, fmi2Byte, fmi2CallbackFunctions, fmi2Component, fmi2FMUstate, fmi2Integer,
    fmi2Real, fmi2Status, fmi2StatusKind, fmi2String, fmi2Type, fmi2ValueReference,
};

/// Runs `f` on the live FMI 2.0 instance `c` (see [`ffi::with`]).
///
/// # Safety
/// `c` must be NULL or a pointer returned by `instantiate::<M>` (checked against the registry).
unsafe fn with<M: FmuModel>(
    c: fmi2Component,
    func: &str,
    f: impl FnOnce(&mut Instance<M>) -> Outcome,
) -> fmi2Status {
    // SAFETY: the contract of this function.
    unsafe { ffi::with::<M>(c.cast(), FmiVersion::Fmi2, func, f) }.fmi2()
}

pub fn get_types_platform() -> *const c_char {
    sys::fmi2TypesPlatform.as_ptr().cast()
}

pub fn get_version() -> *const c_char {
    sys::fmi2Version.as_ptr().cast()
}

/// # Safety
/// C caller contract of `fmi2Instantiate`.
pub unsafe fn instantiate<M: FmuModel>(
    instance_name: fmi2String,
    fmu_type: fmi2Type,
    guid: fmi2String,
    resource_location: fmi2String,
    functions: *const fmi2CallbackFunctions,
    _visible: fmi2Boolean,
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
        match Instance::<M>::new(ctx, interface, FmiVersion::Fmi2, logger) {
            Ok(inst) => ffi::register(inst) as fmi2Component,
            Err((logger, msg)) => fail(logger, msg),
        }
    }));
    result.unwrap_or(std::ptr::null_mut())
}

/// # Safety
/// C caller contract of `fmi2FreeInstance`.
pub unsafe fn free_instance<M: FmuModel>(c: fmi2Component) {
    // SAFETY: the contract of this function.
    unsafe { ffi::free::<M>(c.cast(), FmiVersion::Fmi2) }
}

/// # Safety
/// C caller contract of `fmi2SetDebugLogging`.
pub unsafe fn set_debug_logging<M: FmuModel>(
    c: fmi2Component,
    logging_on: fmi2Boolean,
    n: usize,
    categories: *const fmi2String,
) -> fmi2Status {
    // SAFETY: the contract of this function.
    unsafe {
        with::<M>(c, "fmi2SetDebugLogging", |inst| {
            let ptrs = slice(categories, n, "categories[]")?;
            let mut names = Vec::with_capacity(n);
            for p in ptrs {
                names.push(cstr(*p).ok_or_else(|| Fail::error("a category name is NULL"))?);
            }
            inst.set_debug_logging(logging_on != 0, &names)
        })
    }
}

/// # Safety
/// C caller contract of `fmi2SetupExperiment`.
pub unsafe fn setup_experiment<M: FmuModel>(
    c: fmi2Component,
    _tolerance_defined: fmi2Boolean,
    _tolerance: fmi2Real,
    start_time: fmi2Real,
    stop_time_defined: fmi2Boolean,
    stop_time: fmi2Real,
) -> fmi2Status {
    let stop = (stop_time_defined != 0).then_some(stop_time);
    // SAFETY: the contract of this function.
    unsafe {
        with::<M>(c, "fmi2SetupExperiment", |i| {
            i.setup_experiment(start_time, stop)
        })
    }
}

macro_rules! simple {
    ($(#[$doc:meta])* $name:ident, $cname:literal, $method:ident) => {
        $(#[$doc])*
        /// # Safety
        /// C caller contract of the FMI function of the same name.
        pub unsafe fn $name<M: FmuModel>(c: fmi2Component) -> fmi2Status {
            // SAFETY: the contract of this function.
            unsafe { with::<M>(c, $cname, |i| i.$method()) }
        }
    };
}

simple!(
    enter_initialization_mode,
    "fmi2EnterInitializationMode",
    enter_initialization_mode
);
simple!(
    exit_initialization_mode,
    "fmi2ExitInitializationMode",
    exit_initialization_mode
);
simple!(terminate, "fmi2Terminate", terminate);
simple!(reset, "fmi2Reset", reset);

/// # Safety
/// C caller contract of `fmi2GetReal`.
pub unsafe fn get_real<M: FmuModel>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    n: usize,
    out: *mut fmi2Real,
) -> fmi2Status {
    // SAFETY: the contract of this function.
    unsafe {
        with::<M>(c, "fmi2GetReal", |i| {
            let (vrs, out) = (slice(vr, n, "vr[]")?, slice_mut(out, n, "value[]")?);
            i.get_reals(vrs, out)
        })
    }
}

/// # Safety
/// C caller contract of `fmi2GetInteger`.
pub unsafe fn get_integer<M: FmuModel>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    n: usize,
    out: *mut fmi2Integer,
) -> fmi2Status {
    // SAFETY: the contract of this function.
    unsafe {
        with::<M>(c, "fmi2GetInteger", |i| {
            let (vrs, out) = (slice(vr, n, "vr[]")?, slice_mut(out, n, "value[]")?);
            let values = i.get(vrs, BaseType::Integer)?;
            for (o, vr) in out.iter_mut().zip(vrs) {
                if let Some(Value::Integer(x)) = values.slot(*vr) {
                    *o = *x;
                }
            }
            Ok(())
        })
    }
}

/// # Safety
/// C caller contract of `fmi2GetBoolean`.
pub unsafe fn get_boolean<M: FmuModel>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    n: usize,
    out: *mut fmi2Boolean,
) -> fmi2Status {
    // SAFETY: the contract of this function.
    unsafe {
        with::<M>(c, "fmi2GetBoolean", |i| {
            let (vrs, out) = (slice(vr, n, "vr[]")?, slice_mut(out, n, "value[]")?);
            let values = i.get(vrs, BaseType::Boolean)?;
            for (o, vr) in out.iter_mut().zip(vrs) {
                if let Some(Value::Boolean(x)) = values.slot(*vr) {
                    *o = fmi2Boolean::from(*x);
                }
            }
            Ok(())
        })
    }
}

/// # Safety
/// C caller contract of `fmi2GetString`. Returned strings stay valid until the next call
/// on this instance (they point into the instance's own values).
pub unsafe fn get_string<M: FmuModel>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    n: usize,
    out: *mut fmi2String,
) -> fmi2Status {
    // SAFETY: the contract of this function.
    unsafe {
        with::<M>(c, "fmi2GetString", |i| {
            let (vrs, out) = (slice(vr, n, "vr[]")?, slice_mut(out, n, "value[]")?);
            // No flexarm FMU has String variables: any reference fails the type check.
            i.get(vrs, BaseType::String)?;
            let _ = out;
            Ok(())
        })
    }
}

/// # Safety
/// C caller contract of `fmi2SetReal`.
pub unsafe fn set_real<M: FmuModel>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    n: usize,
    value: *const fmi2Real,
) -> fmi2Status {
    // SAFETY: the contract of this function.
    unsafe {
        with::<M>(c, "fmi2SetReal", |i| {
            let (vrs, vals) = (slice(vr, n, "vr[]")?, slice(value, n, "value[]")?);
            i.set_reals(vrs, vals)
        })
    }
}

/// # Safety
/// C caller contract of `fmi2SetInteger`.
pub unsafe fn set_integer<M: FmuModel>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    n: usize,
    value: *const fmi2Integer,
) -> fmi2Status {
    // SAFETY: the contract of this function.
    unsafe {
        with::<M>(c, "fmi2SetInteger", |i| {
            let (vrs, vals) = (slice(vr, n, "vr[]")?, slice(value, n, "value[]")?);
            i.set(vrs, |k| Value::Integer(vals[k]))
        })
    }
}

/// # Safety
/// C caller contract of `fmi2SetBoolean`.
pub unsafe fn set_boolean<M: FmuModel>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    n: usize,
    value: *const fmi2Boolean,
) -> fmi2Status {
    // SAFETY: the contract of this function.
    unsafe {
        with::<M>(c, "fmi2SetBoolean", |i| {
            let (vrs, vals) = (slice(vr, n, "vr[]")?, slice(value, n, "value[]")?);
            i.set(vrs, |k| Value::Boolean(vals[k] != 0))
        })
    }
}

/// # Safety
/// C caller contract of `fmi2SetString`.
pub unsafe fn set_string<M: FmuModel>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    n: usize,
    value: *const fmi2String,
) -> fmi2Status {
    // SAFETY: the contract of this function.
    unsafe {
        with::<M>(c, "fmi2SetString", |i| {
            let (vrs, ptrs) = (slice(vr, n, "vr[]")?, slice(value, n, "value[]")?);
            let mut vals = Vec::with_capacity(n);
            for p in ptrs {
                let s = cstr(*p).ok_or_else(|| Fail::error("a string value is NULL"))?;
                vals.push(Value::String(s.to_string_lossy().into_owned()));
            }
            i.set(vrs, |k| vals[k].clone())
        })
    }
}

/// # Safety
/// C caller contract of `fmi2GetFMUstate`.
pub unsafe fn get_fmu_state<M: FmuModel>(c: fmi2Component, state: *mut fmi2FMUstate) -> fmi2Status {
    // SAFETY: the contract of this function.
    unsafe { with::<M>(c, "fmi2GetFMUstate", |i| fmu_state::get(i, state)) }
}

/// # Safety
/// C caller contract of `fmi2SetFMUstate`.
pub unsafe fn set_fmu_state<M: FmuModel>(c: fmi2Component, state: fmi2FMUstate) -> fmi2Status {
    // SAFETY: the contract of this function.
    unsafe { with::<M>(c, "fmi2SetFMUstate", |i| fmu_state::set(i, state)) }
}

/// # Safety
/// C caller contract of `fmi2FreeFMUstate`.
pub unsafe fn free_fmu_state<M: FmuModel>(
    c: fmi2Component,
    state: *mut fmi2FMUstate,
) -> fmi2Status {
    // SAFETY: the contract of this function.
    unsafe { with::<M>(c, "fmi2FreeFMUstate", |i| fmu_state::free(i, state)) }
}

/// # Safety
/// C caller contract of `fmi2SerializedFMUstateSize`.
pub unsafe fn serialized_fmu_state_size<M: FmuModel>(
    c: fmi2Component,
    state: fmi2FMUstate,
    size: *mut usize,
) -> fmi2Status {
    // SAFETY: the contract of this function.
    unsafe {
        with::<M>(c, "fmi2SerializedFMUstateSize", |i| {
            fmu_state::size(i, state, size)
        })
    }
}

/// # Safety
/// C caller contract of `fmi2SerializeFMUstate`.
pub unsafe fn serialize_fmu_state<M: FmuModel>(
    c: fmi2Component,
    state: fmi2FMUstate,
    out: *mut fmi2Byte,
    size: usize,
) -> fmi2Status {
    // SAFETY: the contract of this function.
    unsafe {
        with::<M>(c, "fmi2SerializeFMUstate", |i| {
            fmu_state::serialize(i, state, out.cast(), size)
        })
    }
}

/// # Safety
/// C caller contract of `fmi2DeSerializeFMUstate`.
pub unsafe fn deserialize_fmu_state<M: FmuModel>(
    c: fmi2Component,
    bytes: *const fmi2Byte,
    size: usize,
    state: *mut fmi2FMUstate,
) -> fmi2Status {
    // SAFETY: the contract of this function.
    unsafe {
        with::<M>(c, "fmi2DeSerializeFMUstate", |i| {
            fmu_state::deserialize(i, bytes.cast(), size, state)
        })
    }
}

/// # Safety
/// C caller contract of `fmi2DoStep`.
pub unsafe fn do_step<M: FmuModel>(
    c: fmi2Component,
    t: fmi2Real,
    h: fmi2Real,
    _no_set_prior: fmi2Boolean,
) -> fmi2Status {
    // SAFETY: the contract of this function.
    unsafe { with::<M>(c, "fmi2DoStep", |i| i.do_step(t, h)) }
}

/// # Safety
/// C caller contract of `fmi2GetStatus` (and the Integer/String variants).
pub unsafe fn get_status<M: FmuModel>(c: fmi2Component, func: &str) -> fmi2Status {
    // SAFETY: the contract of this function.
    unsafe { with::<M>(c, func, |i| i.status_query()) }
}

/// # Safety
/// C caller contract of `fmi2GetRealStatus`.
pub unsafe fn get_real_status<M: FmuModel>(
    c: fmi2Component,
    kind: fmi2StatusKind,
    value: *mut fmi2Real,
) -> fmi2Status {
    // SAFETY: the contract of this function.
    unsafe {
        with::<M>(c, "fmi2GetRealStatus", |i| {
            if kind != sys::fmi2StatusKind_fmi2LastSuccessfulTime {
                return Err(Fail::discard(format!(
                    "status kind {kind} has no Real value"
                )));
            }
            if value.is_null() {
                return Err(Fail::error("value is NULL"));
            }
            *value = i.last_successful_time()?;
            Ok(())
        })
    }
}

/// # Safety
/// C caller contract of `fmi2GetBooleanStatus`.
pub unsafe fn get_boolean_status<M: FmuModel>(
    c: fmi2Component,
    kind: fmi2StatusKind,
    value: *mut fmi2Boolean,
) -> fmi2Status {
    // SAFETY: the contract of this function.
    unsafe {
        with::<M>(c, "fmi2GetBooleanStatus", |i| {
            if kind != sys::fmi2StatusKind_fmi2Terminated {
                return Err(Fail::discard(format!(
                    "status kind {kind} has no Boolean value"
                )));
            }
            if value.is_null() {
                return Err(Fail::error("value is NULL"));
            }
            i.last_successful_time()?;
            *value = 0; // the slave never asks to terminate the simulation
            Ok(())
        })
    }
}

/// Functions the FMU declares it does not provide (Model Exchange, directional derivatives,
/// input/output derivatives, cancelling a synchronous step): fmi2Error and a message.
///
/// # Safety
/// `c` must be NULL or a component of this FMU.
pub unsafe fn unsupported<M: FmuModel>(c: fmi2Component, func: &str, why: &str) -> fmi2Status {
    // SAFETY: the contract of this function.
    unsafe { with::<M>(c, func, |_| Err(Fail::error(why.to_string()))) }
}

// --- Model Exchange ---------------------------------------------------------------------

/// # Safety
/// C caller contract of `fmi2SetTime`.
pub unsafe fn set_time<M: FmuModel>(c: fmi2Component, t: fmi2Real) -> fmi2Status {
    // SAFETY: the contract of this function.
    unsafe { with::<M>(c, "fmi2SetTime", |i| i.set_time(t)) }
}

/// # Safety
/// C caller contract of `fmi2SetContinuousStates`.
pub unsafe fn set_continuous_states<M: FmuModel>(
    c: fmi2Component,
    x: *const fmi2Real,
    n: usize,
) -> fmi2Status {
    // SAFETY: the contract of this function.
    unsafe {
        with::<M>(c, "fmi2SetContinuousStates", |i| {
            i.set_continuous_states(slice(x, n, "x[]")?)
        })
    }
}

/// The ME functions that fill an array of `n` reals.
#[derive(Clone, Copy)]
pub enum RealArray {
    ContinuousStates,
    Derivatives,
    Nominals,
}

/// # Safety
/// C caller contract of `fmi2GetContinuousStates`, `fmi2GetDerivatives` and
/// `fmi2GetNominalsOfContinuousStates`.
pub unsafe fn get_real_array<M: FmuModel>(
    c: fmi2Component,
    what: RealArray,
    x: *mut fmi2Real,
    n: usize,
) -> fmi2Status {
    let name = match what {
        RealArray::ContinuousStates => "fmi2GetContinuousStates",
        RealArray::Derivatives => "fmi2GetDerivatives",
        RealArray::Nominals => "fmi2GetNominalsOfContinuousStates",
    };
    // SAFETY: the contract of this function.
    unsafe {
        with::<M>(c, name, |i| {
            let out = slice_mut(x, n, "x[]")?;
            match what {
                RealArray::ContinuousStates => i.get_continuous_states(out),
                RealArray::Derivatives => i.get_derivatives(out),
                RealArray::Nominals => i.get_nominals(out),
            }
        })
    }
}

/// # Safety
/// C caller contract of `fmi2GetEventIndicators`.
pub unsafe fn get_event_indicators<M: FmuModel>(
    c: fmi2Component,
    z: *mut fmi2Real,
    n: usize,
) -> fmi2Status {
    // SAFETY: the contract of this function.
    unsafe {
        with::<M>(c, "fmi2GetEventIndicators", |i| {
            slice_mut(z, n, "eventIndicators[]")?;
            i.get_event_indicators(n)
        })
    }
}

simple!(enter_event_mode, "fmi2EnterEventMode", enter_event_mode);
simple!(
    enter_continuous_time_mode,
    "fmi2EnterContinuousTimeMode",
    enter_continuous_time_mode
);

/// # Safety
/// C caller contract of `fmi2NewDiscreteStates`.
pub unsafe fn new_discrete_states<M: FmuModel>(
    c: fmi2Component,
    info: *mut sys::fmi2EventInfo,
) -> fmi2Status {
    // SAFETY: the contract of this function.
    unsafe {
        with::<M>(c, "fmi2NewDiscreteStates", |i| {
            if info.is_null() {
                return Err(Fail::error("fmi2EventInfo is NULL"));
            }
            i.new_discrete_states()?;
            // No discrete states, no events: every flag false, so that the importer's event
            // iteration ends at once.
            *info = sys::fmi2EventInfo {
                newDiscreteStatesNeeded: 0,
                terminateSimulation: 0,
                nominalsOfContinuousStatesChanged: 0,
                valuesOfContinuousStatesChanged: 0,
                nextEventTimeDefined: 0,
                nextEventTime: 0.0,
            };
            Ok(())
        })
    }
}

/// # Safety
/// C caller contract of `fmi2CompletedIntegratorStep`.
pub unsafe fn completed_integrator_step<M: FmuModel>(
    c: fmi2Component,
    enter_event_mode: *mut fmi2Boolean,
    terminate_simulation: *mut fmi2Boolean,
) -> fmi2Status {
    // SAFETY: the contract of this function.
    unsafe {
        with::<M>(c, "fmi2CompletedIntegratorStep", |i| {
            if enter_event_mode.is_null() || terminate_simulation.is_null() {
                return Err(Fail::error("enterEventMode or terminateSimulation is NULL"));
            }
            i.completed_integrator_step()?;
            // false, false: an importer must not loop into event mode (OMSimulator #1319).
            *enter_event_mode = 0;
            *terminate_simulation = 0;
            Ok(())
        })
    }
}

#[doc(hidden)]
#[macro_export]
macro_rules! __export_fmi2_functions {
    ($m:ty) => {
        mod __fmi2_exports {
            #![allow(non_snake_case, clippy::missing_safety_doc)]
            use super::*;
            use std::ffi::c_char;
            use $crate::fmi2::*;
            type M = $m;

            #[no_mangle]
            pub extern "C" fn fmi2GetTypesPlatform() -> *const c_char {
                get_types_platform()
            }
            #[no_mangle]
            pub extern "C" fn fmi2GetVersion() -> *const c_char {
                get_version()
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2SetDebugLogging(
                c: fmi2Component,
                on: fmi2Boolean,
                n: usize,
                cats: *const fmi2String,
            ) -> fmi2Status {
                unsafe { set_debug_logging::<M>(c, on, n, cats) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2Instantiate(
                name: fmi2String,
                ty: fmi2Type,
                guid: fmi2String,
                res: fmi2String,
                f: *const fmi2CallbackFunctions,
                visible: fmi2Boolean,
                logging: fmi2Boolean,
            ) -> fmi2Component {
                unsafe { instantiate::<M>(name, ty, guid, res, f, visible, logging) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2FreeInstance(c: fmi2Component) {
                unsafe { free_instance::<M>(c) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2SetupExperiment(
                c: fmi2Component,
                td: fmi2Boolean,
                tol: fmi2Real,
                t0: fmi2Real,
                sd: fmi2Boolean,
                t1: fmi2Real,
            ) -> fmi2Status {
                unsafe { setup_experiment::<M>(c, td, tol, t0, sd, t1) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2EnterInitializationMode(c: fmi2Component) -> fmi2Status {
                unsafe { enter_initialization_mode::<M>(c) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2ExitInitializationMode(c: fmi2Component) -> fmi2Status {
                unsafe { exit_initialization_mode::<M>(c) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2Terminate(c: fmi2Component) -> fmi2Status {
                unsafe { terminate::<M>(c) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2Reset(c: fmi2Component) -> fmi2Status {
                unsafe { reset::<M>(c) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetReal(
                c: fmi2Component,
                vr: *const fmi2ValueReference,
                n: usize,
                v: *mut fmi2Real,
            ) -> fmi2Status {
                unsafe { get_real::<M>(c, vr, n, v) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetInteger(
                c: fmi2Component,
                vr: *const fmi2ValueReference,
                n: usize,
                v: *mut fmi2Integer,
            ) -> fmi2Status {
                unsafe { get_integer::<M>(c, vr, n, v) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetBoolean(
                c: fmi2Component,
                vr: *const fmi2ValueReference,
                n: usize,
                v: *mut fmi2Boolean,
            ) -> fmi2Status {
                unsafe { get_boolean::<M>(c, vr, n, v) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetString(
                c: fmi2Component,
                vr: *const fmi2ValueReference,
                n: usize,
                v: *mut fmi2String,
            ) -> fmi2Status {
                unsafe { get_string::<M>(c, vr, n, v) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2SetReal(
                c: fmi2Component,
                vr: *const fmi2ValueReference,
                n: usize,
                v: *const fmi2Real,
            ) -> fmi2Status {
                unsafe { set_real::<M>(c, vr, n, v) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2SetInteger(
                c: fmi2Component,
                vr: *const fmi2ValueReference,
                n: usize,
                v: *const fmi2Integer,
            ) -> fmi2Status {
                unsafe { set_integer::<M>(c, vr, n, v) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2SetBoolean(
                c: fmi2Component,
                vr: *const fmi2ValueReference,
                n: usize,
                v: *const fmi2Boolean,
            ) -> fmi2Status {
                unsafe { set_boolean::<M>(c, vr, n, v) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2SetString(
                c: fmi2Component,
                vr: *const fmi2ValueReference,
                n: usize,
                v: *const fmi2String,
            ) -> fmi2Status {
                unsafe { set_string::<M>(c, vr, n, v) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetFMUstate(
                c: fmi2Component,
                s: *mut fmi2FMUstate,
            ) -> fmi2Status {
                unsafe { get_fmu_state::<M>(c, s) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2SetFMUstate(
                c: fmi2Component,
                s: fmi2FMUstate,
            ) -> fmi2Status {
                unsafe { set_fmu_state::<M>(c, s) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2FreeFMUstate(
                c: fmi2Component,
                s: *mut fmi2FMUstate,
            ) -> fmi2Status {
                unsafe { free_fmu_state::<M>(c, s) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2SerializedFMUstateSize(
                c: fmi2Component,
                s: fmi2FMUstate,
                size: *mut usize,
            ) -> fmi2Status {
                unsafe { serialized_fmu_state_size::<M>(c, s, size) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2SerializeFMUstate(
                c: fmi2Component,
                s: fmi2FMUstate,
                b: *mut fmi2Byte,
                size: usize,
            ) -> fmi2Status {
                unsafe { serialize_fmu_state::<M>(c, s, b, size) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2DeSerializeFMUstate(
                c: fmi2Component,
                b: *const fmi2Byte,
                size: usize,
                s: *mut fmi2FMUstate,
            ) -> fmi2Status {
                unsafe { deserialize_fmu_state::<M>(c, b, size, s) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetDirectionalDerivative(
                c: fmi2Component,
                _u: *const fmi2ValueReference,
                _nu: usize,
                _k: *const fmi2ValueReference,
                _nk: usize,
                _dk: *const fmi2Real,
                _du: *mut fmi2Real,
            ) -> fmi2Status {
                unsafe {
                    unsupported::<M>(
                        c,
                        "fmi2GetDirectionalDerivative",
                        "providesDirectionalDerivative is false",
                    )
                }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2SetRealInputDerivatives(
                c: fmi2Component,
                _vr: *const fmi2ValueReference,
                _n: usize,
                _o: *const fmi2Integer,
                _v: *const fmi2Real,
            ) -> fmi2Status {
                unsafe {
                    unsupported::<M>(
                        c,
                        "fmi2SetRealInputDerivatives",
                        "canInterpolateInputs is false: inputs are held constant over a step",
                    )
                }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetRealOutputDerivatives(
                c: fmi2Component,
                _vr: *const fmi2ValueReference,
                _n: usize,
                _o: *const fmi2Integer,
                _v: *mut fmi2Real,
            ) -> fmi2Status {
                unsafe {
                    unsupported::<M>(
                        c,
                        "fmi2GetRealOutputDerivatives",
                        "maxOutputDerivativeOrder is 0",
                    )
                }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2DoStep(
                c: fmi2Component,
                t: fmi2Real,
                h: fmi2Real,
                no_prior: fmi2Boolean,
            ) -> fmi2Status {
                unsafe { do_step::<M>(c, t, h, no_prior) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2CancelStep(c: fmi2Component) -> fmi2Status {
                unsafe {
                    unsupported::<M>(
                        c,
                        "fmi2CancelStep",
                        "fmi2DoStep is synchronous: there is never a step in progress to cancel",
                    )
                }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetStatus(
                c: fmi2Component,
                _k: fmi2StatusKind,
                _v: *mut fmi2Status,
            ) -> fmi2Status {
                unsafe { get_status::<M>(c, "fmi2GetStatus") }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetRealStatus(
                c: fmi2Component,
                k: fmi2StatusKind,
                v: *mut fmi2Real,
            ) -> fmi2Status {
                unsafe { get_real_status::<M>(c, k, v) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetIntegerStatus(
                c: fmi2Component,
                _k: fmi2StatusKind,
                _v: *mut fmi2Integer,
            ) -> fmi2Status {
                unsafe { get_status::<M>(c, "fmi2GetIntegerStatus") }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetBooleanStatus(
                c: fmi2Component,
                k: fmi2StatusKind,
                v: *mut fmi2Boolean,
            ) -> fmi2Status {
                unsafe { get_boolean_status::<M>(c, k, v) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetStringStatus(
                c: fmi2Component,
                _k: fmi2StatusKind,
                _v: *mut fmi2String,
            ) -> fmi2Status {
                unsafe { get_status::<M>(c, "fmi2GetStringStatus") }
            }
            // Model Exchange.
            #[no_mangle]
            pub unsafe extern "C" fn fmi2EnterEventMode(c: fmi2Component) -> fmi2Status {
                unsafe { enter_event_mode::<M>(c) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2NewDiscreteStates(
                c: fmi2Component,
                info: *mut $crate::sys::fmi2EventInfo,
            ) -> fmi2Status {
                unsafe { new_discrete_states::<M>(c, info) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2EnterContinuousTimeMode(c: fmi2Component) -> fmi2Status {
                unsafe { enter_continuous_time_mode::<M>(c) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2CompletedIntegratorStep(
                c: fmi2Component,
                _no_set_prior: fmi2Boolean,
                enter_event_mode: *mut fmi2Boolean,
                terminate: *mut fmi2Boolean,
            ) -> fmi2Status {
                unsafe { completed_integrator_step::<M>(c, enter_event_mode, terminate) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2SetTime(c: fmi2Component, t: fmi2Real) -> fmi2Status {
                unsafe { set_time::<M>(c, t) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2SetContinuousStates(
                c: fmi2Component,
                x: *const fmi2Real,
                n: usize,
            ) -> fmi2Status {
                unsafe { set_continuous_states::<M>(c, x, n) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetDerivatives(
                c: fmi2Component,
                x: *mut fmi2Real,
                n: usize,
            ) -> fmi2Status {
                unsafe { get_real_array::<M>(c, RealArray::Derivatives, x, n) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetEventIndicators(
                c: fmi2Component,
                z: *mut fmi2Real,
                n: usize,
            ) -> fmi2Status {
                unsafe { get_event_indicators::<M>(c, z, n) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetContinuousStates(
                c: fmi2Component,
                x: *mut fmi2Real,
                n: usize,
            ) -> fmi2Status {
                unsafe { get_real_array::<M>(c, RealArray::ContinuousStates, x, n) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetNominalsOfContinuousStates(
                c: fmi2Component,
                x: *mut fmi2Real,
                n: usize,
            ) -> fmi2Status {
                unsafe { get_real_array::<M>(c, RealArray::Nominals, x, n) }
            }
        }
    };
}
