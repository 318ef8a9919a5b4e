//! The plant FMU binary: every `fmi2*` entry point for [`fmu_plant::PlantFmu`]. One shared
//! library serves all arm FMUs; which arm an instance is comes from its `resources/arm.json`.

use fmu_plant::PlantFmu;

fmu_export::export_fmi2!(PlantFmu);
fmu_export::export_fmi3!(PlantFmu);
