//! The model's range of validity, watched: linear assumed modes (and the second-order
//! kinematics built on them) hold for small deflections. A tip deflection beyond a tenth of
//! its link's length is warned of (the first time, then at most once per [`REPEAT`] seconds
//! of simulated time while it lasts); beyond the link's length the result means nothing and the call fails
//! (docs/fmus.md, "Range of validity").

/// The warning threshold, as a fraction of the link's length.
pub const WARN_FRACTION: f64 = 0.1;
/// While the deflection stays beyond the threshold, at most one warning per this many seconds
/// of simulated time.
pub const REPEAT: f64 = 1.0;

#[derive(Clone, Debug, Default)]
pub struct Validity {
    /// When the last warning was given (`None`: none yet).
    last: Option<f64>,
    pending: Option<String>,
}

impl Validity {
    /// Checks the tip deflections `(link, w(L), L)` at `time`.
    pub fn check(
        &mut self,
        tips: impl IntoIterator<Item = (usize, f64, f64)>,
        time: f64,
    ) -> Result<(), String> {
        let worst = tips
            .into_iter()
            .map(|(k, w, l)| (k, w, l, w.abs() / l))
            .max_by(|a, b| a.3.total_cmp(&b.3));
        let Some((k, w, l, ratio)) = worst else {
            return Ok(());
        };
        if ratio > 1.0 {
            return Err(format!(
                "at t = {time}: the tip of link {k} deflects {w:.4} m, beyond the link's length \
                 of {l} m: far outside the small deflections the model is valid for"
            ));
        }
        if ratio > WARN_FRACTION {
            let due = self.last.is_none_or(|t| time - t >= REPEAT || time < t);
            if due {
                self.last = Some(time);
                self.pending = Some(format!(
                    "at t = {time}: the tip of link {k} deflects {w:.4} m, {:.0} % of its length: \
                     beyond the {:.0} % the model's small-deflection assumption holds for \
                     (said again at most every {REPEAT} s while it lasts)",
                    100.0 * ratio,
                    100.0 * WARN_FRACTION
                ));
            }
        }
        Ok(())
    }

    /// The warning to report, once.
    pub fn take(&mut self) -> Option<String> {
        self.pending.take()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn warns_once_then_every_repeat_and_fails_beyond_the_length() {
        let mut v = Validity::default();
        v.check([(1, 0.01, 0.5)], 0.0).unwrap();
        assert!(v.take().is_none(), "2 %: fine");
        v.check([(1, 0.01, 0.5), (2, -0.06, 0.5)], 1.0).unwrap();
        let w = v.take().unwrap();
        assert!(w.contains("link 2") && w.contains("12 %"), "{w}");
        let mut again = 0;
        for k in 1..=2000 {
            v.check([(2, 0.06, 0.5)], 1.0 + k as f64 * 1e-3).unwrap();
            again += usize::from(v.take().is_some());
        }
        assert_eq!(again, 2, "once per {REPEAT} s of simulated time");
        assert!(v
            .check([(1, 0.6, 0.5)], 3.0)
            .unwrap_err()
            .contains("beyond the link's length"));
    }
}
