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
pub use model_description::{ModelDescription, Value};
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
