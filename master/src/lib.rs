//! The flexarm co-simulation master: FMI 2.0 Co-Simulation FMUs of any vendor, wired by an
//! SSP system structure description, stepped at a fixed communication step (docs/master.md).

pub mod batch;
pub mod cache;
pub mod fmu;
pub mod log;
pub mod model;
pub mod ssd;
pub mod system;
pub mod temp;

pub use ssd::{ParamValue, SystemDescription};
pub use system::{Algorithm, Results, RunOptions, System};
