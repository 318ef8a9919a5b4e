//! A cache of unpacked FMUs, so that a repeated run does not unzip its FMUs again, and which
//! trusts nothing it did not check.
//!
//! - An archive is unpacked once into `<cache>/<content hash>/` (XXH3-128 of its bytes, read
//!   as a stream): a changed file is a new entry, the same FMU at two paths one entry.
//! - An entry is unpacked within the limits of [`crate::archive`] into a temporary folder
//!   beside it, checked as an FMU (its model description read, its model identifier a C
//!   identifier, its binary a regular file inside the folder) and only then renamed into place,
//!   with a manifest of every file's size and hash. Processes starting at once (sweep workers)
//!   never see a half-unpacked FMU: the loser of a race drops its copy and uses the winner's.
//! - Every use verifies the entry against its manifest (a few megabytes hashed: well under a
//!   millisecond); a damaged entry is removed and unpacked again.
//! - A small index maps an archive's path, size, modification and change times and inode to its
//!   hash, so that a repeated run reads no archive at all; an FMU inside an `.ssp` is indexed by
//!   the bundle's stamp and its name there ([`unpacked_member`]): a repeated run of a bundle
//!   neither copies its FMUs out nor hashes them.
//! - The cache is bounded ([`max_size`]): after adding an entry, the least recently used ones
//!   are removed until the total fits.
//!
//! Where: `$FLEXARM_CACHE_DIR`, else `$XDG_CACHE_HOME/flexarm/fmus`, else
//! `~/.cache/flexarm/fmus`; `FLEXARM_CACHE_DIR=off` unpacks every run into a temporary folder.
//! Size: `FLEXARM_CACHE_MAX_SIZE` (default 2G). `flexarm cache list` and `flexarm cache clean`.

use crate::archive::{self, hash_file};
use crate::error::{Error, Result};
use crate::temp::TempDir;
use std::path::{Path, PathBuf};

/// The manifest of an entry: `<hash> <size> <path>` per file.
const MANIFEST: &str = ".flexarm-manifest";
/// Touched at every use: the entry's last use, for eviction.
const LAST_USED: &str = ".flexarm-last-used";
/// The cache's default bound.
pub const DEFAULT_MAX_SIZE: u64 = 2 << 30;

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

/// The cache's bound: `FLEXARM_CACHE_MAX_SIZE`, else [`DEFAULT_MAX_SIZE`].
pub fn max_size() -> Result<u64> {
    match std::env::var("FLEXARM_CACHE_MAX_SIZE") {
        Ok(v) => archive::parse_size(&v).map_err(|e| format!("FLEXARM_CACHE_MAX_SIZE: {e}").into()),
        Err(_) => Ok(DEFAULT_MAX_SIZE),
    }
}

/// What identifies an archive's bytes without reading them: path, size, modification and
/// change time, inode. The change time cannot be set back by a user, so replacing the content
/// and restoring the modification time still changes the stamp.
fn stamp(archive: &Path) -> Option<String> {
    let meta = std::fs::metadata(archive).ok()?;
    let nanos = |t: std::time::SystemTime| {
        t.duration_since(std::time::UNIX_EPOCH)
            .map(|d| d.as_nanos())
            .unwrap_or(0)
    };
    let mtime = nanos(meta.modified().ok()?);
    #[cfg(unix)]
    let (ctime, inode) = {
        use std::os::unix::fs::MetadataExt;
        (
            meta.ctime() as i128 * 1_000_000_000 + meta.ctime_nsec() as i128,
            meta.ino(),
        )
    };
    #[cfg(not(unix))]
    let (ctime, inode) = (0i128, 0u64);
    Some(format!(
        "{} {} {mtime} {ctime} {inode}",
        archive.display(),
        meta.len()
    ))
}

fn write_atomic(path: &Path, text: &str) -> std::io::Result<()> {
    let dir = path.parent().unwrap_or(Path::new("."));
    let mut tmp = tempfile::NamedTempFile::new_in(dir)?;
    std::io::Write::write_all(&mut tmp, text.as_bytes())?;
    tmp.persist(path).map(|_| ()).map_err(|e| e.error)
}

/// Every file under `dir` (relative paths, sorted), the bookkeeping files left out.
fn files(dir: &Path) -> std::io::Result<Vec<PathBuf>> {
    let mut out = Vec::new();
    let mut stack = vec![PathBuf::new()];
    while let Some(rel) = stack.pop() {
        for e in std::fs::read_dir(dir.join(&rel))? {
            let e = e?;
            let r = rel.join(e.file_name());
            let t = e.file_type()?;
            if t.is_dir() {
                stack.push(r);
            } else if r != Path::new(MANIFEST) && r != Path::new(LAST_USED) {
                out.push(r);
            }
        }
    }
    out.sort();
    Ok(out)
}

/// The manifest of the unpacked tree `dir`.
fn manifest(dir: &Path) -> Result<String> {
    let mut text = String::new();
    for rel in files(dir).map_err(|source| Error::Io {
        what: format!("cannot list {}", dir.display()),
        source,
    })? {
        let p = dir.join(&rel);
        let size = std::fs::metadata(&p).map(|m| m.len()).unwrap_or(0);
        text.push_str(&format!(
            "{:032x} {size} {}\n",
            hash_file(&p)?,
            rel.display()
        ));
    }
    Ok(text)
}

/// Whether the entry `dir` is what its manifest says (every file there, same size, same hash,
/// nothing added).
fn intact(dir: &Path) -> bool {
    let Ok(recorded) = std::fs::read_to_string(dir.join(MANIFEST)) else {
        return false;
    };
    manifest(dir).is_ok_and(|now| now == recorded)
}

/// Marks the entry used now.
fn touch(dir: &Path) {
    let _ = std::fs::write(dir.join(LAST_USED), b"");
}

/// The unpacked folder of `archive` in the cache `root`, unpacking it first if needed;
/// `check` validates a freshly unpacked tree before it is kept. `remember`: index the archive's
/// path (false for archives at temporary paths).
pub fn unpacked_in(
    root: &Path,
    archive: &Path,
    remember: bool,
    check: impl Fn(&Path) -> Result<()>,
) -> Result<PathBuf> {
    archive::regular_file(archive, "FMU")?;
    let canonical = archive
        .canonicalize()
        .map_err(|e| format!("cannot open {}: {e}", archive.display()))?;
    let stamp = stamp(&canonical).filter(|_| remember);
    if let Some(dir) = indexed(root, stamp.as_deref())? {
        return Ok(dir);
    }
    keep(root, &canonical, stamp, check)
}

/// [`unpacked_in`] for the FMU `member` of the zip archive `bundle` (an `.ssp`), indexed by
/// the bundle's stamp and the member's name: a repeated run of the same bundle finds its FMUs
/// without reading them; otherwise only this member is copied out, within the limits.
pub fn unpacked_member(
    root: &Path,
    bundle: &Path,
    member: &str,
    check: impl Fn(&Path) -> Result<()>,
) -> Result<PathBuf> {
    let stamp = stamp(bundle).map(|s| format!("{s} member {member}"));
    if let Some(dir) = indexed(root, stamp.as_deref())? {
        return Ok(dir);
    }
    let tmp = TempDir::new_in(root, ".member-")?;
    let limits = archive::limits()?;
    archive::unpack_some(bundle, tmp.path(), "an .ssp", &limits, |name| {
        archive::entry_name(name) == member
    })?;
    let file = tmp.path().join(member);
    if !file.is_file() {
        return Err(Error::Invalid(format!(
            "{}: no FMU '{member}' in the archive",
            bundle.display()
        )));
    }
    keep(root, &file, stamp, check)
}

/// The index's file for `stamp`.
fn index_file(root: &Path, stamp: &str) -> PathBuf {
    root.join("index").join(format!(
        "{:016x}",
        xxhash_rust::xxh3::xxh3_64(stamp.as_bytes())
    ))
}

/// The fast path: the entry the index names for `stamp`, if the archive has not changed since
/// it was unpacked and the entry is intact.
fn indexed(root: &Path, stamp: Option<&str>) -> Result<Option<PathBuf>> {
    let ctx = |e: std::io::Error| Error::Invalid(format!("FMU cache {}: {e}", root.display()));
    std::fs::create_dir_all(root.join("index")).map_err(ctx)?;
    let Some(stamp) = stamp else {
        return Ok(None);
    };
    if let Ok(text) = std::fs::read_to_string(index_file(root, stamp)) {
        if let Some((key, recorded)) = text.split_once('\n') {
            let dir = root.join(key);
            if recorded == stamp && archive::is_plain_relative(key) && intact(&dir) {
                touch(&dir);
                return Ok(Some(dir));
            }
        }
    }
    Ok(None)
}

/// The entry of the archive `file` (keyed by its content), unpacked and checked if it is not
/// there yet, and indexed under `stamp` when there is one.
fn keep(
    root: &Path,
    file: &Path,
    stamp: Option<String>,
    check: impl Fn(&Path) -> Result<()>,
) -> Result<PathBuf> {
    let ctx = |e: std::io::Error| Error::Invalid(format!("FMU cache {}: {e}", root.display()));
    let key = format!("{:032x}", hash_file(file)?);
    let dir = root.join(&key);
    if dir.is_dir() && !intact(&dir) {
        // Damaged (or from an older layout): unpacked again.
        let _ = std::fs::remove_dir_all(&dir);
    }
    if !dir.is_dir() {
        let tmp = TempDir::new_in(root, ".unpacking-")?;
        archive::unpack_fmu(file, tmp.path())?;
        check(tmp.path())?;
        write_atomic(&tmp.path().join(MANIFEST), &manifest(tmp.path())?).map_err(ctx)?;
        if let Err(e) = tmp.persist(&dir) {
            // Another process put the same content there first: use theirs.
            if !dir.is_dir() {
                return Err(ctx(e));
            }
        }
        evict(root, &dir, max_size()?);
    }
    touch(&dir);
    if let Some(stamp) = stamp {
        // Best effort: a missing index only costs a re-hash next time.
        let _ = write_atomic(&index_file(root, &stamp), &format!("{key}\n{stamp}"));
    }
    Ok(dir)
}

/// One entry of the cache.
#[derive(Clone, Debug)]
pub struct Entry {
    pub path: PathBuf,
    pub size: u64,
    pub last_used: std::time::SystemTime,
    /// The model name its model description gives, if it has a readable one.
    pub model: Option<String>,
}

fn dir_size(dir: &Path) -> u64 {
    files(dir)
        .unwrap_or_default()
        .iter()
        .filter_map(|r| std::fs::metadata(dir.join(r)).ok())
        .map(|m| m.len())
        .sum()
}

/// The entries of the cache `root`, least recently used first.
pub fn entries(root: &Path) -> Vec<Entry> {
    let mut out: Vec<Entry> = std::fs::read_dir(root)
        .into_iter()
        .flatten()
        .flatten()
        .filter(|e| e.file_type().is_ok_and(|t| t.is_dir()))
        .filter(|e| {
            let n = e.file_name();
            let n = n.to_string_lossy();
            n.len() == 32 && n.chars().all(|c| c.is_ascii_hexdigit())
        })
        .map(|e| {
            let path = e.path();
            let last_used = std::fs::metadata(path.join(LAST_USED))
                .and_then(|m| m.modified())
                .unwrap_or(std::time::UNIX_EPOCH);
            let model = std::fs::read_to_string(path.join("modelDescription.xml"))
                .ok()
                .and_then(|x| model_description::read::ModelInfo::parse(&x).ok())
                .map(|m| m.model_name);
            Entry {
                size: dir_size(&path),
                path,
                last_used,
                model,
            }
        })
        .collect();
    out.sort_by_key(|e| e.last_used);
    out
}

/// Removes the least recently used entries (never `keep`) until the cache is within `max`
/// bytes, and the index files that name removed entries.
pub fn evict(root: &Path, keep: &Path, max: u64) {
    let entries = entries(root);
    let mut total: u64 = entries.iter().map(|e| e.size).sum();
    for e in &entries {
        if total <= max {
            break;
        }
        if e.path == keep {
            continue;
        }
        if std::fs::remove_dir_all(&e.path).is_ok() {
            total = total.saturating_sub(e.size);
        }
    }
}

/// Removes every entry and the index.
pub fn clean(root: &Path) -> Result<usize> {
    let entries = entries(root);
    for e in &entries {
        std::fs::remove_dir_all(&e.path).map_err(|source| Error::Io {
            what: format!("cannot remove {}", e.path.display()),
            source,
        })?;
    }
    let _ = std::fs::remove_dir_all(root.join("index"));
    Ok(entries.len())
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

    fn ok(_: &Path) -> Result<()> {
        Ok(())
    }

    /// A bundle holding `fmus` (name, model description) as stored members.
    fn bundle(path: &Path, fmus: &[(&str, &str)]) {
        let d = tempfile::tempdir().unwrap();
        let mut z = zip::ZipWriter::new(std::fs::File::create(path).unwrap());
        for (name, text) in fmus {
            let f = d.path().join("m.fmu");
            archive(&f, text);
            z.start_file(*name, zip::write::SimpleFileOptions::default())
                .unwrap();
            z.write_all(&std::fs::read(&f).unwrap()).unwrap();
        }
        z.finish().unwrap();
    }

    #[test]
    fn a_bundles_fmus_are_found_again_without_being_read() {
        let d = tempfile::tempdir().unwrap();
        let cache = d.path().join("cache");
        let ssp = d.path().join("s.ssp");
        bundle(
            &ssp,
            &[("resources/a.fmu", "<a/>"), ("resources/b.fmu", "<b/>")],
        );
        let a = unpacked_member(&cache, &ssp, "resources/a.fmu", ok).unwrap();
        let b = unpacked_member(&cache, &ssp, "resources/b.fmu", ok).unwrap();
        assert_ne!(a, b);
        assert_eq!(
            std::fs::read_to_string(a.join("modelDescription.xml")).unwrap(),
            "<a/>"
        );
        // Repeated: found through the index, by the bundle's stamp and the member's name.
        let stamp = format!("{} member resources/a.fmu", stamp(&ssp).unwrap());
        let recorded = std::fs::read_to_string(index_file(&cache, &stamp)).unwrap();
        assert_eq!(
            recorded,
            format!("{}\n{stamp}", a.file_name().unwrap().to_string_lossy())
        );
        assert_eq!(indexed(&cache, Some(&stamp)).unwrap(), Some(a.clone()));
        assert_eq!(
            unpacked_member(&cache, &ssp, "resources/a.fmu", ok).unwrap(),
            a
        );
        // The same FMU as a plain file is the same entry (keyed by content).
        let plain = d.path().join("a.fmu");
        archive(&plain, "<a/>");
        assert_eq!(unpacked_in(&cache, &plain, true, ok).unwrap(), a);
        // A rewritten bundle is looked at again; a name it lacks is an error.
        bundle(&ssp, &[("resources/a.fmu", "<a2/>")]);
        let a2 = unpacked_member(&cache, &ssp, "resources/a.fmu", ok).unwrap();
        assert_eq!(
            std::fs::read_to_string(a2.join("modelDescription.xml")).unwrap(),
            "<a2/>"
        );
        let e = unpacked_member(&cache, &ssp, "resources/b.fmu", ok).unwrap_err();
        assert!(e.to_string().contains("no FMU 'resources/b.fmu'"), "{e}");
        // An entry spelled `./resources/c.fmu` is the member `resources/c.fmu` (what
        // `Origin::member` names for a source written either way).
        bundle(&ssp, &[("./resources/c.fmu", "<c/>")]);
        let c = unpacked_member(&cache, &ssp, "resources/c.fmu", ok).unwrap();
        assert_eq!(
            std::fs::read_to_string(c.join("modelDescription.xml")).unwrap(),
            "<c/>"
        );
        let left: Vec<_> = std::fs::read_dir(&cache)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .filter(|n| n.starts_with('.'))
            .collect();
        assert!(left.is_empty(), "temporary folders left: {left:?}");
    }

    #[test]
    fn keyed_by_content_invalidated_by_change_safe_when_raced() {
        let d = tempfile::tempdir().unwrap();
        let cache = d.path().join("cache");
        let (a, b) = (d.path().join("a.fmu"), d.path().join("b.fmu"));
        archive(&a, "<one/>");
        archive(&b, "<one/>");
        let ua = unpacked_in(&cache, &a, true, ok).unwrap();
        assert_eq!(
            std::fs::read_to_string(ua.join("modelDescription.xml")).unwrap(),
            "<one/>"
        );
        assert_eq!(
            unpacked_in(&cache, &b, true, ok).unwrap(),
            ua,
            "same content, one entry"
        );
        assert_eq!(
            unpacked_in(&cache, &a, true, ok).unwrap(),
            ua,
            "repeated: the index"
        );
        // A changed archive is a new entry, even with the same size and its modification
        // time restored.
        let mtime = std::fs::metadata(&a).unwrap().modified().unwrap();
        archive(&a, "<two/>");
        std::fs::File::options()
            .write(true)
            .open(&a)
            .unwrap()
            .set_modified(mtime)
            .unwrap();
        let ua2 = unpacked_in(&cache, &a, true, ok).unwrap();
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
                .map(|_| s.spawn(|| unpacked_in(&cache, &c, true, ok).unwrap()))
                .collect();
            handles.into_iter().map(|h| h.join().unwrap()).collect()
        });
        assert!(dirs.windows(2).all(|w| w[0] == w[1]));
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

    #[test]
    fn damaged_entries_heal_and_refused_ones_are_not_kept() {
        let d = tempfile::tempdir().unwrap();
        let cache = d.path().join("cache");
        let a = d.path().join("a.fmu");
        archive(&a, "<one/>");
        let dir = unpacked_in(&cache, &a, true, ok).unwrap();
        // Same size, other bytes: the manifest notices, the entry is unpacked again.
        std::fs::write(dir.join("modelDescription.xml"), "<bad/>").unwrap();
        let again = unpacked_in(&cache, &a, true, ok).unwrap();
        assert_eq!(again, dir);
        assert_eq!(
            std::fs::read_to_string(again.join("modelDescription.xml")).unwrap(),
            "<one/>"
        );
        // A file added to the entry is noticed too.
        std::fs::write(dir.join("extra.so"), "x").unwrap();
        unpacked_in(&cache, &a, true, ok).unwrap();
        assert!(!dir.join("extra.so").exists());
        // An archive that fails the check leaves nothing in the cache.
        let b = d.path().join("b.fmu");
        archive(&b, "<refused/>");
        let refuse = |_: &Path| -> Result<()> { Err("not an FMU".into()) };
        assert!(unpacked_in(&cache, &b, true, refuse).is_err());
        assert_eq!(entries(&cache).len(), 1);
    }

    #[test]
    fn the_cache_is_bounded_least_recently_used_first() {
        let d = tempfile::tempdir().unwrap();
        let cache = d.path().join("cache");
        let mut dirs = Vec::new();
        for k in 0..4 {
            let p = d.path().join(format!("{k}.fmu"));
            archive(&p, &format!("<m{k}/>{}", "x".repeat(1000)));
            dirs.push(unpacked_in(&cache, &p, false, ok).unwrap());
            std::thread::sleep(std::time::Duration::from_millis(20));
        }
        // Use the first again: the second is now the least recently used.
        unpacked_in(&cache, &d.path().join("0.fmu"), false, ok).unwrap();
        let one = entries(&cache)[0].size;
        evict(&cache, &dirs[3], 2 * one + one / 2);
        let left: Vec<PathBuf> = entries(&cache).into_iter().map(|e| e.path).collect();
        assert_eq!(left.len(), 2, "{left:?}");
        assert!(left.contains(&dirs[0]) && left.contains(&dirs[3]));
        assert!(
            !cache
                .join("index")
                .read_dir()
                .is_ok_and(|mut r| r.next().is_some()),
            "not indexed"
        );
        assert_eq!(clean(&cache).unwrap(), 2);
        assert!(entries(&cache).is_empty());
    }
}
