//! FMI call sequences against the plant FMU's C ABI (every arm we ship), FMI 2.0 and 3.0, Co-
//! Simulation and Model Exchange: `fmi_driver.rs`.
#![no_main]

fmu_export::export_fmu!(fmu_plant::PlantFmu);

#[path = "fmi_driver.rs"]
mod driver;

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    driver::drive(
        data,
        driver::models(&["DeLucaSicilianoArm", "KhorramiZhengArm"]),
    );
});
