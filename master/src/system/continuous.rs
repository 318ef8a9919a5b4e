//! Continuous coupling: every FMU as Model Exchange, their states integrated by the master as
//! one ODE, the outputs propagated to the inputs at every stage of the integrator, and the
//! events of the FMUs handled as the standard describes them:
//!
//! - **time events** (`nextEventTime`): the integration stops at the earliest one;
//! - **state events**: after each communication step the event indicators are compared with
//!   their values at its start; a sign change (from nonzero to zero or the other sign) is
//!   located by the Illinois method, each trial integrating again from the start of the step,
//!   to [`ode::events::EVENT_TIME_TOLERANCE`]; the system is set to the state just after the crossing;
//! - **step events** (`completedIntegratorStep` asking for event mode);
//! - at an event: a row, event mode for every FMU, the event iteration (`newDiscreteStates` /
//!   `updateDiscreteStates` until no FMU needs another round, the connected values propagated
//!   after each round), continuous-time mode, the states read again, a second row at the same
//!   time (as FMPy writes them), and the integration restarted;
//! - `terminateSimulation` (in the event iteration or after a step) ends the run there.
//!
//! Sign changes are looked for at the end of each communication step: two crossings of one
//! indicator within one step cancel and are missed (a smaller `--step` resolves them).

use super::experiment::Experiment;
use super::record::{Recorder, Sampler};
use super::{Progress, System};
use crate::error::{Error, Result};
use nalgebra::DVector;
use ode::{integrate, Method, Rhs, Solver};

use ode::events::{crossing, same_time};

/// At most this many rounds of the event iteration at one instant.
const MAX_EVENT_ROUNDS: usize = 100;

/// Where the coupled system stands between calls.
struct Continuous {
    t: f64,
    x: DVector<f64>,
    /// The event indicators of every FMU that has some, concatenated, at `(t, x)`.
    z: Vec<f64>,
    /// The earliest time event an FMU asked for.
    next_time: Option<f64>,
    /// The time of the last recorded row (an event's second row stands for a grid row there).
    last_row: Option<f64>,
    rows: usize,
}

/// How handling an event ended.
#[derive(PartialEq)]
enum After {
    Continue,
    Terminated,
}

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
            Some(tolerance) => Solver::new(Method::Dopri5, h, tolerance),
            None => Solver::new(Method::Rk4, h, 1e-6),
        };
        let mut st = Continuous {
            t: x.start,
            x: DVector::zeros(self.state_counts.iter().sum()),
            z: Vec::new(),
            next_time: None,
            last_row: Some(x.start),
            rows: 1,
        };
        let mut limits = Limits {
            max_rows: x.max_rows,
            sampler,
            rec,
        };
        let after_init = self
            .start_continuous(&mut st)
            .map_err(|e| e.context("after initialisation"))?;
        if after_init == After::Terminated {
            return Ok(());
        }
        for k in 0..x.steps {
            let t1 = x.time(k + 1);
            while st.t < t1 && !same_time(st.t, t1) {
                // A whole communication step takes the step itself as its length (t1 - t is
                // not exactly h in floating point).
                let (target, dt) = match st.next_time {
                    Some(te) if te < t1 && !same_time(te, t1) => (te, te - st.t),
                    _ if st.t == x.time(k) => (t1, h),
                    _ => (t1, t1 - st.t),
                };
                let t = st.t;
                let at = |e: Error| e.context(format!("at t = {t}"));
                self.advance(&mut st, (target, dt), &solver).map_err(at)?;
                if self.after_step(&mut st, target, &mut limits).map_err(at)? == After::Terminated {
                    return Ok(());
                }
            }
            st.t = t1;
            if (k + 1) % x.every == 0 && st.last_row != Some(t1) {
                limits.sample(self, &mut st, t1)?;
            }
            progress.step(&self.name, x, k, t1);
        }
        Ok(())
    }

    /// Model Exchange right after initialisation at `t`: the event iteration and
    /// continuous-time mode (for [`System::linearize`]); an FMU that asks to terminate
    /// there is an error.
    pub(super) fn enter_continuous(&mut self, t: f64) -> Result<()> {
        let mut st = Continuous {
            t,
            x: DVector::zeros(self.state_counts.iter().sum()),
            z: Vec::new(),
            next_time: None,
            last_row: Some(t),
            rows: 1,
        };
        match self.start_continuous(&mut st)? {
            After::Continue => Ok(()),
            After::Terminated => Err("an FMU asked to terminate at initialisation".into()),
        }
    }

    /// Model Exchange after initialisation: the event iteration, continuous-time mode, the
    /// initial states and event indicators.
    fn start_continuous(&mut self, st: &mut Continuous) -> Result<After> {
        let summary = self.event_iteration(st.t)?;
        st.next_time = summary.next_time;
        if let Some(who) = summary.terminate {
            self.ended = Some((who, st.t));
            return Ok(After::Terminated);
        }
        self.continuous_time_mode(st)?;
        Ok(After::Continue)
    }

    /// Integrates from `st.t` by `dt` to `target`; at a sign change of an indicator, stops at the state
    /// just after the crossing (located) instead. Leaves the system set to the new `(t, x)`.
    fn advance(
        &mut self,
        st: &mut Continuous,
        (target, dt): (f64, f64),
        solver: &Solver,
    ) -> Result<()> {
        let (t0, x0) = (st.t, st.x.clone());
        integrate(&mut ContinuousRhs { sys: self }, &mut st.x, t0, dt, solver)?;
        self.set_continuous(target, &st.x)?;
        let z = self.indicators()?;
        if !crossing(&st.z, &z) {
            st.t = target;
            st.z = z;
            return Ok(());
        }
        let (te, xe, ze) = self.locate((t0, &x0, &st.z), (target, &st.x, &z), solver)?;
        self.set_continuous(te, &xe)?;
        (st.t, st.x, st.z) = (te, xe, ze);
        Ok(())
    }

    /// The earliest crossing in `[a, b]` ([`ode::events::locate`], integrating from `a`):
    /// the state and indicators just after it.
    #[allow(clippy::type_complexity)]
    fn locate(
        &mut self,
        (ta, xa, za): (f64, &DVector<f64>, &[f64]),
        (tb, xb, zb): (f64, &DVector<f64>, &[f64]),
        solver: &Solver,
    ) -> Result<(f64, DVector<f64>, Vec<f64>)> {
        ode::events::locate((ta, za), (tb, xb.clone(), zb.to_vec()), |tc| {
            let mut xc = xa.clone();
            integrate(
                &mut ContinuousRhs { sys: self },
                &mut xc,
                ta,
                tc - ta,
                solver,
            )?;
            self.set_continuous(tc, &xc)?;
            Ok((xc, self.indicators()?))
        })
    }

    /// After the integration reached `target` (or stopped at a state event): the integrator
    /// step is completed, and an event is handled if there is one.
    fn after_step(&mut self, st: &mut Continuous, target: f64, rows: &mut Limits) -> Result<After> {
        let state_event = st.t < target;
        let mut step_event = false;
        for k in 0..self.components.len() {
            let c = &mut self.components[k];
            let needed = c
                .fmu
                .info
                .model_exchange
                .as_ref()
                .is_some_and(|m| m.needs_completed_integrator_step);
            if needed {
                let (event, stop) = c.instance.completed_integrator_step()?;
                if stop {
                    self.ended = Some((self.components[k].name.clone(), st.t));
                    rows.sample(self, st, st.t)?;
                    return Ok(After::Terminated);
                }
                step_event |= event;
            }
        }
        let time_event = st.next_time.is_some_and(|te| same_time(te, st.t));
        if state_event || step_event || time_event {
            return self.event(st, rows);
        }
        Ok(After::Continue)
    }

    /// An event at `st.t`: a row before, the event iteration, a row after.
    fn event(&mut self, st: &mut Continuous, rows: &mut Limits) -> Result<After> {
        rows.sample(self, st, st.t)?;
        for c in &mut self.components {
            c.instance.enter_event_mode()?;
        }
        let summary = self.event_iteration(st.t)?;
        st.next_time = summary.next_time;
        if let Some(who) = summary.terminate {
            self.ended = Some((who, st.t));
            rows.sample(self, st, st.t)?;
            return Ok(After::Terminated);
        }
        self.continuous_time_mode(st)?;
        rows.sample(self, st, st.t)?;
        Ok(After::Continue)
    }

    /// The event iteration at `t`: rounds of `newDiscreteStates` over every FMU in order, the
    /// connected values propagated after each, until none needs another and no value that a
    /// link carries backwards (against the order, so read by its FMU before it changed) has
    /// changed in the round: then every FMU has seen its inputs' final values at `t`.
    fn event_iteration(&mut self, t: f64) -> Result<EventSummary> {
        let mut summary = EventSummary::default();
        for round in 0.. {
            if round == MAX_EVENT_ROUNDS {
                return Err(format!(
                    "the event iteration at t = {t} did not end in {MAX_EVENT_ROUNDS} rounds"
                )
                .into());
            }
            let back: Vec<usize> = (0..self.links.len())
                .filter(|&li| self.rank[self.links[li].src] > self.rank[self.links[li].dst])
                .collect();
            let carried: Vec<Vec<f64>> = back.iter().map(|&li| self.cache[li].clone()).collect();
            let mut again = false;
            summary.next_time = None;
            for k in 0..self.order.len() {
                let c = self.order[k];
                self.write_inputs(c)?;
                let info = self.components[c].instance.new_discrete_states()?;
                again |= info.new_discrete_states_needed;
                if info.terminate_simulation && summary.terminate.is_none() {
                    summary.terminate = Some(self.components[c].name.clone());
                }
                if let Some(te) = info
                    .next_event_time
                    .filter(|te| *te > t && !same_time(*te, t))
                {
                    summary.next_time = Some(summary.next_time.map_or(te, |n: f64| n.min(te)));
                }
                self.read_outputs(c)?;
            }
            self.write_back_links()?;
            again |= back
                .iter()
                .zip(&carried)
                .any(|(&li, before)| self.cache[li] != *before);
            if !again || summary.terminate.is_some() {
                break;
            }
        }
        Ok(summary)
    }

    /// Continuous-time mode for every FMU, its states read again (an event may have changed
    /// them), the system set there and the indicators read.
    fn continuous_time_mode(&mut self, st: &mut Continuous) -> Result<()> {
        let mut offset = 0;
        for (c, &n) in self.components.iter_mut().zip(&self.state_counts) {
            c.instance.enter_continuous_time_mode()?;
            c.instance
                .get_continuous_states(&mut st.x.as_mut_slice()[offset..offset + n])?;
            offset += n;
        }
        self.set_continuous(st.t, &st.x)?;
        st.z = self.indicators()?;
        Ok(())
    }

    /// The event indicators of every FMU that declares some, concatenated.
    fn indicators(&mut self) -> Result<Vec<f64>> {
        let mut z = Vec::new();
        for c in &mut self.components {
            let n = c.fmu.info.event_indicators;
            if n > 0 {
                let from = z.len();
                z.resize(from + n, 0.0);
                c.instance.get_event_indicators(&mut z[from..])?;
            }
        }
        Ok(z)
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
        self.apply_inputs(t)?;
        self.propagate()?;
        self.write_back_links()
    }
}

/// What the event iteration found.
#[derive(Default)]
struct EventSummary {
    /// The FMU that asked to end the simulation.
    terminate: Option<String>,
    next_time: Option<f64>,
}

/// Where rows go, and how many a run may record (events add rows).
struct Limits<'a> {
    max_rows: usize,
    sampler: &'a mut Sampler,
    rec: &'a mut dyn Recorder,
}

impl Limits<'_> {
    fn sample(&mut self, sys: &mut System, st: &mut Continuous, t: f64) -> Result<()> {
        st.rows += 1;
        if st.rows > self.max_rows {
            return Err(format!(
                "the run recorded {} rows (events add two each), more than the limit of {}: \
                 raise it (--max-rows) or look for chattering events near t = {t}",
                st.rows, self.max_rows
            )
            .into());
        }
        st.last_row = Some(t);
        self.sampler.sample(sys, t, self.rec)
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
