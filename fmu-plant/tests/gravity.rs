//! Gravity in the arm model: the gravity forces are the gradient of the
//! gravitational potential, energy is conserved with gravity, and the static deflection and
//! root bending moment under gravity are the cantilever's of beam theory.

use fmu_plant::arm::{Arm, ArmParams, Body, LinkParams, ModeShapes, Workspace};
use nalgebra::DVector;

mod common;
use common::{built, preset, stiffened};

const G: f64 = 9.81;

/// A three-link arm mixing rigid and flexible links of both mode-shape kinds, with masses at
/// every joint and at the tip (each mass gravity acts on).
fn mixed() -> ArmParams {
    common::mixed([(0.2, 0.05), (0.3, 0.01), (0.1, 0.002)])
}

/// `p` in a gravity field `g` (base frame), without damping.
fn with_gravity(mut p: ArmParams, g: [f64; 2]) -> ArmParams {
    p.gravity = g;
    for l in &mut p.links {
        l.damping_factor = 0.0;
    }
    p
}

/// A gravity vector that is not along an axis, so that both components are exercised.
const TILTED: [f64; 2] = [0.3 * G, -0.95 * G];

/// Both papers' arms and a three-link one in gravity, and the papers' arms with geometric
/// stiffening (the second-order model: its weights act on the foreshortened links). Not the
/// three-link one: its start deflects its last link by 17 % of the length, and with
/// stiffening that link swings to 79 % within 0.03 s (26 % without), far outside what a
/// second-order expansion of a beam describes (its B turns singular later on; the linear
/// model's equations run on regardless).
fn arms() -> Vec<ArmParams> {
    let plain = [
        preset("DeLucaSicilianoArm"),
        preset("KhorramiZhengArm"),
        mixed(),
    ]
    .map(|p| with_gravity(p, TILTED));
    let stiff = plain[..2].iter().cloned().map(stiffened);
    plain.iter().cloned().chain(stiff).collect()
}

/// A configuration with joint angles of order 1 and small modal coordinates.
fn configuration(arm: &Arm, seed: u64) -> DVector<f64> {
    let n = arm.ndof();
    let mut s = seed.wrapping_mul(0x9E3779B97F4A7C15) | 1;
    DVector::from_fn(n, |k, _| {
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        let x = (s % 2_000_001) as f64 / 1_000_000.0 - 1.0;
        if k < arm.joints() {
            x
        } else {
            0.03 * x
        }
    })
}

/// At rest, `h(q, 0)` is the gravity force `dV/dq`: central differences of the potential
/// (computed by a separate route, from positions) agree with it.
#[test]
fn gravity_forces_are_the_gradient_of_the_potential() {
    for (arm, mut ws) in built(arms()) {
        let n = arm.ndof();
        let zero = DVector::zeros(n);
        for seed in 1..6 {
            let q = configuration(&arm, seed);
            arm.mass_and_bias(q.as_slice(), zero.as_slice(), &mut ws);
            let eps = 1e-6;
            // The potential less the linear elastic one, which h leaves out (with stiffening
            // it holds the curvature's second-order term, whose force is in h).
            let mut ws2 = Workspace::new(&arm);
            let mut potential = |q: &DVector<f64>| {
                let (k, _) = arm.stiffness_and_damping();
                arm.mass_and_bias(q.as_slice(), zero.as_slice(), &mut ws2);
                arm.energies(q, &zero, &mut ws2).1 - 0.5 * q.dot(&(k * q))
            };
            let grad = DVector::from_fn(n, |k, _| {
                let (mut qp, mut qm) = (q.clone(), q.clone());
                qp[k] += eps;
                qm[k] -= eps;
                (potential(&qp) - potential(&qm)) / (2.0 * eps)
            });
            let err = (&ws.h - &grad).abs().max();
            assert!(
                err < 1e-7 * grad.abs().max(),
                "seed {seed}: |h(q, 0) - dV/dq| = {err}\nh = {}\ndV/dq = {grad}",
                ws.h
            );
            assert!(grad.abs().max() > 0.1, "gravity acts: {grad}");
        }
    }
}

/// Without input and damping, kinetic + elastic + gravitational energy stays constant while
/// the arm falls and swings for 10 s.
#[test]
fn energy_is_conserved_with_gravity() {
    for (arm, _) in built(arms()) {
        let n = arm.ndof();
        let mut y = DVector::zeros(2 * n);
        y.rows_mut(0, n).copy_from(&configuration(&arm, 11));
        let energy = |y: &DVector<f64>| {
            let (q, qd) = (y.rows(0, n).into_owned(), y.rows(n, n).into_owned());
            let mut ws = Workspace::new(&arm);
            arm.mass_and_bias(q.as_slice(), qd.as_slice(), &mut ws);
            let (t, v) = arm.energies(&q, &qd, &mut ws);
            (t, v)
        };
        let (t0, v0) = energy(&y);
        let mut swing: f64 = 0.0;
        common::free_motion(&arm, &mut y, (0.1, 100), |y| swing = swing.max(energy(y).0));
        let (t1, v1) = energy(&y);
        // Relative to the energy that moves between the kinds, the scale of the motion.
        assert!(swing > 1e-2, "the arm swings: max kinetic energy {swing}");
        let drift = ((t1 + v1) - (t0 + v0)).abs() / swing;
        assert!(drift < 1e-6, "energy {} -> {}: {drift}", t0 + v0, t1 + v1);
    }
}

/// The static equilibrium of `p` held at joint angles `theta`: modal coordinates from
/// `K delta = -G_delta(q)` (fixed-point iteration: the dependence of the gravity forces on the
/// deflections is weak) and the joint torques that hold it, `u = G_theta(q)`.
fn static_equilibrium(arm: &Arm, theta: &[f64]) -> (DVector<f64>, Vec<f64>) {
    let (n, nj) = (arm.ndof(), arm.joints());
    let mut ws = Workspace::new(arm);
    let zero = DVector::zeros(n);
    let (k, _) = arm.stiffness_and_damping();
    let kdd = k.view((nj, nj), (n - nj, n - nj)).into_owned();
    let chol = kdd.cholesky().unwrap();
    let mut q = DVector::zeros(n);
    q.rows_mut(0, nj).copy_from_slice(theta);
    for _ in 0..100 {
        arm.mass_and_bias(q.as_slice(), zero.as_slice(), &mut ws);
        let next = -chol.solve(&ws.h.rows(nj, n - nj).into_owned());
        let change = (&next - q.rows(nj, n - nj)).abs().max();
        q.rows_mut(nj, n - nj).copy_from(&next);
        if change < 1e-16 {
            break;
        }
    }
    arm.mass_and_bias(q.as_slice(), zero.as_slice(), &mut ws);
    let residual = ws.h.rows(nj, n - nj) + k.view((nj, nj), (n - nj, n - nj)) * q.rows(nj, n - nj);
    assert!(residual.abs().max() < 1e-12, "not converged: {residual}");
    (q, ws.h.rows(0, nj).iter().copied().collect())
}

fn one_link(modes: usize, shapes: ModeShapes, payload: f64) -> ArmParams {
    ArmParams {
        links: vec![LinkParams {
            length: 0.7,
            mass_per_length: 0.9,
            ei: 5.0,
            modes,
            shapes,
            damping_factor: 0.0,
            geometric_stiffening: false,
        }],
        hubs: vec![Body {
            mass: 1.0,
            inertia: 0.1,
        }],
        payload: Body {
            mass: payload,
            inertia: 1e-3,
        },
        gravity: [0.0, -G],
    }
}

/// A horizontal cantilever under its own weight and a tip mass: beam theory gives
/// `w(L) = -(P L^3 / 3 + q L^4 / 8) / EI` and a root moment `-(P L + q L^2 / 2)` with
/// `P = m_p g`, `q = rho g`. The tip deflection converges with the number of modes; the
/// root moment (a second derivative) more slowly, as modal expansions do.
#[test]
fn static_deflection_under_gravity_is_the_cantilevers() {
    for shapes in [ModeShapes::ClampedMass, ModeShapes::ClampedFree] {
        let mut last = (f64::INFINITY, f64::INFINITY);
        for modes in 1..=6 {
            let p = one_link(modes, shapes, 0.4);
            let arm = Arm::new(&p).unwrap();
            let (q, u) = static_equilibrium(&arm, &[0.0]);
            let l = &p.links[0];
            let (tip_load, load) = (p.payload.mass * G, l.mass_per_length * G);
            let len = l.length;
            let w_beam = -(tip_load * len.powi(3) / 3.0 + load * len.powi(4) / 8.0) / l.ei;
            let m_beam = -(tip_load * len + load * len * len / 2.0);
            let w = arm.kinematics(&q, &DVector::zeros(arm.ndof())).deflection[0].0;
            let m = arm.root_moments(&q)[0];
            let (ew, em) = (((w - w_beam) / w_beam).abs(), ((m - m_beam) / m_beam).abs());
            eprintln!("{shapes:?} {modes} modes: w(L) error {ew:.2e}, root moment error {em:.2e}");
            // The torque holding the joint is the moment of the weights about it: the
            // deflection does not move any mass horizontally in this model.
            let held = tip_load * len + load * len * len / 2.0;
            assert!(
                (u[0] - held).abs() < 1e-12 * held,
                "joint torque {} vs {held}",
                u[0]
            );
            assert!(
                ew <= last.0 * 1.0001,
                "{modes} modes: w error {ew} > {}",
                last.0
            );
            last = (ew, em);
        }
        assert!(last.0 < 1e-3, "{shapes:?}: tip deflection error {}", last.0);
        assert!(last.1 < 0.05, "{shapes:?}: root moment error {}", last.1);
    }
}

/// The De Luca arm held straight and horizontal: each link a cantilever from its joint,
/// link 1 carrying at its tip everything distal as a force and a moment. The arm is far too
/// soft to hold itself up against 9.81 m/s2 (linear theory puts link 1's tip 0.6 m down, more
/// than its length, outside any small-deflection model), so the test uses a weak field where
/// the deflections are small: g = 0.01 m/s2 gives 0.6 mm.
#[test]
fn de_luca_arm_static_deflection_under_gravity() {
    const G: f64 = 0.01;
    let p = with_gravity(preset("DeLucaSicilianoArm"), [0.0, -G]);
    let arm = Arm::new(&p).unwrap();
    let (q, u) = static_equilibrium(&arm, &[0.0, 0.0]);
    let (l1, l2) = (&p.links[0], &p.links[1]);
    let m2 = l2.mass_per_length * l2.length;
    let mp = p.payload.mass;
    // Link 2: payload at the tip, its own weight distributed.
    let w2 = -(mp * G * l2.length.powi(3) / 3.0 + l2.mass_per_length * G * l2.length.powi(4) / 8.0)
        / l2.ei;
    let moment2 = mp * G * l2.length + m2 * G * l2.length / 2.0;
    // Link 1: hub 2, link 2 and the payload as a tip force, link 2's moment at the tip.
    let force1 = (p.hubs[1].mass + m2 + mp) * G;
    let w1 = -(force1 * l1.length.powi(3) / 3.0
        + moment2 * l1.length.powi(2) / 2.0
        + l1.mass_per_length * G * l1.length.powi(4) / 8.0)
        / l1.ei;
    let moment1 = force1 * l1.length + moment2 + l1.mass_per_length * G * l1.length.powi(2) / 2.0;
    let kin = arm.kinematics(&q, &DVector::zeros(arm.ndof()));
    let roots = arm.root_moments(&q);
    let rel = |a: f64, b: f64| ((a - b) / b).abs();
    let errors = [
        rel(kin.deflection[0].0, w1),
        rel(kin.deflection[1].0, w2),
        rel(roots[0], -moment1),
        rel(roots[1], -moment2),
        rel(u[0], moment1),
        rel(u[1], moment2),
    ];
    eprintln!("w1, w2, M1(0), M2(0), u1, u2 relative errors: {errors:?}");
    // Two modes per link: the deflections to 1e-3, the moments to what two modes give
    // (measured: 5e-6 and 2e-4; 0.4 % and 2.3 %).
    assert!(errors[0] < 1e-3 && errors[1] < 1e-3, "{errors:?}");
    assert!(errors[2] < 0.05 && errors[3] < 0.05, "{errors:?}");
    // The joint torques are the moments of the weights about the joints, up to the
    // horizontal shortening of link 2 that link 1's tip slope causes (second order).
    assert!(errors[4] < 1e-5 && errors[5] < 1e-5, "{errors:?}");
}

#[test]
fn gravity_is_validated() {
    let mut p = preset("KhorramiZhengArm");
    p.gravity = [f64::NAN, 0.0];
    assert!(Arm::new(&p).unwrap_err().contains("gravity"));
}
