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

#[test]
fn rk4_is_fourth_order() {
    let err = |n: usize| {
        let mut y = DVector::from_vec(vec![1.0, 0.0]);
        let s = Solver::new(Method::Rk4, 1.0 / n as f64, 1e-6);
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
        let s = Solver::new(Method::Dopri5, 10.0, tol);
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
        let s = Solver::new(Method::Rosenbrock, 1.0, tol);
        let steps = integrate(&mut Stiff(0), &mut y, 0.0, 10.0, &s).unwrap();
        let err = (y[0] - 10f64.sin()).abs();
        assert!(err < 100.0 * tol, "tol {tol}: error {err}");
        // An explicit method is stable only below h = 2.8e-6 s: 3.6e6 steps. A
        // second-order method at 1e-8 needs a few 1e4 for accuracy alone.
        assert!(steps < 100_000, "tol {tol}: {steps} steps, explicit: 3.6e6");
    }
    // On the non-stiff oscillator it is as accurate as asked too.
    let mut y = DVector::from_vec(vec![1.0, 0.0]);
    let s = Solver::new(Method::Rosenbrock, 10.0, 1e-7);
    integrate(&mut Osc(0), &mut y, 0.0, 10.0, &s).unwrap();
    assert!((y[0] - 10f64.cos()).abs() < 1e-4, "{}", y[0] - 10f64.cos());
}

#[test]
fn huge_steps_are_refused_not_run() {
    let mut y = DVector::from_vec(vec![1.0, 0.0]);
    let s = Solver::new(Method::Rk4, 1e-3, 1e-6);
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
    for method in [
        Method::Rk4,
        Method::Dopri5,
        Method::Rosenbrock,
        Method::Rodas3,
    ] {
        let mut y = DVector::zeros(0);
        let mut f = Empty(0);
        let steps = integrate(&mut f, &mut y, 0.0, 1.0, &Solver::new(method, 0.25, 1e-8))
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
    // Over [0, 1] from y.
    let mut over_1 = |s: Solver| integrate(&mut Osc(0), &mut y, 0.0, 1.0, &s);
    assert_eq!(
        over_1(Solver::new(Method::Rk4, 0.0, 1e-6)),
        Err(Error::MaxStep(0.0))
    );
    assert_eq!(
        over_1(Solver::new(Method::Dopri5, 1.0, -1.0)),
        Err(Error::Tolerance(-1.0))
    );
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
        &Solver::new(Method::Rk4, 0.5, 1e-6),
    );
    assert_eq!(e, Err(Error::Rhs("no")));
}

/// The oscillator with its exact Jacobian, autonomous: the Rosenbrock methods then evaluate
/// `f` only for their stages.
struct OscJ(usize);
impl Rhs for OscJ {
    type Error = String;
    fn eval(&mut self, t: f64, y: &DVector<f64>, dy: &mut DVector<f64>) -> Result<(), String> {
        Osc(0).eval(t, y, dy)?;
        self.0 += 1;
        Ok(())
    }
    fn jacobian(
        &mut self,
        _t: f64,
        _y: &DVector<f64>,
        jac: &mut nalgebra::DMatrix<f64>,
    ) -> Option<Result<(), String>> {
        jac.copy_from_slice(&[0.0, -1.0, 1.0, 0.0]);
        Some(Ok(()))
    }
    fn autonomous(&self) -> bool {
        true
    }
}

/// Every step accepted at `max_step` (a tolerance nothing exceeds): the error of the fixed
/// step at the end of [0, 1].
fn fixed_step_error(method: Method, f: &mut impl Rhs<Error = String>, n: usize) -> f64 {
    let mut y = DVector::from_vec(vec![1.0, 0.0]);
    let s = Solver::new(method, 1.0 / n as f64, 1e10);
    integrate(f, &mut y, 0.0, 1.0, &s).unwrap();
    (y[0] - 1f64.cos()).abs()
}

#[test]
fn rodas3_is_third_order_and_ros2_second() {
    for (method, order) in [(Method::Rodas3, 3.0), (Method::Rosenbrock, 2.0)] {
        let ratio =
            fixed_step_error(method, &mut Osc(0), 20) / fixed_step_error(method, &mut Osc(0), 40);
        assert!(
            (ratio.log2() - order).abs() < 0.25,
            "{method}: order {}",
            ratio.log2()
        );
        // The exact Jacobian gives the same method (to the finite differences' error).
        let exact = fixed_step_error(method, &mut OscJ(0), 40);
        let fd = fixed_step_error(method, &mut Osc(0), 40);
        assert!(
            (exact - fd).abs() < 1e-3 * fd,
            "{method}: {exact:e} vs {fd:e}"
        );
    }
}

#[test]
fn the_rosenbrock_methods_are_l_stable() {
    // y' = lambda (y - cos t) - sin t, y = cos t: one step of 0.5 with lambda = -1e12 lands on
    // the solution (R(inf) = 0), where an explicit method explodes.
    struct Stiff;
    impl Rhs for Stiff {
        type Error = String;
        fn eval(&mut self, t: f64, y: &DVector<f64>, dy: &mut DVector<f64>) -> Result<(), String> {
            dy[0] = -1e12 * (y[0] - t.cos()) - t.sin();
            Ok(())
        }
    }
    for method in [Method::Rosenbrock, Method::Rodas3] {
        let mut y = DVector::from_vec(vec![2.0]);
        integrate(
            &mut Stiff,
            &mut y,
            0.0,
            0.5,
            &Solver::new(method, 0.5, 1e10),
        )
        .unwrap();
        assert!((y[0] - 0.5f64.cos()).abs() < 0.1, "{method}: {}", y[0]);
    }
}

#[test]
fn an_exact_jacobian_saves_the_difference_evaluations() {
    // Per accepted step of the 2-state oscillator: ROS2 evaluates f0, its second stage and,
    // with differences, 2 Jacobian columns and df/dt; RODAS3 f0, stages 3 and 4 (+ 3).
    for (method, exact_per_step) in [(Method::Rosenbrock, 2), (Method::Rodas3, 3)] {
        let s = Solver::new(method, 1e-2, 1e10);
        let mut y = DVector::from_vec(vec![1.0, 0.0]);
        let (mut fd, mut ex) = (Osc(0), OscJ(0));
        let steps = integrate(&mut fd, &mut y, 0.0, 1.0, &s).unwrap();
        let mut y = DVector::from_vec(vec![1.0, 0.0]);
        integrate(&mut ex, &mut y, 0.0, 1.0, &s).unwrap();
        assert_eq!(ex.0, exact_per_step * steps, "{method}");
        assert_eq!(fd.0, (exact_per_step + 3) * steps, "{method}");
    }
}

#[test]
fn rodas3_meets_tight_tolerances_in_fewer_steps_than_ros2() {
    let steps = |method: Method, tol: f64| {
        let mut y = DVector::from_vec(vec![1.0, 0.0]);
        let solver = Solver::new(method, 10.0, tol);
        let n = integrate(&mut OscJ(0), &mut y, 0.0, 10.0, &solver).unwrap();
        let err = (y[0] - 10f64.cos()).abs();
        assert!(err < 300.0 * tol, "{method} tol {tol}: error {err:e}");
        n
    };
    assert!(steps(Method::Rodas3, 1e-9) * 3 < steps(Method::Rosenbrock, 1e-9));
}
