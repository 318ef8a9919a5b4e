//! No allocation in an FMI call after instantiation: every arm FMU we ship (fmus.json), FMI 2.0
//! and 3.0, Co-Simulation and Model Exchange (`alloc/mod.rs`).

mod alloc;

#[global_allocator]
static COUNTING: alloc::Counting = alloc::Counting;

fmu_export::export_fmu!(fmu_plant::PlantFmu);

alloc::no_allocation_tests!();

#[test]
fn no_arm_allocates_in_a_step() {
    check_all::<fmu_plant::PlantFmu>(shipped("fmu-plant/fmu"), 2);
}
