//! The flexarm tools as a library: the co-simulation master (used by the `flexarm` CLI, the
//! tests and the benchmarks).

pub mod master;
