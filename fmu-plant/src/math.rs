//! Transcendental functions from the `libm` crate (a Rust port of musl's libm) rather than
//! the platform's C library. glibc (old and new) and mingw's msvcrt round some results
//! differently in the last bit, and an FMU must give the same numbers wherever it runs: CI
//! compares the linux64 and win64 binaries bit for bit. (`sqrt` and arithmetic are IEEE
//! exact everywhere and stay as they are.)

pub use libm::{cos, cosh, exp, pow, sin, sinh};
