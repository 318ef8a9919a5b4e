//! `JointPD`: `u_i = K_P,i (theta_ref,i - theta_i) + K_D,i (theta_ref,i' - theta_i') + u_ff,i`.

use crate::config::{per_joint, PdConfig};
use crate::signals::{gains, read, torques, Measured, Reference};
use crate::Law;
use fmu_export::Values;
use model_description::{ModelDescription, ScalarVariable as Var, Value};

pub struct JointPd {
    md: ModelDescription,
    measured: Measured,
    reference: Reference,
    feedforward: Vec<u32>,
    kp: Vec<u32>,
    kd: Vec<u32>,
    torque: Vec<u32>,
}

impl JointPd {
    pub fn new(mut md: ModelDescription, c: &PdConfig) -> Result<Self, String> {
        per_joint("kp", &c.kp, c.joints)?;
        per_joint("kd", &c.kd, c.joints)?;
        let measured = Measured::declare(&mut md, c.joints);
        let reference = Reference::declare(&mut md, c.joints, false);
        let feedforward: Vec<u32> = (1..=c.joints)
            .map(|i| {
                md.add(
                    Var::real(
                        &format!("joint[{i}].torqueFeedforward"),
                        &format!("Feedforward torque added for joint {i}"),
                    )
                    .input(Value::Real(0.0))
                    .unit("N.m"),
                )
            })
            .collect();
        let mut inputs = measured.all();
        inputs.extend(reference.all());
        inputs.extend(&feedforward);
        let torque = torques(&mut md, c.joints, &inputs, "PD torque");
        let kp = gains(&mut md, "kp", "N.m/rad", &c.kp, "Proportional gain");
        let kd = gains(&mut md, "kd", "N.m.s/rad", &c.kd, "Derivative gain");
        Ok(JointPd {
            md,
            measured,
            reference,
            feedforward,
            kp,
            kd,
            torque,
        })
    }
}

impl Law for JointPd {
    fn description(&self) -> &ModelDescription {
        &self.md
    }

    fn initialize(&mut self, v: &mut Values, time: f64) -> Result<(), String> {
        self.outputs(v, time)
    }

    fn outputs(&mut self, v: &mut Values, _time: f64) -> Result<(), String> {
        let (th, w) = (read(v, &self.measured.angle), read(v, &self.measured.rate));
        let (th_r, w_r) = (
            read(v, &self.reference.angle),
            read(v, &self.reference.rate),
        );
        for k in 0..self.torque.len() {
            let u = v.real(self.kp[k]) * (th_r[k] - th[k])
                + v.real(self.kd[k]) * (w_r[k] - w[k])
                + v.real(self.feedforward[k]);
            v.set_real(self.torque[k], u);
        }
        Ok(())
    }
}
