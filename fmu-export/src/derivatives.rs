//! Exact partial derivatives of a model's unknowns (outputs, state derivatives) with respect
//! to its knowns (continuous states, inputs): FMI's directional derivative `J s` for a seed
//! `s` over the knowns, and the adjoint `s' J` (FMI 3.0), which the ABI forms from forward
//! columns.
//!
//! The easy way, for a model whose equations are written once over any [`Real`] and read
//! and write their variables through [`Variables`]: evaluate them with `f64` on [`Values`]
//! to simulate, and implement [`FmuModel::dual_equations`](crate::FmuModel::dual_equations)
//! by evaluating them on [`DualValues`]: dual numbers ([`Dual64`], a value and its
//! derivative along one direction, the chain rule applied by every operation) seeded with
//! the direction. The default [`FmuModel::directional_derivative`](crate::FmuModel) then
//! differentiates them (forward-mode automatic differentiation, [`forward`]): exact to
//! rounding, and the derivatives of the very equations the FMU integrates.

use crate::values::Values;
pub use num_dual::Dual64;
use std::fmt::Debug;
use std::ops::{Add, AddAssign, Div, Mul, MulAssign, Neg, Sub, SubAssign};

/// What equations written once for simulation and for derivatives need of a number: `f64`,
/// and [`Dual64`]. With `f64` the code compiles to plain arithmetic.
pub trait Real:
    Copy
    + Debug
    + PartialEq
    + 'static
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
    + AddAssign
    + SubAssign
    + MulAssign
    + Mul<f64, Output = Self>
    + Add<f64, Output = Self>
    + Sub<f64, Output = Self>
    + Div<f64, Output = Self>
    + std::iter::Sum
{
    fn from_f64(x: f64) -> Self;
    /// The value (without derivative).
    fn re(self) -> f64;
    /// Sine and cosine, from the `libm` crate's kernels (musl's): the same bits on every
    /// platform, so that an FMU gives the same numbers wherever it runs.
    fn sincos(self) -> (Self, Self);
    fn tanh(self) -> Self;
    fn exp(self) -> Self;
}

impl Real for f64 {
    #[inline(always)]
    fn from_f64(x: f64) -> Self {
        x
    }
    #[inline(always)]
    fn re(self) -> f64 {
        self
    }
    #[inline(always)]
    fn sincos(self) -> (f64, f64) {
        libm::sincos(self)
    }
    #[inline(always)]
    fn tanh(self) -> f64 {
        f64::tanh(self)
    }
    #[inline(always)]
    fn exp(self) -> f64 {
        f64::exp(self)
    }
}

impl Real for Dual64 {
    #[inline(always)]
    fn from_f64(x: f64) -> Self {
        Dual64::from_re(x)
    }
    #[inline(always)]
    fn re(self) -> f64 {
        self.re
    }
    #[inline(always)]
    fn sincos(self) -> (Self, Self) {
        let (s, c) = libm::sincos(self.re);
        (Dual64::new(s, self.eps * c), Dual64::new(c, -self.eps * s))
    }
    #[inline(always)]
    fn tanh(self) -> Self {
        let t = f64::tanh(self.re);
        Dual64::new(t, self.eps * (1.0 - t * t))
    }
    #[inline(always)]
    fn exp(self) -> Self {
        let e = f64::exp(self.re);
        Dual64::new(e, self.eps * e)
    }
}

/// A model's Real variables in the scalar `T` of an evaluation: [`Values`] for `f64`,
/// [`DualValues`] for derivatives. Parameters, integers and booleans are read from
/// [`Variables::values`], without derivative.
pub trait Variables<T: Real> {
    fn real(&self, vr: u32) -> T;
    fn set_real(&mut self, vr: u32, x: T);
    fn values(&self) -> &Values;
}

impl Variables<f64> for Values {
    #[inline]
    fn real(&self, vr: u32) -> f64 {
        Values::real(self, vr)
    }
    #[inline]
    fn set_real(&mut self, vr: u32, x: f64) {
        Values::set_real(self, vr, x)
    }
    fn values(&self) -> &Values {
        self
    }
}

/// The variables of one directional derivative as dual numbers: each known's value with its
/// seed as derivative, every other variable's value with derivative 0, and what the model
/// computed in this evaluation (read back by later reads, so equations may build on their
/// own results).
pub struct DualValues<'a> {
    values: &'a Values,
    initialization: bool,
    knowns: &'a [u32],
    seed: &'a [f64],
    computed: Vec<(u32, Dual64)>,
}

impl DualValues<'_> {
    /// Whether the derivative is asked in initialization mode, where the knowns are the
    /// start values being set: what a model computes once at initialisation from them (an
    /// estimate, an operating point) depends on them there, and is constant afterwards.
    pub fn initialization(&self) -> bool {
        self.initialization
    }
}

impl Variables<Dual64> for DualValues<'_> {
    fn real(&self, vr: u32) -> Dual64 {
        if let Some((_, x)) = self.computed.iter().rev().find(|(r, _)| *r == vr) {
            return *x;
        }
        let eps = self
            .knowns
            .iter()
            .zip(self.seed)
            .filter(|(k, _)| **k == vr)
            .map(|(_, s)| *s)
            .sum();
        Dual64::new(self.values.real(vr), eps)
    }
    fn set_real(&mut self, vr: u32, x: Dual64) {
        self.computed.push((vr, x));
    }
    fn values(&self) -> &Values {
        self.values
    }
}

/// [`forward`] reusing the dual numbers' storage kept in `values` (the default
/// [`FmuModel::directional_derivative`](crate::FmuModel): it allocates nothing once that
/// storage has grown to the model's size).
pub(crate) fn forward_in(
    (values, initialization): (&mut Values, bool),
    (knowns, seed): (&[u32], &[f64]),
    (unknowns, out): (&[u32], &mut [f64]),
    eval: impl FnOnce(&mut DualValues) -> crate::Result,
) -> crate::Result {
    let mut computed = std::mem::take(&mut values.duals.0);
    computed.clear();
    let mut x = DualValues {
        values,
        initialization,
        knowns,
        seed,
        computed,
    };
    let result = eval(&mut x).and_then(|()| read_out(&x, unknowns, out));
    values.duals.0 = x.computed;
    result
}

/// The derivatives of `unknowns` that an evaluation on `x` computed, into `out`.
fn read_out(x: &DualValues, unknowns: &[u32], out: &mut [f64]) -> crate::Result {
    for (o, u) in out.iter_mut().zip(unknowns) {
        match x.computed.iter().rev().find(|(r, _)| r == u) {
            Some((_, d)) => *o = d.eps,
            None => {
                return Err(
                    format!("the model computed no derivative of value reference {u}").into(),
                )
            }
        }
    }
    Ok(())
}

/// One directional derivative by forward-mode automatic differentiation at `values` (in
/// initialization mode or not): `eval` computes the unknowns on [`DualValues`] seeded along
/// `seed` (over `knowns`); `out[i]` becomes the
/// derivative of `unknowns[i]`. An unknown `eval` did not compute is an error.
pub fn forward(
    (values, initialization): (&Values, bool),
    (knowns, seed): (&[u32], &[f64]),
    (unknowns, out): (&[u32], &mut [f64]),
    eval: impl FnOnce(&mut DualValues) -> crate::Result,
) -> crate::Result {
    let mut x = DualValues {
        values,
        initialization,
        knowns,
        seed,
        computed: Vec::new(),
    };
    eval(&mut x)?;
    read_out(&x, unknowns, out)
}
