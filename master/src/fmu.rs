//! Loading an FMI 2.0 or FMI 3.0 FMU (a `.fmu` archive or an unpacked folder) and driving one
//! instance of it, Co-Simulation or Model Exchange. The C functions come from `fmi-sys`'s
//! libloading bindings (the fmi-rs project); the `fmi` crate's importer is not used because
//! its schema parsers reject schema-valid files (per-variable `<Annotations>` in FMI 2.0,
//! `Float64` units in FMI 3.0; docs/master.md). [`Instance`] offers one set of calls for both
//! versions: the version-specific part is which C function each one calls.

use crate::error::{Error, Result, Status};
use crate::log::{drain, Message};
use crate::temp::TempDir;
use fmi_sys::fmi2 as sys;
use fmi_sys::fmi3 as sys3;
use model_description::read::ModelInfo;
use model_description::FmiVersion;
use std::ffi::{c_void, CString};
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// The loaded shared library, with the function table of its FMI version (one per FMU,
/// behind an `Arc`: the size difference of the two tables does not matter).
#[allow(clippy::large_enum_variant)]
enum Binding {
    Fmi2(sys::Fmi2Binding),
    Fmi3(sys3::Fmi3Binding),
}

/// An FMU on disk: its model description and its loaded shared library.
pub struct Fmu {
    pub path: PathBuf,
    pub info: ModelInfo,
    /// The name of the binary: the Co-Simulation model identifier, else Model Exchange's.
    pub model_identifier: String,
    dir: PathBuf,
    _temp: Option<TempDir>,
    binding: Arc<Binding>,
}

/// The largest model description read (a bigger one is not an FMU's).
const MAX_MODEL_DESCRIPTION: u64 = 64 << 20;

/// An unpacked FMU at `dir` (shown as `shown` in messages): its model description, read, and
/// this platform's binary, a regular file inside `dir` (a link out of it is refused). What is
/// checked before a cache keeps an entry, and before any code is loaded.
pub(crate) fn check_unpacked(dir: &Path, shown: &Path) -> Result<(ModelInfo, String, PathBuf)> {
    let xml_path = dir.join("modelDescription.xml");
    let xml = crate::archive::read_text(&xml_path, "model description", MAX_MODEL_DESCRIPTION)
        .map_err(|e| e.context(shown.display().to_string()))?;
    let info = ModelInfo::parse(&xml).map_err(|source| Error::ModelDescription {
        path: shown.to_path_buf(),
        source,
    })?;
    // One binary serves both interfaces in the FMUs this master runs (checked when a Model
    // Exchange instance is made): the Co-Simulation one, else the Model Exchange one. The
    // reader has checked that it is a C identifier, so the path below stays in the folder.
    let model_identifier = info
        .co_simulation
        .as_ref()
        .or(info.model_exchange.as_ref())
        .map(|i| i.model_identifier.clone())
        .ok_or(format!(
            "{}: the model description declares neither Co-Simulation nor Model Exchange",
            shown.display()
        ))?;
    let (folder, ext) = crate::archive::platform_binary(info.fmi_version);
    let lib = dir
        .join("binaries")
        .join(folder)
        .join(format!("{model_identifier}.{ext}"));
    if !lib.exists() {
        return Err(format!(
            "{}: no binary for this platform (binaries/{folder}/{model_identifier}.{ext} is \
             missing)",
            shown.display()
        )
        .into());
    }
    crate::archive::regular_file(&lib, "FMU binary")?;
    let inside = match (dir.canonicalize(), lib.canonicalize()) {
        (Ok(d), Ok(l)) => l.starts_with(d),
        _ => false,
    };
    if !inside {
        return Err(format!(
            "{}: its binary {} resolves outside the FMU",
            shown.display(),
            lib.display()
        )
        .into());
    }
    Ok((info, model_identifier, lib))
}

/// A clear error naming the functions the library lacks (checked at load, so that a missing
/// symbol is an error, not a panic in the bindings), from `(name, present)` pairs.
fn require_symbols(present: &[(&str, bool)], path: &Path) -> Result<()> {
    let missing: Vec<&str> = present
        .iter()
        .filter(|(_, ok)| !ok)
        .map(|(n, _)| *n)
        .collect();
    if missing.is_empty() {
        Ok(())
    } else {
        Err(format!("{} does not export {}", path.display(), missing.join(", ")).into())
    }
}

/// `[(name, present)]` for each of the binding's functions `names`.
macro_rules! symbols {
    ($b:expr; $($name:ident),+ $(,)?) => {
        [$((stringify!($name), $b.$name.is_ok())),+]
    };
}

/// The FMI 2.0 functions the master calls.
fn check_symbols(b: &sys::Fmi2Binding, path: &Path) -> Result<()> {
    let present = symbols!(b;
        fmi2Instantiate, fmi2FreeInstance, fmi2SetupExperiment, fmi2EnterInitializationMode,
        fmi2ExitInitializationMode, fmi2Terminate, fmi2GetReal, fmi2SetReal, fmi2GetInteger,
        fmi2SetInteger, fmi2GetBoolean, fmi2SetBoolean, fmi2DoStep,
    );
    require_symbols(&present, path)
}

/// The FMI 3.0 functions the master calls.
fn check_symbols3(b: &sys3::Fmi3Binding, path: &Path) -> Result<()> {
    let present = symbols!(b;
        fmi3InstantiateCoSimulation, fmi3FreeInstance, fmi3EnterInitializationMode,
        fmi3ExitInitializationMode, fmi3Terminate, fmi3Reset, fmi3GetFloat64, fmi3SetFloat64,
        fmi3GetInt32, fmi3SetInt32, fmi3GetBoolean, fmi3SetBoolean, fmi3DoStep,
    );
    require_symbols(&present, path)
}

impl Fmu {
    /// The number of continuous states (Model Exchange).
    pub fn state_count(&self) -> usize {
        self.info.states().len()
    }

    /// Loads an `.fmu` archive or an unpacked FMU folder.
    pub fn load(path: &Path) -> Result<Fmu> {
        Self::load_from(path, true)
    }

    /// [`Fmu::load`]; `remember`: index the archive's path in the cache (false for archives
    /// at temporary paths, such as inside an unpacked `.ssp`).
    pub(crate) fn load_from(path: &Path, remember: bool) -> Result<Fmu> {
        if !path.exists() {
            return Err(format!("FMU {} does not exist", path.display()).into());
        }
        let (dir, temp) = if path.is_dir() {
            (path.to_path_buf(), None)
        } else if let Some(root) = crate::cache::root() {
            let check = |d: &Path| check_unpacked(d, path).map(|_| ());
            (
                crate::cache::unpacked_in(&root, path, remember, check)?,
                None,
            )
        } else {
            let t = TempDir::new("flexarm-fmu-")?;
            crate::archive::unpack_fmu(path, t.path())?;
            (t.path().to_path_buf(), Some(t))
        };
        Self::from_dir(path, dir, temp)
    }

    /// The FMU `member` of the `.ssp` `archive` (shown as `shown`), unpacked through the cache
    /// without copying it out of the archive first.
    pub(crate) fn load_member(archive: &Path, member: &str, shown: &Path) -> Result<Fmu> {
        let root = crate::cache::root()
            .ok_or("an FMU left inside its bundle needs the unpack cache (FLEXARM_CACHE_DIR)")?;
        let check = |d: &Path| check_unpacked(d, shown).map(|_| ());
        let dir = crate::cache::unpacked_member(&root, archive, member, check)?;
        Self::from_dir(shown, dir, None)
    }

    /// The FMU unpacked at `dir` (from `path`), checked and its binary loaded; `temp` is
    /// the folder to remove with it.
    fn from_dir(path: &Path, dir: PathBuf, temp: Option<TempDir>) -> Result<Fmu> {
        let (info, model_identifier, lib) = check_unpacked(&dir, path)?;
        let load_error = |e: &dyn std::fmt::Display| {
            format!("{}: cannot load {}: {e}", path.display(), lib.display())
        };
        let binding = match info.fmi_version {
            // SAFETY (both): loading a shared library runs its initialisers; an FMU is
            // trusted code by the nature of FMI, once checked to be the binary inside this
            // FMU (check_unpacked).
            FmiVersion::Fmi2 => {
                let b = unsafe { sys::Fmi2Binding::new(&lib) }.map_err(|e| load_error(&e))?;
                check_symbols(&b, &lib)?;
                Binding::Fmi2(b)
            }
            FmiVersion::Fmi3 => {
                let b = unsafe { sys3::Fmi3Binding::new(&lib) }.map_err(|e| load_error(&e))?;
                check_symbols3(&b, &lib)?;
                Binding::Fmi3(b)
            }
        };
        Ok(Fmu {
            path: path.to_path_buf(),
            info,
            model_identifier,
            dir,
            _temp: temp,
            binding: Arc::new(binding),
        })
    }

    /// FMI 3.0's resource path: the resources folder with a trailing separator.
    fn resource_path(&self) -> String {
        let abs = std::fs::canonicalize(self.dir.join("resources"))
            .unwrap_or_else(|_| self.dir.join("resources"));
        let mut p = abs.to_string_lossy().into_owned();
        p.push(std::path::MAIN_SEPARATOR);
        p
    }

    /// `file:` URI of the FMU's resources folder.
    fn resource_uri(&self) -> String {
        let abs = std::fs::canonicalize(self.dir.join("resources"))
            .unwrap_or_else(|_| self.dir.join("resources"));
        let mut uri = String::from("file://");
        for b in abs.to_string_lossy().bytes() {
            match b {
                b'A'..=b'Z' | b'a'..=b'z' | b'0'..=b'9' | b'/' | b'-' | b'_' | b'.' | b'~' => {
                    uri.push(b as char)
                }
                _ => uri.push_str(&format!("%{b:02X}")),
            }
        }
        uri
    }

    /// A Co-Simulation instance.
    pub fn instantiate(&self, name: &str, logging_on: bool) -> Result<Instance> {
        if self.info.co_simulation.is_none() {
            return Err(format!(
                "{} does not implement Co-Simulation (no <CoSimulation> in its model \
                 description): run it with --coupling continuous",
                self.path.display()
            )
            .into());
        }
        self.instantiate_as(name, logging_on, false)
    }

    /// A Model Exchange instance (the FMU's ME binary must be its CS binary, as in every FMU
    /// that serves both from one library).
    pub fn instantiate_model_exchange(&self, name: &str, logging_on: bool) -> Result<Instance> {
        let me = self.info.model_exchange.as_ref().ok_or(format!(
            "{} does not implement Model Exchange (no <ModelExchange> in its model description)",
            self.path.display()
        ))?;
        if me.model_identifier != self.model_identifier {
            return Err(format!(
                "{}: its Model Exchange binary ({}) is not its Co-Simulation binary ({}); \
                 such FMUs run with Co-Simulation coupling only",
                self.path.display(),
                me.model_identifier,
                self.model_identifier
            )
            .into());
        }
        self.instantiate_as(name, logging_on, true)
    }

    fn instantiate_as(
        &self,
        name: &str,
        logging_on: bool,
        model_exchange: bool,
    ) -> Result<Instance> {
        let cname =
            CString::new(name).map_err(|_| format!("instance name '{name}' contains NUL"))?;
        crate::log::clear(name);
        let guid =
            CString::new(self.info.guid.as_str()).map_err(|_| "GUID contains NUL".to_string())?;
        let mut callbacks = None;
        let c = match &*self.binding {
            Binding::Fmi2(b) => {
                let cb = Box::new(sys::fmi2CallbackFunctions {
                    logger: Some(crate::logger::fmi2),
                    allocateMemory: Some(alloc),
                    freeMemory: Some(free),
                    stepFinished: None,
                    // The logger's environment is the instance name (kept in the instance):
                    // messages are filed under the name this master gave, whatever name the
                    // FMU passes.
                    componentEnvironment: cname.as_ptr() as *mut c_void,
                });
                let res = CString::new(self.resource_uri())
                    .map_err(|_| "resource path contains NUL".to_string())?;
                // SAFETY: all pointers are valid NUL-terminated strings and a callback struct
                // that lives as long as the instance (it is moved into it).
                let c = unsafe {
                    b.fmi2Instantiate(
                        cname.as_ptr(),
                        if model_exchange {
                            sys::fmi2Type_fmi2ModelExchange
                        } else {
                            sys::fmi2Type_fmi2CoSimulation
                        },
                        guid.as_ptr(),
                        res.as_ptr(),
                        &*cb,
                        0,
                        i32::from(logging_on),
                    )
                };
                callbacks = Some(cb);
                c
            }
            Binding::Fmi3(b) => {
                let res = CString::new(self.resource_path())
                    .map_err(|_| "resource path contains NUL".to_string())?;
                // The logger's environment is the instance name (kept in the instance).
                let env = cname.as_ptr() as *mut c_void;
                // SAFETY: valid NUL-terminated strings that outlive the call, the name for
                // as long as the instance; no intermediate variables.
                unsafe {
                    if model_exchange {
                        b.fmi3InstantiateModelExchange(
                            cname.as_ptr(),
                            guid.as_ptr(),
                            res.as_ptr(),
                            false,
                            logging_on,
                            env,
                            Some(crate::logger::fmi3),
                        )
                    } else {
                        b.fmi3InstantiateCoSimulation(
                            cname.as_ptr(),
                            guid.as_ptr(),
                            res.as_ptr(),
                            false,
                            logging_on,
                            false,
                            false,
                            std::ptr::null(),
                            0,
                            env,
                            Some(crate::logger::fmi3),
                            None,
                        )
                    }
                }
            }
        };
        if c.is_null() {
            let func = match (&*self.binding, model_exchange) {
                (Binding::Fmi2(_), _) => "fmi2Instantiate",
                (Binding::Fmi3(_), false) => "fmi3InstantiateCoSimulation",
                (Binding::Fmi3(_), true) => "fmi3InstantiateModelExchange",
            };
            return Err(format!(
                "{func} of {name} ({}) failed{}",
                self.path.display(),
                log_tail(name)
            )
            .into());
        }
        Ok(Instance {
            c,
            name: name.to_string(),
            _name: cname,
            binding: self.binding.clone(),
            _callbacks: callbacks,
            experiment: (0.0, None),
            booleans: Vec::new(),
        })
    }
}

unsafe extern "C" fn alloc(n: usize, size: usize) -> *mut std::ffi::c_void {
    // SAFETY: calloc is the allocator FMI 2.0 expects behind allocateMemory.
    unsafe { libc_calloc(n, size) }
}

unsafe extern "C" fn free(p: *mut std::ffi::c_void) {
    // SAFETY: p comes from alloc above (calloc) or is NULL.
    unsafe { libc_free(p) }
}

extern "C" {
    #[link_name = "calloc"]
    fn libc_calloc(n: usize, size: usize) -> *mut std::ffi::c_void;
    #[link_name = "free"]
    fn libc_free(p: *mut std::ffi::c_void);
}

/// The messages an instance logged recently, for error reports.
pub fn log_tail(instance: &str) -> String {
    let msgs: Vec<Message> = drain(instance);
    if msgs.is_empty() {
        String::new()
    } else {
        let lines: Vec<String> = msgs
            .iter()
            .rev()
            .take(10)
            .rev()
            .map(|m| format!("\n    [{}] {}", m.level, m.text))
            .collect();
        format!("; its log:{}", lines.concat())
    }
}

/// How a communication step ended.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Step {
    Done,
    /// The FMU asked to end the simulation; it reached `at`.
    Terminated {
        at: f64,
    },
}

/// What one round of the event iteration tells the master.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct EventInfo {
    pub new_discrete_states_needed: bool,
    pub terminate_simulation: bool,
    pub values_of_continuous_states_changed: bool,
    pub next_event_time: Option<f64>,
}

/// One running FMU instance.
pub struct Instance {
    c: *mut c_void,
    pub name: String,
    _name: CString,
    binding: Arc<Binding>,
    /// FMI 2.0's callbacks, which must live as long as the instance.
    _callbacks: Option<Box<sys::fmi2CallbackFunctions>>,
    /// Start and stop time: FMI 3.0 takes them at fmi3EnterInitializationMode.
    experiment: (f64, Option<f64>),
    /// FMI 3.0's `bool` values of a Boolean get or set (FMI 2.0 passes `i32`s as they are),
    /// kept so that a call allocates only when it passes more values than any before.
    booleans: Vec<bool>,
}

// SAFETY: an FMI instance may be used from any thread as long as calls are not concurrent
// (the standard's rule); `Instance` is only ever used through `&mut`.
unsafe impl Send for Instance {}

/// Which product of the Jacobian [`Instance::derivative`] computes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Sweep {
    /// `out = J seed`: the seed over the knowns, the result over the unknowns.
    Forward,
    /// `out = J' seed`: the seed over the unknowns, the result over the knowns.
    Adjoint,
}

/// Calls the FMI 2.0 or the FMI 3.0 function of the instance's binding and checks the
/// status. Both arms are unsafe C calls with the instance's live pointer and arguments that
/// satisfy the function's contract (slices passed with their own lengths).
macro_rules! call {
    ($self:ident, $name2:expr => |$b2:ident| $e2:expr, $name3:expr => |$b3:ident| $e3:expr) => {{
        match &*$self.binding {
            // SAFETY: see the macro's documentation.
            Binding::Fmi2($b2) => {
                let s = unsafe { $e2 };
                $self.check($name2, s)
            }
            // SAFETY: see the macro's documentation.
            Binding::Fmi3($b3) => {
                let s = unsafe { $e3 };
                $self.check($name3, s)
            }
        }
    }};
}

/// A typed getter and setter whose FMI 2.0 and 3.0 functions differ only in 3.0's trailing
/// value count (Booleans differ in type as well and are written out).
macro_rules! typed_io {
    ($($get:ident, $set:ident: $t:ty => $g2:ident, $s2:ident, $g3:ident, $s3:ident;)*) => {$(
        pub fn $set(&mut self, vrs: &[u32], values: &[$t]) -> Result<()> {
            let n = vrs.len().min(values.len());
            call!(self,
                stringify!($s2) => |b| b.$s2(self.c, vrs.as_ptr(), n, values.as_ptr()),
                stringify!($s3) => |b| b.$s3(self.c, vrs.as_ptr(), n, values.as_ptr(), n))
        }

        pub fn $get(&mut self, vrs: &[u32], out: &mut [$t]) -> Result<()> {
            let n = vrs.len().min(out.len());
            call!(self,
                stringify!($g2) => |b| b.$g2(self.c, vrs.as_ptr(), n, out.as_mut_ptr()),
                stringify!($g3) => |b| b.$g3(self.c, vrs.as_ptr(), n, out.as_mut_ptr(), n))
        }
    )*};
}

impl Instance {
    pub fn fmi_version(&self) -> FmiVersion {
        match &*self.binding {
            Binding::Fmi2(_) => FmiVersion::Fmi2,
            Binding::Fmi3(_) => FmiVersion::Fmi3,
        }
    }

    /// OK and Warning pass; anything else is an error with the instance's recent log. The
    /// status numbers are the same in FMI 2.0 and 3.0 (3.0 has no Pending).
    fn check(&self, what: &str, status: u32) -> Result<()> {
        match Status::from_code(status) {
            None => Ok(()),
            Some(status) => Err(Error::Call {
                function: what.to_string(),
                instance: self.name.clone(),
                status,
                prefix: self.fmi_version().prefix(),
                log: log_tail(&self.name),
            }),
        }
    }

    /// `fmi2SetupExperiment`; with FMI 3.0 the times are kept for fmi3EnterInitializationMode.
    pub fn setup(&mut self, start: f64, stop: Option<f64>) -> Result<()> {
        self.experiment = (start, stop);
        match &*self.binding {
            Binding::Fmi2(b) => {
                // SAFETY: c is a live component of this binding.
                let s = unsafe {
                    b.fmi2SetupExperiment(
                        self.c,
                        0,
                        0.0,
                        start,
                        i32::from(stop.is_some()),
                        stop.unwrap_or(0.0),
                    )
                };
                self.check("fmi2SetupExperiment", s)
            }
            Binding::Fmi3(_) => Ok(()),
        }
    }

    pub fn enter_initialization(&mut self) -> Result<()> {
        let (start, stop) = self.experiment;
        call!(self,
            "fmi2EnterInitializationMode" => |b| b.fmi2EnterInitializationMode(self.c),
            "fmi3EnterInitializationMode" => |b| b.fmi3EnterInitializationMode(
                self.c, false, 0.0, start, stop.is_some(), stop.unwrap_or(0.0)))
    }

    pub fn exit_initialization(&mut self) -> Result<()> {
        call!(self,
            "fmi2ExitInitializationMode" => |b| b.fmi2ExitInitializationMode(self.c),
            "fmi3ExitInitializationMode" => |b| b.fmi3ExitInitializationMode(self.c))
    }

    typed_io! {
        get_real, set_real: f64 => fmi2GetReal, fmi2SetReal, fmi3GetFloat64, fmi3SetFloat64;
        get_integer, set_integer: i32 => fmi2GetInteger, fmi2SetInteger, fmi3GetInt32, fmi3SetInt32;
    }

    /// Booleans as FMI 2.0's `int`s (FMI 3.0's `bool`s converted here).
    pub fn set_boolean(&mut self, vrs: &[u32], values: &[i32]) -> Result<()> {
        let n = vrs.len().min(values.len());
        let mut bools = std::mem::take(&mut self.booleans);
        if self.fmi_version() == FmiVersion::Fmi3 {
            bools.clear();
            bools.extend(values[..n].iter().map(|v| *v != 0));
        }
        let r = call!(self,
            "fmi2SetBoolean" => |b| b.fmi2SetBoolean(self.c, vrs.as_ptr(), n, values.as_ptr()),
            "fmi3SetBoolean" => |b| b.fmi3SetBoolean(self.c, vrs.as_ptr(), n, bools.as_ptr(), n));
        self.booleans = bools;
        r
    }

    pub fn get_boolean(&mut self, vrs: &[u32], out: &mut [i32]) -> Result<()> {
        let n = vrs.len().min(out.len());
        let mut bools = std::mem::take(&mut self.booleans);
        if self.fmi_version() == FmiVersion::Fmi3 {
            bools.clear();
            bools.resize(n, false);
        }
        let r = call!(self,
            "fmi2GetBoolean" => |b| b.fmi2GetBoolean(self.c, vrs.as_ptr(), n, out.as_mut_ptr()),
            "fmi3GetBoolean" => |b| b.fmi3GetBoolean(self.c, vrs.as_ptr(), n, bools.as_mut_ptr(), n));
        if r.is_ok() && self.fmi_version() == FmiVersion::Fmi3 {
            for (o, b) in out.iter_mut().zip(&bools) {
                *o = i32::from(*b);
            }
        }
        self.booleans = bools;
        r
    }

    /// Sets the variable `var` of this FMU to `v` by its type (a Real takes an integer too).
    pub fn set_value(
        &mut self,
        var: &model_description::read::Variable,
        v: &crate::ParamValue,
    ) -> Result<()> {
        use crate::ParamValue;
        use model_description::BaseType;
        let vr = [var.value_reference];
        match (var.base_type, v) {
            (Some(BaseType::Real), ParamValue::Real(x)) => self.set_real(&vr, &[*x]),
            (Some(BaseType::Real), ParamValue::Integer(i)) => self.set_real(&vr, &[f64::from(*i)]),
            (Some(BaseType::Integer), ParamValue::Integer(i)) => self.set_integer(&vr, &[*i]),
            (Some(BaseType::Boolean), ParamValue::Boolean(b)) => {
                self.set_boolean(&vr, &[i32::from(*b)])
            }
            (_, v) => Err(format!(
                "{}.{}: cannot set a {} variable to {v:?}",
                self.name, var.name, var.type_name
            )
            .into()),
        }
    }

    /// One communication step from `t` by `h`: [`Step::Done`], or [`Step::Terminated`] at the
    /// time the FMU reached when it asks to end the simulation (FMI 2.0: `fmi2Discard` and then
    /// `fmi2Terminated` true; FMI 3.0: `terminateSimulation`, or an early return).
    pub fn do_step(&mut self, t: f64, h: f64) -> Result<Step> {
        let (mut event, mut terminate, mut early, mut last) = (false, false, false, 0.0);
        let r = call!(self,
            "fmi2DoStep" => |b| b.fmi2DoStep(self.c, t, h, 1),
            "fmi3DoStep" => |b| b.fmi3DoStep(self.c, t, h, true, &mut event, &mut terminate, &mut early, &mut last));
        // The context is formatted only on failure: this runs every step.
        let r = r.map_err(|mut e| {
            if let Error::Call { function, .. } = &mut e {
                function.push_str(&format!("(t = {t}, h = {h})"));
            }
            e
        });
        match self.fmi_version() {
            FmiVersion::Fmi2 => match r {
                Ok(()) => Ok(Step::Done),
                Err(e) if e.status() == Some(Status::Discard) => match self.fmi2_terminated()? {
                    Some(at) => Ok(Step::Terminated { at }),
                    None => Err(e),
                },
                Err(e) => Err(e),
            },
            FmiVersion::Fmi3 => {
                r?;
                if terminate || early {
                    Ok(Step::Terminated { at: last })
                } else {
                    Ok(Step::Done)
                }
            }
        }
    }

    /// After a Discarded FMI 2.0 step: the time reached, if the FMU asks to terminate.
    fn fmi2_terminated(&mut self) -> Result<Option<f64>> {
        let Binding::Fmi2(b) = &*self.binding else {
            return Ok(None);
        };
        let (mut stop, mut last) = (0, 0.0);
        // SAFETY: c is a live component of this binding; the out-pointers are valid.
        let s = unsafe {
            b.fmi2GetBooleanStatus(self.c, sys::fmi2StatusKind_fmi2Terminated, &mut stop)
        };
        if Status::from_code(s).is_some() || stop == 0 {
            return Ok(None);
        }
        // SAFETY: as above.
        let s = unsafe {
            b.fmi2GetRealStatus(
                self.c,
                sys::fmi2StatusKind_fmi2LastSuccessfulTime,
                &mut last,
            )
        };
        self.check("fmi2GetRealStatus", s)?;
        Ok(Some(last))
    }

    /// Exact partial derivatives, `J` the Jacobian of `unknowns` over `knowns`: `out = J seed`
    /// ([`Sweep::Forward`], `fmi2GetDirectionalDerivative`, `fmi3GetDirectionalDerivative`) or
    /// `out = J' seed` ([`Sweep::Adjoint`], `fmi3GetAdjointDerivative`; FMI 2.0 has none). An
    /// FMU that does not export the function gets a clear error.
    pub fn derivative(
        &mut self,
        sweep: Sweep,
        (unknowns, knowns): (&[u32], &[u32]),
        seed: &[f64],
        out: &mut [f64],
    ) -> Result<()> {
        let (nu, nk) = (unknowns.len(), knowns.len());
        let (want_seed, want_out, function) = match sweep {
            Sweep::Forward => (nk, nu, "directional derivative"),
            Sweep::Adjoint => (nu, nk, "adjoint derivative"),
        };
        if seed.len() != want_seed || out.len() != want_out {
            return Err(
                format!("{function}: {want_seed} seeds and {want_out} results wanted").into(),
            );
        }
        let missing = || Err(format!("{} exports no {function} function", self.name).into());
        let (u, k, s, o) = (
            unknowns.as_ptr(),
            knowns.as_ptr(),
            seed.as_ptr(),
            out.as_mut_ptr(),
        );
        match sweep {
            Sweep::Forward => {
                let present = match &*self.binding {
                    Binding::Fmi2(b) => b.fmi2GetDirectionalDerivative.is_ok(),
                    Binding::Fmi3(b) => b.fmi3GetDirectionalDerivative.is_ok(),
                };
                if !present {
                    return missing();
                }
                call!(self,
                    "fmi2GetDirectionalDerivative" => |b| b.fmi2GetDirectionalDerivative(self.c, u, nu, k, nk, s, o),
                    "fmi3GetDirectionalDerivative" => |b| b.fmi3GetDirectionalDerivative(self.c, u, nu, k, nk, s, nk, o, nu))
            }
            Sweep::Adjoint => {
                let Binding::Fmi3(b) = &*self.binding else {
                    return Err("FMI 2.0 has no adjoint derivatives".into());
                };
                if b.fmi3GetAdjointDerivative.is_err() {
                    return missing();
                }
                // SAFETY: c is a live instance of this binding; the pointers are the slices
                // of the lengths passed.
                let status =
                    unsafe { b.fmi3GetAdjointDerivative(self.c, u, nu, k, nk, s, nu, o, nk) };
                self.check("fmi3GetAdjointDerivative", status)
            }
        }
    }

    pub fn reset(&mut self) -> Result<()> {
        crate::log::clear(&self.name);
        call!(self,
            "fmi2Reset" => |b| b.fmi2Reset(self.c),
            "fmi3Reset" => |b| b.fmi3Reset(self.c))
    }

    // --- Model Exchange ---

    pub fn set_time(&mut self, t: f64) -> Result<()> {
        call!(self,
            "fmi2SetTime" => |b| b.fmi2SetTime(self.c, t),
            "fmi3SetTime" => |b| b.fmi3SetTime(self.c, t))
    }

    pub fn set_continuous_states(&mut self, x: &[f64]) -> Result<()> {
        call!(self,
            "fmi2SetContinuousStates" => |b| b.fmi2SetContinuousStates(self.c, x.as_ptr(), x.len()),
            "fmi3SetContinuousStates" => |b| b.fmi3SetContinuousStates(self.c, x.as_ptr(), x.len()))
    }

    pub fn get_continuous_states(&mut self, x: &mut [f64]) -> Result<()> {
        call!(self,
            "fmi2GetContinuousStates" => |b| b.fmi2GetContinuousStates(self.c, x.as_mut_ptr(), x.len()),
            "fmi3GetContinuousStates" => |b| b.fmi3GetContinuousStates(self.c, x.as_mut_ptr(), x.len()))
    }

    pub fn get_derivatives(&mut self, dx: &mut [f64]) -> Result<()> {
        call!(self,
            "fmi2GetDerivatives" => |b| b.fmi2GetDerivatives(self.c, dx.as_mut_ptr(), dx.len()),
            "fmi3GetContinuousStateDerivatives" => |b| b.fmi3GetContinuousStateDerivatives(
                self.c, dx.as_mut_ptr(), dx.len()))
    }

    /// `fmi2NewDiscreteStates` / `fmi3UpdateDiscreteStates`: one round of the event iteration.
    pub fn new_discrete_states(&mut self) -> Result<EventInfo> {
        let mut info = sys::fmi2EventInfo {
            newDiscreteStatesNeeded: 0,
            terminateSimulation: 0,
            nominalsOfContinuousStatesChanged: 0,
            valuesOfContinuousStatesChanged: 0,
            nextEventTimeDefined: 0,
            nextEventTime: 0.0,
        };
        let mut f3 = [false; 5];
        let [a, b3, d, e, f] = &mut f3;
        let mut next = 0.0;
        call!(self,
            "fmi2NewDiscreteStates" => |b| b.fmi2NewDiscreteStates(self.c, &mut info),
            "fmi3UpdateDiscreteStates" => |b| b.fmi3UpdateDiscreteStates(self.c, a, b3, d, e, f, &mut next))?;
        let (needed, terminate, changed, timed, next) = match self.fmi_version() {
            FmiVersion::Fmi2 => (
                info.newDiscreteStatesNeeded != 0,
                info.terminateSimulation != 0,
                info.valuesOfContinuousStatesChanged != 0,
                info.nextEventTimeDefined != 0,
                info.nextEventTime,
            ),
            FmiVersion::Fmi3 => (f3[0], f3[1], f3[3], f3[4], next),
        };
        if timed && !next.is_finite() {
            return Err(format!("{} asks for a time event at t = {next}", self.name).into());
        }
        Ok(EventInfo {
            new_discrete_states_needed: needed,
            terminate_simulation: terminate,
            values_of_continuous_states_changed: changed,
            next_event_time: timed.then_some(next),
        })
    }

    pub fn enter_event_mode(&mut self) -> Result<()> {
        call!(self,
            "fmi2EnterEventMode" => |b| b.fmi2EnterEventMode(self.c),
            "fmi3EnterEventMode" => |b| b.fmi3EnterEventMode(self.c))
    }

    pub fn enter_continuous_time_mode(&mut self) -> Result<()> {
        call!(self,
            "fmi2EnterContinuousTimeMode" => |b| b.fmi2EnterContinuousTimeMode(self.c),
            "fmi3EnterContinuousTimeMode" => |b| b.fmi3EnterContinuousTimeMode(self.c))
    }

    /// `fmi2/3GetEventIndicators` into `z` (its length the FMU's number of indicators).
    pub fn get_event_indicators(&mut self, z: &mut [f64]) -> Result<()> {
        call!(self,
            "fmi2GetEventIndicators" => |b| b.fmi2GetEventIndicators(self.c, z.as_mut_ptr(), z.len()),
            "fmi3GetEventIndicators" => |b| b.fmi3GetEventIndicators(self.c, z.as_mut_ptr(), z.len()))
    }

    /// `fmi2/3CompletedIntegratorStep`: whether the FMU asks for an event (a step event) and
    /// whether it asks to end the simulation.
    pub fn completed_integrator_step(&mut self) -> Result<(bool, bool)> {
        let (mut event, mut stop) = (0, 0);
        let (mut event3, mut stop3) = (false, false);
        call!(self,
            "fmi2CompletedIntegratorStep" => |b| b.fmi2CompletedIntegratorStep(self.c, 1, &mut event, &mut stop),
            "fmi3CompletedIntegratorStep" => |b| b.fmi3CompletedIntegratorStep(self.c, true, &mut event3, &mut stop3))?;
        Ok((event != 0 || event3, stop != 0 || stop3))
    }

    pub fn terminate(&mut self) -> Result<()> {
        call!(self,
            "fmi2Terminate" => |b| b.fmi2Terminate(self.c),
            "fmi3Terminate" => |b| b.fmi3Terminate(self.c))
    }
}

impl Drop for Instance {
    fn drop(&mut self) {
        // SAFETY: c is live and freed exactly once, here.
        unsafe {
            match &*self.binding {
                Binding::Fmi2(b) => b.fmi2FreeInstance(self.c),
                Binding::Fmi3(b) => b.fmi3FreeInstance(self.c),
            }
        };
    }
}
