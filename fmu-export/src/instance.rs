//! One FMU instance: the state machine of its FMI version and interface (Co-Simulation or
//! Model Exchange) and the safe logic behind every entry point. [`crate::abi`],
//! [`crate::fmi2`] and [`crate::fmi3`] turn C arguments into the Rust ones used here.

use crate::access::{self, Access};
use crate::log::{Logger, Status};
use crate::snapshot::Snapshot;
use crate::values::Values;
use crate::{FmuModel, InstantiateContext};
use model_description::{BaseType, Causality, SetPhase, Value};
use std::collections::HashSet;
use std::ffi::CStr;

use crate::state_machine::{allowed, Call};
pub use crate::state_machine::{Interface, Mode};
pub use model_description::FmiVersion;
use Mode::*;

pub use crate::error::Error;

/// The arrays of Model Exchange an importer reads.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum StateArray {
    ContinuousStates,
    Derivatives,
    Nominals,
    EventIndicators,
}

/// What `completedIntegratorStep` tells the importer.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct StepEvent {
    pub enter_event_mode: bool,
    pub terminate_simulation: bool,
}

/// What the event iteration tells the importer (`fmi2EventInfo`, the outputs of
/// `fmi3UpdateDiscreteStates`).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct EventInfo {
    pub new_discrete_states_needed: bool,
    pub terminate_simulation: bool,
    pub nominals_changed: bool,
    pub values_changed: bool,
    pub next_event_time: Option<f64>,
}

/// What a call of the ABI returns.
pub type Outcome<T = ()> = Result<T, Error>;

/// A Real or Integer value is finite and inside the variable's declared [min, max]; the error
/// reads "<value>: <why>".
fn check_number(var: &model_description::ScalarVariable, value: &Value) -> Result<(), String> {
    let x = match value {
        Value::Real(x) => *x,
        Value::Integer(i) => f64::from(*i),
        _ => return Ok(()),
    };
    if !x.is_finite() {
        return Err(format!("{x}: not finite"));
    }
    // `{:?}`: exponent notation for tiny bounds, where `{}` prints hundreds of digits.
    if var.min.is_some_and(|m| x < m) || var.max.is_some_and(|m| x > m) {
        return Err(format!(
            "{x:?}: outside [{:?}, {:?}]",
            var.min.unwrap_or(f64::NEG_INFINITY),
            var.max.unwrap_or(f64::INFINITY)
        ));
    }
    Ok(())
}

/// One instance of an FMU of model type `M`.
pub struct Instance<M: FmuModel> {
    ctx: InstantiateContext,
    model: M,
    values: Values,
    interface: Interface,
    version: FmiVersion,
    mode: Mode,
    /// `(state, derivative)` value references of the continuous states (Model Exchange).
    states: Vec<(u32, u32)>,
    /// The derivative value references of `states`, and `is_derivative[vr]`: a get of any of
    /// them evaluates the right-hand side (looked up per get, so by index).
    derivatives: Vec<u32>,
    is_derivative: Vec<bool>,
    /// The event indicators (Model Exchange), in the order the importer reads them.
    indicators: Vec<u32>,
    /// The Real variables a model computes (outputs, locals, calculated parameters): checked
    /// for finiteness after initialisation and every step (inputs and parameters are checked
    /// when set, and every get checks what it returns).
    computed: Vec<u32>,
    time: f64,
    start_time: f64,
    /// `stopTime` of `fmi2SetupExperiment` when `stopTimeDefined`: no step may pass it.
    stop_time: Option<f64>,
    guid: String,
    pub(crate) logger: Logger,
    /// Parameters or start values changed since the calculated values were last computed.
    dirty: bool,
    /// Inputs or tunable parameters changed, or a step was taken, since the model last
    /// brought every output up to date (models may compute outputs lazily, on the next get).
    outputs_stale: bool,
    /// FMU states created by this instance (addresses of boxed snapshots).
    snapshots: HashSet<usize>,
    /// The table packed for the checks of every get and set.
    access: Vec<Access>,
    /// `marks[vr] == stamp`: `vr` already appeared in the current set call.
    marks: Vec<u32>,
    stamp: u32,
    /// Scratch of the directional derivatives, kept so that the calls allocate nothing.
    derivative: derivative::Scratch,
    /// The continuous states before an event's discrete update (to tell whether it changed
    /// them), kept for the same reason.
    states_before: Vec<f64>,
}

impl<M: FmuModel> Instance<M> {
    /// `fmi2Instantiate` after the C arguments have been checked.
    pub(crate) fn new(
        ctx: InstantiateContext,
        interface: Interface,
        version: FmiVersion,
        logger: Logger,
    ) -> Result<Self, (Logger, String)> {
        let model = match M::instantiate(&ctx) {
            Ok(m) => m,
            Err(e) => return Err((logger, e.message)),
        };
        let md = model.description();
        if let Err(e) = md.validate() {
            return Err((
                logger,
                format!("the FMU's own variable table is invalid: {e}"),
            ));
        }
        let guid = md.guid();
        if guid != ctx.guid {
            return Err((
                logger,
                format!(
                    "GUID mismatch: the importer passed {} but this FMU ({}) is {guid}; \
                     the modelDescription.xml and the binary or resources do not belong together",
                    ctx.guid, md.model_identifier
                ),
            ));
        }
        if interface == Interface::ModelExchange && !md.capabilities.model_exchange {
            return Err((
                logger,
                format!(
                    "{} implements Co-Simulation only (fmuType 1)",
                    md.model_identifier
                ),
            ));
        }
        let values = Values::from_start(md);
        let indicators = md.event_indicators();
        let access = Access::table(md);
        let marks = vec![0; access.len()];
        let states = md.states();
        let derivatives: Vec<u32> = states.iter().map(|(_, d)| *d).collect();
        let mut is_derivative = vec![false; md.variables().len()];
        for d in &derivatives {
            is_derivative[*d as usize] = true;
        }
        let computed = md
            .variables()
            .iter()
            .filter(|v| {
                v.base_type == BaseType::Real
                    && matches!(
                        v.causality,
                        Causality::Output | Causality::Local | Causality::CalculatedParameter
                    )
            })
            .map(|v| v.value_reference)
            .collect();
        Ok(Instance {
            ctx,
            model,
            values,
            interface,
            version,
            mode: Instantiated,
            states,
            derivatives,
            is_derivative,
            indicators,
            computed,
            time: 0.0,
            start_time: 0.0,
            stop_time: None,
            guid,
            logger,
            dirty: true,
            outputs_stale: false,
            snapshots: HashSet::new(),
            access,
            marks,
            stamp: 0,
            derivative: derivative::Scratch::default(),
            states_before: Vec::new(),
        })
    }

    pub fn mode(&self) -> Mode {
        self.mode
    }

    pub fn version(&self) -> FmiVersion {
        self.version
    }

    pub fn time(&self) -> f64 {
        self.time
    }

    /// The number of continuous states (Model Exchange; the same in Co-Simulation).
    pub fn state_count(&self) -> usize {
        self.states.len()
    }

    /// The number of event indicators (Model Exchange), those the XML declares.
    pub fn indicator_count(&self) -> usize {
        self.indicators.len()
    }

    pub fn description(&self) -> &model_description::ModelDescription {
        self.model.description()
    }

    pub fn values(&self) -> &Values {
        &self.values
    }

    /// What the model warns of after a call (see `FmuModel::take_warning`).
    pub(crate) fn take_model_warning(&mut self) -> Option<crate::Warning> {
        self.model.take_warning()
    }

    pub(crate) fn enter_error(&mut self) {
        self.mode = Mode::Error;
    }

    pub(crate) fn require(&self, call: Call) -> Outcome {
        let states = allowed(self.version, self.interface, call);
        if states.contains(&self.mode) {
            Ok(())
        } else if states.is_empty() {
            let other = match self.interface {
                Interface::CoSimulation => Interface::ModelExchange,
                Interface::ModelExchange => Interface::CoSimulation,
            };
            if self.version == FmiVersion::Fmi3
                && self.interface == Interface::CoSimulation
                && call == Call::EnterEventMode
            {
                Err(Error::new(
                    "this FMU has no event mode in Co-Simulation (hasEventMode=\"false\")",
                ))
            } else if allowed(self.version, other, call).is_empty() {
                Err(Error::new(format!(
                    "not supported by this FMU in {:?} ({:?})",
                    self.interface, self.version
                )))
            } else {
                Err(Error::new(format!(
                    "not a function of {other:?}: this instance was instantiated for {:?}",
                    self.interface
                )))
            }
        } else {
            Err(Error::new(format!(
                "not allowed in state {:?} (allowed in: {states:?})",
                self.mode
            )))
        }
    }

    /// The mode values are set in, as the variable table's rules see it.
    fn set_phase(&self) -> SetPhase {
        match self.mode {
            Instantiated => SetPhase::Instantiated,
            InitializationMode => SetPhase::Initialization,
            ContinuousTimeMode => SetPhase::ContinuousTime,
            _ => SetPhase::Stepping,
        }
    }

    /// Inputs, states or time changed after initialisation: outputs are recomputed before the
    /// next get (the model drops what it cached).
    fn invalidate(&mut self) {
        self.outputs_stale = true;
        self.model.invalidate();
    }

    pub(crate) fn set_debug_logging(&mut self, on: bool, categories: &[&CStr]) -> Outcome {
        self.require(Call::Any)?;
        self.logger
            .set_debug_logging(on, categories)
            .map_err(Error::from)
    }

    pub(crate) fn setup_experiment(&mut self, start: f64, stop: Option<f64>) -> Outcome {
        self.require(Call::SetupExperiment)?;
        self.set_experiment(start, stop)
    }

    /// `fmi3EnterInitializationMode`: FMI 3.0 passes the experiment here.
    pub(crate) fn enter_initialization_mode_at(
        &mut self,
        start: f64,
        stop: Option<f64>,
    ) -> Outcome {
        self.require(Call::EnterInitializationMode)?;
        self.set_experiment(start, stop)?;
        self.mode = InitializationMode;
        Ok(())
    }

    fn set_experiment(&mut self, start: f64, stop: Option<f64>) -> Outcome {
        if !start.is_finite() {
            return Err(Error::new(format!("startTime {start} is not finite")));
        }
        if let Some(stop) = stop {
            if stop.is_nan() || stop < start {
                return Err(Error::new(format!(
                    "stopTime {stop} is before startTime {start}"
                )));
            }
        }
        self.start_time = start;
        self.time = start;
        self.stop_time = stop;
        Ok(())
    }

    pub fn enter_initialization_mode(&mut self) -> Outcome {
        self.switch_mode(Call::EnterInitializationMode, InitializationMode)
    }

    /// Runs the model's initialisation; a failure is the model's (invalid parameters).
    fn recompute(&mut self) -> Outcome {
        self.model.initialize(&mut self.values, self.time)?;
        self.check_outputs_finite()?;
        self.dirty = false;
        Ok(())
    }

    pub fn exit_initialization_mode(&mut self) -> Outcome {
        self.require(Call::ExitInitializationMode)?;
        // A get during initialisation may already have computed everything from the values
        // as they are now (importers commonly read the initial outputs before leaving the
        // mode); the model's initialisation (for the arms: the mode shapes) runs only once.
        if self.dirty {
            if let Err(e) = self.recompute() {
                self.mode = Mode::Error;
                return Err(e);
            }
        }
        self.mode = match self.interface {
            Interface::CoSimulation => StepComplete,
            Interface::ModelExchange => EventMode,
        };
        Ok(())
    }

    pub fn terminate(&mut self) -> Outcome {
        self.switch_mode(Call::Terminate, Terminated)
    }

    pub fn reset(&mut self) -> Outcome {
        self.require(Call::Any)?;
        self.model = M::instantiate(&self.ctx).map_err(|e| {
            self.mode = Mode::Error;
            Error::new(format!("re-instantiating failed: {e}"))
        })?;
        self.values = Values::from_start(self.model.description());
        self.access = Access::table(self.model.description());
        self.marks = vec![0; self.access.len()];
        self.stamp = 0;
        self.time = 0.0;
        self.start_time = 0.0;
        self.stop_time = None;
        self.dirty = true;
        self.outputs_stale = false;
        self.mode = Instantiated;
        Ok(())
    }

    fn check_vr(&self, vr: u32, want: BaseType) -> Outcome<&model_description::ScalarVariable> {
        let md = self.model.description();
        let var = md.variable(vr).ok_or_else(|| {
            Error::new(format!(
                "unknown value reference {vr} (this FMU has 0..{})",
                md.variables().len()
            ))
        })?;
        if var.base_type != want {
            return Err(Error::new(format!(
                "value reference {vr} ('{}') is {:?}, not {want:?}",
                var.name, var.base_type
            )));
        }
        Ok(var)
    }

    /// `fmi2GetReal/Integer/Boolean/String`: all references are checked before any value is
    /// written.
    pub(crate) fn get(&mut self, vrs: &[u32], want: BaseType) -> Outcome<&Values> {
        self.require(Call::Get)?;
        self.check_known(vrs, want)?;
        self.bring_up_to_date(vrs)?;
        self.check_finite(vrs)?;
        Ok(&self.values)
    }

    /// [`Instance::get`] of Real values into `out`: the finiteness check in the pass that
    /// copies (this runs on every get of every step).
    pub(crate) fn get_reals(&mut self, vrs: &[u32], out: &mut [f64]) -> Outcome {
        self.require(Call::Get)?;
        // FMI 3.0's `time` is no entry of the table: looked for only when a reference is unknown.
        if self.version == FmiVersion::Fmi3 && !self.all_known(vrs, BaseType::Real) {
            let time_vr = self.description().independent_reference();
            if vrs.contains(&time_vr) {
                return self.get_reals_with_time(vrs, out, time_vr);
            }
        }
        self.check_known(vrs, BaseType::Real)?;
        self.bring_up_to_date(vrs)?;
        for (o, vr) in out.iter_mut().zip(vrs) {
            let x = self.values.real(*vr);
            if !x.is_finite() {
                return Err(self.not_finite(*vr, x));
            }
            *o = x;
        }
        Ok(())
    }

    /// FMI 3.0's independent variable `time` among the references of a get (a rare
    /// request, so the others are collected here).
    #[cold]
    fn get_reals_with_time(&mut self, vrs: &[u32], out: &mut [f64], time_vr: u32) -> Outcome {
        let others: Vec<u32> = vrs.iter().copied().filter(|v| *v != time_vr).collect();
        let time = self.time;
        let values = self.get(&others, BaseType::Real)?;
        for (o, vr) in out.iter_mut().zip(vrs) {
            *o = match values.slot(*vr) {
                Some(Value::Real(x)) => *x,
                _ => time,
            };
        }
        Ok(())
    }

    /// A set must not target FMI 3.0's independent variable.
    pub(crate) fn check_not_time(&self, vrs: &[u32]) -> Outcome {
        if self.version == FmiVersion::Fmi3
            && vrs.contains(&self.description().independent_reference())
        {
            return Err(Error::new(
                "'time' is the independent variable: it is set by fmi3SetTime (Model Exchange) \
                 or advanced by fmi3DoStep (Co-Simulation), never by a set",
            ));
        }
        Ok(())
    }

    fn all_known(&self, vrs: &[u32], want: BaseType) -> bool {
        vrs.iter().all(|vr| {
            self.access
                .get(*vr as usize)
                .is_some_and(|a| a.base_type == want)
        })
    }

    fn check_known(&self, vrs: &[u32], want: BaseType) -> Outcome {
        if !self.all_known(vrs, want) {
            for vr in vrs {
                self.check_vr(*vr, want)?;
            }
        }
        Ok(())
    }

    /// After a failed step the values may be what the model left behind: never report OK
    /// for a value that is not a number (the step's error said why).
    fn check_finite(&self, vrs: &[u32]) -> Outcome {
        for vr in vrs {
            if let Some(Value::Real(x)) = self.values.slot(*vr) {
                if !x.is_finite() {
                    return Err(self.not_finite(*vr, *x));
                }
            }
        }
        Ok(())
    }

    #[cold]
    fn not_finite(&self, vr: u32, x: f64) -> Error {
        let name = &self.model.description().variables()[vr as usize].name;
        Error::new(format!(
            "'{name}' is {x} (state {:?} at t = {}): no valid value to return",
            self.mode, self.time
        ))
    }

    /// Computes what a get in the current mode may read: the calculated values during
    /// initialisation, the outputs (and derivatives) after a step or a change of inputs,
    /// states or time.
    fn bring_up_to_date(&mut self, vrs: &[u32]) -> Outcome {
        if self.mode == InitializationMode && self.dirty {
            self.recompute()?;
        }
        let after_init = matches!(
            self.mode,
            StepComplete | Terminated | EventMode | ContinuousTimeMode
        );
        if after_init && self.outputs_stale {
            let fresh = self
                .model
                .update_outputs(&mut self.values, self.time, vrs)?;
            // No scan of every output here: what a get returns is checked below, on every
            // get, and that is the only way a value leaves the FMU.
            self.outputs_stale = !fresh;
        }
        if vrs
            .iter()
            .any(|vr| self.is_derivative.get(*vr as usize) == Some(&true))
        {
            // A get of der(x) in Model Exchange (or Co-Simulation: the same equations).
            self.model.derivatives(&mut self.values, self.time)?;
        }
        Ok(())
    }

    /// `fmi2SetXXX`: checks every reference, the causality/variability rules of the current
    /// phase, finiteness and [min, max] before changing anything.
    /// `value(k)` is the value for `vrs[k]` (produced on demand: this runs on every set of
    /// every step, so nothing is collected).
    pub(crate) fn set(&mut self, vrs: &[u32], value: impl Fn(usize) -> Value) -> Outcome {
        self.require(Call::Set)?;
        let phase = self.set_phase();
        let bit = access::bit(phase);
        if !self.admits_all(vrs, |k, a| a.admits(&value(k), bit)) {
            self.explain_set(vrs, &value, phase)?;
        }
        for (k, vr) in vrs.iter().enumerate() {
            *self.values.slot_mut(*vr).expect("checked") = value(k);
        }
        self.changed();
        Ok(())
    }

    /// [`Instance::set`] of Real values: the same checks in one pass over the packed table,
    /// and the values written in place (the most frequent call of a co-simulation).
    pub(crate) fn set_reals(&mut self, vrs: &[u32], vals: &[f64]) -> Outcome {
        self.require(Call::Set)?;
        let phase = self.set_phase();
        let bit = access::bit(phase);
        if !self.admits_all(vrs, |k, a| a.admits_real(vals[k], bit)) {
            self.explain_set(vrs, &|k| Value::Real(vals[k]), phase)?;
        }
        for (vr, x) in vrs.iter().zip(vals) {
            self.values.set_real(*vr, *x);
        }
        self.changed();
        Ok(())
    }

    /// The packed table's verdict on a set (this runs on every set of every step): every
    /// reference known, `admits(k, access)` for the k-th, and none twice, found in one pass
    /// by marking each reference with this call's stamp. On `false` the detailed checks say
    /// what is wrong.
    fn admits_all(&mut self, vrs: &[u32], admits: impl Fn(usize, &Access) -> bool) -> bool {
        self.next_stamp();
        let (access, marks, stamp) = (&self.access, &mut self.marks, self.stamp);
        vrs.iter().enumerate().all(|(k, vr)| {
            let i = *vr as usize;
            match access.get(i) {
                // `marks` has the table's length.
                Some(a) if admits(k, a) && marks[i] != stamp => {
                    marks[i] = stamp;
                    true
                }
                _ => false,
            }
        })
    }

    /// After a set: while stepping only inputs and tunable parameters can change, and the
    /// outputs that depend on them directly are recomputed before the next get.
    fn changed(&mut self) {
        if matches!(self.mode, Instantiated | InitializationMode) {
            self.dirty = true;
        } else {
            self.invalidate();
        }
    }

    fn next_stamp(&mut self) {
        if self.stamp == u32::MAX {
            self.marks.fill(0);
            self.stamp = 0;
        }
        self.stamp += 1;
    }

    /// The first reason, in the order of `vrs`, why a set is refused (Ok if none).
    fn explain_set(
        &mut self,
        vrs: &[u32],
        value: &impl Fn(usize) -> Value,
        phase: SetPhase,
    ) -> Outcome {
        self.next_stamp();
        let mut duplicate = None;
        for vr in vrs {
            if let Some(mark) = self.marks.get_mut(*vr as usize) {
                if *mark == self.stamp && duplicate.is_none() {
                    duplicate = Some(*vr);
                }
                *mark = self.stamp;
            }
        }
        for (k, vr) in vrs.iter().enumerate() {
            let value = &value(k);
            let var = self.check_vr(*vr, value.base_type())?;
            if duplicate == Some(*vr) {
                return Err(Error::new(format!(
                    "value reference {vr} ('{}') appears twice in one call",
                    var.name
                )));
            }
            var.settable(phase).map_err(|why| {
                Error::new(format!(
                    "cannot set '{}' in state {:?}: {why}",
                    var.name, self.mode
                ))
            })?;
            check_number(var, value)
                .map_err(|why| Error::new(format!("cannot set '{}' to {why}", var.name)))?;
        }
        Ok(())
    }

    fn check_outputs_finite(&self) -> Outcome {
        for &vr in &self.computed {
            if let Some(Value::Real(x)) = self.values.slot(vr) {
                if !x.is_finite() {
                    let name = &self.model.description().variables()[vr as usize].name;
                    return Err(Error::new(format!(
                        "'{name}' became {x} at t = {}: the model produced a non-finite value",
                        self.time
                    )));
                }
            }
        }
        Ok(())
    }

    pub fn do_step(&mut self, t: f64, h: f64) -> Outcome {
        self.require(Call::DoStep)?;
        if !t.is_finite() {
            return Err(Error::new(format!(
                "currentCommunicationPoint {t} is not finite"
            )));
        }
        if !(h.is_finite() && h > 0.0) {
            return Err(Error::new(format!(
                "communicationStepSize must be finite and > 0, got {h}"
            )));
        }
        // The importer's clock and ours may differ by accumulated rounding only.
        let tol = 1e-8 * self.time.abs().max(1.0);
        if (t - self.time).abs() > tol {
            return Err(Error::new(format!(
                "currentCommunicationPoint {t} does not match the FMU's time {}",
                self.time
            )));
        }
        if let Some(stop) = self.stop_time {
            // Rounding of t + h (an importer's accumulated clock) is not a step past the end.
            let slack = 1e-9 * h + 4.0 * f64::EPSILON * stop.abs().max(1.0);
            if t + h > stop + slack {
                return Err(Error::new(format!(
                    "a step from {t} by {h} s ends at {} s, past the stop time {stop} s given \
                     in fmi2SetupExperiment",
                    t + h
                )));
            }
        }
        if let Err(e) = self.model.do_step(&mut self.values, t, h) {
            // Discard: the step was not done, the instance can be asked why (FMI 2.0's
            // StepFailed); anything else leaves it in the error state.
            self.mode = if e.status == Status::Discard {
                StepFailed
            } else {
                Mode::Error
            };
            return Err(e);
        }
        self.time = t + h;
        self.outputs_stale = true;
        if let Err(e) = self.check_outputs_finite() {
            self.mode = Mode::Error;
            return Err(e);
        }
        Ok(())
    }

    pub(crate) fn last_successful_time(&self) -> Outcome<f64> {
        self.require(Call::GetStatus)?;
        Ok(self.time)
    }

    pub fn status_query(&self) -> Outcome {
        self.require(Call::GetStatus)?;
        Err(Error::discard(
            "fmi2DoStep is synchronous in this FMU: there is never a pending step to ask about",
        ))
    }

    /// A mode change without work: the call checked against the state machine, then the mode.
    fn switch_mode(&mut self, call: Call, mode: Mode) -> Outcome {
        self.require(call)?;
        self.mode = mode;
        Ok(())
    }
}

mod derivative;
mod fmu_state;
mod model_exchange;
#[cfg(test)]
mod tests;
