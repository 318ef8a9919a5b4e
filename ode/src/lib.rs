//! ODE integrators for `dy/dt = f(t, y)` over one interval, as the arm FMUs use inside a
//! Co-Simulation step, the inversion feedforward controller for its nominal deflections, and
//! the master for a system under continuous coupling:
//!
//! - [`Method::Rk4`]: classical RK4 with a fixed number of sub-steps (the papers' integrator);
//! - [`Method::Dopri5`]: Dormand-Prince 5(4) with error control (non-stiff, tight tolerances);
//! - [`Method::Rosenbrock`]: the L-stable ROS2 (stiff: steps follow accuracy, not stiffness);
//! - [`Method::Rodas3`]: the third-order L-stable RODAS3 (stiff, tight tolerances).
//!
//! The Rosenbrock methods use the model's exact Jacobian when its [`Rhs`] offers one.
//!
//! Errors are typed ([`Error`]) and name no caller's variables: a caller (an FMU, the master)
//! adds what its user knows the settings by.

#![forbid(unsafe_code)]

mod counted;
mod dopri5;
pub mod events;
mod rk4;
mod rosenbrock;

pub use counted::Counted;

use nalgebra::{DMatrix, DVector};
use std::fmt;

/// Which integrator advances the state.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Method {
    /// Classical RK4, sub-steps of at most `max_step`.
    Rk4,
    /// Dormand-Prince 5(4), steps of at most `max_step`, local error below `tolerance`.
    Dopri5,
    /// The L-stable 2-stage Rosenbrock method ROS2 (Verwer et al. 1999) with the model's
    /// Jacobian (or a finite-difference one) and an embedded first-order error estimate: its
    /// step follows the accuracy asked for, not the highest eigenvalue.
    Rosenbrock,
    /// RODAS3 (Sandu et al. 1997): a 4-stage, third-order, stiffly accurate L-stable
    /// Rosenbrock method with an embedded second-order estimate, for tight tolerances on
    /// stiff models (fewer steps than ROS2 where ROS2's second order is the limit).
    Rodas3,
}

/// An integrator and its settings.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Solver {
    pub method: Method,
    /// The largest step (RK4: the sub-step).
    pub max_step: f64,
    /// Relative and absolute local error tolerance of the adaptive methods.
    pub tolerance: f64,
}

impl Solver {
    pub const fn new(method: Method, max_step: f64, tolerance: f64) -> Self {
        Solver {
            method,
            max_step,
            tolerance,
        }
    }
}

/// One call may take at most this many steps: a huge interval is refused instead of hanging
/// the caller.
pub const MAX_STEPS_PER_CALL: usize = 10_000_000;

/// Relative slack when counting sub-steps: an interval that exceeds a whole number of
/// `max_step` by rounding only (importers that keep time in integer nanoseconds pass 1 ms as
/// 0.0010000000000000009) takes that whole number of sub-steps, not one more.
pub const SUBSTEP_SLACK: f64 = 1e-9;

/// The number of sub-steps of at most `max_step` (up to [`SUBSTEP_SLACK`]) that cover `h`:
/// at least 1, and independent of the last few bits of `h` and `max_step`.
pub fn substeps(h: f64, max_step: f64) -> f64 {
    let ratio = h / max_step;
    let whole = ratio.round();
    if (ratio - whole).abs() <= SUBSTEP_SLACK * whole.max(1.0) {
        whole.max(1.0)
    } else {
        ratio.ceil().max(1.0)
    }
}

/// `dy/dt = f(t, y)`, written into `dy` (no allocation per evaluation); an error aborts the
/// integration and comes back as [`Error::Rhs`].
pub trait Rhs {
    type Error;
    fn eval(&mut self, t: f64, y: &DVector<f64>, dy: &mut DVector<f64>) -> Result<(), Self::Error>;

    /// The Jacobian `df/dy` at `(t, y)` into `jac`, for the Rosenbrock methods: `None` (the
    /// default) when the right-hand side has none, and they take forward differences (one
    /// evaluation per state). A model with exact derivatives returns `Some`.
    fn jacobian(
        &mut self,
        _t: f64,
        _y: &DVector<f64>,
        _jac: &mut DMatrix<f64>,
    ) -> Option<Result<(), Self::Error>> {
        None
    }

    /// Whether `f` does not depend on `t` (the Rosenbrock methods then skip `df/dt`, one
    /// evaluation per step). The default assumes it may.
    fn autonomous(&self) -> bool {
        false
    }
}

/// Why an integration failed. `E` is the right-hand side's own error.
#[derive(Debug, Clone, PartialEq)]
pub enum Error<E> {
    /// `max_step` is not finite and positive.
    MaxStep(f64),
    /// `tolerance` is not finite and positive (adaptive methods).
    Tolerance(f64),
    /// A fixed-step interval needs more than [`MAX_STEPS_PER_CALL`] sub-steps.
    TooManySubsteps { h: f64, needed: f64, max_step: f64 },
    /// An adaptive method took [`MAX_STEPS_PER_CALL`] steps and has not reached the end.
    StepLimit { method: Method, t: f64 },
    /// The state (or its error estimate) became NaN or infinite.
    NonFinite { t: f64, state: Vec<f64> },
    /// The adaptive step fell below rounding size: stiff beyond the method, or diverging.
    StepTooSmall { method: Method, t: f64, dt: f64 },
    /// The Rosenbrock matrix `I - gamma h J` is singular.
    Singular { t: f64 },
    /// The right-hand side failed.
    Rhs(E),
}

impl<E> From<E> for Error<E> {
    fn from(e: E) -> Self {
        Error::Rhs(e)
    }
}

impl fmt::Display for Method {
    fn fmt(&self, f: &mut fmt::Formatter) -> fmt::Result {
        f.write_str(match self {
            Method::Rk4 => "RK4",
            Method::Dopri5 => "Dormand-Prince",
            Method::Rosenbrock => "Rosenbrock",
            Method::Rodas3 => "RODAS3",
        })
    }
}

impl<E: fmt::Display> fmt::Display for Error<E> {
    fn fmt(&self, f: &mut fmt::Formatter) -> fmt::Result {
        match self {
            Error::MaxStep(v) => write!(f, "the maximum step must be > 0, got {v}"),
            Error::Tolerance(v) => write!(f, "the tolerance must be > 0, got {v}"),
            Error::TooManySubsteps {
                h,
                needed,
                max_step,
            } => write!(
                f,
                "a step of {h} s needs {needed:.0} integrator steps of at most {max_step} s, \
                 more than the {MAX_STEPS_PER_CALL} allowed per call"
            ),
            Error::StepLimit { method, t } => write!(
                f,
                "the {method} solver needed more than {MAX_STEPS_PER_CALL} steps in one call \
                 (t = {t})"
            ),
            Error::NonFinite { t, state } => {
                write!(f, "the state became non-finite at t = {t}: {state:?}")
            }
            Error::StepTooSmall { method, t, dt } => write!(
                f,
                "the {method} step fell below {dt:e} s at t = {t}: the model is too stiff or \
                 diverging"
            ),
            Error::Singular { t } => write!(f, "I - gamma h J is singular at t = {t}"),
            Error::Rhs(e) => e.fmt(f),
        }
    }
}

impl<E: fmt::Debug + fmt::Display> std::error::Error for Error<E> {}

fn check_finite<E>(t: f64, y: &DVector<f64>) -> Result<(), Error<E>> {
    if y.as_slice().iter().all(|v| v.is_finite()) {
        Ok(())
    } else {
        Err(Error::NonFinite {
            t,
            state: y.as_slice().to_vec(),
        })
    }
}

/// Stage vectors an integrator reuses from one call to the next, so that a step allocates
/// nothing (a caller keeps one; [`integrate`] makes a fresh one).
#[derive(Clone, Debug, Default)]
pub struct Scratch {
    vectors: Vec<DVector<f64>>,
}

impl Scratch {
    /// `count` vectors of length `m` (contents unspecified).
    fn take(&mut self, count: usize, m: usize) -> &mut [DVector<f64>] {
        if self.vectors.len() < count || self.vectors.iter().any(|v| v.len() != m) {
            self.vectors = (0..count.max(self.vectors.len()))
                .map(|_| DVector::zeros(m))
                .collect();
        }
        &mut self.vectors[..count]
    }
}

/// Advances `y` from `t0` to `t0 + h`. Returns the number of steps taken.
pub fn integrate<F: Rhs>(
    f: &mut F,
    y: &mut DVector<f64>,
    t0: f64,
    h: f64,
    s: &Solver,
) -> Result<usize, Error<F::Error>> {
    integrate_with(f, y, t0, h, s, &mut Scratch::default())
}

/// [`integrate`] with the stage vectors kept in `scratch`.
pub fn integrate_with<F: Rhs>(
    f: &mut F,
    y: &mut DVector<f64>,
    t0: f64,
    h: f64,
    s: &Solver,
    scratch: &mut Scratch,
) -> Result<usize, Error<F::Error>> {
    if !(s.max_step.is_finite() && s.max_step > 0.0) {
        return Err(Error::MaxStep(s.max_step));
    }
    let needed = substeps(h, s.max_step);
    if needed > MAX_STEPS_PER_CALL as f64 {
        return Err(Error::TooManySubsteps {
            h,
            needed,
            max_step: s.max_step,
        });
    }
    match s.method {
        Method::Rk4 => rk4::rk4(f, y, (t0, h), needed as usize, scratch),
        Method::Dopri5 => dopri5::dopri5(f, y, (t0, h), s, scratch),
        Method::Rosenbrock | Method::Rodas3 => rosenbrock::rosenbrock(f, y, (t0, h), s),
    }
}

/// The adaptive methods' tolerance, checked.
fn tolerance<E>(s: &Solver) -> Result<f64, Error<E>> {
    if s.tolerance.is_finite() && s.tolerance > 0.0 {
        Ok(s.tolerance)
    } else {
        Err(Error::Tolerance(s.tolerance))
    }
}

/// The error scale of one component: the tolerance, absolute and relative to the larger of
/// the old and the new value.
fn scale(tol: f64, old: f64, new: f64) -> f64 {
    tol + tol * old.abs().max(new.abs())
}

/// The RMS of the scaled error over `m` components (its sum of squares given); 0 for a
/// system without states, whose step is never refused.
fn rms(sum_of_squares: f64, m: usize) -> f64 {
    if m == 0 {
        0.0
    } else {
        (sum_of_squares / m as f64).sqrt()
    }
}

#[cfg(test)]
mod tests;
