//! What both C front ends ([`crate::fmi2`], [`crate::fmi3`]) share: the registry of live
//! instances (so that a freed, foreign or other-version pointer is rejected instead of
//! dereferenced), pointer and array checks, and `catch_unwind` around every call, so that no
//! panic crosses the C ABI.

use crate::instance::{Error, Instance, Outcome};
use crate::log::Status;
use crate::log::{Callback, Logger};
use crate::snapshot::Snapshot;
use crate::state_machine::Interface;
use crate::{FmuModel, InstantiateContext};
use model_description::FmiVersion;
use std::cell::Cell;
use std::collections::BTreeMap;
use std::ffi::{c_char, c_void, CStr, CString};
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::PathBuf;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::Mutex;

/// Addresses of the instances alive in this process (this shared library), with the FMI
/// version they were created through. `None` when there are none, so that no allocation
/// outlives the last instance: an importer may unload the library afterwards (found by
/// valgrind: a map left allocated is lost at dlclose). A B-tree rather than a hash map: this
/// lookup runs on every call, and SipHash cost more than the search of a few instances.
static LIVE: Mutex<Option<BTreeMap<usize, FmiVersion>>> = Mutex::new(None);

fn live() -> std::sync::MutexGuard<'static, Option<BTreeMap<usize, FmiVersion>>> {
    LIVE.lock().unwrap_or_else(|p| p.into_inner())
}

/// Bumped whenever an instance is registered or freed: a handle this thread found live is
/// still live while the generation has not moved.
static GENERATION: AtomicU64 = AtomicU64::new(0);

thread_local! {
    /// The last handle this thread found live, its version and the generation of that check:
    /// every call looks its handle up, and the registry's lock cost more than the rest of a
    /// small call (perf). A `const` cell with no destructor, so nothing outlives `dlclose`.
    static LAST_LIVE: Cell<(usize, FmiVersion, u64)> = const { Cell::new((0, FmiVersion::Fmi2, u64::MAX)) };
}

fn is_live(c: *mut c_void, version: FmiVersion) -> bool {
    let generation = GENERATION.load(Ordering::Acquire);
    let key = (c as usize, version, generation);
    if LAST_LIVE.with(Cell::get) == key {
        return true;
    }
    let live = live()
        .as_ref()
        .is_some_and(|map| map.get(&(c as usize)) == Some(&version));
    if live {
        LAST_LIVE.with(|last| last.set(key));
    }
    live
}

/// Boxes a new instance and registers it; the pointer is the importer's handle.
pub(crate) fn register<M: FmuModel>(inst: Instance<M>) -> *mut c_void {
    let version = inst.version();
    let ptr = Box::into_raw(Box::new(inst));
    let mut guard = live();
    guard
        .get_or_insert_with(BTreeMap::new)
        .insert(ptr as usize, version);
    GENERATION.fetch_add(1, Ordering::Release);
    drop(guard);
    ptr.cast()
}

/// Frees an instance registered through `version` (anything else is ignored), with the FMU
/// states it still owns.
///
/// # Safety
/// `c` must be NULL or a pointer returned by [`register`] (checked against the registry).
pub(crate) unsafe fn free<M: FmuModel>(c: *mut c_void, version: FmiVersion) {
    if c.is_null() {
        return;
    }
    let removed = {
        let mut guard = live();
        let removed = guard.as_mut().is_some_and(|map| {
            map.get(&(c as usize)) == Some(&version) && map.remove(&(c as usize)).is_some()
        });
        if guard.as_ref().is_some_and(BTreeMap::is_empty) {
            *guard = None;
        }
        // Before the memory is freed: no thread's cached check survives this.
        GENERATION.fetch_add(1, Ordering::Release);
        removed
    };
    if !removed {
        return;
    }
    let _ = catch_unwind(AssertUnwindSafe(|| {
        // SAFETY: the pointer was registered, so it came from Box::into_raw and is freed once.
        let mut inst = unsafe { Box::from_raw(c as *mut Instance<M>) };
        for addr in inst.take_states() {
            // SAFETY: registered state addresses come from Box::into_raw.
            drop(unsafe { Box::from_raw(addr as *mut Snapshot) });
        }
        drop(inst);
    }));
}

/// What an instantiate function was asked, read from its C arguments by its front end.
pub(crate) struct Request<'a> {
    /// The C function, for messages.
    pub func: &'a str,
    /// The interface, or why the request is refused before anything else.
    pub interface: Result<Interface, String>,
    pub name: Option<&'a CStr>,
    /// The GUID / instantiation token, and what the version calls it.
    pub token: (Option<&'a CStr>, &'static str),
    /// The resources folder (None: not given), or why the location is unusable.
    pub resources: Result<Option<PathBuf>, String>,
    pub version: FmiVersion,
}

/// The logger's name for an instance: its name, or a placeholder when the importer gave none.
pub(crate) fn logger_name(name: Option<&CStr>) -> CString {
    name.map(CStr::to_owned)
        .unwrap_or_else(|| c"<NULL instance name>".to_owned())
}

/// Both versions' instantiate functions once the importer's logger is known: `read` turns
/// the C arguments into a [`Request`], the logger is named after the requested instance, then
/// [`instantiate`]; all of it behind the panic guard (a panic is NULL, like any refusal).
pub(crate) fn instantiate_guarded<'a, M: FmuModel>(
    callback: Callback,
    logging_on: bool,
    read: impl FnOnce() -> Request<'a>,
) -> *mut c_void {
    catch_unwind(AssertUnwindSafe(|| {
        let request = read();
        let logger = Logger::new(callback, logger_name(request.name), logging_on);
        instantiate::<M>(logger, request)
    }))
    .unwrap_or(std::ptr::null_mut())
}

/// Makes and registers the instance a request asks for, or logs why not through `logger` and
/// returns NULL.
fn instantiate<M: FmuModel>(logger: Logger, r: Request) -> *mut c_void {
    let fail = |logger: Logger, msg: String| {
        logger.error(&format!("{}: {msg}", r.func));
        std::ptr::null_mut()
    };
    let interface = match r.interface {
        Ok(i) => i,
        Err(why) => return fail(logger, why),
    };
    let name = match r.name.map(|n| n.to_string_lossy().into_owned()) {
        Some(n) if !n.trim().is_empty() => n,
        _ => return fail(logger, "instanceName is NULL or empty".into()),
    };
    let guid = match r.token.0 {
        Some(g) => g.to_string_lossy().into_owned(),
        None => return fail(logger, format!("{} is NULL", r.token.1)),
    };
    let resource_dir = match r.resources {
        Ok(d) => d,
        Err(e) => return fail(logger, e),
    };
    let ctx = InstantiateContext {
        instance_name: name,
        guid,
        resource_dir,
        interface,
    };
    match Instance::<M>::new(ctx, interface, r.version, logger) {
        Ok(inst) => register(inst),
        Err((logger, msg)) => fail(logger, msg),
    }
}

pub(crate) fn panic_text(p: &(dyn std::any::Any + Send)) -> String {
    p.downcast_ref::<&str>()
        .map(|s| s.to_string())
        .or_else(|| p.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "unknown panic".into())
}

/// Runs `f` on the live instance `c` of `version`; logs failures with the function name and
/// returns the status. A panic puts the instance into the error state.
///
/// # Safety
/// `c` must be NULL or a pointer returned by [`register`] (checked against the registry).
pub(crate) unsafe fn with<M: FmuModel>(
    c: *mut c_void,
    version: FmiVersion,
    func: &str,
    f: impl FnOnce(&mut Instance<M>) -> Outcome,
) -> Status {
    if c.is_null() || !is_live(c, version) {
        // No instance means no logger to report through.
        return Status::Error;
    }
    // SAFETY: registered pointers come from Box::into_raw in register and are removed from
    // the registry before they are freed.
    let inst = unsafe { &mut *(c as *mut Instance<M>) };
    match catch_unwind(AssertUnwindSafe(|| f(&mut *inst))) {
        Ok(Ok(())) => match inst.take_model_warning() {
            Some(w) => {
                inst.logger
                    .log(Status::Warning, &format!("{func}: {}", w.message()));
                w.status()
            }
            None => Status::Ok,
        },
        Ok(Err(Error { status, message })) => {
            inst.logger.log(status, &format!("{func}: {message}"));
            status
        }
        Err(p) => {
            inst.enter_error();
            inst.logger.error(&format!(
                "{func}: internal error (panic): {}",
                panic_text(&*p)
            ));
            Status::Error
        }
    }
}

/// A slice from a C array; NULL is fine only when `n == 0`.
///
/// # Safety
/// `p` must point to `n` valid elements when not NULL.
pub(crate) unsafe fn slice<'a, T>(p: *const T, n: usize, what: &str) -> Outcome<&'a [T]> {
    if n == 0 {
        return Ok(&[]);
    }
    if p.is_null() {
        return Err(Error::new(format!("{what} is NULL but its length is {n}")));
    }
    if n > isize::MAX as usize / std::mem::size_of::<T>().max(1) {
        return Err(Error::new(format!("{what} length {n} is impossible")));
    }
    // SAFETY: the importer promises n valid elements.
    Ok(unsafe { std::slice::from_raw_parts(p, n) })
}

/// # Safety
/// `p` must point to `n` writable elements when not NULL.
pub(crate) unsafe fn slice_mut<'a, T>(p: *mut T, n: usize, what: &str) -> Outcome<&'a mut [T]> {
    if n == 0 {
        return Ok(&mut []);
    }
    if p.is_null() {
        return Err(Error::new(format!("{what} is NULL but its length is {n}")));
    }
    if n > isize::MAX as usize / std::mem::size_of::<T>().max(1) {
        return Err(Error::new(format!("{what} length {n} is impossible")));
    }
    // SAFETY: the importer promises n writable elements.
    Ok(unsafe { std::slice::from_raw_parts_mut(p, n) })
}

/// # Safety
/// `s` must be NULL or a NUL-terminated string.
pub(crate) unsafe fn cstr<'a>(s: *const c_char) -> Option<&'a CStr> {
    // SAFETY: checked for NULL; the importer promises NUL termination.
    (!s.is_null()).then(|| unsafe { CStr::from_ptr(s) })
}

/// The FMU state functions, the same in FMI 2.0 and 3.0 (`fmi2FMUstate` and `fmi3FMUState`
/// are both `void*`): a state is a boxed [`Snapshot`] registered with its instance.
pub(crate) mod fmu_state {
    use super::{slice, slice_mut};
    use crate::instance::{Error, Instance, Outcome};
    use crate::snapshot::Snapshot;
    use crate::FmuModel;
    use std::ffi::c_void;

    /// # Safety
    /// `state` must be NULL or point to a writable state handle.
    pub(crate) unsafe fn get<M: FmuModel>(i: &mut Instance<M>, state: *mut *mut c_void) -> Outcome {
        if state.is_null() {
            return Err(Error::new("FMUstate pointer is NULL"));
        }
        // SAFETY: checked for NULL; registered states are boxed snapshots.
        unsafe {
            let existing = *state;
            if existing.is_null() {
                let new = i.get_state(None)?.expect("new state");
                *state = i.adopt_state(new) as *mut c_void;
            } else if i.owns_state(existing as usize) {
                i.get_state(Some(&mut *(existing as *mut Snapshot)))?;
            } else {
                return Err(Error::new(
                    "*FMUstate is neither NULL nor a state of this instance",
                ));
            }
        }
        Ok(())
    }

    pub(crate) fn set<M: FmuModel>(i: &mut Instance<M>, state: *mut c_void) -> Outcome {
        if state.is_null() || !i.owns_state(state as usize) {
            return Err(Error::new(
                "FMUstate is NULL or was not created by this instance",
            ));
        }
        // SAFETY: registered states are boxed snapshots owned by this instance.
        let s = unsafe { (*(state as *const Snapshot)).clone() };
        i.set_state(&s)
    }

    /// # Safety
    /// `state` must be NULL or point to a writable state handle.
    pub(crate) unsafe fn free<M: FmuModel>(
        i: &mut Instance<M>,
        state: *mut *mut c_void,
    ) -> Outcome {
        // SAFETY: checked for NULL before each dereference.
        unsafe {
            if state.is_null() || (*state).is_null() {
                return Ok(()); // the standard: a NULL state is ignored
            }
            if !i.release_state(*state as usize) {
                return Err(Error::new("FMUstate was not created by this instance"));
            }
            drop(Box::from_raw(*state as *mut Snapshot));
            *state = std::ptr::null_mut();
        }
        Ok(())
    }

    /// # Safety
    /// `size` must be NULL or writable.
    pub(crate) unsafe fn size<M: FmuModel>(
        i: &mut Instance<M>,
        state: *mut c_void,
        size: *mut usize,
    ) -> Outcome {
        if size.is_null() || state.is_null() || !i.owns_state(state as usize) {
            return Err(Error::new(
                "size is NULL, or FMUstate is NULL or not of this instance",
            ));
        }
        // SAFETY: checked; registered states are boxed snapshots.
        unsafe { *size = i.serialize(&*(state as *const Snapshot))?.len() };
        Ok(())
    }

    /// # Safety
    /// `out` must point to `size` writable bytes when not NULL.
    pub(crate) unsafe fn serialize<M: FmuModel>(
        i: &mut Instance<M>,
        state: *mut c_void,
        out: *mut u8,
        size: usize,
    ) -> Outcome {
        if state.is_null() || !i.owns_state(state as usize) {
            return Err(Error::new(
                "FMUstate is NULL or was not created by this instance",
            ));
        }
        // SAFETY: checked; registered states are boxed snapshots.
        let bytes = i.serialize(unsafe { &*(state as *const Snapshot) })?;
        if size < bytes.len() {
            return Err(Error::new(format!(
                "buffer of {size} bytes is smaller than the {} needed",
                bytes.len()
            )));
        }
        // SAFETY: the importer promises `size` >= bytes.len() writable bytes.
        let buf = unsafe { slice_mut(out, bytes.len(), "serializedState[]")? };
        buf.copy_from_slice(&bytes);
        Ok(())
    }

    /// # Safety
    /// `bytes` must point to `size` bytes when not NULL; `state` NULL or writable.
    pub(crate) unsafe fn deserialize<M: FmuModel>(
        i: &mut Instance<M>,
        bytes: *const u8,
        size: usize,
        state: *mut *mut c_void,
    ) -> Outcome {
        if state.is_null() {
            return Err(Error::new("FMUstate pointer is NULL"));
        }
        // SAFETY: the importer's promises; checked for NULL.
        unsafe {
            let data = slice(bytes, size, "serializedState[]")?;
            let snap = i.deserialize(data)?;
            let existing = *state;
            if existing.is_null() {
                *state = i.adopt_state(Box::new(snap)) as *mut c_void;
            } else if i.owns_state(existing as usize) {
                *(existing as *mut Snapshot) = snap;
            } else {
                return Err(Error::new(
                    "*FMUstate is neither NULL nor a state of this instance",
                ));
            }
        }
        Ok(())
    }
}
