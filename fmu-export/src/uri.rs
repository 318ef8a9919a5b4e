//! `fmuResourceLocation`: a `file:` URI (RFC 3986/8089, percent-encoded) of the unpacked
//! `resources/` folder, turned into a local path on Unix and on Windows. The Windows rules
//! are plain string logic, so they are unit-tested on any host.

use std::path::PathBuf;

fn percent_decode(s: &str) -> Result<String, String> {
    let bytes = s.as_bytes();
    let mut out = Vec::with_capacity(bytes.len());
    let mut i = 0;
    while i < bytes.len() {
        if bytes[i] == b'%' {
            let hex = s
                .get(i + 1..i + 3)
                .ok_or_else(|| format!("truncated percent escape in '{s}'"))?;
            let b = u8::from_str_radix(hex, 16)
                .map_err(|_| format!("invalid percent escape '%{hex}' in '{s}'"))?;
            out.push(b);
            i += 3;
        } else {
            out.push(bytes[i]);
            i += 1;
        }
    }
    String::from_utf8(out).map_err(|_| format!("'{s}' does not decode to UTF-8"))
}

/// `C:` or `C|` (the legacy form) at the start of `s`.
fn drive_letter(s: &str) -> bool {
    let b = s.as_bytes();
    b.len() >= 2 && b[0].is_ascii_alphabetic() && (b[1] == b':' || b[1] == b'|')
}

/// A decoded Windows path: drive letters with `:`, backslash separators.
fn windows_path(p: &str) -> String {
    let mut s = p.replace('/', "\\");
    if drive_letter(&s) {
        s.replace_range(1..2, ":");
    }
    s
}

/// The local path a resource location names, by the rules of Unix (`windows = false`) or
/// Windows. Accepted: `file:///abs`, `file:/abs`, `file://localhost/abs`; on Windows also
/// `file:///C:/dir` (and `C|`, backslashes, `file://C:/dir`), UNC `file://server/share/dir`;
/// and, leniently, as several importers pass them, plain absolute paths.
pub fn local_path(uri: &str, windows: bool) -> Result<String, String> {
    let not_absolute = || format!("resource location '{uri}' is not an absolute path");
    let Some(rest) = uri.strip_prefix("file:") else {
        // A plain path.
        let absolute = if windows {
            drive_letter(uri) || uri.starts_with("\\\\") || uri.starts_with('/')
        } else {
            uri.starts_with('/')
        };
        if !absolute {
            return Err(format!(
                "resource location '{uri}' is not a file: URI or an absolute path"
            ));
        }
        return Ok(if windows {
            windows_path(uri)
        } else {
            uri.to_string()
        });
    };
    // Importers on Windows sometimes write backslashes into the URI.
    let rest = if windows {
        rest.replace('\\', "/")
    } else {
        rest.to_string()
    };
    let path = if let Some(after) = rest.strip_prefix("//") {
        let (authority, path) = after.split_at(after.find('/').unwrap_or(after.len()));
        let authority = percent_decode(authority)?;
        if authority.is_empty() || authority.eq_ignore_ascii_case("localhost") {
            percent_decode(path)?
        } else if windows && drive_letter(&authority) && authority.len() == 2 {
            // file://C:/dir: not RFC 8089, but written by some tools.
            format!("/{authority}{}", percent_decode(path)?)
        } else if windows {
            // UNC: file://server/share/dir -> \\server\share\dir
            return Ok(format!(
                "\\\\{authority}{}",
                windows_path(&percent_decode(path)?)
            ));
        } else {
            return Err(format!(
                "resource location '{uri}' names a remote host; only local file: URIs are supported"
            ));
        }
    } else {
        percent_decode(&rest)?
    };
    if !path.starts_with('/') {
        return Err(not_absolute());
    }
    if !windows {
        return Ok(path);
    }
    // "/C:/dir" -> "C:\dir"; a path without a drive ("/dir") stays rooted on the current drive.
    let trimmed = &path[1..];
    if drive_letter(trimmed) {
        Ok(windows_path(trimmed))
    } else {
        Ok(windows_path(&path))
    }
}

/// The local folder a resource URI names on this platform.
pub fn resource_dir_from_uri(uri: &str) -> Result<PathBuf, String> {
    local_path(uri, cfg!(windows)).map(PathBuf::from)
}

#[cfg(test)]
mod tests {
    use super::local_path;

    fn unix(u: &str) -> Result<String, String> {
        local_path(u, false)
    }
    fn win(u: &str) -> Result<String, String> {
        local_path(u, true)
    }

    #[test]
    fn accepts_the_unix_forms_importers_use() {
        let p = "/tmp/my fmu/resources";
        assert_eq!(unix("file:///tmp/my%20fmu/resources").unwrap(), p);
        assert_eq!(
            unix("file:///tmp/my%20fmu/resources/").unwrap(),
            "/tmp/my fmu/resources/"
        );
        assert_eq!(unix("file:/tmp/my%20fmu/resources").unwrap(), p);
        assert_eq!(unix("file://localhost/tmp/my%20fmu/resources").unwrap(), p);
        assert_eq!(unix("file://LOCALHOST/tmp/my%20fmu/resources").unwrap(), p);
        assert_eq!(unix("/tmp/my fmu/resources").unwrap(), p);
    }

    #[test]
    fn accepts_the_windows_forms_importers_use() {
        let p = r"C:\Users\me\my fmu\resources";
        for u in [
            "file:///C:/Users/me/my%20fmu/resources",
            "file:/C:/Users/me/my%20fmu/resources",
            "file://localhost/C:/Users/me/my%20fmu/resources",
            "file:///C|/Users/me/my%20fmu/resources",
            "file:///C:%5CUsers%5Cme%5Cmy%20fmu%5Cresources",
            r"file:///C:\Users\me\my%20fmu\resources",
            "file://C:/Users/me/my%20fmu/resources",
            r"C:\Users\me\my fmu\resources",
            "C:/Users/me/my fmu/resources",
        ] {
            assert_eq!(win(u).unwrap(), p, "{u}");
        }
        // What FMPy passes under Wine: a drive letter for the Unix root.
        assert_eq!(
            win("file:///Z:/tmp/x/resources").unwrap(),
            r"Z:\tmp\x\resources"
        );
        // UNC shares.
        assert_eq!(
            win("file://server/share/fmus/x/resources").unwrap(),
            r"\\server\share\fmus\x\resources"
        );
        assert_eq!(
            win(r"\\server\share\x\resources").unwrap(),
            r"\\server\share\x\resources"
        );
        // Non-ASCII, percent-encoded as UTF-8.
        assert_eq!(
            win("file:///D:/%C3%BCbung/resources").unwrap(),
            r"D:\übung\resources"
        );
    }

    #[test]
    fn rejects_what_it_cannot_use() {
        for bad in [
            "http://example.com/x",
            "file://server/share",
            "file:///bad%zzescape",
            "file:///trunc%4",
            "file:relative/path",
            "file:///%ff%fe",
            "relative/path",
        ] {
            assert!(unix(bad).is_err(), "{bad}");
        }
        for bad in [
            "http://example.com/x",
            "file:relative/path",
            "file:///C:/bad%zz",
            "relative\\path",
        ] {
            assert!(win(bad).is_err(), "{bad}");
        }
    }
}
