//! `JointTrajectory`: rest-to-rest reference of every joint, held at the end point after the
//! travel time.

use crate::config::{per_joint, Profile, TrajectoryConfig};
use crate::Law;
use fmu_export::Values;
use fmu_plant::math::sincos;
use model_description::ModelDescription;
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
        Profile::Cycloidal => {
            // One argument reduction for both (sincos gives sin's and cos's bits).
            let (s, c) = sincos(2.0 * PI * t);
            (t - s / (2.0 * PI), 1.0 - c, 2.0 * PI * s)
        }
        Profile::Quintic => (
            t * t * t * (10.0 - 15.0 * t + 6.0 * t * t),
            30.0 * t * t * (1.0 - t) * (1.0 - t),
            60.0 * t * (1.0 - t) * (1.0 - 2.0 * t),
        ),
    }
}

fmu_export::variables! {
    /// JointTrajectory's variables, in value-reference order.
    struct Variables(n: usize, c: &TrajectoryConfig, profile: i32) {
        angle[n] = |i| real(&format!("joint[{i}].angle"), &format!("Desired angle of joint {i}"))
            .output(vec![]).unit("rad"),
        rate[n] = |i| real(&format!("joint[{i}].rate"), &format!("Desired rate of joint {i}"))
            .output(vec![]).unit("rad/s"),
        acceleration[n] = |i| real(
            &format!("joint[{i}].acceleration"),
            &format!("Desired acceleration of joint {i}"),
        )
        .output(vec![]).unit("rad/s2"),
        profile = integer(
            "profile",
            "1 = De Luca & Siciliano Eq. 38 (cycloidal), 2 = fifth-degree polynomial (Khorrami & Zheng)",
        )
        .fixed(profile).min(1.0).max(2.0),
        start[n] = |i| real(&format!("joint[{i}].start"), &format!("Start angle of joint {i}"))
            .fixed(c.start[i - 1]).unit("rad"),
        end[n] = |i| real(&format!("joint[{i}].end"), &format!("End angle of joint {i}"))
            .fixed(c.end[i - 1]).unit("rad"),
        start_time = real("startTime", "Time the motion starts").fixed(c.start_time).unit("s"),
        travel_time = real("travelTime", "Travel time T").fixed(c.travel_time).unit("s").positive(),
    }
}

pub struct Trajectory {
    md: ModelDescription,
    v: Variables,
}

impl Trajectory {
    pub fn new(mut md: ModelDescription, c: &TrajectoryConfig) -> Result<Self, String> {
        per_joint(c.joints, &[("start", &c.start), ("end", &c.end)])?;
        let profile = match c.profile {
            Profile::Cycloidal => PROFILE_CYCLOIDAL,
            Profile::Quintic => PROFILE_QUINTIC,
        };
        let v = Variables::declare(&mut md, c.joints, c, profile);
        Ok(Trajectory { md, v })
    }
}

impl Law for Trajectory {
    fn description(&self) -> &ModelDescription {
        &self.md
    }

    /// A reference, not a controller: no sample period.
    fn sampled(&self) -> bool {
        false
    }

    fn initialize(&mut self, v: &mut Values, time: f64) -> Result<(), String> {
        let t = v.real(self.v.travel_time);
        if t.is_nan() || t <= 0.0 {
            return Err(format!("travelTime must be > 0, got {t}"));
        }
        self.outputs(v, time)
    }

    fn outputs(&mut self, v: &mut Values, time: f64) -> Result<(), String> {
        let p = &self.v;
        let profile = match v.integer(p.profile) {
            PROFILE_CYCLOIDAL => Profile::Cycloidal,
            PROFILE_QUINTIC => Profile::Quintic,
            other => return Err(format!("profile must be 1 or 2, got {other}")),
        };
        let big_t = v.real(p.travel_time);
        let tau = (time - v.real(p.start_time)) / big_t;
        let (s, ds, dds) = shape(profile, tau);
        let moving = (0.0..=1.0).contains(&tau);
        for k in 0..p.angle.len() {
            let (a, b) = (v.real(p.start[k]), v.real(p.end[k]));
            v.set_real(p.angle[k], a + (b - a) * s);
            v.set_real(p.rate[k], if moving { (b - a) * ds / big_t } else { 0.0 });
            v.set_real(
                p.acceleration[k],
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
