//! Variables the controller FMUs share, declared once: measured joint states, joint references,
//! torque outputs and per-joint gains.

use fmu_export::Values;
use model_description::{ModelDescription, ScalarVariable as Var, Value};

/// Reads several Real variables.
pub fn read(v: &Values, vrs: &[u32]) -> Vec<f64> {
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

/// Outputs `joint[i].torque`, each depending directly on `depends_on`.
pub fn torques(
    md: &mut ModelDescription,
    joints: usize,
    depends_on: &[u32],
    desc: &str,
) -> Vec<u32> {
    (1..=joints)
        .map(|i| {
            md.add(
                Var::real(
                    &format!("joint[{i}].torque"),
                    &format!("{desc} for joint {i}"),
                )
                .output(depends_on.to_vec())
                .unit("N.m"),
            )
        })
        .collect()
}

/// Tunable per-joint gains `joint[i].<name>` with start values `values`.
pub fn gains(
    md: &mut ModelDescription,
    name: &str,
    unit: &'static str,
    values: &[f64],
    desc: &str,
) -> Vec<u32> {
    values
        .iter()
        .enumerate()
        .map(|(k, g)| {
            let i = k + 1;
            let mut var = Var::real(
                &format!("joint[{i}].{name}"),
                &format!("{desc} of joint {i}"),
            )
            .tunable(Value::Real(*g));
            if !unit.is_empty() {
                var = var.unit(unit);
            }
            md.add(var)
        })
        .collect()
}
