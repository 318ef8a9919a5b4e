//! Geometric stiffening (`link[i].geometricStiffening`): a link spinning on a heavy hub.
//! Without it the linear assumed-modes model softens, `w^2 = w0^2 - Omega^2` in the spinning
//! frame; with it the first frequency follows the classic result for a uniform cantilever
//! rotating about its root, `w^2 = w0^2 + (S - 1) Omega^2` with Southwell's coefficient
//! `S = 1.193` (first mode). Khorrami & Zheng's forearm, spun at 10 rad/s, then stays bounded.

use fmu_plant::arm::{Arm, ArmParams, ArmRhs, Body, LinkParams, ModeShapes, Workspace};
use fmu_plant::config::ArmConfig;
use nalgebra::{DMatrix, DVector};
use ode::{integrate, Method, Rhs, Solver};

/// One link on a hub too heavy to be slowed (the spin is held), no payload unless given.
fn spinning(link: LinkParams, payload: Body, stiffening: bool) -> Arm {
    Arm::new(&ArmParams {
        links: vec![LinkParams {
            geometric_stiffening: stiffening,
            damping_factor: 0.0,
            ..link
        }],
        hubs: vec![Body {
            mass: 0.0,
            inertia: 1e9,
        }],
        payload,
        gravity: [0.0, 0.0],
    })
    .unwrap()
}

fn uniform(modes: usize) -> LinkParams {
    LinkParams {
        length: 1.0,
        mass_per_length: 1.0,
        ei: 1.0,
        modes,
        shapes: ModeShapes::ClampedFree,
        damping_factor: 0.0,
        geometric_stiffening: false,
    }
}

/// The lowest elastic frequency [rad/s] in the spinning frame at spin `omega`, from the
/// eigenvalues of the exact Jacobian at the steady spin (undeflected, at rest relative to the
/// hub); `None` when a mode is unstable (a real eigenvalue > 0).
fn first_frequency(arm: &Arm, omega: f64) -> Option<f64> {
    let n = arm.ndof();
    let mut y = DVector::zeros(2 * n);
    y[n] = omega;
    let mut ws = Workspace::new(arm);
    let mut rhs = ArmRhs::new(arm, &mut ws, &[0.0]);
    let mut jac = DMatrix::zeros(2 * n, 2 * n);
    rhs.jacobian(0.0, &y, &mut jac).unwrap().unwrap();
    let eig = jac.complex_eigenvalues();
    if eig.iter().any(|l| l.re > 1e-6 * l.norm().max(1.0)) {
        return None;
    }
    eig.iter()
        .map(|l| l.im.abs())
        .filter(|w| *w > 1e-6)
        .reduce(f64::min)
}

#[test]
fn the_first_frequency_follows_southwell_with_stiffening_and_softens_without() {
    for modes in [1, 3] {
        let plain = spinning(uniform(modes), Body::default(), false);
        let stiff = spinning(uniform(modes), Body::default(), true);
        let w0 = first_frequency(&plain, 0.0).unwrap();
        // The clamped-free frequency of the uniform beam: 1.8751^2 sqrt(EI / rho L^4).
        assert!((w0 - 1.875_104_1f64.powi(2)).abs() < 1e-6 * w0, "w0 = {w0}");
        for ratio in [0.3, 0.6, 0.9] {
            let omega = ratio * w0;
            let soft = first_frequency(&plain, omega).unwrap();
            let c_soft = (soft * soft - w0 * w0) / (omega * omega);
            assert!(
                (c_soft + 1.0).abs() < 2e-3,
                "{modes} modes: softening {c_soft}"
            );
            let hard = first_frequency(&stiff, omega).unwrap();
            let c_hard = (hard * hard - w0 * w0) / (omega * omega);
            // Southwell's 1.193 (first mode, uniform cantilever rotating about its root),
            // less the softening: the slope at small spin (with one mode the Ritz estimate is
            // that line; with more, the shape adapts to the spin and the stiffening grows a
            // little slower than Omega^2, but it stays a stiffening).
            if ratio < 0.5 {
                assert!(
                    (c_hard - 0.193).abs() < 0.01,
                    "{modes} modes: stiffening {c_hard}"
                );
            } else {
                assert!(
                    (0.15..0.2).contains(&c_hard),
                    "{modes} modes: stiffening {c_hard}"
                );
            }
            eprintln!("{modes} modes, Omega = {ratio} w0: (w^2 - w0^2)/Omega^2 = {c_soft:.4} without, {c_hard:.4} with");
        }
        // Past w0 the softened link has no restoring stiffness left; the stiffened one does.
        assert!(first_frequency(&plain, 1.2 * w0).is_none());
        assert!(first_frequency(&stiff, 3.0 * w0).is_some());
    }
}

/// The forearm of Khorrami & Zheng's arm (its length, density, EI, modes and payload) spun on
/// a heavy hub.
fn forearm(stiffening: bool) -> Arm {
    let p = ArmConfig::preset("KhorramiZhengArm").unwrap().params();
    spinning(p.links[1].clone(), p.payload, stiffening)
}

#[test]
fn the_khorrami_forearm_spun_at_10_rad_per_s_stays_bounded_only_with_stiffening() {
    for omega in [0.0, 4.0, 8.0, 10.0] {
        let f = |stiffening| {
            first_frequency(&forearm(stiffening), omega).map(|w| w / (2.0 * std::f64::consts::PI))
        };
        eprintln!(
            "forearm at {omega} rad/s: first frequency {:?} Hz without stiffening, {:?} Hz with",
            f(false),
            f(true)
        );
    }
    assert!(
        first_frequency(&forearm(false), 10.0).is_none(),
        "softened: unstable at 10 rad/s"
    );
    assert!(first_frequency(&forearm(true), 10.0).is_some());
    // 5 s of the spin from a small deflection: bounded with stiffening.
    let arm = forearm(true);
    let n = arm.ndof();
    let mut y = DVector::zeros(2 * n);
    y[n] = 10.0;
    y[1] = 0.01;
    let mut ws = Workspace::new(&arm);
    let mut rhs = ArmRhs::new(&arm, &mut ws, &[0.0]);
    let solver = Solver::new(Method::Dopri5, 1e-3, 1e-9);
    let mut worst: f64 = 0.0;
    for k in 0..500 {
        integrate(&mut rhs, &mut y, k as f64 * 0.01, 0.01, &solver).unwrap();
        worst = worst.max(y[1].abs());
    }
    assert!(
        worst < 0.02,
        "the modal coordinate stays of its initial size: {worst}"
    );
    let mut dy = DVector::zeros(2 * n);
    rhs.eval(0.0, &y, &mut dy).unwrap();
}

/// Off by default in the papers' arms. On, it is of second order in the deflection: with the
/// links straight (delta = 0, delta' = 0) B and h are the unstiffened model's (to the
/// quadrature's rounding), and with them bent both change.
#[test]
fn it_is_off_by_default_and_of_second_order_in_the_deflection() {
    for name in ["DeLucaSicilianoArm", "KhorramiZhengArm"] {
        let p = ArmConfig::preset(name).unwrap().params();
        assert!(
            p.links.iter().all(|l| !l.geometric_stiffening),
            "off by default"
        );
        let mut on = p.clone();
        on.links
            .iter_mut()
            .for_each(|l| l.geometric_stiffening = true);
        let (a, b) = (Arm::new(&p).unwrap(), Arm::new(&on).unwrap());
        let (n, nj) = (a.ndof(), a.joints());
        let mut q: Vec<f64> = (0..n).map(|k| 0.01 * (k as f64 + 1.0)).collect();
        let mut qd: Vec<f64> = (0..n).map(|k| 0.3 - 0.1 * k as f64).collect();
        let (mut wa, mut wb) = (Workspace::new(&a), Workspace::new(&b));
        a.mass_and_bias(&q, &qd, &mut wa);
        b.mass_and_bias(&q, &qd, &mut wb);
        assert!(
            (wa.mass_matrix().unwrap() - wb.mass_matrix().unwrap())
                .abs()
                .max()
                > 1e-6,
            "{name}: bent, B changes"
        );
        assert!((&wa.h - &wb.h).abs().max() > 1e-6, "{name}: and h");
        q[nj..].fill(0.0);
        qd[nj..].fill(0.0);
        a.mass_and_bias(&q, &qd, &mut wa);
        b.mass_and_bias(&q, &qd, &mut wb);
        assert!(
            (wa.mass_matrix().unwrap() - wb.mass_matrix().unwrap())
                .abs()
                .max()
                < 1e-13 * wa.mass_matrix().unwrap().abs().max(),
            "{name}: straight, B"
        );
        assert!(
            (&wa.h - &wb.h).abs().max() < 1e-13 * wa.h.abs().max(),
            "{name}: straight, h"
        );
    }
}
