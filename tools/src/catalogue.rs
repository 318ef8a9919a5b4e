//! Every FMU flexarm ships: its variable table, the shared library that serves it and the
//! files that go into its `resources/`.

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

/// All shipped FMUs, in a stable order.
pub fn catalogue() -> Vec<FmuSpec> {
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
