//! `resources/controller.json` (and, for model-based laws, `resources/arm.json`).

use fmu_plant::config::{ArmConfig, RESOURCE_FILE as ARM_FILE};
use serde::{Deserialize, Serialize};
use std::path::Path;

pub const RESOURCE_FILE: &str = "controller.json";

pub use crate::{LawConfig, KINDS, PRESETS};

#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Profile {
    /// De Luca & Siciliano Eq. 38: `s = tau - sin(2 pi tau) / (2 pi)`.
    Cycloidal,
    /// Khorrami & Zheng: `s = 10 tau^3 - 15 tau^4 + 6 tau^5`.
    Quintic,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, rename_all = "camelCase")]
pub struct TrajectoryConfig {
    pub joints: usize,
    pub profile: Profile,
    pub start: Vec<f64>,
    pub end: Vec<f64>,
    pub start_time: f64,
    pub travel_time: f64,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PdConfig {
    pub joints: usize,
    pub kp: Vec<f64>,
    pub kd: Vec<f64>,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Scaling {
    /// Eq. 22 as Eqs. 24 and 26 require (`u_1 / (rho_1 L_1^3)`): the computed torque of the
    /// rigid arm in SI units.
    Consistent,
    /// Eq. 22 as printed (`u_1 / (rho_2 L_1^3)`): joint 1's torque scaled by rho_2 / rho_1.
    Printed,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct InnerLoopConfig {
    pub k1: Vec<f64>,
    pub k2: Vec<f64>,
    pub scaling: Scaling,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, rename_all = "camelCase")]
pub struct TipFeedbackConfig {
    pub joints: usize,
    pub gain: Vec<f64>,
    /// Weights of the joint rates in y (metres): the output the design assumed.
    pub rate_weights: Vec<f64>,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct InversionConfig {
    pub kp: Vec<f64>,
    pub kd: Vec<f64>,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum FeedforwardGains {
    /// Eq. 37: constant K_P, K_D.
    Constant,
    /// Eqs. 35-36: K_P(t), K_D(t) scaled by the nominal Schur complement along the reference.
    Scheduled,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FeedforwardConfig {
    pub kp: Vec<f64>,
    pub kd: Vec<f64>,
    pub gains: FeedforwardGains,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, rename_all = "camelCase")]
pub struct ControllerConfig {
    pub model_identifier: String,
    pub description: String,
    /// The shipped arm whose parameters are the nominal model (packaged as resources/arm.json).
    #[serde(default)]
    pub arm: Option<String>,
    pub law: LawConfig,
}

impl ControllerConfig {
    pub fn from_json(text: &str) -> Result<Self, String> {
        serde_json::from_str(text).map_err(|e| format!("invalid controller configuration: {e}"))
    }

    pub fn presets() -> Vec<ControllerConfig> {
        PRESETS
            .iter()
            .map(|p| ControllerConfig::from_json(p).expect("shipped presets parse"))
            .collect()
    }

    /// The shipped nominal arm this preset names.
    pub fn preset_arm(&self) -> Option<ArmConfig> {
        let name = self.arm.as_ref()?;
        ArmConfig::presets()
            .into_iter()
            .find(|a| &a.model_identifier == name)
    }
}

/// Reads `controller.json` and, when present, `arm.json` from a resources folder.
pub fn read_resources(dir: &Path) -> Result<(ControllerConfig, Option<ArmConfig>), String> {
    let path = dir.join(RESOURCE_FILE);
    let text = std::fs::read_to_string(&path).map_err(|e| {
        format!(
            "cannot read the controller configuration {}: {e}",
            path.display()
        )
    })?;
    let config =
        ControllerConfig::from_json(&text).map_err(|e| format!("{}: {e}", path.display()))?;
    let arm_path = dir.join(ARM_FILE);
    let arm = if config.arm.is_some() {
        let text = std::fs::read_to_string(&arm_path)
            .map_err(|e| format!("cannot read the nominal arm {}: {e}", arm_path.display()))?;
        Some(ArmConfig::from_json(&text).map_err(|e| format!("{}: {e}", arm_path.display()))?)
    } else {
        None
    };
    Ok((config, arm))
}

/// The shipped controller whose description has this GUID (for a NULL resource location).
pub fn builtin_with_guid(guid: &str) -> Result<(ControllerConfig, Option<ArmConfig>), String> {
    for config in ControllerConfig::presets() {
        let arm = config.preset_arm();
        if crate::model_description(&config, arm.as_ref())?.guid() == guid {
            return Ok((config, arm));
        }
    }
    Err(format!(
        "no fmuResourceLocation given and no built-in controller has GUID {guid}"
    ))
}

/// Checks that each named per-joint list has one entry per joint.
pub fn per_joint(joints: usize, lists: &[(&str, &[f64])]) -> Result<(), String> {
    match lists.iter().find(|(_, values)| values.len() != joints) {
        None => Ok(()),
        Some((name, values)) => Err(format!(
            "invalid controller configuration: {name} has {} entries for {joints} joints",
            values.len()
        )),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The list of laws (`laws!`) and the presets folder agree: every law has its preset,
    /// named by its kind, with that kind and model identifier; no preset is left out.
    #[test]
    fn every_law_has_its_preset_and_every_preset_a_law() {
        let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("presets");
        let mut files: Vec<String> = std::fs::read_dir(&dir)
            .unwrap()
            .map(|e| e.unwrap().path())
            .filter(|p| p.extension().is_some_and(|x| x == "json"))
            .map(|p| p.file_stem().unwrap().to_string_lossy().into_owned())
            .collect();
        files.sort();
        let mut kinds: Vec<String> = KINDS.iter().map(|k| k.to_string()).collect();
        kinds.sort();
        assert_eq!(files, kinds, "presets/ and the list of laws");
        for (kind, preset) in KINDS.iter().zip(ControllerConfig::presets()) {
            let json = serde_json::to_value(&preset.law).unwrap();
            assert_eq!(json["kind"], *kind);
            assert_eq!(preset.model_identifier, *kind);
        }
    }
}
