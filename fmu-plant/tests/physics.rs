//! Physics checks of the arm model: properties any correct Lagrangian model has, and
//! comparisons with formulas derived independently of `arm.rs`.

use fmu_plant::arm::{Arm, ArmParams, Workspace};
use nalgebra::{DMatrix, DVector};

mod common;
use common::{built, preset, stiffened};

fn undamped(mut p: ArmParams) -> ArmParams {
    for l in &mut p.links {
        l.damping_factor = 0.0;
    }
    p
}

/// A three-link arm mixing rigid and flexible links of both mode-shape kinds.
fn mixed() -> ArmParams {
    common::mixed([(0.0, 0.05), (0.5, 0.01), (0.2, 0.003)])
}

/// The arms every property is checked on: both papers' and the mixed one, each without and
/// with geometric stiffening.
fn arms() -> Vec<ArmParams> {
    let plain = [
        preset("DeLucaSicilianoArm"),
        preset("KhorramiZhengArm"),
        mixed(),
    ];
    plain
        .iter()
        .cloned()
        .chain(plain.iter().cloned().map(stiffened))
        .collect()
}

/// Deterministic pseudo-random numbers in [-1, 1] (no dependency needed for a test).
fn noise(seed: u64, n: usize) -> DVector<f64> {
    let mut s = seed
        .wrapping_mul(6364136223846793005)
        .wrapping_add(1442695040888963407);
    DVector::from_fn(n, |_, _| {
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        (s % 2_000_001) as f64 / 1_000_000.0 - 1.0
    })
}

/// A state with joint angles of order 1 rad and deflections of a few cm.
fn state(arm: &Arm, seed: u64) -> (DVector<f64>, DVector<f64>) {
    let n = arm.ndof();
    let nj = arm.joints();
    let mut q = noise(seed, n);
    let mut qd = noise(seed + 1, n);
    for k in nj..n {
        q[k] *= 0.03;
        qd[k] *= 0.1;
    }
    (q, qd)
}

fn energy_and_momentum(arm: &Arm, y: &DVector<f64>) -> (f64, f64) {
    let n = arm.ndof();
    let q = y.rows(0, n).into_owned();
    let qd = y.rows(n, n).into_owned();
    let mut ws = Workspace::new(arm);
    arm.mass_and_bias(q.as_slice(), qd.as_slice(), &mut ws);
    let (t, v) = arm.energies(&q, &qd, &mut ws);
    // theta_1 turns the whole arm about the base, so dT/dtheta_1' is the angular momentum.
    (t + v, (ws.mass_matrix().unwrap() * &qd)[0])
}

#[test]
fn inertia_matrix_is_symmetric_positive_definite() {
    for (arm, mut ws) in built(arms()) {
        for seed in 0..20 {
            let (q, qd) = state(&arm, seed);
            arm.mass_and_bias(q.as_slice(), qd.as_slice(), &mut ws);
            let b = ws.mass_matrix().unwrap();
            assert!((b - b.transpose()).abs().max() < 1e-14 * b.abs().max());
            let eig = b.clone().symmetric_eigen().eigenvalues;
            assert!(eig.min() > 0.0, "eigenvalues {eig}");
        }
    }
}

/// h from the Christoffel symbols of B, by central differences of B: an independent route
/// from the one `mass_and_bias` takes (less h at rest: the forces of the position alone).
#[test]
fn velocity_terms_are_the_christoffel_terms_of_b() {
    for (arm, mut ws) in built(arms()) {
        let n = arm.ndof();
        let zero = DVector::zeros(n);
        let b_at = |q: &DVector<f64>, ws: &mut Workspace| {
            arm.mass_and_bias(q.as_slice(), zero.as_slice(), ws);
            ws.mass_matrix().unwrap().clone()
        };
        for seed in 0..5 {
            let (q, qd) = state(&arm, 100 + seed);
            let eps = 1e-6;
            let db: Vec<DMatrix<f64>> = (0..n)
                .map(|k| {
                    let mut qp = q.clone();
                    let mut qm = q.clone();
                    qp[k] += eps;
                    qm[k] -= eps;
                    (b_at(&qp, &mut ws) - b_at(&qm, &mut ws)) / (2.0 * eps)
                })
                .collect();
            let mut expected = DVector::zeros(n);
            for i in 0..n {
                for j in 0..n {
                    for k in 0..n {
                        expected[i] += (db[k][(i, j)] - 0.5 * db[i][(j, k)]) * qd[j] * qd[k];
                    }
                }
            }
            // Less the forces at rest (with stiffening, the curvature's second-order term).
            arm.mass_and_bias(q.as_slice(), zero.as_slice(), &mut ws);
            let rest = ws.h.clone();
            arm.mass_and_bias(q.as_slice(), qd.as_slice(), &mut ws);
            let err = (&ws.h - &rest - &expected).abs().max();
            assert!(
                err < 1e-7 * (1.0 + expected.abs().max()),
                "seed {seed}: |h - h_christoffel| = {err}\nh = {}\nexpected = {expected}",
                ws.h
            );
        }
    }
}

#[test]
fn energy_and_angular_momentum_are_conserved_without_input_and_damping() {
    for p in arms().into_iter().map(undamped) {
        let arm = Arm::new(&p).unwrap();
        let n = arm.ndof();
        let (q, qd) = state(&arm, 7);
        let mut y = DVector::zeros(2 * n);
        y.rows_mut(0, n).copy_from(&q);
        y.rows_mut(n, n).copy_from(&(qd * 0.5));
        let (e0, p0) = energy_and_momentum(&arm, &y);
        common::free_motion(&arm, &mut y, (0.1, 100), |_| ());
        let (e1, p1) = energy_and_momentum(&arm, &y);
        assert!(((e1 - e0) / e0).abs() < 1e-6, "energy {e0} -> {e1}");
        assert!(
            (p1 - p0).abs() < 1e-6 * p0.abs().max(1e-3),
            "momentum {p0} -> {p1}"
        );
    }
}

/// Khorrami & Zheng's Appendix gives the inertia matrix of their rigid-flexible arm in
/// closed form (m11, m12, m22, the coupling row and rho2 L2 on the modal diagonal).
#[test]
fn rigid_flexible_inertia_matches_khorrami_appendix() {
    let p = preset("KhorramiZhengArm");
    let arm = Arm::new(&p).unwrap();
    let (l1, l2) = (p.links[0].length, p.links[1].length);
    let (rho1, rho2) = (p.links[0].mass_per_length, p.links[1].mass_per_length);
    let ih = p.hubs[0].inertia;
    let modes = arm.links[1].modes.as_ref().unwrap();
    let pm = modes.shapes.len();
    let one_phi: Vec<f64> = (0..pm).map(|j| modes.c[j] / rho2).collect(); // <1, Phi_j>
    let l_phi: Vec<f64> = (0..pm).map(|j| modes.v[j] / rho2).collect(); // <l2, Phi_j>
    let mut ws = Workspace::new(&arm);
    for seed in 0..10 {
        let (q, qd) = state(&arm, 200 + seed);
        arm.mass_and_bias(q.as_slice(), qd.as_slice(), &mut ws);
        let (c2, s2) = (q[1].cos(), q[1].sin());
        let eta = q.rows(2, pm);
        let sum_eta_phi: f64 = (0..pm).map(|j| eta[j] * one_phi[j]).sum();
        let sum_eta2: f64 = eta.iter().map(|e| e * e).sum();
        let m11 = ih
            + rho1 * l1.powi(3) / 3.0
            + rho2 * l1 * l1 * l2
            + rho2 * l2.powi(3) / 3.0
            + rho2 * l1 * l2 * l2 * c2
            - 2.0 * rho2 * l1 * s2 * sum_eta_phi
            + rho2 * l2 * sum_eta2;
        let m12 = rho2 * l2.powi(3) / 3.0 + 0.5 * rho2 * l1 * l2 * l2 * c2
            - rho2 * l1 * s2 * sum_eta_phi
            + rho2 * l2 * sum_eta2;
        let m22 = rho2 * l2.powi(3) / 3.0 + rho2 * l2 * sum_eta2;
        let b = ws.mass_matrix().unwrap();
        let tol = 1e-12;
        assert!((b[(0, 0)] - m11).abs() < tol, "m11 {} vs {m11}", b[(0, 0)]);
        assert!((b[(0, 1)] - m12).abs() < tol, "m12 {} vs {m12}", b[(0, 1)]);
        assert!((b[(1, 1)] - m22).abs() < tol, "m22 {} vs {m22}", b[(1, 1)]);
        for j in 0..pm {
            let m_j1 = rho2 * l_phi[j] + rho2 * l1 * c2 * one_phi[j];
            assert!((b[(2 + j, 0)] - m_j1).abs() < tol);
            assert!((b[(2 + j, 1)] - rho2 * l_phi[j]).abs() < tol);
            for k in 0..pm {
                let expected = if j == k { rho2 * l2 } else { 0.0 };
                assert!((b[(2 + j, 2 + k)] - expected).abs() < 1e-10);
            }
        }
    }
}

/// With no modes the model must be the textbook rigid two-link arm (Craig): uniform links,
/// hub inertias, hub mass and payload at the joints/tip.
#[test]
fn rigid_limit_is_the_textbook_two_link_arm() {
    let p = preset("DeLucaSicilianoArm").rigid();
    let arm = Arm::new(&p).unwrap();
    let mut ws = Workspace::new(&arm);
    let (l1, l2) = (p.links[0].length, p.links[1].length);
    let (m1, m2) = (
        p.links[0].mass_per_length * l1,
        p.links[1].mass_per_length * l2,
    );
    let (mh2, mp) = (p.hubs[1].mass, p.payload.mass);
    let (jh1, jh2, jp) = (p.hubs[0].inertia, p.hubs[1].inertia, p.payload.inertia);
    for seed in 0..10 {
        let (q, qd) = state(&arm, 300 + seed);
        arm.mass_and_bias(q.as_slice(), qd.as_slice(), &mut ws);
        let c2 = q[1].cos();
        // link 2 (centre at l2/2, inertia m2 l2^2/12) plus payload at l2 from joint 2
        let a = m2 * l2 * l2 / 3.0 + mp * l2 * l2 + jh2 + jp;
        let bcoef = (m2 * l2 / 2.0 + mp * l2) * l1;
        let m11 = jh1 + m1 * l1 * l1 / 3.0 + (mh2 + m2 + mp) * l1 * l1 + a + 2.0 * bcoef * c2;
        let m12 = a + bcoef * c2;
        let m22 = a;
        let s2 = q[1].sin();
        let h1 = -bcoef * s2 * (2.0 * qd[0] * qd[1] + qd[1] * qd[1]);
        let h2 = bcoef * s2 * qd[0] * qd[0];
        let b = ws.mass_matrix().unwrap();
        for (got, want) in [
            (b[(0, 0)], m11),
            (b[(0, 1)], m12),
            (b[(1, 1)], m22),
            (ws.h[0], h1),
            (ws.h[1], h2),
        ] {
            assert!((got - want).abs() < 1e-12, "{got} vs {want}");
        }
    }
}

/// The frequencies of the De Luca arm against the paper's (0.48, 1.80, 2.18, 15.91 Hz): the
/// paper gives two decimals and does not list every inertia it used (it rounds J_o = 0.0083),
/// so agreement to 2% is what the comparison can support. The deviations are reported in the
/// README (`flexarm modes`).
#[test]
fn de_luca_frequencies_agree_with_the_paper() {
    let arm = Arm::new(&preset("DeLucaSicilianoArm")).unwrap();
    let f = arm.frequencies();
    let paper = [[0.48, 1.80], [2.18, 15.91]];
    for i in 0..2 {
        for j in 0..2 {
            let dev = f[i][j] / paper[i][j] - 1.0;
            assert!(
                dev.abs() < 0.02,
                "f{}{} = {:.4} Hz vs paper {} Hz ({:+.2}%)",
                i + 1,
                j + 1,
                f[i][j],
                paper[i][j],
                100.0 * dev
            );
        }
    }
}

#[test]
fn invalid_parameters_are_refused_with_the_parameter_named() {
    let mut p = preset("DeLucaSicilianoArm");
    p.links[1].ei = -1.0;
    assert!(Arm::new(&p).unwrap_err().contains("link[2].EI"));
    let mut p = preset("DeLucaSicilianoArm");
    p.links[0].length = 0.0;
    assert!(Arm::new(&p).unwrap_err().contains("link[1].length"));
    let mut p = preset("KhorramiZhengArm");
    p.hubs[0].inertia = f64::NAN;
    assert!(Arm::new(&p).unwrap_err().contains("hub[1].inertia"));
    let mut p = preset("KhorramiZhengArm");
    p.payload.mass = -0.1;
    assert!(Arm::new(&p).unwrap_err().contains("payload.mass"));
}

/// Inversion (De Luca & Siciliano Eq. 19) fed to the forward dynamics must give exactly the
/// requested joint accelerations (Eq. 20), whatever the deflection state.
#[test]
fn inversion_torque_produces_the_requested_joint_accelerations() {
    for (arm, mut ws) in built(arms()) {
        for seed in 0..10 {
            let (q, qd) = state(&arm, 400 + seed);
            let a: Vec<f64> = noise(500 + seed, arm.joints())
                .iter()
                .map(|x| 3.0 * x)
                .collect();
            let (u, schur) = arm.inversion(&q, &qd, &a, &mut ws).unwrap();
            // The allocation-free form (one solve, no Schur complement) gives the same torque.
            let mut u1 = vec![f64::NAN; arm.joints()];
            arm.inversion_torque(q.as_slice(), qd.as_slice(), &a, &mut ws, &mut u1)
                .unwrap();
            for (uk, u1k) in u.iter().zip(&u1) {
                assert!((uk - u1k).abs() < 1e-12 * (1.0 + uk.abs()), "{uk} vs {u1k}");
            }
            for torque in [u.as_slice(), &u1] {
                let mut qdd = DVector::zeros(arm.ndof());
                arm.accelerations(
                    q.as_slice(),
                    qd.as_slice(),
                    torque,
                    &mut ws,
                    qdd.as_mut_slice(),
                )
                .unwrap();
                // To rounding of the solve, whose error scales with the whole solution: the
                // modal accelerations reach 1e4 at these random states (mixed arm).
                let tol = 1e-12 * (1.0 + qdd.amax());
                for (k, ak) in a.iter().enumerate() {
                    assert!(
                        (qdd[k] - ak).abs() < tol,
                        "joint {k}: {} vs {ak} (max |qdd| {})",
                        qdd[k],
                        qdd.amax()
                    );
                }
            }
            assert!((&schur - schur.transpose()).abs().max() < 1e-12);
        }
    }
}

/// The drawn centre line ends where the kinematics put the tip (the animation draws this).
#[test]
fn centre_lines_end_at_the_kinematic_tips() {
    for p in [preset("DeLucaSicilianoArm"), preset("KhorramiZhengArm")] {
        let arm = Arm::new(&p).unwrap();
        let n = arm.ndof();
        let q = DVector::from_fn(n, |i, _| {
            0.3 * (i as f64 + 1.0).sin() * if i < arm.joints() { 1.0 } else { 0.05 }
        });
        let lines = arm.centre_lines(&q, 40, 1.0);
        let kin = arm.kinematics(&q, &DVector::zeros(n));
        for (line, tip) in lines.iter().zip(&kin.tips) {
            let end = line.last().unwrap();
            assert!(
                (end.0 - tip.0).abs() < 1e-12 && (end.1 - tip.1).abs() < 1e-12,
                "{end:?} vs {tip:?}"
            );
        }
        // The first link starts at the base (clamped: w(0) = 0 to rounding).
        assert!(lines[0][0].0.abs() < 1e-12 && lines[0][0].1.abs() < 1e-12);
    }
}

/// `B(q)` is offered only while it is current: an integration step leaves its factors in the
/// workspace, which once read as B would have given wrong energies silently.
#[test]
fn the_mass_matrix_is_offered_only_when_current() {
    for p in arms() {
        let arm = Arm::new(&p).unwrap();
        let n = arm.ndof();
        let mut ws = Workspace::new(&arm);
        assert!(ws.mass_matrix().is_none(), "nothing evaluated yet");
        let y: Vec<f64> = (0..2 * n).map(|k| 0.1 * (k as f64 + 1.0)).collect();
        let (u, mut dy) = (vec![0.5; arm.joints()], vec![0.0; 2 * n]);
        arm.first_order(&y, &u, &[], &mut ws, &mut dy).unwrap();
        let b = ws
            .mass_matrix()
            .expect("an output evaluation fills B")
            .clone();
        assert!((&b - b.transpose()).abs().max() < 1e-12, "B symmetric");
        arm.step_derivative(&y, &u, &[], &mut ws, &mut dy).unwrap();
        assert!(ws.mass_matrix().is_none(), "a step leaves factors, not B");
        arm.mass_and_bias(&y[..n], &y[n..], &mut ws);
        assert_eq!(ws.mass_matrix(), Some(&b), "the same B again");
    }
}
