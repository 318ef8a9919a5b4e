//! Variables the controller FMUs share, declared once: measured joint states and joint
//! references.

use fmu_export::derivatives::{Real, Variables};

/// Reads several Real variables (in the scalar of the evaluation).
pub fn read<T: Real>(v: &impl Variables<T>, vrs: &[u32]) -> Vec<T> {
    vrs.iter().map(|r| v.real(*r)).collect()
}

fmu_export::variables! {
    /// Inputs `joint[i].angle`, `joint[i].rate`: the measured joint state (wire the plant's
    /// outputs of the same names).
    pub struct Measured(joints: usize) {
        angle[joints] = |i| real(&format!("joint[{i}].angle"), &format!("Measured angle of joint {i}"))
            .input(0.0).unit("rad"),
        rate[joints] = |i| real(&format!("joint[{i}].rate"), &format!("Measured rate of joint {i}"))
            .input(0.0).unit("rad/s"),
    }
}

impl Measured {
    pub fn all(&self) -> Vec<u32> {
        self.angle.iter().chain(&self.rate).copied().collect()
    }
}

fmu_export::variables! {
    /// Inputs `joint[i].angleRef`, `joint[i].rateRef` and, when asked for,
    /// `joint[i].accelerationRef` (wire a JointTrajectory's `joint[i].angle`, `.rate`,
    /// `.acceleration`).
    pub struct Reference(joints: usize, with_acceleration: bool) {
        angle[joints] = |i| real(&format!("joint[{i}].angleRef"), &format!("Desired angle of joint {i}"))
            .input(0.0).unit("rad"),
        rate[joints] = |i| real(&format!("joint[{i}].rateRef"), &format!("Desired rate of joint {i}"))
            .input(0.0).unit("rad/s"),
        acceleration[if with_acceleration { joints } else { 0 }] = |i| real(
            &format!("joint[{i}].accelerationRef"),
            &format!("Desired acceleration of joint {i}"),
        )
        .input(0.0).unit("rad/s2"),
    }
}

impl Reference {
    pub fn all(&self) -> Vec<u32> {
        self.angle
            .iter()
            .chain(&self.rate)
            .chain(&self.acceleration)
            .copied()
            .collect()
    }
}
