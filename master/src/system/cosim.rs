//! Co-Simulation: every FMU steps over the communication step with its inputs held.
//!
//! - **Jacobi**: at `t_k` the connected values are propagated in evaluation order (so
//!   feedthrough outputs see their inputs at `t_k`), every input is set, then all step.
//! - **Gauss-Seidel**: components set their inputs and step one after the other in that
//!   order, each seeing the values its predecessors reached at `t_{k+1}`.

use super::experiment::Experiment;
use super::record::{Recorder, Sampler};
use super::{Algorithm, Progress, System};
use crate::error::Result;
use crate::fmu::Step;

impl System {
    pub(super) fn co_simulate(
        &mut self,
        x: &Experiment,
        sampler: &mut Sampler,
        rec: &mut dyn Recorder,
        progress: &mut Progress,
    ) -> Result<()> {
        let h = x.h;
        for k in 0..x.steps {
            let t = x.time(k);
            let at = |e: crate::Error| e.context(format!("at t = {t}"));
            // The first FMU that asks to end the simulation, and the time it reached.
            let mut ended: Option<(usize, f64)> = None;
            let mut note = |c: usize, step: Step| {
                if let (Step::Terminated { at }, None) = (step, ended) {
                    ended = Some((c, at));
                }
            };
            self.apply_inputs(t).map_err(at)?;
            match x.algorithm {
                Algorithm::Jacobi => {
                    self.propagate().map_err(at)?;
                    self.write_back_links()?;
                    for (k, c) in self.components.iter_mut().enumerate() {
                        note(k, c.instance.do_step(t, h).map_err(at)?);
                    }
                }
                Algorithm::GaussSeidel => {
                    for n in 0..self.order.len() {
                        let c = self.order[n];
                        self.write_inputs(c)?;
                        note(c, self.components[c].instance.do_step(t, h).map_err(at)?);
                        self.read_outputs(c)?;
                    }
                }
            }
            if let Some((c, reached)) = ended {
                // The run ends where that FMU stopped, with its last interval recorded.
                self.ended = Some((self.components[c].name.clone(), reached));
                self.propagate()?;
                sampler.sample(self, reached, rec)?;
                return Ok(());
            }
            if (k + 1) % x.every == 0 {
                // Feedthrough outputs reflect the inputs at the new time.
                self.propagate()?;
                sampler.sample(self, x.time(k + 1), rec)?;
            }
            progress.step(&self.name, x, k, t + h);
        }
        Ok(())
    }

    /// Inputs whose source comes later in the evaluation order were set from the source's
    /// previous values during a propagation: sets them again from the values just read.
    pub(super) fn write_back_links(&mut self) -> Result<()> {
        for li in 0..self.links.len() {
            if self.rank[self.links[li].src] > self.rank[self.links[li].dst] {
                self.write_link(li)?;
            }
        }
        Ok(())
    }
}
