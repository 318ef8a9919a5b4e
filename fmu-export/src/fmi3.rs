//! The FMI 3.0 front end: every `fmi3*` function, generic over the model type, over the same
//! [`Instance`] as FMI 2.0. `export_fmi3!` wraps these in `#[no_mangle] extern "C"` functions
//! with the standard's names, each checked at compile time against the standard's own
//! function types (`fmi3DoStepTYPE`, ...) from `fmi-sys`.
//!
//! What this FMU layer offers in FMI 3.0: Co-Simulation (without event mode) and Model
//! Exchange, scalar Float64/Int32/Boolean variables (the same value references as FMI 2.0;
//! `time`, the independent variable, follows them), FMU state get/set/serialize. Everything
//! else (other types, arrays, clocks, configuration mode, directional derivatives, scheduled
//! execution) is refused with a logged message and `fmi3Error`.

use crate::ffi::{self, cstr, fmu_state, slice, slice_mut};
use crate::instance::{Fail, Instance, Outcome};
use crate::log::{Callback, Logger};
use crate::state_machine::{Call, Interface};
use crate::{FmuModel, InstantiateContext};
use model_description::FmiVersion;
use model_description::{BaseType, Value};
use std::ffi::{c_char, CStr};
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::PathBuf;

pub use fmi_sys::fmi3 as sys;
pub use sys::{
    fmi3Binary, fmi3Boolean, fmi3Byte, fmi3Clock, fmi3DependencyKind, fmi3FMUState, fmi3Float32,
    fmi3Float64, fmi3Instance, fmi3InstanceEnvironment, fmi3Int16, fmi3Int32, fmi3Int64, fmi3Int8,
    fmi3IntermediateUpdateCallback, fmi3IntervalQualifier, fmi3LogMessageCallback, fmi3Status,
    fmi3String, fmi3UInt16, fmi3UInt32, fmi3UInt64, fmi3UInt8, fmi3ValueReference,
};

/// Runs `f` on the live FMI 3.0 instance `c` (see [`ffi::with`]).
///
/// # Safety
/// `c` must be NULL or a pointer returned by one of the instantiate functions here.
unsafe fn with<M: FmuModel>(
    c: fmi3Instance,
    func: &str,
    f: impl FnOnce(&mut Instance<M>) -> Outcome,
) -> fmi3Status {
    // SAFETY: the contract of this function.
    unsafe { ffi::with::<M>(c, FmiVersion::Fmi3, func, f) }.fmi3()
}

/// Writes `value` through `p` when the importer gave a place for it.
///
/// # Safety
/// `p` must be NULL or writable.
unsafe fn put<T>(p: *mut T, value: T) {
    if !p.is_null() {
        // SAFETY: checked for NULL; the importer promises a writable place.
        unsafe { *p = value };
    }
}

pub fn get_version() -> *const c_char {
    sys::fmi3Version.as_ptr().cast()
}

/// What both instantiate functions share once the interface is known.
///
/// # Safety
/// The C strings must be NULL or NUL-terminated.
#[allow(clippy::too_many_arguments)]
unsafe fn instantiate<M: FmuModel>(
    func: &str,
    interface: Interface,
    instance_name: fmi3String,
    token: fmi3String,
    resource_path: fmi3String,
    logging_on: bool,
    environment: fmi3InstanceEnvironment,
    log_message: fmi3LogMessageCallback,
    refuse: Option<String>,
) -> fmi3Instance {
    let result = catch_unwind(AssertUnwindSafe(|| {
        // SAFETY: C strings from the importer.
        let name = unsafe { cstr(instance_name) };
        let logger_name = name
            .map(CStr::to_owned)
            .unwrap_or_else(|| c"<NULL instance name>".to_owned());
        let logger = Logger::new(
            Callback::Fmi3(log_message, environment),
            logger_name,
            logging_on,
        );
        let fail = |logger: Logger, msg: String| {
            logger.error(&format!("{func}: {msg}"));
            std::ptr::null_mut()
        };
        if let Some(why) = refuse {
            return fail(logger, why);
        }
        let name = match name.map(|n| n.to_string_lossy().into_owned()) {
            Some(n) if !n.trim().is_empty() => n,
            _ => return fail(logger, "instanceName is NULL or empty".into()),
        };
        // SAFETY: C string from the importer.
        let token = match unsafe { cstr(token) } {
            Some(g) => g.to_string_lossy().into_owned(),
            None => return fail(logger, "instantiationToken is NULL".into()),
        };
        // FMI 3.0 passes a file system path (not a URI), with a trailing separator.
        // SAFETY: C string from the importer.
        let resource_dir = unsafe { cstr(resource_path) }
            .map(|p| PathBuf::from(p.to_string_lossy().into_owned()))
            .filter(|p| !p.as_os_str().is_empty());
        let ctx = InstantiateContext {
            instance_name: name,
            guid: token,
            resource_dir,
        };
        match Instance::<M>::new(ctx, interface, FmiVersion::Fmi3, logger) {
            Ok(inst) => ffi::register(inst),
            Err((logger, msg)) => fail(logger, msg),
        }
    }));
    result.unwrap_or(std::ptr::null_mut())
}

/// # Safety
/// C caller contract of `fmi3InstantiateModelExchange`.
pub unsafe fn instantiate_model_exchange<M: FmuModel>(
    instance_name: fmi3String,
    token: fmi3String,
    resource_path: fmi3String,
    _visible: fmi3Boolean,
    logging_on: fmi3Boolean,
    environment: fmi3InstanceEnvironment,
    log_message: fmi3LogMessageCallback,
) -> fmi3Instance {
    // SAFETY: the contract of this function.
    unsafe {
        instantiate::<M>(
            "fmi3InstantiateModelExchange",
            Interface::ModelExchange,
            instance_name,
            token,
            resource_path,
            logging_on,
            environment,
            log_message,
            None,
        )
    }
}

/// # Safety
/// C caller contract of `fmi3InstantiateCoSimulation`.
#[allow(clippy::too_many_arguments)]
pub unsafe fn instantiate_co_simulation<M: FmuModel>(
    instance_name: fmi3String,
    token: fmi3String,
    resource_path: fmi3String,
    _visible: fmi3Boolean,
    logging_on: fmi3Boolean,
    event_mode_used: fmi3Boolean,
    _early_return_allowed: fmi3Boolean,
    _required: *const fmi3ValueReference,
    n_required: usize,
    environment: fmi3InstanceEnvironment,
    log_message: fmi3LogMessageCallback,
    _intermediate_update: fmi3IntermediateUpdateCallback,
) -> fmi3Instance {
    // This FMU never returns early, so earlyReturnAllowed changes nothing.
    let refuse = if event_mode_used {
        Some(
            "eventModeUsed is true, but this FMU has no event mode (hasEventMode=\"false\")".into(),
        )
    } else if n_required > 0 {
        Some(format!(
            "{n_required} required intermediate variables asked for; this FMU provides no \
             intermediate update (providesIntermediateUpdate=\"false\")"
        ))
    } else {
        None
    };
    // SAFETY: the contract of this function.
    unsafe {
        instantiate::<M>(
            "fmi3InstantiateCoSimulation",
            Interface::CoSimulation,
            instance_name,
            token,
            resource_path,
            logging_on,
            environment,
            log_message,
            refuse,
        )
    }
}

/// # Safety
/// C caller contract of `fmi3InstantiateScheduledExecution`.
pub unsafe fn instantiate_scheduled_execution<M: FmuModel>(
    instance_name: fmi3String,
    token: fmi3String,
    resource_path: fmi3String,
    logging_on: fmi3Boolean,
    environment: fmi3InstanceEnvironment,
    log_message: fmi3LogMessageCallback,
) -> fmi3Instance {
    // SAFETY: the contract of this function.
    unsafe {
        instantiate::<M>(
            "fmi3InstantiateScheduledExecution",
            Interface::CoSimulation,
            instance_name,
            token,
            resource_path,
            logging_on,
            environment,
            log_message,
            Some(
                "this FMU implements Co-Simulation and Model Exchange, not Scheduled Execution"
                    .into(),
            ),
        )
    }
}

/// # Safety
/// C caller contract of `fmi3FreeInstance`.
pub unsafe fn free_instance<M: FmuModel>(c: fmi3Instance) {
    // SAFETY: the contract of this function.
    unsafe { ffi::free::<M>(c, FmiVersion::Fmi3) }
}

/// # Safety
/// C caller contract of `fmi3SetDebugLogging`.
pub unsafe fn set_debug_logging<M: FmuModel>(
    c: fmi3Instance,
    logging_on: fmi3Boolean,
    n: usize,
    categories: *const fmi3String,
) -> fmi3Status {
    // SAFETY: the contract of this function.
    unsafe {
        with::<M>(c, "fmi3SetDebugLogging", |inst| {
            let ptrs = slice(categories, n, "categories[]")?;
            let mut names = Vec::with_capacity(n);
            for p in ptrs {
                names.push(cstr(*p).ok_or_else(|| Fail::error("a category name is NULL"))?);
            }
            inst.set_debug_logging(logging_on, &names)
        })
    }
}

/// # Safety
/// C caller contract of `fmi3EnterInitializationMode`.
pub unsafe fn enter_initialization_mode<M: FmuModel>(
    c: fmi3Instance,
    _tolerance_defined: fmi3Boolean,
    _tolerance: fmi3Float64,
    start_time: fmi3Float64,
    stop_time_defined: fmi3Boolean,
    stop_time: fmi3Float64,
) -> fmi3Status {
    let stop = stop_time_defined.then_some(stop_time);
    // SAFETY: the contract of this function.
    unsafe {
        with::<M>(c, "fmi3EnterInitializationMode", |i| {
            i.enter_initialization_mode_at(start_time, stop)
        })
    }
}

macro_rules! simple {
    ($name:ident, $cname:literal, $method:ident) => {
        /// # Safety
        /// C caller contract of the FMI function of the same name.
        pub unsafe fn $name<M: FmuModel>(c: fmi3Instance) -> fmi3Status {
            // SAFETY: the contract of this function.
            unsafe { with::<M>(c, $cname, |i| i.$method()) }
        }
    };
}

simple!(
    exit_initialization_mode,
    "fmi3ExitInitializationMode",
    exit_initialization_mode
);
simple!(enter_event_mode, "fmi3EnterEventMode", enter_event_mode);
simple!(terminate, "fmi3Terminate", terminate);
simple!(reset, "fmi3Reset", reset);
simple!(
    enter_continuous_time_mode,
    "fmi3EnterContinuousTimeMode",
    enter_continuous_time_mode
);

/// A function this FMU does not provide: logged, `fmi3Error`.
///
/// # Safety
/// `c` must be NULL or a pointer returned by one of the instantiate functions here.
pub unsafe fn unsupported<M: FmuModel>(c: fmi3Instance, func: &str, why: &str) -> fmi3Status {
    // SAFETY: the contract of this function.
    unsafe { with::<M>(c, func, |_| Err(Fail::error(why.to_string()))) }
}

/// In FMI 3.0 every scalar variable has one value: `nValues` must equal the number of
/// references.
fn check_scalars(n_vr: usize, n_values: usize) -> Outcome {
    if n_values == n_vr {
        Ok(())
    } else {
        Err(Fail::error(format!(
            "nValues = {n_values} but {n_vr} value references: this FMU has scalar variables \
             only (no arrays), one value each"
        )))
    }
}

/// `fmi3Get{Float32, Int8, ...}` of a type this FMU has no variable of: every reference is
/// checked (and refused, naming its real type) in a state where a get is allowed.
fn get_absent<M: FmuModel>(i: &mut Instance<M>, vrs: &[u32], type_name: &str) -> Outcome {
    i.require(Call::Get)?;
    match vrs.first() {
        None => Ok(()),
        Some(vr) => Err(refuse_type(i, *vr, type_name)),
    }
}

fn refuse_type<M: FmuModel>(i: &Instance<M>, vr: u32, type_name: &str) -> Fail {
    let md = i.description();
    match md.variable(vr) {
        Some(v) => Fail::error(format!(
            "value reference {vr} ('{}') is {}, not {type_name}",
            v.name,
            fmi3_type(v.base_type)
        )),
        None if vr == md.independent_reference() => Fail::error(format!(
            "value reference {vr} is the independent variable 'time', Float64, not {type_name}"
        )),
        None => Fail::error(format!(
            "unknown value reference {vr} (this FMU has 0..{})",
            md.independent_reference()
        )),
    }
}

fn fmi3_type(t: BaseType) -> &'static str {
    match t {
        BaseType::Real => "Float64",
        BaseType::Integer => "Int32",
        BaseType::Boolean => "Boolean",
        BaseType::String => "String",
    }
}

/// # Safety
/// C caller contract of `fmi3GetFloat64`.
pub unsafe fn get_float64<M: FmuModel>(
    c: fmi3Instance,
    vr: *const fmi3ValueReference,
    n: usize,
    out: *mut fmi3Float64,
    n_values: usize,
) -> fmi3Status {
    // SAFETY: the contract of this function.
    unsafe {
        with::<M>(c, "fmi3GetFloat64", |i| {
            check_scalars(n, n_values)?;
            let (vrs, out) = (
                slice(vr, n, "valueReferences[]")?,
                slice_mut(out, n, "values[]")?,
            );
            let time_vr = i.description().independent_reference();
            if vrs.contains(&time_vr) {
                // The independent variable: the instance's time (a rare request, so the
                // other references are collected here).
                let others: Vec<u32> = vrs.iter().copied().filter(|v| *v != time_vr).collect();
                let time = i.time();
                let values = i.get(&others, BaseType::Real)?;
                for (o, vr) in out.iter_mut().zip(vrs) {
                    *o = match values.slot(*vr) {
                        Some(Value::Real(x)) => *x,
                        _ => time,
                    };
                }
                return Ok(());
            }
            i.get_reals(vrs, out)
        })
    }
}

/// # Safety
/// C caller contract of `fmi3GetInt32`.
pub unsafe fn get_int32<M: FmuModel>(
    c: fmi3Instance,
    vr: *const fmi3ValueReference,
    n: usize,
    out: *mut fmi3Int32,
    n_values: usize,
) -> fmi3Status {
    // SAFETY: the contract of this function.
    unsafe {
        with::<M>(c, "fmi3GetInt32", |i| {
            check_scalars(n, n_values)?;
            let (vrs, out) = (
                slice(vr, n, "valueReferences[]")?,
                slice_mut(out, n, "values[]")?,
            );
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
/// C caller contract of `fmi3GetBoolean`.
pub unsafe fn get_boolean<M: FmuModel>(
    c: fmi3Instance,
    vr: *const fmi3ValueReference,
    n: usize,
    out: *mut fmi3Boolean,
    n_values: usize,
) -> fmi3Status {
    // SAFETY: the contract of this function.
    unsafe {
        with::<M>(c, "fmi3GetBoolean", |i| {
            check_scalars(n, n_values)?;
            let (vrs, out) = (
                slice(vr, n, "valueReferences[]")?,
                slice_mut(out, n, "values[]")?,
            );
            let values = i.get(vrs, BaseType::Boolean)?;
            for (o, vr) in out.iter_mut().zip(vrs) {
                if let Some(Value::Boolean(x)) = values.slot(*vr) {
                    *o = *x;
                }
            }
            Ok(())
        })
    }
}

/// `fmi3Get*` of the types this FMU has no variables of (Float32, the other integers,
/// String, Binary): the references are checked and refused.
///
/// # Safety
/// C caller contract of the `fmi3Get*` function `func`.
pub unsafe fn get_other<M: FmuModel>(
    c: fmi3Instance,
    func: &str,
    type_name: &str,
    vr: *const fmi3ValueReference,
    n: usize,
    n_values: usize,
) -> fmi3Status {
    // SAFETY: the contract of this function.
    unsafe {
        with::<M>(c, func, |i| {
            check_scalars(n, n_values)?;
            let vrs = slice(vr, n, "valueReferences[]")?;
            get_absent(i, vrs, type_name)
        })
    }
}

/// A set must not target the independent variable.
fn check_not_time<M: FmuModel>(i: &Instance<M>, vrs: &[u32]) -> Outcome {
    if vrs.contains(&i.description().independent_reference()) {
        return Err(Fail::error(
            "'time' is the independent variable: it is set by fmi3SetTime (Model Exchange) or \
             advanced by fmi3DoStep (Co-Simulation), never by a set",
        ));
    }
    Ok(())
}

/// # Safety
/// C caller contract of `fmi3SetFloat64`.
pub unsafe fn set_float64<M: FmuModel>(
    c: fmi3Instance,
    vr: *const fmi3ValueReference,
    n: usize,
    value: *const fmi3Float64,
    n_values: usize,
) -> fmi3Status {
    // SAFETY: the contract of this function.
    unsafe {
        with::<M>(c, "fmi3SetFloat64", |i| {
            check_scalars(n, n_values)?;
            let (vrs, vals) = (
                slice(vr, n, "valueReferences[]")?,
                slice(value, n, "values[]")?,
            );
            check_not_time(i, vrs)?;
            i.set_reals(vrs, vals)
        })
    }
}

/// # Safety
/// C caller contract of `fmi3SetInt32`.
pub unsafe fn set_int32<M: FmuModel>(
    c: fmi3Instance,
    vr: *const fmi3ValueReference,
    n: usize,
    value: *const fmi3Int32,
    n_values: usize,
) -> fmi3Status {
    // SAFETY: the contract of this function.
    unsafe {
        with::<M>(c, "fmi3SetInt32", |i| {
            check_scalars(n, n_values)?;
            let (vrs, vals) = (
                slice(vr, n, "valueReferences[]")?,
                slice(value, n, "values[]")?,
            );
            check_not_time(i, vrs)?;
            i.set(vrs, |k| Value::Integer(vals[k]))
        })
    }
}

/// # Safety
/// C caller contract of `fmi3SetBoolean`.
pub unsafe fn set_boolean<M: FmuModel>(
    c: fmi3Instance,
    vr: *const fmi3ValueReference,
    n: usize,
    value: *const fmi3Boolean,
    n_values: usize,
) -> fmi3Status {
    // SAFETY: the contract of this function.
    unsafe {
        with::<M>(c, "fmi3SetBoolean", |i| {
            check_scalars(n, n_values)?;
            let vrs = slice(vr, n, "valueReferences[]")?;
            // Read as bytes: a C importer may pass any nonzero byte for true, which is not a
            // valid Rust bool.
            let vals = slice(value.cast::<u8>(), n, "values[]")?;
            check_not_time(i, vrs)?;
            i.set(vrs, |k| Value::Boolean(vals[k] != 0))
        })
    }
}

/// `fmi3Set*` of the types this FMU has no variables of: checked and refused.
///
/// # Safety
/// C caller contract of the `fmi3Set*` function `func`.
pub unsafe fn set_other<M: FmuModel>(
    c: fmi3Instance,
    func: &str,
    type_name: &str,
    vr: *const fmi3ValueReference,
    n: usize,
    n_values: usize,
) -> fmi3Status {
    // SAFETY: the contract of this function.
    unsafe {
        with::<M>(c, func, |i| {
            check_scalars(n, n_values)?;
            let vrs = slice(vr, n, "valueReferences[]")?;
            i.require(Call::Set)?;
            match vrs.first() {
                None => Ok(()),
                Some(vr) => Err(refuse_type(i, *vr, type_name)),
            }
        })
    }
}

/// # Safety
/// C caller contract of `fmi3DoStep`.
#[allow(clippy::too_many_arguments)]
pub unsafe fn do_step<M: FmuModel>(
    c: fmi3Instance,
    t: fmi3Float64,
    h: fmi3Float64,
    _no_set_prior: fmi3Boolean,
    event_handling_needed: *mut fmi3Boolean,
    terminate_simulation: *mut fmi3Boolean,
    early_return: *mut fmi3Boolean,
    last_successful_time: *mut fmi3Float64,
) -> fmi3Status {
    // SAFETY: the contract of this function.
    unsafe {
        with::<M>(c, "fmi3DoStep", |i| {
            // No events, never early, never asks to terminate: the flags are false whatever
            // happens, and the time is where the FMU stands after the call.
            put(event_handling_needed, false);
            put(terminate_simulation, false);
            put(early_return, false);
            let result = i.do_step(t, h);
            put(last_successful_time, i.time());
            result
        })
    }
}

/// # Safety
/// C caller contract of `fmi3SetTime`.
pub unsafe fn set_time<M: FmuModel>(c: fmi3Instance, t: fmi3Float64) -> fmi3Status {
    // SAFETY: the contract of this function.
    unsafe { with::<M>(c, "fmi3SetTime", |i| i.set_time(t)) }
}

/// # Safety
/// C caller contract of `fmi3SetContinuousStates`.
pub unsafe fn set_continuous_states<M: FmuModel>(
    c: fmi3Instance,
    x: *const fmi3Float64,
    n: usize,
) -> fmi3Status {
    // SAFETY: the contract of this function.
    unsafe {
        with::<M>(c, "fmi3SetContinuousStates", |i| {
            i.set_continuous_states(slice(x, n, "continuousStates[]")?)
        })
    }
}

/// Which array a `fmi3Get...` of the continuous states asks for.
pub enum Float64Array {
    ContinuousStates,
    Derivatives,
    Nominals,
}

/// # Safety
/// C caller contract of `fmi3GetContinuousStates`, `fmi3GetContinuousStateDerivatives` and
/// `fmi3GetNominalsOfContinuousStates`.
pub unsafe fn get_float64_array<M: FmuModel>(
    c: fmi3Instance,
    what: Float64Array,
    x: *mut fmi3Float64,
    n: usize,
) -> fmi3Status {
    let name = match what {
        Float64Array::ContinuousStates => "fmi3GetContinuousStates",
        Float64Array::Derivatives => "fmi3GetContinuousStateDerivatives",
        Float64Array::Nominals => "fmi3GetNominalsOfContinuousStates",
    };
    // SAFETY: the contract of this function.
    unsafe {
        with::<M>(c, name, |i| {
            let out = slice_mut(x, n, "values[]")?;
            match what {
                Float64Array::ContinuousStates => i.get_continuous_states(out),
                Float64Array::Derivatives => i.get_derivatives(out),
                Float64Array::Nominals => i.get_nominals(out),
            }
        })
    }
}

/// # Safety
/// C caller contract of `fmi3GetEventIndicators`.
pub unsafe fn get_event_indicators<M: FmuModel>(
    c: fmi3Instance,
    _z: *mut fmi3Float64,
    n: usize,
) -> fmi3Status {
    // SAFETY: the contract of this function.
    unsafe { with::<M>(c, "fmi3GetEventIndicators", |i| i.get_event_indicators(n)) }
}

/// # Safety
/// C caller contract of `fmi3GetNumberOfContinuousStates` / `...EventIndicators`.
pub unsafe fn get_number<M: FmuModel>(
    c: fmi3Instance,
    func: &str,
    states: bool,
    out: *mut usize,
) -> fmi3Status {
    // SAFETY: the contract of this function.
    unsafe {
        with::<M>(c, func, |i| {
            i.require(Call::Any)?;
            if out.is_null() {
                return Err(Fail::error("the output pointer is NULL"));
            }
            *out = if states { i.state_count() } else { 0 };
            Ok(())
        })
    }
}

/// # Safety
/// C caller contract of `fmi3UpdateDiscreteStates`.
pub unsafe fn update_discrete_states<M: FmuModel>(
    c: fmi3Instance,
    need_update: *mut fmi3Boolean,
    terminate: *mut fmi3Boolean,
    nominals_changed: *mut fmi3Boolean,
    values_changed: *mut fmi3Boolean,
    next_time_defined: *mut fmi3Boolean,
    next_time: *mut fmi3Float64,
) -> fmi3Status {
    // SAFETY: the contract of this function.
    unsafe {
        with::<M>(c, "fmi3UpdateDiscreteStates", |i| {
            i.new_discrete_states()?;
            // No discrete states and no events: every flag false (FMPy loops until they are).
            for p in [
                need_update,
                terminate,
                nominals_changed,
                values_changed,
                next_time_defined,
            ] {
                put(p, false);
            }
            put(next_time, 0.0);
            Ok(())
        })
    }
}

/// # Safety
/// C caller contract of `fmi3CompletedIntegratorStep`.
pub unsafe fn completed_integrator_step<M: FmuModel>(
    c: fmi3Instance,
    _no_set_prior: fmi3Boolean,
    enter_event_mode: *mut fmi3Boolean,
    terminate: *mut fmi3Boolean,
) -> fmi3Status {
    // SAFETY: the contract of this function.
    unsafe {
        with::<M>(c, "fmi3CompletedIntegratorStep", |i| {
            i.completed_integrator_step()?;
            put(enter_event_mode, false);
            put(terminate, false);
            Ok(())
        })
    }
}

/// # Safety
/// C caller contract of `fmi3GetFMUState`.
pub unsafe fn get_fmu_state<M: FmuModel>(c: fmi3Instance, state: *mut fmi3FMUState) -> fmi3Status {
    // SAFETY: the contract of this function.
    unsafe { with::<M>(c, "fmi3GetFMUState", |i| fmu_state::get(i, state)) }
}

/// # Safety
/// C caller contract of `fmi3SetFMUState`.
pub unsafe fn set_fmu_state<M: FmuModel>(c: fmi3Instance, state: fmi3FMUState) -> fmi3Status {
    // SAFETY: the contract of this function.
    unsafe { with::<M>(c, "fmi3SetFMUState", |i| fmu_state::set(i, state)) }
}

/// # Safety
/// C caller contract of `fmi3FreeFMUState`.
pub unsafe fn free_fmu_state<M: FmuModel>(c: fmi3Instance, state: *mut fmi3FMUState) -> fmi3Status {
    // SAFETY: the contract of this function.
    unsafe { with::<M>(c, "fmi3FreeFMUState", |i| fmu_state::free(i, state)) }
}

/// # Safety
/// C caller contract of `fmi3SerializedFMUStateSize`.
pub unsafe fn serialized_fmu_state_size<M: FmuModel>(
    c: fmi3Instance,
    state: fmi3FMUState,
    size: *mut usize,
) -> fmi3Status {
    // SAFETY: the contract of this function.
    unsafe {
        with::<M>(c, "fmi3SerializedFMUStateSize", |i| {
            fmu_state::size(i, state, size)
        })
    }
}

/// # Safety
/// C caller contract of `fmi3SerializeFMUState`.
pub unsafe fn serialize_fmu_state<M: FmuModel>(
    c: fmi3Instance,
    state: fmi3FMUState,
    out: *mut fmi3Byte,
    size: usize,
) -> fmi3Status {
    // SAFETY: the contract of this function.
    unsafe {
        with::<M>(c, "fmi3SerializeFMUState", |i| {
            fmu_state::serialize(i, state, out, size)
        })
    }
}

/// # Safety
/// C caller contract of `fmi3DeserializeFMUState`.
pub unsafe fn deserialize_fmu_state<M: FmuModel>(
    c: fmi3Instance,
    bytes: *const fmi3Byte,
    size: usize,
    state: *mut fmi3FMUState,
) -> fmi3Status {
    // SAFETY: the contract of this function.
    unsafe {
        with::<M>(c, "fmi3DeserializeFMUState", |i| {
            fmu_state::deserialize(i, bytes, size, state)
        })
    }
}

/// Defines `fmi3$name` and checks its signature against the standard's `fmi3$nameTYPE`.
#[doc(hidden)]
#[macro_export]
macro_rules! __fmi3_fn {
    ($name:ident, $ty:ident, ($($arg:ident: $t:ty),*) -> $ret:ty $body:block) => {
        #[no_mangle]
        pub unsafe extern "C" fn $name($($arg: $t),*) -> $ret $body
        const _: $crate::fmi3::sys::$ty = Some($name);
    };
}

/// A function this FMU does not provide: logged, `fmi3Error`.
#[doc(hidden)]
#[macro_export]
macro_rules! __fmi3_refused {
    ($name:ident, $ty:ident, ($($arg:ident: $t:ty),*), $why:literal) => {
        $crate::__fmi3_fn!($name, $ty, (instance: fmi3Instance $(, $arg: $t)*) -> fmi3Status {
            $(let _ = $arg;)*
            unsafe { unsupported::<M>(instance, stringify!($name), $why) }
        });
    };
}

/// Get and set of a type this FMU has no variables of.
#[doc(hidden)]
#[macro_export]
macro_rules! __fmi3_other_type {
    ($get:ident, $gty:ident, $set:ident, $sty:ident, $t:ty, $tn:literal) => {
        $crate::__fmi3_fn!($get, $gty, (c: fmi3Instance, vr: *const fmi3ValueReference, n: usize, v: *mut $t, nv: usize) -> fmi3Status {
            let _ = v;
            unsafe { get_other::<M>(c, stringify!($get), $tn, vr, n, nv) }
        });
        $crate::__fmi3_fn!($set, $sty, (c: fmi3Instance, vr: *const fmi3ValueReference, n: usize, v: *const $t, nv: usize) -> fmi3Status {
            let _ = v;
            unsafe { set_other::<M>(c, stringify!($set), $tn, vr, n, nv) }
        });
    };
}

/// The `fmi3*` symbols; each is checked against the standard's function type.
#[doc(hidden)]
#[macro_export]
macro_rules! __export_fmi3_functions {
    ($m:ty) => {
        mod __fmi3_exports {
            #![allow(non_snake_case, clippy::missing_safety_doc, clippy::too_many_arguments)]
            use super::*;
            use std::ffi::c_char;
            use $crate::fmi3::sys;
            use $crate::fmi3::*;
            type M = $m;

            #[no_mangle]
            pub extern "C" fn fmi3GetVersion() -> *const c_char {
                get_version()
            }
            const _: sys::fmi3GetVersionTYPE = Some(fmi3GetVersion);
            $crate::__fmi3_fn!(fmi3SetDebugLogging, fmi3SetDebugLoggingTYPE, (c: fmi3Instance, on: fmi3Boolean, n: usize, cats: *const fmi3String) -> fmi3Status {
                unsafe { set_debug_logging::<M>(c, on, n, cats) }
            });
            $crate::__fmi3_fn!(fmi3InstantiateModelExchange, fmi3InstantiateModelExchangeTYPE, (name: fmi3String, token: fmi3String, res: fmi3String, visible: fmi3Boolean, logging: fmi3Boolean, env: fmi3InstanceEnvironment, log: fmi3LogMessageCallback) -> fmi3Instance {
                unsafe { instantiate_model_exchange::<M>(name, token, res, visible, logging, env, log) }
            });
            $crate::__fmi3_fn!(fmi3InstantiateCoSimulation, fmi3InstantiateCoSimulationTYPE, (name: fmi3String, token: fmi3String, res: fmi3String, visible: fmi3Boolean, logging: fmi3Boolean, event_mode: fmi3Boolean, early: fmi3Boolean, req: *const fmi3ValueReference, n_req: usize, env: fmi3InstanceEnvironment, log: fmi3LogMessageCallback, update: fmi3IntermediateUpdateCallback) -> fmi3Instance {
                unsafe { instantiate_co_simulation::<M>(name, token, res, visible, logging, event_mode, early, req, n_req, env, log, update) }
            });
            $crate::__fmi3_fn!(fmi3InstantiateScheduledExecution, fmi3InstantiateScheduledExecutionTYPE, (name: fmi3String, token: fmi3String, res: fmi3String, visible: fmi3Boolean, logging: fmi3Boolean, env: fmi3InstanceEnvironment, log: fmi3LogMessageCallback, clock: sys::fmi3ClockUpdateCallback, lock: sys::fmi3LockPreemptionCallback, unlock: sys::fmi3UnlockPreemptionCallback) -> fmi3Instance {
                let _ = (visible, clock, lock, unlock);
                unsafe { instantiate_scheduled_execution::<M>(name, token, res, logging, env, log) }
            });
            $crate::__fmi3_fn!(fmi3FreeInstance, fmi3FreeInstanceTYPE, (c: fmi3Instance) -> () {
                unsafe { free_instance::<M>(c) }
            });
            $crate::__fmi3_fn!(fmi3EnterInitializationMode, fmi3EnterInitializationModeTYPE, (c: fmi3Instance, tol_def: fmi3Boolean, tol: fmi3Float64, start: fmi3Float64, stop_def: fmi3Boolean, stop: fmi3Float64) -> fmi3Status {
                unsafe { enter_initialization_mode::<M>(c, tol_def, tol, start, stop_def, stop) }
            });
            $crate::__fmi3_fn!(fmi3ExitInitializationMode, fmi3ExitInitializationModeTYPE, (c: fmi3Instance) -> fmi3Status {
                unsafe { exit_initialization_mode::<M>(c) }
            });
            $crate::__fmi3_fn!(fmi3EnterEventMode, fmi3EnterEventModeTYPE, (c: fmi3Instance) -> fmi3Status {
                unsafe { enter_event_mode::<M>(c) }
            });
            $crate::__fmi3_fn!(fmi3Terminate, fmi3TerminateTYPE, (c: fmi3Instance) -> fmi3Status {
                unsafe { terminate::<M>(c) }
            });
            $crate::__fmi3_fn!(fmi3Reset, fmi3ResetTYPE, (c: fmi3Instance) -> fmi3Status {
                unsafe { reset::<M>(c) }
            });

            $crate::__fmi3_fn!(fmi3GetFloat64, fmi3GetFloat64TYPE, (c: fmi3Instance, vr: *const fmi3ValueReference, n: usize, v: *mut fmi3Float64, nv: usize) -> fmi3Status {
                unsafe { get_float64::<M>(c, vr, n, v, nv) }
            });
            $crate::__fmi3_fn!(fmi3SetFloat64, fmi3SetFloat64TYPE, (c: fmi3Instance, vr: *const fmi3ValueReference, n: usize, v: *const fmi3Float64, nv: usize) -> fmi3Status {
                unsafe { set_float64::<M>(c, vr, n, v, nv) }
            });
            $crate::__fmi3_fn!(fmi3GetInt32, fmi3GetInt32TYPE, (c: fmi3Instance, vr: *const fmi3ValueReference, n: usize, v: *mut fmi3Int32, nv: usize) -> fmi3Status {
                unsafe { get_int32::<M>(c, vr, n, v, nv) }
            });
            $crate::__fmi3_fn!(fmi3SetInt32, fmi3SetInt32TYPE, (c: fmi3Instance, vr: *const fmi3ValueReference, n: usize, v: *const fmi3Int32, nv: usize) -> fmi3Status {
                unsafe { set_int32::<M>(c, vr, n, v, nv) }
            });
            $crate::__fmi3_fn!(fmi3GetBoolean, fmi3GetBooleanTYPE, (c: fmi3Instance, vr: *const fmi3ValueReference, n: usize, v: *mut fmi3Boolean, nv: usize) -> fmi3Status {
                unsafe { get_boolean::<M>(c, vr, n, v, nv) }
            });
            $crate::__fmi3_fn!(fmi3SetBoolean, fmi3SetBooleanTYPE, (c: fmi3Instance, vr: *const fmi3ValueReference, n: usize, v: *const fmi3Boolean, nv: usize) -> fmi3Status {
                unsafe { set_boolean::<M>(c, vr, n, v, nv) }
            });
            $crate::__fmi3_other_type!(fmi3GetFloat32, fmi3GetFloat32TYPE, fmi3SetFloat32, fmi3SetFloat32TYPE, fmi3Float32, "Float32");
            $crate::__fmi3_other_type!(fmi3GetInt8, fmi3GetInt8TYPE, fmi3SetInt8, fmi3SetInt8TYPE, fmi3Int8, "Int8");
            $crate::__fmi3_other_type!(fmi3GetUInt8, fmi3GetUInt8TYPE, fmi3SetUInt8, fmi3SetUInt8TYPE, fmi3UInt8, "UInt8");
            $crate::__fmi3_other_type!(fmi3GetInt16, fmi3GetInt16TYPE, fmi3SetInt16, fmi3SetInt16TYPE, fmi3Int16, "Int16");
            $crate::__fmi3_other_type!(fmi3GetUInt16, fmi3GetUInt16TYPE, fmi3SetUInt16, fmi3SetUInt16TYPE, fmi3UInt16, "UInt16");
            $crate::__fmi3_other_type!(fmi3GetUInt32, fmi3GetUInt32TYPE, fmi3SetUInt32, fmi3SetUInt32TYPE, fmi3UInt32, "UInt32");
            $crate::__fmi3_other_type!(fmi3GetInt64, fmi3GetInt64TYPE, fmi3SetInt64, fmi3SetInt64TYPE, fmi3Int64, "Int64");
            $crate::__fmi3_other_type!(fmi3GetUInt64, fmi3GetUInt64TYPE, fmi3SetUInt64, fmi3SetUInt64TYPE, fmi3UInt64, "UInt64");
            $crate::__fmi3_other_type!(fmi3GetString, fmi3GetStringTYPE, fmi3SetString, fmi3SetStringTYPE, fmi3String, "String");
            $crate::__fmi3_fn!(fmi3GetBinary, fmi3GetBinaryTYPE, (c: fmi3Instance, vr: *const fmi3ValueReference, n: usize, sizes: *mut usize, v: *mut fmi3Binary, nv: usize) -> fmi3Status {
                let _ = (sizes, v);
                unsafe { get_other::<M>(c, "fmi3GetBinary", "Binary", vr, n, nv) }
            });
            $crate::__fmi3_fn!(fmi3SetBinary, fmi3SetBinaryTYPE, (c: fmi3Instance, vr: *const fmi3ValueReference, n: usize, sizes: *const usize, v: *const fmi3Binary, nv: usize) -> fmi3Status {
                let _ = (sizes, v);
                unsafe { set_other::<M>(c, "fmi3SetBinary", "Binary", vr, n, nv) }
            });

            $crate::__fmi3_refused!(fmi3GetClock, fmi3GetClockTYPE, (vr: *const fmi3ValueReference, n: usize, v: *mut fmi3Clock), "this FMU has no clocks");
            $crate::__fmi3_refused!(fmi3SetClock, fmi3SetClockTYPE, (vr: *const fmi3ValueReference, n: usize, v: *const fmi3Clock), "this FMU has no clocks");
            $crate::__fmi3_refused!(fmi3GetIntervalDecimal, fmi3GetIntervalDecimalTYPE, (vr: *const fmi3ValueReference, n: usize, i: *mut fmi3Float64, q: *mut fmi3IntervalQualifier), "this FMU has no clocks");
            $crate::__fmi3_refused!(fmi3GetIntervalFraction, fmi3GetIntervalFractionTYPE, (vr: *const fmi3ValueReference, n: usize, c: *mut fmi3UInt64, r: *mut fmi3UInt64, q: *mut fmi3IntervalQualifier), "this FMU has no clocks");
            $crate::__fmi3_refused!(fmi3GetShiftDecimal, fmi3GetShiftDecimalTYPE, (vr: *const fmi3ValueReference, n: usize, s: *mut fmi3Float64), "this FMU has no clocks");
            $crate::__fmi3_refused!(fmi3GetShiftFraction, fmi3GetShiftFractionTYPE, (vr: *const fmi3ValueReference, n: usize, c: *mut fmi3UInt64, r: *mut fmi3UInt64), "this FMU has no clocks");
            $crate::__fmi3_refused!(fmi3SetIntervalDecimal, fmi3SetIntervalDecimalTYPE, (vr: *const fmi3ValueReference, n: usize, i: *const fmi3Float64), "this FMU has no clocks");
            $crate::__fmi3_refused!(fmi3SetIntervalFraction, fmi3SetIntervalFractionTYPE, (vr: *const fmi3ValueReference, n: usize, c: *const fmi3UInt64, r: *const fmi3UInt64), "this FMU has no clocks");
            $crate::__fmi3_refused!(fmi3SetShiftDecimal, fmi3SetShiftDecimalTYPE, (vr: *const fmi3ValueReference, n: usize, s: *const fmi3Float64), "this FMU has no clocks");
            $crate::__fmi3_refused!(fmi3SetShiftFraction, fmi3SetShiftFractionTYPE, (vr: *const fmi3ValueReference, n: usize, c: *const fmi3UInt64, r: *const fmi3UInt64), "this FMU has no clocks");
            $crate::__fmi3_refused!(fmi3ActivateModelPartition, fmi3ActivateModelPartitionTYPE, (clock: fmi3ValueReference, t: fmi3Float64), "this FMU has no clocks (Scheduled Execution is not provided)");
            $crate::__fmi3_refused!(fmi3GetNumberOfVariableDependencies, fmi3GetNumberOfVariableDependenciesTYPE, (vr: fmi3ValueReference, n: *mut usize), "variable dependencies are not provided at run time: the modelDescription.xml's ModelStructure lists them");
            $crate::__fmi3_refused!(fmi3GetVariableDependencies, fmi3GetVariableDependenciesTYPE, (d: fmi3ValueReference, e: *mut usize, i: *mut fmi3ValueReference, ei: *mut usize, k: *mut fmi3DependencyKind, n: usize), "variable dependencies are not provided at run time: the modelDescription.xml's ModelStructure lists them");
            $crate::__fmi3_refused!(fmi3GetDirectionalDerivative, fmi3GetDirectionalDerivativeTYPE, (u: *const fmi3ValueReference, nu: usize, k: *const fmi3ValueReference, nk: usize, s: *const fmi3Float64, ns: usize, o: *mut fmi3Float64, no: usize), "directional derivatives are not provided (providesDirectionalDerivatives=\"false\")");
            $crate::__fmi3_refused!(fmi3GetAdjointDerivative, fmi3GetAdjointDerivativeTYPE, (u: *const fmi3ValueReference, nu: usize, k: *const fmi3ValueReference, nk: usize, s: *const fmi3Float64, ns: usize, o: *mut fmi3Float64, no: usize), "adjoint derivatives are not provided (providesAdjointDerivatives=\"false\")");
            $crate::__fmi3_refused!(fmi3EnterConfigurationMode, fmi3EnterConfigurationModeTYPE, (), "this FMU has no structural parameters");
            $crate::__fmi3_refused!(fmi3ExitConfigurationMode, fmi3ExitConfigurationModeTYPE, (), "this FMU has no structural parameters");
            $crate::__fmi3_refused!(fmi3EvaluateDiscreteStates, fmi3EvaluateDiscreteStatesTYPE, (), "this FMU has no discrete states (providesEvaluateDiscreteStates=\"false\")");
            $crate::__fmi3_refused!(fmi3EnterStepMode, fmi3EnterStepModeTYPE, (), "Co-Simulation without event mode: the FMU is in Step Mode from fmi3ExitInitializationMode on");
            $crate::__fmi3_refused!(fmi3GetOutputDerivatives, fmi3GetOutputDerivativesTYPE, (vr: *const fmi3ValueReference, n: usize, o: *const fmi3Int32, v: *mut fmi3Float64, nv: usize), "output derivatives are not provided (maxOutputDerivativeOrder=\"0\")");

            $crate::__fmi3_fn!(fmi3GetFMUState, fmi3GetFMUStateTYPE, (c: fmi3Instance, s: *mut fmi3FMUState) -> fmi3Status {
                unsafe { get_fmu_state::<M>(c, s) }
            });
            $crate::__fmi3_fn!(fmi3SetFMUState, fmi3SetFMUStateTYPE, (c: fmi3Instance, s: fmi3FMUState) -> fmi3Status {
                unsafe { set_fmu_state::<M>(c, s) }
            });
            $crate::__fmi3_fn!(fmi3FreeFMUState, fmi3FreeFMUStateTYPE, (c: fmi3Instance, s: *mut fmi3FMUState) -> fmi3Status {
                unsafe { free_fmu_state::<M>(c, s) }
            });
            $crate::__fmi3_fn!(fmi3SerializedFMUStateSize, fmi3SerializedFMUStateSizeTYPE, (c: fmi3Instance, s: fmi3FMUState, size: *mut usize) -> fmi3Status {
                unsafe { serialized_fmu_state_size::<M>(c, s, size) }
            });
            $crate::__fmi3_fn!(fmi3SerializeFMUState, fmi3SerializeFMUStateTYPE, (c: fmi3Instance, s: fmi3FMUState, out: *mut fmi3Byte, size: usize) -> fmi3Status {
                unsafe { serialize_fmu_state::<M>(c, s, out, size) }
            });
            $crate::__fmi3_fn!(fmi3DeserializeFMUState, fmi3DeserializeFMUStateTYPE, (c: fmi3Instance, bytes: *const fmi3Byte, size: usize, s: *mut fmi3FMUState) -> fmi3Status {
                unsafe { deserialize_fmu_state::<M>(c, bytes, size, s) }
            });

            $crate::__fmi3_fn!(fmi3DoStep, fmi3DoStepTYPE, (c: fmi3Instance, t: fmi3Float64, h: fmi3Float64, no_set: fmi3Boolean, event: *mut fmi3Boolean, term: *mut fmi3Boolean, early: *mut fmi3Boolean, last: *mut fmi3Float64) -> fmi3Status {
                unsafe { do_step::<M>(c, t, h, no_set, event, term, early, last) }
            });

            $crate::__fmi3_fn!(fmi3EnterContinuousTimeMode, fmi3EnterContinuousTimeModeTYPE, (c: fmi3Instance) -> fmi3Status {
                unsafe { enter_continuous_time_mode::<M>(c) }
            });
            $crate::__fmi3_fn!(fmi3UpdateDiscreteStates, fmi3UpdateDiscreteStatesTYPE, (c: fmi3Instance, a: *mut fmi3Boolean, b: *mut fmi3Boolean, d: *mut fmi3Boolean, e: *mut fmi3Boolean, f: *mut fmi3Boolean, t: *mut fmi3Float64) -> fmi3Status {
                unsafe { update_discrete_states::<M>(c, a, b, d, e, f, t) }
            });
            $crate::__fmi3_fn!(fmi3CompletedIntegratorStep, fmi3CompletedIntegratorStepTYPE, (c: fmi3Instance, no_set: fmi3Boolean, event: *mut fmi3Boolean, term: *mut fmi3Boolean) -> fmi3Status {
                unsafe { completed_integrator_step::<M>(c, no_set, event, term) }
            });
            $crate::__fmi3_fn!(fmi3SetTime, fmi3SetTimeTYPE, (c: fmi3Instance, t: fmi3Float64) -> fmi3Status {
                unsafe { set_time::<M>(c, t) }
            });
            $crate::__fmi3_fn!(fmi3SetContinuousStates, fmi3SetContinuousStatesTYPE, (c: fmi3Instance, x: *const fmi3Float64, n: usize) -> fmi3Status {
                unsafe { set_continuous_states::<M>(c, x, n) }
            });
            $crate::__fmi3_fn!(fmi3GetContinuousStateDerivatives, fmi3GetContinuousStateDerivativesTYPE, (c: fmi3Instance, x: *mut fmi3Float64, n: usize) -> fmi3Status {
                unsafe { get_float64_array::<M>(c, Float64Array::Derivatives, x, n) }
            });
            $crate::__fmi3_fn!(fmi3GetEventIndicators, fmi3GetEventIndicatorsTYPE, (c: fmi3Instance, z: *mut fmi3Float64, n: usize) -> fmi3Status {
                unsafe { get_event_indicators::<M>(c, z, n) }
            });
            $crate::__fmi3_fn!(fmi3GetContinuousStates, fmi3GetContinuousStatesTYPE, (c: fmi3Instance, x: *mut fmi3Float64, n: usize) -> fmi3Status {
                unsafe { get_float64_array::<M>(c, Float64Array::ContinuousStates, x, n) }
            });
            $crate::__fmi3_fn!(fmi3GetNominalsOfContinuousStates, fmi3GetNominalsOfContinuousStatesTYPE, (c: fmi3Instance, x: *mut fmi3Float64, n: usize) -> fmi3Status {
                unsafe { get_float64_array::<M>(c, Float64Array::Nominals, x, n) }
            });
            $crate::__fmi3_fn!(fmi3GetNumberOfEventIndicators, fmi3GetNumberOfEventIndicatorsTYPE, (c: fmi3Instance, n: *mut usize) -> fmi3Status {
                unsafe { get_number::<M>(c, "fmi3GetNumberOfEventIndicators", false, n) }
            });
            $crate::__fmi3_fn!(fmi3GetNumberOfContinuousStates, fmi3GetNumberOfContinuousStatesTYPE, (c: fmi3Instance, n: *mut usize) -> fmi3Status {
                unsafe { get_number::<M>(c, "fmi3GetNumberOfContinuousStates", true, n) }
            });
        }
    };
}
