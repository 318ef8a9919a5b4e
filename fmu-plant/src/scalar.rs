//! The scalar the arm's equations are written over: `f64` for simulation, and the dual
//! numbers of `num-dual` for exact derivatives (forward-mode automatic differentiation: a
//! dual number carries a value and its derivative along one direction, and every operation
//! applies the chain rule). The same source serves both, so the derivatives are those of the
//! equations the FMU integrates; with `f64` the code compiles to what it was (the same
//! operations in the same order: the same bits). The trait is the export layer's, shared with
//! every model written this way.

pub use fmu_export::derivatives::Real;
