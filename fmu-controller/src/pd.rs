//! `JointPD`: `u_i = K_P,i (theta_ref,i - theta_i) + K_D,i (theta_ref,i' - theta_i') + u_ff,i`.

use crate::config::{per_joint, PdConfig};
use crate::generic_law;
use crate::signals::{Measured, Reference};
use fmu_export::derivatives::{Real, Variables};
use model_description::ModelDescription;

fmu_export::variables! {
    /// JointPD's own variables (after the measured and reference inputs).
    struct PdVariables(joints: usize, c: &PdConfig, inputs: &[u32]) {
        feedforward[joints] = |i| real(
            &format!("joint[{i}].torqueFeedforward"),
            &format!("Feedforward torque added for joint {i}"),
        )
        .input(0.0).unit("N.m"),
        torque[joints] = |i| real(&format!("joint[{i}].torque"), &format!("PD torque for joint {i}"))
            .output([inputs, &feedforward].concat()).unit("N.m"),
        kp[joints] = |i| real(&format!("joint[{i}].kp"), &format!("Proportional gain of joint {i}"))
            .tunable(c.kp[i - 1]).unit("N.m/rad"),
        kd[joints] = |i| real(&format!("joint[{i}].kd"), &format!("Derivative gain of joint {i}"))
            .tunable(c.kd[i - 1]).unit("N.m.s/rad"),
    }
}

pub struct JointPd {
    md: ModelDescription,
    measured: Measured,
    reference: Reference,
    v: PdVariables,
}

impl JointPd {
    pub fn new(mut md: ModelDescription, c: &PdConfig) -> Result<Self, String> {
        per_joint(c.joints, &[("kp", &c.kp), ("kd", &c.kd)])?;
        let measured = Measured::declare(&mut md, c.joints);
        let reference = Reference::declare(&mut md, c.joints, false);
        let inputs = [measured.all(), reference.all()].concat();
        let v = PdVariables::declare(&mut md, c.joints, c, &inputs);
        Ok(JointPd {
            md,
            measured,
            reference,
            v,
        })
    }
}

generic_law!(JointPd);

impl JointPd {
    /// The law, once, in the scalar of the evaluation (each joint's inputs read where they
    /// are used: an evaluation allocates nothing).
    fn law<T: Real>(&self, v: &mut impl Variables<T>) {
        let (m, r, p) = (&self.measured, &self.reference, &self.v);
        for k in 0..p.torque.len() {
            let (th, w) = (v.real(m.angle[k]), v.real(m.rate[k]));
            let (th_r, w_r) = (v.real(r.angle[k]), v.real(r.rate[k]));
            let (kp, kd) = (v.values().real(p.kp[k]), v.values().real(p.kd[k]));
            let u = (th_r - th) * kp + (w_r - w) * kd + v.real(p.feedforward[k]);
            v.set_real(p.torque[k], u);
        }
    }
}
