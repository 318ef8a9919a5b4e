//! Loading an FMI 2.0 Co-Simulation FMU (a `.fmu` archive or an unpacked folder) and driving
//! one instance of it. The C functions come from `fmi-sys`'s libloading bindings (the fmi-rs
//! project); the `fmi` crate's importer is not used because its schema parser rejects
//! schema-valid per-variable `<Annotations>` (docs/master.md).

use crate::log::{drain, Message};
use crate::model::ModelInfo;
use crate::temp::TempDir;
use fmi_sys::fmi2 as sys;
use std::ffi::CString;
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// An FMU on disk: its model description and its loaded shared library.
pub struct Fmu {
    pub path: PathBuf,
    pub info: ModelInfo,
    dir: PathBuf,
    _temp: Option<TempDir>,
    binding: Arc<sys::Fmi2Binding>,
}

/// Unpacks a zip archive (an `.fmu` or `.ssp`) into a new temporary folder.
pub(crate) fn unpack(archive: &Path, prefix: &str, what: &str) -> Result<TempDir, String> {
    let file = std::fs::File::open(archive)
        .map_err(|e| format!("cannot open {}: {e}", archive.display()))?;
    let mut zip = zip::ZipArchive::new(file)
        .map_err(|e| format!("{} is not a zip archive ({what}): {e}", archive.display()))?;
    let temp = TempDir::new(prefix)?;
    // zip's extract refuses entries that would escape the folder.
    zip.extract(temp.path())
        .map_err(|e| format!("cannot unpack {}: {e}", archive.display()))?;
    Ok(temp)
}

/// The C functions a Co-Simulation instance needs; checked at load so that a missing symbol
/// is a clear error, not a panic in the bindings.
fn check_symbols(b: &sys::Fmi2Binding, path: &Path) -> Result<(), String> {
    let missing: Vec<&str> = [
        ("fmi2Instantiate", b.fmi2Instantiate.is_ok()),
        ("fmi2FreeInstance", b.fmi2FreeInstance.is_ok()),
        ("fmi2SetupExperiment", b.fmi2SetupExperiment.is_ok()),
        (
            "fmi2EnterInitializationMode",
            b.fmi2EnterInitializationMode.is_ok(),
        ),
        (
            "fmi2ExitInitializationMode",
            b.fmi2ExitInitializationMode.is_ok(),
        ),
        ("fmi2Terminate", b.fmi2Terminate.is_ok()),
        ("fmi2GetReal", b.fmi2GetReal.is_ok()),
        ("fmi2SetReal", b.fmi2SetReal.is_ok()),
        ("fmi2GetInteger", b.fmi2GetInteger.is_ok()),
        ("fmi2SetInteger", b.fmi2SetInteger.is_ok()),
        ("fmi2GetBoolean", b.fmi2GetBoolean.is_ok()),
        ("fmi2SetBoolean", b.fmi2SetBoolean.is_ok()),
        ("fmi2DoStep", b.fmi2DoStep.is_ok()),
    ]
    .into_iter()
    .filter(|(_, ok)| !ok)
    .map(|(n, _)| n)
    .collect();
    if missing.is_empty() {
        Ok(())
    } else {
        Err(format!(
            "{} does not export {}",
            path.display(),
            missing.join(", ")
        ))
    }
}

impl Fmu {
    /// Loads an `.fmu` archive or an unpacked FMU folder.
    pub fn load(path: &Path) -> Result<Fmu, String> {
        if !path.exists() {
            return Err(format!("FMU {} does not exist", path.display()));
        }
        let (dir, temp) = if path.is_dir() {
            (path.to_path_buf(), None)
        } else if let Some(root) = crate::cache::root() {
            (crate::cache::unpacked_in(&root, path)?, None)
        } else {
            let t = unpack(path, "flexarm-fmu-", "an .fmu")?;
            (t.path().to_path_buf(), Some(t))
        };
        let xml_path = dir.join("modelDescription.xml");
        let xml = std::fs::read_to_string(&xml_path)
            .map_err(|e| format!("{}: cannot read modelDescription.xml: {e}", path.display()))?;
        let info = ModelInfo::parse(&xml).map_err(|e| format!("{}: {e}", path.display()))?;
        let lib = dir
            .join("binaries")
            .join("linux64")
            .join(format!("{}.so", info.model_identifier));
        if !lib.exists() {
            return Err(format!(
                "{}: no binary for this platform ({} is missing)",
                path.display(),
                lib.display()
            ));
        }
        // SAFETY: loading a shared library runs its initialisers; an FMU is trusted code by
        // the nature of FMI.
        let binding = unsafe { sys::Fmi2Binding::new(&lib) }
            .map_err(|e| format!("{}: cannot load {}: {e}", path.display(), lib.display()))?;
        check_symbols(&binding, &lib)?;
        Ok(Fmu {
            path: path.to_path_buf(),
            info,
            dir,
            _temp: temp,
            binding: Arc::new(binding),
        })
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
    pub fn instantiate(&self, name: &str, logging_on: bool) -> Result<Instance, String> {
        self.instantiate_as(name, logging_on, false)
    }

    /// A Model Exchange instance (the FMU's ME binary must be its CS binary, as in every FMU
    /// that serves both from one library).
    pub fn instantiate_model_exchange(
        &self,
        name: &str,
        logging_on: bool,
    ) -> Result<Instance, String> {
        let me = self.info.model_exchange.as_ref().ok_or(format!(
            "{} does not implement Model Exchange (no <ModelExchange> in its model description)",
            self.path.display()
        ))?;
        if me.model_identifier != self.info.model_identifier {
            return Err(format!(
                "{}: its Model Exchange binary ({}) is not its Co-Simulation binary ({}); \
                 such FMUs run with Co-Simulation coupling only",
                self.path.display(),
                me.model_identifier,
                self.info.model_identifier
            ));
        }
        self.instantiate_as(name, logging_on, true)
    }

    fn instantiate_as(
        &self,
        name: &str,
        logging_on: bool,
        model_exchange: bool,
    ) -> Result<Instance, String> {
        let callbacks = Box::new(sys::fmi2CallbackFunctions {
            logger: Some(fmi_sys::fmi2::logger::callback_logger_handler),
            allocateMemory: Some(alloc),
            freeMemory: Some(free),
            stepFinished: None,
            componentEnvironment: std::ptr::null_mut(),
        });
        let cname =
            CString::new(name).map_err(|_| format!("instance name '{name}' contains NUL"))?;
        let guid =
            CString::new(self.info.guid.as_str()).map_err(|_| "GUID contains NUL".to_string())?;
        let res = CString::new(self.resource_uri())
            .map_err(|_| "resource path contains NUL".to_string())?;
        // SAFETY: all pointers are valid NUL-terminated strings and a callback struct that
        // lives as long as the instance (it is moved into it).
        let c = unsafe {
            self.binding.fmi2Instantiate(
                cname.as_ptr(),
                if model_exchange {
                    sys::fmi2Type_fmi2ModelExchange
                } else {
                    sys::fmi2Type_fmi2CoSimulation
                },
                guid.as_ptr(),
                res.as_ptr(),
                &*callbacks,
                0,
                i32::from(logging_on),
            )
        };
        if c.is_null() {
            return Err(format!(
                "fmi2Instantiate of {name} ({}) failed{}",
                self.path.display(),
                log_tail(name)
            ));
        }
        Ok(Instance {
            c,
            name: name.to_string(),
            _name: cname,
            binding: self.binding.clone(),
            _callbacks: callbacks,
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

/// One running FMU instance.
pub struct Instance {
    c: sys::fmi2Component,
    pub name: String,
    _name: CString,
    binding: Arc<sys::Fmi2Binding>,
    _callbacks: Box<sys::fmi2CallbackFunctions>,
}

// SAFETY: an FMI 2.0 instance may be used from any thread as long as calls are not
// concurrent (the standard's rule); `Instance` is only ever used through `&mut`.
unsafe impl Send for Instance {}

impl Instance {
    fn check(&self, what: &str, status: sys::fmi2Status) -> Result<(), String> {
        match status {
            sys::fmi2Status_fmi2OK | sys::fmi2Status_fmi2Warning => Ok(()),
            s => {
                let name = match s {
                    sys::fmi2Status_fmi2Discard => "fmi2Discard",
                    sys::fmi2Status_fmi2Error => "fmi2Error",
                    sys::fmi2Status_fmi2Fatal => "fmi2Fatal",
                    sys::fmi2Status_fmi2Pending => "fmi2Pending",
                    _ => "an unknown status",
                };
                Err(format!(
                    "{what} of {} returned {name}{}",
                    self.name,
                    log_tail(&self.name)
                ))
            }
        }
    }

    pub fn setup(&mut self, start: f64, stop: Option<f64>) -> Result<(), String> {
        // SAFETY: c is a live component of this binding.
        let s = unsafe {
            self.binding.fmi2SetupExperiment(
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

    pub fn enter_initialization(&mut self) -> Result<(), String> {
        // SAFETY: as above.
        let s = unsafe { self.binding.fmi2EnterInitializationMode(self.c) };
        self.check("fmi2EnterInitializationMode", s)
    }

    pub fn exit_initialization(&mut self) -> Result<(), String> {
        // SAFETY: as above.
        let s = unsafe { self.binding.fmi2ExitInitializationMode(self.c) };
        self.check("fmi2ExitInitializationMode", s)
    }

    pub fn set_real(&mut self, vrs: &[u32], values: &[f64]) -> Result<(), String> {
        // SAFETY: slices of equal length; the FMU reads vrs.len() elements.
        let s = unsafe {
            self.binding
                .fmi2SetReal(self.c, vrs.as_ptr(), vrs.len(), values.as_ptr())
        };
        self.check("fmi2SetReal", s)
    }

    pub fn get_real(&mut self, vrs: &[u32], out: &mut [f64]) -> Result<(), String> {
        // SAFETY: slices of equal length; the FMU writes vrs.len() elements.
        let s = unsafe {
            self.binding
                .fmi2GetReal(self.c, vrs.as_ptr(), vrs.len(), out.as_mut_ptr())
        };
        self.check("fmi2GetReal", s)
    }

    pub fn set_integer(&mut self, vrs: &[u32], values: &[i32]) -> Result<(), String> {
        // SAFETY: as set_real.
        let s = unsafe {
            self.binding
                .fmi2SetInteger(self.c, vrs.as_ptr(), vrs.len(), values.as_ptr())
        };
        self.check("fmi2SetInteger", s)
    }

    pub fn get_integer(&mut self, vrs: &[u32], out: &mut [i32]) -> Result<(), String> {
        // SAFETY: as get_real.
        let s = unsafe {
            self.binding
                .fmi2GetInteger(self.c, vrs.as_ptr(), vrs.len(), out.as_mut_ptr())
        };
        self.check("fmi2GetInteger", s)
    }

    pub fn set_boolean(&mut self, vrs: &[u32], values: &[i32]) -> Result<(), String> {
        // SAFETY: as set_real.
        let s = unsafe {
            self.binding
                .fmi2SetBoolean(self.c, vrs.as_ptr(), vrs.len(), values.as_ptr())
        };
        self.check("fmi2SetBoolean", s)
    }

    pub fn get_boolean(&mut self, vrs: &[u32], out: &mut [i32]) -> Result<(), String> {
        // SAFETY: as get_real.
        let s = unsafe {
            self.binding
                .fmi2GetBoolean(self.c, vrs.as_ptr(), vrs.len(), out.as_mut_ptr())
        };
        self.check("fmi2GetBoolean", s)
    }

    pub fn do_step(&mut self, t: f64, h: f64) -> Result<(), String> {
        // SAFETY: as above.
        let s = unsafe { self.binding.fmi2DoStep(self.c, t, h, 1) };
        // The context is formatted only on failure: this runs every step.
        self.check("fmi2DoStep", s)
            .map_err(|e| e.replacen("fmi2DoStep", &format!("fmi2DoStep(t = {t}, h = {h})"), 1))
    }

    pub fn reset(&mut self) -> Result<(), String> {
        // SAFETY: as above.
        let s = unsafe { self.binding.fmi2Reset(self.c) };
        self.check("fmi2Reset", s)
    }

    // --- Model Exchange ---

    pub fn set_time(&mut self, t: f64) -> Result<(), String> {
        // SAFETY: as above.
        let s = unsafe { self.binding.fmi2SetTime(self.c, t) };
        self.check("fmi2SetTime", s)
    }

    pub fn set_continuous_states(&mut self, x: &[f64]) -> Result<(), String> {
        // SAFETY: the FMU reads x.len() elements.
        let s = unsafe {
            self.binding
                .fmi2SetContinuousStates(self.c, x.as_ptr(), x.len())
        };
        self.check("fmi2SetContinuousStates", s)
    }

    pub fn get_continuous_states(&mut self, x: &mut [f64]) -> Result<(), String> {
        // SAFETY: the FMU writes x.len() elements.
        let s = unsafe {
            self.binding
                .fmi2GetContinuousStates(self.c, x.as_mut_ptr(), x.len())
        };
        self.check("fmi2GetContinuousStates", s)
    }

    pub fn get_derivatives(&mut self, dx: &mut [f64]) -> Result<(), String> {
        // SAFETY: the FMU writes dx.len() elements.
        let s = unsafe {
            self.binding
                .fmi2GetDerivatives(self.c, dx.as_mut_ptr(), dx.len())
        };
        self.check("fmi2GetDerivatives", s)
    }

    /// `fmi2NewDiscreteStates`; returns whether the FMU needs another event iteration, and
    /// refuses FMUs that request events this master does not handle.
    pub fn new_discrete_states(&mut self) -> Result<bool, String> {
        let mut info = sys::fmi2EventInfo {
            newDiscreteStatesNeeded: 0,
            terminateSimulation: 0,
            nominalsOfContinuousStatesChanged: 0,
            valuesOfContinuousStatesChanged: 0,
            nextEventTimeDefined: 0,
            nextEventTime: 0.0,
        };
        // SAFETY: info is a valid, writable struct.
        let s = unsafe { self.binding.fmi2NewDiscreteStates(self.c, &mut info) };
        self.check("fmi2NewDiscreteStates", s)?;
        if info.terminateSimulation != 0 || info.nextEventTimeDefined != 0 {
            return Err(format!(
                "{} asks for time events or termination: continuous coupling handles FMUs \
                 without events only",
                self.name
            ));
        }
        Ok(info.newDiscreteStatesNeeded != 0)
    }

    pub fn enter_continuous_time_mode(&mut self) -> Result<(), String> {
        // SAFETY: as above.
        let s = unsafe { self.binding.fmi2EnterContinuousTimeMode(self.c) };
        self.check("fmi2EnterContinuousTimeMode", s)
    }

    /// `fmi2CompletedIntegratorStep`; an FMU that asks for an event is refused.
    pub fn completed_integrator_step(&mut self) -> Result<(), String> {
        let (mut event, mut stop) = (0, 0);
        // SAFETY: both out-pointers are valid.
        let s = unsafe {
            self.binding
                .fmi2CompletedIntegratorStep(self.c, 1, &mut event, &mut stop)
        };
        self.check("fmi2CompletedIntegratorStep", s)?;
        if event != 0 || stop != 0 {
            return Err(format!(
                "{} asks for an event or termination after an integrator step: continuous \
                 coupling handles FMUs without events only",
                self.name
            ));
        }
        Ok(())
    }

    pub fn terminate(&mut self) -> Result<(), String> {
        // SAFETY: as above.
        let s = unsafe { self.binding.fmi2Terminate(self.c) };
        self.check("fmi2Terminate", s)
    }
}

impl Drop for Instance {
    fn drop(&mut self) {
        // SAFETY: c is live and freed exactly once, here.
        unsafe { self.binding.fmi2FreeInstance(self.c) };
    }
}
