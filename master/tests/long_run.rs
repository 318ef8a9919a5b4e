//! A long run: 10^6 communication steps of the De Luca closed loop (Fig. 4) through the master,
//! with the resident memory measured after a short run and after the long one. Leaking even a
//! few bytes per step would show as megabytes. Needs the packaged FMUs (`flexarm package`).

use flexarm_master::{RunOptions, System};
use std::path::Path;

fn resident_kib() -> u64 {
    let status = std::fs::read_to_string("/proc/self/status").expect("Linux /proc");
    status
        .lines()
        .find_map(|l| l.strip_prefix("VmRSS:"))
        .and_then(|v| v.split_whitespace().next())
        .and_then(|v| v.parse().ok())
        .expect("VmRSS in /proc/self/status")
}

fn run(steps: usize) -> f64 {
    let scenario = Path::new(env!("CARGO_MANIFEST_DIR")).join("../scenarios/deluca-fig4.ssd");
    let mut sys =
        System::from_file(&scenario).expect("the scenario loads (run `flexarm package` first)");
    let stop = steps as f64 * 1e-3;
    let opts = RunOptions {
        stop: Some(stop),
        step: Some(1e-3),
        output_interval: Some(stop / 10.0),
        outputs: Some(vec!["arm.joint[2].angle".into()]),
        quiet: true,
        ..Default::default()
    };
    let r = sys.run(&opts).expect("the loop runs");
    *r.rows.last().expect("rows").last().expect("a column")
}

#[test]
fn a_million_steps_do_not_grow_memory() {
    run(10_000);
    let before = resident_kib();
    let last = run(1_000_000);
    let after = resident_kib();
    println!("resident memory: {before} KiB after 1e4 steps, {after} KiB after 1e6 steps");
    assert!(last.is_finite());
    // Joint 2's reference ends at 45 deg; after 1000 s the arm is there.
    assert!(
        (last - std::f64::consts::FRAC_PI_4).abs() < 1e-6,
        "joint 2 at {last}"
    );
    assert!(
        after <= before + 1024,
        "memory grew by {} KiB over 1e6 steps",
        after.saturating_sub(before)
    );
}
