//! What the packager asks of an FMU crate: cargo's description of it (manifest, package,
//! workspace, the cdylib's file stem) and, once built, the library's own variable table for a
//! resources folder (`fmu_export_describe`), so that the XML comes from the table the binary
//! serves.

use model_description::read::ModelInfo;
use std::ffi::{c_char, CStr, CString};
use std::path::{Path, PathBuf};
use std::process::Command;

/// What cargo says of an FMU crate.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct CrateInfo {
    pub manifest: PathBuf,
    /// The package name (`cargo build -p`).
    pub package: String,
    /// The workspace the crate belongs to (its own folder when it is not in one).
    pub workspace_root: PathBuf,
    /// The `cdylib` target's name with `-` as `_`: the stem of the built library.
    pub library: String,
}

impl CrateInfo {
    /// The crate at `dir` (its folder or its Cargo.toml).
    pub fn of(dir: &Path) -> Result<CrateInfo, String> {
        let manifest = if dir.is_file() {
            dir.to_path_buf()
        } else {
            dir.join("Cargo.toml")
        };
        let manifest = std::fs::canonicalize(&manifest)
            .map_err(|e| format!("{}: no Cargo.toml there ({e})", dir.display()))?;
        let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
        let out = Command::new(cargo)
            .args([
                "metadata",
                "--no-deps",
                "--format-version",
                "1",
                "--manifest-path",
            ])
            .arg(&manifest)
            .output()
            .map_err(|e| format!("cannot run cargo metadata: {e}"))?;
        if !out.status.success() {
            return Err(format!(
                "cargo metadata failed for {}: {}",
                manifest.display(),
                String::from_utf8_lossy(&out.stderr).trim()
            ));
        }
        let meta: serde_json::Value = serde_json::from_slice(&out.stdout)
            .map_err(|e| format!("cargo metadata printed no JSON: {e}"))?;
        let package = meta["packages"]
            .as_array()
            .into_iter()
            .flatten()
            .find(|p| {
                p["manifest_path"]
                    .as_str()
                    .and_then(|m| std::fs::canonicalize(m).ok())
                    .is_some_and(|m| m == manifest)
            })
            .ok_or_else(|| format!("{} defines no package", manifest.display()))?;
        let name = package["name"].as_str().unwrap_or("?");
        let lib = package["targets"]
            .as_array()
            .into_iter()
            .flatten()
            .find(|t| {
                t["crate_types"]
                    .as_array()
                    .is_some_and(|k| k.iter().any(|k| k == "cdylib"))
            })
            .ok_or_else(|| {
                format!(
                    "package {name} has no cdylib target: add `[lib] crate-type = [\"cdylib\"]` \
                     to {}",
                    manifest.display()
                )
            })?;
        let workspace_root = meta["workspace_root"]
            .as_str()
            .map(PathBuf::from)
            .unwrap_or_else(|| manifest.parent().unwrap_or(dir).to_path_buf());
        Ok(CrateInfo {
            package: name.to_string(),
            workspace_root,
            library: lib["name"].as_str().unwrap_or(name).replace('-', "_"),
            manifest,
        })
    }
}

/// A model as the built library describes it for one resources folder.
pub struct Described {
    pub xml2: String,
    pub xml3: String,
    pub html: String,
    /// The FMI 2.0 description, read back (model identifier, variables).
    pub info: ModelInfo,
}

impl Described {
    pub fn model_identifier(&self) -> &str {
        self.info
            .co_simulation
            .as_ref()
            .map_or("", |cs| cs.model_identifier.as_str())
    }
}

/// Asks the built `library` for its model's description with the resources folder
/// `resources` (NULL: none).
pub fn describe(library: &Path, resources: Option<&Path>) -> Result<Described, String> {
    let resources = resources
        .map(|p| CString::new(p.to_string_lossy().as_bytes()))
        .transpose()
        .map_err(|_| "the resources path contains NUL".to_string())?;
    // SAFETY: loading the library runs its initialisers: an FMU crate's own code, which the
    // packager builds; the two symbols have the signatures `export_fmu!` gives them (checked
    // by name: a library without them was not made with `export_fmu!`).
    let [xml2, xml3, html] = unsafe {
        let lib = libloading::Library::new(library)
            .map_err(|e| format!("cannot load {}: {e}", library.display()))?;
        let query: libloading::Symbol<unsafe extern "C" fn(u32, *const c_char) -> *mut c_char> =
            lib.get(b"fmu_export_describe").map_err(|_| {
                format!(
                    "{} has no fmu_export_describe: its crate must call \
                     fmu_export::export_fmu!(YourModel)",
                    library.display()
                )
            })?;
        let free: libloading::Symbol<unsafe extern "C" fn(*mut c_char)> = lib
            .get(b"fmu_export_free")
            .map_err(|_| format!("{} has no fmu_export_free", library.display()))?;
        let mut texts = [String::new(), String::new(), String::new()];
        for (slot, what) in texts.iter_mut().zip([2u32, 3, 0]) {
            let p = query(
                what,
                resources.as_ref().map_or(std::ptr::null(), |r| r.as_ptr()),
            );
            if p.is_null() {
                return Err(format!(
                    "{}: the model could not describe itself (its message is above)",
                    library.display()
                ));
            }
            *slot = CStr::from_ptr(p).to_string_lossy().into_owned();
            free(p);
        }
        texts
    };
    let info = ModelInfo::parse(&xml2)
        .map_err(|e| format!("{}: its own model description: {e}", library.display()))?;
    if info.co_simulation.is_none() {
        return Err(format!(
            "{}: the model declares no Co-Simulation",
            library.display()
        ));
    }
    Ok(Described {
        xml2,
        xml3,
        html,
        info,
    })
}
