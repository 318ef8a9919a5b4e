//! `TipVelocityFeedback` (Khorrami & Zheng Eqs. 38-48): the static output feedback `w = K y`
//! of the outer loop, on the measured output
//! `y = tipVelocity + sum_i joint[i].rateWeight * joint[i].rate`. With `tipVelocity` wired to
//! the plant's `link[N].tip.deflectionRate` (the relative tip velocity `alpha_2'(L_2, t)`), the
//! weights select what the design assumed y to be (`flexarm design-outer-loop --output`):
//! 0 for the relative tip velocity, `L_2` on the last joint for the velocity relative to the
//! previous link, ... (docs/controllers.md).

use crate::config::{per_joint, TipFeedbackConfig};
use crate::signals::gains;
use crate::Law;
use fmu_export::Values;
use model_description::{ModelDescription, ScalarVariable as Var, Value};

pub struct TipVelocityFeedback {
    md: ModelDescription,
    tip_velocity: u32,
    joint_rate: Vec<u32>,
    weight: Vec<u32>,
    gain: Vec<u32>,
    w: Vec<u32>,
}

impl TipVelocityFeedback {
    pub fn new(mut md: ModelDescription, c: &TipFeedbackConfig) -> Result<Self, String> {
        per_joint("gain", &c.gain, c.joints)?;
        per_joint("rateWeights", &c.rate_weights, c.joints)?;
        let tip_velocity = md.add(
            Var::real("tipVelocity", "Measured tip velocity relative to the last link's base frame (wire link[N].tip.deflectionRate)")
                .input(Value::Real(0.0))
                .unit("m/s"),
        );
        let joint_rate: Vec<u32> = (1..=c.joints)
            .map(|i| {
                md.add(
                    Var::real(
                        &format!("joint[{i}].rate"),
                        &format!("Measured rate of joint {i} (used when its rateWeight is not 0)"),
                    )
                    .input(Value::Real(0.0))
                    .unit("rad/s"),
                )
            })
            .collect();
        let mut inputs = vec![tip_velocity];
        inputs.extend(&joint_rate);
        let w = (1..=c.joints)
            .map(|i| {
                md.add(
                    Var::real(&format!("joint[{i}].w"), &format!("Outer-loop correction of joint {i}'s acceleration (wire InnerLoop joint[{i}].w)"))
                        .output(inputs.clone())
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
        let weight = c
            .rate_weights
            .iter()
            .enumerate()
            .map(|(k, w)| {
                let i = k + 1;
                md.add(
                    Var::real(
                        &format!("joint[{i}].rateWeight"),
                        &format!("Weight of joint {i}'s rate in y (the output the design assumed)"),
                    )
                    .fixed(Value::Real(*w))
                    .unit("m"),
                )
            })
            .collect();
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
        let y = v.real(self.tip_velocity)
            + self
                .weight
                .iter()
                .zip(&self.joint_rate)
                .map(|(w, r)| v.real(*w) * v.real(*r))
                .sum::<f64>();
        for (w, g) in self.w.iter().zip(&self.gain) {
            let k = v.real(*g);
            v.set_real(*w, k * y);
        }
        Ok(())
    }
}
