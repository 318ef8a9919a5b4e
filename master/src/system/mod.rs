//! A system of connected FMU instances and the run that drives it, one file per concern:
//! [`build`](self) (loading, wiring, evaluation order), the experiment, what is recorded, and
//! one loop per coupling (`cosim`, `continuous`).
//!
//! Connections are checked when the system is built (component and variable exist, output to
//! input, same type, one source per input). The evaluation order follows the direct
//! feedthrough of each FMU's ModelStructure: a component whose outputs depend directly on an
//! input comes after that input's source; a cycle of such dependencies is an algebraic loop and
//! is refused.

mod build;
mod continuous;
mod cosim;
mod experiment;
mod inputs;
mod linearize;
mod record;

pub use inputs::InputTable;
pub use record::{atomic_file, CsvWriter, Recorder, Results, DEFAULT_MAX_ROWS};

use crate::error::Result;
use crate::fmu::{Fmu, Instance};
use crate::ssd::ParamValue;
use experiment::Experiment;
use model_description::BaseType;
use record::Sampler;
use std::collections::HashMap;
use std::sync::Arc;
use std::time::Instant;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Algorithm {
    GaussSeidel,
    Jacobi,
}

impl std::str::FromStr for Algorithm {
    type Err = String;
    fn from_str(s: &str) -> std::result::Result<Self, String> {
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
    fn from_str(s: &str) -> std::result::Result<Self, String> {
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
    /// Signals for the inputs no connection drives (`--input`), set before every step.
    pub inputs: Option<InputTable>,
}

/// Values of one base type moved along connections from one component to another.
#[derive(Clone, Debug)]
struct Link {
    src: usize,
    dst: usize,
    ty: BaseType,
    src_vrs: Vec<u32>,
    dst_vrs: Vec<u32>,
}

struct Component {
    name: String,
    fmu: Arc<Fmu>,
    instance: Instance,
}

pub struct System {
    name: String,
    components: Vec<Component>,
    /// Component index by name.
    by_name: HashMap<String, usize>,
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
    /// The files the system was read from (its description, parameter sets, FMUs).
    inputs: Vec<std::path::PathBuf>,
    /// The component that ended the last run before its stop time, and when.
    ended: Option<(String, f64)>,
    /// The run's input signals, bound to the components' inputs.
    inputs_bound: Option<inputs::BoundInputs>,
    /// An FMU run alone (`flexarm run MODEL.fmu`): its experiment falls back to FMPy's
    /// defaults where its DefaultExperiment is silent.
    lone: bool,
    /// The unpacked `.ssp` the FMUs came from, removed with the system.
    _unpacked: Option<crate::temp::TempDir>,
}

impl System {
    /// Back to the state right after instantiation, for the next run (a batch's next case):
    /// every instance reset with `fmi2Reset`, or instantiated anew if the FMU refuses, and
    /// the values carried along connections cleared.
    pub fn reset(&mut self) -> Result<()> {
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

    fn set_value(&mut self, comp: usize, var: &str, v: &ParamValue) -> Result<()> {
        let c = &mut self.components[comp];
        let var = c
            .fmu
            .info
            .variable(var)
            .ok_or(format!("{} has no variable '{var}'", c.name))?;
        c.instance.set_value(var, v)
    }

    /// Reads the sources of every link leaving `comp` into the cache.
    fn read_outputs(&mut self, comp: usize) -> Result<()> {
        for &li in &self.outgoing[comp] {
            let l = &self.links[li];
            let inst = &mut self.components[comp].instance;
            let ints = &mut self.ints;
            match l.ty {
                BaseType::Real => inst.get_real(&l.src_vrs, &mut self.cache[li])?,
                ty => {
                    ints.clear();
                    ints.resize(l.src_vrs.len(), 0);
                    if ty == BaseType::Integer {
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
    fn write_inputs(&mut self, comp: usize) -> Result<()> {
        for k in 0..self.incoming[comp].len() {
            self.write_link(self.incoming[comp][k])?;
        }
        Ok(())
    }

    /// Sets the inputs one link drives from the cache.
    fn write_link(&mut self, li: usize) -> Result<()> {
        let l = &self.links[li];
        let inst = &mut self.components[l.dst].instance;
        let vals = &self.cache[li];
        let ints = &mut self.ints;
        match l.ty {
            BaseType::Real => inst.set_real(&l.dst_vrs, vals),
            BaseType::Integer => {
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

    fn propagate(&mut self) -> Result<()> {
        for k in 0..self.order.len() {
            let c = self.order[k];
            self.write_inputs(c)?;
            self.read_outputs(c)?;
        }
        Ok(())
    }

    /// Runs the co-simulation and returns the recorded results.
    pub fn run(&mut self, o: &RunOptions) -> Result<Results> {
        let mut r = Results::default();
        self.run_into(o, &mut r)?;
        Ok(r)
    }

    /// The files the system was read from: its `.ssd` / `.ssp`, its `.ssv` parameter sets
    /// and its FMUs (for an `.ssp`, the bundle only). A run must not write over one of them.
    pub fn inputs(&self) -> &[std::path::PathBuf] {
        &self.inputs
    }

    /// The warnings each instance logged during the last run, `(instance, message)`, in
    /// component order (a plant leaving its range of validity, say).
    pub fn warnings(&self) -> Vec<(String, String)> {
        self.components
            .iter()
            .flat_map(|c| {
                crate::log::warnings(&c.name)
                    .into_iter()
                    .map(|w| (c.name.clone(), w))
            })
            .collect()
    }

    /// The component that ended the last run early (it asked to terminate), and the time the
    /// run ended: the run is complete up to there.
    pub fn ended_early(&self) -> Option<(&str, f64)> {
        self.ended.as_ref().map(|(n, t)| (n.as_str(), *t))
    }

    /// The index of the component named `name`.
    fn component(&self, name: &str) -> Option<usize> {
        self.by_name.get(name).copied()
    }

    /// `instance.variable` into the instance's component and the variable's name.
    fn split_name<'a>(&self, full: &'a str) -> Result<(usize, &'a str)> {
        let (inst, var) = full
            .split_once('.')
            .ok_or(format!("'{full}' is not instance.variable"))?;
        let c = self
            .component(inst)
            .ok_or(format!("{full}: no component '{inst}'"))?;
        Ok((c, var))
    }

    /// `instance.variable` into the instance's component and the variable.
    fn resolve(&self, full: &str) -> Result<(usize, &model_description::read::Variable)> {
        let (c, var) = self.split_name(full)?;
        let v = self.components[c].fmu.info.variable(var).ok_or(format!(
            "{full}: {} has no variable '{var}'",
            self.components[c].name
        ))?;
        Ok((c, v))
    }

    /// The run's experiment from the options, the description and the first FMU.
    fn experiment(&self, o: &RunOptions) -> Result<Experiment> {
        let first = self.components.first().map(|c| &c.fmu.info);
        Experiment::resolve(o, &self.settings, first, self.lone)
    }

    /// The description's parameters and the run's overrides, set before initialisation.
    fn apply_parameters(&mut self, o: &RunOptions) -> Result<()> {
        let params = self.parameters.clone();
        for (c, name, v) in &params {
            self.set_value(*c, name, v)
                .map_err(|e| e.context(format!("parameter of {}", self.components[*c].name)))?;
        }
        for (full, v) in &o.overrides {
            let (ci, var) = self.split_name(full).map_err(|e| e.context("override"))?;
            self.set_value(ci, var, v)?;
        }
        Ok(())
    }

    /// Initialisation of every instance, with the connected values propagated in
    /// initialisation mode and after it.
    fn initialize(&mut self, x: &Experiment) -> Result<()> {
        let init = |e: crate::Error| e.context("during initialisation");
        for c in &mut self.components {
            c.instance.setup(x.start, Some(x.stop)).map_err(init)?;
            c.instance.enter_initialization().map_err(init)?;
        }
        self.apply_inputs(x.start).map_err(init)?;
        self.propagate().map_err(init)?;
        for c in &mut self.components {
            c.instance.exit_initialization().map_err(init)?;
        }
        self.propagate().map_err(init)
    }

    /// Checks a run without running it: the experiment, the recorded variables (`o.outputs`
    /// and `read`, the variables the metrics read), and the parameters and overrides, set on
    /// the instances (each FMU checks its own ranges and causalities). The system is left
    /// instantiated and with those values set: [`System::reset`] before a run.
    pub fn check(&mut self, o: &RunOptions, read: &[String]) -> Result<(f64, f64)> {
        let x = self.experiment(o)?;
        Sampler::new(self, o.outputs.as_deref())?;
        Sampler::new(self, Some(read))?;
        if let Some(t) = &o.inputs {
            self.bind_inputs(t)?;
        }
        self.apply_parameters(o)?;
        Ok((x.start, x.stop))
    }

    /// Every variable of every component: `(component.variable, its description in the
    /// model description)`, in component order.
    pub fn variables(&self) -> Vec<(String, &model_description::read::Variable)> {
        self.components
            .iter()
            .flat_map(|c| {
                c.fmu
                    .info
                    .variables
                    .iter()
                    .map(move |v| (format!("{}.{}", c.name, v.name), v))
            })
            .collect()
    }

    /// Runs the system, handing every recorded row to `rec` as it is taken; a run that fails
    /// tells `rec` why ([`Recorder::abandon`]: the rows so far are kept, marked incomplete).
    pub fn run_into(&mut self, o: &RunOptions, rec: &mut dyn Recorder) -> Result<()> {
        if let Err(e) = self.run_until_stop(o, rec) {
            // The run's error is what the user needs; a failure to keep the rows comes second.
            if let Err(kept) = rec.abandon(&e) {
                return Err(e.context(format!("(the rows so far are lost: {kept})")));
            }
            return Err(e);
        }
        for c in &mut self.components {
            c.instance.terminate()?;
        }
        rec.finish()
    }

    /// [`System::run_into`] without the end: the instances stay where the stop time left
    /// them (for [`System::linearize`]).
    fn run_until_stop(&mut self, o: &RunOptions, rec: &mut dyn Recorder) -> Result<()> {
        let x = self.experiment(o)?;
        let mut sampler = Sampler::new(self, o.outputs.as_deref())?;
        self.inputs_bound = o.inputs.as_ref().map(|t| self.bind_inputs(t)).transpose()?;
        self.ended = None;
        for c in &self.components {
            crate::log::clear(&c.name);
        }
        self.apply_parameters(o)?;
        self.initialize(&x)?;
        rec.begin(&sampler.names)?;
        sampler.sample(self, x.start, rec)?;
        let mut progress = Progress::new(o.quiet);
        match self.coupling {
            Coupling::CoSimulation => self.co_simulate(&x, &mut sampler, rec, &mut progress)?,
            Coupling::Continuous => {
                self.integrate(&x, o.tolerance, &mut sampler, rec, &mut progress)?
            }
        }
        progress.done(&self.name);
        Ok(())
    }
}

/// The progress line of a long run (on stderr, after a second).
struct Progress {
    quiet: bool,
    wall: Instant,
    last_report: f64,
}

impl Progress {
    fn new(quiet: bool) -> Progress {
        Progress {
            quiet,
            wall: Instant::now(),
            last_report: 0.0,
        }
    }

    /// After step `k` of `x`, reached time `t`.
    fn step(&mut self, name: &str, x: &Experiment, k: usize, t: f64) {
        if self.quiet {
            return;
        }
        let elapsed = self.wall.elapsed().as_secs_f64();
        if elapsed > 1.0 && elapsed - self.last_report > 0.5 {
            self.last_report = elapsed;
            eprint!(
                "\r{name}: t = {t:.3} / {} s ({:.0}%)",
                x.stop,
                100.0 * (k + 1) as f64 / x.steps as f64
            );
        }
    }

    fn done(&self, name: &str) {
        if !self.quiet && self.last_report > 0.0 {
            eprintln!(
                "\r{name}: done in {:.1} s{:20}",
                self.wall.elapsed().as_secs_f64(),
                ""
            );
        }
    }
}
