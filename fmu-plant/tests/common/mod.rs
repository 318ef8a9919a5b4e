//! What several of the arm's physics tests share.

use fmu_plant::arm::{Arm, ArmRhs, Workspace};
use nalgebra::DVector;
use ode::{integrate, Method, Solver};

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
    let mut f = ArmRhs {
        arm,
        ws: &mut ws,
        u: &u,
        friction: &[],
    };
    let solver = Solver {
        method: Method::Dopri5,
        max_step: 1e-2,
        tolerance: 1e-11,
    };
    for k in 0..steps {
        integrate(&mut f, y, k as f64 * dt, dt, &solver).unwrap();
        each(y);
    }
}
