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

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, rename_all = "camelCase")]
pub struct ArmConfig {
    pub model_identifier: String,
    pub description: String,
    pub links: Vec<LinkConfig>,
    pub hubs: Vec<BodyConfig>,
    pub payload: BodyConfig,
    pub default_experiment: Option<ExperimentConfig>,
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

    pub fn presets() -> Vec<ArmConfig> {
        PRESETS
            .iter()
            .map(|p| ArmConfig::from_json(p).expect("shipped presets parse"))
            .collect()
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
