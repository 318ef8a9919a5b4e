//! Variables the controller FMUs share, declared once: measured joint states, joint references,
//! torque outputs and per-joint gains.

use fmu_export::Values;
use model_description::{ModelDescription, ScalarVariable as Var, Value};

/// Reads several Real variables.
pub fn read(v: &Values, vrs: &[u32]) -> Vec<f64> {
    vrs.iter().map(|r| v.real(*r)).collect()
}

/// Inputs `joint[i].angle`, `joint[i].rate`: the measured joint state (wire the plant's
/// outputs of the same names).
pub struct Measured {
    pub angle: Vec<u32>,
    pub rate: Vec<u32>,
}

impl Measured {
    pub fn declare(md: &mut ModelDescription, joints: usize) -> Self {
        let input =
            |md: &mut ModelDescription, i: usize, what: &str, unit: &'static str, desc: &str| {
                md.add(
                    Var::real(&format!("joint[{i}].{what}"), desc)
                        .input(Value::Real(0.0))
                        .unit(unit),
                )
            };
        let angle = (1..=joints)
            .map(|i| {
                input(
                    md,
                    i,
                    "angle",
                    "rad",
                    &format!("Measured angle of joint {i}"),
                )
            })
            .collect();
        let rate = (1..=joints)
            .map(|i| {
                input(
                    md,
                    i,
                    "rate",
                    "rad/s",
                    &format!("Measured rate of joint {i}"),
                )
            })
            .collect();
        Measured { angle, rate }
    }

    pub fn all(&self) -> Vec<u32> {
        self.angle.iter().chain(&self.rate).copied().collect()
    }
}

/// Inputs `joint[i].angleRef`, `joint[i].rateRef`, `joint[i].accelerationRef` (wire a
/// JointTrajectory's `joint[i].angle`, `.rate`, `.acceleration`).
pub struct Reference {
    pub angle: Vec<u32>,
    pub rate: Vec<u32>,
    pub acceleration: Vec<u32>,
}

impl Reference {
    pub fn declare(md: &mut ModelDescription, joints: usize, with_acceleration: bool) -> Self {
        let input = |md: &mut ModelDescription, name: String, unit: &'static str, desc: String| {
            md.add(Var::real(&name, &desc).input(Value::Real(0.0)).unit(unit))
        };
        let angle = (1..=joints)
            .map(|i| {
                input(
                    md,
                    format!("joint[{i}].angleRef"),
                    "rad",
                    format!("Desired angle of joint {i}"),
                )
            })
            .collect();
        let rate = (1..=joints)
            .map(|i| {
                input(
                    md,
                    format!("joint[{i}].rateRef"),
                    "rad/s",
                    format!("Desired rate of joint {i}"),
                )
            })
            .collect();
        let acceleration = if with_acceleration {
            (1..=joints)
                .map(|i| {
                    input(
                        md,
                        format!("joint[{i}].accelerationRef"),
                        "rad/s2",
                        format!("Desired acceleration of joint {i}"),
                    )
                })
                .collect()
        } else {
            Vec::new()
        };
        Reference {
            angle,
            rate,
            acceleration,
        }
    }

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
