//! Atomic writes: all or nothing, no temporary files left, ordinary permissions.

use std::io;

use triseme_formats::atomic::{self, try_write_with, write_with};

fn entries(dir: &std::path::Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

#[test]
fn success_replaces_the_file() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("out.txt");
    std::fs::write(&path, "old").unwrap();
    write_with(&path, |w| w.write_all(b"new contents")).unwrap();
    assert_eq!(std::fs::read_to_string(&path).unwrap(), "new contents");
    assert_eq!(entries(dir.path()), ["out.txt"]);
}

#[test]
fn failure_leaves_the_old_file_and_no_temporary() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("out.txt");
    std::fs::write(&path, "old").unwrap();
    let e = write_with(&path, |w| {
        w.write_all(b"partial output that must never appear")?;
        Err(io::Error::other("writer failed halfway"))
    })
    .unwrap_err();
    assert_eq!(e.to_string(), "writer failed halfway");
    assert_eq!(std::fs::read_to_string(&path).unwrap(), "old");
    assert_eq!(entries(dir.path()), ["out.txt"]);

    let fresh = dir.path().join("fresh.txt");
    let r: Result<(), Custom> = try_write_with(&fresh, |w| {
        w.write_all(b"x")?;
        Err(Custom("custom error".to_owned()))
    });
    assert_eq!(r, Err(Custom("custom error".to_owned())));
    assert!(!fresh.exists());
    assert_eq!(entries(dir.path()), ["out.txt"]);
}

impl From<io::Error> for Custom {
    fn from(e: io::Error) -> Custom {
        Custom(e.to_string())
    }
}
#[derive(Debug, PartialEq)]
struct Custom(String);

#[test]
fn missing_directory_is_an_io_error() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("no/such/dir/out.txt");
    let e = write_with(&path, |w| w.write_all(b"x")).unwrap_err();
    assert_eq!(e.kind(), io::ErrorKind::NotFound);
    // Plain, and deterministic: not the temporary file's random name.
    assert_eq!(
        e.to_string(),
        format!("directory {} does not exist", dir.path().join("no/such/dir").display())
    );
    std::fs::write(dir.path().join("file"), b"").unwrap();
    let e = write_with(&dir.path().join("file/out.txt"), |w| w.write_all(b"x")).unwrap_err();
    assert_eq!(e.to_string(), format!("{} is not a directory", dir.path().join("file").display()));
    let r: Result<(), Custom> = try_write_with(&path, |_| Ok(()));
    assert!(r.is_err());
}

#[cfg(unix)]
#[test]
fn permissions_are_those_of_an_ordinary_file() {
    use std::os::unix::fs::PermissionsExt;
    let dir = tempfile::tempdir().unwrap();
    let plain = dir.path().join("plain.txt");
    std::fs::write(&plain, "x").unwrap();
    let atomic = dir.path().join("atomic.txt");
    write_with(&atomic, |w| w.write_all(b"x")).unwrap();
    let mode = |p: &std::path::Path| std::fs::metadata(p).unwrap().permissions().mode() & 0o777;
    assert_eq!(mode(&atomic), mode(&plain));
}

#[test]
fn a_path_without_a_file_name_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let e = write_with(&dir.path().join(".."), |w| w.write_all(b"x")).unwrap_err();
    assert_eq!(e.kind(), io::ErrorKind::InvalidInput);
    assert_eq!(entries(dir.path()), Vec::<String>::new());
}

#[test]
fn a_failed_folder_replacement_leaves_the_old_folder_and_no_temporary() {
    let dir = tempfile::tempdir().unwrap();
    let target = dir.path().join("seq");
    std::fs::create_dir(&target).unwrap();
    std::fs::write(target.join("a.obj"), "old").unwrap();
    let r: Result<(), io::Error> = atomic::replace_dir_with(&target, |tmp| {
        std::fs::write(tmp.join("b.obj"), "new, half written")?;
        assert!(atomic::in_flight().contains(&tmp.to_path_buf()));
        Err(io::Error::other("disk full"))
    });
    assert_eq!(r.unwrap_err().to_string(), "disk full");
    assert_eq!(entries(dir.path()), ["seq"]);
    assert_eq!(entries(&target), ["a.obj"]);
    assert!(!atomic::in_flight().iter().any(|p| p.starts_with(dir.path())));
    // Success swaps the whole folder.
    atomic::replace_dir_with(&target, |tmp| std::fs::write(tmp.join("b.obj"), "new")).unwrap();
    assert_eq!(entries(dir.path()), ["seq"]);
    assert_eq!(entries(&target), ["b.obj"]);
}
