//! `TipVelocityFeedback` (Khorrami & Zheng Eqs. 38-48): the static output feedback `w = K y`
//! of the outer loop, on the measured output
//! `y = tipVelocity + sum_i joint[i].rateWeight * joint[i].rate`. With `tipVelocity` wired to
//! the plant's `link[N].tip.deflectionRate` (the relative tip velocity `alpha_2'(L_2, t)`), the
//! weights select what the design assumed y to be (`flexarm design-outer-loop --output`):
//! 0 for the relative tip velocity, `L_2` on the last joint for the velocity relative to the
//! previous link, ... (docs/controllers.md).

use crate::config::{per_joint, TipFeedbackConfig};
use crate::generic_law;
use fmu_export::derivatives::{Real, Variables as Vars};
use model_description::ModelDescription;

fmu_export::variables! {
    /// The outer loop's variables, in value-reference order.
    struct Variables(joints: usize, c: &TipFeedbackConfig) {
        tip_velocity = real(
            "tipVelocity",
            "Measured tip velocity relative to the last link's base frame (wire link[N].tip.deflectionRate)",
        )
        .input(0.0).unit("m/s"),
        joint_rate[joints] = |i| real(
            &format!("joint[{i}].rate"),
            &format!("Measured rate of joint {i} (used when its rateWeight is not 0)"),
        )
        .input(0.0).unit("rad/s"),
        w[joints] = |i| real(
            &format!("joint[{i}].w"),
            &format!("Outer-loop correction of joint {i}'s acceleration (wire InnerLoop joint[{i}].w)"),
        )
        .output([&[tip_velocity], joint_rate.as_slice()].concat()).unit("rad/s2"),
        gain[joints] = |i| real(&format!("joint[{i}].gain"), &format!("Output-feedback gain K of joint {i}"))
            .tunable(c.gain[i - 1]).unit("rad/(m.s)"),
        weight[joints] = |i| real(
            &format!("joint[{i}].rateWeight"),
            &format!("Weight of joint {i}'s rate in y (the output the design assumed)"),
        )
        .fixed(c.rate_weights[i - 1]).unit("m"),
    }
}

pub struct TipVelocityFeedback {
    md: ModelDescription,
    v: Variables,
}

impl TipVelocityFeedback {
    pub fn new(mut md: ModelDescription, c: &TipFeedbackConfig) -> Result<Self, String> {
        per_joint(
            c.joints,
            &[("gain", &c.gain), ("rateWeights", &c.rate_weights)],
        )?;
        let v = Variables::declare(&mut md, c.joints, c);
        Ok(TipVelocityFeedback { md, v })
    }
}

generic_law!(TipVelocityFeedback);

impl TipVelocityFeedback {
    /// `w = K y`, once, in the scalar of the evaluation.
    fn law<T: Real>(&self, v: &mut impl Vars<T>) {
        let p = &self.v;
        let y = v.real(p.tip_velocity)
            + p.weight
                .iter()
                .zip(&p.joint_rate)
                .map(|(w, r)| v.real(*r) * v.values().real(*w))
                .sum::<T>();
        for (w, g) in p.w.iter().zip(&p.gain) {
            let k = v.values().real(*g);
            v.set_real(*w, y * k);
        }
    }
}
