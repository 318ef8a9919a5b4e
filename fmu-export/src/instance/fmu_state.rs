//! FMU states: snapshots taken and restored (`fmi2GetFMUstate`/`fmi3GetFMUState` and their
//! setters), serialised and deserialised, every state from outside checked like values an
//! importer sets.

use super::*;

impl<M: FmuModel> Instance<M> {
    fn snapshot(&self) -> Snapshot {
        Snapshot {
            guid: self.guid.clone(),
            time: self.time,
            values: self.values.slots().to_vec(),
            internal: self.model.internal_state(),
        }
    }

    pub(crate) fn owns_state(&self, addr: usize) -> bool {
        self.snapshots.contains(&addr)
    }

    /// Registers a new boxed state and returns its address.
    pub(crate) fn adopt_state(&mut self, s: Box<Snapshot>) -> usize {
        let addr = Box::into_raw(s) as usize;
        self.snapshots.insert(addr);
        addr
    }

    /// Unregisters a state; the caller frees it.
    pub(crate) fn release_state(&mut self, addr: usize) -> bool {
        self.snapshots.remove(&addr)
    }

    pub(crate) fn get_state(
        &self,
        existing: Option<&mut Snapshot>,
    ) -> Outcome<Option<Box<Snapshot>>> {
        self.require(Call::Any)?;
        let s = self.snapshot();
        Ok(match existing {
            Some(slot) => {
                *slot = s;
                None
            }
            None => Some(Box::new(s)),
        })
    }

    pub(crate) fn set_state(&mut self, s: &Snapshot) -> Outcome {
        self.require(Call::Any)?;
        if s.guid != self.guid || s.values.len() != self.values.slots().len() {
            return Err(Error::new("FMU state belongs to another FMU"));
        }
        self.check_state(s).map_err(|e| {
            Error::new(format!(
                "refusing the FMU state: {e}; the instance is unchanged"
            ))
        })?;
        let values = Values::from_slots(s.values.clone());
        self.model
            .restore(&values, &s.internal)
            .map_err(|e| Error::new(format!("restoring the FMU state failed: {e}")))?;
        self.values = values;
        self.time = s.time;
        self.dirty = self.mode == InitializationMode;
        self.outputs_stale = !matches!(self.mode, Instantiated | InitializationMode);
        Ok(())
    }

    /// A state from outside (deserialized bytes, or a snapshot the importer kept) is checked
    /// like values an importer sets: finite, within the declared ranges, of the right size.
    fn check_state(&self, s: &Snapshot) -> Result<(), String> {
        if !s.time.is_finite() {
            return Err(format!("its time {}: not finite", s.time));
        }
        for (var, value) in self.model.description().variables().iter().zip(&s.values) {
            if value.base_type() != var.base_type {
                return Err(format!("'{}' has the wrong type", var.name));
            }
            check_number(var, value).map_err(|why| format!("'{}' = {why}", var.name))?;
        }
        let expected = self.model.internal_state().len();
        if s.internal.len() != expected {
            return Err(format!(
                "it has {} internal values, this FMU has {expected}",
                s.internal.len()
            ));
        }
        if let Some(x) = s.internal.iter().find(|x| !x.is_finite()) {
            return Err(format!("an internal value is {x}: not finite"));
        }
        Ok(())
    }

    pub(crate) fn serialize(&self, s: &Snapshot) -> Outcome<Vec<u8>> {
        self.require(Call::Any)?;
        Ok(s.to_bytes())
    }

    pub(crate) fn deserialize(&self, bytes: &[u8]) -> Outcome<Snapshot> {
        self.require(Call::Any)?;
        let s = Snapshot::from_bytes(bytes, &self.guid, self.model.description())
            .map_err(Error::from)?;
        self.check_state(&s)
            .map_err(|e| Error::new(format!("refusing the serialised FMU state: {e}")))?;
        Ok(s)
    }

    /// Addresses of the states still registered (freed with the instance).
    pub(crate) fn take_states(&mut self) -> Vec<usize> {
        self.snapshots.drain().collect()
    }
}
