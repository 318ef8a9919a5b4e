//! What to package: the FMUs this repository ships (`fmus.json` at its root) or a user's
//! crate, each an FMU crate with the files of its `resources/` folder. Both go the same way
//! through the packager.

use crate::checkout::workspace_root;
use std::path::{Path, PathBuf};

/// One FMU to package.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Entry {
    /// The crate whose cdylib serves the FMU.
    pub crate_dir: PathBuf,
    /// `resources/<name>` and the file it is copied from, in name order.
    pub resources: Vec<(String, PathBuf)>,
}

#[derive(serde::Deserialize)]
#[serde(deny_unknown_fields)]
struct File {
    #[allow(dead_code)]
    about: String,
    fmus: Vec<FileEntry>,
}

#[derive(serde::Deserialize)]
#[serde(deny_unknown_fields)]
struct FileEntry {
    #[serde(rename = "crate")]
    crate_dir: String,
    resources: std::collections::BTreeMap<String, String>,
}

/// The catalogue file of this repository.
pub fn path() -> PathBuf {
    workspace_root().join("fmus.json")
}

/// The FMUs of the catalogue file `path`; relative paths are from the file's folder.
pub fn read(path: &Path) -> Result<Vec<Entry>, String> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| format!("cannot read {}: {e}", path.display()))?;
    let file: File = serde_json::from_str(&text).map_err(|e| format!("{}: {e}", path.display()))?;
    let base = path.parent().unwrap_or(Path::new("."));
    Ok(file
        .fmus
        .into_iter()
        .map(|e| Entry {
            crate_dir: base.join(e.crate_dir),
            resources: e
                .resources
                .into_iter()
                .map(|(name, from)| (name, base.join(from)))
                .collect(),
        })
        .collect())
}

/// The FMUs this repository ships: the catalogue file's (the arms), then one per control
/// law.
pub fn shipped() -> Result<Vec<Entry>, String> {
    let mut entries = read(&path())?;
    entries.extend(controllers());
    Ok(entries)
}

/// One FMU per law of `fmu_controller`'s list (its preset `fmu-controller/presets/<kind>.json`
/// as controller.json, and the shipped arm it names as arm.json): the list of laws is the
/// controllers' catalogue, so that a new law needs no entry in fmus.json.
fn controllers() -> Vec<Entry> {
    let root = workspace_root();
    let presets = fmu_controller::config::ControllerConfig::presets();
    presets
        .iter()
        .zip(fmu_controller::config::KINDS)
        .map(|(config, kind)| {
            let mut resources = vec![(
                "controller.json".to_string(),
                root.join(format!("fmu-controller/presets/{kind}.json")),
            )];
            if let Some(arm) = &config.arm {
                let from = root.join(format!("fmu-plant/presets/{arm}.json"));
                resources.push(("arm.json".to_string(), from));
            }
            resources.sort();
            Entry {
                crate_dir: root.join("fmu-controller/fmu"),
                resources,
            }
        })
        .collect()
}

/// A user's crate: its folder's `resources/`, file by file (one level: what a model reads by
/// name).
pub fn of_crate(dir: &Path) -> Result<Entry, String> {
    // From the current directory: cargo builds it from the workspace's.
    let dir = &std::path::absolute(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    let crate_dir = if dir.is_file() {
        dir.parent().unwrap_or(Path::new(".")).to_path_buf()
    } else {
        dir.to_path_buf()
    };
    let res = crate_dir.join("resources");
    let mut resources = Vec::new();
    if res.is_dir() {
        let entries = std::fs::read_dir(&res).map_err(|e| format!("{}: {e}", res.display()))?;
        for e in entries.flatten() {
            if e.path().is_file() {
                resources.push((e.file_name().to_string_lossy().into_owned(), e.path()));
            }
        }
    }
    resources.sort();
    Ok(Entry {
        crate_dir,
        resources,
    })
}

impl Entry {
    /// The resources' contents, `(name, bytes)`.
    pub fn read_resources(&self) -> Result<Vec<(String, Vec<u8>)>, String> {
        self.resources
            .iter()
            .map(|(name, from)| {
                std::fs::read(from)
                    .map(|b| (name.clone(), b))
                    .map_err(|e| format!("cannot read {}: {e}", from.display()))
            })
            .collect()
    }

    /// The resources as a folder of their own (for the library to describe itself with).
    pub fn stage(&self) -> Result<flexarm_master::temp::TempDir, String> {
        let dir = flexarm_master::temp::TempDir::new("flexarm-resources-")?;
        for (name, bytes) in self.read_resources()? {
            let to = dir.path().join(&name);
            std::fs::write(&to, bytes)
                .map_err(|e| format!("cannot write {}: {e}", to.display()))?;
        }
        Ok(dir)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The catalogue ships every preset of the plant and the controllers once, and each
    /// controller that names a nominal arm gets that arm's preset as its arm.json.
    #[test]
    fn the_catalogue_ships_every_preset_with_its_arm() {
        let entries = shipped().unwrap();
        let text = |p: &Path| std::fs::read_to_string(p).unwrap();
        let mut arms = Vec::new();
        let mut controllers = Vec::new();
        for e in &entries {
            let files: std::collections::HashMap<&str, &PathBuf> =
                e.resources.iter().map(|(n, p)| (n.as_str(), p)).collect();
            match files.get("controller.json") {
                Some(c) => {
                    let config =
                        fmu_controller::config::ControllerConfig::from_json(&text(c)).unwrap();
                    let arm = files.get("arm.json").map(|a| text(a));
                    let expected = config.preset_arm().map(|_| {
                        let name = config.arm.clone().unwrap();
                        workspace_root().join(format!("fmu-plant/presets/{name}.json"))
                    });
                    assert_eq!(arm, expected.map(|p| text(&p)), "{}", c.display());
                    controllers.push(text(c));
                }
                None => arms.push(text(files["arm.json"])),
            }
        }
        // The same names, each once, in any order.
        let once_each = |mut listed: Vec<String>, presets: &[&str], what: &str| {
            let mut presets: Vec<String> = presets.iter().map(|s| s.to_string()).collect();
            listed.sort();
            presets.sort();
            assert_eq!(listed, presets, "every {what} preset, once");
        };
        once_each(arms.clone(), fmu_plant::config::PRESETS, "arm");
        once_each(controllers, fmu_controller::config::PRESETS, "controller");
    }

    #[test]
    fn bad_catalogues_are_refused_clearly() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("fmus.json");
        std::fs::write(
            &p,
            r#"{"about": "", "fmus": [{"crate": "x", "resource": {}}]}"#,
        )
        .unwrap();
        let e = read(&p).unwrap_err();
        assert!(e.contains("unknown field `resource`"), "{e}");
        std::fs::write(&p, "{").unwrap();
        assert!(read(&p).unwrap_err().contains("fmus.json"));
    }
}
