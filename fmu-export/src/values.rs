//! The current value of every variable, indexed by value reference.

use model_description::{ModelDescription, Value};

/// Values of all variables of one instance. Value references are dense indices (see
/// `ModelDescription::add`), so lookup is O(1).
#[derive(Clone, Debug, PartialEq)]
pub struct Values {
    slots: Vec<Value>,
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
        }
    }

    pub(crate) fn from_slots(slots: Vec<Value>) -> Self {
        Values { slots }
    }

    pub fn slots(&self) -> &[Value] {
        &self.slots
    }

    pub(crate) fn slot_mut(&mut self, vr: u32) -> Option<&mut Value> {
        self.slots.get_mut(vr as usize)
    }

    pub(crate) fn slot(&self, vr: u32) -> Option<&Value> {
        self.slots.get(vr as usize)
    }

    /// The Real value of `vr`. A wrong reference is a bug in the model, not in the importer's
    /// input (the ABI has already checked those): it panics, and the ABI reports fmi2Error.
    pub fn real(&self, vr: u32) -> f64 {
        match self.slots[vr as usize] {
            Value::Real(x) => x,
            ref other => panic!("value reference {vr} is not Real but {other:?}"),
        }
    }

    pub fn set_real(&mut self, vr: u32, x: f64) {
        match &mut self.slots[vr as usize] {
            Value::Real(r) => *r = x,
            other => panic!("value reference {vr} is not Real but {other:?}"),
        }
    }

    pub fn integer(&self, vr: u32) -> i32 {
        match self.slots[vr as usize] {
            Value::Integer(i) => i,
            ref other => panic!("value reference {vr} is not Integer but {other:?}"),
        }
    }

    pub fn boolean(&self, vr: u32) -> bool {
        match self.slots[vr as usize] {
            Value::Boolean(b) => b,
            ref other => panic!("value reference {vr} is not Boolean but {other:?}"),
        }
    }
}
