//! Property tests of the resources/arm.json parser and the arm builder: arbitrary text and
//! arbitrary physical values give a configuration, or an error, never a panic.

use fmu_plant::arm::Arm;
use fmu_plant::config::{ArmConfig, PRESETS};
use proptest::prelude::*;

proptest! {
    #![proptest_config(ProptestConfig { cases: 1000, ..ProptestConfig::default() })]

    #[test]
    fn arbitrary_text_never_panics(text in ".{0,400}") {
        let _ = ArmConfig::from_json(&text);
    }

    #[test]
    fn damaged_presets_never_panic(which in 0..PRESETS.len(), at in any::<prop::sample::Index>(), len in 0usize..40, junk in ".{0,20}") {
        let p = PRESETS[which];
        let i = at.index(p.len());
        let end = (i + len).min(p.len());
        if p.is_char_boundary(i) && p.is_char_boundary(end) {
            let text = format!("{}{}{}", &p[..i], junk, &p[end..]);
            if let Ok(c) = ArmConfig::from_json(&text) {
                let _ = Arm::new(&c.params());
            }
        }
    }

    #[test]
    fn arbitrary_physics_builds_or_is_refused(
        length in prop_oneof![Just(0.0), Just(-1.0), Just(f64::NAN), Just(1e300), 1e-3f64..10.0],
        rho in prop_oneof![Just(0.0), Just(f64::INFINITY), Just(1e300), 1e-3f64..10.0],
        ei in prop_oneof![Just(0.0), Just(-1.0), Just(1e300), 1e-3f64..1e4],
        tip in prop_oneof![Just(-0.1), Just(1e300), 0.0f64..1e3],
        modes in 0usize..6,
    ) {
        let mut p = ArmConfig::presets()[0].params();
        p.links[1].length = length;
        p.links[1].mass_per_length = rho;
        p.links[1].ei = ei;
        p.links[1].modes = modes;
        p.payload.mass = tip;
        match Arm::new(&p) {
            Ok(arm) => {
                prop_assert!(length > 0.0 && length.is_finite() && rho.is_finite() && rho > 0.0 && tip >= 0.0);
                for f in arm.frequencies().concat() {
                    prop_assert!(f.is_finite() && f > 0.0);
                }
            }
            Err(e) => prop_assert!(!e.is_empty()),
        }
    }
}
