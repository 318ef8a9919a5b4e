//! `flexarm plot RESULT.csv... --columns NAME...`: columns of results against time, several
//! files overlaid, one panel per unit (the units read from our committed model descriptions
//! where a column names one of our variables).

use super::{panels, Panel, Series, BLUE, GREEN, GREY, ORANGE};
use crate::animate::Table;
use plotters::style::RGBColor;
use std::path::{Path, PathBuf};

#[derive(clap::Args, Debug)]
pub struct Options {
    /// Result files (`flexarm run -o`, FMPy's `--output-file`): a `time` column, then one
    /// column per variable.
    #[arg(required = true)]
    pub results: Vec<PathBuf>,
    /// A column to draw (repeat for more), e.g. `arm.joint[1].angle`; every column of every
    /// file that has it.
    #[arg(long = "columns", short = 'c', required = true)]
    pub columns: Vec<String>,
    /// The PNG to write.
    #[arg(short, long, default_value = "plot.png")]
    pub out: PathBuf,
    /// The figure's title (default: the files' names).
    #[arg(long)]
    pub title: Option<String>,
}

const COLORS: [RGBColor; 6] = [
    BLUE,
    ORANGE,
    GREEN,
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    GREY,
];

/// The unit of `column` from our model descriptions: the variable after the instance name
/// (`arm.joint[1].angle` -> `joint[1].angle`), or the whole name (FMPy's results), when every
/// model that declares it agrees.
fn unit_of(column: &str, models: &[model_description::read::ModelInfo]) -> Option<String> {
    let candidates = [Some(column), column.split_once('.').map(|(_, v)| v)];
    for name in candidates.into_iter().flatten() {
        let units: Vec<&str> = models
            .iter()
            .filter_map(|m| m.variable(name))
            .filter_map(|v| v.unit.as_deref())
            .collect();
        if let Some(first) = units.first() {
            if units.iter().all(|u| u == first) {
                return Some(first.to_string());
            }
        }
    }
    None
}

pub fn run(o: &Options) -> Result<(), String> {
    let tables: Vec<(String, Table)> = o
        .results
        .iter()
        .map(|p| Ok((shown(p), Table::read(p)?)))
        .collect::<Result<_, String>>()?;
    for (name, t) in &tables {
        if t.names.first().map(|n| n.trim()) != Some("time") {
            return Err(format!("{name}: the first column must be 'time'"));
        }
    }
    let models = crate::checkout::committed_models().unwrap_or_default();
    // One panel per unit, in the order the columns were asked for.
    let mut groups: Vec<(String, Vec<Series>)> = Vec::new();
    let several = tables.len() > 1;
    let mut k = 0;
    for column in &o.columns {
        let mut found = false;
        for (name, t) in &tables {
            let Some(c) = t.names.iter().position(|n| n == column) else {
                continue;
            };
            found = true;
            let unit = unit_of(column, &models).unwrap_or_else(|| "-".into());
            let label = if several {
                format!("{column} ({name})")
            } else {
                column.clone()
            };
            let series = Series {
                label,
                points: t.rows.iter().map(|r| (r[0], r[c])).collect(),
                dashed: false,
                color: COLORS[k % COLORS.len()],
            };
            k += 1;
            match groups.iter_mut().find(|(u, _)| *u == unit) {
                Some((_, s)) => s.push(series),
                None => groups.push((unit, vec![series])),
            }
        }
        if !found {
            let have: Vec<&str> = tables[0]
                .1
                .names
                .iter()
                .skip(1)
                .map(String::as_str)
                .collect();
            return Err(format!(
                "no file has a column '{column}' (the first has {})",
                have.join(", ")
            ));
        }
    }
    let panels_: Vec<Panel> = groups
        .into_iter()
        .map(|(unit, series)| Panel {
            y_label: format!("[{unit}]"),
            series,
        })
        .collect();
    let title = o.title.clone().unwrap_or_else(|| {
        tables
            .iter()
            .map(|(n, _)| n.as_str())
            .collect::<Vec<_>>()
            .join(", ")
    });
    panels(&o.out, &title, &panels_)?;
    let said: Vec<String> = panels_
        .iter()
        .map(|p| format!("{} {}", p.y_label, p.series.len()))
        .collect();
    println!("wrote {} (panels: {})", o.out.display(), said.join(", "));
    Ok(())
}

fn shown(p: &Path) -> String {
    p.file_name()
        .map(|f| f.to_string_lossy().into_owned())
        .unwrap_or_else(|| p.display().to_string())
}
