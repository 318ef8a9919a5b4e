//! Integrators used inside `fmi2DoStep`: fixed-step RK4 (as both papers) and the adaptive
//! Dormand-Prince 5(4) pair with error control for stiffer configurations.

use nalgebra::DVector;

/// Which integrator `fmi2DoStep` uses (`solver.method`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Method {
    /// Classical RK4, sub-steps of at most `max_step`.
    Rk4,
    /// Dormand-Prince 5(4), steps of at most `max_step`, local error below `tolerance`.
    Dopri5,
    /// The L-stable 2-stage Rosenbrock method ROS2 (Verwer et al. 1999) with a
    /// finite-difference Jacobian and an embedded first-order error estimate: its step follows
    /// the accuracy asked for, not the highest modal frequency.
    Rosenbrock,
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Solver {
    pub method: Method,
    pub max_step: f64,
    pub tolerance: f64,
}

/// A communication step may ask for at most this many integrator steps: a huge step size
/// is refused instead of hanging the importer.
pub const MAX_STEPS_PER_CALL: usize = 10_000_000;

/// Relative slack when counting sub-steps: a step that exceeds a whole number of `max_step`
/// by rounding only (importers that keep time in integer nanoseconds pass 1 ms as
/// 0.0010000000000000009) takes that whole number of sub-steps, not one more.
pub const SUBSTEP_SLACK: f64 = 1e-9;

/// The number of sub-steps of at most `max_step` (up to [`SUBSTEP_SLACK`]) that cover `h`:
/// at least 1, and independent of the last few bits of `h` and `max_step`.
pub fn substeps(h: f64, max_step: f64) -> f64 {
    let ratio = h / max_step;
    let whole = ratio.round();
    if (ratio - whole).abs() <= SUBSTEP_SLACK * whole.max(1.0) {
        whole.max(1.0)
    } else {
        ratio.ceil().max(1.0)
    }
}

/// `dy/dt = f(t, y)`, written into `dy` (no allocation per evaluation); an error aborts the
/// integration.
pub trait Rhs {
    fn eval(&mut self, t: f64, y: &DVector<f64>, dy: &mut DVector<f64>) -> Result<(), String>;
}

fn check_finite(t: f64, y: &DVector<f64>) -> Result<(), String> {
    if y.iter().all(|v| v.is_finite()) {
        Ok(())
    } else {
        Err(format!(
            "the state became non-finite at t = {t}: {:?}",
            y.as_slice()
        ))
    }
}

/// Stage vectors an integrator reuses from one call to the next, so that a communication
/// step allocates nothing (an FMU keeps one; [`integrate`] makes a fresh one).
#[derive(Clone, Debug, Default)]
pub struct Scratch {
    vectors: Vec<DVector<f64>>,
}

impl Scratch {
    /// `count` vectors of length `m` (contents unspecified).
    fn take(&mut self, count: usize, m: usize) -> &mut [DVector<f64>] {
        if self.vectors.len() < count || self.vectors.iter().any(|v| v.len() != m) {
            self.vectors = (0..count.max(self.vectors.len()))
                .map(|_| DVector::zeros(m))
                .collect();
        }
        &mut self.vectors[..count]
    }
}

/// Advances `y` from `t0` to `t0 + h`. Returns the number of steps taken.
pub fn integrate(
    f: &mut impl Rhs,
    y: &mut DVector<f64>,
    t0: f64,
    h: f64,
    s: &Solver,
) -> Result<usize, String> {
    integrate_with(f, y, t0, h, s, &mut Scratch::default())
}

/// [`integrate`] with the stage vectors kept in `scratch`.
pub fn integrate_with(
    f: &mut impl Rhs,
    y: &mut DVector<f64>,
    t0: f64,
    h: f64,
    s: &Solver,
    scratch: &mut Scratch,
) -> Result<usize, String> {
    if !(s.max_step.is_finite() && s.max_step > 0.0) {
        return Err(format!("solver.maxStep must be > 0, got {}", s.max_step));
    }
    let needed = substeps(h, s.max_step);
    if needed > MAX_STEPS_PER_CALL as f64 {
        return Err(format!(
            "a step of {h} s needs {needed:.0} integrator steps of at most solver.maxStep = {} s, \
             more than the {MAX_STEPS_PER_CALL} allowed per fmi2DoStep",
            s.max_step
        ));
    }
    match s.method {
        Method::Rk4 => rk4(f, y, t0, h, needed as usize, scratch),
        Method::Dopri5 => dopri5(f, y, t0, h, s, scratch),
        Method::Rosenbrock => rosenbrock(f, y, t0, h, s),
    }
}

fn rk4(
    f: &mut impl Rhs,
    y: &mut DVector<f64>,
    t0: f64,
    h: f64,
    n: usize,
    scratch: &mut Scratch,
) -> Result<usize, String> {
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

/// The adaptive methods' tolerance, checked.
fn tolerance(s: &Solver) -> Result<f64, String> {
    if s.tolerance.is_finite() && s.tolerance > 0.0 {
        Ok(s.tolerance)
    } else {
        Err(format!("solver.tolerance must be > 0, got {}", s.tolerance))
    }
}

/// The error scale of one component: the tolerance, absolute and relative to the larger of
/// the old and the new value.
fn scale(tol: f64, old: f64, new: f64) -> f64 {
    tol + tol * old.abs().max(new.abs())
}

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

fn dopri5(
    f: &mut impl Rhs,
    y: &mut DVector<f64>,
    t0: f64,
    h: f64,
    s: &Solver,
    scratch: &mut Scratch,
) -> Result<usize, String> {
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
            return Err(format!("the adaptive solver needed more than {MAX_STEPS_PER_CALL} steps in one fmi2DoStep (t = {t})"));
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
        let err = (err / m as f64).sqrt();
        if !err.is_finite() {
            return Err(format!(
                "the state became non-finite at t = {t}: {:?}",
                y_new.as_slice()
            ));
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
            (0.9 * crate::math::pow(err, -0.2)).clamp(0.2, 5.0)
        };
        dt = (dt * factor).min(s.max_step);
        if dt < 1e-14 * t.abs().max(1.0) {
            return Err(format!("the adaptive solver's step fell below {dt:e} s at t = {t}: the model is too stiff or diverging"));
        }
    }
    Ok(steps)
}

/// `J = df/dy` at `(t, y)` by forward differences (n evaluations); `f0 = f(t, y)`.
fn jacobian(
    f: &mut impl Rhs,
    t: f64,
    y: &DVector<f64>,
    f0: &DVector<f64>,
    jac: &mut nalgebra::DMatrix<f64>,
    yp: &mut DVector<f64>,
    fp: &mut DVector<f64>,
) -> Result<(), String> {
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

/// ROS2: `W = I - gamma h J`, `W k1 = f(t, y) + gamma h f_t`,
/// `W k2 = f(t + h, y + h k1) - 2 k1 - gamma h f_t`, `y1 = y + h (3/2 k1 + 1/2 k2)`,
/// `gamma = 1 + 1/sqrt(2)` (`f_t` by a forward difference; 0 for the arm, whose torque is
/// held); the error is `y1` minus the first-order `y + h k1`, controlled like
/// Dormand-Prince's (mixed absolute/relative).
fn rosenbrock(
    f: &mut impl Rhs,
    y: &mut DVector<f64>,
    t0: f64,
    h: f64,
    s: &Solver,
) -> Result<usize, String> {
    let tol = tolerance(s)?;
    let gamma = 1.0 + std::f64::consts::FRAC_1_SQRT_2;
    let m = y.len();
    let t_end = t0 + h;
    let (mut t, mut dt, mut steps) = (t0, h.min(s.max_step), 0);
    let mut jac = nalgebra::DMatrix::zeros(m, m);
    let (mut f0, mut f1, mut ft, mut yp, mut fp) = (
        DVector::zeros(m),
        DVector::zeros(m),
        DVector::zeros(m),
        DVector::zeros(m),
        DVector::zeros(m),
    );
    while t < t_end {
        if steps >= MAX_STEPS_PER_CALL {
            return Err(format!("the Rosenbrock solver needed more than {MAX_STEPS_PER_CALL} steps in one fmi2DoStep (t = {t})"));
        }
        f.eval(t, y, &mut f0)?;
        jacobian(f, t, y, &f0, &mut jac, &mut yp, &mut fp)?;
        let dtime = f64::EPSILON.sqrt() * t.abs().max(1.0);
        f.eval(t + dtime, y, &mut ft)?;
        ft -= &f0;
        ft /= dtime;
        loop {
            let last = t + dt >= t_end - SUBSTEP_SLACK * dt;
            if last {
                dt = t_end - t;
            }
            let w = nalgebra::DMatrix::identity(m, m) - &jac * (gamma * dt);
            let lu = w.lu();
            f1.copy_from(&f0);
            f1.axpy(gamma * dt, &ft, 1.0);
            let k1 = lu
                .solve(&f1)
                .ok_or_else(|| format!("I - gamma h J is singular at t = {t}"))?;
            yp.copy_from(y);
            yp.axpy(dt, &k1, 1.0);
            f.eval(t + dt, &yp, &mut f1)?;
            f1.axpy(-2.0, &k1, 1.0);
            f1.axpy(-gamma * dt, &ft, 1.0);
            let k2 = lu
                .solve(&f1)
                .ok_or_else(|| format!("I - gamma h J is singular at t = {t}"))?;
            // y_new = y + dt (1.5 k1 + 0.5 k2); error = y_new - (y + dt k1).
            let mut err = 0.0;
            for i in 0..m {
                let e = dt * 0.5 * (k1[i] + k2[i]);
                let y_new = y[i] + dt * (1.5 * k1[i] + 0.5 * k2[i]);
                err += (e / scale(tol, y[i], y_new)).powi(2);
            }
            let err = (err / m as f64).sqrt();
            if !err.is_finite() {
                return Err(format!("the state became non-finite at t = {t}"));
            }
            let factor = if err == 0.0 {
                5.0
            } else {
                (0.9 / err.sqrt()).clamp(0.2, 5.0)
            };
            if err <= 1.0 {
                y.axpy(1.5 * dt, &k1, 1.0);
                y.axpy(0.5 * dt, &k2, 1.0);
                check_finite(t + dt, y)?;
                t = if last { t_end } else { t + dt };
                steps += 1;
                dt = (dt * factor).min(s.max_step);
                break;
            }
            dt *= factor;
            if dt < 1e-14 * t.abs().max(1.0) {
                return Err(format!(
                    "the Rosenbrock step fell below {dt:e} s at t = {t}"
                ));
            }
        }
    }
    Ok(steps)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Harmonic oscillator, exact solution cos t.
    struct Osc(usize);
    impl Rhs for Osc {
        fn eval(&mut self, _t: f64, y: &DVector<f64>, dy: &mut DVector<f64>) -> Result<(), String> {
            self.0 += 1;
            dy[0] = y[1];
            dy[1] = -y[0];
            Ok(())
        }
    }

    #[test]
    fn rk4_is_fourth_order() {
        let err = |n: usize| {
            let mut y = DVector::from_vec(vec![1.0, 0.0]);
            let s = Solver {
                method: Method::Rk4,
                max_step: 1.0 / n as f64,
                tolerance: 1e-6,
            };
            integrate(&mut Osc(0), &mut y, 0.0, 1.0, &s).unwrap();
            (y[0] - 1f64.cos()).abs()
        };
        let ratio = err(10) / err(20);
        assert!((ratio.log2() - 4.0).abs() < 0.2, "order {}", ratio.log2());
    }

    #[test]
    fn dopri5_meets_its_tolerance_with_few_steps() {
        for tol in [1e-4, 1e-8] {
            let mut y = DVector::from_vec(vec![1.0, 0.0]);
            let s = Solver {
                method: Method::Dopri5,
                max_step: 10.0,
                tolerance: tol,
            };
            let steps = integrate(&mut Osc(0), &mut y, 0.0, 10.0, &s).unwrap();
            assert!(
                (y[0] - 10f64.cos()).abs() < 100.0 * tol,
                "tol {tol}: error {}",
                (y[0] - 10f64.cos()).abs()
            );
            assert!(steps < 400, "{steps} steps");
        }
    }

    #[test]
    fn substep_count_ignores_rounding_of_the_step() {
        let ulps = |mut x: f64, n: i32| {
            for _ in 0..n.abs() {
                x = if n > 0 { x.next_up() } else { x.next_down() };
            }
            x
        };
        // libcosim's 1 ms: integer nanoseconds converted per point.
        let ns = (2_000_000.0 * 1e-9) - (1_000_000.0 * 1e-9);
        for h in [
            1e-3,
            ulps(1e-3, 4),
            ulps(1e-3, -4),
            ns,
            0.0010000000000000009,
        ] {
            assert_eq!(substeps(h, 1e-3), 1.0, "h = {h:e}");
            assert_eq!(substeps(4.0 * h, 1e-3), 4.0, "h = {h:e}");
        }
        assert_eq!(substeps(1e-3, ulps(1e-3, 3)), 1.0);
        // A real excess is a sub-step more; small steps take one.
        assert_eq!(substeps(1.001e-3, 1e-3), 2.0);
        assert_eq!(substeps(2.5e-3, 1e-3), 3.0);
        assert_eq!(substeps(1e-9, 1e-3), 1.0);
    }

    /// `y' = lambda (y - sin t) + cos t`, exact `y = sin t`, with `lambda = -1e6`: explicit
    /// methods need steps below 3e-6 s, the Rosenbrock method does not.
    struct Stiff(usize);
    impl Rhs for Stiff {
        fn eval(&mut self, t: f64, y: &DVector<f64>, dy: &mut DVector<f64>) -> Result<(), String> {
            self.0 += 1;
            dy[0] = -1e6 * (y[0] - t.sin()) + t.cos();
            Ok(())
        }
    }

    #[test]
    fn rosenbrock_steps_follow_accuracy_not_stiffness() {
        for tol in [1e-5, 1e-8] {
            let mut y = DVector::from_vec(vec![0.0]);
            let s = Solver {
                method: Method::Rosenbrock,
                max_step: 1.0,
                tolerance: tol,
            };
            let steps = integrate(&mut Stiff(0), &mut y, 0.0, 10.0, &s).unwrap();
            let err = (y[0] - 10f64.sin()).abs();
            assert!(err < 100.0 * tol, "tol {tol}: error {err}");
            // An explicit method is stable only below h = 2.8e-6 s: 3.6e6 steps. A
            // second-order method at 1e-8 needs a few 1e4 for accuracy alone.
            assert!(steps < 100_000, "tol {tol}: {steps} steps, explicit: 3.6e6");
        }
        // On the non-stiff oscillator it is as accurate as asked too.
        let mut y = DVector::from_vec(vec![1.0, 0.0]);
        let s = Solver {
            method: Method::Rosenbrock,
            max_step: 10.0,
            tolerance: 1e-7,
        };
        integrate(&mut Osc(0), &mut y, 0.0, 10.0, &s).unwrap();
        assert!((y[0] - 10f64.cos()).abs() < 1e-4, "{}", y[0] - 10f64.cos());
    }

    #[test]
    fn huge_steps_are_refused_not_run() {
        let mut y = DVector::from_vec(vec![1.0, 0.0]);
        let s = Solver {
            method: Method::Rk4,
            max_step: 1e-3,
            tolerance: 1e-6,
        };
        let mut f = Osc(0);
        assert!(integrate(&mut f, &mut y, 0.0, 1e6, &s)
            .unwrap_err()
            .contains("allowed"));
        assert_eq!(f.0, 0);
    }
}
