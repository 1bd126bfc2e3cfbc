//! Unpacking FMU and SSP archives with limits: a hostile or broken archive must not fill the
//! disk, exhaust memory, or write outside the folder it is unpacked into.
//!
//! What must hold: every byte written is counted against [`Limits::total_bytes`] as it is
//! written (the sizes an archive declares may lie); no more than [`Limits::files`] entries
//! are unpacked; an entry whose path is absolute or climbs out (`..`) is refused, as is a
//! symbolic link; an entry that inflates more than [`Limits::ratio`] times once past
//! [`RATIO_FLOOR`] bytes is refused (the signature of a zip bomb). Nothing here panics on
//! any archive.

use std::io::{Read, Write};
use std::path::{Path, PathBuf};

use thiserror::Error;

/// Entries smaller than this may compress as well as they like (small text compresses far).
pub const RATIO_FLOOR: u64 = 16 << 20;

/// How much an archive may unpack to.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Limits {
    /// Bytes written in all (default 2 GiB; `QUADLOAD_MAX_UNPACKED_BYTES` overrides).
    pub total_bytes: u64,
    /// Entries (files and folders; default 100000).
    pub files: usize,
    /// Unpacked / compressed size of one entry past [`RATIO_FLOOR`] (default 1000).
    pub ratio: u64,
}

impl Default for Limits {
    fn default() -> Self {
        let total_bytes = std::env::var("QUADLOAD_MAX_UNPACKED_BYTES")
            .ok()
            .and_then(|v| v.trim().parse().ok())
            .unwrap_or(2 << 30);
        Limits {
            total_bytes,
            files: 100_000,
            ratio: 1000,
        }
    }
}

/// Why an archive was not unpacked (the caller names the archive).
#[derive(Debug, Error)]
pub enum ArchiveError {
    #[error("it is not a readable zip archive ({0})")]
    Zip(#[from] zip::result::ZipError),
    #[error("it has more than {limit} entries")]
    TooManyFiles { limit: usize },
    #[error("it unpacks to more than {limit} bytes (entry \"{entry}\"); set QUADLOAD_MAX_UNPACKED_BYTES to allow more")]
    TooLarge { entry: String, limit: u64 },
    #[error("entry \"{entry}\" inflates more than {ratio} times (a zip bomb?)")]
    Ratio { entry: String, ratio: u64 },
    #[error("entry \"{0}\" has a path outside the archive (absolute, or climbing out with ..)")]
    OutsidePath(String),
    #[error("entry \"{0}\" is a symbolic link, which is not unpacked")]
    Link(String),
    #[error("entry \"{entry}\" is not {expected}")]
    Content {
        entry: String,
        expected: &'static str,
    },
    #[error("cannot write {path}: {source}")]
    Write {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
}

/// Copies `from` to `to`, at most `limit` bytes; `Ok(None)` when there were more.
fn copy_at_most(
    from: &mut impl Read,
    to: &mut impl Write,
    limit: u64,
) -> std::io::Result<Option<u64>> {
    let copied = std::io::copy(&mut from.take(limit.saturating_add(1)), to)?;
    Ok((copied <= limit).then_some(copied))
}

/// The bytes of the entry `name`, at most `limit` of them.
pub fn read_entry<R: Read + std::io::Seek>(
    archive: &mut zip::ZipArchive<R>,
    name: &str,
    limit: u64,
) -> Result<Option<Vec<u8>>, ArchiveError> {
    let mut entry = match archive.by_name(name) {
        Ok(entry) => entry,
        Err(zip::result::ZipError::FileNotFound) => return Ok(None),
        Err(e) => return Err(e.into()),
    };
    let mut bytes = Vec::new();
    let read = copy_at_most(&mut entry, &mut bytes, limit).map_err(|e| ArchiveError::Content {
        entry: name.to_string(),
        expected: if e.kind() == std::io::ErrorKind::InvalidData {
            "intact (its data or checksum is corrupt)"
        } else {
            "readable"
        },
    })?;
    match read {
        Some(_) => Ok(Some(bytes)),
        None => Err(ArchiveError::TooLarge {
            entry: name.to_string(),
            limit,
        }),
    }
}

/// Unpacks every entry of `archive` into the folder `into` within `limits`; returns the
/// bytes written (a caller unpacking several archives for one run passes on what is left).
pub fn extract<R: Read + std::io::Seek>(
    archive: &mut zip::ZipArchive<R>,
    into: &Path,
    limits: Limits,
) -> Result<u64, ArchiveError> {
    if archive.len() > limits.files {
        return Err(ArchiveError::TooManyFiles {
            limit: limits.files,
        });
    }
    let mut written: u64 = 0;
    for i in 0..archive.len() {
        let mut entry = archive.by_index(i)?;
        let name = String::from_utf8_lossy(entry.name_raw()).into_owned();
        if entry.is_symlink() {
            return Err(ArchiveError::Link(name));
        }
        // An absolute name is refused outright, not re-rooted into the folder as the zip
        // crate's `enclosed_name` would.
        let unicode = entry.name().map(|n| n.into_owned()).unwrap_or_default();
        let absolute = |n: &str| n.starts_with(['/', '\\']) || n.get(1..2) == Some(":");
        let relative = entry
            .enclosed_name()
            .filter(|_| !absolute(&name) && !absolute(&unicode))
            .ok_or_else(|| ArchiveError::OutsidePath(name.clone()))?;
        let target = into.join(relative);
        let write_error = |source| ArchiveError::Write {
            path: target.clone(),
            source,
        };
        if entry.is_dir() {
            std::fs::create_dir_all(&target).map_err(write_error)?;
            continue;
        }
        if let Some(parent) = target.parent() {
            std::fs::create_dir_all(parent).map_err(write_error)?;
        }
        let compressed = entry.compressed_size().max(1);
        let mut file = std::fs::File::create(&target).map_err(write_error)?;
        let room = limits.total_bytes - written;
        // Past the floor, an entry may inflate only `ratio` times its compressed size.
        let by_ratio = RATIO_FLOOR.max(compressed.saturating_mul(limits.ratio));
        let limit = room.min(by_ratio);
        let copied = copy_at_most(&mut entry, &mut file, limit).map_err(|e| {
            if e.kind() == std::io::ErrorKind::InvalidData {
                ArchiveError::Content {
                    entry: name.clone(),
                    expected: "intact (its data or checksum is corrupt)",
                }
            } else {
                write_error(e)
            }
        })?;
        match copied {
            Some(n) => written += n,
            None if limit == room => {
                return Err(ArchiveError::TooLarge {
                    entry: name,
                    limit: limits.total_bytes,
                })
            }
            None => {
                return Err(ArchiveError::Ratio {
                    entry: name,
                    ratio: limits.ratio,
                })
            }
        }
    }
    Ok(written)
}

impl Limits {
    /// What is left of these limits after `bytes` were unpacked.
    pub fn after(self, bytes: u64) -> Limits {
        Limits {
            total_bytes: self.total_bytes.saturating_sub(bytes),
            ..self
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::io::Cursor;
    use zip::write::SimpleFileOptions;

    fn archive(entries: &[(&str, Vec<u8>)]) -> zip::ZipArchive<Cursor<Vec<u8>>> {
        let mut w = zip::ZipWriter::new(Cursor::new(Vec::new()));
        let opts =
            SimpleFileOptions::default().compression_method(zip::CompressionMethod::Deflated);
        for (name, bytes) in entries {
            w.start_file(*name, opts).unwrap();
            w.write_all(bytes).unwrap();
        }
        let bytes = w.finish().unwrap().into_inner();
        zip::ZipArchive::new(Cursor::new(bytes)).unwrap()
    }

    fn limits(total_bytes: u64) -> Limits {
        Limits {
            total_bytes,
            files: 10,
            ratio: 1000,
        }
    }

    #[test]
    fn unpacks_within_limits_and_refuses_past_them() {
        let dir = tempfile::tempdir().unwrap();
        let mut a = archive(&[("a/b.txt", b"hello".to_vec()), ("c.bin", vec![7; 1000])]);
        assert_eq!(extract(&mut a, dir.path(), limits(1005)).unwrap(), 1005);
        assert_eq!(std::fs::read(dir.path().join("a/b.txt")).unwrap(), b"hello");
        let dir = tempfile::tempdir().unwrap();
        let e = extract(&mut a, dir.path(), limits(1004)).unwrap_err();
        assert!(
            matches!(e, ArchiveError::TooLarge { ref entry, .. } if entry == "c.bin"),
            "{e}"
        );
        let many: Vec<(String, Vec<u8>)> = (0..11).map(|i| (format!("f{i}"), vec![])).collect();
        let refs: Vec<(&str, Vec<u8>)> =
            many.iter().map(|(n, b)| (n.as_str(), b.clone())).collect();
        let e = extract(&mut archive(&refs), dir.path(), limits(1 << 20)).unwrap_err();
        assert!(matches!(e, ArchiveError::TooManyFiles { limit: 10 }), "{e}");
    }

    #[test]
    fn a_zip_bomb_is_refused_by_its_ratio_before_the_total() {
        let dir = tempfile::tempdir().unwrap();
        let zeros = vec![0u8; (RATIO_FLOOR + (1 << 20)) as usize];
        let mut a = archive(&[("zeros", zeros)]);
        let e = extract(&mut a, dir.path(), limits(1 << 40)).unwrap_err();
        assert!(matches!(e, ArchiveError::Ratio { .. }), "{e}");
        let written = std::fs::metadata(dir.path().join("zeros")).unwrap().len();
        assert!(
            written < RATIO_FLOOR + (1 << 20),
            "{written}: stopped at the ratio"
        );
    }

    #[test]
    fn paths_outside_the_folder_are_refused() {
        let dir = tempfile::tempdir().unwrap();
        for name in [
            "../escape.txt",
            "/etc/escape.txt",
            "a/../../escape.txt",
            "C:\\escape.txt",
        ] {
            let mut a = archive(&[(name, b"x".to_vec())]);
            let e = extract(&mut a, &dir.path().join("inner"), limits(100))
                .err()
                .unwrap_or_else(|| panic!("{name} was unpacked"));
            assert!(matches!(e, ArchiveError::OutsidePath(_)), "{name}: {e}");
        }
        assert!(!dir.path().join("escape.txt").exists());
    }

    #[test]
    fn read_entry_stops_at_its_limit() {
        let mut a = archive(&[("m.xml", vec![b'x'; 100])]);
        assert_eq!(
            read_entry(&mut a, "m.xml", 100).unwrap().unwrap().len(),
            100
        );
        assert!(matches!(
            read_entry(&mut a, "m.xml", 99),
            Err(ArchiveError::TooLarge { .. })
        ));
        assert!(read_entry(&mut a, "other", 99).unwrap().is_none());
    }
}
