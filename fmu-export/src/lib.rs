//! Make an FMU of your Rust model: FMI 2.0 and FMI 3.0, Co-Simulation and Model Exchange, from
//! one type and one variable table.
//!
//! You write the model: its variables (declared once, with [`variables!`]) and what it
//! computes (the [`FmuModel`] trait). This crate writes the rest, the same for every FMU: every
//! `fmi2*` and `fmi3*` C function, both versions' state machines, argument checks, logging,
//! FMU state get/set/serialize, the continuous states of Model Exchange, the model
//! description (FMI 2.0 and 3.0 XML, from the same table the binary serves) and its HTML
//! documentation. `flexarm package-crate` turns your crate into `.fmu` archives.
//!
//! # Quick start
//!
//! A crate with `crate-type = ["cdylib", "rlib"]` and `fmu-export` as a dependency; its
//! `lib.rs` (a first-order lag, `T y' = u - y`):
//!
//! ```
//! use fmu_export::{FmuModel, InstantiateContext, ModelDescription, Values};
//!
//! fmu_export::variables! {
//!     struct Vars {
//!         u = real("u", "Input").input(0.0),
//!         t = real("T", "Time constant").fixed(0.5).unit("s").positive(),
//!         y = real("y", "Output, the state; its start value is the initial state").state_output(0.0),
//!         dy = real("der(y)", "Its derivative").derivative_of(y, vec![u, y]),
//!     }
//! }
//!
//! pub struct Lag {
//!     md: ModelDescription,
//!     v: Vars,
//! }
//!
//! impl FmuModel for Lag {
//!     fn instantiate(_ctx: &InstantiateContext) -> fmu_export::Result<Self> {
//!         let mut md = ModelDescription::new("Lag", "Lag", "A first-order lag");
//!         let v = Vars::declare(&mut md);
//!         Ok(Lag { md, v })
//!     }
//!     fn description(&self) -> &ModelDescription {
//!         &self.md
//!     }
//!     fn initialize(&mut self, _values: &mut Values, _time: f64) -> fmu_export::Result {
//!         Ok(())
//!     }
//!     fn derivatives(&mut self, x: &mut Values, _time: f64) -> fmu_export::Result {
//!         let (u, t, y) = (x.real(self.v.u), x.real(self.v.t), x.real(self.v.y));
//!         x.set_real(self.v.dy, (u - y) / t);
//!         Ok(())
//!     }
//!     fn do_step(&mut self, x: &mut Values, _time: f64, h: f64) -> fmu_export::Result {
//!         // The input is held over the step: the exact solution.
//!         let (u, t, y) = (x.real(self.v.u), x.real(self.v.t), x.real(self.v.y));
//!         x.set_real(self.v.y, u + (y - u) * (-h / t).exp());
//!         Ok(())
//!     }
//!     fn restore(&mut self, _values: &Values, _internal: &[f64]) -> fmu_export::Result {
//!         Ok(())
//!     }
//! }
//!
//! fmu_export::export_fmu!(Lag);
//! # fn main() {
//! #     let md = Lag::describe(None).unwrap();
//! #     assert!(md.validate().is_ok() && md.to_xml3().contains("fmiVersion=\"3.0\""));
//! # }
//! ```
//!
//! Then `flexarm package-crate path/to/your-crate` writes `target/fmus/Lag.fmu` (FMI 2.0) and
//! `target/fmus/fmi3/Lag.fmu` (FMI 3.0), each with Linux (glibc 2.17 and newer) and Windows
//! binaries. A complete example, a DC motor with gearbox and current limit that drives our
//! arm: `examples/dc-motor` in this repository.
//!
//! # What the trait methods must do
//!
//! - [`FmuModel::instantiate`]: build the model and its variable table (read `resources/`
//!   through [`InstantiateContext::resource_dir`] if it has a configuration). The table is
//!   validated and its GUID (the FMI 3.0 instantiation token) checked against the importer's
//!   before any other call reaches the model.
//! - [`FmuModel::initialize`]: compute the calculated variables from the parameters and start
//!   values, and refuse invalid parameters with a message (`Err`: the importer gets an error
//!   and the instance its error state).
//! - [`FmuModel::do_step`]: advance from `time` to `time + h` with the inputs held; write the
//!   outputs (or leave them to [`FmuModel::update_outputs`], which runs before any read).
//! - [`FmuModel::derivatives`]: write the derivative variables (those declared with
//!   `.derivative_of(state, ..)`) from the states, inputs and parameters: the right-hand side
//!   Model Exchange importers integrate. A model without states keeps the default.
//! - [`FmuModel::restore`] / [`FmuModel::internal_state`]: whatever the model keeps outside the
//!   variables, for FMU state get/set/serialize.
//!
//! Values are read and written through [`Values`] by value reference; the state of the
//! model is in the variables, so FMU state and Model Exchange need nothing more.
//!
//! # What the ABI guarantees
//!
//! - The model sees only calls the FMI state machine allows in the current state (FMI 2.0
//!   and 3.0 tables, [`state_machine`]); others are refused with a logged message.
//! - Every argument is checked before the model sees it: NULL pointers, unknown, duplicated or
//!   mistyped value references, non-finite values, values outside the declared `[min, max]`,
//!   sets that the variable's causality and variability forbid in this state, step sizes,
//!   communication points, the stop time, state vectors (length, NaN), serialized FMU states
//!   (magic, version, GUID, checksum, lengths).
//! - No panic crosses the C ABI (`catch_unwind` around every entry; build with
//!   `panic = "unwind"`): a panicking model gives an error status and an error state.
//! - A non-finite output after a step is an error, never a value returned with OK.
//! - **No heap allocation in a call after initialisation** that does not log: get and set,
//!   doStep, the Model Exchange calls (time, states, derivatives, event indicators, event mode,
//!   the discrete update, completed steps) and the directional derivatives of the default
//!   dual-number implementation reuse buffers sized at their first call, so that a real-time
//!   host's step loop never enters the allocator, provided the model's own hooks allocate
//!   nothing either (ours do not: `tests/no_alloc_plant.rs` and `tests/no_alloc_controller.rs`
//!   count every allocation of 20 steps of every FMU we ship, FMI 2.0 and 3.0, CS and ME, with
//!   a counting global allocator; write yours with kept buffers as these do). A message (an
//!   error, a warning) allocates its text; instantiation and initialisation allocate.
//! - Messages go through the importer's logger (`"%s"` as the FMI 2.0 format).
//!
//! # Declaring variables
//!
//! [`variables!`] (see [`declare`] for the entry syntax): each entry is one variable or one per
//! index, in value-reference order, with name, causality and variability (`.input`, `.output`,
//! `.state_output`, `.fixed`, `.tunable`, `.calculated_parameter`, `.derivative_of`), start,
//! unit, min, max, description. Units are checked against a table of SI units
//! ([`model_description::unit_definition`]); others can be defined with
//! [`ModelDescription::define_unit`]. Outputs list the inputs they depend on directly (an
//! empty list: no direct feedthrough).
//!
//! # Testing your FMU
//!
//! - `fmpy validate` on both archives, and `fmpy simulate` against what you know of the model.
//! - The robustness suites, with any FMU's path: `python tests/python/robustness.py
//!   your.fmu` (FMI 2.0) and `python tests/python/robustness3.py fmi3/your.fmu` (FMI 3.0):
//!   each call in each forbidden state, bad arguments, corrupt FMU states, in forked children;
//!   expect 0 crashes, 0 hangs, 0 failures.
//! - Unit tests of the model itself, without FMI: instantiate it and call its methods on
//!   [`Values::from_start`] of its table.
//!
//! # Layout
//!
//! [`instance`] is the logic behind every call, the same for both versions; [`fmi2`] and
//! [`fmi3`] are the two C front ends (the only `unsafe`, with the internal `ffi` module).
//!
#[doc(hidden)]
pub mod abi;
mod access;
pub mod declare;
pub mod derivatives;
mod error;
mod ffi;
pub mod fmi2;
pub mod fmi3;
pub mod instance;
mod log;
mod snapshot;
pub mod state_machine;
mod uri;
mod values;

pub use error::{Error, Result};
pub use fmi_sys::fmi2 as sys;
pub use instance::Instance;
pub use log::{Category, Logger, Status};
pub use model_description::FmiVersion;
pub use model_description::{BaseType, ModelDescription, ScalarVariable, Value};
pub use snapshot::Snapshot;
pub use state_machine::{Interface, Mode};
pub use uri::resource_dir_from_uri;
pub use values::Values;

use std::path::{Path, PathBuf};

/// What a model warns of after a call that succeeded ([`FmuModel::take_warning`]).
///
/// Many importers stop a simulation at any status but OK (OMSimulator's Co-Simulation
/// does, silently): a model that is still computing correct numbers, only outside what it
/// was made for, should say so in the log and return OK ([`Warning::Logged`]), and return
/// the Warning status only where its user asked for it ([`Warning::Returned`]).
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Warning {
    /// Logged (status Warning, category `logStatusWarning`); the call returns OK.
    Logged(String),
    /// Logged, and the call returns fmi2Warning / fmi3Warning.
    Returned(String),
}

impl Warning {
    /// A warning logged with OK returned, or also returned as the status when `returned`.
    pub fn new(message: String, returned: bool) -> Self {
        if returned {
            Warning::Returned(message)
        } else {
            Warning::Logged(message)
        }
    }

    pub fn message(&self) -> &str {
        match self {
            Warning::Logged(m) | Warning::Returned(m) => m,
        }
    }

    /// The status the call returns.
    pub fn status(&self) -> Status {
        match self {
            Warning::Logged(_) => Status::Ok,
            Warning::Returned(_) => Status::Warning,
        }
    }
}

/// What `fmi2Instantiate` / `fmi3Instantiate*` hand the model.
#[derive(Debug, Clone)]
pub struct InstantiateContext {
    pub instance_name: String,
    /// The GUID the importer read from modelDescription.xml.
    pub guid: String,
    /// The unpacked `resources/` folder, if the importer gave a usable location.
    pub resource_dir: Option<PathBuf>,
    /// The interface the instance is made for: a model that samples (a digital controller)
    /// does so in its steps in Co-Simulation and at time events in Model Exchange.
    pub interface: Interface,
}

/// One FMU's model. The slave ABI calls these in the order the FMI state machine allows; the
/// model never sees a call that the standard forbids in the current state.
pub trait FmuModel: Send + Sized + 'static {
    /// Builds the model: reads its configuration (from `resources/` when given) and its
    /// variable table. The ABI then checks the table's GUID against the importer's.
    fn instantiate(ctx: &InstantiateContext) -> Result<Self>;

    /// The variable table this instance serves.
    fn description(&self) -> &ModelDescription;

    /// Computes every calculated variable (outputs, calculated parameters) from the current
    /// parameters and start values, validating the parameters. Called in initialization mode
    /// before values are read, and at `fmi2ExitInitializationMode`; `time` is the start time.
    fn initialize(&mut self, values: &mut Values, time: f64) -> Result;

    /// Brings outputs up to date before the importer reads `requested`, after inputs or
    /// tunable parameters changed or a step was taken (`do_step` may leave outputs to this, so
    /// that nothing is computed that nobody reads). Returns whether every output is now up to
    /// date; if not, it is called again before the next read. The default serves models whose
    /// `do_step` writes every output and which have no direct feedthrough.
    fn update_outputs(
        &mut self,
        _values: &mut Values,
        _time: f64,
        _requested: &[u32],
    ) -> Result<bool> {
        Ok(true)
    }

    /// Advances from `time` to `time + h` with the inputs in `values` held constant, and writes
    /// the outputs at `time + h` into `values` (or leaves them to [`FmuModel::update_outputs`]).
    fn do_step(&mut self, values: &mut Values, time: f64, h: f64) -> Result;

    /// Writes the time derivatives of the continuous states (the variables the table's
    /// derivative variables name) into those derivative variables, from the current states,
    /// inputs and parameters at `time`: the right-hand side of Model Exchange, which a
    /// Co-Simulation `do_step` should integrate too. Models without states keep the default.
    fn derivatives(&mut self, _values: &mut Values, _time: f64) -> Result {
        Ok(())
    }

    /// Inputs, continuous states or the time changed after initialisation: whatever the model
    /// cached from them is stale ([`FmuModel::update_outputs`] follows before the next read).
    fn invalidate(&mut self) {}

    /// Model Exchange, event mode at `time` (after initialisation and at every event): update
    /// the discrete states and what depends on them (a sampled controller samples here). It
    /// may also re-initialise continuous states (an impact reverses a rate): the ABI tells the
    /// importer when any changed. State events come from the table's event indicators
    /// (`ScalarVariable::event_indicator`), computed like outputs in
    /// [`FmuModel::update_outputs`]. Models without events keep the default.
    fn update_discrete_states(&mut self, _values: &mut Values, _time: f64) -> Result {
        Ok(())
    }

    /// Model Exchange: the next time event after `time`, if the model has one (the importer
    /// stops its integration there and calls [`FmuModel::update_discrete_states`]).
    fn next_event_time(&self, _values: &Values, _time: f64) -> Option<f64> {
        None
    }

    /// The model's outputs and state derivatives evaluated over dual numbers, for a model
    /// whose equations are written over any [`derivatives::Real`] (the same generic code its
    /// [`FmuModel::update_outputs`] and [`FmuModel::derivatives`] run with `f64`): compute
    /// them from `v` into `v` and return `true`; the default
    /// [`FmuModel::directional_derivative`] differentiates them. `false` (the default): the
    /// model has no such equations.
    fn dual_equations(&mut self, _v: &mut derivatives::DualValues, _time: f64) -> Result<bool> {
        Ok(false)
    }

    /// Exact partial derivatives (FMI's directional derivative), for a model whose table sets
    /// `capabilities.provides_directional_derivatives`: `out[i] = sum_j d unknowns[i] / d
    /// knowns[j] * seed[j]` at the current values and `time` (`initialization`: in
    /// initialization mode, where the knowns are start values). The ABI has checked the
    /// arguments: the unknowns are outputs or state derivatives of the table, the knowns its
    /// continuous states and inputs, the seed finite, `out` as long as `unknowns`. Exact means
    /// analytic or automatic differentiation, never finite differences. The default
    /// differentiates [`FmuModel::dual_equations`].
    fn directional_derivative(
        &mut self,
        values: &mut Values,
        (time, initialization): (f64, bool),
        knowns: (&[u32], &[f64]),
        unknowns: (&[u32], &mut [f64]),
    ) -> Result {
        derivatives::forward_in((values, initialization), knowns, unknowns, |v| {
            match self.dual_equations(v, time)? {
                true => Ok(()),
                false => Err("this model provides no directional derivatives".into()),
            }
        })
    }

    /// A warning the last call raised (a result outside the model's range of validity, say):
    /// the ABI logs it (always, as it does errors, with status Warning and category
    /// `logStatusWarning`); a [`Warning::Returned`] also makes the call return fmi2Warning /
    /// fmi3Warning instead of OK. Called after every call that succeeded; the default has none.
    fn take_warning(&mut self) -> Option<Warning> {
        None
    }

    /// Internal state beyond the variable values (for FMU state get/set/serialize).
    fn internal_state(&self) -> Vec<f64> {
        Vec::new()
    }

    /// Restores the model from variable values and internal state taken by
    /// [`FmuModel::internal_state`] of the same FMU.
    fn restore(&mut self, values: &Values, internal: &[f64]) -> Result;

    /// The variable table of the FMU as packaged with the files of `resources` (what `flexarm
    /// package` and `package-crate` write into `modelDescription.xml`; `None`: no resources).
    /// The default is the table of an instance made with them.
    fn describe(resources: Option<&Path>) -> Result<ModelDescription> {
        let ctx = InstantiateContext {
            instance_name: "describe".into(),
            guid: String::new(),
            resource_dir: resources.map(Path::to_path_buf),
            interface: Interface::CoSimulation,
        };
        Ok(Self::instantiate(&ctx)?.description().clone())
    }
}

/// What an FMU's binary exports: the FMI functions and the packager's describe hook
/// ([`export_fmu!`]), nothing else. `flexarm package` links every binary so, and its tests
/// read every export table against this.
pub fn is_fmu_export(symbol: &str) -> bool {
    FMU_EXPORT_PREFIXES.iter().any(|p| symbol.starts_with(p))
}

/// The prefixes of [`is_fmu_export`]'s names.
pub const FMU_EXPORT_PREFIXES: &[&str] = &["fmi2", "fmi3", "fmu_export_"];

/// The C symbols our dependencies define with `#[no_mangle]`, which rustc exports from every
/// `cdylib` that links them (rust-lang/rust#73958): fmi-sys's logger callback. The packager
/// hides them (an ELF version script; on Windows its linker wrapper keeps only
/// [`is_fmu_export`] names in rustc's export list).
pub const FOREIGN_EXPORTS: &[&str] = &["callback_log"];

/// Everything an FMU crate exports: the FMI 2.0 and FMI 3.0 entry points of `$model` and the
/// `fmu_export_describe` query with which `flexarm package-crate` writes the model description
/// from the binary's own table ([`abi::describe_text`]). Use it once, in the `cdylib`.
#[macro_export]
macro_rules! export_fmu {
    ($model:ty) => {
        $crate::__export_fmi2_functions!($model);
        $crate::__export_fmi3_functions!($model);
        /// The packager's query (see `fmu_export::abi::describe_text`); not an FMI function.
        ///
        /// # Safety
        /// `resources` must be NULL or a NUL-terminated path.
        #[no_mangle]
        pub unsafe extern "C" fn fmu_export_describe(
            what: u32,
            resources: *const std::ffi::c_char,
        ) -> *mut std::ffi::c_char {
            // SAFETY: the contract of this function.
            unsafe { $crate::abi::describe_text::<$model>(what, resources) }
        }
        /// Frees a string of `fmu_export_describe`.
        ///
        /// # Safety
        /// `p` must come from `fmu_export_describe`, freed once.
        #[no_mangle]
        pub unsafe extern "C" fn fmu_export_free(p: *mut std::ffi::c_char) {
            // SAFETY: the contract of this function.
            unsafe { $crate::abi::free_describe_text(p) }
        }
    };
}
