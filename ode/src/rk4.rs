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
        ys.copy_from(y);
        ys.axpy(dt / 2.0, k1, 1.0);
        f.eval(t + dt / 2.0, ys, k2)?;
        ys.copy_from(y);
        ys.axpy(dt / 2.0, k2, 1.0);
        f.eval(t + dt / 2.0, ys, k3)?;
        ys.copy_from(y);
        ys.axpy(dt, k3, 1.0);
        f.eval(t + dt, ys, k4)?;
        y.axpy(dt / 6.0, k1, 1.0);
        y.axpy(dt / 3.0, k2, 1.0);
        y.axpy(dt / 3.0, k3, 1.0);
        y.axpy(dt / 6.0, k4, 1.0);
        check_finite(t + dt, y)?;
    }
    Ok(n)
}
