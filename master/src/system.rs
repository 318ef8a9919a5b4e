//! A system of connected FMU instances and the fixed-step co-simulation that runs it.
//!
//! Connections are checked when the system is built (component and variable exist, output to
//! input, same type, one source per input). The evaluation order follows the direct
//! feedthrough of each FMU's ModelStructure: a component whose outputs depend directly on an
//! input comes after that input's source; a cycle of such dependencies is an algebraic loop and
//! is refused.
//!
//! - **Jacobi**: at `t_k` the connected values are propagated in that order (so feedthrough
//!   outputs see their inputs at `t_k`), every input is set, then all components step.
//! - **Gauss-Seidel**: components set their inputs and step one after the other in that order,
//!   each seeing the values its predecessors reached at `t_{k+1}`.

use crate::fmu::{Fmu, Instance};
use crate::model::VarType;
use crate::ssd::{ParamValue, SystemDescription};
use nalgebra::DVector;
use ode::{integrate, Method, Rhs, Solver};
use std::collections::HashMap;
use std::io::Write;
use std::path::Path;
use std::sync::Arc;
use std::time::Instant;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Algorithm {
    GaussSeidel,
    Jacobi,
}

impl std::str::FromStr for Algorithm {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "gauss-seidel" | "gs" => Ok(Algorithm::GaussSeidel),
            "jacobi" => Ok(Algorithm::Jacobi),
            _ => Err(format!("unknown algorithm '{s}' (gauss-seidel or jacobi)")),
        }
    }
}

/// How the FMUs are coupled (fixed when the system is built: it decides how they are
/// instantiated).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Coupling {
    /// Co-Simulation: inputs held over each communication step (Jacobi or Gauss-Seidel).
    #[default]
    CoSimulation,
    /// Model Exchange: the master integrates every FMU's states as one ODE, propagating
    /// outputs to inputs at every stage of its integrator.
    Continuous,
}

impl std::str::FromStr for Coupling {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "co-simulation" | "cs" => Ok(Coupling::CoSimulation),
            "continuous" | "me" => Ok(Coupling::Continuous),
            _ => Err(format!(
                "unknown coupling '{s}' (co-simulation or continuous)"
            )),
        }
    }
}

/// Run settings; `None` falls back to the system description, then the first FMU's
/// DefaultExperiment.
#[derive(Clone, Debug, Default)]
pub struct RunOptions {
    pub start: Option<f64>,
    pub stop: Option<f64>,
    pub step: Option<f64>,
    pub output_interval: Option<f64>,
    pub algorithm: Option<Algorithm>,
    /// `instance.variable = value` applied after the description's parameters.
    pub overrides: Vec<(String, ParamValue)>,
    /// Record only these `instance.variable` (default: every output of every component).
    pub outputs: Option<Vec<String>>,
    pub quiet: bool,
    /// Refuse a run that would record more rows (default [`DEFAULT_MAX_ROWS`]).
    pub max_rows: Option<usize>,
    /// Continuous coupling: adaptive Dormand-Prince with this tolerance (relative and
    /// absolute) and steps of at most the communication step; `None`: fixed-step RK4 at the
    /// communication step.
    pub tolerance: Option<f64>,
}

/// Values of one base type moved along connections from one component to another.
#[derive(Clone, Debug)]
struct Link {
    src: usize,
    dst: usize,
    ty: VarType,
    src_vrs: Vec<u32>,
    dst_vrs: Vec<u32>,
}

struct Component {
    name: String,
    fmu: Arc<Fmu>,
    instance: Instance,
}

/// Where a run's recorded rows go: kept in memory ([`Results`]) or streamed to a file
/// ([`CsvWriter`]). Each row is the time followed by the recorded variables.
pub trait Recorder {
    fn begin(&mut self, names: &[String]) -> Result<(), String>;
    fn row(&mut self, row: &[f64]) -> Result<(), String>;
    fn finish(&mut self) -> Result<(), String> {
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
    fn begin(&mut self, names: &[String]) -> Result<(), String> {
        self.names = names.to_vec();
        self.rows.clear();
        Ok(())
    }
    fn row(&mut self, row: &[f64]) -> Result<(), String> {
        self.rows.push(row.to_vec());
        Ok(())
    }
}

/// Rows written to a CSV file as they come (FMPy's and pandas' format: quoted header, `time`
/// first, shortest round-trip numbers).
pub struct CsvWriter {
    path: std::path::PathBuf,
    out: std::io::BufWriter<std::fs::File>,
    line: String,
    pub rows: usize,
    pub columns: usize,
}

impl CsvWriter {
    pub fn create(path: &Path) -> Result<CsvWriter, String> {
        let file = std::fs::File::create(path)
            .map_err(|e| format!("cannot create {}: {e}", path.display()))?;
        Ok(CsvWriter {
            path: path.to_path_buf(),
            out: std::io::BufWriter::new(file),
            line: String::new(),
            rows: 0,
            columns: 0,
        })
    }
    fn io(&self, e: std::io::Error) -> String {
        format!("cannot write {}: {e}", self.path.display())
    }
}

impl Recorder for CsvWriter {
    fn begin(&mut self, names: &[String]) -> Result<(), String> {
        self.columns = names.len() + 1;
        let header: Vec<String> = std::iter::once("time")
            .chain(names.iter().map(String::as_str))
            .map(|n| format!("\"{n}\""))
            .collect();
        writeln!(self.out, "{}", header.join(",")).map_err(|e| self.io(e))
    }
    fn row(&mut self, row: &[f64]) -> Result<(), String> {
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
    fn finish(&mut self) -> Result<(), String> {
        self.out.flush().map_err(|e| self.io(e))
    }
}

impl Results {
    pub fn write_csv(&self, path: &Path) -> Result<(), String> {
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

pub struct System {
    name: String,
    components: Vec<Component>,
    links: Vec<Link>,
    /// Evaluation order (indices into `components`), and each component's place in it.
    order: Vec<usize>,
    rank: Vec<usize>,
    /// Links into each component.
    incoming: Vec<Vec<usize>>,
    /// Links out of each component.
    outgoing: Vec<Vec<usize>>,
    /// Last values read for each link's sources.
    cache: Vec<Vec<f64>>,
    /// Scratch for Integer and Boolean links (the cache holds every value as f64), so that
    /// the exchange allocates nothing per step.
    ints: Vec<i32>,
    settings: crate::ssd::Settings,
    parameters: Vec<(usize, String, ParamValue)>,
    coupling: Coupling,
    /// Continuous states of each component (continuous coupling).
    state_counts: Vec<usize>,
    /// The unpacked `.ssp` the FMUs came from, removed with the system.
    _unpacked: Option<crate::temp::TempDir>,
}

fn kind_of(ty: VarType) -> Result<VarType, String> {
    match ty {
        VarType::Real | VarType::Integer | VarType::Boolean => Ok(ty),
        other => Err(format!("{other:?} connections are not supported")),
    }
}

/// The connectors an SSD declares for a component must be what its FMU has: a variable of
/// that name, with the causality the SSP kind stands for and the declared type.
fn check_connectors(
    c: &crate::ssd::Component,
    info: &crate::model::ModelInfo,
) -> Result<(), String> {
    for k in &c.connectors {
        let at = format!("component '{}', connector '{}'", c.name, k.name);
        let causality = match k.kind.as_str() {
            "input" | "output" | "parameter" | "calculatedParameter" => k.kind.as_str(),
            other => {
                return Err(format!(
                    "{at}: kind '{other}' is not one of input, output, parameter, \
                     calculatedParameter (SSP 1.0 kinds an FMI 2 variable can have)"
                ))
            }
        };
        let v = info.variable(&k.name).ok_or(format!(
            "{at}: the FMU {} has no variable '{}'",
            info.model_identifier, k.name
        ))?;
        if v.causality != causality {
            return Err(format!(
                "{at}: declared kind '{causality}', but the FMU's variable is a {}",
                v.causality
            ));
        }
        if !k.ty.is_empty() && k.ty != format!("{:?}", v.ty) {
            return Err(format!(
                "{at}: declared type ssc:{}, but the FMU's variable is {:?}",
                k.ty, v.ty
            ));
        }
    }
    Ok(())
}

impl System {
    /// Loads every FMU the description names (paths relative to `base`) and checks the wiring.
    pub fn build(desc: &SystemDescription, base: &Path) -> Result<System, String> {
        Self::build_coupled(desc, base, Coupling::CoSimulation)
    }

    /// As [`System::build`], with the FMUs instantiated for `coupling`.
    pub fn build_coupled(
        desc: &SystemDescription,
        base: &Path,
        coupling: Coupling,
    ) -> Result<System, String> {
        crate::log::install();
        let mut fmus: HashMap<String, Arc<Fmu>> = HashMap::new();
        let mut components = Vec::new();
        let mut parameters = Vec::new();
        for (k, c) in desc.components.iter().enumerate() {
            if desc.components[..k].iter().any(|o| o.name == c.name) {
                return Err(format!("two components are named '{}'", c.name));
            }
            let fmu = match fmus.get(&c.source) {
                Some(f) => f.clone(),
                None => {
                    let f = Arc::new(
                        Fmu::load(&base.join(&c.source))
                            .map_err(|e| format!("component '{}': {e}", c.name))?,
                    );
                    fmus.insert(c.source.clone(), f.clone());
                    f
                }
            };
            check_connectors(c, &fmu.info)?;
            let instance = match coupling {
                Coupling::CoSimulation => fmu.instantiate(&c.name, false)?,
                Coupling::Continuous => fmu
                    .instantiate_model_exchange(&c.name, false)
                    .map_err(|e| format!("component '{}': {e}", c.name))?,
            };
            for (p, v) in &c.parameters {
                parameters.push((k, p.clone(), v.clone()));
            }
            components.push(Component {
                name: c.name.clone(),
                fmu,
                instance,
            });
        }
        let index = |name: &str| components.iter().position(|c: &Component| c.name == name);
        let mut links: Vec<Link> = Vec::new();
        let mut driven: HashMap<(usize, u32), String> = HashMap::new();
        // edges[a] contains b when b's outputs depend directly on an input driven by a.
        let mut edges = vec![Vec::<usize>::new(); components.len()];
        for conn in &desc.connections {
            let what = format!(
                "connection {}.{} -> {}.{}",
                conn.start_element, conn.start_connector, conn.end_element, conn.end_connector
            );
            let src = index(&conn.start_element)
                .ok_or(format!("{what}: no component '{}'", conn.start_element))?;
            let dst = index(&conn.end_element)
                .ok_or(format!("{what}: no component '{}'", conn.end_element))?;
            let si = &components[src].fmu.info;
            let di = &components[dst].fmu.info;
            let sv = si.variable(&conn.start_connector).ok_or(format!(
                "{what}: {} has no variable '{}'",
                conn.start_element, conn.start_connector
            ))?;
            let dv = di.variable(&conn.end_connector).ok_or(format!(
                "{what}: {} has no variable '{}'",
                conn.end_element, conn.end_connector
            ))?;
            if !matches!(
                sv.causality.as_str(),
                "output" | "calculatedParameter" | "parameter"
            ) {
                return Err(format!(
                    "{what}: the start '{}' is an {}, not an output",
                    sv.name, sv.causality
                ));
            }
            if dv.causality != "input" {
                return Err(format!(
                    "{what}: the end '{}' is a {}, not an input",
                    dv.name, dv.causality
                ));
            }
            if sv.ty != dv.ty {
                return Err(format!(
                    "{what}: type mismatch ({:?} -> {:?})",
                    sv.ty, dv.ty
                ));
            }
            let ty = kind_of(sv.ty).map_err(|e| format!("{what}: {e}"))?;
            if let Some(prev) = driven.insert((dst, dv.vr), what.clone()) {
                return Err(format!("{what}: the input is already driven by {prev}"));
            }
            match links
                .iter_mut()
                .find(|l| l.src == src && l.dst == dst && l.ty == ty)
            {
                Some(l) => {
                    l.src_vrs.push(sv.vr);
                    l.dst_vrs.push(dv.vr);
                }
                None => links.push(Link {
                    src,
                    dst,
                    ty,
                    src_vrs: vec![sv.vr],
                    dst_vrs: vec![dv.vr],
                }),
            }
        }
        // dst comes after src when one of dst's *connected* outputs depends directly on an
        // input src drives: an output nobody reads cannot close a loop (the arm's
        // accelerometer depends on the torque, but no controller reads it).
        for conn in &desc.connections {
            let (src, dst) = (
                index(&conn.start_element).expect("checked"),
                index(&conn.end_element).expect("checked"),
            );
            let di = &components[dst].fmu.info;
            let input = di.position(&conn.end_connector).expect("checked");
            let feeds = desc
                .connections
                .iter()
                .filter(|c| c.start_element == conn.end_element)
                .any(|c| di.depends(di.position(&c.start_connector).expect("checked"), input));
            if feeds && !edges[src].contains(&dst) {
                edges[src].push(dst);
            }
        }
        let order = topological(&edges).map_err(|cycle| {
            let names: Vec<&str> = cycle.iter().map(|i| components[*i].name.as_str()).collect();
            format!("algebraic loop: {} depend on each other through direct feedthrough; break it with a component without feedthrough (or a delay)", names.join(" -> "))
        })?;
        let mut incoming = vec![Vec::new(); components.len()];
        let mut outgoing = vec![Vec::new(); components.len()];
        for (i, l) in links.iter().enumerate() {
            incoming[l.dst].push(i);
            outgoing[l.src].push(i);
        }
        let cache = links.iter().map(|l| vec![0.0; l.src_vrs.len()]).collect();
        let mut rank = vec![0; components.len()];
        for (k, c) in order.iter().enumerate() {
            rank[*c] = k;
        }
        let state_counts = components
            .iter()
            .map(|c| c.fmu.info.model_exchange.as_ref().map_or(0, |m| m.states))
            .collect();
        Ok(System {
            name: desc.name.clone(),
            components,
            links,
            order,
            rank,
            incoming,
            outgoing,
            cache,
            ints: Vec::new(),
            settings: desc.settings.clone(),
            parameters,
            coupling,
            state_counts,
            _unpacked: None,
        })
    }

    /// Builds the system of an `.ssd` or `.ssp` file.
    pub fn from_file(path: &Path) -> Result<System, String> {
        Self::from_file_coupled(path, Coupling::CoSimulation)
    }

    /// Builds the system of an `.ssd` or `.ssp` file for `coupling`.
    pub fn from_file_coupled(path: &Path, coupling: Coupling) -> Result<System, String> {
        let (desc, base, unpacked) = SystemDescription::read(path)?;
        let mut sys = Self::build_coupled(&desc, &base, coupling)
            .map_err(|e| format!("{}: {e}", path.display()))?;
        sys._unpacked = unpacked;
        Ok(sys)
    }

    /// Back to the state right after instantiation, for the next run (a batch's next case):
    /// every instance reset with `fmi2Reset`, or instantiated anew if the FMU refuses, and
    /// the values carried along connections cleared.
    pub fn reset(&mut self) -> Result<(), String> {
        for c in &mut self.components {
            if c.instance.reset().is_err() {
                c.instance = match self.coupling {
                    Coupling::CoSimulation => c.fmu.instantiate(&c.name, false)?,
                    Coupling::Continuous => c.fmu.instantiate_model_exchange(&c.name, false)?,
                };
            }
        }
        for v in &mut self.cache {
            v.fill(0.0);
        }
        Ok(())
    }

    fn set_value(&mut self, comp: usize, var: &str, v: &ParamValue) -> Result<(), String> {
        let c = &mut self.components[comp];
        let info = &c.fmu.info;
        let var = info
            .variable(var)
            .ok_or(format!("{} has no variable '{var}'", c.name))?;
        let vr = [var.vr];
        match (var.ty, v) {
            (VarType::Real, ParamValue::Real(x)) => c.instance.set_real(&vr, &[*x]),
            (VarType::Real, ParamValue::Integer(i)) => c.instance.set_real(&vr, &[f64::from(*i)]),
            (VarType::Integer | VarType::Enumeration, ParamValue::Integer(i)) => {
                c.instance.set_integer(&vr, &[*i])
            }
            (VarType::Boolean, ParamValue::Boolean(b)) => {
                c.instance.set_boolean(&vr, &[i32::from(*b)])
            }
            (t, v) => Err(format!(
                "{}.{}: cannot set a {t:?} variable to {v:?}",
                c.name, var.name
            )),
        }
    }

    /// Reads the sources of every link leaving `comp` into the cache.
    fn read_outputs(&mut self, comp: usize) -> Result<(), String> {
        for &li in &self.outgoing[comp] {
            let l = &self.links[li];
            let inst = &mut self.components[comp].instance;
            let ints = &mut self.ints;
            match l.ty {
                VarType::Real => inst.get_real(&l.src_vrs, &mut self.cache[li])?,
                ty => {
                    ints.clear();
                    ints.resize(l.src_vrs.len(), 0);
                    if ty == VarType::Integer {
                        inst.get_integer(&l.src_vrs, ints)?;
                    } else {
                        inst.get_boolean(&l.src_vrs, ints)?;
                    }
                    for (c, v) in self.cache[li].iter_mut().zip(ints.iter()) {
                        *c = f64::from(*v);
                    }
                }
            }
        }
        Ok(())
    }

    /// Sets every input of `comp` from the cache.
    fn write_inputs(&mut self, comp: usize) -> Result<(), String> {
        for k in 0..self.incoming[comp].len() {
            self.write_link(self.incoming[comp][k])?;
        }
        Ok(())
    }

    /// Sets the inputs one link drives from the cache.
    fn write_link(&mut self, li: usize) -> Result<(), String> {
        let l = &self.links[li];
        let inst = &mut self.components[l.dst].instance;
        let vals = &self.cache[li];
        let ints = &mut self.ints;
        match l.ty {
            VarType::Real => inst.set_real(&l.dst_vrs, vals),
            VarType::Integer => {
                ints.clear();
                ints.extend(vals.iter().map(|x| *x as i32));
                inst.set_integer(&l.dst_vrs, ints)
            }
            _ => {
                ints.clear();
                ints.extend(vals.iter().map(|x| i32::from(*x != 0.0)));
                inst.set_boolean(&l.dst_vrs, ints)
            }
        }
    }

    fn propagate(&mut self) -> Result<(), String> {
        for k in 0..self.order.len() {
            let c = self.order[k];
            self.write_inputs(c)?;
            self.read_outputs(c)?;
        }
        Ok(())
    }

    /// Runs the co-simulation and returns the recorded results.
    pub fn run(&mut self, o: &RunOptions) -> Result<Results, String> {
        let mut r = Results::default();
        self.run_into(o, &mut r)?;
        Ok(r)
    }

    /// Runs the co-simulation, handing every recorded row to `rec` as it is taken.
    pub fn run_into(&mut self, o: &RunOptions, rec: &mut dyn Recorder) -> Result<(), String> {
        let first = self.components.first().map(|c| &c.fmu.info);
        let start = o
            .start
            .or(self.settings.start_time)
            .or(first.and_then(|i| i.default_start))
            .unwrap_or(0.0);
        let stop = o
            .stop
            .or(self.settings.stop_time)
            .or(first.and_then(|i| i.default_stop))
            .ok_or("no stop time (give --stop)")?;
        let h = o
            .step
            .or(self.settings.step_size)
            .or(first.and_then(|i| i.default_step))
            .ok_or("no step size (give --step)")?;
        let algorithm = match (o.algorithm, &self.settings.algorithm) {
            (Some(a), _) => a,
            (None, Some(s)) => s.parse()?,
            (None, None) => Algorithm::GaussSeidel,
        };
        // `{:?}`: exponent notation, where `{}` would print 1e-320 with 320 digits.
        let valid =
            start.is_finite() && h.is_finite() && h > 0.0 && stop.is_finite() && stop > start;
        if !valid {
            return Err(format!(
                "invalid experiment: start {start:?}, stop {stop:?}, step {h:?} \
                 (the step must be > 0 and the stop after the start)"
            ));
        }
        let interval = o
            .output_interval
            .or(self.settings.output_interval)
            .unwrap_or(h);
        if !(interval.is_finite() && interval > 0.0) {
            return Err(format!("the output interval must be > 0, got {interval:?}"));
        }
        // Counts are whole numbers of steps up to rounding (the same 1e-9 rule as the
        // FMUs' sub-steps); a count beyond 2^53 steps cannot be kept exactly at all.
        let whole = |ratio: f64, what: &str| -> Result<usize, String> {
            let n = ratio.round();
            if !(n >= 1.0 && n <= 2f64.powi(53)) {
                return Err(format!(
                    "{what} / step {h:?} = {ratio:e} steps: the step is too small (or too large)"
                ));
            }
            if (ratio - n).abs() > 1e-9 * n {
                return Err(format!("{what} is not a multiple of the step {h:?}"));
            }
            Ok(n as usize)
        };
        let every = whole(interval / h, &format!("the output interval {interval:?}"))?;
        let steps = whole(
            (stop - start) / h,
            &format!("stop - start = {:?}", stop - start),
        )?;
        let rows = steps / every + 1;
        let max_rows = o.max_rows.unwrap_or(DEFAULT_MAX_ROWS);
        if rows > max_rows {
            return Err(format!(
                "the run would record {rows} rows ((stop - start) / output interval + 1), more \
                 than the limit of {max_rows}: choose a larger output interval or raise the \
                 limit (--max-rows)"
            ));
        }
        // Recorded variables.
        let mut record: Vec<(usize, String, u32, VarType)> = Vec::new();
        match &o.outputs {
            Some(names) => {
                for full in names {
                    let (inst, var) = full
                        .split_once('.')
                        .ok_or(format!("'{full}' is not instance.variable"))?;
                    let ci = self
                        .components
                        .iter()
                        .position(|c| c.name == inst)
                        .ok_or(format!("--output {full}: no component '{inst}'"))?;
                    let v = self.components[ci]
                        .fmu
                        .info
                        .variable(var)
                        .ok_or(format!("--output {full}: {inst} has no variable '{var}'"))?;
                    if !matches!(
                        v.ty,
                        VarType::Real | VarType::Integer | VarType::Boolean | VarType::Enumeration
                    ) {
                        return Err(format!(
                            "--output {full}: a {:?} variable cannot be recorded (Real, Integer, \
                             Boolean and Enumeration ones can)",
                            v.ty
                        ));
                    }
                    record.push((ci, full.clone(), v.vr, v.ty));
                }
            }
            None => {
                for (ci, c) in self.components.iter().enumerate() {
                    for v in c.fmu.info.variables.iter().filter(|v| {
                        v.causality == "output"
                            && matches!(v.ty, VarType::Real | VarType::Integer | VarType::Boolean)
                    }) {
                        record.push((ci, format!("{}.{}", c.name, v.name), v.vr, v.ty));
                    }
                }
            }
        }
        // Initialisation.
        let params = self.parameters.clone();
        for (c, name, v) in &params {
            self.set_value(*c, name, v)
                .map_err(|e| format!("parameter of {}: {e}", self.components[*c].name))?;
        }
        for (full, v) in &o.overrides {
            let (inst, var) = full
                .split_once('.')
                .ok_or(format!("override '{full}' is not instance.variable"))?;
            let ci = self
                .components
                .iter()
                .position(|c| c.name == inst)
                .ok_or(format!("override {full}: no component '{inst}'"))?;
            self.set_value(ci, var, v)?;
        }
        let init = |e: String| format!("during initialisation: {e}");
        for c in &mut self.components {
            c.instance.setup(start, Some(stop)).map_err(init)?;
            c.instance.enter_initialization().map_err(init)?;
        }
        self.propagate().map_err(init)?;
        for c in &mut self.components {
            c.instance.exit_initialization().map_err(init)?;
        }
        self.propagate().map_err(init)?;
        let names: Vec<String> = record.iter().map(|r| r.1.clone()).collect();
        rec.begin(&names)?;
        // One get per component and type per sample, into buffers kept for the run: the
        // recorded variables grouped once (a run that records everything reads dozens).
        struct Group {
            component: usize,
            ty: VarType,
            vrs: Vec<u32>,
            columns: Vec<usize>,
            reals: Vec<f64>,
            ints: Vec<i32>,
        }
        let mut groups: Vec<Group> = Vec::new();
        for (k, (ci, _, vr, ty)) in record.iter().enumerate() {
            // FMI 2.0 enumerations are read as Integers.
            let ty = match ty {
                VarType::Real => VarType::Real,
                VarType::Integer | VarType::Enumeration => VarType::Integer,
                _ => VarType::Boolean,
            };
            match groups.iter_mut().find(|g| g.component == *ci && g.ty == ty) {
                Some(g) => {
                    g.vrs.push(*vr);
                    g.columns.push(k + 1);
                }
                None => groups.push(Group {
                    component: *ci,
                    ty,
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
        let mut row = vec![0.0; record.len() + 1];
        let mut sample = |sys: &mut System, t: f64| -> Result<(), String> {
            row[0] = t;
            for g in &mut groups {
                let inst = &mut sys.components[g.component].instance;
                match g.ty {
                    VarType::Real => {
                        inst.get_real(&g.vrs, &mut g.reals)?;
                        for (c, x) in g.columns.iter().zip(&g.reals) {
                            row[*c] = *x;
                        }
                    }
                    _ => {
                        if g.ty == VarType::Integer {
                            inst.get_integer(&g.vrs, &mut g.ints)?;
                        } else {
                            inst.get_boolean(&g.vrs, &mut g.ints)?;
                        }
                        for (c, x) in g.columns.iter().zip(&g.ints) {
                            row[*c] = f64::from(*x);
                        }
                    }
                }
            }
            rec.row(&row)
        };
        sample(self, start)?;
        let wall = Instant::now();
        let mut last_report = 0.0;
        let mut x = DVector::zeros(self.state_counts.iter().sum());
        let solver = match o.tolerance {
            Some(tolerance) => Solver {
                method: Method::Dopri5,
                max_step: h,
                tolerance,
            },
            None => Solver {
                method: Method::Rk4,
                max_step: h,
                tolerance: 1e-6,
            },
        };
        if self.coupling == Coupling::Continuous {
            self.enter_continuous_time(&mut x)
                .map_err(|e| format!("after initialisation: {e}"))?;
        }
        for k in 0..steps {
            let t = start + k as f64 * h;
            match (self.coupling, algorithm) {
                (Coupling::Continuous, _) => {
                    let t1 = start + (k + 1) as f64 * h;
                    integrate(&mut ContinuousRhs { sys: self }, &mut x, t, h, &solver)
                        .map_err(|e| format!("at t = {t}: {e}"))?;
                    // The accepted state at t_{k+1}, with every output propagated.
                    self.set_continuous(t1, &x)?;
                    for c in &mut self.components {
                        let needed = c
                            .fmu
                            .info
                            .model_exchange
                            .as_ref()
                            .is_some_and(|m| !m.completed_integrator_step_not_needed);
                        if needed {
                            c.instance.completed_integrator_step()?;
                        }
                    }
                }
                (_, Algorithm::Jacobi) => {
                    self.propagate().map_err(|e| format!("at t = {t}: {e}"))?;
                    self.write_back_links()?;
                    for c in &mut self.components {
                        c.instance
                            .do_step(t, h)
                            .map_err(|e| format!("at t = {t}: {e}"))?;
                    }
                }
                (_, Algorithm::GaussSeidel) => {
                    for n in 0..self.order.len() {
                        let c = self.order[n];
                        self.write_inputs(c)?;
                        self.components[c]
                            .instance
                            .do_step(t, h)
                            .map_err(|e| format!("at t = {t}: {e}"))?;
                        self.read_outputs(c)?;
                    }
                }
            }
            if (k + 1) % every == 0 {
                // Feedthrough outputs reflect the inputs at the new time.
                if self.coupling == Coupling::CoSimulation {
                    self.propagate()?;
                }
                sample(self, start + (k + 1) as f64 * h)?;
            }
            if !o.quiet {
                let elapsed = wall.elapsed().as_secs_f64();
                if elapsed > 1.0 && elapsed - last_report > 0.5 {
                    last_report = elapsed;
                    eprint!(
                        "\r{}: t = {:.3} / {stop} s ({:.0}%)",
                        self.name,
                        t + h,
                        100.0 * (k + 1) as f64 / steps as f64
                    );
                }
            }
        }
        if !o.quiet && last_report > 0.0 {
            eprintln!(
                "\r{}: done in {:.1} s{:20}",
                self.name,
                wall.elapsed().as_secs_f64(),
                ""
            );
        }
        for c in &mut self.components {
            c.instance.terminate()?;
        }
        rec.finish()
    }
}

impl System {
    /// Model Exchange after initialisation: the event iteration (FMUs with events are
    /// refused), continuous-time mode, and the initial states into `x`.
    fn enter_continuous_time(&mut self, x: &mut DVector<f64>) -> Result<(), String> {
        let mut offset = 0;
        for (c, &n) in self.components.iter_mut().zip(&self.state_counts) {
            let events = c
                .fmu
                .info
                .model_exchange
                .as_ref()
                .map_or(0, |m| m.event_indicators);
            if events > 0 {
                return Err(format!(
                    "{} has {events} event indicators: continuous coupling handles FMUs \
                     without events only",
                    c.name
                ));
            }
            let mut iterations = 0;
            while c.instance.new_discrete_states()? {
                iterations += 1;
                if iterations > 100 {
                    return Err(format!(
                        "{}: the event iteration did not end in 100 rounds",
                        c.name
                    ));
                }
            }
            c.instance.enter_continuous_time_mode()?;
            c.instance
                .get_continuous_states(&mut x.as_mut_slice()[offset..offset + n])?;
            offset += n;
        }
        Ok(())
    }

    /// Sets time and states of every FMU and propagates the outputs to the inputs in
    /// feedthrough order: the system at `(t, x)`.
    fn set_continuous(&mut self, t: f64, x: &DVector<f64>) -> Result<(), String> {
        let mut offset = 0;
        for (c, &n) in self.components.iter_mut().zip(&self.state_counts) {
            c.instance.set_time(t)?;
            if n > 0 {
                c.instance
                    .set_continuous_states(&x.as_slice()[offset..offset + n])?;
            }
            offset += n;
        }
        self.propagate()?;
        self.write_back_links()
    }

    /// Inputs whose source comes later in the evaluation order were set from the source's
    /// previous values during a propagation: sets them again from the values just read.
    fn write_back_links(&mut self) -> Result<(), String> {
        for li in 0..self.links.len() {
            if self.rank[self.links[li].src] > self.rank[self.links[li].dst] {
                self.write_link(li)?;
            }
        }
        Ok(())
    }
}

/// The whole system as one ODE: `dx/dt` of every FMU's states, with the outputs propagated
/// to the inputs at `(t, x)`.
struct ContinuousRhs<'a> {
    sys: &'a mut System,
}

impl Rhs for ContinuousRhs<'_> {
    type Error = String;
    fn eval(&mut self, t: f64, x: &DVector<f64>, dx: &mut DVector<f64>) -> Result<(), String> {
        self.sys.set_continuous(t, x)?;
        let mut offset = 0;
        for (c, &n) in self.sys.components.iter_mut().zip(&self.sys.state_counts) {
            if n > 0 {
                c.instance
                    .get_derivatives(&mut dx.as_mut_slice()[offset..offset + n])?;
            }
            offset += n;
        }
        Ok(())
    }
}

/// Topological order of `edges` (a -> b: a before b), stable for unconstrained nodes; a
/// cycle is returned as the error.
fn topological(edges: &[Vec<usize>]) -> Result<Vec<usize>, Vec<usize>> {
    let n = edges.len();
    let mut indeg = vec![0; n];
    for e in edges {
        for &b in e {
            indeg[b] += 1;
        }
    }
    let mut order = Vec::with_capacity(n);
    let mut done = vec![false; n];
    while order.len() < n {
        let Some(next) = (0..n).find(|&i| !done[i] && indeg[i] == 0) else {
            // Every remaining node is on or behind a cycle: walk one.
            let mut cycle = Vec::new();
            let mut at = (0..n).find(|&i| !done[i]).expect("nodes remain");
            while !cycle.contains(&at) {
                cycle.push(at);
                at = *edges[at]
                    .iter()
                    .find(|&&b| !done[b])
                    .expect("a remaining node has a remaining successor");
            }
            let from = cycle.iter().position(|&c| c == at).expect("on the cycle");
            let mut c = cycle[from..].to_vec();
            c.push(at);
            return Err(c);
        };
        done[next] = true;
        order.push(next);
        for &b in &edges[next] {
            indeg[b] -= 1;
        }
    }
    Ok(order)
}

#[cfg(test)]
mod tests {
    use super::topological;

    #[test]
    fn order_and_loops() {
        assert_eq!(
            topological(&[vec![], vec![0], vec![]]).unwrap(),
            vec![1, 0, 2]
        );
        let cycle = topological(&[vec![1], vec![2], vec![0]]).unwrap_err();
        assert_eq!(cycle.first(), cycle.last());
        assert_eq!(cycle.len(), 4);
    }
}
