use super::*;

/// Harmonic oscillator, exact solution cos t.
struct Osc(usize);
impl Rhs for Osc {
    type Error = String;
    fn eval(&mut self, _t: f64, y: &DVector<f64>, dy: &mut DVector<f64>) -> Result<(), String> {
        self.0 += 1;
        dy[0] = y[1];
        dy[1] = -y[0];
        Ok(())
    }
}

fn solver(method: Method, max_step: f64, tolerance: f64) -> Solver {
    Solver {
        method,
        max_step,
        tolerance,
    }
}

#[test]
fn rk4_is_fourth_order() {
    let err = |n: usize| {
        let mut y = DVector::from_vec(vec![1.0, 0.0]);
        let s = solver(Method::Rk4, 1.0 / n as f64, 1e-6);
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
        let s = solver(Method::Dopri5, 10.0, tol);
        let steps = integrate(&mut Osc(0), &mut y, 0.0, 10.0, &s).unwrap();
        let err = (y[0] - 10f64.cos()).abs();
        assert!(err < 100.0 * tol, "tol {tol}: error {err}");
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
    type Error = String;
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
        let s = solver(Method::Rosenbrock, 1.0, tol);
        let steps = integrate(&mut Stiff(0), &mut y, 0.0, 10.0, &s).unwrap();
        let err = (y[0] - 10f64.sin()).abs();
        assert!(err < 100.0 * tol, "tol {tol}: error {err}");
        // An explicit method is stable only below h = 2.8e-6 s: 3.6e6 steps. A
        // second-order method at 1e-8 needs a few 1e4 for accuracy alone.
        assert!(steps < 100_000, "tol {tol}: {steps} steps, explicit: 3.6e6");
    }
    // On the non-stiff oscillator it is as accurate as asked too.
    let mut y = DVector::from_vec(vec![1.0, 0.0]);
    let s = solver(Method::Rosenbrock, 10.0, 1e-7);
    integrate(&mut Osc(0), &mut y, 0.0, 10.0, &s).unwrap();
    assert!((y[0] - 10f64.cos()).abs() < 1e-4, "{}", y[0] - 10f64.cos());
}

#[test]
fn huge_steps_are_refused_not_run() {
    let mut y = DVector::from_vec(vec![1.0, 0.0]);
    let s = solver(Method::Rk4, 1e-3, 1e-6);
    let mut f = Osc(0);
    let e = integrate(&mut f, &mut y, 0.0, 1e6, &s).unwrap_err();
    assert!(matches!(e, Error::TooManySubsteps { .. }), "{e}");
    assert!(e.to_string().contains("allowed"), "{e}");
    assert_eq!(f.0, 0);
}

/// A system without continuous states (a static controller, a source alone) integrates with
/// every method: nothing to do, no division by the state count.
struct Empty(usize);
impl Rhs for Empty {
    type Error = String;
    fn eval(&mut self, _t: f64, _y: &DVector<f64>, _dy: &mut DVector<f64>) -> Result<(), String> {
        self.0 += 1;
        Ok(())
    }
}

#[test]
fn every_method_works_without_states() {
    for method in [Method::Rk4, Method::Dopri5, Method::Rosenbrock] {
        let mut y = DVector::zeros(0);
        let mut f = Empty(0);
        let steps = integrate(&mut f, &mut y, 0.0, 1.0, &solver(method, 0.25, 1e-8))
            .unwrap_or_else(|e| panic!("{method}: {e}"));
        assert!(
            steps >= 1 && f.0 >= 1,
            "{method}: {steps} steps, {} evaluations",
            f.0
        );
    }
}

#[test]
fn settings_and_rhs_errors_are_typed() {
    let mut y = DVector::from_vec(vec![1.0, 0.0]);
    let e = integrate(
        &mut Osc(0),
        &mut y,
        0.0,
        1.0,
        &solver(Method::Rk4, 0.0, 1e-6),
    );
    assert_eq!(e, Err(Error::MaxStep(0.0)));
    let e = integrate(
        &mut Osc(0),
        &mut y,
        0.0,
        1.0,
        &solver(Method::Dopri5, 1.0, -1.0),
    );
    assert_eq!(e, Err(Error::Tolerance(-1.0)));
    struct Fails;
    impl Rhs for Fails {
        type Error = &'static str;
        fn eval(
            &mut self,
            _: f64,
            _: &DVector<f64>,
            _: &mut DVector<f64>,
        ) -> Result<(), Self::Error> {
            Err("no")
        }
    }
    let e = integrate(
        &mut Fails,
        &mut y,
        0.0,
        1.0,
        &solver(Method::Rk4, 0.5, 1e-6),
    );
    assert_eq!(e, Err(Error::Rhs("no")));
}
