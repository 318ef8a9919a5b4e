//! The FMI 3.0 front end: what only FMI 3.0 has (three instantiate functions, the experiment
//! at `fmi3EnterInitializationMode`, `fmi3DoStep`'s and `fmi3UpdateDiscreteStates`' output
//! flags, the types this FMU has no variables of), and `export_fmu!`'s FMI 3.0 half, which
//! defines every `fmi3*` function, each checked at compile time against the standard's function
//! type from `fmi-sys` (`fmi3DoStepTYPE`, ...). What both versions share is in [`crate::abi`].
//!
//! What this FMU layer offers in FMI 3.0: Co-Simulation (without event mode) and Model
//! Exchange, scalar Float64/Int32/Boolean variables (the same value references as FMI 2.0;
//! `time`, the independent variable, follows them), FMU state get/set/serialize. Everything
//! else (other types, arrays, clocks, configuration mode, directional derivatives, scheduled
//! execution) is refused with a logged message and `fmi3Error`.

use crate::abi::{call, Handle};
use crate::ffi::{self, cstr, slice};
use crate::instance::{Error, Instance, Outcome};
use crate::log::Callback;
use crate::state_machine::{Call, Interface};
use crate::FmuModel;
use model_description::FmiVersion;
use std::path::PathBuf;

pub use fmi_sys::fmi3 as sys;
pub use sys::{
    fmi3Binary, fmi3Boolean, fmi3Byte, fmi3Clock, fmi3DependencyKind, fmi3FMUState, fmi3Float32,
    fmi3Float64, fmi3Instance, fmi3InstanceEnvironment, fmi3Int16, fmi3Int32, fmi3Int64, fmi3Int8,
    fmi3IntermediateUpdateCallback, fmi3IntervalQualifier, fmi3LogMessageCallback, fmi3Status,
    fmi3String, fmi3UInt16, fmi3UInt32, fmi3UInt64, fmi3UInt8, fmi3ValueReference,
};

/// This front end's version, for the shared calls.
pub const V: FmiVersion = FmiVersion::Fmi3;

/// Output flags of a call: every one must be writable (NULL is an error, before anything is
/// done).
fn check_outputs(pointers: &[*mut bool]) -> Outcome {
    if pointers.iter().any(|p| p.is_null()) {
        return Err(Error::new("an output argument is NULL"));
    }
    Ok(())
}

/// What the instantiate functions share once the interface is known: the instance's name,
/// token and resource path, and why to refuse (after the logger is set up).
///
/// # Safety
/// The C strings must be NULL or NUL-terminated.
unsafe fn instantiate<M: FmuModel>(
    func: &str,
    interface: Interface,
    (instance_name, token, resource_path): (fmi3String, fmi3String, fmi3String),
    logging_on: bool,
    environment: fmi3InstanceEnvironment,
    log_message: fmi3LogMessageCallback,
    refuse: Option<String>,
) -> fmi3Instance {
    let callback = Callback::Fmi3(log_message, environment);
    ffi::instantiate_guarded::<M>(callback, logging_on, || {
        // SAFETY (all three): C strings from the importer.
        let name = unsafe { cstr(instance_name) };
        // FMI 3.0 passes a file system path (not a URI), with a trailing separator.
        let resources = unsafe { cstr(resource_path) }
            .map(|p| PathBuf::from(p.to_string_lossy().into_owned()))
            .filter(|p| !p.as_os_str().is_empty());
        ffi::Request {
            func,
            interface: refuse.map_or(Ok(interface), Err),
            name,
            token: (unsafe { cstr(token) }, "instantiationToken"),
            resources: Ok(resources),
            version: V,
        }
    })
}

/// # Safety
/// C caller contract of `fmi3InstantiateModelExchange`.
pub unsafe fn instantiate_model_exchange<M: FmuModel>(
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
            "fmi3InstantiateModelExchange",
            Interface::ModelExchange,
            (instance_name, token, resource_path),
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
    logging_on: fmi3Boolean,
    event_mode_used: fmi3Boolean,
    n_required: usize,
    environment: fmi3InstanceEnvironment,
    log_message: fmi3LogMessageCallback,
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
            (instance_name, token, resource_path),
            logging_on,
            environment,
            log_message,
            refuse,
        )
    }
}

/// `fmi3InstantiateScheduledExecution`: refused (after the arguments are read, so that the
/// message reaches the importer's logger).
///
/// # Safety
/// C caller contract of `fmi3InstantiateScheduledExecution`.
pub unsafe fn instantiate_scheduled_execution<M: FmuModel>(
    strings: (fmi3String, fmi3String, fmi3String),
    logging_on: fmi3Boolean,
    environment: fmi3InstanceEnvironment,
    log_message: fmi3LogMessageCallback,
) -> fmi3Instance {
    let why = "this FMU implements Co-Simulation and Model Exchange, not Scheduled Execution";
    // SAFETY: the contract of this function.
    unsafe {
        instantiate::<M>(
            "fmi3InstantiateScheduledExecution",
            Interface::CoSimulation,
            strings,
            logging_on,
            environment,
            log_message,
            Some(why.into()),
        )
    }
}

/// # Safety
/// C caller contract of `fmi3EnterInitializationMode`.
pub unsafe fn enter_initialization_mode<M: FmuModel>(
    c: Handle,
    start_time: fmi3Float64,
    stop_time_defined: fmi3Boolean,
    stop_time: fmi3Float64,
) -> fmi3Status {
    let stop = stop_time_defined.then_some(stop_time);
    // SAFETY: the contract of this function.
    unsafe {
        call::<M>(c, V, "fmi3EnterInitializationMode", |i| {
            i.enter_initialization_mode_at(start_time, stop)
        })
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

fn refuse_type<M: FmuModel>(i: &Instance<M>, vr: u32, type_name: &str) -> Error {
    let md = i.description();
    match md.variable(vr) {
        Some(v) => Error::new(format!(
            "value reference {vr} ('{}') is {}, not {type_name}",
            v.name,
            v.base_type.fmi3_name()
        )),
        None if vr == md.independent_reference() => Error::new(format!(
            "value reference {vr} is the independent variable 'time', Float64, not {type_name}"
        )),
        None => Error::new(format!(
            "unknown value reference {vr} (this FMU has 0..{})",
            md.independent_reference()
        )),
    }
}

/// `fmi3Get*` / `fmi3Set*` of the types this FMU has no variables of (Float32, the other
/// integers, String, Binary): the references are checked and refused, in a state where the
/// call is allowed.
///
/// # Safety
/// C caller contract of the function `func`.
pub unsafe fn other_type<M: FmuModel>(
    c: Handle,
    func: &str,
    type_name: &str,
    get: bool,
    (vr, n, n_values): (*const fmi3ValueReference, usize, usize),
) -> fmi3Status {
    // SAFETY: the contract of this function.
    unsafe {
        call::<M>(c, V, func, |i| {
            if n_values != n {
                return Err(Error::new(format!(
                    "nValues = {n_values} but {n} value references: this FMU has scalar \
                     variables only (no arrays), one value each"
                )));
            }
            let vrs = slice(vr, n, "valueReferences[]")?;
            if get {
                get_absent(i, vrs, type_name)
            } else {
                i.require(Call::Set)?;
                match vrs.first() {
                    None => Ok(()),
                    Some(vr) => Err(refuse_type(i, *vr, type_name)),
                }
            }
        })
    }
}

/// # Safety
/// C caller contract of `fmi3DoStep`.
pub unsafe fn do_step<M: FmuModel>(
    c: Handle,
    (t, h): (fmi3Float64, fmi3Float64),
    event_handling_needed: *mut fmi3Boolean,
    terminate_simulation: *mut fmi3Boolean,
    early_return: *mut fmi3Boolean,
    last_successful_time: *mut fmi3Float64,
) -> fmi3Status {
    // SAFETY: the contract of this function.
    unsafe {
        call::<M>(c, V, "fmi3DoStep", |i| {
            check_outputs(&[event_handling_needed, terminate_simulation, early_return])?;
            if last_successful_time.is_null() {
                return Err(Error::new("lastSuccessfulTime is NULL"));
            }
            // No events, never early: the time is where the FMU stands after the call.
            *event_handling_needed = false;
            *early_return = false;
            let result = i.do_step(t, h);
            *terminate_simulation = i.terminated();
            *last_successful_time = i.time();
            result
        })
    }
}

/// # Safety
/// C caller contract of `fmi3UpdateDiscreteStates`.
pub unsafe fn update_discrete_states<M: FmuModel>(
    c: Handle,
    flags: [*mut fmi3Boolean; 5],
    next_time: *mut fmi3Float64,
) -> fmi3Status {
    // SAFETY: the contract of this function.
    unsafe {
        call::<M>(c, V, "fmi3UpdateDiscreteStates", |i| {
            check_outputs(&flags)?;
            if next_time.is_null() {
                return Err(Error::new("nextEventTime is NULL"));
            }
            let e = i.new_discrete_states()?;
            let [need_update, terminate, nominals, values, next_defined] = flags;
            *need_update = e.new_discrete_states_needed;
            *terminate = e.terminate_simulation;
            *nominals = e.nominals_changed;
            *values = e.values_changed;
            *next_defined = e.next_event_time.is_some();
            *next_time = e.next_event_time.unwrap_or(0.0);
            Ok(())
        })
    }
}

/// # Safety
/// C caller contract of `fmi3GetNumberOfContinuousStates` / `...EventIndicators`.
pub unsafe fn get_number<M: FmuModel>(
    c: Handle,
    func: &str,
    states: bool,
    out: *mut usize,
) -> fmi3Status {
    // SAFETY: the contract of this function.
    unsafe {
        call::<M>(c, V, func, |i| {
            i.require(Call::Any)?;
            if out.is_null() {
                return Err(Error::new("the output pointer is NULL"));
            }
            // The same table wrote the XML's ContinuousStateDerivatives and EventIndicators.
            *out = if states {
                i.state_count()
            } else {
                i.indicator_count()
            };
            Ok(())
        })
    }
}

/// A function this FMU does not provide: logged, `fmi3Error`.
#[doc(hidden)]
#[macro_export]
macro_rules! __fmi3_refused {
    ($name:ident, $ty:ident, ($($arg:ident: $t:ty),*), $why:literal) => {
        $crate::__fmi_fn!(fmi3, $name, $ty, (instance: fmi3Instance $(, $arg: $t)*) -> fmi3Status {
            $(let _ = $arg;)*
            unsafe { abi::unsupported::<M>(instance, V, stringify!($name), $why) }
        });
    };
}

/// Get and set of a type this FMU has no variables of.
#[doc(hidden)]
#[macro_export]
macro_rules! __fmi3_other_type {
    ($get:ident, $gty:ident, $set:ident, $sty:ident, $t:ty, $tn:literal) => {
        $crate::__fmi_fn!(fmi3, $get, $gty, (c: fmi3Instance, vr: Vr, n: usize, _v: *mut $t, nv: usize) -> fmi3Status {
            unsafe { fmi3::other_type::<M>(c, stringify!($get), $tn, true, (vr, n, nv)) }
        });
        $crate::__fmi_fn!(fmi3, $set, $sty, (c: fmi3Instance, vr: Vr, n: usize, _v: *const $t, nv: usize) -> fmi3Status {
            unsafe { fmi3::other_type::<M>(c, stringify!($set), $tn, false, (vr, n, nv)) }
        });
    };
}

/// The `fmi3*` symbols of `$m`; each is checked against the standard's function type.
#[doc(hidden)]
#[macro_export]
macro_rules! __export_fmi3_functions {
    ($m:ty) => {
        mod __fmi3_exports {
            #![allow(non_snake_case, clippy::missing_safety_doc, clippy::too_many_arguments)]
            use super::*;
            use std::ffi::c_char;
            use $crate::abi;
            use $crate::fmi3::sys::*;
            use $crate::fmi3::{self, V};
            use $crate::instance::{Instance, StateArray};
            use $crate::Value;
            type M = $m;
            type I = Instance<M>;
            type Vr = *const fmi3ValueReference;

            $crate::__fmi_fn!(fmi3, fmi3GetVersion, fmi3GetVersionTYPE, () -> *const c_char {
                fmi3Version.as_ptr().cast()
            });
            $crate::__fmi_fn!(fmi3, fmi3SetDebugLogging, fmi3SetDebugLoggingTYPE, (c: fmi3Instance, on: fmi3Boolean, n: usize, cats: *const fmi3String) -> fmi3Status {
                unsafe { abi::set_debug_logging::<M>(c, V, "fmi3SetDebugLogging", on, n, cats) }
            });
            $crate::__fmi_fn!(fmi3, fmi3InstantiateModelExchange, fmi3InstantiateModelExchangeTYPE, (name: fmi3String, token: fmi3String, res: fmi3String, _visible: fmi3Boolean, logging: fmi3Boolean, env: fmi3InstanceEnvironment, log: fmi3LogMessageCallback) -> fmi3Instance {
                unsafe { fmi3::instantiate_model_exchange::<M>(name, token, res, logging, env, log) }
            });
            $crate::__fmi_fn!(fmi3, fmi3InstantiateCoSimulation, fmi3InstantiateCoSimulationTYPE, (name: fmi3String, token: fmi3String, res: fmi3String, _visible: fmi3Boolean, logging: fmi3Boolean, event_mode: fmi3Boolean, _early: fmi3Boolean, _req: Vr, n_req: usize, env: fmi3InstanceEnvironment, log: fmi3LogMessageCallback, _update: fmi3IntermediateUpdateCallback) -> fmi3Instance {
                unsafe { fmi3::instantiate_co_simulation::<M>(name, token, res, logging, event_mode, n_req, env, log) }
            });
            $crate::__fmi_fn!(fmi3, fmi3InstantiateScheduledExecution, fmi3InstantiateScheduledExecutionTYPE, (name: fmi3String, token: fmi3String, res: fmi3String, _visible: fmi3Boolean, logging: fmi3Boolean, env: fmi3InstanceEnvironment, log: fmi3LogMessageCallback, _clock: fmi3ClockUpdateCallback, _lock: fmi3LockPreemptionCallback, _unlock: fmi3UnlockPreemptionCallback) -> fmi3Instance {
                unsafe { fmi3::instantiate_scheduled_execution::<M>((name, token, res), logging, env, log) }
            });
            $crate::__fmi_fn!(fmi3, fmi3EnterInitializationMode, fmi3EnterInitializationModeTYPE, (c: fmi3Instance, _tol_def: fmi3Boolean, _tol: fmi3Float64, start: fmi3Float64, stop_def: fmi3Boolean, stop: fmi3Float64) -> fmi3Status {
                unsafe { fmi3::enter_initialization_mode::<M>(c, start, stop_def, stop) }
            });

            $crate::__fmi_shared!(fmi3, fmi3Instance, fmi3Status, fmi3Float64, fmi3Boolean, fmi3FMUState, fmi3Byte;
                simple: [
                    fmi3ExitInitializationMode fmi3ExitInitializationModeTYPE exit_initialization_mode,
                    fmi3Terminate fmi3TerminateTYPE terminate,
                    fmi3Reset fmi3ResetTYPE reset,
                    fmi3EnterEventMode fmi3EnterEventModeTYPE enter_event_mode,
                    fmi3EnterContinuousTimeMode fmi3EnterContinuousTimeModeTYPE enter_continuous_time_mode,
                ];
                arrays: [
                    fmi3GetContinuousStateDerivatives fmi3GetContinuousStateDerivativesTYPE Derivatives,
                    fmi3GetEventIndicators fmi3GetEventIndicatorsTYPE EventIndicators,
                    fmi3GetContinuousStates fmi3GetContinuousStatesTYPE ContinuousStates,
                    fmi3GetNominalsOfContinuousStates fmi3GetNominalsOfContinuousStatesTYPE Nominals,
                ];
                fmi3SetTime fmi3SetTimeTYPE, fmi3SetContinuousStates fmi3SetContinuousStatesTYPE,
                fmi3CompletedIntegratorStep fmi3CompletedIntegratorStepTYPE, fmi3FreeInstance fmi3FreeInstanceTYPE;
                fmi3GetFMUState fmi3GetFMUStateTYPE, fmi3SetFMUState fmi3SetFMUStateTYPE,
                fmi3FreeFMUState fmi3FreeFMUStateTYPE, fmi3SerializedFMUStateSize fmi3SerializedFMUStateSizeTYPE,
                fmi3SerializeFMUState fmi3SerializeFMUStateTYPE, fmi3DeserializeFMUState fmi3DeserializeFMUStateTYPE
            );

            $crate::__fmi_fn!(fmi3, fmi3GetFloat64, fmi3GetFloat64TYPE, (c: fmi3Instance, vr: Vr, n: usize, v: *mut fmi3Float64, nv: usize) -> fmi3Status {
                unsafe { abi::get_reals::<M>(c, V, "fmi3GetFloat64", vr, n, v, nv) }
            });
            $crate::__fmi_fn!(fmi3, fmi3SetFloat64, fmi3SetFloat64TYPE, (c: fmi3Instance, vr: Vr, n: usize, v: *const fmi3Float64, nv: usize) -> fmi3Status {
                unsafe { abi::set_reals::<M>(c, V, "fmi3SetFloat64", vr, n, v, nv) }
            });
            $crate::__fmi_fn!(fmi3, fmi3GetInt32, fmi3GetInt32TYPE, (c: fmi3Instance, vr: Vr, n: usize, v: *mut fmi3Int32, nv: usize) -> fmi3Status {
                unsafe { abi::get_values::<M, _>(c, V, "fmi3GetInt32", $crate::BaseType::Integer, vr, n, v, nv, |x| match x { Value::Integer(i) => Some(*i), _ => None }) }
            });
            $crate::__fmi_fn!(fmi3, fmi3SetInt32, fmi3SetInt32TYPE, (c: fmi3Instance, vr: Vr, n: usize, v: *const fmi3Int32, nv: usize) -> fmi3Status {
                unsafe { abi::set_values::<M, _>(c, V, "fmi3SetInt32", vr, n, v, nv, Value::Integer) }
            });
            $crate::__fmi_fn!(fmi3, fmi3GetBoolean, fmi3GetBooleanTYPE, (c: fmi3Instance, vr: Vr, n: usize, v: *mut fmi3Boolean, nv: usize) -> fmi3Status {
                unsafe { abi::get_values::<M, _>(c, V, "fmi3GetBoolean", $crate::BaseType::Boolean, vr, n, v, nv, |x| match x { Value::Boolean(b) => Some(*b), _ => None }) }
            });
            // Read as bytes: a C importer may pass any nonzero byte for true, which is not a
            // valid Rust bool.
            $crate::__fmi_fn!(fmi3, fmi3SetBoolean, fmi3SetBooleanTYPE, (c: fmi3Instance, vr: Vr, n: usize, v: *const fmi3Boolean, nv: usize) -> fmi3Status {
                unsafe { abi::set_values::<M, u8>(c, V, "fmi3SetBoolean", vr, n, v.cast(), nv, |b| Value::Boolean(b != 0)) }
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
            $crate::__fmi_fn!(fmi3, fmi3GetBinary, fmi3GetBinaryTYPE, (c: fmi3Instance, vr: Vr, n: usize, _sizes: *mut usize, _v: *mut fmi3Binary, nv: usize) -> fmi3Status {
                unsafe { fmi3::other_type::<M>(c, "fmi3GetBinary", "Binary", true, (vr, n, nv)) }
            });
            $crate::__fmi_fn!(fmi3, fmi3SetBinary, fmi3SetBinaryTYPE, (c: fmi3Instance, vr: Vr, n: usize, _sizes: *const usize, _v: *const fmi3Binary, nv: usize) -> fmi3Status {
                unsafe { fmi3::other_type::<M>(c, "fmi3SetBinary", "Binary", false, (vr, n, nv)) }
            });

            $crate::__fmi3_refused!(fmi3GetClock, fmi3GetClockTYPE, (vr: Vr, n: usize, v: *mut fmi3Clock), "this FMU has no clocks");
            $crate::__fmi3_refused!(fmi3SetClock, fmi3SetClockTYPE, (vr: Vr, n: usize, v: *const fmi3Clock), "this FMU has no clocks");
            $crate::__fmi3_refused!(fmi3GetIntervalDecimal, fmi3GetIntervalDecimalTYPE, (vr: Vr, n: usize, i: *mut fmi3Float64, q: *mut fmi3IntervalQualifier), "this FMU has no clocks");
            $crate::__fmi3_refused!(fmi3GetIntervalFraction, fmi3GetIntervalFractionTYPE, (vr: Vr, n: usize, c: *mut fmi3UInt64, r: *mut fmi3UInt64, q: *mut fmi3IntervalQualifier), "this FMU has no clocks");
            $crate::__fmi3_refused!(fmi3GetShiftDecimal, fmi3GetShiftDecimalTYPE, (vr: Vr, n: usize, s: *mut fmi3Float64), "this FMU has no clocks");
            $crate::__fmi3_refused!(fmi3GetShiftFraction, fmi3GetShiftFractionTYPE, (vr: Vr, n: usize, c: *mut fmi3UInt64, r: *mut fmi3UInt64), "this FMU has no clocks");
            $crate::__fmi3_refused!(fmi3SetIntervalDecimal, fmi3SetIntervalDecimalTYPE, (vr: Vr, n: usize, i: *const fmi3Float64), "this FMU has no clocks");
            $crate::__fmi3_refused!(fmi3SetIntervalFraction, fmi3SetIntervalFractionTYPE, (vr: Vr, n: usize, c: *const fmi3UInt64, r: *const fmi3UInt64), "this FMU has no clocks");
            $crate::__fmi3_refused!(fmi3SetShiftDecimal, fmi3SetShiftDecimalTYPE, (vr: Vr, n: usize, s: *const fmi3Float64), "this FMU has no clocks");
            $crate::__fmi3_refused!(fmi3SetShiftFraction, fmi3SetShiftFractionTYPE, (vr: Vr, n: usize, c: *const fmi3UInt64, r: *const fmi3UInt64), "this FMU has no clocks");
            $crate::__fmi3_refused!(fmi3ActivateModelPartition, fmi3ActivateModelPartitionTYPE, (clock: fmi3ValueReference, t: fmi3Float64), "this FMU has no clocks (Scheduled Execution is not provided)");
            $crate::__fmi3_refused!(fmi3GetNumberOfVariableDependencies, fmi3GetNumberOfVariableDependenciesTYPE, (vr: fmi3ValueReference, n: *mut usize), "variable dependencies are not provided at run time: the modelDescription.xml's ModelStructure lists them");
            $crate::__fmi3_refused!(fmi3GetVariableDependencies, fmi3GetVariableDependenciesTYPE, (d: fmi3ValueReference, e: *mut usize, i: *mut fmi3ValueReference, ei: *mut usize, k: *mut fmi3DependencyKind, n: usize), "variable dependencies are not provided at run time: the modelDescription.xml's ModelStructure lists them");
            $crate::__fmi_fn!(fmi3, fmi3GetDirectionalDerivative, fmi3GetDirectionalDerivativeTYPE, (c: fmi3Instance, u: Vr, nu: usize, k: Vr, nk: usize, s: *const fmi3Float64, ns: usize, o: *mut fmi3Float64, no: usize) -> fmi3Status {
                unsafe { abi::derivative::<M>(c, V, "fmi3GetDirectionalDerivative", false, (u, nu), (k, nk), (s, ns), (o, no)) }
            });
            $crate::__fmi_fn!(fmi3, fmi3GetAdjointDerivative, fmi3GetAdjointDerivativeTYPE, (c: fmi3Instance, u: Vr, nu: usize, k: Vr, nk: usize, s: *const fmi3Float64, ns: usize, o: *mut fmi3Float64, no: usize) -> fmi3Status {
                unsafe { abi::derivative::<M>(c, V, "fmi3GetAdjointDerivative", true, (u, nu), (k, nk), (s, ns), (o, no)) }
            });
            $crate::__fmi3_refused!(fmi3EnterConfigurationMode, fmi3EnterConfigurationModeTYPE, (), "this FMU has no structural parameters");
            $crate::__fmi3_refused!(fmi3ExitConfigurationMode, fmi3ExitConfigurationModeTYPE, (), "this FMU has no structural parameters");
            $crate::__fmi3_refused!(fmi3EvaluateDiscreteStates, fmi3EvaluateDiscreteStatesTYPE, (), "this FMU has no discrete states (providesEvaluateDiscreteStates=\"false\")");
            $crate::__fmi3_refused!(fmi3EnterStepMode, fmi3EnterStepModeTYPE, (), "Co-Simulation without event mode: the FMU is in Step Mode from fmi3ExitInitializationMode on");
            $crate::__fmi3_refused!(fmi3GetOutputDerivatives, fmi3GetOutputDerivativesTYPE, (vr: Vr, n: usize, o: *const fmi3Int32, v: *mut fmi3Float64, nv: usize), "output derivatives are not provided (maxOutputDerivativeOrder=\"0\")");


            $crate::__fmi_fn!(fmi3, fmi3DoStep, fmi3DoStepTYPE, (c: fmi3Instance, t: fmi3Float64, h: fmi3Float64, _no_set: fmi3Boolean, event: *mut fmi3Boolean, term: *mut fmi3Boolean, early: *mut fmi3Boolean, last: *mut fmi3Float64) -> fmi3Status {
                unsafe { fmi3::do_step::<M>(c, (t, h), event, term, early, last) }
            });
            $crate::__fmi_fn!(fmi3, fmi3UpdateDiscreteStates, fmi3UpdateDiscreteStatesTYPE, (c: fmi3Instance, a: *mut fmi3Boolean, b: *mut fmi3Boolean, d: *mut fmi3Boolean, e: *mut fmi3Boolean, f: *mut fmi3Boolean, t: *mut fmi3Float64) -> fmi3Status {
                unsafe { fmi3::update_discrete_states::<M>(c, [a, b, d, e, f], t) }
            });
            $crate::__fmi_fn!(fmi3, fmi3GetNumberOfEventIndicators, fmi3GetNumberOfEventIndicatorsTYPE, (c: fmi3Instance, n: *mut usize) -> fmi3Status {
                unsafe { fmi3::get_number::<M>(c, "fmi3GetNumberOfEventIndicators", false, n) }
            });
            $crate::__fmi_fn!(fmi3, fmi3GetNumberOfContinuousStates, fmi3GetNumberOfContinuousStatesTYPE, (c: fmi3Instance, n: *mut usize) -> fmi3Status {
                unsafe { fmi3::get_number::<M>(c, "fmi3GetNumberOfContinuousStates", true, n) }
            });
        }
    };
}
