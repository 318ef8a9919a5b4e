//! The Rosenbrock methods: ROS2 (2 stages, second order) and RODAS3 (4 stages, third order),
//! both L-stable, with the model's Jacobian when it has one (else forward differences).

use crate::{check_finite, rms, scale, tolerance, Error, Method, Rhs, Solver};
use crate::{MAX_STEPS_PER_CALL, SUBSTEP_SLACK};
use nalgebra::{DMatrix, DVector};

/// The point the step starts from: `t`, `y` and `f(t, y)`.
type Start<'a> = (f64, &'a DVector<f64>, &'a DVector<f64>);

/// `J = df/dy` at `(t, y)`: the model's own, or by forward differences (n evaluations, `yp`
/// and `fp` their scratch).
fn jacobian<F: Rhs>(
    f: &mut F,
    (t, y, f0): Start,
    jac: &mut DMatrix<f64>,
    (yp, fp): (&mut DVector<f64>, &mut DVector<f64>),
) -> Result<(), Error<F::Error>> {
    if let Some(r) = f.jacobian(t, y, jac) {
        return r.map_err(Error::Rhs);
    }
    yp.copy_from(y);
    for j in 0..y.len() {
        let d = f64::EPSILON.sqrt() * y[j].abs().max(1e-3);
        yp[j] = y[j] + d;
        f.eval(t, yp, fp)?;
        for i in 0..y.len() {
            jac[(i, j)] = (fp[i] - f0[i]) / d;
        }
        yp[j] = y[j];
    }
    Ok(())
}

/// `f_t = df/dt` at `(t, y)` by a forward difference (0 for an autonomous model).
fn time_derivative<F: Rhs>(
    f: &mut F,
    (t, y, f0): Start,
    ft: &mut DVector<f64>,
) -> Result<(), Error<F::Error>> {
    if f.autonomous() {
        ft.fill(0.0);
        return Ok(());
    }
    let dtime = f64::EPSILON.sqrt() * t.abs().max(1.0);
    f.eval(t + dtime, y, ft)?;
    *ft -= f0;
    *ft /= dtime;
    Ok(())
}

/// What one attempt of a step gives: the new state and the scaled RMS error estimate.
type Attempt<E> = Result<(DVector<f64>, f64), Error<E>>;

/// The point a step is attempted from: `y`, `f(t, y)`, the Jacobian, `df/dt`.
type Point<'a> = (
    &'a DVector<f64>,
    &'a DVector<f64>,
    &'a DMatrix<f64>,
    &'a DVector<f64>,
);

/// Both Rosenbrock methods over `[t0, t0 + h]`, by `s.method` (ROS2 for anything but RODAS3).
pub(crate) fn rosenbrock<F: Rhs>(
    f: &mut F,
    y: &mut DVector<f64>,
    span: (f64, f64),
    s: &Solver,
) -> Result<usize, Error<F::Error>> {
    let (m, tol) = (y.len(), s.tolerance);
    match s.method {
        Method::Rodas3 => adaptive(f, y, span, s, (Method::Rodas3, f64::cbrt), rodas3(m, tol)),
        _ => adaptive(f, y, span, s, (Method::Rosenbrock, f64::sqrt), ros2(m, tol)),
    }
}

/// The step control both methods share: per step `f(t, y)`, the Jacobian and `df/dt` once,
/// then attempts of `dt` (`attempt(f, t, dt, (y, f0, jac, ft))`) until one's error is within
/// the tolerance, the step factor `0.9 / root(err)` clamped to [0.2, 5], `root` the square or
/// cube root for an error estimate of first or second order.
fn adaptive<F: Rhs>(
    f: &mut F,
    y: &mut DVector<f64>,
    (t0, h): (f64, f64),
    s: &Solver,
    (method, root): (Method, fn(f64) -> f64),
    mut attempt: impl FnMut(&mut F, f64, f64, Point) -> Attempt<F::Error>,
) -> Result<usize, Error<F::Error>> {
    tolerance::<F::Error>(s)?;
    let m = y.len();
    let t_end = t0 + h;
    let (mut t, mut dt, mut steps) = (t0, h.min(s.max_step), 0);
    let mut jac = DMatrix::zeros(m, m);
    let (mut f0, mut ft, mut yp, mut fp) = (
        DVector::zeros(m),
        DVector::zeros(m),
        DVector::zeros(m),
        DVector::zeros(m),
    );
    if m == 0 {
        // Nothing to integrate (and nalgebra's LU has no empty solve): one evaluation, for
        // a right-hand side with side effects, and the interval is done.
        f.eval(t0, y, &mut f0)?;
        return Ok(1);
    }
    while t < t_end {
        if steps >= MAX_STEPS_PER_CALL {
            return Err(Error::StepLimit { method, t });
        }
        f.eval(t, y, &mut f0)?;
        jacobian(f, (t, y, &f0), &mut jac, (&mut yp, &mut fp))?;
        time_derivative(f, (t, y, &f0), &mut ft)?;
        loop {
            let last = t + dt >= t_end - SUBSTEP_SLACK * dt;
            if last {
                dt = t_end - t;
            }
            let (y_new, err) = attempt(f, t, dt, (y, &f0, &jac, &ft))?;
            if !err.is_finite() {
                return Err(Error::NonFinite {
                    t,
                    state: y.as_slice().to_vec(),
                });
            }
            let factor = if err == 0.0 {
                5.0
            } else {
                (0.9 / root(err)).clamp(0.2, 5.0)
            };
            if err <= 1.0 {
                y.copy_from(&y_new);
                check_finite(t + dt, y)?;
                t = if last { t_end } else { t + dt };
                steps += 1;
                dt = (dt * factor).min(s.max_step);
                break;
            }
            dt *= factor;
            if dt < 1e-14 * t.abs().max(1.0) {
                return Err(Error::StepTooSmall { method, t, dt });
            }
        }
    }
    Ok(steps)
}

/// ROS2's attempts: `W = I - gamma h J`, `W k1 = f(t, y) + gamma h f_t`,
/// `W k2 = f(t + h, y + h k1) - 2 k1 - gamma h f_t`, `y1 = y + h (3/2 k1 + 1/2 k2)`,
/// `gamma = 1 + 1/sqrt(2)`; the error is `y1` minus the first-order `y + h k1`, controlled
/// like Dormand-Prince's (mixed absolute/relative).
fn ros2<F: Rhs>(m: usize, tol: f64) -> impl FnMut(&mut F, f64, f64, Point) -> Attempt<F::Error> {
    let gamma = 1.0 + std::f64::consts::FRAC_1_SQRT_2;
    let mut f1 = DVector::zeros(m);
    let mut yp = DVector::zeros(m);
    move |f: &mut F, t: f64, dt: f64, (y, f0, jac, ft): Point| {
        let lu = (DMatrix::identity(m, m) - jac * (gamma * dt)).lu();
        f1.copy_from(f0);
        f1.axpy(gamma * dt, ft, 1.0);
        let k1 = lu.solve(&f1).ok_or(Error::Singular { t })?;
        yp.copy_from(y);
        yp.axpy(dt, &k1, 1.0);
        f.eval(t + dt, &yp, &mut f1)?;
        f1.axpy(-2.0, &k1, 1.0);
        f1.axpy(-gamma * dt, ft, 1.0);
        let k2 = lu.solve(&f1).ok_or(Error::Singular { t })?;
        // y_new = y + dt (1.5 k1 + 0.5 k2); error = y_new - (y + dt k1).
        let mut err = 0.0;
        for i in 0..m {
            let e = dt * 0.5 * (k1[i] + k2[i]);
            let y_new = y[i] + dt * (1.5 * k1[i] + 0.5 * k2[i]);
            err += (e / scale(tol, y[i], y_new)).powi(2);
        }
        let mut y_new = y.clone();
        y_new.axpy(1.5 * dt, &k1, 1.0);
        y_new.axpy(0.5 * dt, &k2, 1.0);
        Ok((y_new, rms(err, m)))
    }
}

/// RODAS3's coefficients (Sandu et al., Atmos. Environ. 31, 1997), in the form
/// `(I/(gamma h) - J) k_i = f(t + alpha_i h, y + sum_j a_ij k_j) + sum_j c_ij / h k_j +
/// gamma_i h f_t`, `y1 = y + sum m_i k_i`, error `sum e_i k_i`. Row `i` of `a` and `c` holds
/// the coefficients of stages before `i`; `NEW_F[i]`: whether stage `i` evaluates `f` (else
/// it reuses the last evaluation).
const RODAS3_GAMMA: f64 = 0.5;
const A: [[f64; 3]; 4] = [[0.0; 3], [0.0, 0.0, 0.0], [2.0, 0.0, 0.0], [2.0, 0.0, 1.0]];
const C: [[f64; 3]; 4] = [
    [0.0; 3],
    [4.0, 0.0, 0.0],
    [1.0, -1.0, 0.0],
    [1.0, -1.0, -8.0 / 3.0],
];
const NEW_F: [bool; 4] = [true, false, true, true];
const M: [f64; 4] = [2.0, 0.0, 1.0, 1.0];
const E: [f64; 4] = [0.0, 0.0, 0.0, 1.0];
const ALPHA: [f64; 4] = [0.0, 0.0, 1.0, 1.0];
const GAMMA: [f64; 4] = [0.5, 1.5, 0.0, 0.0];

/// RODAS3's attempts, with error control (the error estimate is second order: the
/// step factor uses its third root).
fn rodas3<F: Rhs>(m: usize, tol: f64) -> impl FnMut(&mut F, f64, f64, Point) -> Attempt<F::Error> {
    let (mut yp, mut fs) = (DVector::zeros(m), DVector::zeros(m));
    let mut k: Vec<DVector<f64>> = (0..4).map(|_| DVector::zeros(m)).collect();
    move |f: &mut F, t: f64, dt: f64, (y, f0, jac, ft): Point| {
        let lu = (DMatrix::identity(m, m) / (RODAS3_GAMMA * dt) - jac).lu();
        fs.copy_from(f0);
        for i in 0..4 {
            if i > 0 && NEW_F[i] {
                yp.copy_from(y);
                for (j, kj) in k.iter().enumerate().take(i) {
                    if A[i][j] != 0.0 {
                        yp.axpy(A[i][j], kj, 1.0);
                    }
                }
                f.eval(t + ALPHA[i] * dt, &yp, &mut fs)?;
            }
            let mut rhs = fs.clone();
            for (j, kj) in k.iter().enumerate().take(i) {
                if C[i][j] != 0.0 {
                    rhs.axpy(C[i][j] / dt, kj, 1.0);
                }
            }
            if GAMMA[i] != 0.0 {
                rhs.axpy(GAMMA[i] * dt, ft, 1.0);
            }
            k[i] = lu.solve(&rhs).ok_or(Error::Singular { t })?;
        }
        let mut err = 0.0;
        for i in 0..m {
            let step: f64 = (0..4).map(|j| M[j] * k[j][i]).sum();
            let e: f64 = (0..4).map(|j| E[j] * k[j][i]).sum();
            err += (e / scale(tol, y[i], y[i] + step)).powi(2);
        }
        let mut y_new = y.clone();
        for (j, kj) in k.iter().enumerate() {
            if M[j] != 0.0 {
                y_new.axpy(M[j], kj, 1.0);
            }
        }
        Ok((y_new, rms(err, m)))
    }
}
