//! An arm of one's own (`resources/arm.json`, `flexarm package --arm`): any text gives an arm,
//! with its modes, or an error, never a panic or a hang.
#![no_main]
libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    if let Ok(text) = std::str::from_utf8(data) {
        if let Ok(config) = fmu_plant::config::ArmConfig::from_json(text) {
            let _ = fmu_plant::arm::Arm::new(&config.params());
        }
    }
});
