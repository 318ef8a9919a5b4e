//! `flexarm linearize`: an FMU's linearisation about an operating point (A, B, C, D from its
//! exact directional derivatives, `flexarm_master::linearize`), its modes on stdout, the
//! matrices as JSON, and a Bode plot of one input-output pair.

use crate::plot::{self, Panel, Series};
use flexarm_master::linearize::{linearize_fmu, Linearization, Method, Options as At};
use flexarm_master::system::Coupling;
use flexarm_master::{RunOptions, System};
use serde_json::json;
use std::path::{Path, PathBuf};

#[derive(clap::Args)]
pub struct Options {
    /// The Model Exchange FMU (.fmu or unpacked folder), or a system of them (.ssd, .ssp)
    /// linearised as a whole through its connections.
    fmu: PathBuf,
    /// Time of the operating point: the state reached from the initial state with the inputs
    /// held (default: the initial state).
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    at: f64,
    /// Set a parameter, start value or input before initialisation: variable=value, the FMU's
    /// own names (e.g. 'joint[1].angle=0.3'), instance.variable=value for a system
    /// (repeatable).
    #[arg(long = "set", value_name = "VAR=VALUE")]
    set: Vec<String>,
    /// The inputs u, comma separated (default: every continuous Real input).
    #[arg(long, value_delimiter = ',')]
    inputs: Option<Vec<String>>,
    /// The outputs y, comma separated (default: every Real output).
    #[arg(long, value_delimiter = ',')]
    outputs: Option<Vec<String>>,
    /// Central differences even if the FMU provides directional derivatives.
    #[arg(long)]
    finite_differences: bool,
    /// The frequency response of one pair, INPUT:OUTPUT: with `-o x.png` its Bode plot;
    /// with a JSON output its samples join the JSON.
    #[arg(long, value_name = "INPUT:OUTPUT")]
    bode: Option<String>,
    /// The JSON of A, B, C, D (row-major), the names, eigenvalues and modes; or, ending in
    /// .png, the Bode plot of --bode.
    #[arg(long, short, default_value = "lin.json")]
    out: PathBuf,
}

/// `n` angular frequencies [rad/s], log-spaced over the modes' range (a decade beyond each
/// end), or 0.1 to 1000 rad/s without modes.
fn frequencies(lin: &Linearization, n: usize) -> Vec<f64> {
    let w: Vec<f64> = lin
        .modes()
        .iter()
        .map(|m| 2.0 * std::f64::consts::PI * m.frequency)
        .filter(|w| *w > 1e-9)
        .collect();
    let (lo, hi) = match (
        w.iter().copied().reduce(f64::min),
        w.iter().copied().reduce(f64::max),
    ) {
        (Some(lo), Some(hi)) => (lo / 10.0, hi * 10.0),
        _ => (0.1, 1000.0),
    };
    let (a, b) = (lo.log10(), hi.log10());
    (0..n)
        .map(|k| 10f64.powf(a + (b - a) * k as f64 / (n - 1) as f64))
        .collect()
}

fn rows(m: &nalgebra::DMatrix<f64>) -> Vec<Vec<f64>> {
    m.row_iter().map(|r| r.iter().copied().collect()).collect()
}

pub fn run(o: Options) -> Result<(), String> {
    let system = o
        .fmu
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("ssd") || e.eq_ignore_ascii_case("ssp"));
    let form = if system {
        "instance.variable"
    } else {
        "variable"
    };
    let sets = o
        .set
        .iter()
        .map(|s| crate::parse_set(s, form))
        .collect::<Result<Vec<_>, _>>()?;
    let plot_out = o
        .out
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("png"));
    if plot_out && o.bode.is_none() {
        return Err("-o .png draws a Bode plot: give --bode INPUT:OUTPUT".into());
    }
    let pair = match &o.bode {
        None => None,
        Some(b) => Some(
            b.split_once(':')
                .map(|(i, y)| (i.trim().to_string(), y.trim().to_string()))
                .ok_or(format!("--bode '{b}' is not INPUT:OUTPUT"))?,
        ),
    };
    let lin = if system {
        let mut sys =
            System::from_file_coupled(&o.fmu, Coupling::Continuous).map_err(|e| e.to_string())?;
        let run = RunOptions {
            overrides: sets,
            quiet: true,
            ..RunOptions::default()
        };
        sys.linearize(
            &run,
            o.at,
            (o.inputs.as_deref(), o.outputs.as_deref()),
            o.finite_differences,
        )
        .map_err(|e| e.to_string())?
    } else {
        let at = At {
            at: o.at,
            sets,
            inputs: o.inputs.clone(),
            outputs: o.outputs.clone(),
            finite_differences: o.finite_differences,
        };
        linearize_fmu(&o.fmu, &at).map_err(|e| e.to_string())?
    };
    print_modes(&o.fmu, &lin);
    let response = match &pair {
        None => None,
        Some((i, y)) => {
            let w = frequencies(&lin, 400);
            let g = lin
                .frequency_response(i, y, &w)
                .map_err(|e| e.to_string())?;
            Some((i, y, w, g))
        }
    };
    if plot_out {
        let (i, y, w, g) = response.expect("checked above");
        bode_plot(&o.out, &o.fmu, (i, y), &w, &g)?;
    } else {
        let mut doc = json!({
            "fmu": o.fmu.display().to_string(),
            "time": lin.time,
            "jacobian": match lin.method {
                Method::Exact => "directional derivatives",
                Method::CentralDifferences => "central differences",
            },
            "states": lin.states, "inputs": lin.inputs, "outputs": lin.outputs,
            "x0": lin.x0, "u0": lin.u0, "y0": lin.y0,
            "A": rows(&lin.a), "B": rows(&lin.b), "C": rows(&lin.c), "D": rows(&lin.d),
            "eigenvalues": lin.eigenvalues().iter().map(|l| json!({"re": l.re, "im": l.im})).collect::<Vec<_>>(),
            "modes": lin.modes().iter().map(|m| json!({
                "frequency_hz": m.frequency, "damping": m.damping,
                "eigenvalue": {"re": m.eigenvalue.re, "im": m.eigenvalue.im},
            })).collect::<Vec<_>>(),
        });
        if let Some((i, y, w, g)) = &response {
            doc["frequency_response"] = json!({
                "units": "omega in rad/s, frequency_hz in Hz (omega / 2 pi); re + i im: the complex gain, output unit per input unit",
                "input": i, "output": y, "omega": w,
                "frequency_hz": w.iter().map(|w| w / (2.0 * std::f64::consts::PI)).collect::<Vec<_>>(),
                "re": g.iter().map(|c| c.re).collect::<Vec<_>>(),
                "im": g.iter().map(|c| c.im).collect::<Vec<_>>(),
            });
        }
        let text = serde_json::to_string_pretty(&doc).map_err(|e| e.to_string())?;
        std::fs::write(&o.out, text + "\n")
            .map_err(|e| format!("cannot write {}: {e}", o.out.display()))?;
    }
    println!("wrote {}", o.out.display());
    Ok(())
}

fn print_modes(fmu: &Path, lin: &Linearization) {
    let how = match lin.method {
        Method::Exact => "exact directional derivatives",
        Method::CentralDifferences => "central differences",
    };
    println!(
        "{} at t = {} ({how}): {} states, {} inputs, {} outputs",
        fmu.display(),
        lin.time,
        lin.states.len(),
        lin.inputs.len(),
        lin.outputs.len()
    );
    println!(
        "{:>4}  {:>14}  {:>10}  eigenvalue",
        "mode", "frequency [Hz]", "damping"
    );
    for (k, m) in lin.modes().iter().enumerate() {
        let damping = m.damping.map_or("-".to_string(), |z| format!("{z:.6}"));
        println!(
            "{:>4}  {:>14.6}  {:>10}  {:.6e} {:+.6e}i",
            k + 1,
            m.frequency,
            damping,
            m.eigenvalue.re,
            m.eigenvalue.im
        );
    }
}

fn bode_plot(
    path: &Path,
    fmu: &Path,
    (input, output): (&str, &str),
    w: &[f64],
    g: &[nalgebra::Complex<f64>],
) -> Result<(), String> {
    let hz = |w: f64| (w / (2.0 * std::f64::consts::PI)).log10();
    let mut phase: Vec<f64> = g.iter().map(|c| c.arg().to_degrees()).collect();
    // Unwrapped, so that the phase reads continuously through the resonances.
    for k in 1..phase.len() {
        while phase[k] - phase[k - 1] > 180.0 {
            phase[k] -= 360.0;
        }
        while phase[k] - phase[k - 1] < -180.0 {
            phase[k] += 360.0;
        }
    }
    let series = |label: &str, points: Vec<(f64, f64)>| Series {
        label: label.to_string(),
        points,
        dashed: false,
        color: plot::BLUE,
    };
    let name = fmu
        .file_stem()
        .map_or("FMU".into(), |s| s.to_string_lossy().into_owned());
    plot::panels_over_log_x(
        path,
        &format!("{name}: {input} -> {output}"),
        "frequency [Hz] (log scale)",
        &[
            Panel {
                y_label: "magnitude [dB]".into(),
                series: vec![series(
                    "|G|",
                    w.iter()
                        .zip(g)
                        .map(|(w, c)| (hz(*w), 20.0 * c.norm().log10()))
                        .collect(),
                )],
            },
            Panel {
                y_label: "phase [deg]".into(),
                series: vec![series(
                    "arg G",
                    w.iter().zip(&phase).map(|(w, p)| (hz(*w), *p)).collect(),
                )],
            },
        ],
    )
}
