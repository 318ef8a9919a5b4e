//! Every packaged FMU imported by the `fmi` crate (fmi-rs, the Rust FMI library), a
//! second importer independent of our master: its schema parser reads our model descriptions,
//! its bindings instantiate, initialise and step every FMU; the arms driven by a torque agree
//! bit for bit with the same calls made through our master's importer. Needs the packaged FMUs
//! (`flexarm package`).

use flexarm_master::fmu::Fmu;
use fmi::fmi2::import::Fmi2Import;
use fmi::fmi2::instance::{CoSimulation, Common};
use fmi::schema::fmi2::{
    Causality, Fmi2ModelDescription as FmiModelDescription, ScalarVariableElement,
};
use fmi::traits::FmiImport;
use std::path::{Path, PathBuf};

/// Every FMU we ship: one per arm preset, one per law (each law's preset file is named by it).
fn shipped() -> Vec<String> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let mut names = Vec::new();
    for dir in ["fmu-plant/presets", "fmu-controller/presets"] {
        let mut here: Vec<String> = std::fs::read_dir(root.join(dir))
            .expect("the presets")
            .filter_map(|e| {
                let p = e.ok()?.path();
                let stem = p.file_stem()?.to_string_lossy().into_owned();
                (p.extension()? == "json").then_some(stem)
            })
            .collect();
        here.sort();
        names.extend(here);
    }
    assert!(names.len() >= 8, "{names:?}");
    names
}
const STEPS: usize = 200;
const H: f64 = 1e-3;

/// The packaged FMI 2.0 archive of `name`.
fn fmu(name: &str) -> PathBuf {
    packaged(&format!("{name}.fmu"))
}

/// A file of target/fmus, which `flexarm package` writes.
fn packaged(file: &str) -> PathBuf {
    let p = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../target/fmus")
        .join(file);
    assert!(
        p.exists(),
        "{} is missing: run `flexarm package`",
        p.display()
    );
    p
}

/// Parameters set before initialisation: TipVelocityFeedback's default gain is 0, which
/// would leave its outputs at 0 and test nothing.
fn parameters(name: &str) -> Vec<(&'static str, f64)> {
    match name {
        "TipVelocityFeedback" => vec![("joint[1].gain", -0.5), ("joint[2].gain", -1.0)],
        _ => vec![],
    }
}

/// A small, time-varying value for input k at time t: every input moves.
fn input(k: usize, t: f64) -> f64 {
    0.01 * (1.0 + k as f64) * (2.0 * t + k as f64).sin()
}

/// Value references of the Real variables of one causality, as the `fmi` crate parsed them.
fn reals(md: &FmiModelDescription, c: Causality) -> Vec<u32> {
    md.get_model_variables()
        .filter(|v| v.causality == c && matches!(v.elem, ScalarVariableElement::Real(_)))
        .map(|v| v.value_reference)
        .collect()
}

/// Runs an FMU through the `fmi` crate: every Real input driven by [`input`]; returns the
/// inputs, the outputs and every Real output after every step.
fn run_fmi_crate(name: &str) -> (Vec<u32>, Vec<u32>, Vec<Vec<f64>>) {
    let import: Fmi2Import = fmi::import::from_path(fmu(name))
        .unwrap_or_else(|e| panic!("{name}: the fmi crate cannot import it: {e}"));
    let md = import.model_description();
    assert_eq!(md.fmi_version, "2.0");
    let (inputs, outputs) = (reals(md, Causality::Input), reals(md, Causality::Output));
    assert!(!outputs.is_empty(), "{name} has outputs");
    let mut inst = import
        .instantiate_cs("fmi-rs", false, true)
        .unwrap_or_else(|e| panic!("{name}: instantiate: {e}"));
    inst.setup_experiment(None, 0.0, None).expect("setup");
    for (p, v) in parameters(name) {
        let vr = md
            .model_variable_by_name(p)
            .expect("parameter")
            .value_reference;
        inst.set_real(&[vr], &[v]).expect("set parameter");
    }
    inst.enter_initialization_mode().expect("enter init");
    inst.exit_initialization_mode().expect("exit init");
    let rows = record(inputs.len(), outputs.len(), |t, u, y| {
        inst.set_real(&inputs, u).expect("set inputs");
        inst.do_step(t, H, true)
            .unwrap_or_else(|e| panic!("{name}: step at {t}: {e}"));
        inst.get_real(&outputs, y).expect("get outputs");
    });
    inst.terminate().expect("terminate");
    (inputs, outputs, rows)
}

/// The same calls through our master's importer (fmi-sys bindings).
fn run_master(name: &str, inputs: &[u32], outputs: &[u32]) -> Vec<Vec<f64>> {
    let f = Fmu::load(&fmu(name)).expect("our importer loads it");
    let mut inst = f.instantiate("master", false).expect("instantiate");
    inst.setup(0.0, None).expect("setup");
    for (p, v) in parameters(name) {
        let vr = f.info.variable(p).expect("parameter").value_reference;
        inst.set_real(&[vr], &[v]).expect("set parameter");
    }
    inst.enter_initialization().expect("enter");
    inst.exit_initialization().expect("exit");
    record(inputs.len(), outputs.len(), |t, u, y| {
        inst.set_real(inputs, u).expect("set");
        inst.do_step(t, H).expect("step");
        inst.get_real(outputs, y).expect("get");
    })
}

/// The loop both importers run: at each step the inputs by [`input`], one `step(t, u, y)`, and
/// the outputs `y` it read kept as a row.
fn record(
    n_in: usize,
    n_out: usize,
    mut step: impl FnMut(f64, &[f64], &mut [f64]),
) -> Vec<Vec<f64>> {
    let (mut u, mut y) = (vec![0.0; n_in], vec![0.0; n_out]);
    (0..STEPS)
        .map(|k| {
            let t = k as f64 * H;
            for (j, v) in u.iter_mut().enumerate() {
                *v = input(j, t);
            }
            step(t, &u, &mut y);
            y.clone()
        })
        .collect()
}

#[test]
fn every_packaged_fmu_runs_in_the_fmi_crate_as_in_our_master() {
    for name in &shipped() {
        let (inputs, outputs, rows) = run_fmi_crate(name);
        assert!(
            rows.iter().flatten().all(|x| x.is_finite()),
            "{name}: non-finite outputs"
        );
        let first = &rows[0];
        assert!(
            rows.iter().any(|r| r != first),
            "{name}: the outputs never changed: nothing was tested"
        );
        let ours = run_master(name, &inputs, &outputs);
        assert_eq!(rows, ours, "{name}: the two importers disagree");
    }
}

/// The packaged FMI 3.0 archive of `name`.
fn fmu3(name: &str) -> PathBuf {
    packaged(&format!("fmi3/{name}.fmu"))
}

/// Unpacks the FMI 3.0 archive and hands it to the `fmi` crate. Its schema (fmi-schema 0.8)
/// lacks the `unit` and `displayUnit` attributes of `Float64` that the FMI 3.0 XSD has
/// (fmi3RealVariableAttributes) and refuses the file for them; checked here, and the two
/// attributes are then dropped from the copy that crate reads (nothing else changes, and the
/// binary is the packaged one).
fn fmi3_import(name: &str) -> fmi::fmi3::import::Fmi3Import {
    use fmi::schema::traits::FmiModelDescription as _;
    use fmi::traits::FmiImport as _;
    let dir = tempfile::tempdir().expect("temp dir");
    let file = std::fs::File::open(fmu3(name)).expect("open the archive");
    zip::ZipArchive::new(file)
        .and_then(|mut z| z.extract(dir.path()))
        .expect("unzip");
    let xml = std::fs::read_to_string(dir.path().join("modelDescription.xml")).expect("XML");
    let refused = fmi::fmi3::schema::Fmi3ModelDescription::deserialize(&xml)
        .expect_err("fmi-schema 0.8 refuses Float64 units (if it stops, drop the workaround)");
    assert!(
        refused.to_string().contains("unit"),
        "{name}: the fmi crate refuses the XML for another reason: {refused}"
    );
    let mut stripped = String::with_capacity(xml.len());
    for line in xml.lines() {
        let mut l = line.to_string();
        if l.trim_start().starts_with("<Float64 ") {
            for attr in [" unit=\"", " displayUnit=\""] {
                if let Some(a) = l.find(attr) {
                    let b =
                        a + attr.len() + l[a + attr.len()..].find('"').expect("closing quote") + 1;
                    l.replace_range(a..b, "");
                }
            }
        }
        stripped.push_str(&l);
        stripped.push('\n');
    }
    fmi::fmi3::import::Fmi3Import::new(dir, &stripped)
        .unwrap_or_else(|e| panic!("{name}: the fmi crate cannot read the FMI 3.0 XML: {e}"))
}

/// The FMI 3.0 archive through the `fmi` crate's FMI 3.0 importer, with the same value
/// references (the archives share the variable table) and the same calls.
fn run_fmi_crate_fmi3(name: &str, inputs: &[u32], outputs: &[u32]) -> Vec<Vec<f64>> {
    use fmi::fmi3::{CoSimulation as _, Common as _, Fmi3Model as _, GetSet as _};
    let import = fmi3_import(name);
    let md = import.model_description();
    assert_eq!(md.fmi_version, "3.0");
    let mut inst = import
        .instantiate_cs("fmi-rs", false, true, false, false, &[])
        .unwrap_or_else(|e| panic!("{name}: instantiate: {e}"));
    inst.enter_initialization_mode(None, 0.0, None)
        .expect("enter init");
    let reference = Fmu::load(&fmu(name)).expect("the FMI 2.0 archive");
    for (p, v) in parameters(name) {
        let vr = reference
            .info
            .variable(p)
            .expect("parameter")
            .value_reference;
        inst.set_float64(&[vr], &[v]).expect("set parameter");
    }
    inst.exit_initialization_mode().expect("exit init");
    let mut rows = Vec::new();
    let mut u = vec![0.0; inputs.len()];
    let mut y = vec![0.0; outputs.len()];
    let (mut event, mut terminate, mut early, mut last) = (false, false, false, 0.0);
    for k in 0..STEPS {
        let t = k as f64 * H;
        for (j, v) in u.iter_mut().enumerate() {
            *v = input(j, t);
        }
        inst.set_float64(inputs, &u).expect("set inputs");
        inst.do_step(
            t,
            H,
            true,
            &mut event,
            &mut terminate,
            &mut early,
            &mut last,
        )
        .unwrap_or_else(|e| panic!("{name}: step at {t}: {e}"));
        assert!(!event && !terminate && !early && last == t + H);
        inst.get_float64(outputs, &mut y).expect("get outputs");
        rows.push(y.clone());
    }
    inst.terminate().expect("terminate");
    rows
}

#[test]
fn every_fmi3_fmu_runs_in_the_fmi_crate_as_its_fmi2_archive() {
    for name in &shipped() {
        let (inputs, outputs, rows) = run_fmi_crate(name);
        let rows3 = run_fmi_crate_fmi3(name, &inputs, &outputs);
        assert_eq!(rows, rows3, "{name}: FMI 3.0 and FMI 2.0 disagree");
    }
}
