//! The arm configuration that travels in an FMU's `resources/arm.json`: the structure (links,
//! modes, mode shapes) and the start values of the physical parameters.

use crate::arm::{ArmParams, Body, LinkParams, ModeShapes};
use serde::{Deserialize, Serialize};

/// File name of the configuration inside `resources/`.
pub const RESOURCE_FILE: &str = "arm.json";

/// The arms shipped as FMUs; `flexarm package` builds one FMU per preset.
pub const PRESETS: &[&str] = &[
    include_str!("../presets/DeLucaSicilianoArm.json"),
    include_str!("../presets/KhorramiZhengArm.json"),
];

#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum ShapesConfig {
    ClampedFree,
    #[default]
    ClampedMass,
}

impl From<ShapesConfig> for ModeShapes {
    fn from(s: ShapesConfig) -> Self {
        match s {
            ShapesConfig::ClampedFree => ModeShapes::ClampedFree,
            ShapesConfig::ClampedMass => ModeShapes::ClampedMass,
        }
    }
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, rename_all = "camelCase")]
pub struct LinkConfig {
    pub length: f64,
    pub mass_per_length: f64,
    /// Flexural rigidity [N.m2]; required when `modes > 0`.
    #[serde(rename = "EI", default)]
    pub ei: Option<f64>,
    /// Number of assumed modes; 0 (the default) makes the link rigid.
    #[serde(default)]
    pub modes: usize,
    #[serde(default)]
    pub mode_shapes: ShapesConfig,
    #[serde(default)]
    pub damping_factor: f64,
    /// The foreshortening term that stiffens a spinning link (docs/model-notes.md, "Geometric
    /// stiffening"); off by default, as in both papers' models.
    #[serde(default)]
    pub geometric_stiffening: bool,
}

#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BodyConfig {
    pub mass: f64,
    pub inertia: f64,
}

#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, rename_all = "camelCase")]
pub struct ExperimentConfig {
    pub stop_time: f64,
    pub step_size: f64,
}

/// Gravity in the plane of the arm: the start values of the FMU's `gravity` and
/// `gravityDirection`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, rename_all = "camelCase")]
pub struct GravityConfig {
    /// [m/s2], >= 0.
    pub acceleration: f64,
    /// Direction of the gravity vector in the base frame, from its x axis \[rad\]; -pi/2 (the
    /// default) is a vertical plane with y up.
    #[serde(default = "GravityConfig::down")]
    pub direction: f64,
}

impl GravityConfig {
    fn down() -> f64 {
        -std::f64::consts::FRAC_PI_2
    }
}

impl Default for GravityConfig {
    /// The papers' horizontal arms: none.
    fn default() -> Self {
        GravityConfig {
            acceleration: 0.0,
            direction: Self::down(),
        }
    }
}

/// A joint's friction and end stops: the start values of its `joint[i].*` parameters. Every
/// field is optional; the defaults are the papers' frictionless joints without stops.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, rename_all = "camelCase", default)]
pub struct JointConfig {
    /// [N.m.s/rad], >= 0.
    pub viscous_friction: f64,
    /// [N.m], >= 0.
    pub coulomb_friction: f64,
    /// Rate scale of the smoothed Coulomb friction [rad/s], > 0.
    pub friction_velocity: f64,
    /// End stops, when the joint has them.
    pub limit: Option<LimitConfig>,
}

impl Default for JointConfig {
    fn default() -> Self {
        JointConfig {
            viscous_friction: 0.0,
            coulomb_friction: 0.0,
            friction_velocity: 1e-3,
            limit: None,
        }
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, rename_all = "camelCase")]
pub struct LimitConfig {
    /// \[rad\]
    pub lower: f64,
    /// \[rad\], > lower.
    pub upper: f64,
    /// Coefficient of restitution in [0, 1] (default 0.5).
    #[serde(default = "LimitConfig::half")]
    pub restitution: f64,
}

impl LimitConfig {
    fn half() -> f64 {
        0.5
    }
}

/// The stops' start values when a joint has none (`joint[i].limit.enabled` false).
pub const NO_LIMIT: LimitConfig = LimitConfig {
    lower: -std::f64::consts::PI,
    upper: std::f64::consts::PI,
    restitution: 0.5,
};

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, rename_all = "camelCase")]
pub struct ArmConfig {
    pub model_identifier: String,
    pub description: String,
    pub links: Vec<LinkConfig>,
    pub hubs: Vec<BodyConfig>,
    pub payload: BodyConfig,
    pub default_experiment: Option<ExperimentConfig>,
    /// None: no gravity (the papers' horizontal arms).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub gravity: Option<GravityConfig>,
    /// One per link when given; none: frictionless joints without stops.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub joints: Vec<JointConfig>,
}

/// Most modes per link the frequency solver is asked for.
pub const MAX_MODES: usize = 32;

impl ArmConfig {
    /// Parses and checks the structure; the physics of the values is checked by `Arm::new`.
    pub fn from_json(text: &str) -> Result<Self, String> {
        let c: ArmConfig =
            serde_json::from_str(text).map_err(|e| format!("invalid arm configuration: {e}"))?;
        if c.links.is_empty() {
            return Err("invalid arm configuration: no links".into());
        }
        if c.hubs.len() != c.links.len() {
            return Err(format!(
                "invalid arm configuration: {} links need {} hubs, got {}",
                c.links.len(),
                c.links.len(),
                c.hubs.len()
            ));
        }
        if c.model_identifier.is_empty()
            || !c
                .model_identifier
                .chars()
                .all(|ch| ch.is_ascii_alphanumeric() || ch == '_')
        {
            return Err(format!(
                "invalid arm configuration: modelIdentifier '{}' is not a C identifier",
                c.model_identifier
            ));
        }
        if !c.joints.is_empty() && c.joints.len() != c.links.len() {
            return Err(format!(
                "invalid arm configuration: {} links need {} joints (or none), got {}",
                c.links.len(),
                c.links.len(),
                c.joints.len()
            ));
        }
        for (i, l) in c.links.iter().enumerate() {
            if l.modes > MAX_MODES {
                return Err(format!(
                    "invalid arm configuration: link {} asks for {} modes, at most {MAX_MODES}",
                    i + 1,
                    l.modes
                ));
            }
            if l.modes > 0 && l.ei.is_none() {
                return Err(format!(
                    "invalid arm configuration: flexible link {} needs EI",
                    i + 1
                ));
            }
        }
        Ok(c)
    }

    /// The configuration as an FMU would start from it, checked by what the FMU checks: the
    /// arm's physics (`Arm::new`), the end stops (`Stops::new`) and every start value against
    /// its variable's range in the FMU's table, so that a packager refuses a bad arm before it
    /// is built (each message names the variable).
    pub fn check(&self) -> Result<(), String> {
        let bad = |e: String| format!("invalid arm configuration: {e}");
        crate::arm::Arm::new(&self.params()).map_err(bad)?;
        let limits = self
            .joints()
            .iter()
            .map(|j| {
                j.limit
                    .map_or(crate::stops::JointStop::NONE, |l| crate::stops::JointStop {
                        lower: l.lower,
                        upper: l.upper,
                        restitution: l.restitution,
                    })
            })
            .collect();
        crate::stops::Stops::new(limits).map_err(bad)?;
        crate::model_description(self).validate().map_err(bad)
    }

    /// Every joint's friction and stops (the defaults when the file gives none).
    pub fn joints(&self) -> Vec<JointConfig> {
        if self.joints.is_empty() {
            vec![JointConfig::default(); self.links.len()]
        } else {
            self.joints.clone()
        }
    }

    pub fn presets() -> Vec<ArmConfig> {
        PRESETS
            .iter()
            .map(|p| ArmConfig::from_json(p).expect("shipped presets parse"))
            .collect()
    }

    /// The shipped preset of this model identifier (`DeLucaSicilianoArm`,
    /// `KhorramiZhengArm`), `None` for any other.
    pub fn preset(model_identifier: &str) -> Option<ArmConfig> {
        Self::presets()
            .into_iter()
            .find(|c| c.model_identifier == model_identifier)
    }

    /// The arm with the configuration's own values.
    pub fn params(&self) -> ArmParams {
        ArmParams {
            links: self
                .links
                .iter()
                .map(|l| LinkParams {
                    length: l.length,
                    mass_per_length: l.mass_per_length,
                    ei: l.ei.unwrap_or(0.0),
                    modes: l.modes,
                    shapes: l.mode_shapes.into(),
                    damping_factor: l.damping_factor,
                    geometric_stiffening: l.geometric_stiffening,
                })
                .collect(),
            hubs: self
                .hubs
                .iter()
                .map(|h| Body {
                    mass: h.mass,
                    inertia: h.inertia,
                })
                .collect(),
            payload: Body {
                mass: self.payload.mass,
                inertia: self.payload.inertia,
            },
            gravity: [0.0, 0.0],
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn presets_parse_and_bad_files_say_why() {
        assert_eq!(ArmConfig::presets().len(), 2);
        assert!(ArmConfig::from_json("{")
            .unwrap_err()
            .contains("invalid arm configuration"));
        let truncated = &PRESETS[0][..PRESETS[0].len() / 2];
        assert!(ArmConfig::from_json(truncated).is_err());
        let wrong_type = PRESETS[0].replace("\"length\": 0.5", "\"length\": \"half a metre\"");
        assert!(ArmConfig::from_json(&wrong_type)
            .unwrap_err()
            .contains("expected f64 at line"));
        let unknown = PRESETS[0].replace("\"payload\"", "\"paylod\"");
        assert!(ArmConfig::from_json(&unknown).is_err());
        let too_many = PRESETS[0].replace("\"modes\": 2", "\"modes\": 1000");
        assert!(ArmConfig::from_json(&too_many)
            .unwrap_err()
            .contains("modes"));
    }
}
