//! The plant FMU: the variable table of an arm configuration and the [`FmuModel`] that serves
//! it. The same table function generates `modelDescription.xml` (via `flexarm package`) and
//! drives the binary's get/set, so the two cannot drift apart.

use crate::arm::{Arm, ArmRhs, JointFriction, Workspace};
use crate::config::{ArmConfig, RESOURCE_FILE};
use crate::parameters::ArmParameters;
use fmu_export::{FmuModel, InstantiateContext, Values};
use model_description::{DefaultExperiment, ModelDescription, ScalarVariable as Var, Value};
use nalgebra::DVector;
use ode::{integrate_with, Method, Rhs, Scratch, Solver};

/// Value references of one link's variables.
#[derive(Clone, Debug)]
struct LinkVrs {
    mode_q: Vec<u32>,
    mode_rate: Vec<u32>,
    frequency: Vec<u32>,
    tip_x: u32,
    tip_y: u32,
    deflection: Option<(u32, u32)>,
    root_moment: Option<u32>,
}

/// Value references of one joint's friction parameters.
#[derive(Clone, Copy, Debug)]
struct FrictionVrs {
    viscous: u32,
    coulomb: u32,
    velocity: u32,
}

/// Value references of every variable of an arm FMU.
#[derive(Clone, Debug)]
struct Vrs {
    friction: Vec<FrictionVrs>,
    /// `der(x)` of the state vector `[q; q']`, in its order.
    der: Vec<u32>,
    torque: Vec<u32>,
    angle: Vec<u32>,
    rate: Vec<u32>,
    links: Vec<LinkVrs>,
    arm: ArmParameters,
    acc_tangential: u32,
    acc_normal: u32,
    kinetic: u32,
    potential: u32,
    max_step: u32,
    tolerance: u32,
    method: u32,
}

/// `solver.method` values.
const METHOD_RK4: i32 = 1;
const METHOD_DOPRI5: i32 = 2;
const METHOD_ROSENBROCK: i32 = 3;

fn real(v: f64) -> Value {
    Value::Real(v)
}

/// The variable table of the arm `c` (names as the issue fixes them; see README).
fn table(c: &ArmConfig) -> (ModelDescription, Vrs) {
    let mut md = ModelDescription::new(&c.model_identifier, &c.model_identifier, &c.description);
    md.default_experiment = c.default_experiment.map(|e| DefaultExperiment {
        start_time: 0.0,
        stop_time: e.stop_time,
        step_size: e.step_size,
        tolerance: None,
    });
    let n = c.links.len();
    let torque: Vec<u32> = (1..=n)
        .map(|i| {
            md.add(
                Var::real(
                    &format!("joint[{i}].torque"),
                    &format!("Torque of the motor at joint {i}, held over each step"),
                )
                .input(real(0.0))
                .unit("N.m"),
            )
        })
        .collect();
    let angle: Vec<u32> = (1..=n)
        .map(|i| {
            md.add(
                Var::real(
                    &format!("joint[{i}].angle"),
                    &format!("Angle of joint {i}; its start value is the initial state"),
                )
                .state_output(0.0)
                .unit("rad"),
            )
        })
        .collect();
    let rate: Vec<u32> = (1..=n)
        .map(|i| {
            md.add(
                Var::real(
                    &format!("joint[{i}].rate"),
                    &format!("Angular rate of joint {i}; its start value is the initial state"),
                )
                .state_output(0.0)
                .unit("rad/s"),
            )
        })
        .collect();
    let mut mode_q = Vec::new();
    let mut mode_rate = Vec::new();
    for (i, l) in c.links.iter().enumerate() {
        let i = i + 1;
        mode_q.push(
            (1..=l.modes)
                .map(|j| md.add(Var::real(&format!("link[{i}].mode[{j}].q"), &format!("Modal coordinate {j} of link {i} (shape normalised to the link mass)")).state_output(0.0).unit("m")))
                .collect::<Vec<_>>(),
        );
        mode_rate.push(
            (1..=l.modes)
                .map(|j| {
                    md.add(
                        Var::real(
                            &format!("link[{i}].mode[{j}].rate"),
                            &format!("Rate of modal coordinate {j} of link {i}"),
                        )
                        .state_output(0.0)
                        .unit("m/s"),
                    )
                })
                .collect::<Vec<_>>(),
        );
    }
    let mut tips = Vec::new();
    for (i, l) in c.links.iter().enumerate() {
        let i = i + 1;
        let x = md.add(
            Var::real(
                &format!("link[{i}].tip.x"),
                &format!("x of the tip of link {i} in the base frame"),
            )
            .output(vec![])
            .unit("m"),
        );
        let y = md.add(
            Var::real(
                &format!("link[{i}].tip.y"),
                &format!("y of the tip of link {i} in the base frame"),
            )
            .output(vec![])
            .unit("m"),
        );
        let defl = (l.modes > 0).then(|| {
            (
                md.add(Var::real(&format!("link[{i}].tip.deflection"), &format!("Tip deflection w(L) of link {i} in its own frame")).output(vec![]).unit("m")),
                md.add(Var::real(&format!("link[{i}].tip.deflectionRate"), &format!("Rate of the tip deflection of link {i}: the tip velocity relative to the link's base frame")).output(vec![]).unit("m/s")),
            )
        });
        tips.push((x, y, defl));
    }
    // The accelerometer reads the acceleration at the current state with the current torque:
    // it depends directly on the torque inputs (in both interfaces).
    let acc_tangential = md.add(
        Var::real(
            "tip.acceleration.tangential",
            "Acceleration of the last tip along the tip tangent, less gravity's component: what an accelerometer there reads",
        )
        .output(torque.clone())
        .unit("m/s2"),
    );
    let acc_normal = md.add(
        Var::real(
            "tip.acceleration.normal",
            "Acceleration of the last tip normal to the tip tangent, less gravity's component",
        )
        .output(torque.clone())
        .unit("m/s2"),
    );
    let kinetic = md.add(
        Var::real("energy.kinetic", "Kinetic energy of the arm")
            .output(vec![])
            .unit("J"),
    );
    let potential = md.add(
        Var::real("energy.potential", "Potential energy: elastic energy of the links plus, with gravity, the gravitational energy (zero with every mass at the base)")
            .output(vec![])
            .unit("J"),
    );

    let mut arm = ArmParameters::declare(&mut md, c, true, "");
    let mut links: Vec<LinkVrs> = tips
        .iter()
        .enumerate()
        .map(|(k, (tip_x, tip_y, deflection))| LinkVrs {
            mode_q: mode_q[k].clone(),
            mode_rate: mode_rate[k].clone(),
            frequency: Vec::new(),
            tip_x: *tip_x,
            tip_y: *tip_y,
            deflection: *deflection,
            root_moment: None,
        })
        .collect();
    let max_step = md.add(
        Var::real(
            "solver.maxStep",
            "Largest integrator step inside fmi2DoStep",
        )
        .tunable(real(1e-3))
        .unit("s")
        .positive(),
    );
    let tolerance = md.add(
        Var::real(
            "solver.tolerance",
            "Relative and absolute error tolerance of the adaptive integrator",
        )
        .tunable(real(1e-6))
        .positive(),
    );
    let method = md.add(Var::integer("solver.method", "Integrator: 1 = RK4 with fixed sub-steps of solver.maxStep, 2 = adaptive Dormand-Prince 5(4), 3 = adaptive L-stable Rosenbrock (ROS2, finite-difference Jacobian) for stiff arms").tunable(Value::Integer(METHOD_RK4)).min(1.0).max(3.0));
    for (k, l) in c.links.iter().enumerate() {
        let i = k + 1;
        links[k].frequency = (1..=l.modes)
            .map(|j| {
                md.add(
                    Var::real(
                        &format!("link[{i}].mode[{j}].frequency"),
                        &format!("Natural frequency of mode {j} of link {i} (clamped at its base)"),
                    )
                    .calculated_parameter()
                    .unit("Hz"),
                )
            })
            .collect();
    }
    // Model Exchange: the derivative of every state, in the order of the arm's state vector
    // [q; q'] (joint angles, modal coordinates, then their rates). Declared last, so that
    // the references of the variables above stay as they were.
    let q: Vec<u32> = angle
        .iter()
        .chain(mode_q.iter().flatten())
        .copied()
        .collect();
    let qd: Vec<u32> = rate
        .iter()
        .chain(mode_rate.iter().flatten())
        .copied()
        .collect();
    let all_states: Vec<u32> = q.iter().chain(&qd).copied().collect();
    let mut der = Vec::with_capacity(all_states.len());
    for (k, &state) in q.iter().enumerate() {
        let name = md.variable(state).expect("declared").name.clone();
        let unit = if k < n { "rad/s" } else { "m/s" };
        der.push(
            md.add(
                Var::real(
                    &format!("der({name})"),
                    &format!("Time derivative of {name}"),
                )
                .derivative_of(state, vec![qd[k]])
                .unit(unit),
            ),
        );
    }
    let mut deps = all_states.clone();
    deps.extend(&torque);
    for (k, &state) in qd.iter().enumerate() {
        let name = md.variable(state).expect("declared").name.clone();
        let unit = if k < n { "rad/s2" } else { "m/s2" };
        der.push(
            md.add(
                Var::real(
                    &format!("der({name})"),
                    &format!("Time derivative of {name}"),
                )
                .derivative_of(state, deps.clone())
                .unit(unit),
            ),
        );
    }
    // Joint friction (off by default: the papers' arms have none). Declared last, so that
    // the references above stay as they were.
    let friction = (1..=n)
        .map(|i| FrictionVrs {
            viscous: md.add(
                Var::real(
                    &format!("joint[{i}].viscousFriction"),
                    &format!("Viscous friction b of joint {i}: torque -b theta'"),
                )
                .fixed(real(0.0))
                .unit("N.m.s/rad")
                .min(0.0),
            ),
            coulomb: md.add(
                Var::real(
                    &format!("joint[{i}].coulombFriction"),
                    &format!("Coulomb friction F_c of joint {i}: torque -F_c tanh(theta' / frictionVelocity)"),
                )
                .fixed(real(0.0))
                .unit("N.m")
                .min(0.0),
            ),
            velocity: md.add(
                Var::real(
                    &format!("joint[{i}].frictionVelocity"),
                    &format!("Rate scale v_s of joint {i}'s smoothed Coulomb friction (tanh)"),
                )
                .fixed(real(1e-3))
                .unit("rad/s")
                .positive(),
            ),
        })
        .collect();
    // Gravity and the root strain gauges (issue 17), appended for the same reason.
    arm.declare_gravity(&mut md, "");
    for (k, link) in links.iter_mut().enumerate() {
        let i = k + 1;
        link.root_moment = (c.links[k].modes > 0).then(|| {
            md.add(
                Var::real(
                    &format!("link[{i}].root.bendingMoment"),
                    &format!("Bending moment EI w''(0) at the clamp of link {i}, as a strain gauge there measures (positive when the link bends towards its frame's +y)"),
                )
                .output(vec![])
                .unit("N.m"),
            )
        });
    }
    let vrs = Vrs {
        friction,
        der,
        torque,
        angle,
        rate,
        links,
        arm,
        acc_tangential,
        acc_normal,
        kinetic,
        potential,
        max_step,
        tolerance,
        method,
    };
    (md, vrs)
}

/// The variable table of an arm configuration (for `flexarm package` and the tests).
pub fn model_description(c: &ArmConfig) -> ModelDescription {
    table(c).0
}

/// An integration failure in the FMU's own terms: the settings by their variable names.
fn solver_error(e: ode::Error<String>) -> String {
    match e {
        ode::Error::MaxStep(v) => format!("solver.maxStep must be > 0, got {v}"),
        ode::Error::Tolerance(v) => format!("solver.tolerance must be > 0, got {v}"),
        ode::Error::TooManySubsteps { .. } => format!("{e} (solver.maxStep, per fmi2DoStep)"),
        e => e.to_string(),
    }
}

/// One instance of an arm FMU.
pub struct PlantFmu {
    md: ModelDescription,
    vrs: Vrs,
    /// Built from the parameter values at initialisation (and after a state restore).
    arm: Option<(Arm, Workspace)>,
    /// The derived outputs are computed lazily, when one of them is read, from the current
    /// state and torque.
    derived_stale: bool,
    /// Joint friction from the parameters (empty when there is none: the papers' arms).
    friction: Vec<JointFriction>,
    /// `derived[vr]`: whether `vr` is a derived output.
    derived: Vec<bool>,
    /// The value references of the state `[q; q']`, in order (joint angles, modal
    /// coordinates link by link, then their rates).
    state_vrs: Vec<u32>,
    /// The state and torques of the current step, and the integrator's stages: kept so that
    /// a step allocates nothing.
    y: DVector<f64>,
    u: Vec<f64>,
    scratch: Scratch,
}

impl PlantFmu {
    /// An instance for a configuration, without the FMI machinery (tests, tools).
    pub fn from_config(config: ArmConfig) -> Self {
        let (md, vrs) = table(&config);
        let state_vrs = vrs
            .angle
            .iter()
            .chain(vrs.links.iter().flat_map(|l| &l.mode_q))
            .chain(&vrs.rate)
            .chain(vrs.links.iter().flat_map(|l| &l.mode_rate))
            .copied()
            .collect();
        let mut derived = vec![false; md.variables().len()];
        for l in &vrs.links {
            derived[l.tip_x as usize] = true;
            derived[l.tip_y as usize] = true;
            if let Some((d, dr)) = l.deflection {
                derived[d as usize] = true;
                derived[dr as usize] = true;
            }
            if let Some(m) = l.root_moment {
                derived[m as usize] = true;
            }
        }
        for r in [
            vrs.acc_tangential,
            vrs.acc_normal,
            vrs.kinetic,
            vrs.potential,
        ] {
            derived[r as usize] = true;
        }
        PlantFmu {
            md,
            vrs,
            arm: None,
            derived_stale: false,
            derived,
            friction: Vec::new(),
            state_vrs,
            y: DVector::zeros(0),
            u: Vec::new(),
            scratch: Scratch::default(),
        }
    }

    fn solver(&self, v: &Values) -> Result<Solver, String> {
        let method = match v.integer(self.vrs.method) {
            METHOD_RK4 => Method::Rk4,
            METHOD_DOPRI5 => Method::Dopri5,
            METHOD_ROSENBROCK => Method::Rosenbrock,
            other => {
                return Err(format!(
                "solver.method must be 1 (RK4), 2 (Dormand-Prince) or 3 (Rosenbrock), got {other}"
            ))
            }
        };
        Ok(Solver {
            method,
            max_step: v.real(self.vrs.max_step),
            tolerance: v.real(self.vrs.tolerance),
        })
    }

    fn build_arm(&mut self, v: &Values) -> Result<(), String> {
        self.arm = Some(self.vrs.arm.build(v)?);
        let friction: Vec<JointFriction> = self
            .vrs
            .friction
            .iter()
            .map(|f| JointFriction {
                viscous: v.real(f.viscous),
                coulomb: v.real(f.coulomb),
                velocity_scale: v.real(f.velocity),
            })
            .collect();
        // None at all keeps the frictionless arm's arithmetic exactly as it was.
        let any = friction
            .iter()
            .any(|f| f.viscous != 0.0 || f.coulomb != 0.0);
        self.friction = if any { friction } else { Vec::new() };
        Ok(())
    }

    /// The state `[q; q']` from the state outputs.
    fn state(&self, v: &Values) -> DVector<f64> {
        let mut y = DVector::zeros(self.md_state_len());
        self.read_state(v, &mut y);
        y
    }

    /// The state `[q; q']` from the state outputs into `y` (of the state's length).
    fn read_state(&self, v: &Values, y: &mut DVector<f64>) {
        for (x, r) in y.iter_mut().zip(&self.state_vrs) {
            *x = v.real(*r);
        }
    }

    fn md_state_len(&self) -> usize {
        self.state_vrs.len()
    }

    fn torques(&self, v: &Values) -> Vec<f64> {
        let mut u = Vec::new();
        self.read_torques(v, &mut u);
        u
    }

    /// The joint torque inputs into `u` (replacing its contents).
    fn read_torques(&self, v: &Values, u: &mut Vec<f64>) {
        u.clear();
        u.extend(self.vrs.torque.iter().map(|r| v.real(*r)));
    }

    /// Writes the state `[q; q']` into the state outputs.
    fn write_state(&self, v: &mut Values, y: &DVector<f64>) {
        for (r, x) in self.state_vrs.iter().zip(y.iter()) {
            v.set_real(*r, *x);
        }
    }

    /// Writes the outputs derived from the state and the torque (tips, deflections,
    /// accelerometer, energies).
    fn write_derived(&mut self, v: &mut Values) -> Result<(), String> {
        let y = self.state(v);
        let u = self.torques(v);
        let u = u.as_slice();
        let (arm, ws) = self.arm.as_mut().expect("arm built before outputs");
        let n = arm.ndof();
        let q = y.rows(0, n).into_owned();
        let qd = y.rows(n, n).into_owned();
        let qdd = arm.accelerations(&q, &qd, u, ws)?;
        let (at, an) = arm.tip_acceleration(&qdd, ws);
        let (ek, ep) = arm.energies(&q, &qd, ws);
        let kin = arm.kinematics(&q, &qd);
        let moments = arm.root_moments(&q);
        let vr = &self.vrs;
        for (k, l) in vr.links.iter().enumerate() {
            v.set_real(l.tip_x, kin.tips[k].0);
            v.set_real(l.tip_y, kin.tips[k].1);
            if let Some((d, dr)) = l.deflection {
                v.set_real(d, kin.deflection[k].0);
                v.set_real(dr, kin.deflection[k].1);
            }
            if let Some(m) = l.root_moment {
                v.set_real(m, moments[k]);
            }
        }
        v.set_real(vr.acc_tangential, at);
        v.set_real(vr.acc_normal, an);
        v.set_real(vr.kinetic, ek);
        v.set_real(vr.potential, ep);
        self.derived_stale = false;
        Ok(())
    }
}

impl FmuModel for PlantFmu {
    fn instantiate(ctx: &InstantiateContext) -> fmu_export::Result<Self> {
        let config = match &ctx.resource_dir {
            Some(dir) => {
                let path = dir.join(RESOURCE_FILE);
                let text = std::fs::read_to_string(&path).map_err(|e| {
                    format!("cannot read the arm configuration {}: {e}", path.display())
                })?;
                ArmConfig::from_json(&text).map_err(|e| format!("{}: {e}", path.display()))?
            }
            // No resources: a built-in arm whose description has the importer's GUID.
            None => ArmConfig::presets()
                .into_iter()
                .find(|c| model_description(c).guid() == ctx.guid)
                .ok_or_else(|| {
                    format!(
                        "no fmuResourceLocation given and no built-in arm has GUID {}",
                        ctx.guid
                    )
                })?,
        };
        Ok(PlantFmu::from_config(config))
    }

    fn description(&self) -> &ModelDescription {
        &self.md
    }

    fn initialize(&mut self, v: &mut Values, _time: f64) -> fmu_export::Result {
        self.build_arm(v)?;
        let (arm, _) = self.arm.as_ref().expect("just built");
        for (lv, freqs) in self.vrs.links.iter().zip(arm.frequencies()) {
            for (r, f) in lv.frequency.iter().zip(freqs) {
                v.set_real(*r, f);
            }
        }
        self.solver(v)?;
        let y = self.state(v);
        self.write_state(v, &y);
        Ok(self.write_derived(v)?)
    }

    fn update_outputs(
        &mut self,
        v: &mut Values,
        _time: f64,
        requested: &[u32],
    ) -> fmu_export::Result<bool> {
        if self.derived_stale
            && requested
                .iter()
                .any(|r| self.derived.get(*r as usize) == Some(&true))
        {
            if self.arm.is_none() {
                self.build_arm(v)?;
            }
            self.write_derived(v)?;
        }
        Ok(!self.derived_stale)
    }

    fn invalidate(&mut self) {
        self.derived_stale = true;
    }

    /// `[q'; q'']` from the state outputs and the torque: the right-hand side `do_step`
    /// integrates, evaluated once.
    fn derivatives(&mut self, v: &mut Values, time: f64) -> fmu_export::Result {
        if self.arm.is_none() {
            self.build_arm(v)?;
        }
        let u = self.torques(v);
        let y = self.state(v);
        let mut dy = DVector::zeros(y.len());
        let (arm, ws) = self.arm.as_mut().expect("arm built");
        ArmRhs {
            arm,
            ws,
            u: &u,
            friction: &self.friction,
        }
        .eval(time, &y, &mut dy)?;
        for (r, x) in self.vrs.der.iter().zip(dy.iter()) {
            v.set_real(*r, *x);
        }
        Ok(())
    }

    fn do_step(&mut self, v: &mut Values, time: f64, h: f64) -> fmu_export::Result {
        if self.arm.is_none() {
            self.build_arm(v)?;
        }
        let solver = self.solver(v)?;
        let len = self.md_state_len();
        if self.y.len() != len {
            self.y = DVector::zeros(len);
        }
        let mut y = std::mem::replace(&mut self.y, DVector::zeros(0));
        self.read_state(v, &mut y);
        let mut u = std::mem::take(&mut self.u);
        self.read_torques(v, &mut u);
        self.u = u;
        let (arm, ws) = self.arm.as_mut().expect("arm built");
        let mut rhs = ArmRhs {
            arm,
            ws,
            u: &self.u,
            friction: &self.friction,
        };
        let result = integrate_with(&mut rhs, &mut y, time, h, &solver, &mut self.scratch);
        if result.is_ok() {
            self.write_state(v, &y);
        }
        self.y = y;
        result.map_err(solver_error)?;
        self.derived_stale = true;
        Ok(())
    }

    fn restore(&mut self, _values: &Values, _internal: &[f64]) -> fmu_export::Result {
        // The whole state lives in the variables; the arm is rebuilt from the restored
        // parameters when next needed.
        self.arm = None;
        self.derived_stale = true;
        Ok(())
    }
}
