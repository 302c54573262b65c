//! Bounds on what a reader takes in: every `read_*(path)` of this crate opens the path through
//! [`open_regular`] (a directory, a device such as `/dev/zero`, a FIFO or a socket is refused
//! by name before a byte is read) and reads at most its kind's limit, so a hostile or mistaken
//! input cannot make a reader grow without bound. `docs/bad-input.md` lists the limits.

use std::fs::File;
use std::io::Read;
use std::path::Path;

use crate::{FormatError, FormatErrorKind};

/// Largest text file read (TextGrid, HTK `.lab`, TIMIT `.phn`, JSON alignment, OBJ): 64 MiB.
/// A one-hour TextGrid of phones and words is about 2 MB; GRID's face OBJ is 60 KB.
pub const MAX_TEXT_BYTES: u64 = 64 << 20;

/// Largest NPY file read: 1 GiB (float16 landmarks of 468 points at 25 fps: 44 hours; as
/// float32 in memory, twice that).
pub const MAX_NPY_BYTES: u64 = 1 << 30;

/// What a path that is not a regular file is, in words; `None` for a regular file.
pub fn not_a_file(meta: &std::fs::Metadata) -> Option<&'static str> {
    let t = meta.file_type();
    if t.is_file() {
        return None;
    }
    if t.is_dir() {
        return Some("a directory");
    }
    #[cfg(unix)]
    {
        use std::os::unix::fs::FileTypeExt;
        if t.is_char_device() {
            return Some("a character device");
        }
        if t.is_block_device() {
            return Some("a block device");
        }
        if t.is_fifo() {
            return Some("a named pipe (FIFO)");
        }
        if t.is_socket() {
            return Some("a socket");
        }
    }
    Some("not a file")
}

/// Opens `path` for reading if it is a regular file of at most `limit` bytes (`kind` names the
/// kind of file in the error); returns the file and its length.
pub fn open_regular(path: &Path, limit: u64, kind: &'static str) -> Result<(File, u64), FormatError> {
    let origin = path.display().to_string();
    let file = File::open(path).map_err(|e| FormatError::io(path, e))?;
    let meta = file.metadata().map_err(|e| FormatError::io(path, e))?;
    if let Some(what) = not_a_file(&meta) {
        return Err(FormatError::new(origin, None, FormatErrorKind::NotAFile { what }));
    }
    if meta.len() > limit {
        return Err(too_large(&origin, meta.len(), limit, kind));
    }
    Ok((file, meta.len()))
}

fn too_large(origin: &str, bytes: u64, limit: u64, kind: &'static str) -> FormatError {
    FormatError::new(
        origin,
        None,
        FormatErrorKind::TooLarge {
            bytes,
            limit,
            kind,
            hint: "split the input into shorter files (docs/bad-input.md, resource limits)",
        },
    )
}

/// Reads the whole of `path`, a regular file of at most `limit` bytes. The read itself stops
/// after `limit + 1` bytes, so a file that grows while it is read is bounded too.
pub fn read_capped(path: &Path, limit: u64, kind: &'static str) -> Result<Vec<u8>, FormatError> {
    let (file, len) = open_regular(path, limit, kind)?;
    let mut bytes = Vec::with_capacity(len as usize);
    file.take(limit.saturating_add(1)).read_to_end(&mut bytes).map_err(|e| FormatError::io(path, e))?;
    if bytes.len() as u64 > limit {
        return Err(too_large(&path.display().to_string(), bytes.len() as u64, limit, kind));
    }
    Ok(bytes)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn devices_directories_and_large_files_are_refused_by_name() {
        let dir = tempfile::tempdir().unwrap();
        let e = read_capped(dir.path(), 10, "text").unwrap_err().to_string();
        assert_eq!(
            e,
            format!("{}: a directory, not a regular file; give the path of a file", dir.path().display())
        );
        #[cfg(unix)]
        {
            let e = read_capped(Path::new("/dev/zero"), 10, "text").unwrap_err().to_string();
            assert_eq!(e, "/dev/zero: a character device, not a regular file; give the path of a file");
        }
        let big = dir.path().join("big.txt");
        std::fs::write(&big, [b'x'; 11]).unwrap();
        let e = read_capped(&big, 10, "text").unwrap_err().to_string();
        assert!(e.contains("11 bytes is more than the 10-byte limit for a text file"), "{e}");
        std::fs::write(&big, [b'x'; 10]).unwrap();
        assert_eq!(read_capped(&big, 10, "text").unwrap().len(), 10);
    }
}
