//! Lightweight planar robot arms with flexible links, and the plant FMU that simulates them
//! (its integrators, RK4, Dormand-Prince and Rosenbrock, are the `ode` crate's).
//!
//! - [`modes`]: assumed modes of one clamped link (frequency equation, shapes, integrals);
//! - [`arm`]: the N-link arm's Lagrangian dynamics, kinematics and energies;
//! - [`stops`]: joint end stops (impacts, resting on a stop) as state events;
//! - [`dense`]: small dense kernels on slices (the right-hand side's inner loops);
//! - `shape`: where each link's coordinates sit, as constants for the papers' arms;
//! - [`math`]: platform-independent transcendental functions (the same bits on every OS);
//! - [`scalar`]: the number the equations are written over (`f64`, or dual numbers for exact
//!   derivatives);
//! - [`config`]: the `resources/arm.json` configuration and the shipped presets;
//! - [`parameters`]: an arm's physical parameters as FMU variables (plant and controllers);
//! - [`fmu`]: the variable table and the [`fmu_export::FmuModel`] implementation.

#![forbid(unsafe_code)]

pub mod arm;
pub mod config;
pub mod dense;
pub mod fmu;
pub mod math;
pub mod modes;
pub mod parameters;
pub mod scalar;
mod shape;
pub mod stops;

pub use fmu::{model_description, PlantFmu};

/// Deterministic pseudo-random numbers in [-0.5, 0.5) for the unit tests (xorshift64: no
/// dependency for a test).
#[cfg(test)]
pub(crate) fn test_random(mut seed: u64) -> impl FnMut() -> f64 {
    move || {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        (seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5
    }
}
