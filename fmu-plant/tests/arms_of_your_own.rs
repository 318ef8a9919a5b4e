//! Arms of a user's own (`flexarm package --arm`): the shipped examples are valid arms, every
//! bad value of a configuration is refused with the field it names, and what a configuration
//! says about gravity, friction and stops becomes the FMU's start values.

use fmu_plant::config::{ArmConfig, PRESETS};
use fmu_plant::model_description;
use model_description::Value;
use std::path::PathBuf;

fn examples() -> Vec<(PathBuf, ArmConfig)> {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../examples/arms");
    let mut out: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "json"))
        .map(|p| {
            let c = ArmConfig::from_json(&std::fs::read_to_string(&p).unwrap())
                .unwrap_or_else(|e| panic!("{}: {e}", p.display()));
            (p, c)
        })
        .collect();
    out.sort_by(|a, b| a.0.cmp(&b.0));
    out
}

#[test]
fn the_examples_and_presets_are_valid_arms() {
    let ex = examples();
    let names: Vec<_> = ex
        .iter()
        .map(|(_, c)| c.model_identifier.as_str())
        .collect();
    assert_eq!(names, ["KhorramiZhengArm4", "ThreeLinkArm"]);
    for (p, c) in &ex {
        c.check().unwrap_or_else(|e| panic!("{}: {e}", p.display()));
        model_description(c).validate().unwrap();
    }
    for c in ArmConfig::presets() {
        c.check().unwrap();
    }
}

#[test]
fn a_configuration_becomes_the_fmus_start_values() {
    let (_, three) = examples().pop().unwrap();
    let md = model_description(&three);
    let start = |name: &str| {
        md.by_name(name)
            .unwrap_or_else(|| panic!("{name} not declared"))
            .start
            .clone()
    };
    assert_eq!(start("joint[3].torque"), Some(Value::Real(0.0)));
    assert!(md.by_name("joint[4].torque").is_none());
    assert!(md.by_name("link[1].mode[1].q").is_none(), "link 1 is rigid");
    assert!(md.by_name("link[2].mode[2].q").is_some());
    assert!(md.by_name("link[3].mode[2].q").is_none());
    assert_eq!(start("gravity"), Some(Value::Real(9.81)));
    assert_eq!(
        start("gravityDirection"),
        Some(Value::Real(-std::f64::consts::FRAC_PI_2))
    );
    assert_eq!(start("joint[1].viscousFriction"), Some(Value::Real(0.05)));
    assert_eq!(start("joint[1].frictionVelocity"), Some(Value::Real(1e-3)));
    assert_eq!(start("joint[1].limit.enabled"), Some(Value::Boolean(false)));
    assert_eq!(start("joint[2].limit.enabled"), Some(Value::Boolean(true)));
    assert_eq!(start("joint[2].limit.lower"), Some(Value::Real(-0.8)));
    assert_eq!(start("joint[2].limit.restitution"), Some(Value::Real(0.3)));
    assert_eq!(start("joint[3].limit.restitution"), Some(Value::Real(0.5)));
    assert_eq!(start("payload.mass"), Some(Value::Real(0.1)));
    // Its own GUID: another arm is another FMU.
    assert_ne!(
        md.guid(),
        model_description(&ArmConfig::presets()[0]).guid()
    );
}

#[test]
fn bad_configurations_say_which_field() {
    let base = PRESETS[0];
    let with = |extra: &str| base.replacen('{', &format!("{{ {extra},"), 1);
    let cases = [
        (
            with(r#""gravity": {"acceleration": -9.81}"#),
            "variable 'gravity': start value -9.81 outside [0, inf]",
        ),
        (
            with(r#""gravity": {"acceleration": 9.81, "direction": 1e999}"#),
            "",
        ),
        (with(r#""joints": [{}]"#), "2 links need 2 joints"),
        (
            with(r#""joints": [{}, {"viscousFriction": -1}]"#),
            "variable 'joint[2].viscousFriction': start value -1 outside [0, inf]",
        ),
        (
            with(r#""joints": [{"frictionVelocity": 0}, {}]"#),
            "variable 'joint[1].frictionVelocity': start value 0 outside",
        ),
        (
            with(r#""joints": [{}, {"limit": {"lower": 1, "upper": -1}}]"#),
            "joint[2].limit.lower (1) must be below joint[2].limit.upper (-1)",
        ),
        (
            with(r#""joints": [{}, {"limit": {"lower": -1, "upper": 1, "restitution": 2}}]"#),
            "joint[2].limit.restitution must be in [0, 1], got 2",
        ),
        (
            with(r#""joints": [{"stiction": 1}, {}]"#),
            "unknown field `stiction`",
        ),
        (
            base.replacen("\"length\": 0.5", "\"length\": -0.5", 1),
            "link[1].length",
        ),
        (base.replacen("\"mass\": 0.1", "\"mass\": -0.1", 1), "mass"),
        (
            base.replacen("\"stopTime\": ", "\"stopTime\": -", 1),
            "DefaultExperiment needs a finite startTime < stopTime",
        ),
    ];
    for (text, says) in cases {
        let e = match ArmConfig::from_json(&text) {
            Err(e) => e,
            Ok(c) => c.check().expect_err(&text),
        };
        assert!(e.starts_with("invalid arm configuration"), "{e}");
        assert!(e.contains(says), "{says:?} not in {e:?}");
    }
}
