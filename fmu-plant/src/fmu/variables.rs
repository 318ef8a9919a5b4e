//! The variable table of an arm FMU, declared once with `fmu_export::variables!`: the XML,
//! the get/set dispatch and the documentation derive from it. Entries are in value-reference
//! order; what later rounds added (derivatives, friction, gravity, strain gauges) comes after
//! what was there, so that old references stay as they were.

use crate::config::{ArmConfig, NO_LIMIT};
use crate::parameters::ArmParameters;
use model_description::{DefaultExperiment, ModelDescription, ScalarVariable};

/// `solver.method` values.
pub(super) const METHOD_RK4: i32 = 1;
pub(super) const METHOD_DOPRI5: i32 = 2;
pub(super) const METHOD_ROSENBROCK: i32 = 3;
pub(super) const METHOD_RODAS3: i32 = 4;

/// `der(x)` of every state `x` of the state vector `[q; q']` (joint angles, modal coordinates
/// link by link, then their rates), in its order: `q'` is the rates (a constant factor),
/// `q''` depends on every state and the torques.
fn derivatives(
    md: &mut ModelDescription,
    (q, qd): (&[u32], &[u32]),
    torque: &[u32],
    joints: usize,
) -> Vec<u32> {
    let mut all: Vec<u32> = q.iter().chain(qd).copied().collect();
    let states = all.clone();
    all.extend(torque);
    let mut der = Vec::with_capacity(states.len());
    for (k, &state) in states.iter().enumerate() {
        let (first, k) = (k < q.len(), k % q.len());
        let name = md.variable(state).expect("declared").name.clone();
        let unit = match (first, k < joints) {
            (true, true) => "rad/s",
            (true, false) => "m/s",
            (false, true) => "rad/s2",
            (false, false) => "m/s2",
        };
        let v = ScalarVariable::real(
            &format!("der({name})"),
            &format!("Time derivative of {name}"),
        );
        let v = if first {
            v.derivative_of(state, vec![qd[k]]).constant_in(vec![qd[k]])
        } else {
            v.derivative_of(state, all.clone())
        };
        der.push(md.add(v.unit(unit)));
    }
    der
}

/// What the tip of link `i` (1-based) depends on: the joint angles and modal coordinates of
/// links 1 to `i` (a link's deflection turns the links after it).
fn tip_dependencies(angle: &[u32], modes: &[(Vec<u32>, Vec<u32>)], i: usize) -> Vec<u32> {
    let mut d: Vec<u32> = angle[..i].to_vec();
    d.extend(modes[..i].iter().flat_map(|m| m.0.iter().copied()));
    d
}

/// A tip's x, y and, for a flexible link, its deflection and deflection rate.
pub(super) type Tip = (u32, u32, Option<(u32, u32)>);

fn modes_of(c: &ArmConfig, i: usize) -> usize {
    c.links[i - 1].modes
}

fmu_export::variables! {
    /// Value references of every variable of an arm FMU.
    pub(super) struct Vrs(c: &ArmConfig) {
        torque[c.links.len()] = |i| real(
            &format!("joint[{i}].torque"),
            &format!("Torque of the motor at joint {i}, held over each step"),
        ).input(0.0).unit("N.m"),
        angle[c.links.len()] = |i| real(
            &format!("joint[{i}].angle"),
            &format!("Angle of joint {i}; its start value is the initial state"),
        ).state_output(0.0).unit("rad"),
        rate[c.links.len()] = |i| real(
            &format!("joint[{i}].rate"),
            &format!("Angular rate of joint {i}; its start value is the initial state"),
        ).state_output(0.0).unit("rad/s"),
        /// Per link: its modal coordinates and their rates.
        modes: Vec<(Vec<u32>, Vec<u32>)>[c.links.len()] = |i| (
            (1..=modes_of(c, i)).map(|j| real(
                &format!("link[{i}].mode[{j}].q"),
                &format!("Modal coordinate {j} of link {i} (shape normalised to the link mass)"),
            ).state_output(0.0).unit("m")).collect::<Vec<_>>(),
            (1..=modes_of(c, i)).map(|j| real(
                &format!("link[{i}].mode[{j}].rate"),
                &format!("Rate of modal coordinate {j} of link {i}"),
            ).state_output(0.0).unit("m/s")).collect::<Vec<_>>(),
        ),
        /// Per link: tip x, y and, for a flexible link, the tip deflection and its rate.
        tips: Vec<Tip>[c.links.len()] = |i| (
            real(&format!("link[{i}].tip.x"), &format!("x of the tip of link {i} in the base frame"))
                .output(tip_dependencies(&angle, &modes, i)).unit("m"),
            real(&format!("link[{i}].tip.y"), &format!("y of the tip of link {i} in the base frame"))
                .output(tip_dependencies(&angle, &modes, i)).unit("m"),
            (modes_of(c, i) > 0).then(|| (
                real(&format!("link[{i}].tip.deflection"), &format!("Tip deflection w(L) of link {i} in its own frame"))
                    .output(modes[i - 1].0.clone()).unit("m"),
                real(&format!("link[{i}].tip.deflectionRate"), &format!("Rate of the tip deflection of link {i}: the tip velocity relative to the link's base frame"))
                    .output(modes[i - 1].1.clone()).unit("m/s"),
            )),
        ),
        /// The states in the order of the state vector: `(q, q')`.
        state: (Vec<u32>, Vec<u32>) = |md| (
            angle.iter().chain(modes.iter().flat_map(|m| &m.0)).copied().collect(),
            rate.iter().chain(modes.iter().flat_map(|m| &m.1)).copied().collect(),
        ),
        // The accelerometer reads the acceleration at the current state with the current
        // torque: it depends directly on the torque inputs (in both interfaces), and on every
        // state (the first joint's angle through gravity).
        acc_tangential = real(
            "tip.acceleration.tangential",
            "Acceleration of the last tip along the tip tangent, less gravity's component: what an accelerometer there reads",
        ).output([&state.0[..], &state.1, &torque].concat()).unit("m/s2"),
        acc_normal = real(
            "tip.acceleration.normal",
            "Acceleration of the last tip normal to the tip tangent, less gravity's component",
        ).output([&state.0[..], &state.1, &torque].concat()).unit("m/s2"),
        // B(q) depends on the relative angles only: not on the first joint's.
        kinetic = real("energy.kinetic", "Kinetic energy of the arm")
            .output([&state.0[1..], &state.1].concat()).unit("J"),
        potential = real(
            "energy.potential",
            "Potential energy: elastic energy of the links plus, with gravity, the gravitational energy (zero with every mass at the base)",
        ).output(state.0.clone()).unit("J"),
        arm: ArmParameters = |md| ArmParameters::declare(md, c, true, ""),
        max_step = real("solver.maxStep", "Largest integrator step inside fmi2DoStep")
            .tunable(1e-3).unit("s").positive(),
        tolerance = real("solver.tolerance", "Relative and absolute error tolerance of the adaptive integrator")
            .tunable(1e-6).positive(),
        method = integer(
            "solver.method",
            "Integrator: 1 = RK4 with fixed sub-steps of solver.maxStep, 2 = adaptive Dormand-Prince 5(4), 3 = adaptive L-stable Rosenbrock ROS2 and 4 = RODAS3 (third order) for stiff arms, both with the exact Jacobian",
        ).tunable(Value::Integer(METHOD_RK4)).min(1.0).max(4.0),
        frequency: Vec<Vec<u32>>[c.links.len()] = |i| (1..=modes_of(c, i)).map(|j| real(
            &format!("link[{i}].mode[{j}].frequency"),
            &format!("Natural frequency of mode {j} of link {i} (clamped at its base)"),
        ).calculated_parameter().unit("Hz")).collect::<Vec<_>>(),
        /// Model Exchange: `der(x)` of the state vector `[q; q']`, in its order.
        der: Vec<u32> = |md| derivatives(md, (&state.0, &state.1), &torque, c.links.len()),
        /// Joint friction (off by default: the papers' arms have none): viscous, Coulomb,
        /// and the rate scale of the smoothed Coulomb friction.
        friction: Vec<(u32, u32, u32)>[c.links.len()] = |i| {
            let j = c.joints()[i - 1];
            (
                real(&format!("joint[{i}].viscousFriction"), &format!("Viscous friction b of joint {i}: torque -b theta'"))
                    .fixed(j.viscous_friction).unit("N.m.s/rad").min(0.0),
                real(&format!("joint[{i}].coulombFriction"), &format!("Coulomb friction F_c of joint {i}: torque -F_c tanh(theta' / frictionVelocity)"))
                    .fixed(j.coulomb_friction).unit("N.m").min(0.0),
                real(&format!("joint[{i}].frictionVelocity"), &format!("Rate scale v_s of joint {i}'s smoothed Coulomb friction (tanh)"))
                    .fixed(j.friction_velocity).unit("rad/s").positive(),
            )
        },
        gravity: (u32, u32) = |md| arm.declare_gravity(md, ""),
        /// The strain gauge at the clamp of each flexible link.
        root_moment: Vec<Option<u32>>[c.links.len()] = |i| (modes_of(c, i) > 0).then(|| real(
            &format!("link[{i}].root.bendingMoment"),
            &format!("Bending moment EI w''(0) at the clamp of link {i}, as a strain gauge there measures (positive when the link bends towards its frame's +y)"),
        ).output(modes[i - 1].0.clone()).unit("N.m")),
        /// Joint end stops (off by default: no limits); docs/model-notes.md, "End stops".
        limits: Vec<(u32, u32, u32, u32)>[c.links.len()] = |i| {
            let limit = c.joints()[i - 1].limit;
            let l = limit.unwrap_or(NO_LIMIT);
            (
                boolean(&format!("joint[{i}].limit.enabled"), &format!("Whether joint {i} has end stops"))
                    .fixed(limit.is_some()),
                real(&format!("joint[{i}].limit.lower"), &format!("Lower end stop of joint {i} (when enabled)"))
                    .fixed(l.lower).unit("rad"),
                real(&format!("joint[{i}].limit.upper"), &format!("Upper end stop of joint {i} (when enabled)"))
                    .fixed(l.upper).unit("rad"),
                real(&format!("joint[{i}].limit.restitution"), &format!("Coefficient of restitution of joint {i}'s end stops: the rate after an impact is minus this times the rate before"))
                    .fixed(l.restitution).min(0.0).max(1.0),
            )
        },
        /// The end stops' event indicators (Model Exchange): lower and upper per joint.
        stop_indicators: Vec<(u32, u32)>[c.links.len()] = |i| (
            real(&format!("joint[{i}].limit.lowerEvent"), &format!("Event indicator of joint {i}'s lower stop: the distance to it, or while resting on it the contact torque"))
                .event_indicator(),
            real(&format!("joint[{i}].limit.upperEvent"), &format!("Event indicator of joint {i}'s upper stop: the distance to it, or while resting on it minus the contact torque"))
                .event_indicator(),
        ),
        /// Geometric stiffening per flexible link (off by default: the papers' model).
        stiffening: Vec<Option<u32>> = |md| arm.declare_stiffening(md, ""),
        /// How leaving the range of validity is reported (docs/fmus.md, "Range of validity").
        warning_status = boolean(
            "validity.warningStatus",
            "Whether a tip deflection beyond the model's range of validity also makes the call return the Warning status (fmi2Warning / fmi3Warning); by default it is logged with status Warning (category logStatusWarning) and the call returns OK, since many importers stop at any status but OK",
        ).fixed(false),
    }
}

/// The variable table of the arm `c`, with its references.
pub(super) fn table(c: &ArmConfig) -> (ModelDescription, Vrs) {
    let mut md = ModelDescription::new(&c.model_identifier, &c.model_identifier, &c.description);
    md.default_experiment = c.default_experiment.map(|e| DefaultExperiment {
        start_time: 0.0,
        stop_time: e.stop_time,
        step_size: e.step_size,
        tolerance: None,
    });
    // Exact derivatives of the arm's equations (forward-mode AD, docs/fmi.md).
    md.capabilities.provides_directional_derivatives = true;
    let vrs = Vrs::declare(&mut md, c);
    (md, vrs)
}
