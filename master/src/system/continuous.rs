//! Continuous coupling: every FMU as Model Exchange, their states integrated by the master
//! as one ODE, the outputs propagated to the inputs at every stage of the integrator.

use super::experiment::Experiment;
use super::record::{Recorder, Sampler};
use super::{Progress, System};
use crate::error::{Error, Result};
use nalgebra::DVector;
use ode::{integrate, Method, Rhs, Solver};

impl System {
    /// Adaptive Dormand-Prince with `tolerance` (relative and absolute), steps of at most the
    /// communication step; without a tolerance, fixed-step RK4 at the communication step.
    pub(super) fn integrate(
        &mut self,
        x: &Experiment,
        tolerance: Option<f64>,
        sampler: &mut Sampler,
        rec: &mut dyn Recorder,
        progress: &mut Progress,
    ) -> Result<()> {
        let h = x.h;
        let solver = match tolerance {
            Some(tolerance) => Solver {
                method: Method::Dopri5,
                max_step: h,
                tolerance,
            },
            None => Solver {
                method: Method::Rk4,
                max_step: h,
                tolerance: 1e-6,
            },
        };
        let mut state = DVector::zeros(self.state_counts.iter().sum());
        self.enter_continuous_time(&mut state)
            .map_err(|e| e.context("after initialisation"))?;
        for k in 0..x.steps {
            let t = x.time(k);
            integrate(&mut ContinuousRhs { sys: self }, &mut state, t, h, &solver)
                .map_err(|e| Error::from(e).context(format!("at t = {t}")))?;
            // The accepted state at t_{k+1}, with every output propagated.
            self.set_continuous(x.time(k + 1), &state)?;
            for c in &mut self.components {
                let needed = c
                    .fmu
                    .info
                    .model_exchange
                    .as_ref()
                    .is_some_and(|m| m.needs_completed_integrator_step);
                if needed {
                    c.instance.completed_integrator_step()?;
                }
            }
            if (k + 1) % x.every == 0 {
                sampler.sample(self, x.time(k + 1), rec)?;
            }
            progress.step(&self.name, x, k, t + h);
        }
        Ok(())
    }

    /// Model Exchange after initialisation: the event iteration (FMUs with events are
    /// refused), continuous-time mode, and the initial states into `x`.
    fn enter_continuous_time(&mut self, x: &mut DVector<f64>) -> Result<()> {
        let mut offset = 0;
        for (c, &n) in self.components.iter_mut().zip(&self.state_counts) {
            let events = c.fmu.info.event_indicators;
            if events > 0 {
                return Err(format!(
                    "{} has {events} event indicators: continuous coupling handles FMUs \
                     without events only",
                    c.name
                )
                .into());
            }
            let mut iterations = 0;
            while c.instance.new_discrete_states()? {
                iterations += 1;
                if iterations > 100 {
                    return Err(format!(
                        "{}: the event iteration did not end in 100 rounds",
                        c.name
                    )
                    .into());
                }
            }
            c.instance.enter_continuous_time_mode()?;
            c.instance
                .get_continuous_states(&mut x.as_mut_slice()[offset..offset + n])?;
            offset += n;
        }
        Ok(())
    }

    /// Sets time and states of every FMU and propagates the outputs to the inputs in
    /// feedthrough order: the system at `(t, x)`.
    fn set_continuous(&mut self, t: f64, x: &DVector<f64>) -> Result<()> {
        let mut offset = 0;
        for (c, &n) in self.components.iter_mut().zip(&self.state_counts) {
            c.instance.set_time(t)?;
            if n > 0 {
                c.instance
                    .set_continuous_states(&x.as_slice()[offset..offset + n])?;
            }
            offset += n;
        }
        self.propagate()?;
        self.write_back_links()
    }
}

/// The whole system as one ODE: `dx/dt` of every FMU's states, with the outputs propagated
/// to the inputs at `(t, x)`.
struct ContinuousRhs<'a> {
    sys: &'a mut System,
}

impl Rhs for ContinuousRhs<'_> {
    type Error = Error;
    fn eval(&mut self, t: f64, x: &DVector<f64>, dx: &mut DVector<f64>) -> Result<()> {
        self.sys.set_continuous(t, x)?;
        let mut offset = 0;
        for (c, &n) in self.sys.components.iter_mut().zip(&self.sys.state_counts) {
            if n > 0 {
                c.instance
                    .get_derivatives(&mut dx.as_mut_slice()[offset..offset + n])?;
            }
            offset += n;
        }
        Ok(())
    }
}
