//! Property tests of FMU-state deserialisation: whatever the bytes, `Snapshot::from_bytes`
//! returns an error or a snapshot, never panics, and accepts a valid encoding only intact.

use fmu_export::{Snapshot, Value};
use model_description::{ModelDescription, ScalarVariable};
use proptest::prelude::*;

const GUID: &str = "{g}";

fn md() -> ModelDescription {
    let mut md = ModelDescription::new("T", "T", "test");
    md.add(ScalarVariable::real("x", "").state_output(1.0));
    md.add(ScalarVariable::real("v", "").state_output(0.0));
    md.add(ScalarVariable::integer("n", "").fixed(Value::Integer(3)));
    md.add(ScalarVariable::boolean("b", "").fixed(Value::Boolean(true)));
    md
}

fn snapshot(x: f64, v: f64, n: i32, b: bool, internal: Vec<f64>) -> Snapshot {
    Snapshot {
        guid: GUID.into(),
        time: 0.5,
        values: vec![
            Value::Real(x),
            Value::Real(v),
            Value::Integer(n),
            Value::Boolean(b),
        ],
        internal,
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 2000, ..ProptestConfig::default() })]

    #[test]
    fn arbitrary_bytes_never_panic(bytes in proptest::collection::vec(any::<u8>(), 0..512)) {
        let _ = Snapshot::from_bytes(&bytes, GUID, &md());
    }

    #[test]
    fn valid_states_round_trip_and_any_damage_is_refused(
        x in any::<f64>(), v in -1e6f64..1e6, n in any::<i32>(), b in any::<bool>(),
        internal in proptest::collection::vec(any::<f64>(), 0..8),
        at in any::<prop::sample::Index>(), flip in 1u8..=255,
    ) {
        let s = snapshot(x, v, n, b, internal);
        let bytes = s.to_bytes();
        let back = Snapshot::from_bytes(&bytes, GUID, &md()).unwrap();
        prop_assert_eq!(back.to_bytes(), bytes.clone());
        let mut bad = bytes.clone();
        let i = at.index(bad.len());
        bad[i] ^= flip;
        prop_assert!(Snapshot::from_bytes(&bad, GUID, &md()).is_err());
        prop_assert!(Snapshot::from_bytes(&bytes[..i], GUID, &md()).is_err());
    }
}
