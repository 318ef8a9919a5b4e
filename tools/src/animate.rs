//! `flexarm animate RESULT.csv --arm NAME`: the arm drawn from a result's joint angles and
//! modal coordinates (each link's deformed centre line from its mode shapes), the rigid
//! reference arm as a ghost, the tip's trace and the time, as an animated GIF.

use flexarm_master::csv::csv_fields;
use fmu_plant::arm::Arm;
use fmu_plant::config::ArmConfig;
use nalgebra::DVector;
use plotters::prelude::*;
use std::path::{Path, PathBuf};

#[derive(clap::Args, Clone, Debug)]
pub struct Options {
    /// A result CSV of `flexarm run` (or FMPy) with the arm's angles and modal coordinates.
    pub csv: PathBuf,
    /// The arm the result is of (a shipped preset).
    #[arg(long, default_value = "DeLucaSicilianoArm")]
    pub arm: String,
    /// The arm's column prefix (the component name in the system, with its dot).
    #[arg(long, default_value = "arm.")]
    pub prefix: String,
    /// The reference trajectory's prefix; its joint angles are drawn as a rigid ghost.
    #[arg(long, default_value = "reference.")]
    pub reference: String,
    #[arg(long, short, default_value = "arm.gif")]
    pub out: PathBuf,
    /// Frames per second of the animation.
    #[arg(long, default_value_t = 20.0)]
    pub fps: f64,
    /// Simulated seconds per second of animation (1: real time).
    #[arg(long, default_value_t = 1.0)]
    pub speed: f64,
    /// Deflection magnification; default: 1, or enough to make the largest tip deflection a
    /// tenth of the arm's reach when it is smaller than 2 % of it (stated on every frame).
    #[arg(long)]
    pub exaggerate: Option<f64>,
    /// Width and height of the frames [pixels].
    #[arg(long, default_value_t = 480)]
    pub size: u32,
}

/// A result table: column names and rows.
pub struct Table {
    pub names: Vec<String>,
    pub rows: Vec<Vec<f64>>,
}

impl Table {
    pub fn read(path: &Path) -> Result<Table, String> {
        let text = std::fs::read_to_string(path)
            .map_err(|e| format!("cannot read {}: {e}", path.display()))?;
        let mut lines = text.lines().filter(|l| !l.trim().is_empty());
        let names = csv_fields(lines.next().ok_or(format!("{} is empty", path.display()))?)?;
        let rows = lines
            .enumerate()
            .map(|(k, l)| {
                csv_fields(l)?
                    .iter()
                    .map(|v| v.trim().parse::<f64>())
                    .collect::<Result<Vec<_>, _>>()
                    .map_err(|_| format!("{}, row {}: not numbers", path.display(), k + 2))
            })
            .collect::<Result<Vec<_>, String>>()?;
        Ok(Table { names, rows })
    }

    fn column(&self, name: &str) -> Option<usize> {
        self.names.iter().position(|n| n == name)
    }
}

/// Where each state variable of `arm` is in `table` (`None`: not recorded, taken as 0 for a
/// modal coordinate, an error for a joint angle).
fn state_columns(arm: &Arm, table: &Table, prefix: &str) -> Result<Vec<Option<usize>>, String> {
    let mut cols = Vec::new();
    for i in 1..=arm.joints() {
        let name = format!("{prefix}joint[{i}].angle");
        cols.push(Some(
            table.column(&name).ok_or(format!("no column '{name}'"))?,
        ));
    }
    for (k, link) in arm.links.iter().enumerate() {
        for j in 1..=link.mode_count() {
            cols.push(table.column(&format!("{prefix}link[{}].mode[{j}].q", k + 1)));
        }
    }
    Ok(cols)
}

fn state(cols: &[Option<usize>], row: &[f64]) -> DVector<f64> {
    DVector::from_iterator(cols.len(), cols.iter().map(|c| c.map_or(0.0, |c| row[c])))
}

/// One frame's drawing: each link's centre line as points in the base frame.
pub type Lines = Vec<Vec<(f64, f64)>>;

/// The arm's centre lines at every row, magnified by `exaggerate`.
pub fn drawn_lines(
    arm: &Arm,
    table: &Table,
    prefix: &str,
    exaggerate: f64,
) -> Result<Vec<Lines>, String> {
    let cols = state_columns(arm, table, prefix)?;
    Ok(table
        .rows
        .iter()
        .map(|r| arm.centre_lines(&state(&cols, r), 24, exaggerate))
        .collect())
}

pub fn run(o: &Options) -> Result<(), String> {
    let config = ArmConfig::preset(&o.arm).ok_or_else(|| format!("unknown arm '{}'", o.arm))?;
    let arm = Arm::new(&config.params())?;
    let table = Table::read(&o.csv)?;
    if !(o.fps > 0.0 && o.speed > 0.0 && o.size >= 64) {
        return Err("--fps and --speed must be > 0 and --size at least 64".into());
    }
    crate::plot::font()?;
    let time = table.column("time").ok_or("no 'time' column")?;
    let reach: f64 = config.links.iter().map(|l| l.length).sum();
    let true_lines = drawn_lines(&arm, &table, &o.prefix, 1.0)?;
    // The largest distance of the deformed tip from the rigid line's end.
    let rigid = drawn_lines(&Arm::new(&config.params().rigid())?, &table, &o.prefix, 1.0)?;
    let largest = true_lines
        .iter()
        .zip(&rigid)
        .map(|(a, b)| {
            let (ta, tb) = (
                a.last().unwrap().last().unwrap(),
                b.last().unwrap().last().unwrap(),
            );
            (ta.0 - tb.0).hypot(ta.1 - tb.1)
        })
        .fold(0.0, f64::max);
    let factor = o
        .exaggerate
        .unwrap_or(if largest > 0.0 && largest < 0.02 * reach {
            let f = 0.1 * reach / largest;
            let p = 10f64.powf(f.log10().floor());
            (f / p).round() * p
        } else {
            1.0
        });
    let lines = drawn_lines(&arm, &table, &o.prefix, factor)?;
    let ghost_cols: Option<Vec<usize>> = (1..=arm.joints())
        .map(|i| table.column(&format!("{}joint[{i}].angle", o.reference)))
        .collect();
    let t0 = table.rows.first().ok_or("no rows")?[time];
    let t1 = table.rows.last().ok_or("no rows")?[time];
    let frames = (((t1 - t0) / o.speed) * o.fps).floor() as usize + 1;
    // The frame fitted to where the arm goes (its drawn lines and the ghost over the whole
    // run, and the base), square so that lengths read the same both ways.
    let mut bounds = Bounds::around((0.0, 0.0));
    lines
        .iter()
        .flatten()
        .flatten()
        .for_each(|p| bounds.add(*p));
    let ghosts: Vec<Vec<(f64, f64)>> = match &ghost_cols {
        Some(cols) => table
            .rows
            .iter()
            .map(|r| {
                let mut q = DVector::zeros(arm.ndof());
                for (k, c) in cols.iter().enumerate() {
                    q[k] = r[*c];
                }
                std::iter::once((0.0, 0.0))
                    .chain(
                        arm.centre_lines(&q, 1, 0.0)
                            .iter()
                            .map(|l| *l.last().unwrap()),
                    )
                    .collect()
            })
            .collect(),
        None => Vec::new(),
    };
    ghosts.iter().flatten().for_each(|p| bounds.add(*p));
    let ((x0, x1), (y0, y1)) = bounds.square(0.08 * reach);
    let scale = if factor == 1.0 {
        "deflection true size".to_string()
    } else {
        format!("deflection x{factor}")
    };
    // Drawn at twice the size and averaged down: plotters' bitmap lines are not anti-aliased.
    let (w, h) = (o.size, o.size);
    let mut big = vec![0u8; (4 * w * h * 3) as usize];
    let mut gif = GifWriter::new(&o.out, w, h, o.fps)?;
    let err = |e: &dyn std::fmt::Display| format!("{}: {e}", o.out.display());
    let mut trace: Vec<(f64, f64)> = Vec::new();
    let mut row = 0;
    for f in 0..frames {
        let t = t0 + f as f64 * o.speed / o.fps;
        while row + 1 < table.rows.len() && table.rows[row + 1][time] <= t + 1e-12 {
            row += 1;
            trace.push(*lines[row].last().unwrap().last().unwrap());
        }
        {
            let root = BitMapBackend::with_buffer(&mut big, (2 * w, 2 * h)).into_drawing_area();
            root.fill(&WHITE).map_err(|e| err(&e))?;
            let mut chart = ChartBuilder::on(&root)
                .margin(16)
                .x_label_area_size(56)
                .y_label_area_size(76)
                .caption(
                    format!("{}   t = {:.2} s   {scale}", o.arm, table.rows[row][time]),
                    ("sans-serif", 30),
                )
                .build_cartesian_2d(x0..x1, y0..y1)
                .map_err(|e| err(&e))?;
            chart
                .configure_mesh()
                .x_desc("x [m]")
                .y_desc("y [m]")
                .label_style(("sans-serif", 24))
                .light_line_style(RGBColor(242, 242, 242))
                .bold_line_style(RGBColor(215, 215, 215))
                .draw()
                .map_err(|e| err(&e))?;
            if let Some(ghost) = ghosts.get(row) {
                chart
                    .draw_series(LineSeries::new(
                        ghost.iter().copied(),
                        RGBColor(190, 190, 190).stroke_width(6),
                    ))
                    .map_err(|e| err(&e))?;
            }
            chart
                .draw_series(LineSeries::new(
                    trace.iter().copied(),
                    RGBColor(230, 120, 0).stroke_width(2),
                ))
                .map_err(|e| err(&e))?;
            for (k, l) in lines[row].iter().enumerate() {
                let colour = if k % 2 == 0 {
                    RGBColor(30, 90, 200)
                } else {
                    RGBColor(20, 150, 90)
                };
                chart
                    .draw_series(LineSeries::new(l.iter().copied(), colour.stroke_width(8)))
                    .map_err(|e| err(&e))?;
            }
            root.present().map_err(|e| err(&e))?;
        }
        gif.frame(&halved(&big, w, h))?;
    }
    println!(
        "wrote {} ({frames} frames at {} fps, deflection x{factor})",
        o.out.display(),
        o.fps
    );
    Ok(())
}

/// The smallest box holding every point added.
struct Bounds {
    x: (f64, f64),
    y: (f64, f64),
}

impl Bounds {
    fn around((x, y): (f64, f64)) -> Bounds {
        Bounds {
            x: (x, x),
            y: (y, y),
        }
    }

    fn add(&mut self, (x, y): (f64, f64)) {
        if x.is_finite() && y.is_finite() {
            self.x = (self.x.0.min(x), self.x.1.max(x));
            self.y = (self.y.0.min(y), self.y.1.max(y));
        }
    }

    /// A square of the larger side plus `margin` each way, centred on the box.
    fn square(&self, margin: f64) -> ((f64, f64), (f64, f64)) {
        let half = 0.5 * (self.x.1 - self.x.0).max(self.y.1 - self.y.0) + margin;
        let (cx, cy) = (0.5 * (self.x.0 + self.x.1), 0.5 * (self.y.0 + self.y.1));
        ((cx - half, cx + half), (cy - half, cy + half))
    }
}

/// An RGB picture of `2w x 2h` averaged down to `w x h` (each pixel the mean of four).
fn halved(big: &[u8], w: u32, h: u32) -> Vec<u8> {
    let (w, h) = (w as usize, h as usize);
    let mut out = vec![0u8; w * h * 3];
    for y in 0..h {
        for x in 0..w {
            for c in 0..3 {
                let at = |dx: usize, dy: usize| {
                    u32::from(big[((2 * y + dy) * 2 * w + 2 * x + dx) * 3 + c])
                };
                out[(y * w + x) * 3 + c] =
                    ((at(0, 0) + at(1, 0) + at(0, 1) + at(1, 1) + 2) / 4) as u8;
            }
        }
    }
    out
}

/// An animated GIF written frame by frame, looping.
struct GifWriter {
    encoder: gif::Encoder<std::io::BufWriter<std::fs::File>>,
    size: (u16, u16),
    /// Frame delay in hundredths of a second.
    delay: u16,
    path: PathBuf,
}

impl GifWriter {
    fn new(path: &Path, w: u32, h: u32, fps: f64) -> Result<GifWriter, String> {
        let err = |e: &dyn std::fmt::Display| format!("{}: {e}", path.display());
        let size = (
            u16::try_from(w).map_err(|e| err(&e))?,
            u16::try_from(h).map_err(|e| err(&e))?,
        );
        let file = std::fs::File::create(path).map_err(|e| err(&e))?;
        let mut encoder = gif::Encoder::new(std::io::BufWriter::new(file), size.0, size.1, &[])
            .map_err(|e| err(&e))?;
        encoder
            .set_repeat(gif::Repeat::Infinite)
            .map_err(|e| err(&e))?;
        Ok(GifWriter {
            encoder,
            size,
            delay: (100.0 / fps).round().max(1.0) as u16,
            path: path.to_path_buf(),
        })
    }

    fn frame(&mut self, rgb: &[u8]) -> Result<(), String> {
        let mut frame = gif::Frame::from_rgb_speed(self.size.0, self.size.1, rgb, 10);
        frame.delay = self.delay;
        self.encoder
            .write_frame(&frame)
            .map_err(|e| format!("{}: {e}", self.path.display()))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use flexarm_master::{RunOptions, System};

    /// The drawn tip is the FMU's own `link[2].tip.x/y`, at every recorded row.
    #[test]
    fn the_drawn_tip_is_the_fmus_tip() {
        let root = crate::checkout::workspace_root();
        let mut sys = System::from_file(&root.join("scenarios/deluca-fig4.ssd"))
            .expect("the scenario loads (run `flexarm package` first)");
        let r = sys
            .run(&RunOptions {
                stop: Some(3.0),
                quiet: true,
                ..Default::default()
            })
            .expect("runs");
        let dir = tempfile::tempdir().unwrap();
        let csv = dir.path().join("r.csv");
        r.write_csv(&csv).unwrap();
        let table = Table::read(&csv).unwrap();
        let arm = Arm::new(&ArmConfig::preset("DeLucaSicilianoArm").unwrap().params()).unwrap();
        let lines = drawn_lines(&arm, &table, "arm.", 1.0).unwrap();
        let (cx, cy) = (
            table.column("arm.link[2].tip.x").unwrap(),
            table.column("arm.link[2].tip.y").unwrap(),
        );
        let mut moved = 0.0f64;
        for (row, l) in table.rows.iter().zip(&lines) {
            let tip = l.last().unwrap().last().unwrap();
            assert!((tip.0 - row[cx]).abs() < 1e-12 && (tip.1 - row[cy]).abs() < 1e-12);
            moved = moved.max((row[cy]).abs());
        }
        assert!(moved > 0.1, "the arm moved");
        // And the animation is written, of a sensible size.
        let gif = dir.path().join("a.gif");
        run(&Options {
            csv,
            arm: "DeLucaSicilianoArm".into(),
            prefix: "arm.".into(),
            reference: "reference.".into(),
            out: gif.clone(),
            fps: 10.0,
            speed: 1.0,
            exaggerate: None,
            size: 240,
        })
        .unwrap();
        let size = std::fs::metadata(&gif).unwrap().len();
        assert!(size > 10_000 && size < 5_000_000, "{size} bytes");
    }
}
