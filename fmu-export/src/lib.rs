//! The FMI 2.0 ABI, Co-Simulation and Model Exchange, written once for every flexarm FMU.
//!
//! A model is one Rust type implementing [`FmuModel`]; `export_fmi2!(Type)` in a `cdylib`
//! crate emits all `fmi2*` entry points with their C names. This crate owns everything that is
//! the same for all FMUs: the FMI 2.0 state machines (one table per interface, in
//! [`state_machine`]), argument checks, GUID check, resource URI parsing, logging through the
//! importer's callback, `catch_unwind` around every entry, get/set dispatch through the
//! variable table, the continuous states of Model Exchange (the variables the table's
//! derivatives name), and FMU-state get/set/serialize.
//!
//! `unsafe` lives in [`abi`] only; [`instance`] is the safe logic behind it.

pub mod declare;
mod ffi;
pub mod fmi2;
pub mod fmi3;
mod instance;
mod log;
mod snapshot;
pub mod state_machine;
mod uri;
mod values;

pub use fmi_sys::fmi2 as sys;
pub use instance::Instance;
pub use log::{Category, Logger, Status};
pub use model_description::{ModelDescription, ScalarVariable, Value};
pub use snapshot::Snapshot;
pub use state_machine::{Interface, Mode, Version};
pub use uri::resource_dir_from_uri;
pub use values::Values;

use std::path::PathBuf;

/// What `fmi2Instantiate` hands the model.
#[derive(Debug, Clone)]
pub struct InstantiateContext {
    pub instance_name: String,
    /// The GUID the importer read from modelDescription.xml.
    pub guid: String,
    /// The unpacked `resources/` folder, if the importer gave a usable location.
    pub resource_dir: Option<PathBuf>,
}

/// One FMU's model. The slave ABI calls these in the order the FMI state machine allows; the
/// model never sees a call that the standard forbids in the current state.
pub trait FmuModel: Send + Sized + 'static {
    /// Builds the model: reads its configuration (from `resources/` when given) and its
    /// variable table. The ABI then checks the table's GUID against the importer's.
    fn instantiate(ctx: &InstantiateContext) -> Result<Self, String>;

    /// The variable table this instance serves.
    fn description(&self) -> &ModelDescription;

    /// Computes every calculated variable (outputs, calculated parameters) from the current
    /// parameters and start values, validating the parameters. Called in initialization mode
    /// before values are read, and at `fmi2ExitInitializationMode`; `time` is the start time.
    fn initialize(&mut self, values: &mut Values, time: f64) -> Result<(), String>;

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
    ) -> Result<bool, String> {
        Ok(true)
    }

    /// Advances from `time` to `time + h` with the inputs in `values` held constant, and writes
    /// the outputs at `time + h` into `values` (or leaves them to [`FmuModel::update_outputs`]).
    fn do_step(&mut self, values: &mut Values, time: f64, h: f64) -> Result<(), String>;

    /// Writes the time derivatives of the continuous states (the variables the table's
    /// derivative variables name) into those derivative variables, from the current states,
    /// inputs and parameters at `time`: the right-hand side of Model Exchange, which a
    /// Co-Simulation `do_step` should integrate too. Models without states keep the default.
    fn derivatives(&mut self, _values: &mut Values, _time: f64) -> Result<(), String> {
        Ok(())
    }

    /// Inputs, continuous states or the time changed after initialisation: whatever the model
    /// cached from them is stale ([`FmuModel::update_outputs`] follows before the next read).
    fn invalidate(&mut self) {}

    /// Internal state beyond the variable values (for FMU state get/set/serialize).
    fn internal_state(&self) -> Vec<f64> {
        Vec::new()
    }

    /// Restores the model from variable values and internal state taken by
    /// [`FmuModel::internal_state`] of the same FMU.
    fn restore(&mut self, values: &Values, internal: &[f64]) -> Result<(), String>;

    /// The variable table of the FMU as packaged (what `flexarm package-crate` writes into
    /// `modelDescription.xml`). The default is the table of an instance made without
    /// resources; a model configured by its `resources/` overrides it.
    fn describe() -> Result<ModelDescription, String> {
        let ctx = InstantiateContext {
            instance_name: "describe".into(),
            guid: String::new(),
            resource_dir: None,
        };
        Ok(Self::instantiate(&ctx)?.description().clone())
    }
}

/// What `fmu_export_describe` returns: the FMI 2.0 XML, the FMI 3.0 XML or the HTML
/// documentation of [`FmuModel::describe`]'s table; NULL (after printing why to stderr) if the
/// model cannot describe itself. Called by the packager, never by an importer.
#[doc(hidden)]
pub fn describe_text<M: FmuModel>(what: u32) -> *mut std::ffi::c_char {
    let text = std::panic::catch_unwind(|| -> Result<String, String> {
        let md = M::describe()?;
        md.validate()?;
        match what {
            2 => Ok(md.to_xml()),
            3 => Ok(md.to_xml3()),
            0 => Ok(md.to_html()),
            other => Err(format!("fmu_export_describe: unknown request {other}")),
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
#[doc(hidden)]
pub unsafe fn free_describe_text(p: *mut std::ffi::c_char) {
    if !p.is_null() {
        // SAFETY: the contract of this function.
        drop(unsafe { std::ffi::CString::from_raw(p) });
    }
}

/// Everything an FMU crate exports: the FMI 2.0 and FMI 3.0 entry points of `$model`
/// ([`export_fmi2!`], [`export_fmi3!`]) and the `fmu_export_describe` query that
/// `flexarm package-crate` uses to write the model description. Use it once, in the `cdylib`.
#[macro_export]
macro_rules! export_fmu {
    ($model:ty) => {
        $crate::export_fmi2!($model);
        $crate::export_fmi3!($model);
        /// The packager's query (see `fmu_export::describe_text`); not an FMI function.
        #[no_mangle]
        pub extern "C" fn fmu_export_describe(what: u32) -> *mut std::ffi::c_char {
            $crate::describe_text::<$model>(what)
        }
        /// Frees a string of `fmu_export_describe`.
        ///
        /// # Safety
        /// `p` must come from `fmu_export_describe`, freed once.
        #[no_mangle]
        pub unsafe extern "C" fn fmu_export_free(p: *mut std::ffi::c_char) {
            // SAFETY: the contract of this function.
            unsafe { $crate::free_describe_text(p) }
        }
    };
}

/// Emits every FMI 3.0 entry point (`fmi3InstantiateCoSimulation`, `fmi3DoStep`, ...) for
/// `$model`, beside the FMI 2.0 ones of [`export_fmi2!`] in the same `cdylib`: the names
/// differ, so one binary serves an FMI 2.0 and an FMI 3.0 archive.
#[macro_export]
macro_rules! export_fmi3 {
    ($model:ty) => {
        $crate::__export_fmi3_functions!($model);
    };
}

/// Emits every FMI 2.0 entry point (`fmi2Instantiate`, `fmi2DoStep`, ...) for `$model`.
/// Use it once, in the `cdylib` crate of one FMU binary.
#[macro_export]
macro_rules! export_fmi2 {
    ($model:ty) => {
        $crate::__export_fmi2_functions!($model);
    };
}
