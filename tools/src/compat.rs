//! `flexarm compat -o DIR`: the compatibility information fmi-standard.org lists tools with,
//! in its layout: per FMI version, interface and platform folder,
//! `DIR/<2.0|3.0>/<cs|me>/<platform>/flexarm/<version>/<Model>/` holding the FMU, its
//! reference results from our master (`<Model>_ref.csv`, at most ten variables), its inputs
//! (`<Model>_in.csv`, where it has inputs), the run's options (`<Model>_ref.opt`) and a ReadMe;
//! `DIR/README.md` lists the importers the FMUs are tested with.

use crate::package::FmiVersion;
use flexarm_master::ssd::{Component, Settings, SystemDescription};
use flexarm_master::system::Coupling;
use flexarm_master::{ParamValue, RunOptions, System};
use model_description::read::ModelInfo;
use model_description::{BaseType, Causality};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// Simulated time and communication step of every entry: 1 s at 1 ms (1001 rows, well under
/// the listing's 1 MB).
const STOP: f64 = 1.0;
const STEP: f64 = 1e-3;
/// Relative tolerance of the Model Exchange references (the master's adaptive integrator).
const REL_TOL: f64 = 1e-8;
/// The listing's limit on the variables of a reference result.
const MAX_VARIABLES: usize = 10;

#[derive(clap::Args)]
pub struct Options {
    /// Output folder (default: the workspace's out/compat).
    #[arg(short, long)]
    out: Option<PathBuf>,
}

/// The importers our CI runs the FMUs in, with their versions (tests/requirements.txt and
/// Cargo.lock), and those reported by hand.
const IMPORTERS: &[(&str, &str, &str)] = &[
    (
        "FMPy",
        "0.3.32",
        "CI: validate, simulate CS and ME, scripted loops (tests/python)",
    ),
    (
        "libcosim (libcosimpy)",
        "0.0.6",
        "CI: every .ssp bundle (tests/python/test_libcosim.py)",
    ),
    (
        "fmi crate (fmi-rs)",
        "0.8",
        "CI: every FMU, FMI 2.0 and 3.0 (master/tests/fmi_crate.rs)",
    ),
    (
        "FMU Compliance Checker",
        "not recorded",
        "by hand (issue 30): 0 warnings, CS and ME",
    ),
    (
        "OMSimulator",
        "built from its sources",
        "by hand (issue 30): every .ssp; FMI 3.0: docs/master.md",
    ),
    (
        "fmusim (Reference FMUs)",
        "not recorded",
        "by hand (issue 30): all 16 archives",
    ),
];

pub fn run(o: Options) -> Result<(), String> {
    let out = crate::out_or_workspace(o.out, "out/compat");
    let fmus = crate::checkout::workspace_root()
        .join("target")
        .join("fmus");
    let mut written = 0;
    for version in FmiVersion::ALL {
        let dir = crate::checkout::version_dir(version, &fmus);
        let mut ids: Vec<String> = std::fs::read_dir(&dir)
            .map_err(|e| {
                format!(
                    "cannot read {} (run `flexarm package` first): {e}",
                    dir.display()
                )
            })?
            .flatten()
            .filter_map(|e| {
                let p = e.path();
                (p.extension()? == "fmu")
                    .then(|| p.file_stem().map(|s| s.to_string_lossy().into_owned()))?
            })
            .collect();
        ids.sort();
        for id in ids {
            let xml = crate::checkout::committed_xml_path(&id, version);
            let text = std::fs::read_to_string(&xml)
                .map_err(|e| format!("cannot read {}: {e}", xml.display()))?;
            let info = ModelInfo::parse(&text).map_err(|e| format!("{}: {e}", xml.display()))?;
            let fmu = dir.join(format!("{id}.fmu"));
            for (interface, coupling) in
                [("cs", Coupling::CoSimulation), ("me", Coupling::Continuous)]
            {
                let entry = Entry::new(&info, &fmu, coupling)?;
                for platform in platforms(version) {
                    let folder = out
                        .join(version_name(version))
                        .join(interface)
                        .join(platform)
                        .join("flexarm")
                        .join(env!("CARGO_PKG_VERSION"))
                        .join(&id);
                    entry.write(&folder, &fmu, version, interface, platform)?;
                    written += 1;
                }
            }
        }
    }
    std::fs::write(out.join("README.md"), readme())
        .map_err(|e| format!("cannot write {}: {e}", out.display()))?;
    println!("wrote {written} entries into {}", out.display());
    Ok(())
}

fn version_name(v: FmiVersion) -> &'static str {
    match v {
        FmiVersion::Fmi2 => "2.0",
        FmiVersion::Fmi3 => "3.0",
    }
}

/// The platform folders of the listing (the FMI version's own names) our archives carry.
fn platforms(v: FmiVersion) -> &'static [&'static str] {
    match v {
        FmiVersion::Fmi2 => &["linux64", "win64"],
        FmiVersion::Fmi3 => &["x86_64-linux", "x86_64-windows", "aarch64-linux"],
    }
}

/// One FMU's reference run: its inputs held constant (the k-th Real input at 0.01 k, so that
/// every one is exercised and an arm turns slowly), the first ten outputs recorded.
struct Entry {
    inputs: Vec<(String, f64)>,
    names: Vec<String>,
    rows: Vec<Vec<f64>>,
    me: bool,
}

impl Entry {
    fn new(info: &ModelInfo, fmu: &Path, coupling: Coupling) -> Result<Entry, String> {
        let inputs: Vec<(String, f64)> = info
            .variables
            .iter()
            .filter(|v| v.causality == Causality::Input && v.base_type == Some(BaseType::Real))
            .enumerate()
            .map(|(k, v)| (v.name.clone(), 0.01 * (k + 1) as f64))
            .collect();
        let outputs: Vec<String> = info
            .variables
            .iter()
            .filter(|v| v.causality == Causality::Output && v.base_type == Some(BaseType::Real))
            .take(MAX_VARIABLES)
            .map(|v| format!("fmu.{}", v.name))
            .collect();
        let scratch = flexarm_master::temp::TempDir::new("flexarm-compat-")?;
        let ssd = scratch.path().join("entry.ssd");
        let system = SystemDescription {
            name: "compat".into(),
            description: "one FMU, its inputs held".into(),
            components: vec![Component {
                name: "fmu".into(),
                source: fmu.to_string_lossy().into_owned(),
                connectors: Vec::new(),
                parameters: Vec::new(),
            }],
            connections: Vec::new(),
            settings: Settings::default(),
            parameter_files: Vec::new(),
        };
        std::fs::write(&ssd, system.to_xml()).map_err(|e| format!("{}: {e}", ssd.display()))?;
        let me = coupling == Coupling::Continuous;
        let mut sys = System::from_file_coupled(&ssd, coupling)?;
        let results = sys.run(&RunOptions {
            start: Some(0.0),
            stop: Some(STOP),
            step: Some(STEP),
            output_interval: Some(STEP),
            overrides: inputs
                .iter()
                .map(|(n, v)| (format!("fmu.{n}"), ParamValue::Real(*v)))
                .collect(),
            outputs: Some(outputs),
            quiet: true,
            tolerance: me.then_some(REL_TOL),
            ..RunOptions::default()
        })?;
        // The rows lead with the time, which the names leave out.
        let names = std::iter::once("time".to_string())
            .chain(
                results
                    .names
                    .iter()
                    .map(|n| n.strip_prefix("fmu.").unwrap_or(n).to_string()),
            )
            .collect();
        Ok(Entry {
            inputs,
            names,
            rows: results.rows,
            me,
        })
    }

    fn write(
        &self,
        dir: &Path,
        fmu: &Path,
        version: FmiVersion,
        interface: &str,
        platform: &str,
    ) -> Result<(), String> {
        let id = dir
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default();
        std::fs::create_dir_all(dir)
            .map_err(|e| format!("cannot create {}: {e}", dir.display()))?;
        let put = |name: String, text: &str| {
            let p = dir.join(name);
            std::fs::write(&p, text).map_err(|e| format!("cannot write {}: {e}", p.display()))
        };
        // The same archive in every folder: a hard link where the file system allows.
        let to = dir.join(format!("{id}.fmu"));
        let _ = std::fs::remove_file(&to);
        if std::fs::hard_link(fmu, &to).is_err() {
            std::fs::copy(fmu, &to).map_err(|e| format!("cannot copy {}: {e}", fmu.display()))?;
        }
        put(format!("{id}_ref.csv"), &csv(&self.names, &self.rows))?;
        if !self.inputs.is_empty() {
            let names: Vec<String> = std::iter::once("time".to_string())
                .chain(self.inputs.iter().map(|(n, _)| n.clone()))
                .collect();
            let rows: Vec<Vec<f64>> = [0.0, STOP]
                .iter()
                .map(|t| {
                    std::iter::once(*t)
                        .chain(self.inputs.iter().map(|(_, v)| *v))
                        .collect()
                })
                .collect();
            put(format!("{id}_in.csv"), &csv(&names, &rows))?;
        }
        put(
            format!("{id}_ref.opt"),
            &format!(
                "StartTime, 0.0\nStopTime, {STOP:?}\nStepSize, {STEP:?}\nRelTol, {REL_TOL:?}\n"
            ),
        )?;
        let mut r = String::new();
        let _ = writeln!(
            r,
            "# {id} (FMI {}, {interface}, {platform})\n",
            version_name(version)
        );
        let _ = writeln!(
            r,
            "Reference results from the flexarm master ({}), {STOP} s at a {STEP} s {}; inputs held \
             at the values of {id}_in.csv. Every platform folder holds the same archive: its \
             binaries give bit-identical results (docs/platforms.md).",
            if self.me {
                "Model Exchange, the master's adaptive Dormand-Prince at RelTol"
            } else {
                "Co-Simulation"
            },
            if self.me { "output interval" } else { "communication step" },
        );
        put("ReadMe.md".into(), &r)
    }
}

/// A CSV in the listing's form: quoted names, full-precision numbers.
fn csv(names: &[String], rows: &[Vec<f64>]) -> String {
    let mut s = names
        .iter()
        .map(|n| format!("\"{n}\""))
        .collect::<Vec<_>>()
        .join(",");
    s.push('\n');
    for row in rows {
        let line: Vec<String> = row.iter().map(|v| format!("{v:?}")).collect();
        s.push_str(&line.join(","));
        s.push('\n');
    }
    s
}

fn readme() -> String {
    let mut s = String::from(
        "# flexarm: FMI compatibility information\n\nEvery FMU of flexarm, FMI 2.0 and 3.0, \
         Co-Simulation and Model Exchange, per platform folder, in fmi-standard.org's layout \
         (`flexarm compat`). Importers tested:\n\n| tool | version | how |\n|---|---|---|\n",
    );
    for (tool, version, how) in IMPORTERS {
        let _ = writeln!(s, "| {tool} | {version} | {how} |");
    }
    s
}
