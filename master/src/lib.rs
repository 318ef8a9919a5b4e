//! The flexarm co-simulation master: FMI 2.0 and 3.0 FMUs of any vendor, wired by an SSP
//! system structure description (`.ssd`, `.ssp`), run as Co-Simulation at a fixed
//! communication step or as Model Exchange integrated by the master (docs/master.md).

pub mod archive;
pub mod batch;
pub mod cache;
pub mod csv;
pub mod error;
pub mod fmu;
pub mod isolate;
pub mod linearize;
pub mod log;
mod logger;
pub mod ssd;
pub mod system;
pub mod temp;

pub use error::{Error, Result};
pub use ssd::{ParamValue, SystemDescription};
pub use system::{Algorithm, Results, RunOptions, System};
