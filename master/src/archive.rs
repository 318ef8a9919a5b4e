//! Archives and files from others (`.fmu`, `.ssp`, `.ssv`): every one is hostile until checked.
//!
//! - Only regular files are read (a device, a FIFO or a socket named as an FMU would never end
//!   or never start), through their links.
//! - An archive is unpacked within [`Limits`] checked on its central directory *before anything
//!   is written*: number of entries, declared size of each entry and of all, compression ratio
//!   of large entries; names must stay inside the folder (no absolute paths, no `..`), appear
//!   once, and not be links. While unpacking, an entry that yields more bytes than its header
//!   declared is refused (a lying header), so that nothing unpacks past the limits.
//! - Archives are read as streams (a 1 GB FMU costs its unpacked size on disk, not in memory).

use crate::error::{Error, Result};
use model_description::FmiVersion;
use std::collections::HashSet;
use std::io::{Read, Write};
use std::path::{Component, Path};
use std::sync::OnceLock;

/// What an archive may unpack to. Defaults generous for any FMU we know of; each can be
/// raised by an environment variable (or the CLI's `--max-unpacked-size`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Limits {
    /// All entries together, unpacked (`FLEXARM_MAX_UNPACKED_SIZE`).
    pub max_total: u64,
    /// One entry, unpacked (`FLEXARM_MAX_ENTRY_SIZE`).
    pub max_entry: u64,
    /// Entries, directories included (`FLEXARM_MAX_ENTRIES`).
    pub max_entries: usize,
    /// Unpacked / compressed size of an entry larger than [`RATIO_FLOOR`]
    /// (`FLEXARM_MAX_RATIO`): zeros compress a thousand times, code and text 2-20 times.
    pub max_ratio: f64,
}

/// Entries up to this size (unpacked) may have any compression ratio.
pub const RATIO_FLOOR: u64 = 1 << 20;

impl Limits {
    pub const DEFAULT: Limits = Limits {
        max_total: 1 << 30,
        max_entry: 512 << 20,
        max_entries: 10_000,
        max_ratio: 100.0,
    };
}

impl Default for Limits {
    fn default() -> Self {
        Limits::DEFAULT
    }
}

static CHOSEN: OnceLock<Limits> = OnceLock::new();

/// Sets the limits for this process (the CLI's options); the first call wins.
pub fn set_limits(l: Limits) {
    let _ = CHOSEN.set(l);
}

/// A size with an optional suffix: `512M`, `2G`, `100k`, or bytes.
pub fn parse_size(text: &str) -> std::result::Result<u64, String> {
    let t = text.trim();
    let (number, unit) = match t.find(|c: char| c.is_ascii_alphabetic()) {
        Some(i) => (&t[..i], &t[i..]),
        None => (t, ""),
    };
    let scale: u64 = match unit {
        "" | "B" => 1,
        "k" | "K" | "KB" | "KiB" => 1 << 10,
        "M" | "MB" | "MiB" => 1 << 20,
        "G" | "GB" | "GiB" => 1 << 30,
        "T" | "TB" | "TiB" => 1 << 40,
        _ => {
            return Err(format!(
                "'{text}' is not a size (bytes, or with k, M, G, T)"
            ))
        }
    };
    let x: f64 = number
        .trim()
        .parse()
        .map_err(|_| format!("'{text}' is not a size (bytes, or with k, M, G, T)"))?;
    if !(x.is_finite() && x > 0.0) {
        return Err(format!("'{text}': a size must be > 0"));
    }
    Ok((x * scale as f64).min(u64::MAX as f64) as u64)
}

fn env<T>(name: &str, parse: impl Fn(&str) -> std::result::Result<T, String>) -> Result<Option<T>> {
    match std::env::var(name) {
        Ok(v) => parse(&v)
            .map(Some)
            .map_err(|e| Error::Invalid(format!("{name}: {e}"))),
        Err(_) => Ok(None),
    }
}

/// The limits in force: the CLI's, else the environment's, else [`Limits::DEFAULT`].
pub fn limits() -> Result<Limits> {
    if let Some(l) = CHOSEN.get() {
        return Ok(*l);
    }
    let d = Limits::DEFAULT;
    let positive = |v: &str| match v.trim().parse::<f64>() {
        Ok(x) if x.is_finite() && x >= 1.0 => Ok(x),
        _ => Err(format!("'{v}' is not a number >= 1")),
    };
    Ok(Limits {
        max_total: env("FLEXARM_MAX_UNPACKED_SIZE", parse_size)?.unwrap_or(d.max_total),
        max_entry: env("FLEXARM_MAX_ENTRY_SIZE", parse_size)?.unwrap_or(d.max_entry),
        max_entries: env("FLEXARM_MAX_ENTRIES", |v| positive(v).map(|x| x as usize))?
            .unwrap_or(d.max_entries),
        max_ratio: env("FLEXARM_MAX_RATIO", positive)?.unwrap_or(d.max_ratio),
    })
}

/// `path` is a regular file (through links), named `what` in messages; its size.
pub fn regular_file(path: &Path, what: &str) -> Result<u64> {
    let meta = std::fs::metadata(path)
        .map_err(|e| Error::Invalid(format!("cannot read {what} {}: {e}", path.display())))?;
    if !meta.is_file() {
        let kind = if meta.is_dir() {
            "a directory"
        } else {
            "not a regular file (a device, FIFO or socket)"
        };
        return Err(format!("{what} {} is {kind}", path.display()).into());
    }
    Ok(meta.len())
}

/// Reads a text file of at most `max` bytes (a regular file only).
pub fn read_text(path: &Path, what: &str, max: u64) -> Result<String> {
    let size = regular_file(path, what)?;
    if size > max {
        return Err(format!(
            "{what} {} is {size} bytes, more than the {max} a {what} may have",
            path.display()
        )
        .into());
    }
    let mut text = String::new();
    std::fs::File::open(path)
        .and_then(|f| f.take(max).read_to_string(&mut text))
        .map_err(|e| Error::Invalid(format!("cannot read {what} {}: {e}", path.display())))?;
    Ok(text)
}

/// The XXH3-128 of a file's bytes, read as a stream.
pub fn hash_file(path: &Path) -> Result<u128> {
    let mut f = std::fs::File::open(path).map_err(|source| Error::Io {
        what: format!("cannot open {}", path.display()),
        source,
    })?;
    let mut h = xxhash_rust::xxh3::Xxh3::new();
    let mut buf = vec![0u8; 1 << 16];
    loop {
        let n = f.read(&mut buf).map_err(|source| Error::Io {
            what: format!("cannot read {}", path.display()),
            source,
        })?;
        if n == 0 {
            return Ok(h.digest128());
        }
        h.update(&buf[..n]);
    }
}

/// `name` (an entry's name, or a relative path naming one) as its plain components,
/// '/'-joined: `./resources/a.fmu` and `resources/a.fmu` are the same entry.
pub fn entry_name(name: &str) -> String {
    Path::new(name)
        .components()
        .filter_map(|c| match c {
            Component::Normal(n) => Some(n.to_string_lossy().into_owned()),
            _ => None,
        })
        .collect::<Vec<_>>()
        .join("/")
}

/// Whether `name` is a relative path of plain components (no root, no `..`, no prefix).
pub fn is_plain_relative(name: &str) -> bool {
    !name.is_empty()
        && Path::new(name)
            .components()
            .all(|c| matches!(c, Component::Normal(_) | Component::CurDir))
}

/// A writer that refuses more than `left` bytes.
struct Bounded<W> {
    inner: W,
    left: u64,
}

impl<W: Write> Write for Bounded<W> {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        if buf.len() as u64 > self.left {
            return Err(std::io::Error::other("more bytes than its header declares"));
        }
        let n = self.inner.write(buf)?;
        self.left -= n as u64;
        Ok(n)
    }
    fn flush(&mut self) -> std::io::Result<()> {
        self.inner.flush()
    }
}

/// The number of entries the archive's end of central directory records (zip64 included), or
/// `None` if it cannot be read. The zip crate keeps one entry per name, so a name that appears
/// twice shows as fewer entries than recorded.
fn recorded_entries(file: &mut std::fs::File) -> Option<u64> {
    use std::io::{Seek, SeekFrom};
    let len = file.seek(SeekFrom::End(0)).ok()?;
    let tail = len.min(65_557);
    file.seek(SeekFrom::Start(len - tail)).ok()?;
    let mut buf = vec![0u8; tail as usize];
    file.read_exact(&mut buf).ok()?;
    let at = (0..buf.len().saturating_sub(21))
        .rev()
        .find(|&i| buf[i..i + 4] == [0x50, 0x4b, 0x05, 0x06])?;
    let total = u16::from_le_bytes([buf[at + 10], buf[at + 11]]);
    if total != 0xFFFF {
        return Some(u64::from(total));
    }
    // zip64: the locator just before the record points to the zip64 end of central directory.
    let loc = at.checked_sub(20)?;
    if buf[loc..loc + 4] != [0x50, 0x4b, 0x06, 0x07] {
        return None;
    }
    let offset = u64::from_le_bytes(buf[loc + 8..loc + 16].try_into().ok()?);
    file.seek(SeekFrom::Start(offset)).ok()?;
    let mut rec = [0u8; 56];
    file.read_exact(&mut rec).ok()?;
    (rec[..4] == [0x50, 0x4b, 0x06, 0x06])
        .then(|| u64::from_le_bytes(rec[32..40].try_into().unwrap_or_default()))
}

/// Checks an archive's central directory against `limits` before anything is unpacked.
fn check_directory<R: Read + std::io::Seek>(
    zip: &mut zip::ZipArchive<R>,
    limits: &Limits,
) -> std::result::Result<(), String> {
    if zip.len() > limits.max_entries {
        return Err(format!(
            "it has {} entries, more than the limit of {} (FLEXARM_MAX_ENTRIES)",
            zip.len(),
            limits.max_entries
        ));
    }
    let mut names = HashSet::new();
    let mut total: u64 = 0;
    for i in 0..zip.len() {
        let e = zip.by_index_raw(i).map_err(|e| e.to_string())?;
        let name = String::from_utf8_lossy(e.name_raw()).into_owned();
        let normalised = name.trim_end_matches('/').replace('\\', "/");
        if !is_plain_relative(&normalised) || e.enclosed_name().is_none() {
            return Err(format!(
                "entry '{name}' would be unpacked outside the folder"
            ));
        }
        if e.is_symlink() {
            return Err(format!("entry '{name}' is a link"));
        }
        if !names.insert(normalised) {
            return Err(format!("entry '{name}' appears twice"));
        }
        let size = e.size();
        if size > limits.max_entry {
            return Err(format!(
                "entry '{name}' unpacks to {size} bytes, more than the limit of {} \
                 (FLEXARM_MAX_ENTRY_SIZE)",
                limits.max_entry
            ));
        }
        if size > RATIO_FLOOR && size as f64 > limits.max_ratio * e.compressed_size().max(1) as f64
        {
            return Err(format!(
                "entry '{name}' is compressed {:.0} to 1, more than the limit of {} \
                 (FLEXARM_MAX_RATIO): a zip bomb, or a file that needs the limit raised",
                size as f64 / e.compressed_size().max(1) as f64,
                limits.max_ratio
            ));
        }
        total = total.saturating_add(size);
        if total > limits.max_total {
            return Err(format!(
                "it unpacks to more than {} bytes, the limit (FLEXARM_MAX_UNPACKED_SIZE or \
                 --max-unpacked-size)",
                limits.max_total
            ));
        }
    }
    Ok(())
}

/// The entry names of the zip archive `path` (its central directory, read within the
/// limits' entry count): what kind of archive it is, without unpacking it.
pub fn entry_names(path: &Path) -> Result<Vec<String>> {
    regular_file(path, "archive")?;
    let bad = |why: String| Error::Invalid(format!("{}: {why}", path.display()));
    let file = std::fs::File::open(path)
        .map_err(|e| Error::Invalid(format!("cannot open {}: {e}", path.display())))?;
    let zip = zip::ZipArchive::new(std::io::BufReader::new(file))
        .map_err(|e| bad(format!("not a zip archive: {e}")))?;
    if zip.len() > limits()?.max_entries {
        return Err(bad(format!(
            "{} entries, more than an archive may have",
            zip.len()
        )));
    }
    zip.file_names()
        .map(|n| n.map(|n| entry_name(&n)).map_err(|e| bad(e.to_string())))
        .collect()
}

/// Unpacks the archive `path` (`what`: "an .fmu", "an .ssp") into the existing empty folder
/// `dest`, within `limits`.
pub fn unpack(path: &Path, dest: &Path, what: &str, limits: &Limits) -> Result<()> {
    unpack_some(path, dest, what, limits, |_| true)
}

/// [`unpack`] writing only the entries whose names `wanted` accepts (the limits still apply
/// to the whole archive).
pub fn unpack_some(
    path: &Path,
    dest: &Path,
    what: &str,
    limits: &Limits,
    wanted: impl Fn(&str) -> bool,
) -> Result<()> {
    regular_file(path, "archive")?;
    let bad = |why: String| Error::Invalid(format!("{} ({what}): {why}", path.display()));
    let mut file = std::fs::File::open(path)
        .map_err(|e| Error::Invalid(format!("cannot open {}: {e}", path.display())))?;
    let recorded = recorded_entries(&mut file);
    let mut zip = zip::ZipArchive::new(std::io::BufReader::new(file))
        .map_err(|e| bad(format!("not a zip archive: {e}")))?;
    if recorded.is_some_and(|n| n != zip.len() as u64) {
        return Err(bad(format!(
            "its central directory records {} entries but {} names: an entry name appears twice",
            recorded.unwrap_or(0),
            zip.len()
        )));
    }
    check_directory(&mut zip, limits).map_err(bad)?;
    for i in 0..zip.len() {
        let mut e = zip.by_index(i).map_err(|e| bad(e.to_string()))?;
        let rel = e.enclosed_name().ok_or_else(|| {
            bad(format!(
                "entry '{}' escapes the folder",
                String::from_utf8_lossy(e.name_raw())
            ))
        })?;
        // The entry's name in the archive ('/'-separated), already checked to stay inside.
        if !wanted(&String::from_utf8_lossy(e.name_raw())) {
            continue;
        }
        let to = dest.join(rel);
        if e.is_dir() {
            std::fs::create_dir_all(&to).map_err(|source| Error::Io {
                what: format!("cannot create {}", to.display()),
                source,
            })?;
            continue;
        }
        if let Some(parent) = to.parent() {
            std::fs::create_dir_all(parent).map_err(|source| Error::Io {
                what: format!("cannot create {}", parent.display()),
                source,
            })?;
        }
        let name = String::from_utf8_lossy(e.name_raw()).into_owned();
        let out = std::fs::OpenOptions::new()
            .write(true)
            .create_new(true)
            .open(&to)
            .map_err(|source| Error::Io {
                what: format!("cannot create {}", to.display()),
                source,
            })?;
        let mut w = Bounded {
            inner: std::io::BufWriter::new(out),
            left: e.size(),
        };
        std::io::copy(&mut e, &mut w)
            .and_then(|_| w.flush())
            .map_err(|err| bad(format!("entry '{name}': {err}")))?;
    }
    Ok(())
}

/// Unpacks the FMU `archive` into `dest` without the binaries of other platforms: nothing
/// here loads them, and every later use of a cached FMU re-hashes what was unpacked (an FMU of
/// ours carries three platforms' binaries for FMI 2.0, five for FMI 3.0).
pub(crate) fn unpack_fmu(archive: &Path, dest: &Path) -> Result<()> {
    let ours = [FmiVersion::Fmi2, FmiVersion::Fmi3].map(|v| platform_binary(v).0);
    unpack_some(archive, dest, "an .fmu", &limits()?, |name| {
        match name
            .strip_prefix("binaries/")
            .and_then(|rest| rest.split_once('/'))
        {
            Some((folder, _)) => ours.contains(&folder),
            None => true,
        }
    })
}

/// The folder and file name of this platform's binary for `version`.
pub(crate) fn platform_binary(version: FmiVersion) -> (&'static str, &'static str) {
    match version {
        FmiVersion::Fmi2 => ("linux64", "so"),
        FmiVersion::Fmi3 => ("x86_64-linux", "so"),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use zip::write::SimpleFileOptions;

    fn archive(path: &Path, entries: &[(&str, &[u8])]) {
        let mut z = zip::ZipWriter::new(std::fs::File::create(path).unwrap());
        let opts = SimpleFileOptions::default()
            .compression_method(zip::CompressionMethod::Deflated)
            .large_file(true);
        for (name, bytes) in entries {
            z.start_file(*name, opts).unwrap();
            z.write_all(bytes).unwrap();
        }
        z.finish().unwrap();
    }

    fn unpack_new(path: &Path, limits: &Limits) -> (tempfile::TempDir, Result<()>) {
        let d = tempfile::tempdir().unwrap();
        let r = unpack(path, d.path(), "an .fmu", limits);
        (d, r)
    }

    fn size_of(dir: &Path) -> u64 {
        std::fs::read_dir(dir)
            .unwrap()
            .flatten()
            .map(|e| {
                let m = e.metadata().unwrap();
                if m.is_dir() {
                    size_of(&e.path())
                } else {
                    m.len()
                }
            })
            .sum()
    }

    #[test]
    fn bombs_are_refused_before_anything_is_written() {
        let d = tempfile::tempdir().unwrap();
        let bomb = d.path().join("bomb.fmu");
        let zeros = vec![0u8; 64 << 20];
        archive(
            &bomb,
            &[("modelDescription.xml", b"<x/>"), ("resources/z", &zeros)],
        );
        assert!(std::fs::metadata(&bomb).unwrap().len() < 1 << 20);
        let (dir, r) = unpack_new(&bomb, &Limits::DEFAULT);
        let e = r.unwrap_err().to_string();
        assert!(e.contains("compressed") && e.contains("to 1"), "{e}");
        assert_eq!(size_of(dir.path()), 0, "nothing written");
        // The same with the ratio raised but a size limit low.
        let raised = Limits {
            max_ratio: 1e9,
            ..Limits::DEFAULT
        };
        let entry = Limits {
            max_entry: 1 << 20,
            ..raised
        };
        let total = Limits {
            max_total: 1 << 20,
            ..raised
        };
        for (low, says) in [
            (entry, "FLEXARM_MAX_ENTRY_SIZE"),
            (total, "FLEXARM_MAX_UNPACKED_SIZE"),
        ] {
            let e = unpack_new(&bomb, &low).1.unwrap_err().to_string();
            assert!(e.contains(says), "{e}");
        }
        // Raised limits let it through.
        let (dir, r) = unpack_new(&bomb, &raised);
        r.unwrap();
        assert_eq!(size_of(dir.path()), (64 << 20) + 4);
    }

    #[test]
    fn many_entries_duplicates_and_escapes_are_refused() {
        let d = tempfile::tempdir().unwrap();
        let many = d.path().join("many.fmu");
        let names: Vec<String> = (0..50).map(|i| format!("e{i}")).collect();
        let entries: Vec<(&str, &[u8])> = names.iter().map(|n| (n.as_str(), &b""[..])).collect();
        archive(&many, &entries);
        let few = Limits {
            max_entries: 20,
            ..Limits::DEFAULT
        };
        let e = unpack_new(&many, &few).1.unwrap_err().to_string();
        assert!(e.contains("50 entries"), "{e}");
        let dup = d.path().join("dup.fmu");
        {
            // zip's writer refuses duplicate names: write one twice by hand-patching a name.
            archive(&dup, &[("a.txt", b"1"), ("b.txt", b"2")]);
            let mut bytes = std::fs::read(&dup).unwrap();
            let mut i = 0;
            while i + 5 <= bytes.len() {
                if &bytes[i..i + 5] == b"b.txt" {
                    bytes[i] = b'a';
                }
                i += 1;
            }
            std::fs::write(&dup, bytes).unwrap();
        }
        let e = unpack_new(&dup, &Limits::DEFAULT)
            .1
            .unwrap_err()
            .to_string();
        assert!(e.contains("appears twice"), "{e}");
        for bad in ["../outside.txt", "/abs.txt", "a/../../b.txt"] {
            let p = d.path().join("slip.fmu");
            let mut z = zip::ZipWriter::new(std::fs::File::create(&p).unwrap());
            z.start_file(bad, SimpleFileOptions::default()).unwrap();
            z.write_all(b"x").unwrap();
            z.finish().unwrap();
            let e = unpack_new(&p, &Limits::DEFAULT).1.unwrap_err().to_string();
            assert!(e.contains("outside the folder"), "{bad}: {e}");
        }
        assert!(!d.path().join("outside.txt").exists());
    }

    #[test]
    fn special_files_and_sizes() {
        assert!(regular_file(Path::new("/dev/zero"), "FMU")
            .unwrap_err()
            .to_string()
            .contains("not a regular file"));
        assert!(regular_file(Path::new("/tmp"), "FMU")
            .unwrap_err()
            .to_string()
            .contains("a directory"));
        assert_eq!(parse_size("2G"), Ok(2 << 30));
        assert_eq!(parse_size("512M"), Ok(512 << 20));
        assert_eq!(parse_size("1.5k"), Ok(1536));
        assert!(parse_size("-1").is_err() && parse_size("lots").is_err());
        assert!(is_plain_relative("resources/a.fmu") && !is_plain_relative("../a"));
        assert!(!is_plain_relative("/etc/passwd") && !is_plain_relative(""));
    }
}
