//! Classical RK4 with a fixed number of equal sub-steps.

use crate::{check_finite, Error, Rhs, Scratch};
use nalgebra::DVector;

pub(crate) fn rk4<F: Rhs>(
    f: &mut F,
    y: &mut DVector<f64>,
    t0: f64,
    h: f64,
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
        add_scaled(y, dt / 6.0, k1);
        add_scaled(y, dt / 3.0, k2);
        add_scaled(y, dt / 3.0, k3);
        add_scaled(y, dt / 6.0, k4);
        check_finite(t + dt, y)?;
    }
    Ok(n)
}

/// `y += a x` on the slices: nalgebra's `axpy(a, x, 1.0)` computes `a x 1 + 1 y` per entry,
/// the same bits, with its dimension bookkeeping costing more than the arithmetic at the
/// arm's dozen states (callgrind).
#[inline]
fn add_scaled(y: &mut DVector<f64>, a: f64, x: &DVector<f64>) {
    for (yi, xi) in y.as_mut_slice().iter_mut().zip(x.as_slice()) {
        *yi += a * *xi;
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
