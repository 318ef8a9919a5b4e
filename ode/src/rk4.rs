//! Classical RK4 with a fixed number of equal sub-steps.

use crate::{check_finite, Error, Rhs, Scratch};
use nalgebra::DVector;

pub(crate) fn rk4<F: Rhs>(
    f: &mut F,
    y: &mut DVector<f64>,
    (t0, h): (f64, f64),
    n: usize,
    scratch: &mut Scratch,
) -> Result<usize, Error<F::Error>> {
    let n = n.max(1);
    let dt = h / n as f64;
    let [k1, k2, k3, k4, ys] = scratch.take(5, y.len()) else {
        unreachable!("take returns the count asked for")
    };
    for k in 0..n {
        let t = t0 + k as f64 * dt;
        f.eval(t, y, k1)?;
        stage(ys, y, dt / 2.0, k1);
        f.eval(t + dt / 2.0, ys, k2)?;
        stage(ys, y, dt / 2.0, k2);
        f.eval(t + dt / 2.0, ys, k3)?;
        stage(ys, y, dt, k3);
        f.eval(t + dt, ys, k4)?;
        combine(
            y,
            [
                (dt / 6.0, &*k1),
                (dt / 3.0, k2),
                (dt / 3.0, k3),
                (dt / 6.0, k4),
            ],
        );
        check_finite(t + dt, y)?;
    }
    Ok(n)
}

/// `y += a1 k1 + ... + a4 k4`, added one term at a time as nalgebra's four `axpy(a, k, 1.0)`
/// did (`a k 1 + 1 y` per entry, the same bits), in one pass over the slices: at the arm's
/// dozen states its dimension bookkeeping cost more than the arithmetic (callgrind).
#[inline]
fn combine(y: &mut DVector<f64>, terms: [(f64, &DVector<f64>); 4]) {
    let [(a1, k1), (a2, k2), (a3, k3), (a4, k4)] = terms.map(|(a, k)| (a, k.as_slice()));
    let y = y.as_mut_slice();
    let m = y.len();
    let (k1, k2, k3, k4) = (&k1[..m], &k2[..m], &k3[..m], &k4[..m]);
    for i in 0..m {
        let mut v = y[i];
        v += a1 * k1[i];
        v += a2 * k2[i];
        v += a3 * k3[i];
        v += a4 * k4[i];
        y[i] = v;
    }
}

/// `ys = y + a k`: the state at which the next stage evaluates.
#[inline]
fn stage(ys: &mut DVector<f64>, y: &DVector<f64>, a: f64, k: &DVector<f64>) {
    for ((s, yi), ki) in ys
        .as_mut_slice()
        .iter_mut()
        .zip(y.as_slice())
        .zip(k.as_slice())
    {
        *s = a * *ki + *yi;
    }
}
