//! Temporary folders for unpacked archives (`.fmu`, `.ssp`). Names are unique and created
//! exclusively, so a run never sees another run's files even where process ids repeat
//! (PID namespaces); each folder is removed when dropped, on error paths too, and, once
//! [`remove_on_signal`] is installed, on SIGINT, SIGTERM and SIGHUP.

use crate::error::Result;
use std::path::{Path, PathBuf};
use std::sync::Mutex;

/// Folders currently alive, for the signal handler.
static LIVE: Mutex<Vec<PathBuf>> = Mutex::new(Vec::new());

fn live() -> std::sync::MutexGuard<'static, Vec<PathBuf>> {
    LIVE.lock().unwrap_or_else(|e| e.into_inner())
}

pub struct TempDir(tempfile::TempDir);

impl TempDir {
    /// A new empty folder `<system temp>/<prefix>XXXXXX`.
    pub fn new(prefix: &str) -> Result<TempDir> {
        Self::new_in(&std::env::temp_dir(), prefix)
    }

    /// A new empty folder `<parent>/<prefix>XXXXXX`.
    pub fn new_in(parent: &Path, prefix: &str) -> Result<TempDir> {
        let dir = tempfile::Builder::new()
            .prefix(prefix)
            .tempdir_in(parent)
            .map_err(|e| {
                format!(
                    "cannot create a temporary folder in {}: {e}",
                    parent.display()
                )
            })?;
        live().push(dir.path().to_path_buf());
        Ok(TempDir(dir))
    }

    /// Keeps the folder under a new name (an atomic rename), no longer temporary.
    pub fn persist(self, to: &Path) -> std::io::Result<()> {
        // Renamed away, the drop that follows finds nothing left to remove.
        std::fs::rename(self.0.path(), to)
    }

    pub fn path(&self) -> &Path {
        self.0.path()
    }
}

impl Drop for TempDir {
    fn drop(&mut self) {
        live().retain(|p| p != self.0.path());
        // The folder itself is removed by tempfile's own drop.
    }
}

/// Makes SIGINT, SIGTERM and SIGHUP remove every live temporary folder before the process
/// exits with status 130. For programs (the CLI); a library must not take the signals.
pub fn remove_on_signal() -> Result<()> {
    ctrlc::set_handler(|| {
        for dir in live().drain(..) {
            let _ = std::fs::remove_dir_all(&dir);
        }
        eprintln!("\nflexarm: interrupted; temporary files removed");
        std::process::exit(130);
    })
    .map_err(|e| format!("cannot install the signal handler: {e}").into())
}
