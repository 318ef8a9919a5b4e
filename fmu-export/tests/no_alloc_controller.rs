//! No allocation in an FMI call after instantiation: every controller FMU we ship (one per law
//! of fmu-controller's list), FMI 2.0 and 3.0, Co-Simulation and Model Exchange
//! (`alloc/mod.rs`).

mod alloc;

#[global_allocator]
static COUNTING: alloc::Counting = alloc::Counting;

fmu_export::export_fmu!(fmu_controller::ControllerFmu);

alloc::no_allocation_tests!();

#[test]
fn no_controller_allocates_in_a_step() {
    // Each law's preset, with the arm it names: what the packager ships.
    let laws = fmu_controller::config::KINDS
        .iter()
        .zip(fmu_controller::config::ControllerConfig::presets())
        .map(|(kind, c)| {
            let mut resources = vec![(
                "controller.json".to_string(),
                format!("fmu-controller/presets/{kind}.json"),
            )];
            if let Some(arm) = c.arm {
                resources.push(("arm.json".into(), format!("fmu-plant/presets/{arm}.json")));
            }
            resources
        })
        .collect();
    check_all::<fmu_controller::ControllerFmu>(laws, 6);
}
