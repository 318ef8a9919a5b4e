//! The entry points whose C arguments are the same in FMI 2.0 and FMI 3.0, written once:
//! the export macros of both versions ([`crate::fmi2`], [`crate::fmi3`]) call these with their
//! version and the C function's name. Each turns pointers into slices (checked), runs the
//! [`Instance`]'s logic in the registry's guard (`catch_unwind`, the instance looked up, the
//! failure logged) and returns the status code, which is the same number in both versions.
//!
//! Adding an FMI function: its logic in [`Instance`], its C signature in the version's export
//! macro, and, if both versions share it, its argument handling here.

use crate::ffi::{self, cstr, fmu_state, slice, slice_mut};
use crate::instance::{Error, Instance, Outcome, StateArray};
use crate::FmuModel;
use model_description::{BaseType, FmiVersion, Value};
use std::ffi::{c_char, c_void};

/// The C handle of an instance (`fmi2Component`, `fmi3Instance`: both `void*`).
pub type Handle = *mut c_void;

const _: () = assert!(
    fmi_sys::fmi2::fmi2Status_fmi2Error == fmi_sys::fmi3::fmi3Status_fmi3Error
        && fmi_sys::fmi2::fmi2Status_fmi2Discard == fmi_sys::fmi3::fmi3Status_fmi3Discard
        && fmi_sys::fmi2::fmi2Status_fmi2OK == fmi_sys::fmi3::fmi3Status_fmi3OK,
    "the status codes of both versions are the same numbers"
);

/// Runs `f` on the live instance `c` of `version` and returns the status code.
///
/// # Safety
/// `c` must be NULL or a handle of this library (checked against the registry).
pub unsafe fn call<M: FmuModel>(
    c: Handle,
    version: FmiVersion,
    func: &str,
    f: impl FnOnce(&mut Instance<M>) -> Outcome,
) -> u32 {
    // SAFETY: the contract of this function.
    unsafe { ffi::with::<M>(c, version, func, f) }.code()
}

/// A function this FMU does not provide: logged, Error.
///
/// # Safety
/// As [`call`].
pub unsafe fn unsupported<M: FmuModel>(c: Handle, v: FmiVersion, func: &str, why: &str) -> u32 {
    // SAFETY: the contract of this function.
    unsafe { call::<M>(c, v, func, |_| Err(Error::new(why))) }
}

/// A call without arguments beyond the instance.
///
/// # Safety
/// As [`call`].
pub unsafe fn simple<M: FmuModel>(
    c: Handle,
    v: FmiVersion,
    func: &str,
    method: fn(&mut Instance<M>) -> Outcome,
) -> u32 {
    // SAFETY: the contract of this function.
    unsafe { call::<M>(c, v, func, method) }
}

/// `fmi*SetDebugLogging`.
///
/// # Safety
/// As [`call`]; `categories` points to `n` C strings when not NULL.
pub unsafe fn set_debug_logging<M: FmuModel>(
    c: Handle,
    v: FmiVersion,
    func: &str,
    on: bool,
    n: usize,
    categories: *const *const c_char,
) -> u32 {
    // SAFETY: the contract of this function.
    unsafe {
        call::<M>(c, v, func, |inst| {
            let ptrs = slice(categories, n, "categories[]")?;
            let mut names = Vec::with_capacity(n);
            for p in ptrs {
                names.push(cstr(*p).ok_or_else(|| Error::new("a category name is NULL"))?);
            }
            inst.set_debug_logging(on, &names)
        })
    }
}

/// In FMI 3.0 every scalar variable has one value: `nValues` must equal the number of
/// references (FMI 2.0's callers pass the count twice).
fn check_scalars(n_vr: usize, n_values: usize) -> Outcome {
    if n_values == n_vr {
        Ok(())
    } else {
        Err(Error::new(format!(
            "nValues = {n_values} but {n_vr} value references: this FMU has scalar variables \
             only (no arrays), one value each"
        )))
    }
}

/// A get call's arrays: `vr` (`n` references, `n_values` values: [`check_scalars`]) and
/// `out` as slices, then `f` on them.
///
/// # Safety
/// As [`call`]; `vr` and `out` point to `n` elements when not NULL.
unsafe fn on_gets<M: FmuModel, T>(
    c: Handle,
    v: FmiVersion,
    func: &str,
    (vr, n, n_values): (*const u32, usize, usize),
    out: *mut T,
    f: impl FnOnce(&mut Instance<M>, &[u32], &mut [T]) -> Outcome,
) -> u32 {
    // SAFETY: the contract of this function.
    unsafe {
        call::<M>(c, v, func, |i| {
            check_scalars(n, n_values)?;
            let (vrs, out) = (slice(vr, n, "vr[]")?, slice_mut(out, n, "value[]")?);
            f(i, vrs, out)
        })
    }
}

/// A set call's arrays as slices, like [`on_gets`], the references checked not to name the
/// independent variable, then `f` on them.
///
/// # Safety
/// As [`call`]; `vr` and `value` point to `n` elements when not NULL.
unsafe fn on_sets<M: FmuModel, T>(
    c: Handle,
    v: FmiVersion,
    func: &str,
    (vr, n, n_values): (*const u32, usize, usize),
    value: *const T,
    f: impl FnOnce(&mut Instance<M>, &[u32], &[T]) -> Outcome,
) -> u32 {
    // SAFETY: the contract of this function.
    unsafe {
        call::<M>(c, v, func, |i| {
            check_scalars(n, n_values)?;
            let (vrs, vals) = (slice(vr, n, "vr[]")?, slice(value, n, "value[]")?);
            i.check_not_time(vrs)?;
            f(i, vrs, vals)
        })
    }
}

/// `fmi2GetReal`, `fmi3GetFloat64`.
///
/// # Safety
/// As [`call`]; `vr` and `out` point to `n` elements when not NULL.
pub unsafe fn get_reals<M: FmuModel>(
    c: Handle,
    v: FmiVersion,
    func: &str,
    vr: *const u32,
    n: usize,
    out: *mut f64,
    n_values: usize,
) -> u32 {
    // SAFETY: the contract of this function.
    unsafe {
        on_gets::<M, _>(c, v, func, (vr, n, n_values), out, |i, vrs, out| {
            i.get_reals(vrs, out)
        })
    }
}

/// `fmi2GetDirectionalDerivative`, `fmi3GetDirectionalDerivative` (`adjoint` false: `seed`
/// over the knowns, `out` over the unknowns) and `fmi3GetAdjointDerivative` (`adjoint`: the
/// other way round). FMI 2.0 passes the lengths its arrays must have.
///
/// # Safety
/// As [`call`]; each pointer points to as many elements as its length says when not NULL.
#[allow(clippy::too_many_arguments)]
pub unsafe fn derivative<M: FmuModel>(
    c: Handle,
    v: FmiVersion,
    func: &str,
    adjoint: bool,
    (unknowns, n_unknowns): (*const u32, usize),
    (knowns, n_knowns): (*const u32, usize),
    (seed, n_seed): (*const f64, usize),
    (out, n_out): (*mut f64, usize),
) -> u32 {
    // SAFETY: the contract of this function.
    unsafe {
        call::<M>(c, v, func, |i| {
            let (want_seed, want_out) = match adjoint {
                false => (n_knowns, n_unknowns),
                true => (n_unknowns, n_knowns),
            };
            if n_seed != want_seed || n_out != want_out {
                return Err(Error::new(format!(
                    "nSeed = {n_seed} and nSensitivity = {n_out}, but {} unknowns and {} knowns \
                     need {want_seed} and {want_out}",
                    n_unknowns, n_knowns
                )));
            }
            let u = slice(unknowns, n_unknowns, "unknowns[]")?;
            let k = slice(knowns, n_knowns, "knowns[]")?;
            let s = slice(seed, n_seed, "seed[]")?;
            let o = slice_mut(out, n_out, "sensitivity[]")?;
            i.derivative(adjoint, (u, k), s, o)
        })
    }
}

/// `fmi*Get{Integer, Int32, Boolean, String}`: the references checked to be of type `want`,
/// the values converted by `convert`.
///
/// # Safety
/// As [`call`]; `vr` and `out` point to `n` elements when not NULL.
#[allow(clippy::too_many_arguments)]
pub unsafe fn get_values<M: FmuModel, T>(
    c: Handle,
    v: FmiVersion,
    func: &str,
    want: BaseType,
    vr: *const u32,
    n: usize,
    out: *mut T,
    n_values: usize,
    convert: fn(&Value) -> Option<T>,
) -> u32 {
    // SAFETY: the contract of this function.
    unsafe {
        on_gets::<M, _>(c, v, func, (vr, n, n_values), out, |i, vrs, out| {
            let values = i.get(vrs, want)?;
            for (o, vr) in out.iter_mut().zip(vrs) {
                if let Some(x) = values.slot(*vr).and_then(convert) {
                    *o = x;
                }
            }
            Ok(())
        })
    }
}

/// `fmi2SetReal`, `fmi3SetFloat64`.
///
/// # Safety
/// As [`call`]; `vr` and `value` point to `n` elements when not NULL.
pub unsafe fn set_reals<M: FmuModel>(
    c: Handle,
    v: FmiVersion,
    func: &str,
    vr: *const u32,
    n: usize,
    value: *const f64,
    n_values: usize,
) -> u32 {
    // SAFETY: the contract of this function.
    unsafe {
        on_sets::<M, _>(c, v, func, (vr, n, n_values), value, |i, vrs, vals| {
            i.set_reals(vrs, vals)
        })
    }
}

/// `fmi*Set{Integer, Int32, Boolean}`: the values converted by `convert`.
///
/// # Safety
/// As [`call`]; `vr` and `value` point to `n` elements when not NULL.
#[allow(clippy::too_many_arguments)]
pub unsafe fn set_values<M: FmuModel, T: Copy>(
    c: Handle,
    v: FmiVersion,
    func: &str,
    vr: *const u32,
    n: usize,
    value: *const T,
    n_values: usize,
    convert: fn(T) -> Value,
) -> u32 {
    // SAFETY: the contract of this function.
    unsafe {
        on_sets::<M, _>(c, v, func, (vr, n, n_values), value, |i, vrs, vals| {
            i.set(vrs, |k| convert(vals[k]))
        })
    }
}

/// `fmi2SetString`: the C strings copied into values.
///
/// # Safety
/// As [`call`]; `vr` and `value` point to `n` elements when not NULL, each a C string.
pub unsafe fn set_strings<M: FmuModel>(
    c: Handle,
    v: FmiVersion,
    func: &str,
    vr: *const u32,
    n: usize,
    value: *const *const c_char,
) -> u32 {
    // SAFETY: the contract of this function.
    unsafe {
        call::<M>(c, v, func, |i| {
            let (vrs, ptrs) = (slice(vr, n, "vr[]")?, slice(value, n, "value[]")?);
            let mut vals = Vec::with_capacity(n);
            for p in ptrs {
                let s = cstr(*p).ok_or_else(|| Error::new("a string value is NULL"))?;
                vals.push(Value::String(s.to_string_lossy().into_owned()));
            }
            i.set(vrs, |k| vals[k].clone())
        })
    }
}

/// `fmi*SetTime`.
///
/// # Safety
/// As [`call`].
pub unsafe fn set_time<M: FmuModel>(c: Handle, v: FmiVersion, func: &str, t: f64) -> u32 {
    // SAFETY: the contract of this function.
    unsafe { call::<M>(c, v, func, |i| i.set_time(t)) }
}

/// `fmi*SetContinuousStates`.
///
/// # Safety
/// As [`call`]; `x` points to `n` values when not NULL.
pub unsafe fn set_continuous_states<M: FmuModel>(
    c: Handle,
    v: FmiVersion,
    func: &str,
    x: *const f64,
    n: usize,
) -> u32 {
    // SAFETY: the contract of this function.
    unsafe { call::<M>(c, v, func, |i| i.set_continuous_states(slice(x, n, "x[]")?)) }
}

/// `fmi*GetContinuousStates`, `fmi2GetDerivatives` / `fmi3GetContinuousStateDerivatives`,
/// `fmi*GetNominalsOfContinuousStates`, `fmi*GetEventIndicators`.
///
/// # Safety
/// As [`call`]; `x` points to `n` writable values when not NULL.
pub unsafe fn get_array<M: FmuModel>(
    c: Handle,
    v: FmiVersion,
    func: &str,
    what: StateArray,
    x: *mut f64,
    n: usize,
) -> u32 {
    // SAFETY: the contract of this function.
    unsafe {
        call::<M>(c, v, func, |i| {
            i.get_array(what, slice_mut(x, n, "values[]")?)
        })
    }
}

/// `fmi*CompletedIntegratorStep`: both flags are written (NULL is an error).
///
/// # Safety
/// As [`call`]; the flags NULL or writable.
pub unsafe fn completed_integrator_step<M: FmuModel, B: From<bool>>(
    c: Handle,
    v: FmiVersion,
    func: &str,
    enter_event_mode: *mut B,
    terminate_simulation: *mut B,
) -> u32 {
    // SAFETY: the contract of this function.
    unsafe {
        call::<M>(c, v, func, |i| {
            if enter_event_mode.is_null() || terminate_simulation.is_null() {
                return Err(Error::new("enterEventMode or terminateSimulation is NULL"));
            }
            let step = i.completed_integrator_step()?;
            *enter_event_mode = B::from(step.enter_event_mode);
            *terminate_simulation = B::from(step.terminate_simulation);
            Ok(())
        })
    }
}

/// An FMU state function and its arguments (`fmi2FMUstate` and `fmi3FMUState` are both
/// `void*`; the importer's pointers are checked by `fmu_state`).
pub enum StateCall {
    Get(*mut *mut c_void),
    Set(*mut c_void),
    Free(*mut *mut c_void),
    Size(*mut c_void, *mut usize),
    Serialize(*mut c_void, *mut u8, usize),
    Deserialize(*const u8, usize, *mut *mut c_void),
}

/// `fmi*GetFMUstate`, `...Set...`, `...Free...`, `...SerializedFMUstateSize`,
/// `...SerializeFMUstate`, `...DeSerializeFMUstate`.
///
/// # Safety
/// As [`call`]; the pointers of `what` NULL or valid as the FMI function's contract says.
pub unsafe fn fmu_state<M: FmuModel>(c: Handle, v: FmiVersion, func: &str, what: StateCall) -> u32 {
    // SAFETY: the contract of this function.
    unsafe {
        call::<M>(c, v, func, |i| match what {
            StateCall::Get(s) => fmu_state::get(i, s),
            StateCall::Set(s) => fmu_state::set(i, s),
            StateCall::Free(s) => fmu_state::free(i, s),
            StateCall::Size(s, size) => fmu_state::size(i, s, size),
            StateCall::Serialize(s, out, size) => fmu_state::serialize(i, s, out, size),
            StateCall::Deserialize(bytes, size, s) => fmu_state::deserialize(i, bytes, size, s),
        })
    }
}

/// The functions whose C signature has the same shape in FMI 2.0 and 3.0 (the version's
/// names and types given): lifecycle calls without arguments, FMU state, and Model
/// Exchange's time, states and arrays. Each checked against the standard's function type.
#[doc(hidden)]
#[macro_export]
macro_rules! __fmi_shared {
    (
        $v:ident, $c:ty, $status:ty, $real:ty, $boolean:ty, $state:ty, $byte:ty;
        simple: [$($sname:ident $sty:ident $method:ident),* $(,)?];
        arrays: [$($aname:ident $aty:ident $what:ident),* $(,)?];
        $st:ident $stty:ident, $sc:ident $scty:ident, $ci:ident $city:ident, $fi:ident $fity:ident;
        $gs:ident $gsty:ident, $ss:ident $ssty:ident, $fs:ident $fsty:ident,
        $zs:ident $zsty:ident, $es:ident $esty:ident, $ds:ident $dsty:ident
    ) => {
        $($crate::__fmi_fn!($v, $sname, $sty, (c: $c) -> $status {
            unsafe { $crate::abi::simple::<M>(c, V, stringify!($sname), $crate::Instance::<M>::$method) }
        });)*
        $($crate::__fmi_fn!($v, $aname, $aty, (c: $c, x: *mut $real, n: usize) -> $status {
            unsafe { $crate::abi::get_array::<M>(c, V, stringify!($aname), $crate::instance::StateArray::$what, x, n) }
        });)*
        $crate::__fmi_fn!($v, $st, $stty, (c: $c, t: $real) -> $status {
            unsafe { $crate::abi::set_time::<M>(c, V, stringify!($st), t) }
        });
        $crate::__fmi_fn!($v, $sc, $scty, (c: $c, x: *const $real, n: usize) -> $status {
            unsafe { $crate::abi::set_continuous_states::<M>(c, V, stringify!($sc), x, n) }
        });
        $crate::__fmi_fn!($v, $ci, $city, (c: $c, _no_set_prior: $boolean, event: *mut $boolean, terminate: *mut $boolean) -> $status {
            unsafe { $crate::abi::completed_integrator_step::<M, $boolean>(c, V, stringify!($ci), event, terminate) }
        });
        $crate::__fmi_fn!($v, $fi, $fity, (c: $c) -> () {
            unsafe { $crate::abi::free_instance::<M>(c, V) }
        });
        $crate::__fmi_fn!($v, $gs, $gsty, (c: $c, s: *mut $state) -> $status {
            unsafe { $crate::abi::fmu_state::<M>(c, V, stringify!($gs), $crate::abi::StateCall::Get(s)) }
        });
        $crate::__fmi_fn!($v, $ss, $ssty, (c: $c, s: $state) -> $status {
            unsafe { $crate::abi::fmu_state::<M>(c, V, stringify!($ss), $crate::abi::StateCall::Set(s)) }
        });
        $crate::__fmi_fn!($v, $fs, $fsty, (c: $c, s: *mut $state) -> $status {
            unsafe { $crate::abi::fmu_state::<M>(c, V, stringify!($fs), $crate::abi::StateCall::Free(s)) }
        });
        $crate::__fmi_fn!($v, $zs, $zsty, (c: $c, s: $state, size: *mut usize) -> $status {
            unsafe { $crate::abi::fmu_state::<M>(c, V, stringify!($zs), $crate::abi::StateCall::Size(s, size)) }
        });
        $crate::__fmi_fn!($v, $es, $esty, (c: $c, s: $state, out: *mut $byte, size: usize) -> $status {
            unsafe { $crate::abi::fmu_state::<M>(c, V, stringify!($es), $crate::abi::StateCall::Serialize(s, out.cast(), size)) }
        });
        $crate::__fmi_fn!($v, $ds, $dsty, (c: $c, bytes: *const $byte, size: usize, s: *mut $state) -> $status {
            unsafe { $crate::abi::fmu_state::<M>(c, V, stringify!($ds), $crate::abi::StateCall::Deserialize(bytes.cast(), size, s)) }
        });
    };
}

/// Frees an instance made through `version`.
///
/// # Safety
/// `c` must be NULL or a handle of this library (checked against the registry).
pub unsafe fn free_instance<M: FmuModel>(c: Handle, version: FmiVersion) {
    // SAFETY: the contract of this function.
    unsafe { ffi::free::<M>(c, version) }
}

/// What `fmu_export_describe` returns for `what`: 2 the FMI 2.0 XML, 3 the FMI 3.0 XML, 0
/// the HTML documentation of [`FmuModel::describe`]'s table with the resources folder
/// `resources` (NULL: none); NULL (after printing why to stderr) if the model cannot
/// describe itself. Called by the packager, never by an importer.
///
/// # Safety
/// `resources` must be NULL or a NUL-terminated string.
pub unsafe fn describe_text<M: FmuModel>(what: u32, resources: *const c_char) -> *mut c_char {
    // SAFETY: the contract of this function.
    let dir = unsafe { cstr(resources) }
        .map(|p| std::path::PathBuf::from(p.to_string_lossy().into_owned()));
    let text = std::panic::catch_unwind(|| -> crate::Result<String> {
        let md = M::describe(dir.as_deref())?;
        md.validate()?;
        match what {
            2 => Ok(md.to_xml()),
            3 => Ok(md.to_xml3()),
            0 => Ok(md.to_html()),
            other => Err(format!("fmu_export_describe: unknown request {other}").into()),
        }
    });
    match text {
        Ok(Ok(t)) => std::ffi::CString::new(t).map_or(std::ptr::null_mut(), |c| c.into_raw()),
        Ok(Err(e)) => {
            eprintln!("the model cannot describe itself: {e}");
            std::ptr::null_mut()
        }
        Err(_) => {
            eprintln!("the model panicked while describing itself");
            std::ptr::null_mut()
        }
    }
}

/// Frees a string of [`describe_text`].
///
/// # Safety
/// `p` must be NULL or a pointer returned by [`describe_text`], freed once.
pub unsafe fn free_describe_text(p: *mut c_char) {
    if !p.is_null() {
        // SAFETY: the contract of this function.
        drop(unsafe { std::ffi::CString::from_raw(p) });
    }
}
