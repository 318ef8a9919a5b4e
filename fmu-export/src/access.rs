//! The variable table packed for the checks every get and set makes: type, in which phases
//! a variable may be set, and its bounds, per value reference. Built once per instance from
//! the same table as the detailed checks (`ScalarVariable::settable`, `check_number`), which
//! still produce the error message when this says no.

use model_description::{BaseType, ModelDescription, SetPhase, Value};

const PHASES: [SetPhase; 4] = [
    SetPhase::Instantiated,
    SetPhase::Initialization,
    SetPhase::Stepping,
    SetPhase::ContinuousTime,
];

/// The bit of `phase` in [`Access`]'s mask (computed once per call, not per value).
pub(crate) fn bit(phase: SetPhase) -> u8 {
    1 << PHASES.iter().position(|p| *p == phase).unwrap_or(0)
}

#[derive(Clone, Copy, Debug)]
pub(crate) struct Access {
    pub base_type: BaseType,
    /// Bit `k` set: settable in `PHASES[k]`.
    settable: u8,
    /// `-inf` / `+inf` where the table has no bound.
    min: f64,
    max: f64,
}

impl Access {
    pub fn table(md: &ModelDescription) -> Vec<Access> {
        md.variables()
            .iter()
            .map(|v| Access {
                base_type: v.base_type,
                settable: PHASES
                    .iter()
                    .filter(|p| v.settable(**p).is_ok())
                    .map(|p| bit(*p))
                    .fold(0, |a, b| a | b),
                min: v.min.unwrap_or(f64::NEG_INFINITY),
                max: v.max.unwrap_or(f64::INFINITY),
            })
            .collect()
    }

    /// Whether `value` may be set in the phase whose [`bit`] is `phase`: right type,
    /// settable then, finite and within the bounds (the conditions of the detailed checks,
    /// in one place each way).
    #[inline]
    pub fn admits(&self, value: &Value, phase: u8) -> bool {
        match value {
            Value::Real(x) => self.admits_number(*x, BaseType::Real, phase),
            Value::Integer(i) => self.admits_number(f64::from(*i), BaseType::Integer, phase),
            _ => self.settable & phase != 0 && value.base_type() == self.base_type,
        }
    }

    /// [`Access::admits`] for a Real value, without building a [`Value`].
    #[inline]
    pub fn admits_real(&self, x: f64, phase: u8) -> bool {
        self.admits_number(x, BaseType::Real, phase)
    }

    #[inline]
    fn admits_number(&self, x: f64, ty: BaseType, phase: u8) -> bool {
        self.settable & phase != 0
            && self.base_type == ty
            && x.is_finite()
            && x >= self.min
            && x <= self.max
    }
}
