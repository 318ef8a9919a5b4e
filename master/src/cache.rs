//! A cache of unpacked FMUs, so that a repeated run does not unzip its FMUs again.
//!
//! An archive is unpacked once into `<cache>/<content hash>/` (XXH3-128 of the archive's
//! bytes: a changed file is a new entry, the same FMU at two paths one entry). A small index
//! maps the archive's path, size and modification time to its hash, so that a repeated run
//! reads no archive at all. Entries are unpacked into a temporary folder beside them and
//! renamed into place, so that processes starting at once (sweep workers) never see a
//! half-unpacked FMU: the loser of a race drops its copy and uses the winner's.
//!
//! Where: `$FLEXARM_CACHE_DIR`, else `$XDG_CACHE_HOME/flexarm/fmus`, else
//! `~/.cache/flexarm/fmus`; `FLEXARM_CACHE_DIR=off` unpacks every run into a temporary folder.

use crate::error::Result;
use crate::temp::TempDir;
use std::path::{Path, PathBuf};

/// The cache folder, or `None` when caching is off or no folder can be named.
pub fn root() -> Option<PathBuf> {
    match std::env::var_os("FLEXARM_CACHE_DIR") {
        Some(v) if v == "off" || v.is_empty() => None,
        Some(v) => Some(PathBuf::from(v)),
        None => std::env::var_os("XDG_CACHE_HOME")
            .map(PathBuf::from)
            .or_else(|| std::env::var_os("HOME").map(|h| PathBuf::from(h).join(".cache")))
            .map(|c| c.join("flexarm").join("fmus")),
    }
}

fn stamp(archive: &Path) -> Option<String> {
    let meta = std::fs::metadata(archive).ok()?;
    let mtime = meta
        .modified()
        .ok()?
        .duration_since(std::time::UNIX_EPOCH)
        .ok()?
        .as_nanos();
    Some(format!("{} {} {mtime}", archive.display(), meta.len()))
}

fn write_atomic(path: &Path, text: &str) -> std::io::Result<()> {
    let dir = path.parent().unwrap_or(Path::new("."));
    let mut tmp = tempfile::NamedTempFile::new_in(dir)?;
    std::io::Write::write_all(&mut tmp, text.as_bytes())?;
    tmp.persist(path).map(|_| ()).map_err(|e| e.error)
}

/// The unpacked folder of `archive` in the cache `root`, unpacking it first if needed.
pub fn unpacked_in(root: &Path, archive: &Path) -> Result<PathBuf> {
    let ctx = |e: std::io::Error| format!("FMU cache {}: {e}", root.display());
    std::fs::create_dir_all(root.join("index")).map_err(ctx)?;
    let canonical = archive
        .canonicalize()
        .map_err(|e| format!("cannot open {}: {e}", archive.display()))?;
    let stamp = stamp(&canonical);
    let index = stamp.as_ref().map(|s| {
        root.join("index")
            .join(format!("{:016x}", xxhash_rust::xxh3::xxh3_64(s.as_bytes())))
    });
    // The fast path: the archive has not changed since it was last unpacked.
    if let (Some(stamp), Some(index)) = (&stamp, &index) {
        if let Ok(text) = std::fs::read_to_string(index) {
            if let Some((key, recorded)) = text.split_once('\n') {
                let dir = root.join(key);
                if recorded == stamp && dir.is_dir() {
                    return Ok(dir);
                }
            }
        }
    }
    let bytes =
        std::fs::read(&canonical).map_err(|e| format!("cannot read {}: {e}", archive.display()))?;
    let key = format!("{:032x}", xxhash_rust::xxh3::xxh3_128(&bytes));
    let dir = root.join(&key);
    if !dir.is_dir() {
        let tmp = TempDir::new_in(root, ".unpacking-")?;
        let mut zip = zip::ZipArchive::new(std::io::Cursor::new(&bytes))
            .map_err(|e| format!("{} is not a zip archive (an .fmu): {e}", archive.display()))?;
        // zip's extract refuses entries that would escape the folder.
        zip.extract(tmp.path())
            .map_err(|e| format!("cannot unpack {}: {e}", archive.display()))?;
        if let Err(e) = tmp.persist(&dir) {
            // Another process put the same content there first: use theirs.
            if !dir.is_dir() {
                return Err(ctx(e).into());
            }
        }
    }
    if let (Some(stamp), Some(index)) = (stamp, index) {
        // Best effort: a missing index only costs a re-hash next time.
        let _ = write_atomic(&index, &format!("{key}\n{stamp}"));
    }
    Ok(dir)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::io::Write;

    fn archive(path: &Path, text: &str) {
        let mut z = zip::ZipWriter::new(std::fs::File::create(path).unwrap());
        z.start_file(
            "modelDescription.xml",
            zip::write::SimpleFileOptions::default(),
        )
        .unwrap();
        z.write_all(text.as_bytes()).unwrap();
        z.finish().unwrap();
    }

    #[test]
    fn keyed_by_content_invalidated_by_change_safe_when_raced() {
        let d = tempfile::tempdir().unwrap();
        let cache = d.path().join("cache");
        let (a, b) = (d.path().join("a.fmu"), d.path().join("b.fmu"));
        archive(&a, "<one/>");
        archive(&b, "<one/>");
        let ua = unpacked_in(&cache, &a).unwrap();
        assert_eq!(
            std::fs::read_to_string(ua.join("modelDescription.xml")).unwrap(),
            "<one/>"
        );
        assert_eq!(
            unpacked_in(&cache, &b).unwrap(),
            ua,
            "same content, one entry"
        );
        assert_eq!(unpacked_in(&cache, &a).unwrap(), ua, "repeated: the index");
        // A changed archive is a new entry, even with the same size.
        std::thread::sleep(std::time::Duration::from_millis(20));
        archive(&a, "<two/>");
        let ua2 = unpacked_in(&cache, &a).unwrap();
        assert_ne!(ua2, ua);
        assert_eq!(
            std::fs::read_to_string(ua2.join("modelDescription.xml")).unwrap(),
            "<two/>"
        );
        // Eight unpackings of a new archive at once: all get the same complete folder.
        let c = d.path().join("c.fmu");
        archive(&c, "<three/>");
        let dirs: Vec<PathBuf> = std::thread::scope(|s| {
            let handles: Vec<_> = (0..8)
                .map(|_| s.spawn(|| unpacked_in(&cache, &c).unwrap()))
                .collect();
            handles.into_iter().map(|h| h.join().unwrap()).collect()
        });
        assert!(dirs.windows(2).all(|w| w[0] == w[1]));
        assert_eq!(
            std::fs::read_to_string(dirs[0].join("modelDescription.xml")).unwrap(),
            "<three/>"
        );
        let leftovers = std::fs::read_dir(&cache)
            .unwrap()
            .filter(|e| {
                e.as_ref()
                    .unwrap()
                    .file_name()
                    .to_string_lossy()
                    .starts_with(".unpacking-")
            })
            .count();
        assert_eq!(leftovers, 0, "no half-unpacked folders left behind");
    }
}
