//! What several of the arm's physics tests share.

use fmu_plant::arm::{Arm, ArmParams, ArmRhs, Body, LinkParams, ModeShapes, Workspace};
use fmu_plant::config::ArmConfig;
use nalgebra::DVector;
use ode::{integrate, Method, Solver};

/// The arms of `params`, built (each test's list is valid by construction), each with its
/// workspace.
#[allow(dead_code)] // not every test file that includes this module builds lists of arms
pub fn built(params: Vec<ArmParams>) -> impl Iterator<Item = (Arm, Workspace)> {
    params.into_iter().map(|p| {
        let arm = Arm::new(&p).unwrap();
        let ws = Workspace::new(&arm);
        (arm, ws)
    })
}

/// Integrates the arm without input from `y` over `steps` intervals of `dt`, adaptive and
/// tight (Dormand-Prince at 1e-11, steps of at most 10 ms), so that what is left is the
/// model's own (in)consistency, not the integrator's error on the stiffest mode (158 Hz in the
/// mixed arm of physics.rs); `each` sees the state after every interval.
pub fn free_motion(
    arm: &Arm,
    y: &mut DVector<f64>,
    (dt, steps): (f64, usize),
    mut each: impl FnMut(&DVector<f64>),
) {
    let mut ws = Workspace::new(arm);
    let u = vec![0.0; arm.joints()];
    let mut f = ArmRhs::new(arm, &mut ws, &u);
    let solver = Solver::new(Method::Dopri5, 1e-2, 1e-11);
    for k in 0..steps {
        integrate(&mut f, y, k as f64 * dt, dt, &solver).unwrap();
        each(y);
    }
}

/// A shipped preset's arm.
pub fn preset(name: &str) -> ArmParams {
    ArmConfig::preset(name).unwrap().params()
}

/// `p` with geometric stiffening on every flexible link (the second-order model,
/// docs/model-notes.md).
pub fn stiffened(mut p: ArmParams) -> ArmParams {
    for l in &mut p.links {
        l.geometric_stiffening = true;
    }
    p
}

/// A three-link arm mixing rigid and flexible links of both mode-shape kinds, with the hubs
/// `(mass, inertia)` at its joints and a small payload, no damping and no gravity.
pub fn mixed(hubs: [(f64, f64); 3]) -> ArmParams {
    let link = |modes, shapes| LinkParams {
        length: 0.4,
        mass_per_length: 0.3,
        ei: 2.0,
        modes,
        shapes,
        damping_factor: 0.0,
        geometric_stiffening: false,
    };
    let body = |(mass, inertia)| Body { mass, inertia };
    ArmParams {
        links: vec![
            link(2, ModeShapes::ClampedMass),
            link(0, ModeShapes::ClampedFree),
            link(3, ModeShapes::ClampedFree),
        ],
        hubs: hubs.map(body).to_vec(),
        payload: body((0.05, 1e-4)),
        gravity: [0.0, 0.0],
    }
}
