//! Dormand-Prince 5(4) with error control and first-same-as-last stages.

use crate::{rms, scale, tolerance, Error, Method, Rhs, Scratch, Solver};
use crate::{MAX_STEPS_PER_CALL, SUBSTEP_SLACK};
use nalgebra::DVector;

// Dormand & Prince (1980) coefficients.
const C: [f64; 7] = [0.0, 1.0 / 5.0, 3.0 / 10.0, 4.0 / 5.0, 8.0 / 9.0, 1.0, 1.0];
const A: [[f64; 6]; 7] = [
    [0.0; 6],
    [1.0 / 5.0, 0.0, 0.0, 0.0, 0.0, 0.0],
    [3.0 / 40.0, 9.0 / 40.0, 0.0, 0.0, 0.0, 0.0],
    [44.0 / 45.0, -56.0 / 15.0, 32.0 / 9.0, 0.0, 0.0, 0.0],
    [
        19372.0 / 6561.0,
        -25360.0 / 2187.0,
        64448.0 / 6561.0,
        -212.0 / 729.0,
        0.0,
        0.0,
    ],
    [
        9017.0 / 3168.0,
        -355.0 / 33.0,
        46732.0 / 5247.0,
        49.0 / 176.0,
        -5103.0 / 18656.0,
        0.0,
    ],
    [
        35.0 / 384.0,
        0.0,
        500.0 / 1113.0,
        125.0 / 192.0,
        -2187.0 / 6784.0,
        11.0 / 84.0,
    ],
];
/// 5th-order weights minus the embedded 4th-order ones.
const E: [f64; 7] = [
    71.0 / 57600.0,
    0.0,
    -71.0 / 16695.0,
    71.0 / 1920.0,
    -17253.0 / 339200.0,
    22.0 / 525.0,
    -1.0 / 40.0,
];

pub(crate) fn dopri5<F: Rhs>(
    f: &mut F,
    y: &mut DVector<f64>,
    (t0, h): (f64, f64),
    s: &Solver,
    scratch: &mut Scratch,
) -> Result<usize, Error<F::Error>> {
    let tol = tolerance(s)?;
    let t_end = t0 + h;
    let mut t = t0;
    let mut dt = h.min(s.max_step);
    let mut steps = 0;
    let m = y.len();
    let (k, rest) = scratch.take(9, m).split_at_mut(7);
    let [ys, y_new] = rest else {
        unreachable!("take returns the count asked for")
    };
    f.eval(t, y, &mut k[0])?;
    while t < t_end {
        if steps >= MAX_STEPS_PER_CALL {
            return Err(Error::StepLimit {
                method: Method::Dopri5,
                t,
            });
        }
        // The same slack as the sub-step count: a remainder of rounding size is not a step.
        let last = t + dt >= t_end - SUBSTEP_SLACK * dt;
        if last {
            dt = t_end - t;
        }
        for stage in 1..7 {
            ys.copy_from(y);
            for (j, kj) in k.iter().enumerate().take(stage) {
                if A[stage][j] != 0.0 {
                    ys.axpy(dt * A[stage][j], kj, 1.0);
                }
            }
            f.eval(t + C[stage] * dt, ys, &mut k[stage])?;
        }
        // The seventh stage is evaluated at the 5th-order solution itself.
        y_new.copy_from(ys);
        let mut err = 0.0;
        for i in 0..m {
            let e: f64 = (0..7).map(|j| E[j] * k[j][i]).sum::<f64>() * dt;
            err += (e / scale(tol, y[i], y_new[i])).powi(2);
        }
        let err = rms(err, m);
        if !err.is_finite() {
            return Err(Error::NonFinite {
                t,
                state: y_new.as_slice().to_vec(),
            });
        }
        if err <= 1.0 {
            t = if last { t_end } else { t + dt };
            y.copy_from(y_new);
            k.swap(0, 6); // first-same-as-last
            steps += 1;
        }
        let factor = if err == 0.0 {
            5.0
        } else {
            (0.9 * libm::pow(err, -0.2)).clamp(0.2, 5.0)
        };
        dt = (dt * factor).min(s.max_step);
        if dt < 1e-14 * t.abs().max(1.0) {
            return Err(Error::StepTooSmall {
                method: Method::Dopri5,
                t,
                dt,
            });
        }
    }
    Ok(steps)
}
