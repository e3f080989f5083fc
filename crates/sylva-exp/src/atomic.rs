//! Atomic file writes: a file is either complete or absent, never partial, and gets the mode the
//! umask gives. The rule lives in `sylva-atomic`; these wrappers name the file in [`Error::Io`].

use crate::error::{Error, Result};
use std::io::Write;
use std::path::Path;

pub use sylva_atomic::{RunFolder, TEMP_PREFIX, TEMP_SUFFIX};

/// Writes `bytes` to `path` atomically ([`sylva_atomic::write_atomic`]).
///
/// # Errors
/// [`Error::Io`] naming `path` when creating, writing, syncing or renaming fails; the
/// destination is then unchanged and no temporary file is left.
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
    sylva_atomic::write_atomic_with(path, fill).map_err(|source| Error::Io {
        path: path.to_path_buf(),
        source,
    })
}

/// Deletes temporary files left in `dir` by an interrupted run (names `.sylva-*.tmp`); returns
/// how many were removed. A missing folder has none.
///
/// # Errors
/// [`Error::Io`] when the folder exists but cannot be listed.
pub fn remove_stale_temporaries(dir: &Path) -> Result<usize> {
    sylva_atomic::remove_stale_temporaries(dir).map_err(|source| Error::Io {
        path: dir.to_path_buf(),
        source,
    })
}

/// Checks output folder `dir` and locks it for one run ([`RunFolder::lock`]): call it before
/// the scene is built, so that a path that cannot hold the run, or a folder another run is
/// writing, is refused before any work.
///
/// # Errors
/// [`Error::Folder`] saying what is wrong.
pub fn lock_output(dir: &Path) -> Result<RunFolder> {
    Ok(RunFolder::lock(dir)?)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn errors_name_the_file() {
        let dir = tempfile::tempdir().expect("temp dir");
        let p = dir.path().join("no/such/dir/x.json");
        match write_atomic(&p, b"{}") {
            Err(Error::Io { path, .. }) => assert_eq!(path, p),
            other => panic!("expected an Io error, got {other:?}"),
        }
        let r = write_atomic_with(&dir.path().join("a"), |_| {
            Err(std::io::Error::other("boom"))
        });
        assert!(matches!(r, Err(Error::Io { path, .. }) if path == dir.path().join("a")));
    }
}
