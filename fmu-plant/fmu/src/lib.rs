//! The plant FMU binary: every FMI 2.0 and 3.0 entry point for [`fmu_plant::PlantFmu`], and
//! the packager's describe hook. One shared library serves all arm FMUs; which arm an
//! instance is comes from its `resources/arm.json`.

fmu_export::export_fmu!(fmu_plant::PlantFmu);
