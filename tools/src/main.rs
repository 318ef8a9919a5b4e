//! `flexarm`: the command line of the flexarm FMUs.

mod animate;
mod bench;
mod checkout;
mod compat;
mod design;
mod ei_robustness;
mod html;
mod linearize;
mod package;
mod plot;
mod reproduce;
mod scenarios;

use clap::{Parser, Subcommand};
use flexarm_master::system::CsvWriter;
use flexarm_master::{batch, temp, ParamValue, RunOptions, System};
use fmu_plant::arm::Arm;
use fmu_plant::config::ArmConfig;
use std::io::Write;
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Parser)]
#[command(
    name = "flexarm",
    version,
    about = "Flexible-link robot arm FMUs: packaging and model tools"
)]
struct Cli {
    #[command(subcommand)]
    command: Cmd,
}

/// What to build for: the options `package` and `package-crate` share.
#[derive(clap::Args)]
struct BuildArgs {
    /// Platforms to build and package, comma separated: each must build (linux64, win64,
    /// aarch64-linux: FMI 3.0 archives only, darwin64: x86_64 + arm64 macOS). Default: every
    /// platform whose toolchain this machine has, each one skipped named with what it lacks.
    #[arg(long, value_delimiter = ',')]
    platforms: Option<Vec<package::Platform>>,
    /// Link linux64 against this machine's glibc instead of the 2.17 baseline (no zig).
    #[arg(long)]
    native_linux: bool,
}

impl BuildArgs {
    fn build(self) -> package::Build {
        match self.platforms {
            Some(platforms) => package::Build {
                platforms,
                native_linux: self.native_linux,
                exactly: true,
            },
            None => package::Build {
                native_linux: self.native_linux,
                ..package::Build::default()
            },
        }
    }
}

#[derive(Subcommand)]
enum CacheCmd {
    /// Every entry: its size, when it was last used, its model.
    List,
    /// Remove every entry.
    Clean,
}

/// `flexarm run`'s options.
#[derive(clap::Args)]
struct RunArgs {
    /// The system: an SSP description (.ssd), an SSP bundle (.ssp), or one FMU (.fmu, or an
    /// unpacked FMU's folder) run alone.
    system: PathBuf,
    // allow_negative_numbers: `--step -0.001` reaches our own check ("must be > 0")
    // instead of clap's "unexpected argument '-0'".
    #[arg(long, allow_negative_numbers = true)]
    start: Option<f64>,
    #[arg(long, allow_negative_numbers = true)]
    stop: Option<f64>,
    /// Communication step [s].
    #[arg(long, allow_negative_numbers = true)]
    step: Option<f64>,
    /// Interval between recorded rows [s] (a multiple of the step).
    #[arg(long, allow_negative_numbers = true)]
    output_interval: Option<f64>,
    /// co-simulation (FMUs step with inputs held) or continuous (every FMU as Model
    /// Exchange, integrated by the master as one ODE).
    #[arg(long, default_value = "co-simulation")]
    coupling: flexarm_master::system::Coupling,
    /// Continuous coupling: adaptive Dormand-Prince with this tolerance (default:
    /// fixed-step RK4 at --step).
    #[arg(long)]
    tolerance: Option<f64>,
    /// Run a batch: one case per row of this CSV (`case,<component.variable>,...`), the
    /// FMUs loaded once; writes one row per case (status, message, metrics) to --out.
    #[arg(long, value_name = "CASES.csv")]
    cases: Option<PathBuf>,
    /// With --cases: a metric per case, e.g. `max_abs(arm.joint[2].angle -
    /// reference.joint[2].angle)`, `rms(arm.link[2].tip.deflection, after=1.5)`,
    /// `final(arm.joint[1].angle)` (repeatable).
    #[arg(long = "metric")]
    metrics: Vec<String>,
    /// With --cases: also write each case's trajectory to DIR/<case>.csv.
    #[arg(long, value_name = "DIR", requires = "cases")]
    trajectories: Option<PathBuf>,
    /// Refuse a run that would record more rows than this.
    #[arg(long, default_value_t = flexarm_master::system::DEFAULT_MAX_ROWS)]
    max_rows: usize,
    /// gauss-seidel or jacobi.
    #[arg(long)]
    algorithm: Option<flexarm_master::Algorithm>,
    /// Set a variable before initialisation: instance.variable=value (repeatable).
    #[arg(long = "set", value_name = "INSTANCE.VAR=VALUE")]
    set: Vec<String>,
    /// Apply an SSP parameter set before initialisation (and before --set):
    /// `INSTANCE=SET.ssv` for a set of one instance's variables (e.g. a bundle's own
    /// resources/<instance>.ssv), or `SET.ssv` whose names are instance.variable (repeatable).
    #[arg(long = "parameters", value_name = "[INSTANCE=]SET.ssv")]
    parameters: Vec<String>,
    /// Input signals: a CSV with a `time` column and one column per unconnected input
    /// (`instance.variable`, or the variable's name for one FMU run alone); Reals
    /// interpolated linearly, Integers and Booleans held (docs/master.md).
    #[arg(long, value_name = "CSV")]
    input: Option<PathBuf>,
    /// Record only these instance.variable (repeatable); default all outputs.
    #[arg(long = "output")]
    outputs: Vec<String>,
    /// Results CSV.
    #[arg(long, short, default_value = "results.csv")]
    out: PathBuf,
    /// No progress indication.
    #[arg(long, short)]
    quiet: bool,
    /// Check the run without running it (the experiment, --set values, --output and --metric
    /// variables and windows, every case of --cases), print the result and exit.
    #[arg(long, conflicts_with = "list_variables")]
    check: bool,
    /// Print every variable of the system, one JSON object per line (name, causality,
    /// variability, type, start), and exit.
    #[arg(long)]
    list_variables: bool,
    /// Run every FMU instance in a process of its own: an FMU that crashes or aborts ends the
    /// run with one error naming the instance, the call and the time, the rows so far kept
    /// (Unix; docs/robustness.md, "A faulty FMU").
    #[arg(long)]
    isolate: bool,
    /// With --isolate: an FMU call that has not returned after this many seconds ends the run.
    #[arg(long, value_name = "SECONDS", requires = "isolate")]
    call_timeout: Option<f64>,
    /// The most an archive (.fmu, .ssp) may unpack to, e.g. 4G (default 1G; also
    /// FLEXARM_MAX_UNPACKED_SIZE; docs/robustness.md, "Files from others").
    #[arg(long, value_name = "SIZE", value_parser = flexarm_master::archive::parse_size)]
    max_unpacked_size: Option<u64>,
}

/// An output folder the user gave, taken from the current directory as every path a user
/// gives is, or without one the workspace's own `default` (e.g. `target/fmus`, where the
/// scenarios and tests find the FMUs).
pub(crate) fn out_or_workspace(out: Option<PathBuf>, default: &str) -> PathBuf {
    out.unwrap_or_else(|| checkout::workspace_root().join(default))
}

#[derive(Subcommand)]
enum Cmd {
    /// Build the FMU shared libraries (release), write every .fmu archive, and every paper
    /// scenario as a self-contained .ssp in the sibling folder ssp/ (target/ssp).
    Package {
        /// Output folder (default: the workspace's target/fmus).
        #[arg(long)]
        out: Option<PathBuf>,
        /// Use the libraries already built instead of running cargo build.
        #[arg(long)]
        no_build: bool,
        /// Package only the arm this file describes (the format of an arm FMU's
        /// resources/arm.json: docs/arms.md), as FMI 2.0 and 3.0 FMUs of its own.
        #[arg(long, value_name = "ARM.json")]
        arm: Option<PathBuf>,
        /// With --arm: the FMU's model identifier (its file and library name) in place of the
        /// file's modelIdentifier.
        #[arg(long, requires = "arm")]
        id: Option<String>,
        #[command(flatten)]
        build: BuildArgs,
    },
    /// Package a crate of yours whose cdylib uses fmu_export::export_fmu!: build it (linux64,
    /// win64) and write <out>/<id>.fmu (FMI 2.0) and <out>/fmi3/<id>.fmu (FMI 3.0), the model
    /// description taken from the built library's own variable table.
    PackageCrate {
        /// The crate's folder (or its Cargo.toml).
        dir: PathBuf,
        /// Output folder (default: the workspace's target/fmus).
        #[arg(long)]
        out: Option<PathBuf>,
        #[command(flatten)]
        build: BuildArgs,
    },
    /// Regenerate modelDescription/<id>.xml from the variable tables (or, with --check,
    /// fail if a committed file is stale).
    Xml {
        #[arg(long)]
        check: bool,
    },
    /// Print the natural frequencies and modal stiffness of an arm's links.
    Modes {
        /// A shipped arm (DeLucaSicilianoArm, KhorramiZhengArm) ...
        #[arg(long, default_value = "DeLucaSicilianoArm", conflicts_with = "config")]
        arm: String,
        /// ... or an arm configuration file (the format of resources/arm.json).
        #[arg(long)]
        config: Option<PathBuf>,
    },
    /// Package the FMUs, run every paper scenario through the master, write CSVs, figures
    /// and report.md.
    Reproduce {
        /// Output folder (default: the workspace's out/reproduce).
        #[arg(long)]
        out: Option<PathBuf>,
        #[arg(long, short)]
        quiet: bool,
        #[command(flatten)]
        build: BuildArgs,
    },
    /// Measure the FMUs and the master against their baselines (docs/performance.md).
    Bench {
        /// Everything once and briefly (for CI): checks the harness, not the speed.
        #[arg(long)]
        short: bool,
        /// Run only these sections (1 right-hand side, 2 fmi2DoStep, 3 closed loop and its
        /// peers libcosim and FMPy, 4 cost growth, 5 building large systems, 6 stiff
        /// integrators, 7 the export layer per call against a C FMU); all when omitted.
        #[arg(long, value_delimiter = ',', value_parser = clap::value_parser!(u8).range(1..=7))]
        only: Vec<u8>,
        /// Simulated seconds of section 3's loop (default 8, 0.5 with --short): a profiler
        /// counting instructions compares two lengths to separate one step from start-up.
        #[arg(long)]
        loop_stop: Option<f64>,
    },
    /// Write scenarios/<name>.ssd for every paper figure (or, with --check, fail if stale).
    Scenarios {
        #[arg(long)]
        check: bool,
    },
    /// Run a system (SSP .ssd or .ssp) of FMUs through the co-simulation master.
    Run(Box<RunArgs>),
    /// The cache of unpacked FMUs (where it is, how to turn it off: docs/robustness.md).
    Cache {
        #[command(subcommand)]
        what: CacheCmd,
    },
    /// Draw a result's arm (deformed links, rigid reference ghost, tip trace) as an animated GIF.
    Animate(animate::Options),
    /// Columns of result CSVs against time (several files overlaid, one panel per unit) as a
    /// PNG: `flexarm plot out.csv -c arm.joint[1].angle -c arm.joint[2].angle -o angles.png`.
    Plot(plot::command::Options),
    /// Design the outer-loop gain K of Khorrami & Zheng (output-feedback LQ, Eqs. 39-47).
    DesignOuterLoop(design::Options),
    /// Write the FMI compatibility information of every packaged FMU in fmi-standard.org's
    /// layout (reference results from this master, inputs, options, a ReadMe per model).
    Compat(compat::Options),
    /// The host process of `flexarm run --isolate` (started by the master, not by hand).
    #[command(hide = true)]
    FmuHost,
    /// Linearise a Model Exchange FMU about an operating point: A, B, C, D as JSON (its exact
    /// directional derivatives), its modes on stdout, a Bode plot with --bode.
    Linearize(linearize::Options),
}

fn run(cli: Cli) -> Result<(), String> {
    match cli.command {
        Cmd::Package {
            out,
            no_build,
            arm,
            id,
            build,
        } => {
            let (out, build) = (out_or_workspace(out, "target/fmus"), build.build());
            let written = match arm {
                Some(file) => package::package_arm(&file, id.as_deref(), &out, &build, no_build)?,
                None => package::package_all(&out, &build, no_build)?,
            };
            for path in written {
                println!("wrote {}", path.display());
            }
            Ok(())
        }
        Cmd::PackageCrate { dir, out, build } => {
            let out = out_or_workspace(out, "target/fmus");
            for path in package::package_crate(&dir, &out, &build.build())? {
                println!("wrote {}", path.display());
            }
            Ok(())
        }
        Cmd::Xml { check } => {
            let fmus = package::describe_native(&package::catalogue::shipped()?)?;
            let files = fmus.iter().flat_map(|fmu| {
                let d = &fmu.described;
                [
                    (
                        checkout::committed_xml_path(
                            fmu.model_identifier(),
                            package::FmiVersion::Fmi2,
                        ),
                        d.xml2.clone(),
                    ),
                    (
                        checkout::committed_xml_path(
                            fmu.model_identifier(),
                            package::FmiVersion::Fmi3,
                        ),
                        d.xml3.clone(),
                    ),
                ]
            });
            generated(files.collect(), check, "model descriptions", "flexarm xml")
        }
        Cmd::Reproduce { out, quiet, build } => {
            let out = out_or_workspace(out, "out/reproduce");
            temp::remove_on_signal()?;
            reproduce::run(&out, quiet, &build.build())
        }
        Cmd::Bench {
            short,
            only,
            loop_stop,
        } => bench::run(short, &only, loop_stop),
        Cmd::Scenarios { check } => {
            let dir = checkout::workspace_root().join("scenarios");
            std::fs::create_dir_all(&dir)
                .map_err(|e| format!("cannot create {}: {e}", dir.display()))?;
            let files = scenarios::all()
                .into_iter()
                .map(|s| (dir.join(format!("{}.ssd", s.name)), s.system.to_xml()));
            generated(files.collect(), check, "scenarios", "flexarm scenarios")
        }
        Cmd::Run(args) => run_system(*args),
        Cmd::DesignOuterLoop(options) => design::run(options),
        Cmd::Compat(o) => compat::run(o),
        Cmd::Linearize(options) => linearize::run(options),
        Cmd::FmuHost => unreachable!("served in main"),
        Cmd::Cache { what } => cache(what),
        Cmd::Animate(options) => animate::run(&options),
        Cmd::Plot(options) => plot::command::run(&options),
        Cmd::Modes { arm, config } => modes(&arm, config),
    }
}

/// `flexarm run`: a system through the master, one run or a batch of cases.
fn run_system(a: RunArgs) -> Result<(), String> {
    let RunArgs {
        system,
        start,
        stop,
        step,
        output_interval,
        algorithm,
        set,
        parameters,
        outputs,
        out,
        quiet,
        max_rows,
        coupling,
        tolerance,
        cases,
        metrics,
        trajectories,
        max_unpacked_size,
        check,
        list_variables,
        input,
        isolate,
        call_timeout,
    } = a;
    if let Some(size) = max_unpacked_size {
        let limits = flexarm_master::archive::limits()?;
        flexarm_master::archive::set_limits(flexarm_master::archive::Limits {
            max_total: size,
            // One entry may then be as large as all of them.
            max_entry: size,
            ..limits
        });
    }
    let mut overrides = Vec::new();
    for p in &parameters {
        overrides.extend(parameter_file(p)?);
    }
    for s in &set {
        overrides.push(parse_set(s, "instance.variable")?);
    }
    let opts = RunOptions {
        start,
        stop,
        step,
        output_interval,
        algorithm,
        overrides,
        outputs: (!outputs.is_empty()).then_some(outputs),
        quiet,
        max_rows: Some(max_rows),
        tolerance,
        inputs: input
            .as_deref()
            .map(flexarm_master::system::InputTable::read)
            .transpose()?,
    };
    if !metrics.is_empty() && cases.is_none() && !check {
        return Err("--metric applies to a batch (--cases) or to --check".into());
    }
    if tolerance.is_some() && coupling != flexarm_master::system::Coupling::Continuous {
        return Err("--tolerance applies to --coupling continuous only".into());
    }
    if let Some(t) = tolerance {
        if !(t.is_finite() && t > 0.0) {
            return Err(format!("--tolerance must be > 0, got {t:?}"));
        }
    }
    let host = match isolate {
        true => Some(isolation_host(call_timeout)?),
        false => None,
    };
    temp::remove_on_signal()?;
    let mut sys = System::from_file_with(&system, coupling, host)?;
    if list_variables {
        let mut out = std::io::stdout().lock();
        for (name, v) in sys.variables() {
            let line = serde_json::json!({
                "name": name,
                "causality": v.causality.as_str(),
                "variability": v.variability.as_str(),
                "type": v.type_name,
                "start": v.start,
            });
            if writeln!(out, "{line}").is_err() {
                break;
            }
        }
        return Ok(());
    }
    if check {
        let cases = match &cases {
            Some(c) => batch::read_cases(c)?,
            None => Vec::new(),
        };
        let metrics = metrics
            .iter()
            .map(|m| batch::Metric::parse(m))
            .collect::<Result<Vec<_>, _>>()?;
        let n = batch::check_batch(&mut sys, &opts, &cases, &metrics)?;
        println!(
            "ok: {} checked ({n} cases, {} metrics)",
            system.display(),
            metrics.len()
        );
        return Ok(());
    }
    // Nothing runs that would write over what it reads.
    let mut inputs = sys.inputs().to_vec();
    inputs.extend(cases.clone());
    inputs.extend(input);
    for written in std::iter::once(&out).chain(trajectories.as_ref()) {
        if let Some(input) = inputs.iter().find(|i| same_file(i, written)) {
            return Err(format!(
                "the output {} is an input of the run ({}): choose another output path",
                written.display(),
                input.display()
            ));
        }
    }
    if let Some(cases) = cases {
        let cases = batch::read_cases(&cases)?;
        let metrics = metrics
            .iter()
            .map(|m| batch::Metric::parse(m))
            .collect::<Result<Vec<_>, _>>()?;
        let s = batch::run_batch(
            &mut sys,
            &opts,
            &cases,
            &metrics,
            &out,
            trajectories.as_deref(),
        )?;
        if !quiet {
            eprintln!(
                "wrote {}: {} cases, {} failed",
                out.display(),
                s.cases,
                s.failed
            );
        }
        return Ok(());
    }
    // Rows go to the file as they are taken: memory does not grow with the run.
    let mut csv = CsvWriter::create(&out)?;
    if let Err(e) = sys.run_into(&opts, &mut csv) {
        if csv.incomplete {
            eprintln!(
                "flexarm: kept {} rows in {}, its last line `# incomplete: ...`",
                csv.rows,
                out.display()
            );
        }
        return Err(e.into());
    }
    if let Some((who, t)) = sys.ended_early() {
        // Not an error: the standard's way for an FMU to end a simulation.
        eprintln!("flexarm: note: {who} ended the simulation at t = {t} s; the results end there");
    }
    if !quiet {
        eprintln!(
            "wrote {} ({} rows, {} columns)",
            out.display(),
            csv.rows,
            csv.columns
        );
    }
    Ok(())
}

/// The host of `--isolate`: this very program's hidden `fmu-host` command.
pub(crate) fn isolation_host(
    call_timeout: Option<f64>,
) -> Result<flexarm_master::isolate::Host, String> {
    let timeout = match call_timeout {
        None => None,
        Some(s) if s.is_finite() && s > 0.0 => Some(std::time::Duration::from_secs_f64(s)),
        Some(s) => return Err(format!("--call-timeout must be > 0 seconds, got {s}")),
    };
    let exe = std::env::current_exe()
        .map_err(|e| format!("--isolate: cannot find the flexarm program: {e}"))?;
    Ok(flexarm_master::isolate::Host::new(
        exe,
        vec!["fmu-host".into()],
        timeout,
    )?)
}

/// `flexarm modes`: the natural frequencies and modal stiffness of an arm's links.
fn modes(arm: &str, config: Option<PathBuf>) -> Result<(), String> {
    let config = match config {
        Some(path) => {
            let text = std::fs::read_to_string(&path)
                .map_err(|e| format!("cannot read {}: {e}", path.display()))?;
            ArmConfig::from_json(&text).map_err(|e| format!("{}: {e}", path.display()))?
        }
        None => ArmConfig::preset(arm).ok_or_else(|| {
            let names: Vec<_> = ArmConfig::presets()
                .into_iter()
                .map(|c| c.model_identifier)
                .collect();
            format!("unknown arm '{arm}'; shipped arms: {}", names.join(", "))
        })?,
    };
    let model = Arm::new(&config.params())?;
    println!(
        "{}: natural frequencies of the links clamped at their base",
        config.model_identifier
    );
    println!(
        "{:>6} {:>6} {:>14} {:>16}",
        "link", "mode", "frequency [Hz]", "K_jj [kg/s2]"
    );
    for (i, link) in model.links.iter().enumerate() {
        match &link.modes {
            None => println!("{:>6} {:>6} {:>14}", i + 1, "-", "rigid"),
            Some(m) => {
                for (j, s) in m.shapes.iter().enumerate() {
                    println!(
                        "{:>6} {:>6} {:>14.4} {:>16.4}",
                        i + 1,
                        j + 1,
                        s.frequency,
                        m.stiffness[(j, j)]
                    );
                }
            }
        }
    }
    Ok(())
}

/// `flexarm cache list|clean`.
fn cache(what: CacheCmd) -> Result<(), String> {
    use flexarm_master::cache;
    let Some(root) = cache::root() else {
        println!("the FMU cache is off (FLEXARM_CACHE_DIR=off)");
        return Ok(());
    };
    match what {
        CacheCmd::List => {
            let entries = cache::entries(&root);
            let total: u64 = entries.iter().map(|e| e.size).sum();
            println!(
                "{}: {} entries, {:.1} MB (bound {:.0} MB, FLEXARM_CACHE_MAX_SIZE)",
                root.display(),
                entries.len(),
                total as f64 / 1e6,
                cache::max_size()? as f64 / 1e6
            );
            let mut out = std::io::stdout().lock();
            for e in entries.iter().rev() {
                let used = match e.last_used.elapsed() {
                    _ if e.last_used == std::time::UNIX_EPOCH => "never".to_string(),
                    Ok(d) => format!("{} s ago", d.as_secs()),
                    Err(_) => "just now".to_string(),
                };
                let line = writeln!(
                    out,
                    "  {}  {:>9.1} kB  used {used:>12}  {}",
                    e.path.file_name().unwrap_or_default().to_string_lossy(),
                    e.size as f64 / 1e3,
                    e.model.as_deref().unwrap_or("?")
                );
                if line.is_err() {
                    break; // stdout closed (a pager, `head`): nothing more to say
                }
            }
        }
        CacheCmd::Clean => {
            let n = cache::clean(&root)?;
            println!("removed {n} entries from {}", root.display());
        }
    }
    Ok(())
}

/// Whether `a` and `b` name the same existing file or folder.
fn same_file(a: &std::path::Path, b: &std::path::Path) -> bool {
    match (std::fs::canonicalize(a), std::fs::canonicalize(b)) {
        (Ok(x), Ok(y)) => x == y,
        _ => false,
    }
}

/// Writes generated files, or with `check` fails naming those whose committed copy differs.
fn generated(
    files: Vec<(PathBuf, String)>,
    check: bool,
    what: &str,
    command: &str,
) -> Result<(), String> {
    let mut stale = Vec::new();
    for (path, text) in files {
        if check {
            if std::fs::read_to_string(&path).ok().as_deref() != Some(text.as_str()) {
                stale.push(path.display().to_string());
            }
        } else {
            std::fs::write(&path, text)
                .map_err(|e| format!("cannot write {}: {e}", path.display()))?;
            println!("wrote {}", path.display());
        }
    }
    if stale.is_empty() {
        Ok(())
    } else {
        Err(format!(
            "stale {what} (run `{command}`): {}",
            stale.join(", ")
        ))
    }
}

/// `--set NAME=VALUE` (`form` says what NAME is, for the message): a Real, or an Integer, or
/// true/false.
/// `--parameters [INSTANCE=]SET.ssv`: the set's values as `instance.variable` overrides.
fn parameter_file(arg: &str) -> Result<Vec<(String, ParamValue)>, String> {
    // INSTANCE= only when what precedes '=' is a name, not part of a path.
    let (instance, path) = match arg.split_once('=') {
        Some((i, p)) if !i.is_empty() && !i.contains(['/', '\\']) && !i.ends_with(".ssv") => {
            (Some(i), p)
        }
        _ => (None, arg),
    };
    let set = flexarm_master::ssd::read_parameter_set(std::path::Path::new(path))
        .map_err(|e| format!("--parameters: {e}"))?;
    Ok(set
        .into_iter()
        .map(|(name, v)| match instance {
            Some(i) => (format!("{i}.{name}"), v),
            None => (name, v),
        })
        .collect())
}

fn parse_set(s: &str, form: &str) -> Result<(String, ParamValue), String> {
    let (name, value) = s
        .split_once('=')
        .ok_or(format!("--set '{s}' is not {form}=value"))?;
    let pv = batch::parse_value(&format!("--set {}", name.trim()), value)?;
    Ok((name.trim().to_string(), pv))
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    if let Cmd::FmuHost = cli.command {
        return flexarm_master::isolate::serve();
    }
    match run(cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("flexarm: error: {e}");
            ExitCode::FAILURE
        }
    }
}
