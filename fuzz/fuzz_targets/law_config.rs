//! A controller's configuration (`resources/controller.json`): any text gives a law, built
//! against its arm, or an error.
#![no_main]
libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    if let Ok(text) = std::str::from_utf8(data) {
        if let Ok(config) = fmu_controller::config::ControllerConfig::from_json(text) {
            let arm = config.preset_arm();
            let _ = fmu_controller::build(&config, arm.as_ref());
        }
    }
});
