//! The controller FMU binary: every FMI 2.0 and 3.0 entry point for
//! [`fmu_controller::ControllerFmu`], and the packager's describe hook. One shared library
//! serves all controller FMUs; which law an instance runs comes from its
//! `resources/controller.json`.

fmu_export::export_fmu!(fmu_controller::ControllerFmu);
