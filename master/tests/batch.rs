//! A batch runs its cases on FMUs loaded once; a case's result must not depend on the cases
//! run before it, bit for bit. Needs the packaged FMUs (`flexarm package`).

use flexarm_master::batch::{run_batch, Case, Metric};
use flexarm_master::{ParamValue, RunOptions, System};
use std::path::{Path, PathBuf};

fn scenario() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../scenarios/deluca-fig5.ssd")
}

fn case(id: &str, payload: f64, kp2: f64) -> Case {
    Case {
        id: id.into(),
        overrides: vec![
            ("arm.payload.mass".into(), ParamValue::Real(payload)),
            ("controller.joint[2].kp".into(), ParamValue::Real(kp2)),
        ],
    }
}

#[test]
fn a_case_does_not_depend_on_the_cases_before_it() {
    let dir = tempfile::tempdir().expect("temp dir");
    let opts = RunOptions {
        stop: Some(3.0),
        quiet: true,
        ..Default::default()
    };
    let metrics =
        vec![Metric::parse("max_abs(arm.joint[2].angle - reference.joint[2].angle)").unwrap()];
    let target = case("target", 0.05, 0.06);
    // First a batch where other cases (one of them failing) run before the target ...
    let mut sys =
        System::from_file(&scenario()).expect("the scenario loads (run `flexarm package`)");
    let before = vec![
        case("heavy", 0.2, 0.5),
        case("broken", -1.0, 0.04),
        case("light", 0.0, 0.01),
        target.clone(),
    ];
    let after_others = dir.path().join("after-others");
    let s = run_batch(
        &mut sys,
        &opts,
        &before,
        &metrics,
        &dir.path().join("a.csv"),
        Some(&after_others),
    )
    .expect("the batch runs");
    assert_eq!(
        (s.cases, s.failed),
        (4, 1),
        "the failing case is recorded, the batch goes on"
    );
    // ... then the target alone in a fresh system.
    let mut fresh = System::from_file(&scenario()).expect("loads");
    let alone = dir.path().join("alone");
    run_batch(
        &mut fresh,
        &opts,
        &[target],
        &metrics,
        &dir.path().join("b.csv"),
        Some(&alone),
    )
    .expect("runs");
    let a = std::fs::read(after_others.join("target.csv")).expect("trajectory");
    let b = std::fs::read(alone.join("target.csv")).expect("trajectory");
    assert!(a.len() > 1000);
    assert_eq!(a, b, "the target's trajectory differs after other cases");
    // And the metric rows agree too.
    let row = |p: &Path| {
        std::fs::read_to_string(p)
            .unwrap()
            .lines()
            .find(|l| l.starts_with("target,"))
            .unwrap()
            .to_string()
    };
    assert_eq!(
        row(&dir.path().join("a.csv")),
        row(&dir.path().join("b.csv"))
    );
}

/// A failed case's message carries its own run's log lines only: the same message as when it
/// runs alone, not the validity warnings an earlier case logged under the same instance name.
#[test]
fn a_failed_cases_message_holds_only_its_own_log() {
    let dir = tempfile::tempdir().expect("temp dir");
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../scenarios/khorrami-fig3-inner.ssd");
    let opts = RunOptions {
        stop: Some(1.0),
        quiet: true,
        ..Default::default()
    };
    let metrics = vec![Metric::parse("max_abs(arm.joint[2].angle)").unwrap()];
    let ok = Case {
        id: "ok".into(),
        overrides: vec![],
    };
    // A forearm this soft deflects past its length (an error) after its validity warnings.
    let soft = Case {
        id: "soft".into(),
        overrides: vec![("arm.link[2].EI".into(), ParamValue::Real(0.02))],
    };
    let message = |cases: &[Case], file: &str| {
        let mut sys = System::from_file(&path).expect("the scenario loads (run `flexarm package`)");
        let out = dir.path().join(file);
        run_batch(&mut sys, &opts, cases, &metrics, &out, None).expect("the batch runs");
        let text = std::fs::read_to_string(&out).unwrap();
        let row = text.lines().find(|l| l.starts_with("soft,")).unwrap();
        row.to_string()
    };
    let after_ok = message(&[ok, soft.clone()], "a.csv");
    let alone = message(&[soft], "b.csv");
    assert!(after_ok.contains("error"), "{after_ok}");
    assert!(
        after_ok.contains("deflects"),
        "the case's own log: {after_ok}"
    );
    assert_eq!(after_ok, alone, "the message carries an earlier case's log");
}
