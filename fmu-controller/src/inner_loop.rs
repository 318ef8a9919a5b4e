//! `InnerLoop` (Khorrami & Zheng Eqs. 34-37): feedback linearisation of the O(1) rigid-body
//! dynamics, `v_i = theta_ref,i'' - K_i1 (theta_i - theta_ref,i) - K_i2 (theta_i' -
//! theta_ref,i') + w_i` and, with the nondimensional scaling of Eqs. 21-25 undone,
//! `u = D(theta) v + h(theta, theta')`: the computed torque of the nominal arm taken rigid
//! (`fmu_plant::arm::Arm::inversion` with no modes). The `scaling` parameter offers the
//! printed Eq. 22 as a named variant (docs/controllers.md).

use crate::config::{per_joint, InnerLoopConfig, Scaling};
use crate::generic_law;
use crate::signals::{Measured, Reference};
use fmu_export::derivatives::{Real, Variables as Vars};
use fmu_export::Values;
use fmu_plant::config::ArmConfig;
use fmu_plant::parameters::{ArmParameters, LazyArm, NominalArm};
use model_description::ModelDescription;

const SCALING_CONSISTENT: i32 = 1;
const SCALING_PRINTED: i32 = 2;

fmu_export::variables! {
    /// InnerLoop's own variables (after the measured and reference inputs).
    struct Variables(n: usize, c: &InnerLoopConfig, inputs: &[u32], scaling: i32) {
        w[n] = |i| real(&format!("joint[{i}].w"), &format!("Outer-loop correction added to v_{i}"))
            .input(0.0).unit("rad/s2"),
        torque[n] = |i| real(&format!("joint[{i}].torque"), &format!("Inner-loop torque for joint {i}"))
            .output([inputs, &w].concat()).unit("N.m"),
        k1[n] = |i| real(&format!("joint[{i}].k1"), &format!("Position gain K_i1 of joint {i}"))
            .tunable(c.k1[i - 1]).unit("1/s2"),
        k2[n] = |i| real(&format!("joint[{i}].k2"), &format!("Rate gain K_i2 of joint {i}"))
            .tunable(c.k2[i - 1]).unit("1/s"),
        scaling = integer(
            "scaling",
            "1 = torques in SI as Eqs. 24/26 require (u = D v + h); 2 = Eq. 22 as printed (u_1 scaled by rho_2/rho_1)",
        )
        .fixed(scaling).min(1.0).max(2.0),
    }
}

pub struct InnerLoop {
    md: ModelDescription,
    measured: Measured,
    reference: Reference,
    v: Variables,
    nominal: LazyArm,
    /// theta, theta', v and u of the last evaluation: kept so that an evaluation allocates
    /// nothing.
    buffers: crate::Buffers<4>,
}

impl InnerLoop {
    pub fn new(
        mut md: ModelDescription,
        c: &InnerLoopConfig,
        arm: &ArmConfig,
    ) -> Result<Self, String> {
        let n = arm.links.len();
        per_joint(n, &[("k1", &c.k1), ("k2", &c.k2)])?;
        let measured = Measured::declare(&mut md, n);
        let reference = Reference::declare(&mut md, n, true);
        let inputs = [measured.all(), reference.all()].concat();
        let scaling = match c.scaling {
            Scaling::Consistent => SCALING_CONSISTENT,
            Scaling::Printed => SCALING_PRINTED,
        };
        let v = Variables::declare(&mut md, n, c, &inputs, scaling);
        let what = " (the controller's nominal model)";
        let mut params = ArmParameters::declare(&mut md, arm, false, what);
        params.declare_gravity(&mut md, what);
        let nominal = LazyArm::new(params);
        Ok(InnerLoop {
            md,
            measured,
            reference,
            v,
            nominal,
            buffers: Default::default(),
        })
    }
}

generic_law!(InnerLoop, nominal);

impl InnerLoop {
    /// At initialisation: the nominal arm from the parameters, and the scaling it allows.
    fn prepare(&mut self, v: &mut Values) -> Result<(), String> {
        let (arm, _) = self.nominal.rebuild(v)?;
        if v.integer(self.v.scaling) == SCALING_PRINTED && arm.joints() != 2 {
            return Err("the printed scaling of Eq. 22 is defined for two links only".into());
        }
        Ok(())
    }

    /// Eqs. 34-37, once, in the scalar of the evaluation.
    fn law<T: Real>(
        &mut self,
        v: &mut impl Vars<T>,
        [th, w, a, u]: &mut [Vec<T>; 4],
    ) -> Result<(), String>
    where
        LazyArm: NominalArm<T>,
    {
        let printed = v.values().integer(self.v.scaling) == SCALING_PRINTED;
        let (m, r) = (&self.measured, &self.reference);
        th.clear();
        th.extend(m.angle.iter().map(|k| v.real(*k)));
        w.clear();
        w.extend(m.rate.iter().map(|k| v.real(*k)));
        a.clear();
        a.extend((0..th.len()).map(|k| {
            let (k1, k2) = (v.values().real(self.v.k1[k]), v.values().real(self.v.k2[k]));
            let (th_r, w_r) = (v.real(r.angle[k]), v.real(r.rate[k]));
            v.real(r.acceleration[k]) - (th[k] - th_r) * k1 - (w[k] - w_r) * k2
                + v.real(self.v.w[k])
        }));
        let (arm, ws) = self.nominal.arm_in(v.values())?;
        u.clear();
        u.resize(a.len(), T::from_f64(0.0));
        arm.inversion_torque(th, w, a, ws, u)?;
        if printed {
            let rho = arm.links[1].params.mass_per_length / arm.links[0].params.mass_per_length;
            u[0] *= T::from_f64(rho);
        }
        for (r, x) in self.v.torque.iter().zip(u.iter()) {
            v.set_real(*r, *x);
        }
        Ok(())
    }
}
