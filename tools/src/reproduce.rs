//! `flexarm reproduce`: package the FMUs, run every paper scenario through the master, and
//! write CSVs, PNG figures and `report.md` (ours beside the papers' numbers) to
//! `out/reproduce/`.

use crate::checkout::workspace_root;
use crate::design;
use crate::package::{package_all, Build};
use crate::plot::{panels, Panel, Series, BLUE, GREEN, GREY, ORANGE};
use crate::scenarios::{self, Paper, Scenario, KHORRAMI_INNER_STEP, KHORRAMI_PD_STEP};
use flexarm_master::system::Coupling;
use flexarm_master::{Results, RunOptions, System};
use fmu_plant::fmu::validity::LINEAR_RANGE;
use nalgebra::{DMatrix, DVector};
use std::collections::HashMap;
use std::fmt::Write;
use std::path::{Path, PathBuf};

fn col(r: &Results, name: &str) -> Result<Vec<f64>, String> {
    r.column(name)
        .ok_or_else(|| format!("the results have no column '{name}'"))
}

fn max_abs(v: impl IntoIterator<Item = f64>) -> f64 {
    v.into_iter().fold(0.0, |m, x| m.max(x.abs()))
}

/// De Luca & Siciliano's quantities: joint errors [deg], tip error against the rigid tip of
/// the reference [cm] (their definition), torques [N.m].
#[derive(Clone, Copy, Debug)]
struct DeLuca {
    e1: f64,
    e2: f64,
    tip_x: f64,
    tip_y: f64,
    u1: f64,
    u2: f64,
}

fn deluca_metrics(r: &Results) -> Result<DeLuca, String> {
    let (l1, l2) = (0.5, 0.5);
    let th1 = col(r, "arm.joint[1].angle")?;
    let th2 = col(r, "arm.joint[2].angle")?;
    let d1 = col(r, "reference.joint[1].angle")?;
    let d2 = col(r, "reference.joint[2].angle")?;
    let x = col(r, "arm.link[2].tip.x")?;
    let y = col(r, "arm.link[2].tip.y")?;
    let n = th1.len();
    let rx = (0..n).map(|k| l1 * d1[k].cos() + l2 * (d1[k] + d2[k]).cos());
    let ry = (0..n).map(|k| l1 * d1[k].sin() + l2 * (d1[k] + d2[k]).sin());
    Ok(DeLuca {
        e1: max_abs((0..n).map(|k| th1[k] - d1[k])).to_degrees(),
        e2: max_abs((0..n).map(|k| th2[k] - d2[k])).to_degrees(),
        tip_x: 100.0 * max_abs(rx.zip(&x).map(|(a, b)| b - a)),
        tip_y: 100.0 * max_abs(ry.zip(&y).map(|(a, b)| b - a)),
        u1: max_abs(col(r, "controller.joint[1].torque")?),
        u2: max_abs(col(r, "controller.joint[2].torque")?),
    })
}

/// Khorrami & Zheng's quantities: tip deflection [cm] overall and after the motion, joint
/// errors [deg].
#[derive(Clone, Copy, Debug)]
struct Khorrami {
    deflection: f64,
    residual: f64,
    rms_after: f64,
    e1: f64,
    e2: f64,
}

fn khorrami_metrics(r: &Results) -> Result<Khorrami, String> {
    let t = col(r, "time")?;
    let d = col(r, "arm.link[2].tip.deflection")?;
    let after: Vec<f64> = t
        .iter()
        .zip(&d)
        .filter(|(t, _)| **t >= 1.5)
        .map(|(_, d)| *d)
        .collect();
    let rms = (after.iter().map(|x| x * x).sum::<f64>() / after.len().max(1) as f64).sqrt();
    let e = |j: usize| -> Result<f64, String> {
        let a = col(r, &format!("arm.joint[{j}].angle"))?;
        let b = col(r, &format!("reference.joint[{j}].angle"))?;
        Ok(max_abs(a.iter().zip(&b).map(|(a, b)| a - b)).to_degrees())
    };
    Ok(Khorrami {
        deflection: 100.0 * max_abs(d.iter().copied()),
        residual: 100.0 * max_abs(after.iter().copied()),
        rms_after: 100.0 * rms,
        e1: e(1)?,
        e2: e(2)?,
    })
}

fn series(
    r: &Results,
    name: &str,
    label: &str,
    scale: f64,
    color: plotters::style::RGBColor,
    dashed: bool,
) -> Result<Series, String> {
    let t = col(r, "time")?;
    let v = col(r, name)?;
    Ok(Series {
        label: label.into(),
        points: t.into_iter().zip(v).map(|(t, v)| (t, v * scale)).collect(),
        dashed,
        color,
    })
}

fn figure(s: &Scenario, r: &Results, path: &Path) -> Result<(), String> {
    let deg = 180.0 / std::f64::consts::PI;
    let angles = Panel {
        y_label: "joint angles [deg]".into(),
        series: vec![
            series(r, "arm.joint[1].angle", "joint 1", deg, BLUE, false)?,
            series(r, "arm.joint[2].angle", "joint 2", deg, ORANGE, false)?,
            series(
                r,
                "reference.joint[1].angle",
                "joint 1 reference",
                deg,
                GREY,
                true,
            )?,
            series(
                r,
                "reference.joint[2].angle",
                "joint 2 reference",
                deg,
                GREEN,
                true,
            )?,
        ],
    };
    // The joint errors, on axes of their own: on the angles' scale they are invisible.
    let t = col(r, "time")?;
    let error = |j: usize, color, dashed| -> Result<Series, String> {
        let q = col(r, &format!("arm.joint[{j}].angle"))?;
        let d = col(r, &format!("reference.joint[{j}].angle"))?;
        Ok(Series {
            label: format!("joint {j}"),
            points: (0..t.len()).map(|k| (t[k], deg * (q[k] - d[k]))).collect(),
            dashed,
            color,
        })
    };
    let errors = Panel {
        y_label: "joint error [deg]".into(),
        series: vec![error(1, BLUE, false)?, error(2, ORANGE, true)?],
    };
    let middle = match s.paper {
        Paper::DeLuca => {
            let t = col(r, "time")?;
            let x = col(r, "arm.link[2].tip.x")?;
            let y = col(r, "arm.link[2].tip.y")?;
            let d1 = col(r, "reference.joint[1].angle")?;
            let d2 = col(r, "reference.joint[2].angle")?;
            let ex = (0..t.len())
                .map(|k| {
                    (
                        t[k],
                        100.0 * (x[k] - 0.5 * d1[k].cos() - 0.5 * (d1[k] + d2[k]).cos()),
                    )
                })
                .collect();
            let ey = (0..t.len())
                .map(|k| {
                    (
                        t[k],
                        100.0 * (y[k] - 0.5 * d1[k].sin() - 0.5 * (d1[k] + d2[k]).sin()),
                    )
                })
                .collect();
            Panel {
                y_label: "tip error [cm]".into(),
                series: vec![
                    Series {
                        label: "x".into(),
                        points: ex,
                        dashed: false,
                        color: BLUE,
                    },
                    Series {
                        label: "y".into(),
                        points: ey,
                        dashed: true,
                        color: ORANGE,
                    },
                ],
            }
        }
        Paper::Khorrami => {
            // The plant's range of validity (docs/fmus.md): 10 % of the forearm's length.
            let arm = fmu_plant::config::ArmConfig::presets()
                .into_iter()
                .find(|a| a.model_identifier == "KhorramiZhengArm")
                .ok_or("no KhorramiZhengArm preset")?;
            let limit = 100.0 * LINEAR_RANGE * arm.links[1].length;
            let (t0, t1) = (t[0], t[t.len() - 1]);
            let line = |label: &str, y: f64| Series {
                label: label.into(),
                points: vec![(t0, y), (t1, y)],
                dashed: true,
                color: GREY,
            };
            Panel {
                y_label: "tip deflection [cm]".into(),
                series: vec![
                    series(
                        r,
                        "arm.link[2].tip.deflection",
                        "link 2 tip",
                        100.0,
                        BLUE,
                        false,
                    )?,
                    line("+-10 % of L_2: the model's range", limit),
                    line("", -limit),
                ],
            }
        }
    };
    let torques = Panel {
        y_label: "torques [N.m]".into(),
        series: vec![
            series(r, "controller.joint[1].torque", "joint 1", 1.0, BLUE, false)?,
            series(
                r,
                "controller.joint[2].torque",
                "joint 2",
                1.0,
                ORANGE,
                true,
            )?,
        ],
    };
    panels(path, s.title, &[angles, errors, middle, torques])
}

fn run_one(path: &Path, opts: &RunOptions) -> Result<Results, String> {
    Ok(run_logged(path, opts)?.0)
}

/// A run and the warnings its FMUs logged, `(instance, message)` (a plant leaving its range
/// of validity: logged, the call returning OK; docs/fmus.md).
fn run_logged(path: &Path, opts: &RunOptions) -> Result<(Results, Vec<(String, String)>), String> {
    let mut sys = System::from_file(path)?;
    let r = sys.run(opts)?;
    Ok((r, sys.warnings()))
}

/// Continuous-time poles of a sampled signal by Prony's method: a least-squares
/// autoregressive model of order `order`, its roots z mapped back by s = ln(z) / dt.
fn prony(x: &[f64], dt: f64, order: usize) -> Result<Vec<(f64, f64)>, String> {
    let rows = x
        .len()
        .checked_sub(order)
        .filter(|r| *r > order)
        .ok_or("too few samples")?;
    let a = DMatrix::from_fn(rows, order, |r, c| x[order + r - 1 - c]);
    let b = DVector::from_fn(rows, |r, _| x[order + r]);
    let coef = a.svd(true, true).solve(&b, 1e-14)?;
    let mut companion = DMatrix::zeros(order, order);
    for c in 0..order {
        companion[(0, c)] = coef[c];
    }
    for r in 1..order {
        companion[(r, r - 1)] = 1.0;
    }
    Ok(companion
        .complex_eigenvalues()
        .iter()
        .filter(|z| z.norm() > 0.0)
        .map(|z| (z.norm().ln() / dt, z.im.atan2(z.re) / dt))
        .collect())
}

/// The complex pole with positive frequency nearest `omega` [rad/s].
fn pole_near(poles: &[(f64, f64)], omega: f64) -> Option<(f64, f64)> {
    poles
        .iter()
        .copied()
        .filter(|p| p.1 > 0.0)
        .min_by(|a, b| (a.1 - omega).abs().total_cmp(&(b.1 - omega).abs()))
}

/// The design's own check: the first flexible mode of the linearised closed loop (inner +
/// outer loop with the designed gain) against the free decay of the forearm in the nonlinear
/// simulation after the manoeuvre, identified by Prony's method.
fn damping_check(outer: &Path, opts: &RunOptions) -> Result<String, String> {
    let solution = design::solve(&design::Options::default())?;
    // The first natural frequency of the forearm (clamped at its base).
    let plant = fmu_plant::config::ArmConfig::preset("KhorramiZhengArm")
        .ok_or("the Khorrami arm is shipped")?;
    let arm = fmu_plant::arm::Arm::new(&plant.params())?;
    let f1 = arm
        .frequencies()
        .iter()
        .flatten()
        .copied()
        .next()
        .ok_or("a flexible link")?;
    let omega1 = 2.0 * std::f64::consts::PI * f1;
    let linear = pole_near(&solution.design.eigenvalues, omega1).ok_or("no complex pole")?;
    // 6 s: the free decay from 1.5 s on (the reference stops at 1 s), sampled at 10 ms.
    let long = RunOptions {
        stop: Some(6.0),
        outputs: Some(vec!["arm.link[2].tip.deflection".into()]),
        ..opts.clone()
    };
    let r = run_one(outer, &long)?;
    let (t, x) = (col(&r, "time")?, col(&r, "arm.link[2].tip.deflection")?);
    let every = 10;
    let samples: Vec<f64> = t
        .iter()
        .zip(&x)
        .filter(|(t, _)| **t >= 1.5)
        .map(|(_, x)| *x)
        .step_by(every)
        .collect();
    let dt = (t[1] - t[0]) * every as f64;
    let simulated = pole_near(&prony(&samples, dt, 6)?, omega1).ok_or("no oscillating pole")?;
    let zeta = |p: (f64, f64)| -p.0 / p.0.hypot(p.1);
    Ok(format!(
        "**The design checked against the simulation.** First flexible mode of the linearised closed loop (inner + outer loop, designed gain): s = {:.3} {:+.3}i 1/s (damping ratio {:.3}); identified from the nonlinear simulation's free decay of the forearm after the manoeuvre (Prony, 1.5-6 s): s = {:.3} {:+.3}i (damping ratio {:.3}). Relative differences: {:.1e} in the decay rate, {:.1e} in the frequency.",
        linear.0,
        linear.1,
        zeta(linear),
        simulated.0,
        simulated.1,
        zeta(simulated),
        (simulated.0 / linear.0 - 1.0).abs(),
        (simulated.1 / linear.1 - 1.0).abs()
    ))
}

/// Relative and absolute tolerance of the continuous (Model Exchange) runs.
const CONTINUOUS_TOLERANCE: f64 = 1e-8;

/// A scenario under continuous coupling: every FMU as Model Exchange, integrated by the
/// master's adaptive Dormand-Prince with steps of at most the scenario's output interval (no
/// hand-picked step; the solver finds what the stiff loops need).
fn run_continuous(s: &Scenario, path: &Path, quiet: bool) -> Result<(Results, f64), String> {
    let opts = continuous_options(s, quiet)?;
    let started = std::time::Instant::now();
    let mut sys = System::from_file_coupled(path, Coupling::Continuous)?;
    let r = sys.run(&opts)?;
    Ok((r, started.elapsed().as_secs_f64()))
}

fn continuous_options(s: &Scenario, quiet: bool) -> Result<RunOptions, String> {
    let interval = s
        .system
        .settings
        .output_interval
        .ok_or("the scenario has no output interval")?;
    Ok(RunOptions {
        quiet,
        step: Some(interval),
        tolerance: Some(CONTINUOUS_TOLERANCE),
        ..Default::default()
    })
}

/// The scenario with every FMU taken from its FMI 3.0 archive (`target/fmus/fmi3/`), written
/// to `dir`; returns the largest difference from the FMI 2.0 run `r2` over every column and row
/// (0 when the two are the same numbers) and the number of values compared.
fn fmi3_difference(
    path: &Path,
    fmus: &Path,
    dir: &Path,
    opts: &RunOptions,
    r2: &Results,
) -> Result<(f64, usize), String> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| format!("cannot read {}: {e}", path.display()))?;
    let fmi3_dir = fmus.join("fmi3");
    let rewritten = text.replace(
        "source=\"../target/fmus/",
        &format!("source=\"{}/", fmi3_dir.display()),
    );
    if rewritten == text {
        return Err(format!("{}: no FMU source to rewrite", path.display()));
    }
    let name = path.file_name().ok_or("scenario path has no file name")?;
    let p3 = dir.join(name);
    std::fs::write(&p3, rewritten).map_err(|e| format!("cannot write {}: {e}", p3.display()))?;
    let r3 = run_one(&p3, opts);
    let _ = std::fs::remove_file(&p3);
    let r3 = r3?;
    if r3.names != r2.names || r3.rows.len() != r2.rows.len() {
        return Err("the FMI 3.0 run records other columns or rows".into());
    }
    let mut max: f64 = 0.0;
    let mut n = 0;
    for (a, b) in r2.rows.iter().zip(&r3.rows) {
        for (x, y) in a.iter().zip(b) {
            max = max.max((x - y).abs());
            n += 1;
        }
    }
    Ok((max, n))
}

fn pct(ours: f64, paper: f64) -> String {
    format!("{:+.0} %", 100.0 * (ours / paper - 1.0))
}

/// A scenario's animation (the arm moving, beside its reference) from its CSV.
fn animation(s: &Scenario, csv: PathBuf, out: &Path) -> Result<(), String> {
    crate::animate::run(&crate::animate::Options {
        csv,
        arm: match s.paper {
            Paper::DeLuca => "DeLucaSicilianoArm".into(),
            Paper::Khorrami => "KhorramiZhengArm".into(),
        },
        prefix: "arm.".into(),
        reference: "reference.".into(),
        out: out.join(format!("{}.gif", s.name)),
        fps: 10.0,
        speed: 1.0,
        exaggerate: None,
        size: 400,
    })
}

/// Khorrami's PD and inner-loop scenarios sampled at 1 ms instead of the paper's 0.1 ms: what
/// each run gives, in words.
fn khorrami_at_1ms(
    scen_dir: &Path,
    opts: &RunOptions,
) -> Result<Vec<(&'static str, String)>, String> {
    let coarse = RunOptions {
        step: Some(1e-3),
        ..opts.clone()
    };
    let mut at_1ms = Vec::new();
    for name in ["khorrami-fig3-pd", "khorrami-fig3-inner"] {
        let outcome = match run_one(&scen_dir.join(format!("{name}.ssd")), &coarse) {
            Ok(r) => {
                let m = khorrami_metrics(&r)?;
                // A metre of deflection on a 1 m forearm, or joints far off a 30 deg move, is
                // not a result but a loop that has lost stability.
                let verdict = if m.deflection > 100.0 || m.e1.max(m.e2) > 30.0 {
                    "completes, but the sampled loop is unstable"
                } else {
                    "completes"
                };
                format!(
                    "{verdict}: max tip deflection {:.2} cm, max joint errors {:.2} / {:.2} deg",
                    m.deflection, m.e1, m.e2
                )
            }
            Err(e) => format!(
                "the run stops with an error: {}",
                e.lines().map(str::trim).collect::<Vec<_>>().join(" ")
            ),
        };
        at_1ms.push((name, outcome));
    }
    Ok(at_1ms)
}

/// The paper's Eq. 48 gain in our loop, as a reference point for our own design.
fn with_eq48_gain(scen_dir: &Path, opts: &RunOptions) -> Result<Khorrami, String> {
    let eq48 = RunOptions {
        overrides: vec![
            (
                "outer.joint[1].gain".into(),
                flexarm_master::ParamValue::Real(-0.0652),
            ),
            (
                "outer.joint[2].gain".into(),
                flexarm_master::ParamValue::Real(-9.4429),
            ),
        ],
        ..opts.clone()
    };
    run_one(&scen_dir.join("khorrami-fig4-outer.ssd"), &eq48).and_then(|r| khorrami_metrics(&r))
}

pub fn run(out: &Path, quiet: bool, build: &Build) -> Result<(), String> {
    let fmus = workspace_root().join("target").join("fmus");
    package_all(&fmus, build, false)?;
    std::fs::create_dir_all(out).map_err(|e| format!("cannot create {}: {e}", out.display()))?;
    let scen_dir = workspace_root().join("scenarios");
    let opts = RunOptions {
        quiet,
        ..Default::default()
    };
    let mut deluca = HashMap::new();
    let mut khorrami = HashMap::new();
    let mut deluca_me = HashMap::new();
    let mut khorrami_me = HashMap::new();
    let mut fmi3 = Vec::new();
    let mut warnings = Vec::new();
    for s in scenarios::all() {
        let path = scen_dir.join(format!("{}.ssd", s.name));
        if !quiet {
            eprintln!("running {}", s.name);
        }
        let started = std::time::Instant::now();
        let (r, logged) = run_logged(&path, &opts).map_err(|e| format!("{}: {e}", s.name))?;
        let wall = started.elapsed().as_secs_f64();
        warnings.push((s.name, logged));
        fmi3.push((
            s.name,
            fmi3_difference(&path, &fmus, out, &opts, &r)
                .map_err(|e| format!("{} (FMI 3.0): {e}", s.name))?,
        ));
        let csv = out.join(format!("{}.csv", s.name));
        r.write_csv(&csv)?;
        figure(&s, &r, &out.join(format!("{}.png", s.name)))?;
        animation(&s, csv, out)?;
        let (me, me_wall) = run_continuous(&s, &path, quiet)
            .map_err(|e| format!("{} (continuous): {e}", s.name))?;
        me.write_csv(&out.join(format!("{}-continuous.csv", s.name)))?;
        match s.paper {
            Paper::DeLuca => {
                deluca.insert(s.name, (deluca_metrics(&r)?, wall));
                deluca_me.insert(s.name, deluca_metrics(&me)?);
            }
            Paper::Khorrami => {
                khorrami.insert(s.name, (khorrami_metrics(&r)?, wall));
                khorrami_me.insert(s.name, (khorrami_metrics(&me)?, me_wall));
            }
        }
    }
    // Sensitivity to the communication step.
    let fine = RunOptions {
        step: Some(2.5e-4),
        ..opts.clone()
    };
    let mut deluca_fine = HashMap::new();
    for name in [
        "deluca-fig3",
        "deluca-fig4",
        "deluca-fig5",
        "deluca-fig6",
        "deluca-fig7",
    ] {
        let r = run_one(&scen_dir.join(format!("{name}.ssd")), &fine)
            .map_err(|e| format!("{name} at 0.25 ms: {e}"))?;
        deluca_fine.insert(name, deluca_metrics(&r)?);
    }
    let at_1ms = khorrami_at_1ms(&scen_dir, &opts)?;
    let paper_gain = with_eq48_gain(&scen_dir, &opts);
    let damping = damping_check(&scen_dir.join("khorrami-fig4-outer.ssd"), &opts)?;
    let fig4 = scenarios::all()
        .into_iter()
        .find(|s| s.name == "deluca-fig4")
        .ok_or("no deluca-fig4 scenario")?;
    let ei = crate::ei_robustness::run(
        &scen_dir.join("deluca-fig4.ssd"),
        &opts,
        &continuous_options(&fig4, true)?,
        &out.join("deluca-ei-robustness.png"),
    )
    .map_err(|e| format!("EI robustness: {e}"))?;
    let report = write_report(
        &Runs {
            deluca: &deluca,
            fine: &deluca_fine,
            deluca_me: &deluca_me,
            khorrami: &khorrami,
            khorrami_me: &khorrami_me,
        },
        &at_1ms,
        &paper_gain,
        &damping,
        &ei,
        &fmi3,
        &warnings,
    );
    let path = out.join("report.md");
    std::fs::write(&path, &report).map_err(|e| format!("cannot write {}: {e}", path.display()))?;
    let page = out.join("index.html");
    std::fs::write(
        &page,
        crate::html::page("flexarm: reproduction report", &report),
    )
    .map_err(|e| format!("cannot write {}: {e}", page.display()))?;
    println!(
        "wrote {}, {} and the scenarios' CSV, PNG and GIF files",
        path.display(),
        page.display()
    );
    Ok(())
}

/// The metrics of every run, by scenario name.
struct Runs<'a> {
    deluca: &'a HashMap<&'a str, (DeLuca, f64)>,
    fine: &'a HashMap<&'a str, DeLuca>,
    deluca_me: &'a HashMap<&'a str, DeLuca>,
    khorrami: &'a HashMap<&'a str, (Khorrami, f64)>,
    khorrami_me: &'a HashMap<&'a str, (Khorrami, f64)>,
}

fn write_report(
    runs: &Runs,
    at_1ms: &[(&str, String)],
    paper_gain: &Result<Khorrami, String>,
    damping: &str,
    ei: &crate::ei_robustness::Study,
    fmi3: &[(&str, (f64, usize))],
    warnings: &[(&str, Vec<(String, String)>)],
) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "# Reproduction report\n");
    let _ = writeln!(s, "Written by `flexarm reproduce`: every scenario in `scenarios/` run through the flexarm master with the packaged FMUs. Per scenario: `<name>.csv` (all outputs), `<name>.png` (joint angles, tip error or deflection, torques), `<name>.gif` (the arm moving: deformed links from the modal coordinates, the rigid reference arm in grey, the tip's trace; `flexarm animate`) and `<name>-continuous.csv` (the same under continuous coupling). The papers' numbers are quoted from their text; the figures themselves are not in our copies of the papers.\n");
    report_deluca(&mut s, runs);
    crate::ei_robustness::report(&mut s, ei);
    report_khorrami(&mut s, runs, at_1ms, paper_gain, damping);
    report_fmi3(&mut s, fmi3);
    report_warnings(&mut s, warnings);
    report_figures(&mut s, warnings.iter().map(|(n, _)| *n));
    s
}

/// Every scenario's figure, animation and result files, as the page shows them.
fn report_figures<'a>(s: &mut String, names: impl Iterator<Item = &'a str>) {
    let _ = writeln!(s, "\n## Figures and animations\n");
    let _ = writeln!(s, "Per scenario: the figure (`<name>.png`), the animation (`<name>.gif`) and the results, from the master and under continuous coupling. `flexarm plot <name>.csv -c <column>` draws any other column (docs/master.md).\n");
    for n in names {
        let _ = writeln!(s, "### {n}\n");
        let _ = writeln!(s, "![{n}: joint angles, tip, torques]({n}.png)\n");
        let _ = writeln!(s, "![{n}: the arm moving]({n}.gif)\n");
        let _ = writeln!(
            s,
            "Results: [{n}.csv]({n}.csv), [{n}-continuous.csv]({n}-continuous.csv)\n"
        );
    }
}

/// What the FMUs warned of in each scenario's run (logged with status Warning; every call
/// returned OK, so strict importers run on: docs/fmus.md, "Range of validity").
fn report_warnings(s: &mut String, warnings: &[(&str, Vec<(String, String)>)]) {
    let _ = writeln!(s, "\n## Validity warnings\n");
    let _ = writeln!(s, "What the FMUs logged with status Warning in each scenario's run above (the plant past the range its small-deflection model holds for: docs/fmus.md, \"Range of validity\"); the calls returned OK, so importers that stop at any other status run on. The first message, and how many were logged.\n");
    let _ = writeln!(s, "| scenario | warnings | first |");
    let _ = writeln!(s, "|---|---|---|");
    for (n, w) in warnings {
        let first = w
            .first()
            .map(|(i, m)| format!("{i}: {}", m.replace('|', "\\|")))
            .unwrap_or_else(|| "none".into());
        let _ = writeln!(s, "| {n} | {} | {first} |", w.len());
    }
}

/// The De Luca & Siciliano section: the paper's numbers beside ours, per coupling.
fn report_deluca(s: &mut String, runs: &Runs) {
    let (deluca, fine) = (runs.deluca, runs.fine);
    let me = runs.deluca_me;
    let d = |n: &str| deluca[n].0;
    let _ = writeln!(s, "## De Luca & Siciliano (1993), Section IV\n");
    let _ = writeln!(s, "Two flexible links, 1 ms communication step (the paper's RK4 step), Jacobi. Tip error: deviation of the tip from the tip of the rigid arm following the reference (the paper's definition).\n");
    let _ = writeln!(
        s,
        "| figure | quantity | paper | flexarm, 1 ms | difference | flexarm, 0.25 ms | flexarm, continuous (ME) |"
    );
    let _ = writeln!(s, "|---|---|---|---|---|---|---|");
    let rows: Vec<(&str, &str, f64, f64, f64, f64)> = vec![
        (
            "Fig. 3 (inversion, Eq. 39, Eq. 40)",
            "max joint 2 error [deg]",
            0.23,
            d("deluca-fig3").e2,
            fine["deluca-fig3"].e2,
            me["deluca-fig3"].e2,
        ),
        (
            "Fig. 3",
            "max tip error, y [cm]",
            1.6,
            d("deluca-fig3").tip_y,
            fine["deluca-fig3"].tip_y,
            me["deluca-fig3"].tip_y,
        ),
        (
            "Fig. 4 (inversion, Eq. 41, Eq. 40)",
            "max joint 2 error [deg]",
            0.33,
            d("deluca-fig4").e2,
            fine["deluca-fig4"].e2,
            me["deluca-fig4"].e2,
        ),
        (
            "Fig. 4",
            "max tip error, x [cm]",
            2.0,
            d("deluca-fig4").tip_x,
            fine["deluca-fig4"].tip_x,
            me["deluca-fig4"].tip_x,
        ),
        (
            "Fig. 4",
            "max tip error, y [cm]",
            2.0,
            d("deluca-fig4").tip_y,
            fine["deluca-fig4"].tip_y,
            me["deluca-fig4"].tip_y,
        ),
        (
            "Fig. 5 (PD, Eq. 41, Eq. 42)",
            "max joint 2 error [deg]",
            7.8,
            d("deluca-fig5").e2,
            fine["deluca-fig5"].e2,
            me["deluca-fig5"].e2,
        ),
        (
            "Fig. 5",
            "max tip error [cm]",
            11.0,
            d("deluca-fig5").tip_x.max(d("deluca-fig5").tip_y),
            fine["deluca-fig5"].tip_x.max(fine["deluca-fig5"].tip_y),
            me["deluca-fig5"].tip_x.max(me["deluca-fig5"].tip_y),
        ),
        (
            "Fig. 6 (inversion, Eq. 41, Eq. 42)",
            "joint error reduction against Fig. 5 (joint 2)",
            4.0,
            d("deluca-fig5").e2 / d("deluca-fig6").e2,
            fine["deluca-fig5"].e2 / fine["deluca-fig6"].e2,
            me["deluca-fig5"].e2 / me["deluca-fig6"].e2,
        ),
    ];
    for (fig, q, paper, ours, ours_fine, ours_me) in rows {
        // Under exact inversion the continuous joint error is at rounding level.
        let me_text = if ours_me.abs() < 1e-6 {
            format!("{ours_me:.1e}")
        } else if ours_me > 1e6 {
            "unbounded (the inversion's error is at rounding level)".to_string()
        } else {
            format!("{ours_me:.3}")
        };
        let _ = writeln!(
            s,
            "| {fig} | {q} | {paper} | {ours:.3} | {} | {ours_fine:.3} | {me_text} |",
            pct(ours, paper)
        );
    }
    let (f5, f7) = (d("deluca-fig5"), d("deluca-fig7"));
    let f7_tip = f7.tip_x.max(f7.tip_y);
    let f5_tip = f5.tip_x.max(f5.tip_y);
    let _ = writeln!(
        s,
        "| Fig. 7 (feedforward, Eq. 41, Eq. 42) | joint and tip improved over PD (Fig. 5) | improved, same effort | joint 2 {:.3} deg vs {:.3}, tip {:.2} cm vs {:.2} | {} | |",
        f7.e2,
        f5.e2,
        f7_tip,
        f5_tip,
        if f7.e2 < f5.e2 && f7_tip < f5_tip { "holds" } else { "does not hold" }
    );
    let _ = writeln!(s, "\n| scenario, 1 ms | max joint 1 error [deg] | max joint 2 error [deg] | max \\|u_1\\| [N.m] | max \\|u_2\\| [N.m] | wall time [s] |\n|---|---|---|---|---|---|");
    for n in [
        "deluca-fig3",
        "deluca-fig4",
        "deluca-fig5",
        "deluca-fig6",
        "deluca-fig7",
    ] {
        let (m, w) = deluca[n];
        let _ = writeln!(
            s,
            "| {n} | {:.4} | {:.3} | {:.4} | {:.4} | {w:.2} |",
            m.e1, m.e2, m.u1, m.u2
        );
    }
    let _ = writeln!(s);
    let _ = writeln!(s, "What differs and why: under exact inversion the joint error obeys e'' + K_D e' + K_P e = 0, so in continuous time it vanishes: the continuous (ME) column, where the master integrates the arm, reference and controller as one ODE (adaptive Dormand-Prince, tolerance {CONTINUOUS_TOLERANCE:e}) and evaluates the law at every stage, shows joint errors at rounding level. In co-simulation the torque is held over each communication step while the deflections move, and joint 2 (tiny effective inertia, stiffly coupled to the modes) drifts from the commanded acceleration within the step: the inversion errors scale with the step (the 0.25 ms column is about four times smaller). The paper's own errors lie between our 1 ms and 0.25 ms values, so its RK4 with the law evaluated at every stage cannot have been the continuous limit either (a detail its text does not give). The tip errors, which come from the deflections the joint-based inversion leaves uncontrolled, stay near 1.5-2 cm under every coupling, as in the paper. The PD case (Fig. 5), whose errors come from the uncompensated dynamics, is the same under every coupling and agrees with the paper. See docs/controllers.md and docs/fmi.md.\n");
}

/// The Khorrami & Zheng section: the claims checked, both couplings, the step's limit.
fn report_khorrami(
    s: &mut String,
    runs: &Runs,
    at_1ms: &[(&str, String)],
    paper_gain: &Result<Khorrami, String>,
    damping: &str,
) {
    let khorrami = runs.khorrami;
    let _ = writeln!(s, "## Khorrami & Zheng (1992), Section VI\n");
    let _ = writeln!(s, "Rigid-flexible arm, 30 deg per joint in 1 s (quintic), no structural damping. The text gives no numbers for its figures, so its claims are checked. Communication steps: PD {} ms, inner (and outer) loop {} ms (see below).\n", KHORRAMI_PD_STEP * 1e3, KHORRAMI_INNER_STEP * 1e3);
    let names = [
        "khorrami-fig3-pd",
        "khorrami-fig3-inner",
        "khorrami-fig4-outer",
        "khorrami-fig4-payload",
    ];
    let table = |s: &mut String, title: &str, runs: &HashMap<&str, (Khorrami, f64)>| {
        let _ = writeln!(s, "| {title} | max tip deflection [cm] | max after 1.5 s [cm] | RMS after 1.5 s [cm] | max joint errors [deg] | wall time [s] |");
        let _ = writeln!(s, "|---|---|---|---|---|---|");
        for n in names {
            let (m, w) = runs[n];
            let _ = writeln!(
                s,
                "| {n} | {:.2} | {:.2} | {:.2} | {:.2} / {:.2} | {w:.2} |",
                m.deflection, m.residual, m.rms_after, m.e1, m.e2
            );
        }
    };
    table(s, "scenario", khorrami);
    let _ = writeln!(s, "\nThe same four scenarios under continuous coupling (Model Exchange; adaptive Dormand-Prince, tolerance {CONTINUOUS_TOLERANCE:e}, steps of at most 1 ms chosen by the solver instead of the hand-picked 5 us and 0.1 ms):\n");
    table(s, "scenario, continuous", runs.khorrami_me);
    let rms_gap = names
        .iter()
        .map(|n| (khorrami[n].0.rms_after - runs.khorrami_me[n].0.rms_after).abs())
        .fold(0.0, f64::max);
    let _ = writeln!(s, "\nWithout a step chosen by hand, the continuous runs give the RMS deflections of the co-simulations at 5 us and 0.1 ms to within {rms_gap:.3} cm; the stiff PD loop takes {:.2} s instead of {:.2} s.", runs.khorrami_me["khorrami-fig3-pd"].1, khorrami["khorrami-fig3-pd"].1);
    let k = |n: &str| khorrami[n].0;
    let claims = [
        ("Fig. 3: with the inner loop the vibrations are smaller than with PD and die out more quickly", k("khorrami-fig3-inner").deflection < k("khorrami-fig3-pd").deflection && k("khorrami-fig3-inner").rms_after < k("khorrami-fig3-pd").rms_after),
        ("Fig. 4: adding the outer loop makes the vibrations much smaller (here: RMS after 1.5 s at least halved), with our designed gain", k("khorrami-fig4-outer").rms_after < 0.5 * k("khorrami-fig3-inner").rms_after),
        ("... the same, with the paper's Eq. 48 gain", paper_gain.as_ref().is_ok_and(|m| m.rms_after < 0.5 * k("khorrami-fig3-inner").rms_after)),
        ("Fig. 4: with a 10 % payload and the unchanged controller the vibrations are damped as before (here: RMS after 1.5 s within a factor 2 of the no-payload case)", k("khorrami-fig4-payload").rms_after < 2.0 * k("khorrami-fig4-outer").rms_after),
    ];
    let _ = writeln!(s, "\n| claim | verdict |\n|---|---|");
    for (c, ok) in claims {
        let _ = writeln!(
            s,
            "| {c} | {} |",
            if ok { "reproduced" } else { "NOT reproduced" }
        );
    }
    match paper_gain {
        Ok(m) => {
            let _ = writeln!(s, "\nFor reference, the same inner + outer loop with the paper's Eq. 48 gain K = (-0.0652, -9.4429): max tip deflection {:.2} cm, RMS after 1.5 s {:.2} cm, max joint errors {:.2} / {:.2} deg.", m.deflection, m.rms_after, m.e1, m.e2);
        }
        Err(e) => {
            let _ = writeln!(s, "\nFor reference, the same loop with the paper's Eq. 48 gain K = (-0.0652, -9.4429) fails: {}", e.lines().map(str::trim).collect::<Vec<_>>().join(" "));
        }
    }
    let _ = writeln!(s, "\nThe outer-loop gain is our own design (`flexarm design-outer-loop`, its defaults: y the absolute tip velocity, Eq. 22 consistent, X0 of the manoeuvre: K = {:?}); it has Eq. 48's signs and order of magnitude, and Eq. 48 costs 1.2 % more in the same problem, but it is not Eq. 48 (docs/controllers.md has the table of readings).\n", scenarios::outer_loop_design().0);
    let _ = writeln!(s, "{damping}\n");
    let _ = writeln!(s, "**Communication step.** With its modes free, joint 2 of this arm has an effective inertia near 1e-4 kg m2. The PD's rate gain of 20 N.m.s/rad then puts a closed-loop pole near -1e5 1/s, the inner loop one near -4e3 1/s, and a loop sampled at step h is unstable once |pole| h exceeds about 2. At 1 ms:\n");
    for (n, outcome) in at_1ms {
        let _ = writeln!(s, "- {n}: {outcome}");
    }
}

/// FMI 3.0 against FMI 2.0, every scenario.
fn report_fmi3(s: &mut String, fmi3: &[(&str, (f64, usize))]) {
    let _ = writeln!(s, "\n## FMI 3.0\n");
    let _ = writeln!(s, "Every scenario again with every FMU taken from its FMI 3.0 archive (`target/fmus/fmi3/`, the same binaries behind the fmi3* functions): the largest difference from the FMI 2.0 run over every recorded value.\n");
    let _ = writeln!(
        s,
        "| scenario | values compared | max difference FMI 3.0 - FMI 2.0 |"
    );
    let _ = writeln!(s, "|---|---|---|");
    for (n, (diff, count)) in fmi3 {
        let _ = writeln!(s, "| {n} | {count} | {diff:e} |");
    }
}
