//! The physical parameters of an arm as FMU variables (`link[i].length`, `hub[i].mass`, ...):
//! declared once here and used by the plant FMU and by the model-based controllers, whose
//! nominal arm is a parameter set of its own.

use crate::arm::{Arm, ArmParams, Body, ModeShapes, Workspace};
use crate::config::{ArmConfig, ShapesConfig};
use crate::scalar::Real;
use fmu_export::derivatives::Dual64;
use fmu_export::Values;
use model_description::{ModelDescription, ScalarVariable as Var, Value};

/// `link[i].modeShapes` values.
pub const SHAPES_CLAMPED_FREE: i32 = 1;
pub const SHAPES_CLAMPED_MASS: i32 = 2;

/// A link's length, mass per length and, when flexible, its EI, damping factor and mode
/// shapes.
type LinkRefs = (u32, u32, Option<(u32, u32, u32)>);

fn shapes_start(l: &crate::config::LinkConfig) -> i32 {
    match l.mode_shapes {
        ShapesConfig::ClampedFree => SHAPES_CLAMPED_FREE,
        ShapesConfig::ClampedMass => SHAPES_CLAMPED_MASS,
    }
}

fmu_export::variables! {
    /// The parameters of an arm: with `flexible = false` its rigid version (a nominal model
    /// for rigid-body control laws), only lengths, masses and inertias. `what` ends every
    /// description (e.g. " (the controller's nominal model)").
    #[derive(Clone, Debug)]
    struct Refs(config: &ArmConfig, flexible: bool, what: &str) {
        links: Vec<LinkRefs>[config.links.len()] = |i| {
            let l = &config.links[i - 1];
            (
                real(&format!("link[{i}].length"), &format!("Length of link {i}{what}"))
                    .fixed(l.length).unit("m").positive(),
                real(&format!("link[{i}].massPerLength"), &format!("Mass per unit length of link {i}{what}"))
                    .fixed(l.mass_per_length).unit("kg/m").positive(),
                (flexible && l.modes > 0).then(|| (
                    real(&format!("link[{i}].EI"), &format!("Flexural rigidity of link {i}{what}"))
                        .fixed(l.ei.unwrap_or(0.0)).unit("N.m2").positive(),
                    real(
                        &format!("link[{i}].dampingFactor"),
                        &format!("Modal damping of link {i}{what}: D_jj = dampingFactor * sqrt(K_jj)"),
                    ).fixed(l.damping_factor).min(0.0),
                    integer(
                        &format!("link[{i}].modeShapes"),
                        &format!("Assumed modes of link {i}{what}: 1 = clamped-free, 2 = clamped-mass (tip loaded by everything distal)"),
                    ).fixed(shapes_start(l)).min(1.0).max(2.0),
                )),
            )
        },
        hub_mass[config.links.len()] = |i| real(&format!("hub[{i}].mass"), &format!("Mass of the hub at joint {i}{what}"))
            .fixed(config.hubs[i - 1].mass).unit("kg").min(0.0),
        hub_inertia[config.links.len()] = |i| real(
            &format!("hub[{i}].inertia"),
            &format!("Rotor inertia of the hub at joint {i}, turning with link {i}{what}"),
        ).fixed(config.hubs[i - 1].inertia).unit("kg.m2").min(0.0),
        payload_mass = real("payload.mass", &format!("Payload mass at the last tip{what}"))
            .fixed(config.payload.mass).unit("kg").min(0.0),
        payload_inertia = real("payload.inertia", &format!("Payload inertia about its centre, at the last tip{what}"))
            .fixed(config.payload.inertia).unit("kg.m2").min(0.0),
    }
}

/// Value references of an arm's parameters in one FMU's table.
#[derive(Clone, Debug)]
pub struct ArmParameters {
    config: ArmConfig,
    /// false: the links are taken rigid (modes, EI and damping not declared).
    flexible: bool,
    refs: Refs,
    /// `gravity` and `gravityDirection`, when declared (see [`ArmParameters::declare_gravity`]).
    gravity: Option<(u32, u32)>,
    /// `link[i].geometricStiffening` of each flexible link, when declared
    /// ([`ArmParameters::declare_stiffening`]).
    stiffening: Vec<Option<u32>>,
}

fn real(x: f64) -> Value {
    Value::Real(x)
}

impl ArmParameters {
    /// Adds the parameters of arm `config` to `md`, with the configuration's values as start
    /// values. With `flexible = false` the arm is its rigid version (a nominal model for
    /// rigid-body control laws): only lengths, masses and inertias are declared.
    pub fn declare(
        md: &mut ModelDescription,
        config: &ArmConfig,
        flexible: bool,
        what: &str,
    ) -> Self {
        ArmParameters {
            config: config.clone(),
            flexible,
            refs: Refs::declare(md, config, flexible, what),
            gravity: None,
            stiffening: Vec::new(),
        }
    }

    /// Adds `link[i].geometricStiffening` for every flexible link (off by default: the papers'
    /// models), after the FMU's existing variables as [`ArmParameters::declare_gravity`] does.
    pub fn declare_stiffening(
        &mut self,
        md: &mut ModelDescription,
        what: &str,
    ) -> Vec<Option<u32>> {
        self.stiffening = self
            .config
            .links
            .iter()
            .enumerate()
            .map(|(k, l)| {
                (self.flexible && l.modes > 0).then(|| {
                    md.add(
                        Var::boolean(
                            &format!("link[{}].geometricStiffening", k + 1),
                            &format!(
                                "Whether link {}'s bending stiffens as it spins{what}: the foreshortening term of the axial displacement (docs/model-notes.md)",
                                k + 1
                            ),
                        )
                        .fixed(l.geometric_stiffening),
                    )
                })
            })
            .collect();
        self.stiffening.clone()
    }

    /// Adds `gravity` [m/s2] (default 0: the papers' horizontal arms) and `gravityDirection`
    /// (the direction of the gravity vector in the base frame, from its x axis; default -90
    /// deg: a vertical plane with y up), started at the configuration's `gravity`. Separate from [`ArmParameters::declare`] so that each
    /// FMU can append them after its existing variables, keeping their value references.
    /// Returns their references.
    pub fn declare_gravity(&mut self, md: &mut ModelDescription, what: &str) -> (u32, u32) {
        let gravity = self.config.gravity.unwrap_or_default();
        let magnitude = md.add(
            Var::real(
                "gravity",
                &format!("Gravitational acceleration in the plane of the arm{what} (0: a horizontal arm)"),
            )
            .fixed(real(gravity.acceleration))
            .unit("m/s2")
            .min(0.0),
        );
        let direction = md.add(
            Var::real(
                "gravityDirection",
                &format!("Direction of gravity in the base frame, from its x axis{what} (-90 deg: a vertical plane, y up)"),
            )
            .fixed(real(gravity.direction))
            .unit("rad"),
        );
        self.gravity = Some((magnitude, direction));
        (magnitude, direction)
    }

    /// The arm the current parameter values describe.
    pub fn read(&self, v: &Values) -> Result<ArmParams, String> {
        let mut p = self.config.params();
        for (lp, &(length, mass_per_length, modal)) in p.links.iter_mut().zip(&self.refs.links) {
            lp.length = v.real(length);
            lp.mass_per_length = v.real(mass_per_length);
            if !self.flexible {
                lp.modes = 0;
            }
            if let Some((ei, damping_factor, mode_shapes)) = modal {
                lp.ei = v.real(ei);
                lp.damping_factor = v.real(damping_factor);
                lp.shapes = match v.integer(mode_shapes) {
                    SHAPES_CLAMPED_FREE => ModeShapes::ClampedFree,
                    SHAPES_CLAMPED_MASS => ModeShapes::ClampedMass,
                    other => return Err(format!("modeShapes must be 1 or 2, got {other}")),
                };
            }
        }
        for (lp, vr) in p.links.iter_mut().zip(&self.stiffening) {
            if let Some(vr) = vr {
                lp.geometric_stiffening = v.boolean(*vr);
            }
        }
        for (k, h) in p.hubs.iter_mut().enumerate() {
            *h = Body {
                mass: v.real(self.refs.hub_mass[k]),
                inertia: v.real(self.refs.hub_inertia[k]),
            };
        }
        p.payload = Body {
            mass: v.real(self.refs.payload_mass),
            inertia: v.real(self.refs.payload_inertia),
        };
        if let Some((magnitude, direction)) = self.gravity {
            let (g, dir) = (v.real(magnitude), v.real(direction));
            if !(g.is_finite() && g >= 0.0 && dir.is_finite()) {
                return Err(format!(
                    "gravity must be finite and >= 0 and gravityDirection finite, got {g} and {dir}"
                ));
            }
            // Exactly zero when g is: the papers' arms keep their arithmetic.
            p.gravity = if g == 0.0 {
                [0.0, 0.0]
            } else {
                [g * crate::math::cos(dir), g * crate::math::sin(dir)]
            };
        }
        Ok(p)
    }

    /// The arm of the current parameter values, built, with its workspace.
    pub fn build(&self, v: &Values) -> Result<(Arm, Workspace), String> {
        let arm = Arm::new(&self.read(v)?)?;
        let ws = Workspace::new(&arm);
        Ok((arm, ws))
    }
}

/// An arm built from an FMU's parameter values when first needed (a nominal model of a
/// controller), and built again after [`LazyArm::invalidate`] (e.g. an FMU state restore).
#[derive(Clone, Debug)]
pub struct LazyArm {
    pub params: ArmParameters,
    built: Option<(Arm, Workspace)>,
    /// A workspace in dual numbers, for derivatives (made when first needed).
    dual: Option<Workspace<Dual64>>,
}

impl LazyArm {
    pub fn new(params: ArmParameters) -> Self {
        LazyArm {
            params,
            built: None,
            dual: None,
        }
    }

    /// Builds the arm from the current values (validating them), replacing any built one.
    pub fn rebuild(&mut self, v: &Values) -> Result<&mut (Arm, Workspace), String> {
        self.dual = None;
        Ok(self.built.insert(self.params.build(v)?))
    }

    /// The arm, built from the current values if it is not yet.
    pub fn get(&mut self, v: &Values) -> Result<&mut (Arm, Workspace), String> {
        match self.built {
            Some(ref mut b) => Ok(b),
            None => self.rebuild(v),
        }
    }

    pub fn invalidate(&mut self) {
        self.built = None;
        self.dual = None;
    }
}

/// The nominal arm with a workspace in the scalar `T` of an evaluation: what a control law
/// written once over [`Real`] asks for, in simulation (`f64`) and for its derivatives.
pub trait NominalArm<T: Real> {
    fn arm_in(&mut self, v: &Values) -> Result<(&Arm, &mut Workspace<T>), String>;
}

impl NominalArm<f64> for LazyArm {
    fn arm_in(&mut self, v: &Values) -> Result<(&Arm, &mut Workspace), String> {
        let (arm, ws) = self.get(v)?;
        Ok((&*arm, ws))
    }
}

impl NominalArm<Dual64> for LazyArm {
    fn arm_in(&mut self, v: &Values) -> Result<(&Arm, &mut Workspace<Dual64>), String> {
        self.get(v)?;
        let arm = &self.built.as_ref().expect("just built").0;
        let ws = self.dual.get_or_insert_with(|| Workspace::of(arm));
        Ok((arm, ws))
    }
}
