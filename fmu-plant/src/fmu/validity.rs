//! The model's range of validity, watched: linear assumed modes hold for small deflections,
//! the second-order model of geometric stiffening for moderate ones. A tip deflection beyond
//! a tenth of its link's length (a fifth with stiffening) is warned of (the first time, then
//! at most once per [`REPEAT`] seconds of simulated time while it lasts); beyond the link's
//! length the result means nothing and the call fails (docs/fmus.md, "Range of validity").

/// The warning threshold, as a fraction of the link's length, of the papers' linear model:
/// against finite elements its error on tip deflection reaches about 10 % there.
pub const LINEAR_RANGE: f64 = 0.1;
/// The same with geometric stiffening (the second-order model): within 3.6 % of finite
/// elements up to a deflection of 21 % of the length, 11-15 % at 36 %.
pub const SECOND_ORDER_RANGE: f64 = 0.2;
/// While the deflection stays beyond the threshold, at most one warning per this many seconds
/// of simulated time.
pub const REPEAT: f64 = 1.0;

#[derive(Clone, Debug, Default)]
pub struct Validity {
    /// When the last warning was given (`None`: none yet).
    last: Option<f64>,
    /// The excursion beyond the range going on, if any: what its end reports.
    excursion: Option<Excursion>,
    /// The message to log, and whether it reports a deflection beyond the range now (only
    /// such a message makes the call return the Warning status when `returned`).
    pending: Option<(String, bool)>,
    /// Whether a warning is also returned as the call's status (`validity.warningStatus`);
    /// by default it is logged and the call returns OK, which strict importers need.
    pub returned: bool,
}

/// One stretch of time with a tip beyond its range: when it began, and its peak.
#[derive(Clone, Copy, Debug)]
struct Excursion {
    start: f64,
    link: usize,
    deflection: f64,
    ratio: f64,
    range: f64,
    at: f64,
}

/// A time printed to the nanosecond: an accumulated sub-step time would print as
/// 0.24543500000000001.
fn shown(time: f64) -> f64 {
    (time * 1e9).round() / 1e9
}

impl Validity {
    /// Checks the tip deflections `(link, w(L), L, range)` at `time`, `range` the fraction of
    /// the length the link's model holds for ([`LINEAR_RANGE`], [`SECOND_ORDER_RANGE`]).
    pub fn check(
        &mut self,
        tips: impl IntoIterator<Item = (usize, f64, f64, f64)>,
        time: f64,
    ) -> Result<(), String> {
        let time_shown = shown(time);
        // A time before the excursion began: the instance was reset, or a state restored.
        if self.excursion.is_some_and(|x| time < x.start) {
            self.excursion = None;
        }
        // The tip furthest beyond its length (an error), and the one furthest beyond its range.
        type Tip = (usize, f64, f64, f64, f64);
        let (mut longest, mut worst): (Option<Tip>, Option<Tip>) = (None, None);
        for (k, w, l, range) in tips {
            let tip = (k, w, l, range, w.abs() / l);
            if longest.is_none_or(|x| tip.4 > x.4) {
                longest = Some(tip);
            }
            if worst.is_none_or(|x| tip.4 / tip.3 > x.4 / x.3) {
                worst = Some(tip);
            }
        }
        if let Some((k, w, l, _, ratio)) = longest {
            if ratio > 1.0 {
                return Err(format!(
                    "at t = {time_shown}: the tip of link {k} deflects {w:.4} m, beyond the link's \
                     length of {l} m: far outside the small deflections the model is valid for"
                ));
            }
        }
        let Some((k, w, _, range, ratio)) = worst else {
            return Ok(());
        };
        if ratio <= range {
            // Back within range: the excursion's peak, once.
            if let Some(x) = self.excursion.take() {
                let m = format!(
                    "from t = {} to t = {time_shown}: the tip of link {} was beyond the {:.0} % \
                     of its length the model holds for; its peak: {:.4} m, {:.0} % of its \
                     length, at t = {}",
                    shown(x.start),
                    x.link,
                    100.0 * x.range,
                    x.deflection,
                    100.0 * x.ratio,
                    shown(x.at)
                );
                // Back within range: logged, and the call's status stays OK.
                self.pending = Some((m, false));
            }
            return Ok(());
        }
        let peak = Excursion {
            start: time,
            link: k,
            deflection: w,
            ratio,
            range,
            at: time,
        };
        match &mut self.excursion {
            None => self.excursion = Some(peak),
            Some(x) if ratio / range > x.ratio / x.range => {
                *x = Excursion {
                    start: x.start,
                    ..peak
                }
            }
            Some(_) => {}
        }
        if self.last.is_none_or(|t| time - t >= REPEAT || time < t) {
            self.last = Some(time);
            let m = format!(
                "at t = {time_shown}: the tip of link {k} deflects {w:.4} m, {:.0} % of its length: \
                 beyond the {:.0} % the model's small-deflection assumption holds for \
                 (said again at most every {REPEAT} s while it lasts; its peak when it ends)",
                100.0 * ratio,
                100.0 * range
            );
            self.pending = Some((m, true));
        }
        Ok(())
    }

    /// The warning to report, once.
    pub fn take(&mut self) -> Option<fmu_export::Warning> {
        let returned = self.returned;
        self.pending
            .take()
            .map(|(m, beyond)| fmu_export::Warning::new(m, returned && beyond))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn warns_once_then_every_repeat_and_fails_beyond_the_length() {
        const LIN: f64 = LINEAR_RANGE;
        let mut v = Validity::default();
        v.check([(1, 0.01, 0.5, LIN)], 0.0).unwrap();
        assert!(v.take().is_none(), "2 %: fine");
        v.check([(1, 0.01, 0.5, LIN), (2, -0.06, 0.5, LIN)], 1.0)
            .unwrap();
        let w = v.take().unwrap();
        assert!(
            matches!(w, fmu_export::Warning::Logged(_)),
            "logged, OK returned"
        );
        let w = w.message();
        assert!(w.contains("link 2") && w.contains("12 %"), "{w}");
        let mut again = 0;
        for k in 1..=2000 {
            v.check([(2, 0.06, 0.5, LIN)], 1.0 + k as f64 * 1e-3)
                .unwrap();
            again += usize::from(v.take().is_some());
        }
        assert_eq!(again, 2, "once per {REPEAT} s of simulated time");
        // Back within range: one warning with the excursion's peak.
        v.check([(2, 0.07, 0.5, LIN)], 3.5).unwrap();
        let _ = v.take();
        v.check([(2, 0.01, 0.5, LIN)], 3.6).unwrap();
        let end = v.take().unwrap();
        let end = end.message();
        assert!(
            end.contains("from t = 1 to t = 3.6")
                && end.contains("0.0700 m, 14 %")
                && end.contains("at t = 3.5"),
            "{end}"
        );
        v.check([(2, 0.01, 0.5, LIN)], 3.7).unwrap();
        assert!(v.take().is_none(), "said once");
        assert!(v
            .check([(1, 0.6, 0.5, LIN)], 3.0)
            .unwrap_err()
            .contains("beyond the link's length"));
    }

    #[test]
    fn a_stiffened_link_is_held_to_its_own_range() {
        const LIN: f64 = LINEAR_RANGE;
        const SECOND: f64 = SECOND_ORDER_RANGE;
        let mut v = Validity::default();
        v.check([(1, 0.06, 0.5, SECOND), (2, 0.04, 0.5, LIN)], 0.0)
            .unwrap();
        assert!(v.take().is_none(), "12 % stiffened, 8 % linear: fine");
        v.check([(1, 0.11, 0.5, SECOND), (2, 0.045, 0.5, LIN)], 5.0)
            .unwrap();
        v.returned = true;
        let w = v.take().unwrap();
        assert!(
            matches!(w, fmu_export::Warning::Returned(_)),
            "returned when asked"
        );
        let w = w.message();
        assert!(w.contains("link 1") && w.contains("beyond the 20 %"), "{w}");
        // The excursion's end is logged, but the tip is within range again: OK returned.
        v.check([(1, 0.05, 0.5, SECOND), (2, 0.02, 0.5, LIN)], 6.0)
            .unwrap();
        let end = v.take().unwrap();
        assert!(
            matches!(end, fmu_export::Warning::Logged(_)) && end.message().contains("its peak"),
            "{end:?}"
        );
        // The length is a bound whatever the range: a link past it fails even when another is
        // further beyond its range.
        let e = v
            .check([(1, 0.51, 0.5, SECOND), (2, 0.35, 0.5, LIN)], 9.0)
            .unwrap_err();
        assert!(e.contains("link 1"), "{e}");
    }
}
