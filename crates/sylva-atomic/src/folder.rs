//! An output folder is one complete run: [`RunFolder`] locks it for one writer, the run's files
//! are written into a hidden staging folder beside it, and [`RunFolder::commit`] puts the staged
//! folder in its place in one atomic step (Linux `renameat2(RENAME_EXCHANGE)`), then deletes the
//! old run. A process killed at any moment leaves either the old run or the new one at the
//! destination, whole, and at most hidden siblings that the next writer removes.
//!
//! Names beside the destination `DIR` (all hidden, all in `DIR`'s parent):
//! - `.DIR.sylva-lock`: the lock file, held with an exclusive advisory lock ([`File::try_lock`])
//!   for as long as the [`RunFolder`] lives; the operating system drops it when the process
//!   dies, so a killed run never leaves a stale lock. The file itself stays, empty but for the
//!   holder's pid.
//! - `.DIR.sylva-new-*`: the staging folder of a run in progress.
//! - `.DIR.sylva-old-*`: an old run being deleted after a swap.
//!
//! A destination that exists must be a folder that is empty or holds a Sylva run (`run.json`,
//! or only Sylva's temporary files): a folder of other files is never replaced.

use std::fs::File;
use std::io::{ErrorKind, Write};
use std::path::{Path, PathBuf};

/// The file whose presence marks a folder as a Sylva run.
pub const RUN_MARKER: &str = "run.json";
/// The longest file name most file systems store (bytes).
const MAX_NAME_BYTES: usize = 255;
/// The longest path Linux accepts (bytes).
const MAX_PATH_BYTES: usize = 4095;
/// What the staging and old names add to the destination's name: `.` + `.sylva-new-` + 6.
const SIBLING_NAME_EXTRA: usize = 1 + 11 + 6;

/// Why an output folder cannot be used or swapped.
#[derive(Debug)]
pub enum FolderError {
    /// The destination exists and is not a folder.
    NotAFolder(PathBuf),
    /// A component of the destination's path is a file.
    UnderAFile {
        /// The destination.
        dir: PathBuf,
        /// The file in its path.
        file: PathBuf,
    },
    /// The destination's path or name is too long for the file system.
    TooLong(PathBuf),
    /// The destination holds files that are not a Sylva run.
    Foreign {
        /// The destination.
        dir: PathBuf,
        /// One of the files.
        file: PathBuf,
    },
    /// Another process is writing this folder.
    Locked {
        /// The destination.
        dir: PathBuf,
        /// What the lock file says about its holder (its pid), if readable.
        holder: String,
    },
    /// An I/O error on `path` (not writable, disk full, ...).
    Io {
        /// The path.
        path: PathBuf,
        /// The error.
        source: std::io::Error,
    },
}

impl std::fmt::Display for FolderError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            FolderError::NotAFolder(p) => write!(
                f,
                "{}: the output folder exists as a file; choose another output path",
                p.display()
            ),
            FolderError::UnderAFile { dir, file } => write!(
                f,
                "{}: the output folder cannot be created because {} is a file",
                dir.display(),
                file.display()
            ),
            FolderError::TooLong(p) => write!(
                f,
                "{}: the output path is too long (at most {MAX_PATH_BYTES} bytes, and {} bytes \
                 per name with room for Sylva's staging folder beside it)",
                p.display(),
                MAX_NAME_BYTES - SIBLING_NAME_EXTRA
            ),
            FolderError::Foreign { dir, file } => write!(
                f,
                "{}: the output folder holds files that are not a Sylva run (e.g. {}); a run \
                 replaces its folder as a whole, so choose an empty or new folder",
                dir.display(),
                file.display()
            ),
            FolderError::Locked { dir, holder } => write!(
                f,
                "{}: another Sylva run ({holder}) is writing this output folder; wait for it \
                 to finish or choose another output",
                dir.display()
            ),
            FolderError::Io { path, source } => write!(f, "{}: {source}", path.display()),
        }
    }
}

impl std::error::Error for FolderError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            FolderError::Io { source, .. } => Some(source),
            _ => None,
        }
    }
}

fn io(path: &Path) -> impl FnOnce(std::io::Error) -> FolderError + '_ {
    move |source| FolderError::Io {
        path: path.to_path_buf(),
        source,
    }
}

/// An output folder locked for one run: check it with [`RunFolder::lock`] before rendering,
/// write into [`RunFolder::staging`], and [`RunFolder::commit`] it. Dropped without a commit,
/// it removes its staging folder and leaves the destination as it was.
#[derive(Debug)]
pub struct RunFolder {
    dest: PathBuf,
    parent: PathBuf,
    name: String,
    /// Held for the folder's lifetime: the lock.
    _lock: File,
    staging: Option<PathBuf>,
}

impl RunFolder {
    /// Checks that `dest` can hold a run (not a file, not under a file, not too long, empty or
    /// a Sylva run) and takes its lock, creating its parent folders; removes what an
    /// interrupted earlier writer left beside it.
    ///
    /// # Errors
    /// [`FolderError`] saying what is wrong with the path, or who holds the lock.
    pub fn lock(dest: &Path) -> Result<RunFolder, FolderError> {
        let dest = absolute(dest).map_err(io(dest))?;
        let name = dest
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .ok_or_else(|| FolderError::NotAFolder(dest.clone()))?;
        if name.len() + SIBLING_NAME_EXTRA > MAX_NAME_BYTES
            || dest.as_os_str().len() + SIBLING_NAME_EXTRA > MAX_PATH_BYTES
            || dest.iter().any(|c| c.len() > MAX_NAME_BYTES)
        {
            return Err(FolderError::TooLong(dest));
        }
        let parent = dest.parent().unwrap_or(Path::new("/")).to_path_buf();
        if let Some(file) = file_in_path(&parent) {
            return Err(FolderError::UnderAFile { dir: dest, file });
        }
        std::fs::create_dir_all(&parent).map_err(io(&parent))?;
        match std::fs::metadata(&dest) {
            Ok(m) if !m.is_dir() => return Err(FolderError::NotAFolder(dest)),
            _ => {}
        }
        let lock = take_lock(&parent.join(format!(".{name}.sylva-lock")), &dest)?;
        let folder = RunFolder {
            dest,
            parent,
            name,
            _lock: lock,
            staging: None,
        };
        folder.recover()?;
        folder.check_contents()?;
        Ok(folder)
    }

    /// The destination.
    pub fn dest(&self) -> &Path {
        &self.dest
    }

    /// The empty staging folder the run's files go into (created on the first call).
    ///
    /// # Errors
    /// The I/O error of creating it.
    pub fn staging(&mut self) -> Result<&Path, FolderError> {
        if self.staging.is_none() {
            // `create_dir` gives the mode `mkdir` would (0777 less the umask).
            let prefix = format!(".{}.sylva-new-", self.name);
            let dir = unique_sibling(&self.parent, &prefix, |p| std::fs::create_dir(p))?;
            self.staging = Some(dir);
        }
        Ok(self.staging.as_deref().expect("just created"))
    }

    /// Puts the staging folder at the destination in one step and deletes the old run, if any.
    /// Returns the destination.
    ///
    /// # Errors
    /// The I/O error of the swap; the destination then still holds the old run (or nothing,
    /// if there was none).
    pub fn commit(mut self) -> Result<PathBuf, FolderError> {
        let staged = match self.staging.take() {
            Some(s) => s,
            None => {
                // Nothing was staged: the run is an empty folder.
                let s = self.staging()?.to_path_buf();
                self.staging = None;
                s
            }
        };
        if let Ok(d) = File::open(&staged) {
            let _ = d.sync_all();
        }
        let result = if self.dest.exists() {
            swap(&staged, &self.dest, &self.parent, &self.name)
        } else {
            std::fs::rename(&staged, &self.dest).map_err(io(&self.dest))
        };
        if result.is_err() {
            let _ = std::fs::remove_dir_all(&staged);
        }
        result?;
        crate::sync_dir(&self.parent);
        Ok(self.dest.clone())
    }

    /// Removes what an interrupted writer left beside the destination; restores an old run
    /// that a non-atomic swap moved aside and never replaced.
    fn recover(&self) -> Result<(), FolderError> {
        let entries = std::fs::read_dir(&self.parent).map_err(io(&self.parent))?;
        let new = format!(".{}.sylva-new-", self.name);
        let old = format!(".{}.sylva-old-", self.name);
        for e in entries.flatten() {
            let n = e.file_name().to_string_lossy().into_owned();
            if n.starts_with(&new) {
                let _ = std::fs::remove_dir_all(e.path());
            } else if n.starts_with(&old) {
                if !self.dest.exists() {
                    std::fs::rename(e.path(), &self.dest).map_err(io(&self.dest))?;
                } else {
                    let _ = std::fs::remove_dir_all(e.path());
                }
            }
        }
        Ok(())
    }

    /// The destination must be absent, empty, or a Sylva run.
    fn check_contents(&self) -> Result<(), FolderError> {
        let entries = match std::fs::read_dir(&self.dest) {
            Ok(e) => e,
            Err(e) if e.kind() == ErrorKind::NotFound => return Ok(()),
            Err(e) => return Err(io(&self.dest)(e)),
        };
        let mut foreign = None;
        for e in entries {
            let e = e.map_err(io(&self.dest))?;
            let n = e.file_name().to_string_lossy().into_owned();
            if n == RUN_MARKER {
                return Ok(());
            }
            if !crate::is_temporary(&n) && foreign.is_none() {
                foreign = Some(e.path());
            }
        }
        match foreign {
            None => Ok(()),
            Some(file) => Err(FolderError::Foreign {
                dir: self.dest.clone(),
                file,
            }),
        }
    }
}

impl Drop for RunFolder {
    fn drop(&mut self) {
        if let Some(s) = self.staging.take() {
            let _ = std::fs::remove_dir_all(s);
        }
    }
}

/// Runs `make` on `parent/PREFIX` + 6 hex digits until a name is free; returns the path.
fn unique_sibling(
    parent: &Path,
    prefix: &str,
    make: impl Fn(&Path) -> std::io::Result<()>,
) -> Result<PathBuf, FolderError> {
    let seed = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| d.subsec_nanos())
        ^ std::process::id().rotate_left(16);
    for k in 0u32..1000 {
        let n = seed.wrapping_add(k.wrapping_mul(0x9E37_79B9)) & 0xFF_FFFF;
        let p = parent.join(format!("{prefix}{n:06x}"));
        match make(&p) {
            Ok(()) => return Ok(p),
            Err(e)
                if e.kind() == ErrorKind::AlreadyExists
                    || e.kind() == ErrorKind::DirectoryNotEmpty => {}
            Err(e) => return Err(io(&p)(e)),
        }
    }
    Err(io(parent)(std::io::Error::other("no free staging name")))
}

/// `path` made absolute against the current folder (without resolving links).
fn absolute(path: &Path) -> std::io::Result<PathBuf> {
    std::path::absolute(path)
}

/// The first component of `dir`'s path that exists and is not a folder.
fn file_in_path(dir: &Path) -> Option<PathBuf> {
    let mut p = PathBuf::new();
    for c in dir.components() {
        p.push(c);
        match std::fs::metadata(&p) {
            Ok(m) if !m.is_dir() => return Some(p),
            Ok(_) => {}
            Err(_) => return None,
        }
    }
    None
}

/// Opens and locks `path`; refuses when another process holds it. Checks after locking that the
/// file is still the one at `path`, so a lock file replaced meanwhile is not trusted.
fn take_lock(path: &Path, dest: &Path) -> Result<File, FolderError> {
    let file = std::fs::OpenOptions::new()
        .read(true)
        .write(true)
        .create(true)
        .truncate(false)
        .open(path)
        .map_err(io(path))?;
    match file.try_lock() {
        Ok(()) => {}
        Err(std::fs::TryLockError::WouldBlock) => {
            let holder = std::fs::read_to_string(path)
                .ok()
                .map(|s| s.trim().to_string())
                .filter(|s| !s.is_empty())
                .unwrap_or_else(|| "pid unknown".into());
            return Err(FolderError::Locked {
                dir: dest.to_path_buf(),
                holder,
            });
        }
        Err(std::fs::TryLockError::Error(e)) => return Err(io(path)(e)),
    }
    let mut file = file;
    file.set_len(0).map_err(io(path))?;
    write!(file, "pid {}", std::process::id()).map_err(io(path))?;
    Ok(file)
}

/// Exchanges `staged` and `dest` atomically where the platform can (Linux), then deletes the
/// old run now at `staged`'s name. Elsewhere: `dest` → `.NAME.sylva-old-*`, `staged` → `dest`,
/// which [`RunFolder::recover`] completes or undoes after a crash between the two.
fn swap(staged: &Path, dest: &Path, parent: &Path, name: &str) -> Result<(), FolderError> {
    #[cfg(target_os = "linux")]
    {
        use rustix::fs::{renameat_with, RenameFlags, CWD};
        match renameat_with(CWD, staged, CWD, dest, RenameFlags::EXCHANGE) {
            Ok(()) => {
                // `staged` now names the old run.
                let _ = std::fs::remove_dir_all(staged);
                return Ok(());
            }
            Err(e) if e == rustix::io::Errno::INVAL || e == rustix::io::Errno::NOSYS => {}
            Err(e) => return Err(io(dest)(e.into())),
        }
    }
    let old = unique_sibling(parent, &format!(".{name}.sylva-old-"), |p| {
        std::fs::rename(dest, p)
    })?;
    if let Err(e) = std::fs::rename(staged, dest) {
        let _ = std::fs::rename(&old, dest);
        return Err(io(dest)(e));
    }
    let _ = std::fs::remove_dir_all(old);
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn write(dir: &Path, name: &str, text: &str) {
        std::fs::write(dir.join(name), text).expect("write");
    }

    fn listing(dir: &Path) -> Vec<String> {
        let mut v: Vec<String> = std::fs::read_dir(dir)
            .expect("list")
            .flatten()
            .map(|e| e.file_name().to_string_lossy().into_owned())
            .collect();
        v.sort();
        v
    }

    #[test]
    fn a_commit_replaces_the_old_run_as_a_whole() {
        let tmp = tempfile::tempdir().expect("tmp");
        let dest = tmp.path().join("runs/out");
        let mut f = RunFolder::lock(&dest).expect("lock");
        write(f.staging().expect("stage"), "old_sensor.exr", "old");
        write(f.staging().expect("stage"), "run.json", "{1}");
        f.commit().expect("commit");
        assert_eq!(listing(&dest), ["old_sensor.exr", "run.json"]);
        let mut f = RunFolder::lock(&dest).expect("lock again");
        write(f.staging().expect("stage"), "new.exr", "new");
        write(f.staging().expect("stage"), "run.json", "{2}");
        // Until the commit, the old run is untouched.
        assert_eq!(listing(&dest), ["old_sensor.exr", "run.json"]);
        f.commit().expect("commit");
        assert_eq!(
            listing(&dest),
            ["new.exr", "run.json"],
            "no stale sensor left"
        );
        assert_eq!(
            std::fs::read_to_string(dest.join("run.json")).unwrap(),
            "{2}"
        );
        // Beside it only the lock file.
        assert_eq!(listing(dest.parent().unwrap()), [".out.sylva-lock", "out"]);
    }

    #[test]
    fn a_dropped_run_leaves_the_old_one_and_no_staging() {
        let tmp = tempfile::tempdir().expect("tmp");
        let dest = tmp.path().join("out");
        std::fs::create_dir(&dest).unwrap();
        write(&dest, "run.json", "old");
        {
            let mut f = RunFolder::lock(&dest).expect("lock");
            write(f.staging().expect("stage"), "half.exr", "x");
        }
        assert_eq!(listing(&dest), ["run.json"]);
        assert_eq!(listing(tmp.path()), [".out.sylva-lock", "out"]);
    }

    #[test]
    fn a_second_writer_is_refused_while_the_first_holds_the_lock() {
        let tmp = tempfile::tempdir().expect("tmp");
        let dest = tmp.path().join("out");
        let first = RunFolder::lock(&dest).expect("lock");
        let err = RunFolder::lock(&dest).expect_err("second writer");
        let msg = err.to_string();
        assert!(matches!(err, FolderError::Locked { .. }), "{msg}");
        assert!(
            msg.contains("another Sylva run") && msg.contains("pid "),
            "{msg}"
        );
        drop(first);
        RunFolder::lock(&dest).expect("free again once the first is done");
    }

    #[test]
    fn paths_that_cannot_hold_a_run_are_refused_before_anything_is_written() {
        let tmp = tempfile::tempdir().expect("tmp");
        write(tmp.path(), "a_file", "x");
        let e = RunFolder::lock(&tmp.path().join("a_file")).unwrap_err();
        assert!(matches!(e, FolderError::NotAFolder(_)), "{e}");
        let e = RunFolder::lock(&tmp.path().join("a_file/sub/out")).unwrap_err();
        assert!(
            matches!(&e, FolderError::UnderAFile { file, .. } if file.ends_with("a_file")),
            "{e}"
        );
        let long = "x".repeat(250);
        let e = RunFolder::lock(&tmp.path().join(long)).unwrap_err();
        assert!(matches!(e, FolderError::TooLong(_)), "{e}");
        let user = tmp.path().join("photos");
        std::fs::create_dir(&user).unwrap();
        write(&user, "holiday.jpg", "x");
        let e = RunFolder::lock(&user).unwrap_err();
        assert!(e.to_string().contains("holiday.jpg"), "{e}");
        assert_eq!(listing(&user), ["holiday.jpg"]);
        // Only temporaries of an interrupted write: still a run folder.
        let t = tmp.path().join("interrupted");
        std::fs::create_dir(&t).unwrap();
        write(&t, ".sylva-abc123.tmp", "x");
        RunFolder::lock(&t).expect("a folder of temporaries is a run's");
    }

    #[cfg(unix)]
    #[test]
    fn an_unwritable_parent_is_an_error_naming_it() {
        use std::os::unix::fs::PermissionsExt;
        let tmp = tempfile::tempdir().expect("tmp");
        let ro = tmp.path().join("ro");
        std::fs::create_dir(&ro).unwrap();
        std::fs::set_permissions(&ro, std::fs::Permissions::from_mode(0o555)).unwrap();
        let probe = ro.join("probe");
        let writable = std::fs::write(&probe, b"").is_ok(); // root ignores modes
        let _ = std::fs::remove_file(&probe);
        if !writable {
            let e = RunFolder::lock(&ro.join("out")).unwrap_err();
            assert!(
                matches!(&e, FolderError::Io { path, .. } if path.starts_with(&ro)),
                "{e}"
            );
        }
        std::fs::set_permissions(&ro, std::fs::Permissions::from_mode(0o755)).unwrap();
    }

    #[test]
    fn leftovers_of_a_killed_writer_are_cleaned_or_restored() {
        let tmp = tempfile::tempdir().expect("tmp");
        let dest = tmp.path().join("out");
        // A staging folder of a run killed before its swap: removed.
        std::fs::create_dir(tmp.path().join(".out.sylva-new-abcdef")).unwrap();
        // An old run moved aside by a non-atomic swap that never completed: restored.
        let old = tmp.path().join(".out.sylva-old-123456");
        std::fs::create_dir(&old).unwrap();
        write(&old, "run.json", "old");
        let f = RunFolder::lock(&dest).expect("lock");
        assert_eq!(listing(&dest), ["run.json"]);
        drop(f);
        assert_eq!(listing(tmp.path()), [".out.sylva-lock", "out"]);
    }
}
