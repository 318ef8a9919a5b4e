//! De Luca & Siciliano's inversion feedback (the Fig. 4 loop) when the plant's first link is
//! stiffer or softer than the controller's model says: the plant's `link[1].EI` from -1 % to
//! +1 % of the model's value, the largest joint 2 error under the 1 ms co-simulation and under
//! continuous coupling (the law evaluated at every integrator stage). The paper does not study
//! this; running both couplings tells the law's sensitivity from the sampling's.

use crate::plot::{panels_over, Panel, Series, BLUE, ORANGE};
use flexarm_master::system::Coupling;
use flexarm_master::system::Recorder;
use flexarm_master::{ParamValue, RunOptions, System};
use std::fmt::Write;
use std::path::Path;

/// The EI changes studied, in percent of the model's value.
const CHANGES: std::ops::RangeInclusive<i32> = -20..=20;
const CHANGE_STEP: f64 = 0.05;

/// One run: its largest joint 2 error [deg], or where and why it stopped.
pub enum Outcome {
    Finished(f64),
    Stopped(String),
}

pub struct Point {
    /// The plant's EI change [%] against the controller's model.
    pub change: f64,
    pub sampled: Outcome,
    pub continuous: Outcome,
}

pub struct Study {
    pub nominal: f64,
    pub points: Vec<Point>,
}

fn start_value(sys: &System, name: &str) -> Result<f64, String> {
    let (_, v) = sys
        .variables()
        .into_iter()
        .find(|(n, _)| n == name)
        .ok_or_else(|| format!("the system has no variable '{name}'"))?;
    v.start
        .as_deref()
        .and_then(|s| s.parse().ok())
        .ok_or_else(|| format!("'{name}' has no numeric start value"))
}

/// A joint 2 error past this ends a run as diverged: the loop has lost the arm, and an
/// adaptive integrator would spend minutes following the blow-up to its end.
const LOST: f64 = 45.0;

/// Keeps the largest joint 2 error of a run as its rows come, and stops the run past [`LOST`].
struct Joint2Error {
    columns: Option<(usize, usize)>,
    max: f64,
}

impl Recorder for Joint2Error {
    fn begin(&mut self, names: &[String]) -> flexarm_master::Result<()> {
        // Row 0 is the time; names are the recorded variables after it.
        let at = |n: &str| names.iter().position(|x| x == n).map(|i| i + 1);
        self.columns = at("arm.joint[2].angle").zip(at("reference.joint[2].angle"));
        match self.columns {
            Some(_) => Ok(()),
            None => Err("the system records no joint 2 angle and reference"
                .to_string()
                .into()),
        }
    }

    fn row(&mut self, row: &[f64]) -> flexarm_master::Result<()> {
        let (a, d) = self.columns.expect("begin names the columns");
        self.max = self.max.max((row[a] - row[d]).abs().to_degrees());
        if self.max > LOST {
            return Err(format!("at t = {:.3}: joint 2 error past {LOST} deg", row[0]).into());
        }
        Ok(())
    }
}

fn outcome(sys: &mut System, opts: &RunOptions) -> Result<Outcome, String> {
    sys.reset()?;
    let mut rec = Joint2Error {
        columns: None,
        max: 0.0,
    };
    Ok(match sys.run_into(opts, &mut rec) {
        Ok(()) => Outcome::Finished(rec.max),
        // The first line says where it stopped and which call; the FMU's log follows.
        Err(e) => Outcome::Stopped(String::from(e).lines().next().unwrap_or("").to_string()),
    })
}

/// Runs the study on `scenario` (the Fig. 4 SSD): `sampled` and `continuous` are the run
/// options of the two couplings; writes the figure to `png`.
pub fn run(
    scenario: &Path,
    sampled: &RunOptions,
    continuous: &RunOptions,
    png: &Path,
) -> Result<Study, String> {
    let mut cs = System::from_file(scenario)?;
    let mut me = System::from_file_coupled(scenario, Coupling::Continuous)?;
    let nominal = start_value(&cs, "controller.link[1].EI")?;
    if start_value(&cs, "arm.link[1].EI")? != nominal {
        return Err("the plant's and the controller's link 1 EI differ at the start".into());
    }
    let mut points = Vec::new();
    for k in CHANGES {
        let change = k as f64 * CHANGE_STEP;
        let with = |o: &RunOptions| RunOptions {
            overrides: vec![(
                "arm.link[1].EI".into(),
                ParamValue::Real(nominal * (1.0 + change / 100.0)),
            )],
            ..o.clone()
        };
        points.push(Point {
            change,
            sampled: outcome(&mut cs, &with(sampled))?,
            continuous: outcome(&mut me, &with(continuous))?,
        });
    }
    figure(&points, png)?;
    Ok(Study { nominal, points })
}

/// Where a lost run stopped: the time its message starts with (`at t = 0.512: ...`).
fn lost_at(message: &str) -> Option<f64> {
    let rest = message.split("at t = ").nth(1)?;
    let end = rest.find(|c: char| !(c.is_ascii_digit() || c == '.' || c == '-' || c == 'e'))?;
    rest[..end].parse().ok()
}

fn figure(points: &[Point], png: &Path) -> Result<(), String> {
    // Finished runs by their largest error; a lost run has no error to show, only when it was
    // lost: on a panel of its own.
    let line = |label: &str, color, pick: fn(&Point) -> &Outcome, finished: bool| Series {
        label: label.into(),
        points: points
            .iter()
            .filter_map(|p| match (pick(p), finished) {
                (Outcome::Finished(e), true) => Some((p.change, *e)),
                (Outcome::Stopped(m), false) => lost_at(m).map(|t| (p.change, t)),
                _ => None,
            })
            .collect(),
        dashed: color == ORANGE,
        color,
    };
    let mut lost = Panel {
        y_label: format!("lost (past {LOST} deg) at t [s]"),
        series: vec![
            line("co-simulation, 1 ms", BLUE, |p| &p.sampled, false),
            line("continuous coupling", ORANGE, |p| &p.continuous, false),
        ],
    };
    lost.series.retain(|s| !s.points.is_empty());
    let mut panels = vec![Panel {
        y_label: "max joint 2 error [deg]".into(),
        series: vec![
            line("co-simulation, 1 ms", BLUE, |p| &p.sampled, true),
            line("continuous coupling", ORANGE, |p| &p.continuous, true),
        ],
    }];
    if !lost.series.is_empty() {
        panels.push(lost);
    }
    panels_over(
        png,
        "De Luca & Siciliano, Fig. 4 loop: the plant's link 1 EI against the controller's model",
        "change of the plant's link 1 EI [%]",
        &panels,
    )
}

/// The smallest EI change of a coupling's runs from which every larger one finishes.
fn finishes_from(points: &[Point], pick: fn(&Point) -> &Outcome) -> Option<f64> {
    let last_stop = points
        .iter()
        .rposition(|p| matches!(pick(p), Outcome::Stopped(_)));
    match last_stop {
        None => points.first().map(|p| p.change),
        Some(i) => points.get(i + 1).map(|p| p.change),
    }
}

pub fn report(s: &mut String, study: &Study) {
    let _ = writeln!(s, "### Robustness of the inversion to link 1's stiffness\n");
    let _ = writeln!(s, "Not in the paper. The Fig. 4 loop with the plant's link 1 EI changed by -1 % to +1 % of the controller's model value ({:.3} N.m^2), the controller unchanged. Largest joint 2 error [deg], or where the run stopped:\n\n![EI robustness: joint 2 error against time per EI change](deluca-ei-robustness.png)\n", study.nominal);
    let _ = writeln!(
        s,
        "| EI change | co-simulation, 1 ms | continuous coupling |"
    );
    let _ = writeln!(s, "|---|---|---|");
    let cell = |o: &Outcome| match o {
        Outcome::Finished(e) => format!("{e:.2}"),
        Outcome::Stopped(m) => format!("stops: {}", m.split(": fmi").next().unwrap_or(m)),
    };
    for p in study.points.iter().step_by(2) {
        let _ = writeln!(
            s,
            "| {:+.1} % | {} | {} |",
            p.change,
            cell(&p.sampled),
            cell(&p.continuous)
        );
    }
    let from = |pick: fn(&Point) -> &Outcome| match finishes_from(&study.points, pick) {
        Some(c) => format!("{c:+.2} %"),
        None => "no change studied".into(),
    };
    let (a, b) = (
        finishes_from(&study.points, |p| &p.sampled),
        finishes_from(&study.points, |p| &p.continuous),
    );
    let verdict = match (a, b) {
        (Some(a), Some(b)) if a > *CHANGES.start() as f64 * CHANGE_STEP && (a - b).abs() <= 0.15 => {
            "both couplings lose the softer links alike: the divergence belongs to the law (the modal stiffness enters the inverse divided by joint 2's small effective inertia), not to the sampling"
        }
        _ => "the couplings differ: the sampling has a part in it",
    };
    let _ = writeln!(s, "\nEvery run finishes from an EI change of {} on with the 1 ms co-simulation and from {} with continuous coupling; {verdict}.\n", from(|p| &p.sampled), from(|p| &p.continuous));
}

#[cfg(test)]
mod tests {
    #[test]
    fn a_lost_runs_time_is_read_from_its_message() {
        let m = "at t = 0.512: joint 2 error past 45 deg";
        assert_eq!(super::lost_at(m), Some(0.512));
        assert_eq!(super::lost_at("stopped: no time"), None);
    }
}
