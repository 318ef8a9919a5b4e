//! De Luca & Siciliano's joint-based inversion laws, on the nominal flexible arm evaluated
//! through `fmu_plant::arm::Arm::inversion` (Eq. 19, clamped case).
//!
//! - `InversionFeedback`: Eq. 19 at the measured state with `a` from Eq. 22.
//! - `InversionFeedforward`: Eq. 19 along the reference and the nominal deflections
//!   (Eq. 34), plus joint feedback with constant gains (Eq. 37) or gains scaled by the nominal
//!   Schur complement (Eqs. 35-36). The nominal deflections follow Eq. 43,
//!   `delta'' = -B_dd^-1 (K delta + D delta' + B_td' theta_ref'')`, with `B_dd` (its diagonal)
//!   and `B_td` constant: evaluated once, at initialisation, at the reference configuration
//!   of that instant with no deflection (docs/controllers.md).

use crate::config::{per_joint, FeedforwardConfig, FeedforwardGains, InversionConfig};
use crate::signals::{read, Measured, Reference};
use crate::{generic_law, Law};
use fmu_export::derivatives::{Dual64, DualValues, Real, Variables};
use fmu_export::Values;
use fmu_plant::arm::{Arm, Workspace};
use fmu_plant::config::ArmConfig;
use fmu_plant::parameters::{ArmParameters, LazyArm, NominalArm};
use model_description::{ModelDescription, ScalarVariable as Var};
use nalgebra::{DMatrix, DVector};
use ode::{integrate_with, Method, Rhs, Solver};

const NOMINAL: &str = " (the controller's nominal model)";

/// Per-link modal variables `link[i].mode[j].<suffix>`, link by link.
fn modal(
    arm: &ArmConfig,
    suffix: &str,
    unit: &'static str,
    make: impl Fn(Var) -> Var,
    desc: &str,
) -> Vec<Var> {
    let mut out = Vec::new();
    for (k, l) in arm.links.iter().enumerate() {
        for j in 1..=l.modes {
            let i = k + 1;
            let v = Var::real(
                &format!("link[{i}].mode[{j}].{suffix}"),
                &format!("{desc} {j} of link {i}"),
            );
            out.push(make(v).unit(unit));
        }
    }
    out
}

fmu_export::variables! {
    /// InversionFeedback's variables: the measured full state and the reference in, the
    /// torque out, the gains of Eq. 22 and the nominal arm.
    struct FeedbackVars(c: &InversionConfig, arm: &ArmConfig) {
        measured: Measured = |md| Measured::declare(md, arm.links.len()),
        mode_q: Vec<u32> = modal(arm, "q", "m", |v| v.input(0.0), "Measured modal coordinate"),
        mode_rate: Vec<u32> = modal(
            arm, "rate", "m/s", |v| v.input(0.0), "Measured rate of modal coordinate",
        ),
        reference: Reference = |md| Reference::declare(md, arm.links.len(), true),
        torque[arm.links.len()] = |i| real(
            &format!("joint[{i}].torque"),
            &format!("Inversion-feedback torque for joint {i}"),
        )
        .output([measured.all(), mode_q.clone(), mode_rate.clone(), reference.all()].concat())
        .unit("N.m"),
        kp[arm.links.len()] = |i| real(&format!("joint[{i}].kp"), &format!("Proportional gain K_P (Eq. 22) of joint {i}"))
            .tunable(c.kp[i - 1]).unit("1/s2"),
        kd[arm.links.len()] = |i| real(&format!("joint[{i}].kd"), &format!("Derivative gain K_D (Eq. 22) of joint {i}"))
            .tunable(c.kd[i - 1]).unit("1/s"),
        params: ArmParameters = |md| ArmParameters::declare(md, arm, true, NOMINAL),
        gravity: (u32, u32) = |md| params.declare_gravity(md, NOMINAL),
        stiffening: Vec<Option<u32>> = |md| params.declare_stiffening(md, NOMINAL),
    }
}

pub struct InversionFeedback {
    md: ModelDescription,
    measured: Measured,
    mode_q: Vec<u32>,
    mode_rate: Vec<u32>,
    reference: Reference,
    kp: Vec<u32>,
    kd: Vec<u32>,
    torque: Vec<u32>,
    nominal: LazyArm,
    /// q, q', a and u of the last evaluation: kept so that an evaluation allocates nothing.
    buffers: crate::Buffers<4>,
}

impl InversionFeedback {
    pub fn new(
        mut md: ModelDescription,
        c: &InversionConfig,
        arm: &ArmConfig,
    ) -> Result<Self, String> {
        let n = arm.links.len();
        per_joint(n, &[("kp", &c.kp), ("kd", &c.kd)])?;
        let FeedbackVars {
            measured,
            mode_q,
            mode_rate,
            reference,
            torque,
            kp,
            kd,
            params,
            ..
        } = FeedbackVars::declare(&mut md, c, arm);
        let nominal = LazyArm::new(params);
        Ok(InversionFeedback {
            md,
            measured,
            mode_q,
            mode_rate,
            reference,
            kp,
            kd,
            torque,
            nominal,
            buffers: Default::default(),
        })
    }
}

generic_law!(InversionFeedback, nominal);

impl InversionFeedback {
    /// At initialisation: the nominal arm from the parameters.
    fn prepare(&mut self, v: &mut Values) -> Result<(), String> {
        self.nominal.rebuild(v).map(|_| ())
    }

    /// Eqs. 19 and 22, once, in the scalar of the evaluation (`buffers`: q, q', a, u, kept
    /// between steps so that a step allocates nothing).
    fn law<T: Real>(
        &mut self,
        v: &mut impl Variables<T>,
        [q, qd, a, u]: &mut [Vec<T>; 4],
    ) -> Result<(), String>
    where
        LazyArm: NominalArm<T>,
    {
        let (m, r) = (&self.measured, &self.reference);
        q.clear();
        q.extend(m.angle.iter().chain(&self.mode_q).map(|k| v.real(*k)));
        qd.clear();
        qd.extend(m.rate.iter().chain(&self.mode_rate).map(|k| v.real(*k)));
        // Eq. 22
        a.clear();
        a.extend((0..m.angle.len()).map(|k| {
            let (kp, kd) = (v.values().real(self.kp[k]), v.values().real(self.kd[k]));
            v.real(r.acceleration[k])
                + (v.real(r.rate[k]) - qd[k]) * kd
                + (v.real(r.angle[k]) - q[k]) * kp
        }));
        u.resize(a.len(), T::from_f64(0.0));
        let (arm, ws) = self.nominal.arm_in(v.values())?;
        arm.inversion_torque(q, qd, a, ws, u)?;
        for (r, x) in self.torque.iter().zip(u.iter()) {
            v.set_real(*r, *x);
        }
        Ok(())
    }
}

const GAINS_CONSTANT: i32 = 1;
const GAINS_SCHEDULED: i32 = 2;

/// What the feedforward's equations compute into in the scalar `T`, kept from call to call
/// (an evaluation allocates nothing once these have their sizes).
struct Scratch<T> {
    th: Vec<T>,
    w: Vec<T>,
    th_r: Vec<T>,
    w_r: Vec<T>,
    a_r: Vec<T>,
    q: Vec<T>,
    qd: Vec<T>,
    e: Vec<T>,
    u: Vec<T>,
    y: Vec<T>,
    dy: Vec<T>,
    theta0: Vec<T>,
    /// The constant estimates in `T` (converted once per nominal arm).
    b_dd: Vec<T>,
    b_td: Vec<T>,
}

// By hand: the derive would ask `T: Default` of the scalar, which dual numbers are not.
impl<T> Default for Scratch<T> {
    fn default() -> Self {
        let v = Vec::new;
        Scratch {
            th: v(),
            w: v(),
            th_r: v(),
            w_r: v(),
            a_r: v(),
            q: v(),
            qd: v(),
            e: v(),
            u: v(),
            y: v(),
            dy: v(),
            theta0: v(),
            b_dd: v(),
            b_td: v(),
        }
    }
}

/// `out` = the variables `vrs` (replacing its contents).
fn fill<T: Real>(out: &mut Vec<T>, v: &impl Variables<T>, vrs: &[u32]) {
    out.clear();
    out.extend(vrs.iter().map(|r| v.real(*r)));
}

/// The scratch of the scalar `T`.
trait Scratched<T> {
    fn scratch(&mut self) -> &mut Scratch<T>;
}

impl Scratched<f64> for Nominal {
    fn scratch(&mut self) -> &mut Scratch<f64> {
        &mut self.scratch
    }
}

impl Scratched<Dual64> for Nominal {
    fn scratch(&mut self) -> &mut Scratch<Dual64> {
        &mut self.dual_scratch
    }
}

/// Constant estimates of Eq. 43 and the nominal model.
struct Nominal {
    arm: Arm,
    ws: Workspace,
    /// A workspace in dual numbers, for derivatives (made when first needed).
    dual: Option<Workspace<Dual64>>,
    scratch: Scratch<f64>,
    dual_scratch: Scratch<Dual64>,
    /// diag(B_dd) and B_td (column-major) at the initial reference configuration.
    estimates: (Vec<f64>, Vec<f64>),
    k: DMatrix<f64>,
    d: DMatrix<f64>,
}

impl NominalArm<f64> for Nominal {
    fn arm_in(&mut self, _v: &Values) -> Result<(&Arm, &mut Workspace), String> {
        Ok((&self.arm, &mut self.ws))
    }
}

impl NominalArm<Dual64> for Nominal {
    fn arm_in(&mut self, _v: &Values) -> Result<(&Arm, &mut Workspace<Dual64>), String> {
        let arm = &self.arm;
        Ok((arm, self.dual.get_or_insert_with(|| Workspace::of(arm))))
    }
}

/// Eq. 43's constant estimates, diag(B_dd) and B_td (joints x deflections, column-major), at
/// the joint configuration `theta0` with no deflection, in any scalar.
fn estimates<T: Real>(arm: &Arm, theta0: &[T], ws: &mut Workspace<T>) -> (Vec<T>, Vec<T>) {
    let (n, nj) = (arm.ndof(), arm.joints());
    let zero = T::from_f64(0.0);
    let mut q = vec![zero; n];
    q[..nj].copy_from_slice(theta0);
    arm.mass_and_bias(&q, &vec![zero; n], ws);
    let b = ws.mass_matrix().expect("just evaluated").as_slice(); // B[r, c] = b[c n + r]
    let b_dd = (nj..n).map(|r| b[r * n + r]).collect();
    let b_td = (nj..n)
        .flat_map(|c| (0..nj).map(move |r| b[c * n + r]))
        .collect();
    (b_dd, b_td)
}

impl Nominal {
    /// Eq. 43 as a first-order system in `y = (delta, delta')`, in any scalar:
    /// `delta'' = -B_dd^-1 (K delta + D delta' + B_td' theta_ref'')` with the estimates
    /// `(diag B_dd, B_td)`.
    fn deflection_rates<T: Real>(
        &self,
        (b_dd, b_td): (&[T], &[T]),
        y: &[T],
        accel_ref: &[T],
        dy: &mut [T],
    ) {
        let nj = self.arm.joints();
        let m = y.len() / 2;
        let (delta, rate) = y.split_at(m);
        let zero = T::from_f64(0.0);
        for r in 0..m {
            let kd = (0..m).fold(zero, |a, c| a + delta[c] * self.k[(nj + r, nj + c)]);
            let dd = (0..m).fold(zero, |a, c| a + rate[c] * self.d[(nj + r, nj + c)]);
            let ba = (0..nj).fold(zero, |a, k| a + accel_ref[k] * b_td[r * nj + k]);
            dy[r] = rate[r];
            dy[m + r] = -((kd + dd + ba) / b_dd[r]);
        }
    }
}

struct Deflections<'a> {
    nominal: &'a Nominal,
    accel_ref: &'a [f64],
}

impl Rhs for Deflections<'_> {
    type Error = String;
    fn eval(&mut self, _t: f64, y: &DVector<f64>, dy: &mut DVector<f64>) -> Result<(), String> {
        let (b_dd, b_td) = &self.nominal.estimates;
        self.nominal.deflection_rates(
            (b_dd, b_td),
            y.as_slice(),
            self.accel_ref,
            dy.as_mut_slice(),
        );
        Ok(())
    }
}

pub struct InversionFeedforward {
    md: ModelDescription,
    measured: Measured,
    reference: Reference,
    kp: Vec<u32>,
    kd: Vec<u32>,
    gains: u32,
    max_step: u32,
    arm_params: ArmParameters,
    torque: Vec<u32>,
    delta: Vec<u32>,
    delta_rate: Vec<u32>,
    /// `der(x)` of `[delta; delta']`.
    der: Vec<u32>,
    nominal: Option<Nominal>,
    /// The reference configuration at initialisation (where the estimates are taken).
    theta0: Vec<f64>,
    /// A step's state, reference acceleration and integrator stages, kept between steps.
    step: (DVector<f64>, Vec<f64>, ode::Scratch),
}

/// `der(x)` of Eq. 43's state `[delta; delta']`: the deflection rates, and the deflection
/// accelerations, which depend on the whole state and the reference acceleration.
fn deflection_derivatives(
    md: &mut ModelDescription,
    delta: &[u32],
    delta_rate: &[u32],
    acceleration_ref: &[u32],
) -> Vec<u32> {
    let states: Vec<u32> = delta.iter().chain(delta_rate).copied().collect();
    let deps: Vec<u32> = states.iter().chain(acceleration_ref).copied().collect();
    let mut der = Vec::with_capacity(states.len());
    for (k, &state) in states.iter().enumerate() {
        let name = md.variable(state).expect("declared").name.clone();
        let v = Var::real(
            &format!("der({name})"),
            &format!("Time derivative of {name}"),
        );
        let v = if k < delta.len() {
            v.derivative_of(state, vec![delta_rate[k]])
                .constant_in(vec![delta_rate[k]])
                .unit("m/s")
        } else {
            v.derivative_of(state, deps.clone()).unit("m/s2")
        };
        der.push(md.add(v));
    }
    der
}

fmu_export::variables! {
    /// InversionFeedforward's variables: joint measurements and the reference in, the torque
    /// out, the nominal deflections of Eq. 43 (its states), the gains and the nominal arm.
    struct FeedforwardVars(c: &FeedforwardConfig, arm: &ArmConfig, gains_start: i32) {
        measured: Measured = |md| Measured::declare(md, arm.links.len()),
        reference: Reference = |md| Reference::declare(md, arm.links.len(), true),
        torque[arm.links.len()] = |i| real(
            &format!("joint[{i}].torque"),
            &format!("Inversion-feedforward torque for joint {i}"),
        )
        .output([measured.all(), reference.all()].concat())
        .unit("N.m"),
        delta: Vec<u32> = modal(
            arm, "qDesired", "m", |v| v.state_output(0.0),
            "Nominal modal coordinate (Eq. 43); start value = initial deflection",
        ),
        delta_rate: Vec<u32> = modal(
            arm, "rateDesired", "m/s", |v| v.state_output(0.0),
            "Rate of the nominal modal coordinate",
        ),
        // Torque gains with gains = 1 (N.m/rad, N.m.s/rad), acceleration gains with gains = 2.
        kp[arm.links.len()] = |i| real(
            &format!("joint[{i}].kp"),
            &format!("Proportional gain K_P (N.m/rad with gains=1, 1/s2 with gains=2) of joint {i}"),
        ).tunable(c.kp[i - 1]),
        kd[arm.links.len()] = |i| real(
            &format!("joint[{i}].kd"),
            &format!("Derivative gain K_D (N.m.s/rad with gains=1, 1/s with gains=2) of joint {i}"),
        ).tunable(c.kd[i - 1]),
        gains = integer("gains", "1 = constant K_P, K_D (Eq. 37); 2 = K_P(t), K_D(t) of Eqs. 35-36")
            .fixed(gains_start).min(1.0).max(2.0),
        max_step = real("solver.maxStep", "Largest RK4 step integrating the nominal deflections (Eq. 43)")
            .tunable(1e-3).unit("s").positive(),
        arm_params: ArmParameters = |md| ArmParameters::declare(md, arm, true, NOMINAL),
        // Model Exchange: Eq. 43's deflections are the continuous states, declared last so
        // that the references above stay as they were.
        der: Vec<u32> = |md| deflection_derivatives(md, &delta, &delta_rate, &reference.acceleration),
        gravity: (u32, u32) = |md| arm_params.declare_gravity(md, NOMINAL),
        stiffening: Vec<Option<u32>> = |md| arm_params.declare_stiffening(md, NOMINAL),
    }
}

impl InversionFeedforward {
    pub fn new(
        mut md: ModelDescription,
        c: &FeedforwardConfig,
        arm: &ArmConfig,
    ) -> Result<Self, String> {
        let n = arm.links.len();
        per_joint(n, &[("kp", &c.kp), ("kd", &c.kd)])?;
        let start = match c.gains {
            FeedforwardGains::Constant => GAINS_CONSTANT,
            FeedforwardGains::Scheduled => GAINS_SCHEDULED,
        };
        let FeedforwardVars {
            measured,
            reference,
            torque,
            delta,
            delta_rate,
            kp,
            kd,
            gains: gains_vr,
            max_step,
            arm_params,
            der,
            ..
        } = FeedforwardVars::declare(&mut md, c, arm, start);
        // The torque is the inversion along the nominal deflections, declared after it.
        let states = [&delta[..], &delta_rate].concat();
        for t in &torque {
            md.depends_also(*t, &states);
        }
        Ok(InversionFeedforward {
            der,
            md,
            measured,
            reference,
            kp,
            kd,
            gains: gains_vr,
            max_step,
            arm_params,
            torque,
            delta,
            delta_rate,
            nominal: None,
            theta0: Vec::new(),
            step: (DVector::zeros(0), Vec::new(), ode::Scratch::default()),
        })
    }

    fn build(&mut self, v: &Values) -> Result<(), String> {
        let (arm, mut ws) = self.arm_params.build(v)?;
        let nj = arm.joints();
        if self.theta0.len() != nj {
            // A state taken before initialisation carries no estimate point.
            self.theta0 = read(v, &self.reference.angle);
        }
        let estimates = estimates(&arm, &self.theta0, &mut ws);
        let (k, d) = arm.stiffness_and_damping();
        self.nominal = Some(Nominal {
            arm,
            ws,
            dual: None,
            scratch: Scratch::default(),
            dual_scratch: Scratch::default(),
            estimates,
            k,
            d,
        });
        Ok(())
    }
}

impl InversionFeedforward {
    /// One Co-Simulation step of Eq. 43 with the current reference acceleration, its state
    /// `[delta; delta']` from the variables and back into them.
    fn step_deflections(&mut self, v: &mut Values, (t, h): (f64, f64)) -> Result<(), String> {
        if self.nominal.is_none() {
            self.build(v)?;
        }
        let solver = Solver::new(Method::Rk4, v.real(self.max_step), 1e-6);
        let (y, accel_ref, scratch) = &mut self.step;
        let n = self.delta.len() + self.delta_rate.len();
        if y.len() != n {
            *y = DVector::zeros(n);
        }
        for (x, r) in y.iter_mut().zip(self.delta.iter().chain(&self.delta_rate)) {
            *x = v.real(*r);
        }
        fill(accel_ref, v, &self.reference.acceleration);
        let mut rhs = Deflections {
            nominal: self.nominal.as_ref().expect("built"),
            accel_ref,
        };
        integrate_with(&mut rhs, y, t, h, &solver, scratch).map_err(|e| match e {
            ode::Error::MaxStep(v) => format!("solver.maxStep must be > 0, got {v}"),
            e => e.to_string(),
        })?;
        for (r, x) in self.delta.iter().chain(&self.delta_rate).zip(y.iter()) {
            v.set_real(*r, *x);
        }
        Ok(())
    }
}

impl Law for InversionFeedforward {
    fn description(&self) -> &ModelDescription {
        &self.md
    }

    fn initialize(&mut self, v: &mut Values, time: f64) -> Result<(), String> {
        if !matches!(v.integer(self.gains), GAINS_CONSTANT | GAINS_SCHEDULED) {
            return Err("gains must be 1 or 2".into());
        }
        self.theta0 = read(v, &self.reference.angle);
        self.build(v)?;
        self.outputs(v, time)
    }

    fn derivatives(&mut self, v: &mut Values, _t: f64) -> Result<(), String> {
        self.state_law(v, false)
    }

    fn dual_equations(&mut self, v: &mut DualValues, _t: f64) -> Result<bool, String> {
        self.output_law(v)?;
        let initialization = v.initialization();
        self.state_law(v, initialization)?;
        Ok(true)
    }

    fn advance(&mut self, v: &mut Values, t: f64, h: f64) -> Result<(), String> {
        self.step_deflections(v, (t, h))
    }

    fn outputs(&mut self, v: &mut Values, _time: f64) -> Result<(), String> {
        self.output_law(v)
    }

    /// The reference configuration the constant estimates were taken at.
    fn internal_state(&self) -> Vec<f64> {
        self.theta0.clone()
    }

    fn restored(&mut self, _v: &Values, internal: &[f64]) -> Result<(), String> {
        if !internal.is_empty() && internal.len() != self.reference.angle.len() {
            return Err(format!(
                "internal state has {} values, expected {}",
                internal.len(),
                self.reference.angle.len()
            ));
        }
        self.theta0 = internal.to_vec();
        self.nominal = None;
        Ok(())
    }
}

impl InversionFeedforward {
    /// The torque (Eqs. 34-37), once, in the scalar of the evaluation.
    fn output_law<T: Real>(&mut self, v: &mut impl Variables<T>) -> Result<(), String>
    where
        Nominal: NominalArm<T> + Scratched<T>,
    {
        if self.nominal.is_none() {
            self.build(v.values())?;
        }
        let nominal = self.nominal.as_mut().expect("built");
        let mut s = std::mem::take(nominal.scratch());
        fill(&mut s.th, v, &self.measured.angle);
        fill(&mut s.w, v, &self.measured.rate);
        fill(&mut s.th_r, v, &self.reference.angle);
        fill(&mut s.w_r, v, &self.reference.rate);
        fill(&mut s.a_r, v, &self.reference.acceleration);
        s.q.clear();
        s.q.extend(s.th_r.iter().copied());
        s.q.extend(self.delta.iter().map(|r| v.real(*r)));
        s.qd.clear();
        s.qd.extend(s.w_r.iter().copied());
        s.qd.extend(self.delta_rate.iter().map(|r| v.real(*r)));
        let nj = s.th.len();
        s.e.clear();
        for k in 0..nj {
            let ep = (s.th_r[k] - s.th[k]) * v.values().real(self.kp[k]);
            let ed = (s.w_r[k] - s.w[k]) * v.values().real(self.kd[k]);
            s.e.push(ep + ed);
        }
        let scheduled = v.values().integer(self.gains) == GAINS_SCHEDULED;
        let (arm, ws) = nominal.arm_in(v.values())?;
        // Eq. 34: the inversion along the reference and the nominal deflections.
        s.u.clear();
        s.u.resize(nj, T::from_f64(0.0));
        arm.inversion_torque(&s.q, &s.qd, &s.a_r, ws, &mut s.u)?;
        if scheduled {
            // Eqs. 35-36: the gains scaled by the Schur complement of the nominal inertia.
            let schur = arm.schur_factored(ws);
            for (i, ui) in s.u.iter_mut().enumerate() {
                *ui += (0..nj).map(|k| schur[k * nj + i] * s.e[k]).sum::<T>();
            }
        } else {
            for (ui, ei) in s.u.iter_mut().zip(&s.e) {
                *ui += *ei;
            }
        }
        for (r, x) in self.torque.iter().zip(s.u.iter()) {
            v.set_real(*r, *x);
        }
        *nominal.scratch() = s;
        Ok(())
    }

    /// `der` of the nominal deflections (Eq. 43), in the scalar of the evaluation. In
    /// initialization mode the estimates are taken at the reference angle being set (what
    /// `initialize` does), so they depend on it; afterwards they are constants.
    fn state_law<T: Real>(
        &mut self,
        v: &mut impl Variables<T>,
        initialization: bool,
    ) -> Result<(), String>
    where
        Nominal: NominalArm<T> + Scratched<T>,
    {
        if self.nominal.is_none() {
            self.build(v.values())?;
        }
        let nominal = self.nominal.as_mut().expect("built");
        let mut s = std::mem::take(nominal.scratch());
        s.y.clear();
        s.y.extend(
            self.delta
                .iter()
                .chain(&self.delta_rate)
                .map(|r| v.real(*r)),
        );
        fill(&mut s.a_r, v, &self.reference.acceleration);
        if initialization {
            fill(&mut s.theta0, v, &self.reference.angle);
            let (arm, ws) = nominal.arm_in(v.values())?;
            (s.b_dd, s.b_td) = estimates(arm, &s.theta0, ws);
        } else if s.b_dd.len() != nominal.estimates.0.len() {
            // After initialisation the estimates are the constants taken there: in T once.
            let (b_dd, b_td) = &nominal.estimates;
            s.b_dd = b_dd.iter().map(|x| T::from_f64(*x)).collect();
            s.b_td = b_td.iter().map(|x| T::from_f64(*x)).collect();
        }
        s.dy.clear();
        s.dy.resize(s.y.len(), T::from_f64(0.0));
        nominal.deflection_rates((&s.b_dd, &s.b_td), &s.y, &s.a_r, &mut s.dy);
        for (r, x) in self.der.iter().zip(&s.dy) {
            v.set_real(*r, *x);
        }
        if initialization {
            // Estimates of a point being set: not the constants of later calls.
            s.b_dd.clear();
            s.b_td.clear();
        }
        *nominal.scratch() = s;
        Ok(())
    }
}
