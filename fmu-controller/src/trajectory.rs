//! `JointTrajectory`: rest-to-rest reference of every joint, held at the end point after the
//! travel time.

use crate::config::{per_joint, Profile, TrajectoryConfig};
use crate::Law;
use fmu_export::Values;
use fmu_plant::math::{cos, sin};
use model_description::{ModelDescription, ScalarVariable as Var, Value};
use std::f64::consts::PI;

const PROFILE_CYCLOIDAL: i32 = 1;
const PROFILE_QUINTIC: i32 = 2;

/// Normalised path `s(tau)` on `tau in [0, 1]` and its first two derivatives in tau; both
/// profiles start and end with zero rate and zero acceleration.
pub fn shape(profile: Profile, tau: f64) -> (f64, f64, f64) {
    let t = tau.clamp(0.0, 1.0);
    match profile {
        // De Luca & Siciliano Eq. 38 with the OCR slip mended: the sine's argument is
        // 2 pi t / T and its factor T / (2 pi).
        Profile::Cycloidal => (
            t - sin(2.0 * PI * t) / (2.0 * PI),
            1.0 - cos(2.0 * PI * t),
            2.0 * PI * sin(2.0 * PI * t),
        ),
        Profile::Quintic => (
            t * t * t * (10.0 - 15.0 * t + 6.0 * t * t),
            30.0 * t * t * (1.0 - t) * (1.0 - t),
            60.0 * t * (1.0 - t) * (1.0 - 2.0 * t),
        ),
    }
}

pub struct Trajectory {
    md: ModelDescription,
    profile: u32,
    start: Vec<u32>,
    end: Vec<u32>,
    start_time: u32,
    travel_time: u32,
    angle: Vec<u32>,
    rate: Vec<u32>,
    acceleration: Vec<u32>,
}

impl Trajectory {
    pub fn new(mut md: ModelDescription, c: &TrajectoryConfig) -> Result<Self, String> {
        per_joint("start", &c.start, c.joints)?;
        per_joint("end", &c.end, c.joints)?;
        let n = c.joints;
        let out =
            |md: &mut ModelDescription, what: &str, unit: &'static str, desc: &str| -> Vec<u32> {
                (1..=n)
                    .map(|i| {
                        md.add(
                            Var::real(
                                &format!("joint[{i}].{what}"),
                                &format!("{desc} of joint {i}"),
                            )
                            .output(vec![])
                            .unit(unit),
                        )
                    })
                    .collect()
            };
        let angle = out(&mut md, "angle", "rad", "Desired angle");
        let rate = out(&mut md, "rate", "rad/s", "Desired rate");
        let acceleration = out(&mut md, "acceleration", "rad/s2", "Desired acceleration");
        let start_profile = match c.profile {
            Profile::Cycloidal => PROFILE_CYCLOIDAL,
            Profile::Quintic => PROFILE_QUINTIC,
        };
        let profile = md.add(
            Var::integer("profile", "1 = De Luca & Siciliano Eq. 38 (cycloidal), 2 = fifth-degree polynomial (Khorrami & Zheng)")
                .fixed(Value::Integer(start_profile))
                .min(1.0)
                .max(2.0),
        );
        let point =
            |md: &mut ModelDescription, what: &str, values: &[f64], desc: &str| -> Vec<u32> {
                values
                    .iter()
                    .enumerate()
                    .map(|(k, x)| {
                        md.add(
                            Var::real(
                                &format!("joint[{}].{what}", k + 1),
                                &format!("{desc} of joint {}", k + 1),
                            )
                            .fixed(Value::Real(*x))
                            .unit("rad"),
                        )
                    })
                    .collect()
            };
        let start = point(&mut md, "start", &c.start, "Start angle");
        let end = point(&mut md, "end", &c.end, "End angle");
        let start_time = md.add(
            Var::real("startTime", "Time the motion starts")
                .fixed(Value::Real(c.start_time))
                .unit("s"),
        );
        let travel_time = md.add(
            Var::real("travelTime", "Travel time T")
                .fixed(Value::Real(c.travel_time))
                .unit("s")
                .positive(),
        );
        Ok(Trajectory {
            md,
            profile,
            start,
            end,
            start_time,
            travel_time,
            angle,
            rate,
            acceleration,
        })
    }
}

impl Law for Trajectory {
    fn description(&self) -> &ModelDescription {
        &self.md
    }

    fn initialize(&mut self, v: &mut Values, time: f64) -> Result<(), String> {
        let t = v.real(self.travel_time);
        if t.is_nan() || t <= 0.0 {
            return Err(format!("travelTime must be > 0, got {t}"));
        }
        self.outputs(v, time)
    }

    fn outputs(&mut self, v: &mut Values, time: f64) -> Result<(), String> {
        let profile = match v.integer(self.profile) {
            PROFILE_CYCLOIDAL => Profile::Cycloidal,
            PROFILE_QUINTIC => Profile::Quintic,
            other => return Err(format!("profile must be 1 or 2, got {other}")),
        };
        let big_t = v.real(self.travel_time);
        let tau = (time - v.real(self.start_time)) / big_t;
        let (s, ds, dds) = shape(profile, tau);
        let moving = (0.0..=1.0).contains(&tau);
        for k in 0..self.angle.len() {
            let (a, b) = (v.real(self.start[k]), v.real(self.end[k]));
            v.set_real(self.angle[k], a + (b - a) * s);
            v.set_real(
                self.rate[k],
                if moving { (b - a) * ds / big_t } else { 0.0 },
            );
            v.set_real(
                self.acceleration[k],
                if moving {
                    (b - a) * dds / (big_t * big_t)
                } else {
                    0.0
                },
            );
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn profiles_are_rest_to_rest_and_consistent() {
        for p in [Profile::Cycloidal, Profile::Quintic] {
            assert_eq!(shape(p, 0.0), (0.0, 0.0, 0.0));
            let (s1, d1, dd1) = shape(p, 1.0);
            assert!((s1 - 1.0).abs() < 1e-15 && d1.abs() < 1e-12 && dd1.abs() < 1e-9);
            // derivatives by central differences
            for tau in [0.1, 0.37, 0.5, 0.81] {
                let e = 1e-6;
                let (sp, dp, _) = shape(p, tau + e);
                let (sm, dm, _) = shape(p, tau - e);
                let (_, d, dd) = shape(p, tau);
                assert!(((sp - sm) / (2.0 * e) - d).abs() < 1e-8);
                assert!(((dp - dm) / (2.0 * e) - dd).abs() < 1e-6);
            }
        }
    }
}
