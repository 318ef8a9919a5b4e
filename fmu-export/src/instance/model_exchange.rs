//! Model Exchange: time, continuous states and their derivatives, nominals, event
//! indicators, event mode and discrete-state iteration, each checked against the state
//! machine and the table's counts.

use super::*;

impl<M: FmuModel> Instance<M> {
    fn check_count(&self, n: usize, what: &str) -> Outcome {
        if n == self.states.len() {
            Ok(())
        } else {
            Err(Error::new(format!(
                "{n} {what} passed, this FMU has {} continuous states",
                self.states.len()
            )))
        }
    }

    pub(crate) fn set_time(&mut self, t: f64) -> Outcome {
        self.require(Call::SetTime)?;
        if !t.is_finite() {
            return Err(Error::new(format!("time {t} is not finite")));
        }
        self.time = t;
        self.invalidate();
        Ok(())
    }

    pub(crate) fn set_continuous_states(&mut self, x: &[f64]) -> Outcome {
        self.require(Call::SetContinuousStates)?;
        self.check_count(x.len(), "states")?;
        if let Some(k) = x.iter().position(|v| !v.is_finite()) {
            return Err(Error::new(format!(
                "state {k} ('{}') is {}: not finite; the states are unchanged",
                self.model.description().variables()[self.states[k].0 as usize].name,
                x[k]
            )));
        }
        for ((state, _), v) in self.states.iter().zip(x) {
            self.values.set_real(*state, *v);
        }
        self.invalidate();
        Ok(())
    }

    /// One of the arrays of Model Exchange.
    pub(crate) fn get_array(&mut self, what: StateArray, out: &mut [f64]) -> Outcome {
        match what {
            StateArray::ContinuousStates => self.get_continuous_states(out),
            StateArray::Derivatives => self.get_derivatives(out),
            StateArray::Nominals => self.get_nominals(out),
            StateArray::EventIndicators => self.get_event_indicators(out),
        }
    }

    fn get_continuous_states(&mut self, out: &mut [f64]) -> Outcome {
        self.require(Call::GetContinuous)?;
        self.check_count(out.len(), "states")?;
        if self.mode == InitializationMode && self.dirty {
            self.recompute()?;
        }
        for ((state, _), o) in self.states.iter().zip(out) {
            *o = self.values.real(*state);
        }
        Ok(())
    }

    /// `fmi2GetDerivatives`: the model's right-hand side at the current time, states and
    /// inputs (the same one its Co-Simulation step integrates).
    fn get_derivatives(&mut self, out: &mut [f64]) -> Outcome {
        self.require(Call::GetContinuous)?;
        self.check_count(out.len(), "derivatives")?;
        self.read_computed(|i| &mut i.derivatives, out)
    }

    /// The computed Reals of the instance's `list` (derivatives, event indicators) brought up
    /// to date, checked finite and copied into `out`.
    fn read_computed(&mut self, list: fn(&mut Self) -> &mut Vec<u32>, out: &mut [f64]) -> Outcome {
        // Taken out for the call, which borrows the instance, and put back after it.
        let vrs = std::mem::take(list(self));
        let result = self
            .bring_up_to_date(&vrs)
            .and_then(|()| self.check_finite(&vrs));
        for (vr, o) in vrs.iter().zip(out) {
            *o = self.values.real(*vr);
        }
        *list(self) = vrs;
        result
    }

    fn get_nominals(&mut self, out: &mut [f64]) -> Outcome {
        self.require(Call::GetNominals)?;
        self.check_count(out.len(), "nominals")?;
        // No nominal attributes are declared: 1.0 each (never 0: CVode's absolute
        // tolerance is nominal x reltol).
        out.fill(1.0);
        Ok(())
    }

    /// The event indicators at the current time, states and inputs: variables the model
    /// computes like outputs (brought up to date on demand).
    fn get_event_indicators(&mut self, out: &mut [f64]) -> Outcome {
        self.require(Call::GetContinuous)?;
        if out.len() != self.indicators.len() {
            return Err(Error::new(format!(
                "{} event indicators asked for, this FMU has {} (numberOfEventIndicators)",
                out.len(),
                self.indicators.len()
            )));
        }
        self.read_computed(|i| &mut i.indicators, out)
    }

    pub fn enter_event_mode(&mut self) -> Outcome {
        self.switch_mode(Call::EnterEventMode, EventMode)
    }

    /// `fmi2NewDiscreteStates` / `fmi3UpdateDiscreteStates`: the model's discrete update at
    /// this time; one round is enough (no discrete state of ours depends on another's update),
    /// so `newDiscreteStatesNeeded` is false and the importer's event iteration ends.
    pub(crate) fn new_discrete_states(&mut self) -> Outcome<EventInfo> {
        self.require(Call::NewDiscreteStates)?;
        if self.dirty {
            self.recompute()?;
        }
        let mut before = std::mem::take(&mut self.states_before);
        before.clear();
        before.extend(self.states.iter().map(|(x, _)| self.values.real(*x)));
        self.model
            .update_discrete_states(&mut self.values, self.time)?;
        // A model may re-initialise its continuous states at an event (an impact reverses a
        // rate): the importer must read them again.
        let values_changed = self
            .states
            .iter()
            .zip(&before)
            .any(|((x, _), b)| self.values.real(*x).to_bits() != b.to_bits());
        self.states_before = before;
        if values_changed {
            self.invalidate();
        }
        self.check_outputs_finite()?;
        let next_event_time = self
            .model
            .next_event_time(&self.values, self.time)
            .filter(|t| t.is_finite() && *t > self.time);
        Ok(EventInfo {
            next_event_time,
            values_changed,
            ..EventInfo::default()
        })
    }

    /// Whether the FMU asked to end the simulation (FMI 2.0's `fmi2Terminated` status).
    pub fn terminated(&self) -> bool {
        false
    }

    pub fn enter_continuous_time_mode(&mut self) -> Outcome {
        self.switch_mode(Call::EnterContinuousTimeMode, ContinuousTimeMode)
    }

    /// `fmi2CompletedIntegratorStep`: nothing happens at steps (no events, no discrete
    /// states): no event and no termination (an importer must not loop into event mode,
    /// OMSimulator #1319).
    pub(crate) fn completed_integrator_step(&mut self) -> Outcome<StepEvent> {
        self.require(Call::CompletedIntegratorStep)?;
        Ok(StepEvent::default())
    }
}
