//! What a run records: the variables chosen (or every output), read with one get per
//! component and type per sample, and where the rows go ([`Results`] in memory, [`CsvWriter`]
//! to a file).

use super::System;
use crate::error::{Error, Result};
use model_description::{BaseType, Causality};
use std::io::Write;
use std::path::{Path, PathBuf};

/// Where a run's recorded rows go: kept in memory ([`Results`]) or streamed to a file
/// ([`CsvWriter`]). Each row is the time followed by the recorded variables.
pub trait Recorder {
    fn begin(&mut self, names: &[String]) -> Result<()>;
    fn row(&mut self, row: &[f64]) -> Result<()>;
    fn finish(&mut self) -> Result<()> {
        Ok(())
    }
    /// The run failed with `why` after the rows handed so far: keep them, said to be
    /// incomplete (in memory they simply stay).
    fn abandon(&mut self, _why: &Error) -> Result<()> {
        Ok(())
    }
}

/// At most this many rows by default (`RunOptions::max_rows`): a run that would record more
/// is refused before it starts, instead of filling memory or the disk.
pub const DEFAULT_MAX_ROWS: usize = 10_000_000;

/// The results of a run: one column per recorded variable.
#[derive(Default)]
pub struct Results {
    pub names: Vec<String>,
    pub rows: Vec<Vec<f64>>,
}

impl Recorder for Results {
    fn begin(&mut self, names: &[String]) -> Result<()> {
        self.names = names.to_vec();
        self.rows.clear();
        Ok(())
    }
    fn row(&mut self, row: &[f64]) -> Result<()> {
        self.rows.push(row.to_vec());
        Ok(())
    }
}

impl Results {
    pub fn write_csv(&self, path: &Path) -> Result<()> {
        let mut w = CsvWriter::create(path)?;
        w.begin(&self.names)?;
        for row in &self.rows {
            w.row(row)?;
        }
        w.finish()
    }

    /// A recorded column by name (`time` is the first).
    pub fn column(&self, name: &str) -> Option<Vec<f64>> {
        let i = if name == "time" {
            0
        } else {
            self.names.iter().position(|n| n == name)? + 1
        };
        Some(self.rows.iter().map(|r| r[i]).collect())
    }
}

/// Rows written to a CSV file as they come (FMPy's and pandas' format: quoted header, `time`
/// first, shortest round-trip numbers), into a temporary file beside the target that
/// [`Recorder::finish`] renames into place. A run that fails after it began recording leaves
/// every row it completed, then the line `# incomplete: <why>` ([`Recorder::abandon`]); one
/// that fails before leaves the target as it was.
pub struct CsvWriter {
    path: PathBuf,
    out: std::io::BufWriter<tempfile::NamedTempFile>,
    line: String,
    pub rows: usize,
    pub columns: usize,
    /// The file ends with `# incomplete: ...` (the run failed).
    pub incomplete: bool,
}

impl CsvWriter {
    pub fn create(path: &Path) -> Result<CsvWriter> {
        let file = atomic_file(path)?;
        Ok(CsvWriter {
            path: path.to_path_buf(),
            out: std::io::BufWriter::new(file),
            line: String::new(),
            rows: 0,
            columns: 0,
            incomplete: false,
        })
    }
    fn io(&self, source: std::io::Error) -> Error {
        Error::Io {
            what: format!("cannot write {}", self.path.display()),
            source,
        }
    }
}

impl Recorder for CsvWriter {
    fn begin(&mut self, names: &[String]) -> Result<()> {
        self.columns = names.len() + 1;
        let header: Vec<String> = std::iter::once("time")
            .chain(names.iter().map(String::as_str))
            .map(|n| format!("\"{n}\""))
            .collect();
        writeln!(self.out, "{}", header.join(",")).map_err(|e| self.io(e))
    }
    fn row(&mut self, row: &[f64]) -> Result<()> {
        self.line.clear();
        let mut buf = ryu::Buffer::new();
        for (k, x) in row.iter().enumerate() {
            if k > 0 {
                self.line.push(',');
            }
            // ryu prints the shortest text that reads back to the same double.
            self.line.push_str(if x.is_finite() {
                buf.format_finite(*x)
            } else {
                "nan"
            });
        }
        self.line.push('\n');
        self.rows += 1;
        self.out
            .write_all(self.line.as_bytes())
            .map_err(|e| self.io(e))
    }
    fn abandon(&mut self, why: &Error) -> Result<()> {
        if self.columns == 0 {
            return Ok(()); // nothing recorded: the target stays as it was
        }
        // One line, whatever the error's log holds.
        let why = why.to_string().replace(['\n', '\r'], " ");
        writeln!(self.out, "# incomplete: {why}").map_err(|e| self.io(e))?;
        self.incomplete = true;
        self.finish()
    }
    fn finish(&mut self) -> Result<()> {
        self.out.flush().map_err(|e| self.io(e))?;
        // Renamed into place once complete; a placeholder stays behind in the writer.
        let placeholder = atomic_file(&self.path)?;
        let done = std::mem::replace(self.out.get_mut(), placeholder);
        done.persist(&self.path).map_err(|e| self.io(e.error))?;
        Ok(())
    }
}

/// A new temporary file beside `path`, to be renamed into place when complete.
pub fn atomic_file(path: &Path) -> Result<tempfile::NamedTempFile> {
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    let mut b = tempfile::Builder::new();
    b.prefix(".flexarm-").suffix(".part");
    // A results file, readable as one written directly would be (not the 0600 of a temporary).
    #[cfg(unix)]
    b.permissions(std::os::unix::fs::PermissionsExt::from_mode(0o644));
    b.tempfile_in(dir).map_err(|source| Error::Io {
        what: format!("cannot create a file beside {}", path.display()),
        source,
    })
}

/// The variables of one component and type read together for a sample.
struct Group {
    component: usize,
    ty: BaseType,
    vrs: Vec<u32>,
    columns: Vec<usize>,
    reals: Vec<f64>,
    ints: Vec<i32>,
}

/// The recorded variables grouped once for the run (a run that records everything reads
/// dozens), and the row buffer: a sample allocates nothing.
pub(super) struct Sampler {
    pub names: Vec<String>,
    groups: Vec<Group>,
    row: Vec<f64>,
}

impl Sampler {
    /// The recorded variables: `outputs` (`instance.variable`), or every output of every
    /// component.
    pub fn new(sys: &System, outputs: Option<&[String]>) -> Result<Sampler> {
        let mut record: Vec<(usize, String, u32, BaseType)> = Vec::new();
        match outputs {
            Some(names) => {
                for full in names {
                    let (ci, v) = sys.resolve(full).map_err(|e| e.context("--output"))?;
                    let ty = match v.base_type {
                        Some(t @ (BaseType::Real | BaseType::Integer | BaseType::Boolean)) => t,
                        _ => {
                            return Err(format!(
                                "--output {full}: a {} variable cannot be recorded (Real, \
                                 Integer, Boolean and Enumeration ones can; FMI 3.0 Float64, \
                                 Int32 and Boolean)",
                                v.type_name
                            )
                            .into())
                        }
                    };
                    record.push((ci, full.clone(), v.value_reference, ty));
                }
            }
            None => {
                for (ci, c) in sys.components.iter().enumerate() {
                    for v in &c.fmu.info.variables {
                        // FMI 2.0 enumerations are left out of "every output" as before.
                        let recordable = matches!(
                            (v.base_type, v.type_name.as_str()),
                            (Some(BaseType::Real), _)
                                | (Some(BaseType::Integer), "Integer" | "Int32")
                                | (Some(BaseType::Boolean), _)
                        );
                        if v.causality == Causality::Output && recordable {
                            let name = format!("{}.{}", c.name, v.name);
                            let ty = v.base_type.expect("recordable");
                            record.push((ci, name, v.value_reference, ty));
                        }
                    }
                }
            }
        }
        let mut groups: Vec<Group> = Vec::new();
        for (k, (ci, _, vr, ty)) in record.iter().enumerate() {
            match groups
                .iter_mut()
                .find(|g| g.component == *ci && g.ty == *ty)
            {
                Some(g) => {
                    g.vrs.push(*vr);
                    g.columns.push(k + 1);
                }
                None => groups.push(Group {
                    component: *ci,
                    ty: *ty,
                    vrs: vec![*vr],
                    columns: vec![k + 1],
                    reals: Vec::new(),
                    ints: Vec::new(),
                }),
            }
        }
        for g in &mut groups {
            g.reals = vec![0.0; g.vrs.len()];
            g.ints = vec![0; g.vrs.len()];
        }
        Ok(Sampler {
            row: vec![0.0; record.len() + 1],
            names: record.into_iter().map(|r| r.1).collect(),
            groups,
        })
    }

    /// Reads the recorded variables at `t` and hands the row to `rec`.
    pub fn sample(&mut self, sys: &mut System, t: f64, rec: &mut dyn Recorder) -> Result<()> {
        self.row[0] = t;
        for g in &mut self.groups {
            let inst = &mut sys.components[g.component].instance;
            match g.ty {
                BaseType::Real => {
                    inst.get_real(&g.vrs, &mut g.reals)?;
                    for (c, x) in g.columns.iter().zip(&g.reals) {
                        self.row[*c] = *x;
                    }
                }
                ty => {
                    if ty == BaseType::Integer {
                        inst.get_integer(&g.vrs, &mut g.ints)?;
                    } else {
                        inst.get_boolean(&g.vrs, &mut g.ints)?;
                    }
                    for (c, x) in g.columns.iter().zip(&g.ints) {
                        self.row[*c] = f64::from(*x);
                    }
                }
            }
        }
        rec.row(&self.row)
    }
}
