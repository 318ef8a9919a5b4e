//! `flexarm bench`: how fast the FMUs and the master are, every number measured in this run
//! beside its baseline (docs/performance.md). `--short` runs everything once, briefly, so that
//! CI keeps the harness working; it asserts nothing about time.

use crate::checkout::workspace_root;
use flexarm_master::fmu::Fmu;
use flexarm_master::SystemDescription;
use flexarm_master::{RunOptions, System};
use fmu_controller::config::Profile;
use fmu_controller::trajectory::shape;
use fmu_plant::arm::{Arm, ArmParams, ArmRhs, Body, LinkParams, ModeShapes, Workspace};
use fmu_plant::config::ArmConfig;
use nalgebra::DVector;
use ode::{integrate, integrate_with, Counted, Method, Rhs, Scratch, Solver};
use std::time::Instant;

mod peers;

/// Median and spread (min, max) of repeated measurements, in seconds.
#[derive(Clone, Copy, Debug)]
pub struct Timing {
    pub median: f64,
    pub min: f64,
    pub max: f64,
}

impl Timing {
    /// The same timing per one of `n` repetitions.
    fn per(self, n: f64) -> Timing {
        Timing {
            median: self.median / n,
            min: self.min / n,
            max: self.max / n,
        }
    }
}

fn measure(repeats: usize, mut f: impl FnMut()) -> Timing {
    timings(
        (0..repeats)
            .map(|_| {
                let s = Instant::now();
                f();
                s.elapsed().as_secs_f64()
            })
            .collect(),
    )
}

fn timings(mut t: Vec<f64>) -> Timing {
    t.sort_by(f64::total_cmp);
    Timing {
        median: t[t.len() / 2],
        min: t[0],
        max: t[t.len() - 1],
    }
}

fn fmt(t: Timing, per: f64, unit: &str, scale: f64) -> String {
    format!(
        "{:.3} {unit} (min {:.3}, max {:.3})",
        t.median / per * scale,
        t.min / per * scale,
        t.max / per * scale
    )
}

fn preset(name: &str) -> ArmParams {
    ArmConfig::preset(name).expect("shipped").params()
}

/// The De Luca loop of Eq. 41 with inversion feedback (Eq. 40 gains), written as one Rust
/// program without FMI: the same algorithm as the co-simulation (torque computed from the
/// state at each 1 ms point and held, plant integrated by RK4 over the step). Returns the
/// joint angles at the end. Never inlined, so that a profiler can count it apart
/// (`valgrind --tool=callgrind --toggle-collect='*monolithic_deluca*'`).
#[inline(never)]
pub fn monolithic_deluca(stop: f64, h: f64) -> Vec<f64> {
    let arm = Arm::new(&preset("DeLucaSicilianoArm")).expect("shipped arm");
    let nominal = Arm::new(&preset("DeLucaSicilianoArm")).expect("shipped arm");
    let mut nws = Workspace::new(&nominal);
    let n = arm.ndof();
    let (kp, kd) = ([1.0, 4.0], [2.0, 4.0]);
    let end = std::f64::consts::FRAC_PI_4;
    let mut y = DVector::zeros(2 * n);
    let mut ws = Workspace::new(&arm);
    let solver = Solver::new(Method::Rk4, 1e-3, 1e-6);
    let steps = (stop / h).round() as usize;
    // The same allocation-free calls as the FMUs make.
    let mut scratch = Scratch::default();
    let (mut a, mut u) = ([0.0; 2], [0.0; 2]);
    for k in 0..steps {
        let t = k as f64 * h;
        let (s, ds, dds) = shape(Profile::Cycloidal, t / 8.0);
        let (r, rd, rdd) = (end * s, end * ds / 8.0, end * dds / 64.0);
        let (q, qd) = y.as_slice().split_at(n);
        for j in 0..2 {
            a[j] = rdd + kd[j] * (rd - qd[j]) + kp[j] * (r - q[j]);
        }
        nominal
            .inversion_torque(q, qd, &a, &mut nws, &mut u)
            .expect("inversion");
        let mut plant = ArmRhs::new(&arm, &mut ws, &u);
        integrate_with(&mut plant, &mut y, t, h, &solver, &mut scratch).expect("integration");
    }
    vec![y[0], y[1]]
}

/// Least-squares slope of log(y) against log(x).
fn slope(points: &[(f64, f64)]) -> f64 {
    let m = points.len() as f64;
    let (sx, sy) = points
        .iter()
        .fold((0.0, 0.0), |(a, b), (x, y)| (a + x.ln(), b + y.ln()));
    let (sxx, sxy) = points.iter().fold((0.0, 0.0), |(a, b), (x, y)| {
        (a + x.ln() * x.ln(), b + x.ln() * y.ln())
    });
    (m * sxy - sx * sy) / (m * sxx - sx * sx)
}

fn growth_arm(links: usize, modes: usize) -> ArmParams {
    let link = LinkParams {
        length: 0.5,
        mass_per_length: 0.2,
        ei: 1.0,
        modes,
        shapes: ModeShapes::ClampedMass,
        damping_factor: 0.1,
        geometric_stiffening: false,
    };
    ArmParams {
        links: vec![link; links],
        hubs: (0..links)
            .map(|i| Body {
                mass: if i == 0 { 0.0 } else { 1.0 },
                inertia: 0.1,
            })
            .collect(),
        payload: Body {
            mass: 0.1,
            inertia: 0.0005,
        },
        gravity: [0.0, 0.0],
    }
}

/// The bench's settings for every section.
struct Bench {
    short: bool,
    reps: usize,
    root: std::path::PathBuf,
}

pub fn run(short: bool, only: &[u8], loop_stop: Option<f64>) -> Result<(), String> {
    let section = |k: u8| only.is_empty() || only.contains(&k);
    let b = Bench {
        short,
        reps: if short { 1 } else { 15 },
        root: workspace_root(),
    };
    println!(
        "flexarm bench ({}), {} cores",
        if short { "short" } else { "full" },
        std::thread::available_parallelism()
            .map(|n| n.get())
            .unwrap_or(1)
    );
    if section(1) {
        right_hand_side(&b)?;
    }
    if section(2) {
        do_steps(&b)?;
    }
    if section(3) {
        closed_loop(&b, loop_stop)?;
    }
    if section(4) {
        cost_growth(&b)?;
    }
    if section(5) {
        large_systems(&b)?;
    }
    if section(6) {
        stiff_integrators(&b)?;
    }
    if section(7) {
        peers::export_layer(&b)?;
    }
    Ok(())
}

/// Section 6: what each adaptive method costs to reach 1e-8 (max error of the state after 1
/// simulated second, against Dormand-Prince at 1e-13) on the 2-link x 8-mode arm of section
/// 4 driven by a torque: for each method the loosest tolerance of 1e-5 ... 1e-12 that gets
/// there, its steps, right-hand-side evaluations (the exact Jacobian's dual-number passes
/// counted apart) and time.
fn stiff_integrators(b: &Bench) -> Result<(), String> {
    let short = b.short;
    let sim = if short { 0.05 } else { 1.0 };
    println!("\n6. adaptive integrators to 1e-8 on the 2-link x 8-mode arm ({sim} simulated s)");
    let arm = Arm::new(&growth_arm(2, 8))?;
    let n = 2 * arm.ndof();
    let u = [0.01, 0.0];
    let run = |method: Method,
               exact: bool,
               tolerance: f64|
     -> Result<(DVector<f64>, usize, usize), String> {
        let mut ws = Workspace::new(&arm);
        let rhs = ArmRhs::new(&arm, &mut ws, &u);
        let mut c = Counted::new(rhs, exact);
        let mut y = DVector::zeros(n);
        let s = Solver::new(method, 0.01, tolerance);
        let steps = integrate(&mut c, &mut y, 0.0, sim, &s).map_err(|e| e.to_string())?;
        Ok((y, steps, c.evals))
    };
    let (reference, _, _) = run(Method::Dopri5, false, 1e-13)?;
    println!(
        "  {:<24} {:>9} {:>8} {:>11} {:>10} {:>13} {:>10}",
        "method", "tolerance", "steps", "f evals", "J passes", "per sim. s", "error"
    );
    let target = 1e-8;
    let mut costs = Vec::new();
    for (label, method, exact) in [
        ("Dormand-Prince 5(4)", Method::Dopri5, false),
        ("ROS2, difference J", Method::Rosenbrock, false),
        ("ROS2, exact J", Method::Rosenbrock, true),
        ("RODAS3, difference J", Method::Rodas3, false),
        ("RODAS3, exact J", Method::Rodas3, true),
    ] {
        let mut chosen = None;
        for k in 5..=12 {
            let tol = 10f64.powi(-k);
            let (y, steps, evals) = run(method, exact, tol)?;
            let err = (&y - &reference).amax();
            if err <= target || k == 12 {
                chosen = Some((tol, steps, evals, err));
                break;
            }
        }
        let (tol, steps, evals, err) = chosen.expect("the loop ends with a choice");
        let timing = measure(if short { 1 } else { 5 }, || {
            run(method, exact, tol).expect("integration");
        });
        // The exact Jacobian: one dual-number pass per state per step.
        let passes = if exact { steps * n } else { 0 };
        println!(
            "  {label:<24} {tol:>9.0e} {steps:>8} {evals:>11} {passes:>10} {:>10.2} ms {err:>10.1e}",
            timing.median / sim * 1e3
        );
        costs.push((label, timing.median, err <= target));
    }
    let dp = costs[0].1;
    for (label, t, ok) in &costs[1..] {
        println!(
            "  {label}: {:.2}x Dormand-Prince's time{}",
            t / dp,
            if *ok { "" } else { " (did not reach 1e-8)" }
        );
    }
    Ok(())
}

/// Section 5, building a system of many components: a chain, each one's feedthrough output into the
/// next one's input (the evaluation order is the whole chain), and the same number
/// unconnected. Our JointPD (its instantiation included) and a C FMU that costs next to nothing
/// to instantiate (what is left is the master's). Time grows with the size, not its square.
fn large_systems(b: &Bench) -> Result<(), String> {
    let sizes: &[usize] = if b.short {
        &[200, 2_000]
    } else {
        &[2_000, 20_000]
    };
    println!("\n5. building a system (load, instantiate, wire, order) of N components");
    let dir = flexarm_master::temp::TempDir::new("flexarm-bench-")?;
    let mut fmus = vec![(
        "JointPD",
        b.root.join("target").join("fmus").join("JointPD.fmu"),
        ("joint[1].torque", "joint[1].angle"),
    )];
    match peers::c_fmu(&b.root, dir.path(), "Integrator", "integrator.c") {
        Ok(p) => fmus.push(("C Integrator", p, ("z", "u"))),
        Err(e) => println!("  (the C FMU is left out: {e})"),
    }
    for (label, fmu, (out, input)) in &fmus {
        for &n in sizes {
            for chained in [true, false] {
                let mut desc = SystemDescription {
                    name: "chain".into(),
                    description: String::new(),
                    components: Vec::new(),
                    connections: Vec::new(),
                    settings: Default::default(),
                    parameter_files: Vec::new(),
                };
                for k in 0..n {
                    desc.components.push(flexarm_master::ssd::Component {
                        name: format!("c{k}"),
                        source: fmu.to_string_lossy().into_owned(),
                        connectors: Vec::new(),
                        parameters: Vec::new(),
                    });
                    if chained && k > 0 {
                        desc.connections.push(flexarm_master::ssd::Connection {
                            start_element: format!("c{}", k - 1),
                            start_connector: out.to_string(),
                            end_element: format!("c{k}"),
                            end_connector: input.to_string(),
                        });
                    }
                }
                let timing = measure(if b.short { 1 } else { 3 }, || {
                    let sys = System::build(&desc, dir.path()).expect("the system builds");
                    std::hint::black_box(&sys);
                });
                println!(
                    "  {label:<13} {n:>6} components, {:<11} {}",
                    if chained { "chained" } else { "unconnected" },
                    fmt(timing, 1.0, "s", 1.0)
                );
            }
        }
    }
    Ok(())
}

/// 1. The plant's right-hand side and one RK4 step.
fn right_hand_side(b: &Bench) -> Result<(), String> {
    let (short, reps) = (b.short, b.reps);
    // 1. Plant right-hand side and one RK4 step.
    println!(
        "\n1. plant right-hand side and one RK4 step (1 ms), without and with geometric stiffening"
    );
    let mut plain_rhs = 0.0;
    for (name, stiffened) in [
        ("DeLucaSicilianoArm", false),
        ("DeLucaSicilianoArm", true),
        ("KhorramiZhengArm", false),
        ("KhorramiZhengArm", true),
    ] {
        let mut p = preset(name);
        p.links
            .iter_mut()
            .for_each(|l| l.geometric_stiffening = stiffened);
        let arm = Arm::new(&p)?;
        let n = arm.ndof();
        let mut ws = Workspace::new(&arm);
        let torque = [0.01, 0.002];
        let mut plant = ArmRhs::new(&arm, &mut ws, &torque);
        let mut y = DVector::from_fn(2 * n, |i, _| 0.01 * (i as f64 + 1.0));
        let mut dy = DVector::zeros(2 * n);
        let calls = if short { 1000 } else { 20000 };
        let rhs = measure(reps, || {
            for _ in 0..calls {
                plant.eval(0.0, &y, &mut dy).expect("rhs");
                std::hint::black_box(&dy);
            }
        });
        let solver = Solver::new(Method::Rk4, 1e-3, 1e-6);
        let step = measure(reps, || {
            for k in 0..calls {
                integrate(&mut plant, &mut y, k as f64 * 1e-3, 1e-3, &solver).expect("step");
            }
        });
        let label = if stiffened { "  stiffened" } else { name };
        let ratio = if stiffened {
            format!("   ({:.1}x the rhs without)", rhs.median / plain_rhs)
        } else {
            plain_rhs = rhs.median;
            String::new()
        };
        println!(
            "  {label:<22} rhs {}   rk4 step {}{ratio}",
            fmt(rhs, calls as f64, "us", 1e6),
            fmt(step, calls as f64, "us", 1e6)
        );
    }
    Ok(())
}

/// 2. One fmi2DoStep of each FMU through the C ABI.
fn do_steps(b: &Bench) -> Result<(), String> {
    let (short, reps, root) = (b.short, b.reps, &b.root);
    // 2. One fmi2DoStep of each FMU through the C ABI.
    println!("\n2. one fmi2DoStep (1 ms) through the C ABI of the packaged FMU");
    let fmus = root.join("target").join("fmus");
    // Every shipped FMU, as its committed model description names it.
    for info in crate::checkout::committed_models()? {
        let name = &info
            .co_simulation
            .as_ref()
            .ok_or("no Co-Simulation")?
            .model_identifier;
        let fmu = Fmu::load(&fmus.join(format!("{name}.fmu")))?;
        let mut inst = fmu.instantiate("bench", false)?;
        inst.setup(0.0, None)?;
        inst.enter_initialization()?;
        inst.exit_initialization()?;
        let calls = if short { 200 } else { 5000 };
        let mut t = 0.0;
        let timing = measure(reps, || {
            for _ in 0..calls {
                inst.do_step(t, 1e-3).expect("step");
                t += 1e-3;
            }
        });
        println!("  {name:<22} {}", fmt(timing, calls as f64, "us", 1e6));
    }
    Ok(())
}

/// 3. The closed loop of Eq. 41: master, FMPy, monolithic.
fn closed_loop(b: &Bench, loop_stop: Option<f64>) -> Result<(), String> {
    let (short, reps, root) = (b.short, b.reps, &b.root);
    // 3. The closed loop of Eq. 41: master, fmpy, monolithic.
    let stop = loop_stop.unwrap_or(if short { 0.5 } else { 8.0 });
    if !(stop.is_finite() && stop >= 1e-3) {
        return Err(format!(
            "--loop-stop must be at least one step (1e-3 s), got {stop}"
        ));
    }
    println!("\n3. De Luca Eq. 41 closed loop with inversion feedback, {stop} s at 1 ms");
    let scenario = root.join("scenarios").join("deluca-fig4.ssd");
    let opts = RunOptions {
        stop: Some(stop),
        step: Some(1e-3),
        output_interval: Some(stop),
        outputs: Some(vec![
            "arm.joint[1].angle".into(),
            "arm.joint[2].angle".into(),
        ]),
        quiet: true,
        ..Default::default()
    };
    // Loading the FMUs (unzip, dlopen, instantiate) is timed apart from the run. The floor and
    // the master alternate, so that both see the same machine state (this 2-core machine's
    // speed drifts by tens of percent between runs).
    let (mut master_result, mut mono_result) = (Vec::new(), Vec::new());
    let (mut load, mut runs, mut floor) = (Vec::new(), Vec::new(), Vec::new());
    for _ in 0..reps {
        let s = Instant::now();
        mono_result = monolithic_deluca(stop, 1e-3);
        floor.push(s.elapsed().as_secs_f64());
        let s = Instant::now();
        let mut sys = System::from_file(&scenario)?;
        load.push(s.elapsed().as_secs_f64());
        let s = Instant::now();
        let r = sys.run(&opts)?;
        runs.push(s.elapsed().as_secs_f64());
        master_result = r.rows.last().ok_or("no rows")?[1..].to_vec();
    }
    let (load, master, mono) = (timings(load), timings(runs), timings(floor));
    let python = root.join(".venv").join("bin").join("python");
    let same = master_result
        .iter()
        .zip(&mono_result)
        .all(|(a, b)| (a - b).abs() < 1e-12);
    println!("  monolithic Rust (floor) {}", fmt(mono, 1.0, "ms", 1e3));
    println!(
        "  flexarm master, run     {}   overhead over the floor {:+.1} %",
        fmt(master, 1.0, "ms", 1e3),
        100.0 * (master.median / mono.median - 1.0)
    );
    println!(
        "  flexarm master, loading the 3 FMUs {}",
        fmt(load, 1.0, "ms", 1e3)
    );
    println!(
        "  real-time factor of the master: {:.0}x; master and floor agree: {same}",
        stop / master.median
    );
    if !same {
        return Err(format!(
            "the master ({master_result:?}) and the monolithic loop ({mono_result:?}) disagree"
        ));
    }
    isolated(b, &scenario, &opts, master, &master_result)?;
    peers::whole_processes(b, &python, stop, if short { 1 } else { 7 })?;
    Ok(())
}

/// What `--isolate` costs: the same loop with each FMU in a host process of its own (every
/// call a message and its reply over a Unix socket), against `master` in process; the
/// results must be the same bits.
fn isolated(
    b: &Bench,
    scenario: &std::path::Path,
    opts: &RunOptions,
    master: Timing,
    expected: &[f64],
) -> Result<(), String> {
    let host = crate::isolation_host(None)?;
    let mut runs = Vec::new();
    for _ in 0..b.reps.min(3) {
        let mut sys = System::from_file_with(
            scenario,
            flexarm_master::system::Coupling::CoSimulation,
            Some(host.clone()),
        )?;
        let s = Instant::now();
        let r = sys.run(opts)?;
        runs.push(s.elapsed().as_secs_f64());
        let got = &r.rows.last().ok_or("no rows")?[1..];
        if got != expected {
            return Err(format!(
                "isolated ({got:?}) and in process ({expected:?}) disagree"
            ));
        }
    }
    let iso = timings(runs);
    let steps = (opts.stop.unwrap_or(0.0) / 1e-3).round().max(1.0);
    println!(
        "  --isolate (3 host processes) {}   {:.1}x in process, +{:.1} us per step",
        fmt(iso, 1.0, "ms", 1e3),
        iso.median / master.median,
        1e6 * (iso.median - master.median) / steps
    );
    Ok(())
}

/// 4. Cost growth with modes and links, explicit against implicit.
fn cost_growth(b: &Bench) -> Result<(), String> {
    let short = b.short;
    // 4. Cost growth with modes and links, explicit against implicit.
    println!(
    "\n4. cost growth (plant only, 0.01 N.m on joint 1, tol 1e-6): Dormand-Prince (explicit) vs Rosenbrock ROS2 (implicit); error = max |y - y_ref| at the end, y_ref Dormand-Prince at 1e-10"
);
    println!(
        "  {:>5} {:>5} {:>4} {:>13} {:>16} {:>10} {:>16} {:>10} {:>10}",
        "links",
        "modes",
        "dof",
        "top mode [Hz]",
        "DP5 per sim. s",
        "DP5 error",
        "ROS2 per sim. s",
        "ROS2 error",
        "ROS2 steps"
    );
    let sim = if short { 0.05 } else { 1.0 };
    let mut dp_points = Vec::new();
    let mut ros_points = Vec::new();
    for (links, modes) in [(2, 1), (2, 2), (2, 4), (2, 8), (4, 2), (8, 2)] {
        let arm = Arm::new(&growth_arm(links, modes))?;
        let n = arm.ndof();
        let top = arm.frequencies().concat().into_iter().fold(0.0, f64::max);
        let mut u = vec![0.0; links];
        u[0] = 0.01;
        let run = |method: Method, tolerance: f64| -> Result<(DVector<f64>, usize), String> {
            let mut ws = Workspace::new(&arm);
            let mut plant = ArmRhs::new(&arm, &mut ws, &u);
            let mut y = DVector::zeros(2 * n);
            let solver = Solver::new(method, 0.1, tolerance);
            let mut steps = 0;
            let mut t = 0.0;
            while t < sim - 1e-12 {
                steps += integrate(&mut plant, &mut y, t, 1e-2_f64.min(sim), &solver)
                    .map_err(|e| e.to_string())?;
                t += 1e-2_f64.min(sim);
            }
            Ok((y, steps))
        };
        let (reference, _) = run(Method::Dopri5, 1e-10)?;
        let mut results = Vec::new();
        for method in [Method::Dopri5, Method::Rosenbrock] {
            let mut out = (DVector::zeros(0), 0);
            let timing = measure(if short { 1 } else { 3 }, || {
                out = run(method, 1e-6).expect("integration");
            });
            let err = (&out.0 - &reference).amax();
            results.push((timing.median / sim, err, out.1));
        }
        println!(
        "  {links:>5} {modes:>5} {n:>4} {top:>13.1} {:>13.2} ms {:>10.1e} {:>13.2} ms {:>10.1e} {:>10}",
        results[0].0 * 1e3,
        results[0].1,
        results[1].0 * 1e3,
        results[1].1,
        results[1].2
    );
        dp_points.push((n as f64, results[0].0));
        ros_points.push((n as f64, results[1].0));
    }
    println!(
    "  measured exponents, time per simulated second: Dormand-Prince ~ dof^{:.2} (its step count grows with the top frequency), Rosenbrock ~ dof^{:.2}",
    slope(&dp_points),
    slope(&ros_points)
);
    Ok(())
}
