//! Atomic file output: write everything to a temporary file beside the target, then rename it
//! into place, so a reader never sees a partial file and a failed write leaves any existing
//! file untouched.
//!
//! Every writer in this crate that takes a path goes through [`write_with`]; other crates
//! should use it too for their outputs (model bundles, exports).

use std::io::{self, BufWriter, Write};
use std::path::Path;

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
/// triseme_formats::atomic::write_with(&path, |w| w.write_all(b"hello\n")).unwrap();
/// assert_eq!(std::fs::read(&path).unwrap(), b"hello\n");
/// ```
pub fn write_with<F>(path: &Path, write: F) -> io::Result<()>
where
    F: FnOnce(&mut dyn Write) -> io::Result<()>,
{
    try_write_with(path, write)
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
    let temp = builder.tempfile_in(dir)?;
    // On any early return `temp` is dropped, which deletes the temporary file.
    let mut buffered = BufWriter::new(temp);
    write(&mut buffered)?;
    let temp = buffered.into_inner().map_err(io::IntoInnerError::into_error)?;
    temp.as_file().sync_all()?;
    temp.persist(path).map_err(|e| e.error)?;
    Ok(())
}
