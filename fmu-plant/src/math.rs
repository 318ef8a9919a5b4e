//! Transcendental functions from the `libm` crate (a Rust port of musl's libm) rather than
//! the platform's C library. glibc (old and new) and mingw's msvcrt round some results
//! differently in the last bit, and an FMU must give the same numbers wherever it runs: CI
//! compares the linux64 and win64 binaries bit for bit. (`sqrt` and arithmetic are IEEE
//! exact everywhere and stay as they are.)

pub use libm::{cos, cosh, exp, pow, sin, sincos, sinh};

#[cfg(test)]
mod tests {
    use super::*;

    /// The arm uses `sincos` where it needs both: it must give `sin`'s and `cos`'s bits, so
    /// that results do not depend on which of the two a formula calls. Angles from 1e-12 rad
    /// (the kernels' small-argument branches differ in their thresholds) to many turns.
    #[test]
    fn sincos_is_sin_and_cos_bit_for_bit() {
        let mut x = 1e-12;
        while x < 1e4 {
            for y in [x, -x, x * 1.000_000_1] {
                let (s, c) = sincos(y);
                assert_eq!(s.to_bits(), sin(y).to_bits(), "sin {y:e}");
                assert_eq!(c.to_bits(), cos(y).to_bits(), "cos {y:e}");
            }
            x *= 1.001;
        }
        for y in [0.0, -0.0, 1.0e-8, 1.2e-8, 1.4e-8, 1.5e-8] {
            assert_eq!(sincos(y).0.to_bits(), sin(y).to_bits(), "sin {y:e}");
            assert_eq!(sincos(y).1.to_bits(), cos(y).to_bits(), "cos {y:e}");
        }
    }
}
