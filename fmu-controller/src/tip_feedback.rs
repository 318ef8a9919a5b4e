//! `TipVelocityFeedback` (Khorrami & Zheng Eqs. 38-48): the static output feedback `w = K y`
//! of the outer loop, on the measured tip velocity
//! `y = tipVelocity + jointRateWeight * jointRate`. With `tipVelocity` wired to the plant's
//! `link[N].tip.deflectionRate` (the relative tip velocity `alpha_2'(L_2, t)`) and weight 0 this
//! is the paper's y_1; weight `L_2` adds the joint's contribution (the NOTES' open choice).

use crate::config::{per_joint, TipFeedbackConfig};
use crate::signals::gains;
use crate::Law;
use fmi2_slave::Values;
use model_description::{ModelDescription, ScalarVariable as Var, Value};

pub struct TipVelocityFeedback {
    md: ModelDescription,
    tip_velocity: u32,
    joint_rate: u32,
    weight: u32,
    gain: Vec<u32>,
    w: Vec<u32>,
}

impl TipVelocityFeedback {
    pub fn new(mut md: ModelDescription, c: &TipFeedbackConfig) -> Result<Self, String> {
        per_joint("gain", &c.gain, c.joints)?;
        let tip_velocity = md.add(
            Var::real("tipVelocity", "Measured tip velocity relative to the last link's base frame (wire link[N].tip.deflectionRate)")
                .input(Value::Real(0.0))
                .unit("m/s"),
        );
        let joint_rate = md.add(
            Var::real(
                "jointRate",
                "Measured rate of the last joint (used when jointRateWeight is not 0)",
            )
            .input(Value::Real(0.0))
            .unit("rad/s"),
        );
        let w = (1..=c.joints)
            .map(|i| {
                md.add(
                    Var::real(&format!("joint[{i}].w"), &format!("Outer-loop correction of joint {i}'s acceleration (wire InnerLoop joint[{i}].w)"))
                        .output(vec![tip_velocity, joint_rate])
                        .unit("rad/s2"),
                )
            })
            .collect();
        let gain = gains(
            &mut md,
            "gain",
            "rad/(m.s)",
            &c.gain,
            "Output-feedback gain K",
        );
        let weight = md.add(
            Var::real("jointRateWeight", "y = tipVelocity + jointRateWeight * jointRate; L_N adds the joint's own contribution")
                .fixed(Value::Real(c.joint_rate_weight))
                .unit("m"),
        );
        Ok(TipVelocityFeedback {
            md,
            tip_velocity,
            joint_rate,
            weight,
            gain,
            w,
        })
    }
}

impl Law for TipVelocityFeedback {
    fn description(&self) -> &ModelDescription {
        &self.md
    }

    fn initialize(&mut self, v: &mut Values, time: f64) -> Result<(), String> {
        self.outputs(v, time)
    }

    fn outputs(&mut self, v: &mut Values, _time: f64) -> Result<(), String> {
        let y = v.real(self.tip_velocity) + v.real(self.weight) * v.real(self.joint_rate);
        for (w, g) in self.w.iter().zip(&self.gain) {
            let k = v.real(*g);
            v.set_real(*w, k * y);
        }
        Ok(())
    }
}
