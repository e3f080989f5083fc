//! Atomic file writes: a file is either complete or absent, never partial.
//!
//! Every output goes to a temporary file `.sylva-XXXXXX.tmp` in the destination's folder, is
//! flushed and fsynced, then renamed over the destination (rename is atomic within a file
//! system), and the folder is fsynced so that the rename survives a crash. A process killed
//! mid-write leaves at most such a hidden temporary file, which [`remove_stale_temporaries`]
//! deletes at the start of the next run.

use crate::error::{Error, Result};
use std::io::Write;
use std::path::Path;

/// Prefix of temporary files.
pub const TEMP_PREFIX: &str = ".sylva-";
/// Suffix of temporary files.
pub const TEMP_SUFFIX: &str = ".tmp";

/// Writes `bytes` to `path` atomically.
///
/// # Errors
/// [`Error::Io`] naming `path` (or its folder) when creating, writing, syncing or renaming fails;
/// the destination is then unchanged and no temporary file is left.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    write_atomic_with(path, |w| w.write_all(bytes))
}

/// Writes what `fill` writes to `path` atomically; if `fill` fails, the destination is unchanged
/// and the temporary file is removed.
///
/// # Errors
/// As [`write_atomic`], or `fill`'s error.
pub fn write_atomic_with(
    path: &Path,
    fill: impl FnOnce(&mut dyn Write) -> std::io::Result<()>,
) -> Result<()> {
    let io = |source: std::io::Error| Error::Io {
        path: path.to_path_buf(),
        source,
    };
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    let mut tmp = tempfile::Builder::new()
        .prefix(TEMP_PREFIX)
        .suffix(TEMP_SUFFIX)
        .tempfile_in(dir)
        .map_err(io)?;
    {
        let mut w = std::io::BufWriter::new(tmp.as_file_mut());
        fill(&mut w).map_err(io)?;
        w.flush().map_err(io)?;
    }
    tmp.as_file().sync_all().map_err(io)?;
    // On failure `persist` hands the temporary file back, and dropping it deletes it.
    tmp.persist(path).map_err(|e| io(e.error))?;
    sync_dir(dir);
    Ok(())
}

/// Fsyncs a folder so that a rename in it is durable (best effort: not every platform allows
/// opening a folder).
fn sync_dir(dir: &Path) {
    if let Ok(d) = std::fs::File::open(dir) {
        let _ = d.sync_all();
    }
}

/// Deletes temporary files left in `dir` by an interrupted run (names `.sylva-*.tmp`); returns
/// how many were removed. A missing folder has none.
///
/// # Errors
/// [`Error::Io`] when the folder exists but cannot be listed.
pub fn remove_stale_temporaries(dir: &Path) -> Result<usize> {
    let entries = match std::fs::read_dir(dir) {
        Ok(e) => e,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(0),
        Err(source) => {
            return Err(Error::Io {
                path: dir.to_path_buf(),
                source,
            })
        }
    };
    let mut n = 0;
    for entry in entries.flatten() {
        let name = entry.file_name();
        let name = name.to_string_lossy();
        if name.starts_with(TEMP_PREFIX)
            && name.ends_with(TEMP_SUFFIX)
            && entry.file_type().is_ok_and(|t| t.is_file())
            && std::fs::remove_file(entry.path()).is_ok()
        {
            n += 1;
        }
    }
    Ok(n)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn temporaries(dir: &Path) -> Vec<String> {
        std::fs::read_dir(dir)
            .expect("readable")
            .flatten()
            .map(|e| e.file_name().to_string_lossy().into_owned())
            .filter(|n| n.starts_with(TEMP_PREFIX))
            .collect()
    }

    #[test]
    fn writes_replace_whole_files_and_leave_no_temporaries() {
        let dir = tempfile::tempdir().expect("temp dir");
        let p = dir.path().join("a.csv");
        write_atomic(&p, b"first version, longer than the second").expect("write");
        write_atomic(&p, b"second").expect("overwrite");
        assert_eq!(std::fs::read(&p).expect("read"), b"second");
        assert!(temporaries(dir.path()).is_empty());
    }

    #[test]
    fn a_failed_write_keeps_the_old_file_and_removes_its_temporary() {
        let dir = tempfile::tempdir().expect("temp dir");
        let p = dir.path().join("img.exr");
        write_atomic(&p, b"complete old image").expect("write");
        let r = write_atomic_with(&p, |w| {
            w.write_all(b"half of a new ima")?;
            Err(std::io::Error::other("disk full"))
        });
        assert!(matches!(r, Err(Error::Io { .. })));
        assert_eq!(std::fs::read(&p).expect("read"), b"complete old image");
        assert!(temporaries(dir.path()).is_empty());
        // A failed first write leaves no file at all.
        let q = dir.path().join("new.exr");
        let r = write_atomic_with(&q, |_| Err(std::io::Error::other("boom")));
        assert!(r.is_err() && !q.exists());
    }

    #[test]
    fn stale_temporaries_are_removed_and_nothing_else() {
        let dir = tempfile::tempdir().expect("temp dir");
        std::fs::write(dir.path().join(".sylva-abc123.tmp"), b"partial").expect("write");
        std::fs::write(dir.path().join("keep.tmp"), b"user file").expect("write");
        assert_eq!(remove_stale_temporaries(dir.path()).expect("list"), 1);
        assert!(dir.path().join("keep.tmp").exists());
        assert!(temporaries(dir.path()).is_empty());
        assert_eq!(
            remove_stale_temporaries(&dir.path().join("absent")).expect("ok"),
            0
        );
    }

    #[test]
    fn a_missing_folder_is_an_io_error_naming_the_file() {
        let dir = tempfile::tempdir().expect("temp dir");
        let p = dir.path().join("no/such/dir/x.json");
        match write_atomic(&p, b"{}") {
            Err(Error::Io { path, .. }) => assert_eq!(path, p),
            other => panic!("expected an Io error, got {other:?}"),
        }
    }
}
