//! Sampled-data control: any law of ours as a digital controller with sample period `T`
//! (`samplePeriod`; 0, the default, is the continuous law as before). The law is evaluated at
//! the sample instants `k T` from the inputs there, and its outputs are held in between:
//!
//! - **Co-Simulation**: at a communication point on a sample instant the outputs follow the
//!   inputs set there; at a point that passed one or more instants since the last sample, the
//!   law is evaluated once with the inputs of that point (a communication step longer than `T`
//!   cannot see the inputs in between); at other points the outputs are held.
//! - **Model Exchange**: time events at the sample instants (`nextEventTime`); the law is
//!   evaluated in event mode, and the outputs are held in continuous-time mode.
//!
//! The law's own continuous states (the feedforward's nominal deflections) are integrated as
//! before: only what the controller outputs is sampled.

use fmu_export::declare::{real, ScalarVariable};
use fmu_export::{Interface, Values};

/// The `samplePeriod` parameter every controller FMU declares after its law's variables.
pub fn variable() -> ScalarVariable {
    real(
        "samplePeriod",
        "Sample period of the law: 0 = continuous (the outputs follow the inputs at once); T > 0 \
         = a digital controller, its inputs sampled at multiples of T and its outputs held in \
         between (time events in Model Exchange)",
    )
    .fixed(0.0)
    .unit("s")
    .min(0.0)
}

/// A law's sampling: its period's value reference, the interface, the last instant taken.
#[derive(Clone, Debug)]
pub struct Sampling {
    pub period: u32,
    interface: Interface,
    /// `k` of the last sample instant `k T` evaluated (none yet: -1). A float, as the ratio
    /// of time to period it comes from: an importer may set any time, and `time / T` beyond
    /// the range of an integer overflowed `k + 1` (found by fuzzing, tools/fuzz.sh).
    last: f64,
}

/// Sample instants are multiples of `T` up to this relative slack (an importer's clock).
const SLACK: f64 = 1e-9;

impl Sampling {
    pub fn new(period: u32, interface: Interface) -> Self {
        Sampling {
            period,
            interface,
            last: -1.0,
        }
    }

    /// The period; 0: continuous.
    pub fn period(&self, v: &Values) -> f64 {
        v.real(self.period)
    }

    /// The index of the last sample instant at or before `time`, and whether `time` is one.
    fn instant(period: f64, time: f64) -> (f64, bool) {
        let ratio = time / period;
        let k = (ratio + SLACK).floor();
        (k, (ratio - k).abs() <= SLACK * k.max(1.0))
    }

    /// Whether the law must be evaluated at `time` before its outputs are read.
    pub fn evaluate_now(&mut self, v: &Values, time: f64, event_mode: bool) -> bool {
        let period = self.period(v);
        if period == 0.0 {
            return true;
        }
        if self.interface == Interface::ModelExchange && !event_mode {
            return false;
        }
        let (k, on_instant) = Self::instant(period, time);
        let now = k > self.last || (k == self.last && on_instant);
        if now {
            self.last = k;
        }
        now
    }

    /// The next sample instant after `time` (Model Exchange's next time event).
    pub fn next_instant(&self, v: &Values, time: f64) -> Option<f64> {
        let period = self.period(v);
        if period == 0.0 || self.interface != Interface::ModelExchange {
            return None;
        }
        let (k, _) = Self::instant(period, time);
        // Past 2^53 periods the next instant is no longer a different number: no time event
        // then, rather than one at the present time for ever.
        let next = (k.max(self.last) + 1.0) * period;
        (next.is_finite() && next > time).then_some(next)
    }

    /// For FMU state: the last instant taken.
    pub fn state(&self) -> f64 {
        self.last
    }

    pub fn restore(&mut self, last: f64) {
        self.last = last;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use fmu_export::ModelDescription;

    fn values(period: f64) -> (Values, u32) {
        let mut md = ModelDescription::new("x", "x", "");
        let vr = md.add(variable());
        let mut v = Values::from_start(&md);
        v.set_real(vr, period);
        (v, vr)
    }

    #[test]
    fn co_simulation_samples_on_and_after_the_instants() {
        let (v, vr) = values(1e-3);
        let mut s = Sampling::new(vr, Interface::CoSimulation);
        // Communication points every 0.25 ms: an evaluation at every multiple of 1 ms (and
        // again when the inputs change there), held in between.
        let points: Vec<bool> = [0.0, 0.0, 0.25e-3, 0.5e-3, 0.75e-3, 1e-3, 1e-3, 1.25e-3]
            .iter()
            .map(|t| s.evaluate_now(&v, *t, false))
            .collect();
        assert_eq!(points, [true, true, false, false, false, true, true, false]);
        // A communication step of 2.5 ms passes two instants: one evaluation at its end.
        assert!(s.evaluate_now(&v, 3.75e-3, false));
        assert!(!s.evaluate_now(&v, 3.9e-3, false));
        // An importer's clock off by rounding is still on the instant.
        assert!(s.evaluate_now(&v, 0.004_000_000_000_000_1, false));
    }

    #[test]
    fn model_exchange_samples_in_event_mode_only() {
        let (v, vr) = values(0.5);
        let mut s = Sampling::new(vr, Interface::ModelExchange);
        assert!(s.evaluate_now(&v, 0.0, true));
        assert_eq!(s.next_instant(&v, 0.0), Some(0.5));
        assert!(
            !s.evaluate_now(&v, 0.5, false),
            "continuous-time mode holds"
        );
        assert!(s.evaluate_now(&v, 0.5, true));
        assert_eq!(s.next_instant(&v, 0.5), Some(1.0));
        let (c, vr) = values(0.0);
        let mut s = Sampling::new(vr, Interface::ModelExchange);
        assert!(s.evaluate_now(&c, 0.3, false), "continuous: always");
        assert_eq!(s.next_instant(&c, 0.3), None);
    }

    /// Found by fuzzing (tools/fuzz.sh, target fmi_controller): a time of 1e300 s (an
    /// importer's fmi3SetTime) overflowed the sample index; times beyond the period's
    /// resolution now have no next instant, and the ordinary ones keep theirs.
    #[test]
    fn times_beyond_any_sample_index_neither_overflow_nor_repeat() {
        let (v, vr) = values(1e-3);
        for t in [1e300, f64::MAX, 2f64.powi(60) * 1e-3] {
            let mut s = Sampling::new(vr, Interface::ModelExchange);
            assert!(s.evaluate_now(&v, t, true));
            assert_eq!(s.next_instant(&v, t), None, "t = {t}");
        }
        let mut s = Sampling::new(vr, Interface::ModelExchange);
        assert!(s.evaluate_now(&v, 0.0, true));
        assert_eq!(s.next_instant(&v, 2.5e-3), Some(3e-3));
        assert_eq!(s.next_instant(&v, f64::NAN), None);
    }
}
