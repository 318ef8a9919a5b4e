//! `flexarm package`: build the shared libraries and write finished `.fmu` archives.

use crate::catalogue::FmuSpec;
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

/// The committed copy of an FMU's model description.
pub fn committed_xml_path(spec: &FmuSpec) -> PathBuf {
    workspace_root()
        .join("modelDescription")
        .join(format!("{}.xml", spec.model_identifier()))
}
