//! `flexarm package`: build the shared libraries and write finished `.fmu` archives.

use crate::catalogue::FmuSpec;
use flexarm_tools::master::SystemDescription;
use std::fs::File;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::Command;
use zip::write::SimpleFileOptions;
use zip::{CompressionMethod, ZipWriter};

/// The workspace root (this crate lives in `<root>/tools`).
pub fn workspace_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("tools/ has a parent")
        .to_path_buf()
}

pub fn target_dir() -> PathBuf {
    std::env::var_os("CARGO_TARGET_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| workspace_root().join("target"))
}

/// Builds the release shared libraries the FMUs need.
pub fn build_libraries(specs: &[FmuSpec]) -> Result<(), String> {
    let mut packages: Vec<&str> = specs.iter().map(|s| s.package).collect();
    packages.sort_unstable();
    packages.dedup();
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let mut cmd = Command::new(cargo);
    cmd.current_dir(workspace_root())
        .args(["build", "--release", "--lib"]);
    for p in packages {
        cmd.args(["-p", p]);
    }
    let status = cmd.status().map_err(|e| format!("cannot run cargo: {e}"))?;
    if !status.success() {
        return Err(format!(
            "cargo build of the FMU libraries failed ({status})"
        ));
    }
    Ok(())
}

/// Writes `<out>/<modelIdentifier>.fmu` for one FMU.
pub fn write_fmu(spec: &FmuSpec, out: &Path) -> Result<PathBuf, String> {
    let id = spec.model_identifier();
    let lib = target_dir()
        .join("release")
        .join(format!("lib{}.so", spec.library));
    let binary = std::fs::read(&lib)
        .map_err(|e| format!("cannot read {} (build it first): {e}", lib.display()))?;
    std::fs::create_dir_all(out).map_err(|e| format!("cannot create {}: {e}", out.display()))?;
    let path = out.join(format!("{id}.fmu"));
    let file = File::create(&path).map_err(|e| format!("cannot create {}: {e}", path.display()))?;
    let mut zip = ZipWriter::new(file);
    let opts = SimpleFileOptions::default().compression_method(CompressionMethod::Deflated);
    let mut add = |name: &str, bytes: &[u8]| -> Result<(), String> {
        zip.start_file(name, opts)
            .map_err(|e| format!("{}: {e}", path.display()))?;
        zip.write_all(bytes)
            .map_err(|e| format!("{}: {e}", path.display()))
    };
    add("modelDescription.xml", spec.description.to_xml().as_bytes())?;
    add(&format!("binaries/linux64/{id}.so"), &binary)?;
    for (name, bytes) in &spec.resources {
        add(&format!("resources/{name}"), bytes)?;
    }
    add(
        "documentation/index.html",
        spec.description.to_html().as_bytes(),
    )?;
    zip.finish()
        .map_err(|e| format!("{}: {e}", path.display()))?;
    Ok(path)
}

/// An identifier (letters, digits, `_`, not starting with a digit): OMSimulator refuses other
/// system names, e.g. `deluca-fig5`.
pub fn identifier(name: &str) -> String {
    let mut id: String = name
        .chars()
        .map(|c| if c.is_ascii_alphanumeric() { c } else { '_' })
        .collect();
    if !id.starts_with(|c: char| c.is_ascii_alphabetic() || c == '_') {
        id.insert(0, '_');
    }
    id
}

/// Writes `<out>/<name>.ssp`: a self-contained SSP archive of `system` with
/// `SystemStructure.ssd` at its root and every FMU it uses, copied from `fmus`, under
/// `resources/`; system and component names made identifiers. Other tools (libcosim,
/// OMSimulator) run it as it is.
pub fn write_ssp(
    name: &str,
    system: &SystemDescription,
    fmus: &Path,
    out: &Path,
) -> Result<PathBuf, String> {
    let mut ssd = system.clone();
    ssd.name = identifier(&system.name);
    let mut files: Vec<String> = Vec::new();
    let renamed: Vec<(String, String)> = ssd
        .components
        .iter()
        .map(|c| (c.name.clone(), identifier(&c.name)))
        .collect();
    for c in &mut ssd.components {
        let file = Path::new(&c.source)
            .file_name()
            .ok_or(format!("component '{}' has no FMU file name", c.name))?
            .to_string_lossy()
            .into_owned();
        c.source = format!("resources/{file}");
        c.name = identifier(&c.name);
        if !files.contains(&file) {
            files.push(file);
        }
    }
    let rename = |n: &mut String| {
        if let Some((_, new)) = renamed.iter().find(|(old, _)| old == n) {
            *n = new.clone();
        }
    };
    for c in &mut ssd.connections {
        rename(&mut c.start_element);
        rename(&mut c.end_element);
    }
    std::fs::create_dir_all(out).map_err(|e| format!("cannot create {}: {e}", out.display()))?;
    let path = out.join(format!("{name}.ssp"));
    let file = File::create(&path).map_err(|e| format!("cannot create {}: {e}", path.display()))?;
    let mut zip = ZipWriter::new(file);
    // FMUs are zip archives already: stored, not compressed again.
    let stored = SimpleFileOptions::default().compression_method(CompressionMethod::Stored);
    let deflated = SimpleFileOptions::default().compression_method(CompressionMethod::Deflated);
    let err = |e: &dyn std::fmt::Display| format!("{}: {e}", path.display());
    zip.start_file("SystemStructure.ssd", deflated)
        .map_err(|e| err(&e))?;
    zip.write_all(ssd.to_xml().as_bytes())
        .map_err(|e| err(&e))?;
    for f in &files {
        let src = fmus.join(f);
        let bytes = std::fs::read(&src).map_err(|e| {
            format!(
                "cannot read {} (package the FMUs first): {e}",
                src.display()
            )
        })?;
        zip.start_file(format!("resources/{f}"), stored)
            .map_err(|e| err(&e))?;
        zip.write_all(&bytes).map_err(|e| err(&e))?;
    }
    zip.finish().map_err(|e| err(&e))?;
    Ok(path)
}

/// The committed copy of an FMU's model description.
pub fn committed_xml_path(spec: &FmuSpec) -> PathBuf {
    workspace_root()
        .join("modelDescription")
        .join(format!("{}.xml", spec.model_identifier()))
}
