//! The controller FMU binary: every `fmi2*` entry point for [`fmu_controller::ControllerFmu`].
//! One shared library serves all controller FMUs; which law an instance runs comes from its
//! `resources/controller.json`.

use fmu_controller::ControllerFmu;

fmu_export::export_fmi2!(ControllerFmu);
fmu_export::export_fmi3!(ControllerFmu);
