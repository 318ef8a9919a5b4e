//! `InnerLoop` (Khorrami & Zheng Eqs. 34-37): feedback linearisation of the O(1) rigid-body
//! dynamics, `v_i = theta_ref,i'' - K_i1 (theta_i - theta_ref,i) - K_i2 (theta_i' -
//! theta_ref,i') + w_i` and, with the nondimensional scaling of Eqs. 21-25 undone,
//! `u = D(theta) v + h(theta, theta')`: the computed torque of the nominal arm taken rigid
//! (`fmu_plant::arm::Arm::inversion` with no modes). The `scaling` parameter offers the
//! printed Eq. 22 as a named variant (docs/controllers.md).

use crate::config::{per_joint, InnerLoopConfig, Scaling};
use crate::signals::{gains, read, torques, Measured, Reference};
use crate::Law;
use fmu_export::Values;
use fmu_plant::config::ArmConfig;
use fmu_plant::parameters::{ArmParameters, LazyArm};
use model_description::{ModelDescription, ScalarVariable as Var, Value};
use nalgebra::DVector;

const SCALING_CONSISTENT: i32 = 1;
const SCALING_PRINTED: i32 = 2;

pub struct InnerLoop {
    md: ModelDescription,
    measured: Measured,
    reference: Reference,
    w: Vec<u32>,
    k1: Vec<u32>,
    k2: Vec<u32>,
    scaling: u32,
    torque: Vec<u32>,
    nominal: LazyArm,
}

impl InnerLoop {
    pub fn new(
        mut md: ModelDescription,
        c: &InnerLoopConfig,
        arm: &ArmConfig,
    ) -> Result<Self, String> {
        let n = arm.links.len();
        per_joint("k1", &c.k1, n)?;
        per_joint("k2", &c.k2, n)?;
        let measured = Measured::declare(&mut md, n);
        let reference = Reference::declare(&mut md, n, true);
        let w: Vec<u32> = (1..=n)
            .map(|i| {
                md.add(
                    Var::real(
                        &format!("joint[{i}].w"),
                        &format!("Outer-loop correction added to v_{i}"),
                    )
                    .input(Value::Real(0.0))
                    .unit("rad/s2"),
                )
            })
            .collect();
        let mut inputs = measured.all();
        inputs.extend(reference.all());
        inputs.extend(&w);
        let torque = torques(&mut md, n, &inputs, "Inner-loop torque");
        let k1 = gains(&mut md, "k1", "1/s2", &c.k1, "Position gain K_i1");
        let k2 = gains(&mut md, "k2", "1/s", &c.k2, "Rate gain K_i2");
        let start = match c.scaling {
            Scaling::Consistent => SCALING_CONSISTENT,
            Scaling::Printed => SCALING_PRINTED,
        };
        let scaling = md.add(
            Var::integer("scaling", "1 = torques in SI as Eqs. 24/26 require (u = D v + h); 2 = Eq. 22 as printed (u_1 scaled by rho_2/rho_1)")
                .fixed(Value::Integer(start))
                .min(1.0)
                .max(2.0),
        );
        let what = " (the controller's nominal model)";
        let mut params = ArmParameters::declare(&mut md, arm, false, what);
        params.declare_gravity(&mut md, what);
        let nominal = LazyArm::new(params);
        Ok(InnerLoop {
            md,
            measured,
            reference,
            w,
            k1,
            k2,
            scaling,
            torque,
            nominal,
        })
    }
}

impl Law for InnerLoop {
    fn description(&self) -> &ModelDescription {
        &self.md
    }

    fn initialize(&mut self, v: &mut Values, time: f64) -> Result<(), String> {
        let (arm, _) = self.nominal.rebuild(v)?;
        if v.integer(self.scaling) == SCALING_PRINTED && arm.joints() != 2 {
            return Err("the printed scaling of Eq. 22 is defined for two links only".into());
        }
        self.outputs(v, time)
    }

    fn outputs(&mut self, v: &mut Values, _time: f64) -> Result<(), String> {
        let (arm, ws) = self.nominal.get(v)?;
        let th = read(v, &self.measured.angle);
        let w = read(v, &self.measured.rate);
        let (th_r, w_r, a_r) = (
            read(v, &self.reference.angle),
            read(v, &self.reference.rate),
            read(v, &self.reference.acceleration),
        );
        let corr = read(v, &self.w);
        let a: Vec<f64> = (0..th.len())
            .map(|k| {
                a_r[k]
                    - v.real(self.k1[k]) * (th[k] - th_r[k])
                    - v.real(self.k2[k]) * (w[k] - w_r[k])
                    + corr[k]
            })
            .collect();
        let (mut u, _) = arm.inversion(&DVector::from_vec(th), &DVector::from_vec(w), &a, ws)?;
        if v.integer(self.scaling) == SCALING_PRINTED {
            let rho = arm.links[1].params.mass_per_length / arm.links[0].params.mass_per_length;
            u[0] *= rho;
        }
        for (r, x) in self.torque.iter().zip(u.iter()) {
            v.set_real(*r, *x);
        }
        Ok(())
    }

    fn restored(&mut self, _v: &Values, _internal: &[f64]) -> Result<(), String> {
        self.nominal.invalidate();
        Ok(())
    }
}
