//! The plant FMU: the variable table of an arm configuration and the [`FmuModel`] that serves
//! it. The same table function generates `modelDescription.xml` (via `flexarm package`) and
//! drives the binary's get/set, so the two cannot drift apart.

use crate::arm::{Arm, ArmRhs, JointFriction, Workspace};
use crate::config::{ArmConfig, RESOURCE_FILE};
use crate::stops::{self, Contact, JointStop, StopRhs, Stops};
use fmu_export::derivatives::{Dual64, DualValues, Variables};
use fmu_export::{FmuModel, InstantiateContext, Values};
use model_description::ModelDescription;
use nalgebra::DVector;
use ode::{integrate_with, Method, Rhs, Scratch, Solver};

pub mod validity;
mod variables;

use variables::{table, Vrs, METHOD_DOPRI5, METHOD_RK4, METHOD_RODAS3, METHOD_ROSENBROCK};

/// Value references of one link's variables, gathered from the table's entries.
#[derive(Clone, Debug)]
struct LinkVrs {
    frequency: Vec<u32>,
    tip_x: u32,
    tip_y: u32,
    deflection: Option<(u32, u32)>,
    root_moment: Option<u32>,
}

impl LinkVrs {
    fn all(vrs: &Vrs) -> Vec<LinkVrs> {
        (0..vrs.tips.len())
            .map(|k| LinkVrs {
                frequency: vrs.frequency[k].clone(),
                tip_x: vrs.tips[k].0,
                tip_y: vrs.tips[k].1,
                deflection: vrs.tips[k].2,
                root_moment: vrs.root_moment[k],
            })
            .collect()
    }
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

/// The derived outputs in two groups, each computed when one of its outputs is read: a loop
/// that feeds back a tip's deflection rate (Khorrami's outer loop) pays for the kinematics
/// only, not for the right-hand side the accelerometer and the energies need.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Derived {
    /// Tips, deflections, root moments: from the state alone.
    Kinematics = 0,
    /// Accelerometer and energies: the accelerations, one right-hand side.
    Dynamics = 1,
}

const ALL_DERIVED: [bool; 2] = [true; 2];

/// The kinematics group of the derived outputs (tips, deflections, root moments) at `(q, q')`,
/// in the scalar of the evaluation.
fn write_kinematics<T: fmu_export::derivatives::Real>(
    arm: &Arm,
    links: &[LinkVrs],
    q: &[T],
    qd: &[T],
    x: &mut impl Variables<T>,
) {
    arm.each_tip(q, qd, |k, tip, deflection| {
        let l = &links[k];
        x.set_real(l.tip_x, tip.0);
        x.set_real(l.tip_y, tip.1);
        if let Some((d, dr)) = l.deflection {
            x.set_real(d, deflection.0);
            x.set_real(dr, deflection.1);
        }
        if let Some(m) = l.root_moment {
            x.set_real(m, arm.root_moment_of(q, k));
        }
    });
}

/// One instance of an arm FMU.
/// What the calls other than a step compute into, kept from call to call.
#[derive(Default)]
struct Buffers {
    y: DVector<f64>,
    dy_state: DVector<f64>,
    dy: Vec<f64>,
    u: Vec<f64>,
    z: Vec<f64>,
    dual: DualBuffers,
}

/// The directional derivatives' state, torques, derivative and workspace over dual numbers.
#[derive(Default)]
struct DualBuffers {
    y: Vec<Dual64>,
    u: Vec<Dual64>,
    dy: Vec<Dual64>,
    ws: Option<Workspace<Dual64>>,
}

pub struct PlantFmu {
    md: ModelDescription,
    vrs: Vrs,
    links: Vec<LinkVrs>,
    /// Built from the parameter values at initialisation (and after a state restore).
    arm: Option<(Arm, Workspace)>,
    /// The derived outputs are computed lazily, when one of their group is read, from the
    /// current state and torque: `derived_stale[group]`.
    derived_stale: [bool; 2],
    /// Joint friction from the parameters (empty when there is none: the papers' arms).
    friction: Vec<JointFriction>,
    /// The joints' end stops from the parameters, and where each joint stands.
    stops: Stops,
    /// The end stops' event indicators are computed lazily too, when read.
    indicators_stale: bool,
    /// `derived[vr]`: the group of `vr` if it is a derived output.
    derived: Vec<Option<Derived>>,
    /// The value references of the state `[q; q']`, in order (joint angles, modal
    /// coordinates link by link, then their rates).
    state_vrs: Vec<u32>,
    /// The integrator's stages: kept so that a step allocates nothing.
    scratch: Scratch,
    /// Scratch of every call (the state and torques of a step, derivatives, derived outputs,
    /// indicators, events, directional derivatives), sized at its first use: no call
    /// allocates after it.
    calls: Buffers,
    /// The tip deflections watched against the model's range of validity.
    validity: validity::Validity,
}

impl PlantFmu {
    /// An instance for a configuration, without the FMI machinery (tests, tools).
    pub fn from_config(config: ArmConfig) -> Self {
        let (md, vrs) = table(&config);
        let links = LinkVrs::all(&vrs);
        let state_vrs = [&vrs.state.0[..], &vrs.state.1].concat();
        let mut derived = vec![None; md.variables().len()];
        for l in &links {
            let deflection = l.deflection.into_iter().flat_map(|(d, dr)| [d, dr]);
            for r in [l.tip_x, l.tip_y]
                .into_iter()
                .chain(deflection)
                .chain(l.root_moment)
            {
                derived[r as usize] = Some(Derived::Kinematics);
            }
        }
        for r in [
            vrs.acc_tangential,
            vrs.acc_normal,
            vrs.kinetic,
            vrs.potential,
        ] {
            derived[r as usize] = Some(Derived::Dynamics);
        }
        PlantFmu {
            md,
            vrs,
            links,
            arm: None,
            derived_stale: [false; 2],
            derived,
            friction: Vec::new(),
            stops: Stops::default(),
            indicators_stale: false,
            state_vrs,
            scratch: Scratch::default(),
            calls: Buffers::default(),
            validity: validity::Validity::default(),
        }
    }

    fn solver(&self, v: &Values) -> Result<Solver, String> {
        let method = match v.integer(self.vrs.method) {
            METHOD_RK4 => Method::Rk4,
            METHOD_DOPRI5 => Method::Dopri5,
            METHOD_ROSENBROCK => Method::Rosenbrock,
            METHOD_RODAS3 => Method::Rodas3,
            other => {
                return Err(format!(
                "solver.method must be 1 (RK4), 2 (Dormand-Prince), 3 (ROS2) or 4 (RODAS3), got {other}"
            ))
            }
        };
        Ok(Solver::new(
            method,
            v.real(self.vrs.max_step),
            v.real(self.vrs.tolerance),
        ))
    }

    fn build_arm(&mut self, v: &Values) -> Result<(), String> {
        self.arm = Some(self.vrs.arm.build(v)?);
        self.calls.dual.ws = None;
        self.validity.returned = v.boolean(self.vrs.warning_status);
        let friction: Vec<JointFriction> = self
            .vrs
            .friction
            .iter()
            .map(|&(viscous, coulomb, velocity)| JointFriction {
                viscous: v.real(viscous),
                coulomb: v.real(coulomb),
                velocity_scale: v.real(velocity),
            })
            .collect();
        // None at all keeps the frictionless arm's arithmetic exactly as it was.
        let any = friction
            .iter()
            .any(|f| f.viscous != 0.0 || f.coulomb != 0.0);
        self.friction = if any { friction } else { Vec::new() };
        let limits = self
            .vrs
            .limits
            .iter()
            .map(|&(enabled, lower, upper, restitution)| {
                if v.boolean(enabled) {
                    JointStop {
                        lower: v.real(lower),
                        upper: v.real(upper),
                        restitution: v.real(restitution),
                    }
                } else {
                    JointStop::NONE
                }
            })
            .collect();
        // Where the joints stand survives a rebuild (after a state restore).
        let contact = std::mem::take(&mut self.stops.contact);
        self.stops = Stops::new(limits)?;
        if contact.len() == self.stops.contact.len() {
            self.stops.contact = contact;
        }
        Ok(())
    }

    /// Writes the end stops' event indicators (constant 1 without stops).
    fn write_indicators(&mut self, v: &mut Values, time: f64) -> Result<(), String> {
        let mut b = std::mem::take(&mut self.calls);
        b.z.clear();
        b.z.resize(2 * self.stops.limits.len(), 1.0);
        if self.stops.active() {
            self.read_state_into(v, &mut b.y);
            self.read_torques(v, &mut b.u);
            let (arm, ws) = self.arm.as_mut().expect("arm built before indicators");
            let mut rhs = ArmRhs {
                friction: &self.friction,
                ..ArmRhs::new(arm, ws, &b.u)
            };
            StopRhs::new(&mut rhs, &self.stops).indicators(time, &b.y, &mut b.z)?;
        }
        for (&(lo, up), z) in self.vrs.stop_indicators.iter().zip(b.z.chunks(2)) {
            v.set_real(lo, z[0]);
            v.set_real(up, z[1]);
        }
        self.calls = b;
        self.indicators_stale = false;
        Ok(())
    }

    /// An end-stop event at the current state (impacts, rests, releases): the state outputs
    /// are rewritten when the rates changed.
    fn stop_event(&mut self, v: &mut Values, time: f64) -> Result<(), String> {
        if !self.stops.active() {
            return Ok(());
        }
        let mut b = std::mem::take(&mut self.calls);
        self.read_state_into(v, &mut b.y);
        self.read_torques(v, &mut b.u);
        let (arm, ws) = self.arm.as_mut().expect("arm built before events");
        let mut rhs = ArmRhs {
            friction: &self.friction,
            ..ArmRhs::new(arm, ws, &b.u)
        };
        if stops::handle_event(&mut self.stops, &mut rhs, time, &mut b.y)? {
            self.write_state(v, &b.y);
            self.derived_stale = ALL_DERIVED;
        }
        self.calls = b;
        self.indicators_stale = true;
        Ok(())
    }

    /// The state's tip deflections against the model's range of validity.
    fn check_validity(&mut self, y: &[f64], time: f64) -> Result<(), String> {
        let (arm, _) = self.arm.as_ref().expect("arm built before a check");
        let tips = arm.links.iter().enumerate().filter_map(|(k, l)| {
            let md = l.modes.as_ref()?;
            let d = &y[l.offset..l.offset + l.mode_count()];
            let w: f64 = md.tip.iter().zip(d).map(|(a, b)| a * b).sum();
            let range = if l.params.geometric_stiffening {
                validity::SECOND_ORDER_RANGE
            } else {
                validity::LINEAR_RANGE
            };
            Some((k + 1, w, l.params.length, range))
        });
        let n = arm.ndof();
        self.validity
            .check(tips, time)
            .map_err(|e| format!("{e} (state q = {:?})", &y[..n]))
    }

    /// The state `[q; q']` from the state outputs, in a new vector (initialisation only: the
    /// calls after it read into their buffers).
    fn state(&self, v: &Values) -> DVector<f64> {
        let mut y = DVector::zeros(0);
        self.read_state_into(v, &mut y);
        y
    }

    /// The state `[q; q']` from the state outputs into `y`, sized to it first.
    fn read_state_into(&self, v: &Values, y: &mut DVector<f64>) {
        if y.len() != self.md_state_len() {
            *y = DVector::zeros(self.md_state_len());
        }
        self.read_state(v, y);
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

    /// Writes the outputs derived from the state and the torque of the groups `which`
    /// (`[kinematics, dynamics]`, [`Derived`]).
    fn write_derived(&mut self, v: &mut Values, which: [bool; 2]) -> Result<(), String> {
        // The state buffer is out of `calls` while `write_derived_at` uses the rest of it.
        let mut y = std::mem::take(&mut self.calls.y);
        self.read_state_into(v, &mut y);
        let result = self.write_derived_at(v, &y, which);
        self.calls.y = y;
        result
    }

    fn write_derived_at(
        &mut self,
        v: &mut Values,
        y: &DVector<f64>,
        which: [bool; 2],
    ) -> Result<(), String> {
        let dynamics = which[Derived::Dynamics as usize];
        let mut b = std::mem::take(&mut self.calls);
        if dynamics {
            self.read_torques(v, &mut b.u);
        }
        let (arm, ws) = self.arm.as_mut().expect("arm built before outputs");
        let n = arm.ndof();
        let (q, qd) = y.as_slice().split_at(n);
        let vr = &self.vrs;
        if which[Derived::Kinematics as usize] {
            write_kinematics(arm, &self.links, q, qd, v);
            self.derived_stale[Derived::Kinematics as usize] = false;
        }
        if dynamics {
            // The accelerations of the state derivative: with joint friction, if any.
            let dy = &mut b.dy;
            dy.clear();
            dy.resize(2 * n, 0.0);
            arm.first_order(y.as_slice(), &b.u, &self.friction, ws, dy)?;
            let (at, an) = arm.tip_acceleration_of(&dy[n..], ws);
            let (ek, ep) = arm.energies_of(q, qd, ws);
            v.set_real(vr.acc_tangential, at);
            v.set_real(vr.acc_normal, an);
            v.set_real(vr.kinetic, ek);
            v.set_real(vr.potential, ep);
            self.derived_stale[Derived::Dynamics as usize] = false;
        }
        self.calls = b;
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

    fn initialize(&mut self, v: &mut Values, time: f64) -> fmu_export::Result {
        self.build_arm(v)?;
        let (arm, _) = self.arm.as_ref().expect("just built");
        for (lv, freqs) in self.links.iter().zip(arm.frequencies()) {
            for (r, f) in lv.frequency.iter().zip(freqs) {
                v.set_real(*r, f);
            }
        }
        self.solver(v)?;
        let y = self.state(v);
        self.stops.check_inside(y.as_slice())?;
        self.stops.contact.fill(Contact::Free);
        // A joint that starts on a stop may rest there.
        self.stop_event(v, time)?;
        let y = self.state(v);
        self.write_state(v, &y);
        self.write_indicators(v, time)?;
        Ok(self.write_derived(v, ALL_DERIVED)?)
    }

    fn update_outputs(
        &mut self,
        v: &mut Values,
        time: f64,
        requested: &[u32],
    ) -> fmu_export::Result<bool> {
        let mut want = [false; 2];
        for r in requested {
            if let Some(Some(g)) = self.derived.get(*r as usize) {
                want[*g as usize] = self.derived_stale[*g as usize];
            }
        }
        let want_derived = want.contains(&true);
        let want_indicators = self.indicators_stale
            && requested.iter().any(|r| {
                self.vrs
                    .stop_indicators
                    .iter()
                    .any(|(lo, up)| lo == r || up == r)
            });
        if (want_derived || want_indicators) && self.arm.is_none() {
            self.build_arm(v)?;
        }
        if want_derived {
            self.write_derived(v, want)?;
        }
        if want_indicators {
            self.write_indicators(v, time)?;
        }
        Ok(!self.derived_stale.contains(&true) && !self.indicators_stale)
    }

    fn invalidate(&mut self) {
        self.derived_stale = ALL_DERIVED;
        // Without stops the indicators are constants.
        self.indicators_stale = self.stops.active();
    }

    /// Model Exchange event mode: the end stops' impacts, rests and releases.
    fn update_discrete_states(&mut self, v: &mut Values, time: f64) -> fmu_export::Result {
        if self.arm.is_none() {
            self.build_arm(v)?;
        }
        Ok(self.stop_event(v, time)?)
    }

    /// `[q'; q'']` from the state outputs and the torque: the right-hand side `do_step`
    /// integrates, evaluated once.
    fn derivatives(&mut self, v: &mut Values, time: f64) -> fmu_export::Result {
        if self.arm.is_none() {
            self.build_arm(v)?;
        }
        let mut b = std::mem::take(&mut self.calls);
        self.read_torques(v, &mut b.u);
        self.read_state_into(v, &mut b.y);
        if b.dy_state.len() != b.y.len() {
            b.dy_state = DVector::zeros(b.y.len());
        }
        let (arm, ws) = self.arm.as_mut().expect("arm built");
        let mut rhs = ArmRhs {
            friction: &self.friction,
            ..ArmRhs::new(arm, ws, &b.u)
        };
        if self.stops.active() {
            StopRhs::new(&mut rhs, &self.stops).eval(time, &b.y, &mut b.dy_state)?;
        } else {
            rhs.eval(time, &b.y, &mut b.dy_state)?;
        }
        for (r, x) in self.vrs.der.iter().zip(b.dy_state.iter()) {
            v.set_real(*r, *x);
        }
        let checked = self.check_validity(b.y.as_slice(), time);
        self.calls = b;
        Ok(checked?)
    }

    fn do_step(&mut self, v: &mut Values, time: f64, h: f64) -> fmu_export::Result {
        if self.arm.is_none() {
            self.build_arm(v)?;
        }
        let solver = self.solver(v)?;
        let mut b = std::mem::take(&mut self.calls);
        self.read_state_into(v, &mut b.y);
        self.read_torques(v, &mut b.u);
        let (arm, ws) = self.arm.as_mut().expect("arm built");
        let mut rhs = ArmRhs {
            friction: &self.friction,
            ..ArmRhs::new(arm, ws, &b.u)
        };
        let y = &mut b.y;
        let result = if self.stops.active() {
            stops::step(
                &mut self.stops,
                &mut rhs,
                y,
                (time, h),
                &solver,
                &mut self.scratch,
            )
        } else {
            integrate_with(&mut rhs, y, time, h, &solver, &mut self.scratch)
                .map(|_| ())
                .map_err(solver_error)
        };
        if result.is_ok() {
            self.write_state(v, &b.y);
        }
        let checked = result.and_then(|()| self.check_validity(b.y.as_slice(), time + h));
        self.calls = b;
        checked?;
        self.derived_stale = ALL_DERIVED;
        self.indicators_stale = self.stops.active();
        Ok(())
    }

    /// The outputs and `der(x)` over dual numbers (the default directional derivative
    /// differentiates them): the same equations as [`PlantFmu::derivatives`] and the outputs.
    fn dual_equations(&mut self, x: &mut DualValues, _time: f64) -> fmu_export::Result<bool> {
        if self.arm.is_none() {
            self.build_arm(x.values())?;
        }
        if let Some(j) = self.stops.contact.iter().position(|c| *c != Contact::Free) {
            // Resting on a stop, the joint is held by a contact torque: another right-hand
            // side, which is not differentiated.
            return Err(fmu_export::Error::discard(format!(
                "no directional derivatives while joint {} rests on its end stop",
                j + 1
            )));
        }
        let (arm, _) = self.arm.as_ref().expect("arm built");
        let vrs = &self.vrs;
        let d = &mut self.calls.dual;
        d.y.clear();
        d.y.extend(self.state_vrs.iter().map(|r| x.real(*r)));
        d.u.clear();
        d.u.extend(vrs.torque.iter().map(|r| x.real(*r)));
        d.dy.clear();
        d.dy.resize(d.y.len(), Dual64::from_re(0.0));
        // The workspace of this arm's shape (a rebuilt arm drops it: `build_arm`).
        let ws = d.ws.get_or_insert_with(|| Workspace::<Dual64>::of(arm));
        let (y, u, dy) = (&d.y, &d.u, &mut d.dy);
        arm.first_order(y, u, &self.friction, ws, dy)?;
        for (r, d) in vrs.der.iter().zip(dy.iter()) {
            x.set_real(*r, *d);
        }
        let n = arm.ndof();
        let (q, qd) = y.split_at(n);
        write_kinematics(arm, &self.links, q, qd, x);
        // `first_order` left B(q) and the tip's Jacobian in `ws`.
        let (at, an) = arm.tip_acceleration_of(&dy[n..], ws);
        let (ek, ep) = arm.energies_of(q, qd, ws);
        x.set_real(vrs.acc_tangential, at);
        x.set_real(vrs.acc_normal, an);
        x.set_real(vrs.kinetic, ek);
        x.set_real(vrs.potential, ep);
        Ok(true)
    }

    /// A tip deflection beyond the range of its link's model (see `validity`).
    fn take_warning(&mut self) -> Option<fmu_export::Warning> {
        self.validity.take()
    }

    /// Where each joint stands with respect to its stops.
    fn internal_state(&self) -> Vec<f64> {
        self.stops.codes()
    }

    fn restore(&mut self, _values: &Values, internal: &[f64]) -> fmu_export::Result {
        // The state lives in the variables, but for where the joints stand on their stops;
        // the arm is rebuilt from the restored parameters when next needed.
        let contact: Option<Vec<Contact>> =
            internal.iter().map(|x| Contact::from_code(*x)).collect();
        match contact {
            Some(c) if c.len() == self.vrs.limits.len() || internal.is_empty() => {
                self.stops.contact = c;
            }
            _ => return Err("the FMU state's end-stop contacts are not this arm's".into()),
        }
        self.arm = None;
        self.derived_stale = ALL_DERIVED;
        self.indicators_stale = true;
        Ok(())
    }
}
