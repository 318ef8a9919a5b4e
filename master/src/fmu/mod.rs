//! Loading an FMI 2.0 or FMI 3.0 FMU (a `.fmu` archive or an unpacked folder) and driving one
//! instance of it, Co-Simulation or Model Exchange. The C functions come from `fmi-sys`'s
//! libloading bindings (the fmi-rs project); the `fmi` crate's importer is not used because
//! its schema parsers reject schema-valid files (per-variable `<Annotations>` in FMI 2.0,
//! `Float64` units in FMI 3.0; docs/master.md). [`Instance`] offers one set of calls for both
//! versions: the version-specific part is which C function each one calls.

use crate::error::{Error, Result};
use crate::log::{drain, Message};
use crate::temp::TempDir;
use fmi_sys::fmi2 as sys;
use fmi_sys::fmi3 as sys3;
use local::Local;
use model_description::read::ModelInfo;
use model_description::FmiVersion;
use std::path::{Path, PathBuf};
use std::sync::Arc;

mod local;

/// The loaded shared library, with the function table of its FMI version (one per FMU,
/// behind an `Arc`: the size difference of the two tables does not matter).
#[allow(clippy::large_enum_variant)]
pub(crate) enum Binding {
    Fmi2(sys::Fmi2Binding),
    Fmi3(sys3::Fmi3Binding),
}

/// Where an FMU's code runs.
enum Code {
    /// Its library is loaded into this process.
    Loaded(Arc<Binding>),
    /// Each instance runs in a host process of its own (`--isolate`); this process never
    /// loads the library.
    Isolated(Arc<crate::isolate::Host>),
}

/// An FMU on disk: its model description and its loaded shared library (or, isolated, the
/// host its instances run in).
pub struct Fmu {
    pub path: PathBuf,
    pub info: ModelInfo,
    /// The name of the binary: the Co-Simulation model identifier, else Model Exchange's.
    pub model_identifier: String,
    /// Where it is unpacked.
    pub(crate) dir: PathBuf,
    _temp: Option<TempDir>,
    code: Code,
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
        Self::load_from(path, true, None)
    }

    /// [`Fmu::load`]; `remember`: index the archive's path in the cache (false for archives
    /// at temporary paths, such as inside an unpacked `.ssp`); `host`: run its instances
    /// isolated, each in a process of its own.
    pub(crate) fn load_from(
        path: &Path,
        remember: bool,
        host: Option<&Arc<crate::isolate::Host>>,
    ) -> Result<Fmu> {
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
        Self::from_dir(path, dir, temp, host)
    }

    /// The FMU `member` of the `.ssp` `archive` (shown as `shown`), unpacked through the cache
    /// without copying it out of the archive first.
    pub(crate) fn load_member(
        archive: &Path,
        member: &str,
        shown: &Path,
        host: Option<&Arc<crate::isolate::Host>>,
    ) -> Result<Fmu> {
        let root = crate::cache::root()
            .ok_or("an FMU left inside its bundle needs the unpack cache (FLEXARM_CACHE_DIR)")?;
        let check = |d: &Path| check_unpacked(d, shown).map(|_| ());
        let dir = crate::cache::unpacked_member(&root, archive, member, check)?;
        Self::from_dir(shown, dir, None, host)
    }

    /// The FMU unpacked at `dir` (from `path`), checked and its binary loaded (unless its
    /// instances run isolated in `host`); `temp` is the folder to remove with it.
    pub(crate) fn from_dir(
        path: &Path,
        dir: PathBuf,
        temp: Option<TempDir>,
        host: Option<&Arc<crate::isolate::Host>>,
    ) -> Result<Fmu> {
        let (info, model_identifier, lib) = check_unpacked(&dir, path)?;
        if let Some(host) = host {
            return Ok(Fmu {
                path: path.to_path_buf(),
                info,
                model_identifier,
                dir,
                _temp: temp,
                code: Code::Isolated(host.clone()),
            });
        }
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
            code: Code::Loaded(Arc::new(binding)),
        })
    }

    /// FMI 3.0's resource path: the resources folder with a trailing separator.
    pub(crate) fn resource_path(&self) -> String {
        let abs = std::fs::canonicalize(self.dir.join("resources"))
            .unwrap_or_else(|_| self.dir.join("resources"));
        let mut p = abs.to_string_lossy().into_owned();
        p.push(std::path::MAIN_SEPARATOR);
        p
    }

    /// `file:` URI of the FMU's resources folder.
    pub(crate) fn resource_uri(&self) -> String {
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
        crate::log::clear(name);
        let inner = match &self.code {
            Code::Loaded(binding) => Inner::Local(Local::instantiate(
                self,
                binding,
                name,
                logging_on,
                model_exchange,
            )?),
            #[cfg(unix)]
            Code::Isolated(host) => Inner::Remote(Box::new(crate::isolate::Remote::instantiate(
                host,
                self,
                name,
                logging_on,
                model_exchange,
            )?)),
            #[cfg(not(unix))]
            Code::Isolated(_) => return Err("FMU isolation needs a Unix system".into()),
        };
        Ok(Instance {
            name: name.to_string(),
            inner,
        })
    }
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

/// Which product of the Jacobian [`Instance::derivative`] computes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Sweep {
    /// `out = J seed`: the seed over the knowns, the result over the unknowns.
    Forward,
    /// `out = J' seed`: the seed over the unknowns, the result over the knowns.
    Adjoint,
}

/// One running FMU instance: in this process, or isolated in a host process of its own
/// (`--isolate`), with the same calls either way.
pub struct Instance {
    pub name: String,
    inner: Inner,
}

enum Inner {
    Local(Local),
    #[cfg(unix)]
    Remote(Box<crate::isolate::Remote>),
}

/// The calls of [`Instance`], each made by the instance in this process or sent to its host.
macro_rules! dispatch {
    ($($(#[$doc:meta])* fn $f:ident(&mut self $(, $a:ident: $t:ty)*) -> $r:ty;)*) => {
        impl Instance {$(
            $(#[$doc])*
            pub fn $f(&mut self $(, $a: $t)*) -> $r {
                match &mut self.inner {
                    Inner::Local(l) => l.$f($($a),*),
                    #[cfg(unix)]
                    Inner::Remote(r) => r.$f($($a),*),
                }
            }
        )*}
    };
}

dispatch! {
    /// `fmi2SetupExperiment`; with FMI 3.0 the times are kept for fmi3EnterInitializationMode.
    fn setup(&mut self, start: f64, stop: Option<f64>) -> Result<()>;
    fn enter_initialization(&mut self) -> Result<()>;
    fn exit_initialization(&mut self) -> Result<()>;
    fn set_real(&mut self, vrs: &[u32], values: &[f64]) -> Result<()>;
    fn get_real(&mut self, vrs: &[u32], out: &mut [f64]) -> Result<()>;
    fn set_integer(&mut self, vrs: &[u32], values: &[i32]) -> Result<()>;
    fn get_integer(&mut self, vrs: &[u32], out: &mut [i32]) -> Result<()>;
    /// Booleans as FMI 2.0's `int`s (FMI 3.0's `bool`s converted).
    fn set_boolean(&mut self, vrs: &[u32], values: &[i32]) -> Result<()>;
    fn get_boolean(&mut self, vrs: &[u32], out: &mut [i32]) -> Result<()>;
    /// One communication step from `t` by `h`: [`Step::Done`], or [`Step::Terminated`] at the
    /// time the FMU reached when it asks to end the simulation (FMI 2.0: `fmi2Discard` and then
    /// `fmi2Terminated` true; FMI 3.0: `terminateSimulation`, or an early return).
    fn do_step(&mut self, t: f64, h: f64) -> Result<Step>;
    /// Exact partial derivatives, `J` the Jacobian of `unknowns` over `knowns` (`vars`):
    /// `out = J seed` ([`Sweep::Forward`]) or `out = J' seed` ([`Sweep::Adjoint`], FMI 3.0
    /// only). An FMU that does not export the function gets a clear error.
    fn derivative(&mut self, sweep: Sweep, vars: (&[u32], &[u32]), seed: &[f64], out: &mut [f64]) -> Result<()>;
    fn reset(&mut self) -> Result<()>;
    fn set_time(&mut self, t: f64) -> Result<()>;
    fn set_continuous_states(&mut self, x: &[f64]) -> Result<()>;
    fn get_continuous_states(&mut self, x: &mut [f64]) -> Result<()>;
    fn get_derivatives(&mut self, dx: &mut [f64]) -> Result<()>;
    /// `fmi2NewDiscreteStates` / `fmi3UpdateDiscreteStates`: one round of the event iteration.
    fn new_discrete_states(&mut self) -> Result<EventInfo>;
    fn enter_event_mode(&mut self) -> Result<()>;
    fn enter_continuous_time_mode(&mut self) -> Result<()>;
    /// `fmi2/3GetEventIndicators` into `z` (its length the FMU's number of indicators).
    fn get_event_indicators(&mut self, z: &mut [f64]) -> Result<()>;
    /// `fmi2/3CompletedIntegratorStep`: whether the FMU asks for an event (a step event) and
    /// whether it asks to end the simulation.
    fn completed_integrator_step(&mut self) -> Result<(bool, bool)>;
    fn terminate(&mut self) -> Result<()>;
}

impl Instance {
    /// Isolated, a set's reply is read with the next call's (docs/robustness.md): this waits
    /// for every call made so far and returns the first error among them.
    pub fn sync(&mut self) -> Result<()> {
        match &mut self.inner {
            Inner::Local(_) => Ok(()),
            #[cfg(unix)]
            Inner::Remote(r) => r.sync(),
        }
    }

    pub fn fmi_version(&self) -> FmiVersion {
        match &self.inner {
            Inner::Local(l) => l.fmi_version(),
            #[cfg(unix)]
            Inner::Remote(r) => r.fmi_version(),
        }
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
        let set = match (var.base_type, v) {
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
        };
        // A parameter's refusal is reported with it, isolated too.
        set.and_then(|()| self.sync())
    }
}
