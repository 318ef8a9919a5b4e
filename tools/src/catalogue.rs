//! Every FMU flexarm ships: its variable table, the shared library that serves it and the
//! files that go into its `resources/`.

use fmu_controller::config::{ControllerConfig, RESOURCE_FILE as CONTROLLER_FILE};
use fmu_plant::config::{ArmConfig, PRESETS, RESOURCE_FILE};
use model_description::ModelDescription;

/// One shipped FMU.
pub struct FmuSpec {
    pub description: ModelDescription,
    /// Cargo package that builds the shared library.
    pub package: &'static str,
    /// File stem of the shared library (`lib<stem>.so`).
    pub library: &'static str,
    /// `(file name, content)` for `resources/`.
    pub resources: Vec<(String, Vec<u8>)>,
}

impl FmuSpec {
    pub fn model_identifier(&self) -> &str {
        &self.description.model_identifier
    }
}

/// The shipped arm preset named `name`, as its JSON text.
fn arm_preset_text(name: &str) -> Option<&'static str> {
    PRESETS
        .iter()
        .copied()
        .find(|json| ArmConfig::from_json(json).is_ok_and(|c| c.model_identifier == name))
}

/// All shipped FMUs, in a stable order: the arms, then the controllers.
pub fn catalogue() -> Vec<FmuSpec> {
    let mut specs = plants();
    for json in fmu_controller::config::PRESETS {
        let config = ControllerConfig::from_json(json).expect("shipped presets parse");
        let arm = config.preset_arm();
        let mut resources = vec![(CONTROLLER_FILE.to_string(), json.as_bytes().to_vec())];
        if let Some(name) = &config.arm {
            let text = arm_preset_text(name).expect("controller presets name shipped arms");
            resources.push((RESOURCE_FILE.to_string(), text.as_bytes().to_vec()));
        }
        specs.push(FmuSpec {
            description: fmu_controller::model_description(&config, arm.as_ref())
                .expect("shipped presets build"),
            package: "fmu-controller-binary",
            library: "flexarm_controller",
            resources,
        });
    }
    specs
}

fn plants() -> Vec<FmuSpec> {
    PRESETS
        .iter()
        .map(|json| {
            let config = ArmConfig::from_json(json).expect("shipped presets parse");
            FmuSpec {
                description: fmu_plant::model_description(&config),
                package: "fmu-plant-binary",
                library: "flexarm_plant",
                resources: vec![(RESOURCE_FILE.to_string(), json.as_bytes().to_vec())],
            }
        })
        .collect()
}
