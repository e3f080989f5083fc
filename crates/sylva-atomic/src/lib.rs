//! Sylva's one rule for writing an output file: atomically, with the mode the umask gives; and
//! for an output folder: one complete run, locked for one writer ([`RunFolder`]).
//!
//! Every output goes to a temporary file `.sylva-XXXXXX.tmp` in the destination's folder, is
//! flushed and fsynced, then renamed over the destination (rename is atomic within a file
//! system), and the folder is fsynced so that the rename survives a crash. A process killed
//! mid-write leaves at most such a hidden temporary file, which [`remove_stale_temporaries`]
//! deletes at the start of the next run.
//!
//! The temporary file is created with mode 0666 less the process's umask, as `File::create`
//! would create the destination itself (0644 under the usual umask 022, 0600 under 077), not
//! with the owner-only 0600 that temporary files get by default: collaborators who share an
//! output folder can read what a run wrote.
#![warn(missing_docs)]

mod folder;

pub use folder::{FolderError, RunFolder, RUN_MARKER};
use std::io::Write;
use std::path::Path;

/// Prefix of temporary files.
pub const TEMP_PREFIX: &str = ".sylva-";
/// Suffix of temporary files.
pub const TEMP_SUFFIX: &str = ".tmp";

/// Mode requested for new files; the umask then removes bits from it.
#[cfg(unix)]
const NEW_FILE_MODE: u32 = 0o666;

/// Writes `bytes` to `path` atomically.
///
/// # Errors
/// The I/O error of creating, writing, syncing or renaming; the destination is then unchanged
/// and no temporary file is left.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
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
) -> std::io::Result<()> {
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    let mut builder = tempfile::Builder::new();
    builder.prefix(TEMP_PREFIX).suffix(TEMP_SUFFIX);
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        builder.permissions(std::fs::Permissions::from_mode(NEW_FILE_MODE));
    }
    let mut tmp = builder.tempfile_in(dir)?;
    {
        let mut w = std::io::BufWriter::new(tmp.as_file_mut());
        fill(&mut w)?;
        w.flush()?;
    }
    tmp.as_file().sync_all()?;
    // On failure `persist` hands the temporary file back, and dropping it deletes it.
    tmp.persist(path).map_err(|e| e.error)?;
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

/// Whether `name` is the name of one of [`write_atomic`]'s temporary files.
pub fn is_temporary(name: &str) -> bool {
    name.starts_with(TEMP_PREFIX) && name.ends_with(TEMP_SUFFIX)
}

/// Deletes temporary files left in `dir` by an interrupted run (names `.sylva-*.tmp`); returns
/// how many were removed. A missing folder has none.
///
/// # Errors
/// The I/O error when the folder exists but cannot be listed.
pub fn remove_stale_temporaries(dir: &Path) -> std::io::Result<usize> {
    let entries = match std::fs::read_dir(dir) {
        Ok(e) => e,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(0),
        Err(e) => return Err(e),
    };
    let mut n = 0;
    for entry in entries.flatten() {
        if is_temporary(&entry.file_name().to_string_lossy())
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
        assert_eq!(r.expect_err("fails").to_string(), "disk full");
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

    /// The umask of this process, from /proc (Linux); the CLI tests set it in a child shell.
    #[cfg(target_os = "linux")]
    fn umask() -> u32 {
        let status = std::fs::read_to_string("/proc/self/status").expect("/proc/self/status");
        let line = status
            .lines()
            .find_map(|l| l.strip_prefix("Umask:"))
            .expect("a Umask line");
        u32::from_str_radix(line.trim(), 8).expect("octal umask")
    }

    #[cfg(target_os = "linux")]
    #[test]
    fn new_files_get_0666_less_the_umask_not_the_temporary_files_0600() {
        use std::os::unix::fs::PermissionsExt;
        let dir = tempfile::tempdir().expect("temp dir");
        let p = dir.path().join("summary.csv");
        write_atomic(&p, b"x").expect("write");
        let mode = std::fs::metadata(&p).expect("stat").permissions().mode() & 0o777;
        assert_eq!(mode, 0o666 & !umask(), "mode {mode:o}, umask {:o}", umask());
    }
}
