//! Where things are in the checkout this binary was built from: its root, the target folder,
//! the FMI 3.0 subfolder convention, the committed model descriptions (what the packager, the
//! scenarios, the benchmarks and the compatibility tree read).

use model_description::FmiVersion;
use std::path::{Path, PathBuf};

/// The workspace root (this crate lives in `<root>/tools`).
pub fn workspace_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("tools/ has a parent")
        .to_path_buf()
}

/// The cargo target folder (`CARGO_TARGET_DIR`, else `<root>/target`).
pub fn target_dir() -> PathBuf {
    std::env::var_os("CARGO_TARGET_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| workspace_root().join("target"))
}

/// Where the archives of `version` go, under the FMU folder (FMI 2.0 at its top, as every
/// scenario expects; FMI 3.0 in `fmi3/`). One shared library exports both versions'
/// functions, so the two archives of an FMU differ in their modelDescription.xml and folder
/// names only.
pub fn version_dir(version: FmiVersion, out: &Path) -> PathBuf {
    match version {
        FmiVersion::Fmi2 => out.to_path_buf(),
        FmiVersion::Fmi3 => out.join("fmi3"),
    }
}

/// The committed copy of an FMU's model description (FMI 3.0's in `modelDescription/fmi3/`).
pub fn committed_xml_path(model_identifier: &str, version: FmiVersion) -> PathBuf {
    version_dir(version, &workspace_root().join("modelDescription"))
        .join(format!("{model_identifier}.xml"))
}

/// The committed FMI 2.0 model descriptions, read (what the scenarios are wired from).
pub fn committed_models() -> Result<Vec<model_description::read::ModelInfo>, String> {
    let dir = workspace_root().join("modelDescription");
    let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
        .map_err(|e| format!("cannot read {}: {e}", dir.display()))?
        .flatten()
        .map(|e| e.path())
        .filter(|p| p.extension().is_some_and(|x| x == "xml"))
        .collect();
    files.sort();
    files
        .iter()
        .map(|p| {
            let text = std::fs::read_to_string(p).map_err(|e| format!("{}: {e}", p.display()))?;
            model_description::read::ModelInfo::parse(&text)
                .map_err(|e| format!("{}: {e}", p.display()))
        })
        .collect()
}
