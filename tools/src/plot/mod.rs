//! PNG figures (plotters, pure Rust; text in DejaVu Sans): panels of series against a shared
//! axis, for the reproduced scenarios and for `flexarm plot` ([`command`]).

pub mod command;

use plotters::prelude::*;
use std::path::Path;

pub struct Series {
    pub label: String,
    pub points: Vec<(f64, f64)>,
    pub dashed: bool,
    pub color: RGBColor,
}

pub struct Panel {
    pub y_label: String,
    pub series: Vec<Series>,
}

const FONT: &str = "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf";

/// Registers the font once; plotters' ab_glyph text needs it.
pub fn font() -> Result<(), String> {
    static DONE: std::sync::OnceLock<Result<(), String>> = std::sync::OnceLock::new();
    DONE.get_or_init(|| {
        let bytes = std::fs::read(FONT)
            .map_err(|e| format!("cannot read {FONT} ({e}); install fonts-dejavu-core"))?;
        plotters::style::register_font(
            "sans-serif",
            FontStyle::Normal,
            Box::leak(bytes.into_boxed_slice()),
        )
        .map_err(|_| format!("{FONT} is not a usable font"))
    })
    .clone()
}

pub const BLUE: RGBColor = RGBColor(31, 119, 180);
pub const ORANGE: RGBColor = RGBColor(255, 127, 14);
pub const GREEN: RGBColor = RGBColor(44, 160, 44);
pub const GREY: RGBColor = RGBColor(120, 120, 120);

/// Panels stacked vertically, sharing the time axis.
pub fn panels(path: &Path, title: &str, panels: &[Panel]) -> Result<(), String> {
    panels_over(path, title, "time [s]", panels)
}

/// Panels stacked vertically, sharing an x axis named `x_label`.
pub fn panels_over(
    path: &Path,
    title: &str,
    x_label: &str,
    panels: &[Panel],
) -> Result<(), String> {
    draw(path, title, x_label, false, panels)
}

/// [`panels_over`] with the x values given as `log10(x)`, the axis labelled in `x` itself (a
/// logarithmic axis: Bode plots).
pub fn panels_over_log_x(
    path: &Path,
    title: &str,
    x_label: &str,
    panels: &[Panel],
) -> Result<(), String> {
    draw(path, title, x_label, true, panels)
}

/// The corner of a panel whose legend box covers the fewest of its points (the legend's size
/// estimated from its labels), so that the legend hides as little of the data as it can.
fn emptiest_corner(
    panel: &Panel,
    (x0, x1): (f64, f64),
    (y0, y1): (f64, f64),
) -> SeriesLabelPosition {
    // The plotting area of a panel is about 800 x 200 pixels (900 x 260 less the axes).
    let longest = panel
        .series
        .iter()
        .map(|s| s.label.chars().count())
        .max()
        .unwrap_or(0);
    let w = ((longest as f64 * 7.5 + 40.0) / 800.0).min(1.0);
    let h = ((panel.series.len() as f64 * 18.0 + 12.0) / 200.0).min(1.0);
    let corners = [
        (SeriesLabelPosition::UpperRight, true, true),
        (SeriesLabelPosition::UpperLeft, false, true),
        (SeriesLabelPosition::LowerRight, true, false),
        (SeriesLabelPosition::LowerLeft, false, false),
    ];
    let covered = |right: bool, upper: bool| {
        let points = panel.series.iter().flat_map(|s| s.points.iter());
        points
            .filter(|(x, y)| {
                let u = (x - x0) / (x1 - x0).max(f64::MIN_POSITIVE);
                let v = (y - y0) / (y1 - y0).max(f64::MIN_POSITIVE);
                let inside_x = if right { u >= 1.0 - w } else { u <= w };
                let inside_y = if upper { v >= 1.0 - h } else { v <= h };
                inside_x && inside_y
            })
            .count()
    };
    corners
        .into_iter()
        .min_by_key(|(_, right, upper)| covered(*right, *upper))
        .map_or(SeriesLabelPosition::UpperRight, |(c, _, _)| c)
}

/// `10^v` with three significant digits, as a tick label.
fn power_of_ten(v: f64) -> String {
    let x = 10f64.powf(v);
    let digits = (2 - x.log10().floor() as i32).max(0) as usize;
    let s = format!("{x:.digits$}");
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    }
}

fn draw(
    path: &Path,
    title: &str,
    x_label: &str,
    log_x: bool,
    panels: &[Panel],
) -> Result<(), String> {
    font()?;
    let err = |e: &dyn std::fmt::Display| format!("{}: {e}", path.display());
    let height = 40 + 260 * panels.len() as u32;
    let root = BitMapBackend::new(path, (900, height)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| err(&e))?;
    let root = root
        .titled(title, ("sans-serif", 18))
        .map_err(|e| err(&e))?;
    let areas = root.split_evenly((panels.len(), 1));
    // One x range for every panel: they share the axis.
    let every = panels
        .iter()
        .flat_map(|p| p.series.iter().flat_map(|s| s.points.iter()));
    let (x0, x1) = every.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), (x, _)| {
        (a.min(*x), b.max(*x))
    });
    for (area, panel) in areas.iter().zip(panels) {
        let all = panel.series.iter().flat_map(|s| s.points.iter());
        let (mut y0, mut y1) = (f64::INFINITY, f64::NEG_INFINITY);
        for (_, y) in all {
            y0 = y0.min(*y);
            y1 = y1.max(*y);
        }
        if !(x0.is_finite() && y0.is_finite()) {
            continue;
        }
        let pad = ((y1 - y0) * 0.08).max(1e-9);
        let mut chart = ChartBuilder::on(area)
            .margin(12)
            .x_label_area_size(32)
            .y_label_area_size(70)
            .build_cartesian_2d(x0..x1, (y0 - pad)..(y1 + pad))
            .map_err(|e| err(&e))?;
        let ticks = |v: &f64| power_of_ten(*v);
        let mut mesh = chart.configure_mesh();
        mesh.x_desc(x_label)
            .y_desc(panel.y_label.as_str())
            .label_style(("sans-serif", 13));
        if log_x {
            mesh.x_label_formatter(&ticks);
        }
        mesh.draw().map_err(|e| err(&e))?;
        for s in &panel.series {
            let style = ShapeStyle {
                color: s.color.to_rgba(),
                filled: false,
                stroke_width: 2,
            };
            let drawn = if s.dashed {
                chart.draw_series(DashedLineSeries::new(s.points.iter().copied(), 6, 4, style))
            } else {
                chart.draw_series(LineSeries::new(s.points.iter().copied(), style))
            }
            .map_err(|e| err(&e))?;
            // A series without a label (a second line of the same meaning) has no legend row;
            // a dashed one's swatch is dashed too.
            if !s.label.is_empty() {
                let dashed = s.dashed;
                drawn.label(s.label.as_str()).legend(move |(x, y)| {
                    let gap = if dashed {
                        (x + 7, x + 13)
                    } else {
                        (x + 7, x + 7)
                    };
                    EmptyElement::at((0, 0))
                        + PathElement::new(vec![(x, y), (gap.0, y)], style)
                        + PathElement::new(vec![(gap.1, y), (x + 20, y)], style)
                });
            }
        }
        let corner = emptiest_corner(panel, (x0, x1), (y0 - pad, y1 + pad));
        chart
            .configure_series_labels()
            .position(corner)
            .background_style(WHITE.mix(0.8))
            .border_style(BLACK)
            .label_font(("sans-serif", 13))
            .draw()
            .map_err(|e| err(&e))?;
    }
    root.present().map_err(|e| err(&e))
}

#[cfg(test)]
mod tests {
    #[test]
    fn log_ticks_read_as_the_value() {
        assert_eq!(super::power_of_ten(0.0), "1");
        assert_eq!(super::power_of_ten(-1.0), "0.1");
        assert_eq!(super::power_of_ten(2.0), "100");
        assert_eq!(super::power_of_ten(0.5), "3.16");
    }
}
