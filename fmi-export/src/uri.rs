//! `fmuResourceLocation` URIs to paths.

use std::path::PathBuf;

use crate::error::UriError;

/// The local path of a `file:` URI as hosts send it: `file:///a/b`, `file:/a/b`,
/// `file:////a/b` or `file://localhost/a/b`, with percent-escapes decoded. A plain absolute
/// path is accepted as it is.
pub fn file_uri_to_path(uri: &str) -> Result<PathBuf, UriError> {
    let rest = if let Some(r) = uri.strip_prefix("file:") {
        r
    } else if uri.starts_with('/') {
        return Ok(PathBuf::from(uri));
    } else {
        return Err(UriError::NotFileUri(uri.to_string()));
    };
    let rest = rest.strip_prefix("//localhost").unwrap_or(rest);
    let trimmed = rest.trim_start_matches('/');
    if trimmed.len() == rest.len() {
        return Err(UriError::NoAbsolutePath(uri.to_string()));
    }
    let path = format!("/{trimmed}");
    let bytes = path.as_bytes();
    let mut decoded = Vec::with_capacity(bytes.len());
    let mut i = 0;
    while i < bytes.len() {
        if bytes[i] == b'%' {
            let hex = bytes
                .get(i + 1..i + 3)
                .and_then(|h| std::str::from_utf8(h).ok())
                .and_then(|h| u8::from_str_radix(h, 16).ok())
                .ok_or_else(|| UriError::BadPercentEscape(uri.to_string()))?;
            decoded.push(hex);
            i += 3;
        } else {
            decoded.push(bytes[i]);
            i += 1;
        }
    }
    let s = String::from_utf8(decoded).map_err(|_| UriError::NotUtf8(uri.to_string()))?;
    Ok(PathBuf::from(s))
}

#[cfg(test)]
mod tests {
    use super::file_uri_to_path;
    use std::path::Path;

    #[test]
    fn every_spelling_hosts_use_gives_the_same_path() {
        for uri in [
            "file:///tmp/my%20fmu/resources",
            "file:/tmp/my%20fmu/resources",
            "file:////tmp/my%20fmu/resources",
            "file://localhost/tmp/my%20fmu/resources",
            "/tmp/my fmu/resources",
        ] {
            assert_eq!(
                file_uri_to_path(uri).unwrap(),
                Path::new("/tmp/my fmu/resources"),
                "{uri}"
            );
        }
    }

    #[test]
    fn bad_uris_are_errors() {
        assert!(file_uri_to_path("http://x/y").is_err());
        assert!(file_uri_to_path("file:relative").is_err());
        assert!(file_uri_to_path("file:///a%2").is_err());
        assert!(file_uri_to_path("file:///a%zz").is_err());
    }
}
