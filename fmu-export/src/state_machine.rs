//! The state machines of FMI 2.0 and FMI 3.0: which call is allowed in which state, one table
//! per interface (FMI 2.0 Co-Simulation, section 4.2.4; Model Exchange, section 3.2.3), and
//! what FMI 3.0 changes in them ([`allowed`]). The logic that checks them is written once, in
//! [`crate::instance`].

use model_description::FmiVersion;

/// The interface an instance was created for (`fmuType` of `fmi2Instantiate`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Interface {
    ModelExchange,
    CoSimulation,
}

/// Declares [`Mode`] and `ANY`, every mode, from one list (so that the two cannot drift apart).
macro_rules! modes {
    ($($(#[$doc:meta])* $m:ident,)*) => {
        /// States of both state machines. `doStep` is synchronous, so the CS states
        /// `StepInProgress` and `StepCanceled` never occur; a panic or a model failure leads to
        /// `Error`, from which only get (for diagnostics), reset and free lead on.
        #[derive(Clone, Copy, Debug, PartialEq, Eq)]
        pub enum Mode {
            $($(#[$doc])* $m,)*
        }

        const ANY: &[Mode] = &[$(Mode::$m,)*];
    };
}

modes! {
    Instantiated,
    InitializationMode,
    /// Co-Simulation.
    StepComplete,
    /// Co-Simulation (never entered: a failed step is an error here).
    StepFailed,
    /// Model Exchange.
    EventMode,
    /// Model Exchange.
    ContinuousTimeMode,
    Terminated,
    Error,
}

/// The calls whose allowed states differ (the rest are allowed everywhere).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Call {
    /// fmi2SetDebugLogging, fmi2Reset, FMU state functions.
    Any,
    SetupExperiment,
    EnterInitializationMode,
    ExitInitializationMode,
    Terminate,
    Get,
    Set,
    DoStep,
    GetStatus,
    SetTime,
    SetContinuousStates,
    /// fmi2GetContinuousStates, fmi2GetDerivatives, fmi2GetEventIndicators.
    GetContinuous,
    /// fmi2GetNominalsOfContinuousStates (allowed from Instantiated on, FMI 2.0 section 3.2.3).
    GetNominals,
    EnterEventMode,
    NewDiscreteStates,
    EnterContinuousTimeMode,
    CompletedIntegratorStep,
}

use Mode::*;

/// Co-Simulation: the states each call is allowed in.
fn co_simulation(call: Call) -> &'static [Mode] {
    match call {
        Call::Any => ANY,
        Call::SetupExperiment | Call::EnterInitializationMode => &[Instantiated],
        Call::ExitInitializationMode => &[InitializationMode],
        Call::Terminate => &[StepComplete, StepFailed],
        Call::Get => &[
            InitializationMode,
            StepComplete,
            StepFailed,
            Terminated,
            Error,
        ],
        Call::Set => &[Instantiated, InitializationMode, StepComplete],
        Call::DoStep => &[StepComplete],
        Call::GetStatus => &[StepComplete, StepFailed, Terminated],
        Call::SetTime
        | Call::SetContinuousStates
        | Call::GetContinuous
        | Call::GetNominals
        | Call::EnterEventMode
        | Call::NewDiscreteStates
        | Call::EnterContinuousTimeMode
        | Call::CompletedIntegratorStep => &[],
    }
}

/// Model Exchange: the states each call is allowed in. Lenient where importers are known to
/// differ from the letter of the table (they read states before leaving initialisation):
/// states, derivatives and nominals can be read in initialization mode, states set in event
/// mode.
fn model_exchange(call: Call) -> &'static [Mode] {
    match call {
        Call::Any => ANY,
        Call::SetupExperiment | Call::EnterInitializationMode => &[Instantiated],
        Call::ExitInitializationMode => &[InitializationMode],
        Call::Terminate => &[EventMode, ContinuousTimeMode],
        Call::Get => &[
            InitializationMode,
            EventMode,
            ContinuousTimeMode,
            Terminated,
            Error,
        ],
        Call::Set => &[
            Instantiated,
            InitializationMode,
            EventMode,
            ContinuousTimeMode,
        ],
        Call::SetTime | Call::SetContinuousStates => &[EventMode, ContinuousTimeMode],
        Call::GetContinuous => &[
            InitializationMode,
            EventMode,
            ContinuousTimeMode,
            Terminated,
            Error,
        ],
        Call::GetNominals => &[
            Instantiated,
            InitializationMode,
            EventMode,
            ContinuousTimeMode,
            Terminated,
            Error,
        ],
        Call::EnterEventMode | Call::CompletedIntegratorStep => &[ContinuousTimeMode],
        Call::NewDiscreteStates | Call::EnterContinuousTimeMode => &[EventMode],
        Call::DoStep | Call::GetStatus => &[],
    }
}

/// The states `call` is allowed in for `interface` of FMI `version`; empty when the call
/// belongs to the other interface or is not a function of that version.
///
/// FMI 3.0's tables (sections 3.2 and 4.2 of the 3.0 standard), for an FMU without events,
/// clocks or structural parameters, are FMI 2.0's with three differences: there is no
/// `SetupExperiment` (`fmi3EnterInitializationMode` takes the experiment) and no `GetStatus`
/// (`fmi3DoStep` returns the last successful time), and Co-Simulation has no event mode
/// (`hasEventMode="false"`, so `fmi3EnterEventMode` is refused there). StepComplete stands
/// for FMI 3.0's Step Mode.
pub fn allowed(version: FmiVersion, interface: Interface, call: Call) -> &'static [Mode] {
    if version == FmiVersion::Fmi3 {
        match (call, interface) {
            (Call::SetupExperiment | Call::GetStatus, _) => return &[],
            (Call::EnterEventMode, Interface::CoSimulation) => return &[],
            _ => {}
        }
    }
    match interface {
        Interface::CoSimulation => co_simulation(call),
        Interface::ModelExchange => model_exchange(call),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_interface_refuses_the_others_calls() {
        for call in [Call::SetTime, Call::GetContinuous, Call::EnterEventMode] {
            assert!(allowed(FmiVersion::Fmi2, Interface::CoSimulation, call).is_empty());
        }
        assert!(allowed(FmiVersion::Fmi2, Interface::ModelExchange, Call::DoStep).is_empty());
        // ... and no state of one interface appears in the other's table.
        for call in [Call::Get, Call::Set, Call::Terminate] {
            assert!(!allowed(FmiVersion::Fmi2, Interface::CoSimulation, call).contains(&EventMode));
            assert!(
                !allowed(FmiVersion::Fmi2, Interface::ModelExchange, call).contains(&StepComplete)
            );
        }
    }
}
