//! Small file-system helpers: atomic writes, a self-deleting temporary directory, and a sorted
//! recursive file listing.

use std::fs;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

use anyhow::{Context, Result, bail};

/// Writes `bytes` to `path` atomically (`triseme_util::atomic::write_atomic`: a temporary file
/// beside it, synced, then renamed over `path`), creating missing parent directories first.
pub fn write_output(path: &Path, bytes: &[u8]) -> Result<()> {
    let dir = path.parent().filter(|d| !d.as_os_str().is_empty()).unwrap_or(Path::new("."));
    fs::create_dir_all(dir).with_context(|| format!("cannot create directory {}", dir.display()))?;
    triseme_util::atomic::write_atomic(path, bytes)
        .with_context(|| format!("cannot write {}", path.display()))
}

/// A fresh directory under the system temporary directory, removed (with its content) on drop.
#[derive(Debug)]
pub struct TempDir {
    path: PathBuf,
}

impl TempDir {
    /// Creates `<tmp>/xtask-<prefix>-<pid>-<n>`.
    pub fn new(prefix: &str) -> Result<TempDir> {
        static COUNTER: AtomicU64 = AtomicU64::new(0);
        let n = COUNTER.fetch_add(1, Ordering::Relaxed);
        let path = std::env::temp_dir().join(format!("xtask-{prefix}-{}-{n}", std::process::id()));
        if path.exists() {
            fs::remove_dir_all(&path).with_context(|| format!("cannot clear {}", path.display()))?;
        }
        fs::create_dir_all(&path).with_context(|| format!("cannot create {}", path.display()))?;
        Ok(TempDir { path })
    }

    /// The directory.
    pub fn path(&self) -> &Path {
        &self.path
    }
}

impl Drop for TempDir {
    fn drop(&mut self) {
        let _ = fs::remove_dir_all(&self.path);
    }
}

/// Every regular file under `dir`, as `/`-separated paths relative to `dir`, sorted bytewise.
/// A missing `dir` gives an empty list. Symbolic links and names that are not UTF-8 or contain
/// a newline or backslash (which `sha256sum` lines cannot hold plainly) are errors.
pub fn list_files(dir: &Path) -> Result<Vec<String>> {
    let mut out = Vec::new();
    if dir.exists() {
        walk(dir, "", &mut out)?;
    }
    out.sort();
    Ok(out)
}

fn walk(dir: &Path, prefix: &str, out: &mut Vec<String>) -> Result<()> {
    let entries = fs::read_dir(dir).with_context(|| format!("cannot list {}", dir.display()))?;
    for entry in entries {
        let entry = entry.with_context(|| format!("cannot list {}", dir.display()))?;
        let path = entry.path();
        let Some(name) = entry.file_name().to_str().map(str::to_owned) else {
            bail!("{}: file name is not UTF-8", path.display());
        };
        if name.contains(['\n', '\\']) {
            bail!("{}: file name contains a newline or backslash", path.display());
        }
        let rel = if prefix.is_empty() { name } else { format!("{prefix}/{name}") };
        let kind = entry.file_type().with_context(|| format!("cannot stat {}", path.display()))?;
        if kind.is_dir() {
            walk(&path, &rel, out)?;
        } else if kind.is_file() {
            out.push(rel);
        } else {
            bail!(
                "{}: not a regular file or directory (symbolic links are not allowed in fixtures)",
                path.display()
            );
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn atomic_write_replaces_and_listing_is_sorted() {
        let tmp = TempDir::new("fsutil").unwrap();
        let f = tmp.path().join("b/z.txt");
        write_output(&f, b"one").unwrap();
        write_output(&f, b"two").unwrap();
        write_output(&tmp.path().join("a.txt"), b"").unwrap();
        assert_eq!(fs::read(&f).unwrap(), b"two");
        assert_eq!(list_files(tmp.path()).unwrap(), ["a.txt", "b/z.txt"]);
        let kept = tmp.path().to_owned();
        drop(tmp);
        assert!(!kept.exists());
    }
}
