//! `flexarm package-crate DIR`: any crate whose `cdylib` uses `fmu_export::export_fmu!` (a
//! user's own model) into validated FMI 2.0 and FMI 3.0 archives. The crate is built by the
//! same routes as our FMUs (linux64 for glibc 2.17, win64), its built library is asked for its
//! variable table (`fmu_export_describe`, so the XML comes from the same table the binary
//! serves), and the archives get the binaries, that XML, the HTML documentation and the
//! crate's `resources/` folder, if it has one.

use crate::package::{build_selected, write_archive, Archive, Build, FmiVersion, Platform};
use std::ffi::{c_char, CStr};
use std::path::{Path, PathBuf};
use std::process::Command;

/// What cargo says of the crate.
struct CrateInfo {
    manifest: PathBuf,
    /// The `cdylib` target's name with `-` as `_`: the stem of the built library.
    library: String,
}

fn crate_info(dir: &Path) -> Result<CrateInfo, String> {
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
    Ok(CrateInfo {
        manifest,
        library: lib["name"].as_str().unwrap_or(name).replace('-', "_"),
    })
}

/// The three texts the library's `fmu_export_describe` gives for the resources folder
/// `resources`: FMI 2.0 XML, FMI 3.0 XML, HTML.
fn describe(library: &Path, resources: Option<&Path>) -> Result<[String; 3], String> {
    let resources = resources
        .map(|p| std::ffi::CString::new(p.to_string_lossy().as_bytes()))
        .transpose()
        .map_err(|_| "the resources path contains NUL".to_string())?;
    // SAFETY: loading the user's library runs its initialisers: an FMU is trusted code; the
    // two symbols have the signatures `export_fmu!` gives them (checked by name only: a
    // library without them was not made with `export_fmu!`).
    unsafe {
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
        Ok(texts)
    }
}

/// The model identifier of an FMI 2.0 model description.
fn model_identifier(xml: &str) -> Result<String, String> {
    let start = xml
        .find("modelIdentifier=\"")
        .ok_or("the model description has no modelIdentifier")?
        + "modelIdentifier=\"".len();
    let end = xml[start..]
        .find('"')
        .ok_or("unterminated modelIdentifier")?;
    Ok(xml[start..start + end].to_string())
}

/// The crate's `resources/` folder, file by file (one level: what a model reads by name).
fn resources(dir: &Path) -> Result<Vec<(String, Vec<u8>)>, String> {
    let res = dir.join("resources");
    let mut out = Vec::new();
    if !res.is_dir() {
        return Ok(out);
    }
    let entries = std::fs::read_dir(&res).map_err(|e| format!("{}: {e}", res.display()))?;
    for e in entries.flatten() {
        if e.path().is_file() {
            let bytes =
                std::fs::read(e.path()).map_err(|err| format!("{}: {err}", e.path().display()))?;
            out.push((e.file_name().to_string_lossy().into_owned(), bytes));
        }
    }
    out.sort();
    Ok(out)
}

/// Builds the crate at `dir` and writes `<out>/<id>.fmu` and `<out>/fmi3/<id>.fmu`.
pub fn package_crate(dir: &Path, out: &Path, build: &Build) -> Result<Vec<PathBuf>, String> {
    let info = crate_info(dir)?;
    let select = vec![
        "--manifest-path".to_string(),
        info.manifest.to_string_lossy().into_owned(),
    ];
    build_selected(&select, build)?;
    // The table comes from the Linux library (this machine's): every platform's binary is
    // built from the same source.
    let host = Platform::Linux64.library(&info.library, build.native_linux);
    let crate_dir = info.manifest.parent().unwrap_or(dir);
    let res_dir = crate_dir.join("resources");
    let [xml2, xml3, html] = describe(&host, res_dir.is_dir().then_some(res_dir.as_path()))?;
    let id = model_identifier(&xml2)?;
    let res = resources(crate_dir)?;
    let mut written = Vec::new();
    for (version, xml) in [(FmiVersion::Fmi2, xml2), (FmiVersion::Fmi3, xml3)] {
        let archive = Archive {
            id: &id,
            library: &info.library,
            xml,
            html: html.clone(),
            resources: &res,
        };
        written.push(write_archive(&archive, out, build, version)?);
    }
    Ok(written)
}
