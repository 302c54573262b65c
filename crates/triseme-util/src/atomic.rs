//! Atomic file output: write everything to a temporary file beside the target, then rename it
//! into place, so a reader never sees a partial file and a failed write leaves any existing
//! file untouched.
//!
//! Every writer of the project that takes a path goes through [`write_with`] (or
//! [`write_atomic`] for bytes in hand): the readers and exporters of `triseme-formats` (which
//! re-exports this module), the model bundle, the renders, the figures and the xtask.

use std::io::{self, BufWriter, Write};
use std::path::{Path, PathBuf};
use std::sync::Mutex;

/// Temporary files and folders being written now, so that an interrupted process can remove
/// them ([`remove_in_flight`], called by the CLI's SIGINT/SIGTERM handler).
static IN_FLIGHT: Mutex<Vec<PathBuf>> = Mutex::new(Vec::new());

/// Set by [`remove_in_flight`]: the writes in progress lost their temporaries on purpose.
static INTERRUPTED: std::sync::atomic::AtomicBool = std::sync::atomic::AtomicBool::new(false);

/// Whether [`remove_in_flight`] has run: a write that fails after it failed because of the
/// interruption (its temporary was removed), not because of its input; the caller should let
/// the signal handler finish the process instead of reporting the write's error.
pub fn interrupted() -> bool {
    INTERRUPTED.load(std::sync::atomic::Ordering::SeqCst)
}

/// Creates a temporary file or folder with `create` while holding the in-flight list's lock and
/// records its path there before the lock is released. A signal handler's
/// [`remove_in_flight`] then either sees the new temporary or runs before it is created, never
/// in between (a temporary made but not yet listed was left behind by a SIGTERM that landed
/// there). After [`remove_in_flight`] has run, nothing new is created: the process is exiting.
fn create_tracked<T>(create: impl FnOnce() -> io::Result<T>, path_of: impl Fn(&T) -> &Path) -> io::Result<T> {
    let interrupted_error = || {
        io::Error::new(
            io::ErrorKind::Interrupted,
            "interrupted: the process is exiting, nothing more is written",
        )
    };
    match IN_FLIGHT.lock() {
        Ok(mut g) => {
            if interrupted() {
                return Err(interrupted_error());
            }
            let made = create()?;
            g.push(path_of(&made).to_path_buf());
            Ok(made)
        }
        // A poisoned lock: a thread panicked while holding it; write untracked.
        Err(_) => create(),
    }
}

fn untrack(path: &Path) {
    if let Ok(mut g) = IN_FLIGHT.lock()
        && let Some(i) = g.iter().position(|p| p == path)
    {
        g.swap_remove(i);
    }
}

/// Removes every temporary file and folder that a write of this process has open now, and
/// returns how many there were. For a signal handler: after it, the process should exit
/// without finishing the writes (their targets are left as they were before).
pub fn remove_in_flight() -> usize {
    INTERRUPTED.store(true, std::sync::atomic::Ordering::SeqCst);
    // The lock is held until everything is removed: a folder's rename into place waits for it
    // (`replace_dir_with`), so a removal that is under way never goes on inside a folder that
    // has just become the target.
    let Ok(mut listed) = IN_FLIGHT.lock() else { return 0 };
    let paths = std::mem::take(&mut *listed);
    for p in &paths {
        if p.is_dir() {
            // The writing thread may still create a file in the folder while it is removed
            // (then `remove_dir_all` finds it not empty); once the folder is gone, nothing can
            // be created in it, so a few tries converge.
            for _ in 0..100 {
                if std::fs::remove_dir_all(p).is_ok() || !p.exists() {
                    break;
                }
                std::thread::sleep(std::time::Duration::from_millis(1));
            }
        } else {
            let _ = std::fs::remove_file(p);
        }
    }
    paths.len()
}

/// The paths [`remove_in_flight`] would remove now (for tests).
pub fn in_flight() -> Vec<PathBuf> {
    IN_FLIGHT.lock().map(|g| g.clone()).unwrap_or_default()
}

/// Writes `path` atomically: `write` receives a buffered writer to a temporary file in the
/// same directory; if it returns `Ok`, the data are flushed, synced to disk and the temporary
/// file is renamed over `path`. If it (or the flush, sync or rename) fails, the temporary file
/// is removed and `path` is left as it was.
///
/// The new file gets the permissions an ordinary create would give (`0o666` minus the umask
/// on Unix), not the private mode of temporary files.
///
/// ```
/// # use std::io::Write;
/// let dir = tempfile::tempdir().unwrap();
/// let path = dir.path().join("out.txt");
/// triseme_util::atomic::write_with(&path, |w| w.write_all(b"hello\n")).unwrap();
/// assert_eq!(std::fs::read(&path).unwrap(), b"hello\n");
/// ```
pub fn write_with<F>(path: &Path, write: F) -> io::Result<()>
where
    F: FnOnce(&mut dyn Write) -> io::Result<()>,
{
    try_write_with(path, write)
}

/// Writes `bytes` to `path` atomically ([`write_with`]).
pub fn write_atomic(path: &Path, bytes: &[u8]) -> io::Result<()> {
    write_with(path, |w| w.write_all(bytes))
}

/// Like [`write_with`], for closures that fail with their own error type (anything an
/// [`io::Error`] converts into).
pub fn try_write_with<F, E>(path: &Path, write: F) -> Result<(), E>
where
    F: FnOnce(&mut dyn Write) -> Result<(), E>,
    E: From<io::Error>,
{
    let dir = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    };
    let file_name = path.file_name().ok_or_else(|| {
        io::Error::new(io::ErrorKind::InvalidInput, format!("{} does not name a file", path.display()))
    })?;
    let mut prefix = std::ffi::OsString::from(".");
    prefix.push(file_name);
    prefix.push(".");
    let mut builder = tempfile::Builder::new();
    builder.prefix(&prefix).suffix(".tmp");
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        builder.permissions(std::fs::Permissions::from_mode(0o666));
    }
    // Said plainly here, because the temporary file's error names its random path
    // (`... at path "out/.x.npy.Ab3dEf.tmp"`), which means nothing to the user.
    if !dir.is_dir() {
        let message = if dir.exists() {
            format!("{} is not a directory", dir.display())
        } else {
            format!("directory {} does not exist", dir.display())
        };
        return Err(io::Error::new(io::ErrorKind::NotFound, message).into());
    }
    let temp = create_tracked(|| builder.tempfile_in(dir), |t| t.path())?;
    let temp_path = temp.path().to_path_buf();
    // On any early return `temp` is dropped, which deletes the temporary file.
    let result = (|| {
        let mut buffered = BufWriter::new(temp);
        write(&mut buffered)?;
        let temp = buffered.into_inner().map_err(io::IntoInnerError::into_error)?;
        temp.as_file().sync_all()?;
        temp.persist(path).map_err(|e| e.error)?;
        Ok(())
    })();
    untrack(&temp_path);
    result
}

/// Replaces the folder `dir` as a whole: `fill` writes the new contents into a temporary
/// folder beside it (`.NAME.XXXXXX.tmp`); only when it succeeds is the old folder (if any)
/// moved aside, the new one renamed into place and the old one removed. A failure (a full
/// disk, an error in `fill`, a signal) leaves `dir` as it was and no temporary folder, so a
/// reader never sees a mix of old and new files.
///
/// The caller decides whether an existing `dir` may be replaced (it is removed entirely).
pub fn replace_dir_with<F, E>(dir: &Path, fill: F) -> Result<(), E>
where
    F: FnOnce(&Path) -> Result<(), E>,
    E: From<io::Error>,
{
    let parent = match dir.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    };
    let name = dir.file_name().ok_or_else(|| {
        io::Error::new(io::ErrorKind::InvalidInput, format!("{} does not name a folder", dir.display()))
    })?;
    if !parent.is_dir() {
        let message = if parent.exists() {
            format!("{} is not a directory", parent.display())
        } else {
            format!("directory {} does not exist", parent.display())
        };
        return Err(io::Error::new(io::ErrorKind::NotFound, message).into());
    }
    let mut prefix = std::ffi::OsString::from(".");
    prefix.push(name);
    prefix.push(".");
    let temp = create_tracked(
        || tempfile::Builder::new().prefix(&prefix).suffix(".tmp").tempdir_in(parent),
        |t| t.path(),
    )?;
    let temp_path = temp.path().to_path_buf();
    let result = (|| {
        fill(&temp_path)?;
        #[cfg(unix)]
        {
            use std::os::unix::fs::PermissionsExt;
            let mode = 0o777 & !current_umask();
            std::fs::set_permissions(&temp_path, std::fs::Permissions::from_mode(mode))?;
        }
        // The renames under the in-flight lock: a signal handler's removal of the temporary
        // folder is either over (the rename then fails, `dir` stays as it was) or waits until
        // the new folder is in place (or the old one is back), so `dir` is never left missing,
        // half removed or with its old contents under a hidden name.
        let mut listed = IN_FLIGHT.lock().ok();
        if dir.exists() {
            let mut old_name = prefix.clone();
            old_name.push(format!("{}.old", std::process::id()));
            let old = parent.join(old_name);
            std::fs::rename(dir, &old)?;
            if let Err(e) = std::fs::rename(&temp_path, dir) {
                let _ = std::fs::rename(&old, dir);
                return Err(e.into());
            }
            // The old folder is garbage now; an interruption while it is removed removes it.
            if let Some(g) = listed.as_mut() {
                g.push(old.clone());
            }
            drop(listed);
            let _ = std::fs::remove_dir_all(&old);
            untrack(&old);
        } else {
            std::fs::rename(&temp_path, dir)?;
        }
        Ok(())
    })();
    untrack(&temp_path);
    // After a successful rename there is nothing left at the temporary path; otherwise the
    // guard removes the temporary folder and what it holds.
    drop(temp);
    result
}

/// The process's umask (read by setting and restoring it is not possible in safe Rust, so
/// the permissions of a plain new folder are used: create one and look).
#[cfg(unix)]
fn current_umask() -> u32 {
    use std::os::unix::fs::PermissionsExt;
    let probe = tempfile::tempdir().ok().and_then(|d| {
        let p = d.path().join("probe");
        std::fs::create_dir(&p).ok()?;
        std::fs::metadata(&p).ok().map(|m| m.permissions().mode())
    });
    probe.map_or(0o022, |mode| !mode & 0o777)
}
