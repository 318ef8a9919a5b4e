//! The bench's peers, measured in the same run as ours: the Fig. 4 `.ssp` in libcosim and the
//! same loop scripted in FMPy (whole processes, alternated with ours), and a C FMU of the DC
//! motor behind the same importer as our exported one (per FMI call).

use super::{fmt, timings, Bench, Timing};
use flexarm_master::fmu::{Fmu, Instance};
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Instant;

/// Wall time and standard output of one child process, which must succeed.
fn time_process(cmd: &mut Command) -> Result<(f64, String), String> {
    let start = Instant::now();
    let out = cmd
        .output()
        .map_err(|e| format!("cannot run {cmd:?}: {e}"))?;
    let wall = start.elapsed().as_secs_f64();
    if !out.status.success() {
        return Err(format!(
            "{cmd:?} failed: {}",
            String::from_utf8_lossy(&out.stderr)
        ));
    }
    Ok((wall, String::from_utf8_lossy(&out.stdout).into_owned()))
}

/// Whether `file` exists; if not, says which command makes it (the section is not run).
fn present(file: &Path, made_by: &str) -> bool {
    let there = file.exists();
    if !there {
        println!("  not run: {} is missing (`{made_by}`)", file.display());
    }
    there
}

/// The `k`-th number a helper script printed.
fn printed(text: &str, k: usize) -> Result<f64, String> {
    text.split_whitespace()
        .filter_map(|x| x.parse().ok())
        .nth(k)
        .ok_or_else(|| format!("a bench helper printed {text:?}, not its timings"))
}

/// What a user waits for, on the same `.ssp` (the De Luca Eq. 41 loop, 3 FMUs): the whole
/// `flexarm run` process (start, archive cache lookup, load, run, every output to a CSV)
/// against libcosim running the `.ssp` (tests/python/bench_libcosim.py) and FMPy's scripted
/// loop of the same three FMUs (bench_fmpy.py), each a whole Python process, alternated so
/// that all three see the same machine state. libcosim's `simulate_until` and FMPy's loop
/// are also timed inside their processes, without Python's start and imports.
pub fn whole_processes(b: &Bench, python: &Path, stop: f64, reps: usize) -> Result<(), String> {
    let ssp = b.root.join("target").join("ssp").join("deluca-fig4.ssp");
    if !present(&ssp, "flexarm package") {
        return Ok(());
    }
    let exe = std::env::current_exe().map_err(|e| format!("cannot find this program: {e}"))?;
    let csv = std::env::temp_dir().join(format!("flexarm-bench-{}.csv", std::process::id()));
    let helpers = b.root.join("tests").join("python");
    let stop_arg = format!("{stop}");
    let mut ours = Vec::new();
    let (mut cosim, mut cosim_run, mut fmpy, mut fmpy_loop) =
        (Vec::new(), Vec::new(), Vec::new(), Vec::new());
    for _ in 0..reps {
        let (wall, _) = time_process(
            Command::new(&exe)
                .arg("run")
                .arg(&ssp)
                .args(["--stop", &stop_arg, "-q", "-o"])
                .arg(&csv),
        )?;
        ours.push(wall);
        if python.exists() {
            let (wall, out) = time_process(
                Command::new(python)
                    .current_dir(&helpers)
                    .arg("bench_libcosim.py")
                    .arg(&ssp)
                    .args([&stop_arg, "0.001"]),
            )?;
            cosim.push(wall);
            cosim_run.push(printed(&out, 1)?);
            let (wall, out) = time_process(Command::new(python).current_dir(&helpers).args([
                "bench_fmpy.py",
                &stop_arg,
                "1",
            ]))?;
            fmpy.push(wall);
            fmpy_loop.push(printed(&out, 0)?);
        }
    }
    let _ = std::fs::remove_file(&csv);
    let ours = timings(ours);
    println!(
        "  peers on target/ssp/deluca-fig4.ssp, {stop} s at 1 ms, {reps} alternated runs:\n    \
         flexarm run --stop {stop} -q -o out.csv, whole process  {}",
        fmt(ours, 1.0, "ms", 1e3)
    );
    if python.exists() {
        let line = |what: &str, t: Vec<f64>, target: &str| {
            let t = timings(t);
            println!(
                "    {what:<46} {}   flexarm's whole process {:.1}x faster{target}",
                fmt(t, 1.0, "ms", 1e3),
                t.median / ours.median
            );
        };
        line(
            "libcosim simulate_until (in its process)",
            cosim_run,
            " (target 10x)",
        );
        line("libcosim, whole Python process", cosim, "");
        line(
            "FMPy scripted loop (in its process)",
            fmpy_loop,
            " (target 60x)",
        );
        line("FMPy, whole Python process", fmpy, "");
    } else {
        println!("    libcosim and FMPy not run (no .venv: run tools/setup.sh)");
    }
    Ok(())
}

/// A C FMU of tests/c/`name` compiled here (an unpacked FMU folder in `dir`).
pub fn c_fmu(root: &Path, dir: &Path, name: &str, source: &str) -> Result<PathBuf, String> {
    let fmu = dir.join(name);
    let bin = fmu.join("binaries").join("linux64");
    std::fs::create_dir_all(&bin).map_err(|e| e.to_string())?;
    let src = root.join("tests").join("c").join(name);
    std::fs::copy(
        src.join("modelDescription.xml"),
        fmu.join("modelDescription.xml"),
    )
    .map_err(|e| e.to_string())?;
    let status = Command::new("gcc")
        .args(["-shared", "-fPIC", "-O2", "-o"])
        .arg(bin.join(format!("{name}.so")))
        .arg(src.join(source))
        .arg("-lm")
        .status()
        .map_err(|e| format!("gcc: {e}"))?;
    status
        .success()
        .then_some(fmu)
        .ok_or_else(|| "gcc failed".to_string())
}

/// The DC motor's value references (the same in both FMUs).
const VOLTAGE: u32 = 0;
const TORQUE: u32 = 3;

/// Nanoseconds per call of `call`, median of `reps` batches of `calls`.
fn per_call(reps: usize, calls: usize, mut call: impl FnMut(usize)) -> Timing {
    super::measure(reps, || {
        for k in 0..calls {
            call(k);
        }
    })
    .per(calls as f64)
}

fn ready(fmu: &Fmu) -> Result<Instance, String> {
    let mut inst = fmu.instantiate("bench", false)?;
    inst.setup(0.0, None)?;
    inst.enter_initialization()?;
    inst.exit_initialization()?;
    Ok(inst)
}

/// Section 7: our export layer against a C FMU of the same model (tests/c/DcMotor, with the
/// Reference-FMUs' checks), per call, through the same importer (the master's `Fmu`).
pub fn export_layer(b: &Bench) -> Result<(), String> {
    println!(
        "\n7. the export layer per FMI call: our DcMotor (fmu-export) against the same model in C"
    );
    let ours = b.root.join("target").join("user-fmus").join("DcMotor.fmu");
    if !present(
        &ours,
        "flexarm package-crate examples/dc-motor --out target/user-fmus",
    ) {
        return Ok(());
    }
    let dir = flexarm_master::temp::TempDir::new("flexarm-bench-")?;
    let theirs = match c_fmu(&b.root, dir.path(), "DcMotor", "dcmotor.c") {
        Ok(p) => p,
        Err(e) => {
            println!("  not run: the C FMU does not build ({e})");
            return Ok(());
        }
    };
    let calls = if b.short { 1_000 } else { 200_000 };
    let mut rows = Vec::new();
    for (label, path) in [
        ("ours (Rust, fmu-export)", &ours),
        ("C (tests/c/DcMotor)", &theirs),
    ] {
        let fmu = Fmu::load(path)?;
        let mut inst = ready(&fmu)?;
        let mut out = [0.0];
        let set = per_call(b.reps, calls, |k| {
            inst.set_real(&[VOLTAGE], &[(k % 7) as f64])
                .expect("fmi2SetReal");
        });
        let get = per_call(b.reps, calls, |_| {
            inst.get_real(&[TORQUE], &mut out).expect("fmi2GetReal");
        });
        let mut t = 0.0;
        let step = per_call(b.reps, calls, |_| {
            inst.do_step(t, 1e-3).expect("fmi2DoStep");
            t += 1e-3;
        });
        // Both FMUs computed the same thing: their torque after the same calls must agree.
        let mut check = ready(&fmu)?;
        check.set_real(&[VOLTAGE], &[1.0])?;
        for k in 0..100 {
            check.do_step(k as f64 * 1e-3, 1e-3)?;
        }
        check.get_real(&[TORQUE], &mut out)?;
        rows.push((label, set, get, step, out[0]));
    }
    for (label, set, get, step, _) in &rows {
        println!(
            "  {label:<24} fmi2SetReal {}  fmi2GetReal {}  fmi2DoStep {}",
            fmt(*set, 1.0, "ns", 1e9),
            fmt(*get, 1.0, "ns", 1e9),
            fmt(*step, 1.0, "ns", 1e9)
        );
    }
    let (o, c) = (&rows[0], &rows[1]);
    println!(
        "  ours / C per call: set {:.2}, get {:.2}, doStep {:.2} (target <= 1); torque after 0.1 s \
         at 1 V: {:.15} vs {:.15}",
        o.1.median / c.1.median,
        o.2.median / c.2.median,
        o.3.median / c.3.median,
        o.4,
        c.4
    );
    if (o.4 - c.4).abs() > 1e-12 * c.4.abs().max(1.0) {
        return Err(format!("the two DC motors disagree: {} vs {}", o.4, c.4));
    }
    Ok(())
}
