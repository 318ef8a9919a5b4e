//! The experiment of a run: start, stop, step and output interval from the options, the
//! system description or the first FMU's DefaultExperiment, checked, and counted in steps.

use super::{Algorithm, RunOptions, DEFAULT_MAX_ROWS};
use crate::error::Result;
use crate::ssd::Settings;
use model_description::read::ModelInfo;

/// A checked experiment: `steps` communication steps of `h` from `start`, a row every
/// `every` steps.
#[derive(Clone, Copy, Debug)]
pub(super) struct Experiment {
    pub start: f64,
    pub stop: f64,
    pub h: f64,
    pub steps: usize,
    pub every: usize,
    pub algorithm: Algorithm,
    /// The most rows the run may record.
    pub max_rows: usize,
}

/// Counts are whole numbers of steps up to rounding (the same 1e-9 rule as the FMUs'
/// sub-steps); a count beyond 2^53 steps cannot be kept exactly at all.
fn whole(ratio: f64, what: &str, h: f64) -> Result<usize> {
    let n = ratio.round();
    if !(n >= 1.0 && n <= 2f64.powi(53)) {
        return Err(format!(
            "{what} / step {h:?} = {ratio:e} steps: the step is too small (or too large)"
        )
        .into());
    }
    if (ratio - n).abs() > 1e-9 * n {
        return Err(format!("{what} is not a multiple of the step {h:?}").into());
    }
    Ok(n as usize)
}

impl Experiment {
    /// `lone`: one FMU run alone, whose experiment falls back to FMPy's `simulate_fmu`
    /// defaults where its DefaultExperiment is silent (a stop 1 s after the start, a step of a
    /// 500th of the run), as users of `fmpy simulate` and fmusim expect.
    pub fn resolve(
        o: &RunOptions,
        s: &Settings,
        first: Option<&ModelInfo>,
        lone: bool,
    ) -> Result<Self> {
        let default = first.map(|i| i.default_experiment).unwrap_or_default();
        let start = o
            .start
            .or(s.start_time)
            .or(default.start_time)
            .unwrap_or(0.0);
        let stop = o
            .stop
            .or(s.stop_time)
            .or(default.stop_time)
            .or(lone.then_some(start + 1.0))
            .ok_or("no stop time (give --stop)")?;
        let h = o
            .step
            .or(s.step_size)
            .or(default.step_size)
            .or(lone.then_some((stop - start) / 500.0))
            .ok_or("no step size (give --step)")?;
        let algorithm = match (o.algorithm, &s.algorithm) {
            (Some(a), _) => a,
            (None, Some(s)) => s.parse()?,
            (None, None) => Algorithm::GaussSeidel,
        };
        // `{:?}`: exponent notation, where `{}` would print 1e-320 with 320 digits.
        let valid =
            start.is_finite() && h.is_finite() && h > 0.0 && stop.is_finite() && stop > start;
        if !valid {
            return Err(format!(
                "invalid experiment: start {start:?}, stop {stop:?}, step {h:?} \
                 (the step must be > 0 and the stop after the start)"
            )
            .into());
        }
        let interval = o.output_interval.or(s.output_interval).unwrap_or(h);
        if !(interval.is_finite() && interval > 0.0) {
            return Err(format!("the output interval must be > 0, got {interval:?}").into());
        }
        let every = whole(
            interval / h,
            &format!("the output interval {interval:?}"),
            h,
        )?;
        let steps = whole(
            (stop - start) / h,
            &format!("stop - start = {:?}", stop - start),
            h,
        )?;
        let rows = steps / every + 1;
        let max_rows = o.max_rows.unwrap_or(DEFAULT_MAX_ROWS);
        if rows > max_rows {
            return Err(format!(
                "the run would record {rows} rows ((stop - start) / output interval + 1), more \
                 than the limit of {max_rows}: choose a larger output interval or raise the \
                 limit (--max-rows)"
            )
            .into());
        }
        Ok(Experiment {
            start,
            stop,
            h,
            steps,
            every,
            algorithm,
            max_rows,
        })
    }

    /// The time of communication point `k`.
    pub fn time(&self, k: usize) -> f64 {
        self.start + k as f64 * self.h
    }
}
