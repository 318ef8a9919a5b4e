//! `fmuResourceLocation`: a `file:` URI (RFC 3986, percent-encoded) of the unpacked
//! `resources/` folder.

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

/// The local folder a resource URI names. Accepts `file:///abs`, `file:/abs`,
/// `file://localhost/abs`, with or without a trailing slash, and (leniently, as several
/// importers pass it) a plain absolute path.
pub fn resource_dir_from_uri(uri: &str) -> Result<PathBuf, String> {
    let rest = if let Some(r) = uri.strip_prefix("file://") {
        // authority: empty or localhost
        if let Some(r) = r.strip_prefix("localhost") {
            r
        } else if r.starts_with('/') {
            r
        } else {
            return Err(format!(
                "resource location '{uri}' names a remote host; only local file: URIs are supported"
            ));
        }
    } else if let Some(r) = uri.strip_prefix("file:") {
        r
    } else if uri.starts_with('/') {
        uri
    } else {
        return Err(format!("resource location '{uri}' is not a file: URI"));
    };
    let path = percent_decode(rest)?;
    if !path.starts_with('/') {
        return Err(format!("resource location '{uri}' is not an absolute path"));
    }
    Ok(PathBuf::from(path))
}

#[cfg(test)]
mod tests {
    use super::resource_dir_from_uri as r;
    use std::path::PathBuf;

    #[test]
    fn accepts_the_forms_importers_use() {
        let p = PathBuf::from("/tmp/my fmu/resources");
        assert_eq!(r("file:///tmp/my%20fmu/resources").unwrap(), p);
        assert_eq!(
            r("file:///tmp/my%20fmu/resources/").unwrap(),
            PathBuf::from("/tmp/my fmu/resources/")
        );
        assert_eq!(r("file:/tmp/my%20fmu/resources").unwrap(), p);
        assert_eq!(r("file://localhost/tmp/my%20fmu/resources").unwrap(), p);
        assert_eq!(r("/tmp/my fmu/resources").unwrap(), p);
    }

    #[test]
    fn rejects_what_it_cannot_use() {
        assert!(r("http://example.com/x").is_err());
        assert!(r("file://server/share").is_err());
        assert!(r("file:///bad%zzescape").is_err());
        assert!(r("file:///trunc%4").is_err());
        assert!(r("file:relative/path").is_err());
        assert!(r("file:///%ff%fe").is_err());
    }
}
