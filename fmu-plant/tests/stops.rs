//! End stops: the impact law against the momentum balance it stands for, and a rigid link
//! driven into its stop against the closed-form motion (impact times, rebound rates, rest).

use fmu_plant::arm::{Arm, ArmParams, ArmRhs, Body, LinkParams, ModeShapes, Workspace};
use fmu_plant::config::ArmConfig;
use fmu_plant::stops::{self, Contact, JointStop, Stops, REST_RATE};
use nalgebra::DVector;
use ode::{Method, Scratch, Solver};

fn deluca() -> ArmParams {
    ArmConfig::preset("DeLucaSicilianoArm").unwrap().params()
}

/// One rigid link about a vertical axis: inertia J = rho L^3 / 3 + hub + payload at L.
fn rigid_link() -> (ArmParams, f64) {
    let (rho, l, hub, m) = (1.5, 0.6, 0.02, 0.1);
    let p = ArmParams {
        links: vec![LinkParams {
            length: l,
            mass_per_length: rho,
            ei: 1.0,
            modes: 0,
            shapes: ModeShapes::ClampedMass,
            damping_factor: 0.0,
            geometric_stiffening: false,
        }],
        hubs: vec![Body {
            mass: 0.0,
            inertia: hub,
        }],
        payload: Body {
            mass: m,
            inertia: 0.0,
        },
        gravity: [0.0, 0.0],
    };
    (p, rho * l.powi(3) / 3.0 + hub + m * l * l)
}

fn stop(lower: f64, upper: f64, restitution: f64) -> JointStop {
    JointStop {
        lower,
        upper,
        restitution,
    }
}

/// `B(q) q'` and the kinetic energy at the state `y`.
fn momentum_and_energy(arm: &Arm, ws: &mut Workspace, y: &DVector<f64>) -> (DVector<f64>, f64) {
    let n = arm.ndof();
    let (q, qd) = (y.rows(0, n).into_owned(), y.rows(n, n).into_owned());
    arm.mass_and_bias(q.as_slice(), qd.as_slice(), ws);
    let p = ws.mass_matrix().unwrap() * &qd;
    let t = 0.5 * qd.dot(&p);
    (p, t)
}

#[test]
fn an_impact_changes_only_the_struck_joints_momentum() {
    let arm = Arm::new(&deluca()).unwrap();
    let n = arm.ndof();
    let mut ws = Workspace::new(&arm);
    let u = vec![0.1, -0.05];
    for (restitution, elastic) in [(1.0, true), (0.6, false), (0.0, false)] {
        // Joint 2 at its upper stop, moving into it; the links vibrating.
        let y0 = DVector::from_vec(vec![
            0.3, 0.8, 0.002, -0.001, 0.001, 0.0005, 0.2, 0.9, -0.3, 0.2, 0.4, -0.1,
        ]);
        assert_eq!(y0.len(), 2 * n);
        let mut stops = Stops::new(vec![JointStop::NONE, stop(-0.5, 0.8, restitution)]).unwrap();
        let (p0, t0) = momentum_and_energy(&arm, &mut ws, &y0);
        let mut y = y0.clone();
        let mut rhs = ArmRhs::new(&arm, &mut ws, &u);
        assert!(stops::handle_event(&mut stops, &mut rhs, 1.0, &mut y).unwrap());
        let (p1, t1) = momentum_and_energy(&arm, &mut ws, &y);
        // The angles do not jump (but for the struck joint put just inside its range to
        // bounce); its rate reverses times the restitution.
        for k in 0..n {
            assert!((y[k] - y0[k]).abs() <= 1e-12, "{k}: {} -> {}", y0[k], y[k]);
        }
        let expect = if restitution * 0.9 < REST_RATE {
            0.0
        } else {
            -restitution * 0.9
        };
        assert_eq!(y[n + 1], expect);
        // The impulse acts at joint 2 only: every other generalised momentum is kept.
        for k in [0, 2, 3, 4, 5] {
            assert!(
                (p1[k] - p0[k]).abs() <= 1e-12 * p0.amax(),
                "{k}: {} -> {}",
                p0[k],
                p1[k]
            );
        }
        assert!(p1[1] < p0[1], "the stop pushes joint 2 back");
        if elastic {
            assert!((t1 - t0).abs() <= 1e-12 * t0, "elastic: {t0} -> {t1}");
        } else {
            assert!(t1 < t0, "{t0} -> {t1}");
        }
    }
}

/// Runs the rigid link under a constant torque through Co-Simulation steps of `h`, returning
/// the joint's `(t, angle, rate)` at each step end and the final contact.
fn drive(
    u: f64,
    lower: f64,
    restitution: f64,
    h: f64,
    stop_time: f64,
) -> (Vec<(f64, f64, f64)>, Contact) {
    let (p, _) = rigid_link();
    let arm = Arm::new(&p).unwrap();
    let mut ws = Workspace::new(&arm);
    let torque = vec![u];
    let mut rhs = ArmRhs::new(&arm, &mut ws, &torque);
    let mut stops = Stops::new(vec![stop(lower, 1.0, restitution)]).unwrap();
    let solver = Solver::new(Method::Rk4, 1e-4, 1e-6);
    let mut scratch = Scratch::default();
    let mut y = DVector::zeros(2);
    let mut out = Vec::new();
    let steps = (stop_time / h).round() as usize;
    for k in 0..steps {
        let t = k as f64 * h;
        stops::step(&mut stops, &mut rhs, &mut y, (t, h), &solver, &mut scratch).unwrap();
        out.push((t + h, y[0], y[1]));
    }
    (out, stops.contact[0])
}

#[test]
fn a_rigid_link_bounces_on_its_stop_as_the_closed_form_says_and_comes_to_rest() {
    let (_, j) = rigid_link();
    let (u, lower, r, h) = (-0.05, -0.2, 0.5, 1e-3);
    // Free flight from rest: theta = u t^2 / (2J) reaches the stop at t1 with rate v1; each
    // bounce leaves with r times the rate and returns after 2 v / a.
    let a = u / j;
    let t1 = (2.0 * lower / a).sqrt();
    let v1 = a * t1;
    let mut impacts = vec![(t1, v1)];
    let mut w = -r * v1; // the rebound rate
    while w >= REST_RATE {
        let (t, _) = *impacts.last().unwrap();
        impacts.push((t + 2.0 * w / -a, -w));
        w *= r;
    }
    let rest = impacts.last().unwrap().0;
    let (trace, contact) = drive(u, lower, r, h, rest + 0.5);
    assert_eq!(contact, Contact::Lower, "at rest on the stop in the end");
    for &(t, q, qd) in &trace {
        assert!(q >= lower - 1e-12, "t = {t}: {q} past the stop");
        // Between the impacts the angle follows the parabolas of the closed form.
        let k = impacts.iter().rposition(|(ti, _)| *ti <= t);
        let (qe, ve) = match k {
            None => (0.5 * a * t * t, a * t),
            Some(k) if k + 1 == impacts.len() => (lower, 0.0),
            Some(k) => {
                let (ti, vi) = impacts[k];
                let (s, w) = (t - ti, -r * vi);
                (lower + w * s + 0.5 * a * s * s, w + a * s)
            }
        };
        // RK4 is exact on a parabola: what is left is the event time's tolerance times the rate.
        assert!(
            (q - qe).abs() < 1e-9,
            "t = {t}: angle {q}, closed form {qe}"
        );
        assert!(
            (qd - ve).abs() < 1e-8,
            "t = {t}: rate {qd}, closed form {ve}"
        );
    }
    assert!(impacts.len() >= 4, "{} impacts", impacts.len());
}

#[test]
fn a_resting_joint_leaves_its_stop_when_the_torque_pulls_it_away() {
    let (p, _) = rigid_link();
    let arm = Arm::new(&p).unwrap();
    let mut ws = Workspace::new(&arm);
    let mut stops = Stops::new(vec![stop(-0.2, 1.0, 0.0)]).unwrap();
    let solver = Solver::new(Method::Dopri5, 1e-3, 1e-10);
    let mut scratch = Scratch::default();
    let mut y = DVector::zeros(2);
    let mut run = |u: f64, y: &mut DVector<f64>, stops: &mut Stops, from: f64, to: f64| {
        let torque = vec![u];
        let mut rhs = ArmRhs::new(&arm, &mut ws, &torque);
        let mut t = from;
        while t < to - 1e-12 {
            stops::step(stops, &mut rhs, y, (t, 0.01), &solver, &mut scratch).unwrap();
            t += 0.01;
        }
    };
    // Driven in, inelastic: at rest on the stop at the first impact, held there.
    run(-0.05, &mut y, &mut stops, 0.0, 2.0);
    assert_eq!(stops.contact[0], Contact::Lower);
    assert_eq!((y[0], y[1]), (-0.2, 0.0));
    // Pulled away: released at once, accelerating from the stop.
    run(0.05, &mut y, &mut stops, 2.0, 2.2);
    assert_eq!(stops.contact[0], Contact::Free);
    assert!(y[0] > -0.2 && y[1] > 0.0, "{y}");
}

#[test]
fn bad_limits_are_refused_with_their_names() {
    let e = Stops::new(vec![JointStop::NONE, stop(0.5, 0.5, 0.5)]).unwrap_err();
    assert!(e.contains("joint[2].limit.lower"), "{e}");
    let e = Stops::new(vec![stop(-1.0, 1.0, 1.5)]).unwrap_err();
    assert!(e.contains("joint[1].limit.restitution"), "{e}");
    let e = Stops::new(vec![stop(f64::NAN, 1.0, 0.5)]).unwrap_err();
    assert!(e.contains("below"), "{e}");
}
