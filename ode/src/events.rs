//! State events: sign changes of event indicators `z(t, y)` inside an integrated interval,
//! located in time by false position with bisection. The master's continuous coupling (every
//! FMU's indicators) and the arm's own end stops in Co-Simulation use the same rules.

/// Events are located to this (relative above 1 s, absolute below) width of their bracket.
pub const EVENT_TIME_TOLERANCE: f64 = 1e-12;

/// Whether an indicator changed sign from `a` to `b`: from non-zero to zero or the other side
/// (a zero start is the state just after an event, not a new crossing).
pub fn crossed(a: f64, b: f64) -> bool {
    (a > 0.0 && b <= 0.0) || (a < 0.0 && b >= 0.0)
}

/// Whether any indicator changed sign from `a` to `b`.
pub fn crossing(a: &[f64], b: &[f64]) -> bool {
    a.iter().zip(b).any(|(x, y)| crossed(*x, *y))
}

/// Two instants the event rules take for the same one.
pub fn same_time(a: f64, b: f64) -> bool {
    (a - b).abs() <= EVENT_TIME_TOLERANCE * a.abs().max(1.0)
}

/// The earliest sign change in the bracket `[ta, tb]`, where `za` (at `ta`) and `zb` (at `tb`,
/// with the state `xb`) differ in sign for some indicator: `at(t)` gives the state and
/// indicators at `t` (integrating from `ta`). False position on the earliest linear crossing,
/// with a bisection whenever one end stays twice (so that the bracket at least halves every
/// other trial), until the bracket is within [`EVENT_TIME_TOLERANCE`]. Returns the time, state
/// and indicators just after the crossing (the right end of the last bracket).
pub fn locate<X, E>(
    (ta, za): (f64, &[f64]),
    (tb, xb, zb): (f64, X, Vec<f64>),
    mut at: impl FnMut(f64) -> Result<(X, Vec<f64>), E>,
) -> Result<(f64, X, Vec<f64>), E> {
    let (mut a, mut b) = (ta, tb);
    let (mut z_a, mut z_b, mut x_b) = (za.to_vec(), zb, xb);
    // > 0: the left end stayed that many times in a row; < 0: the right end.
    let mut stayed = 0i32;
    for _ in 0..400 {
        if b - a <= EVENT_TIME_TOLERANCE * b.abs().max(1.0) {
            break;
        }
        let tc = if stayed.abs() >= 2 {
            stayed = 0;
            0.5 * (a + b)
        } else {
            let mut tc = b;
            for (p, q) in z_a.iter().zip(&z_b) {
                if crossed(*p, *q) {
                    tc = tc.min(a + (*p / (p - q)).clamp(0.0, 1.0) * (b - a));
                }
            }
            let margin = 0.005 * (b - a);
            tc.clamp(a + margin, b - margin)
        };
        let (xc, zc) = at(tc)?;
        if crossing(&z_a, &zc) {
            (b, z_b, x_b) = (tc, zc, xc);
            stayed = stayed.max(0) + 1;
        } else {
            (a, z_a) = (tc, zc);
            stayed = stayed.min(0) - 1;
        }
    }
    Ok((b, x_b, z_b))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn crossings_count_from_nonzero() {
        assert!(crossed(1.0, -1.0) && crossed(1.0, 0.0) && crossed(-1.0, 1.0));
        assert!(!crossed(0.0, 1.0) && !crossed(0.0, -1.0) && !crossed(1.0, 2.0));
        assert!(crossing(&[1.0, 1.0], &[2.0, -1.0]) && !crossing(&[], &[]));
    }

    #[test]
    fn locates_the_earliest_of_two_roots_to_the_tolerance() {
        // z1 = 0.7 - t (root 0.7), z2 = (t - 0.3)(t + 5) with a curved path (root 0.3).
        let z = |t: f64| vec![0.7 - t, -(t - 0.3) * (t + 5.0)];
        let mut calls = 0;
        let (t, x, zt) = locate((0.0, &z(0.0)), (1.0, 1.0, z(1.0)), |t| {
            calls += 1;
            Ok::<_, ()>((t, z(t)))
        })
        .unwrap();
        assert!(t >= 0.3 && t - 0.3 <= 2.0 * EVENT_TIME_TOLERANCE, "{t}");
        assert_eq!(x, t);
        assert!(zt[1] <= 0.0 && zt[0] > 0.0);
        assert!(calls < 60, "{calls} evaluations");
    }
}
