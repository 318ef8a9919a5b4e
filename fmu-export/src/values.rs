//! The current value of every variable, indexed by value reference.

use model_description::{ModelDescription, Value};

/// Values of all variables of one instance. Value references are dense indices (see
/// `ModelDescription::add`), so lookup is O(1).
#[derive(Clone, Debug, PartialEq)]
pub struct Values {
    slots: Vec<Value>,
    /// Where the directional derivatives keep their dual numbers between calls.
    pub(crate) duals: DualScratch,
}

/// Storage the default directional derivative reuses, so that its calls allocate nothing. Not
/// a value: every two are equal, a clone is empty.
#[derive(Default)]
pub(crate) struct DualScratch(pub(crate) Vec<(u32, crate::derivatives::Dual64)>);

impl Clone for DualScratch {
    fn clone(&self) -> Self {
        DualScratch::default()
    }
}

impl PartialEq for DualScratch {
    fn eq(&self, _: &Self) -> bool {
        true
    }
}

impl std::fmt::Debug for DualScratch {
    fn fmt(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        f.write_str("DualScratch")
    }
}

impl Values {
    /// Start values from the table (zero where a variable has none).
    pub fn from_start(md: &ModelDescription) -> Self {
        Values {
            slots: md
                .variables()
                .iter()
                .map(|v| v.start.clone().unwrap_or_else(|| Value::zero(v.base_type)))
                .collect(),
            duals: DualScratch::default(),
        }
    }

    pub(crate) fn from_slots(slots: Vec<Value>) -> Self {
        Values {
            slots,
            duals: DualScratch::default(),
        }
    }

    pub fn slots(&self) -> &[Value] {
        &self.slots
    }

    #[inline]
    pub(crate) fn slot_mut(&mut self, vr: u32) -> Option<&mut Value> {
        self.slots.get_mut(vr as usize)
    }

    #[inline]
    pub(crate) fn slot(&self, vr: u32) -> Option<&Value> {
        self.slots.get(vr as usize)
    }

    /// The Real value of `vr`. A wrong reference is a bug in the model, not in the importer's
    /// input (the ABI has already checked those): it panics, and the ABI reports fmi2Error.
    // `#[inline]`: models in other crates read and write their variables through these on
    // every step; without it each access is a call into this crate (callgrind).
    #[inline]
    pub fn real(&self, vr: u32) -> f64 {
        match self.slots[vr as usize] {
            Value::Real(x) => x,
            ref other => wrong_type(vr, "Real", other),
        }
    }

    #[inline]
    pub fn set_real(&mut self, vr: u32, x: f64) {
        match &mut self.slots[vr as usize] {
            Value::Real(r) => *r = x,
            other => wrong_type(vr, "Real", other),
        }
    }

    #[inline]
    pub fn integer(&self, vr: u32) -> i32 {
        match self.slots[vr as usize] {
            Value::Integer(i) => i,
            ref other => wrong_type(vr, "Integer", other),
        }
    }

    #[inline]
    pub fn boolean(&self, vr: u32) -> bool {
        match self.slots[vr as usize] {
            Value::Boolean(b) => b,
            ref other => wrong_type(vr, "Boolean", other),
        }
    }

    /// Sets a Boolean (a model's discrete state; tests setting parameters).
    pub fn set_boolean(&mut self, vr: u32, b: bool) {
        match &mut self.slots[vr as usize] {
            Value::Boolean(x) => *x = b,
            other => wrong_type(vr, "Boolean", other),
        }
    }
}

/// Out of line, so that the accessors above stay a compare and a load.
#[cold]
#[inline(never)]
fn wrong_type(vr: u32, want: &str, other: &Value) -> ! {
    panic!("value reference {vr} is not {want} but {other:?}")
}
