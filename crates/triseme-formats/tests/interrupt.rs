//! What the CLI's SIGINT/SIGTERM handler relies on: `atomic::remove_in_flight` removes the
//! temporary file of a write in progress. Its own test binary, because it removes every
//! temporary file of the process (tests in another binary run in another process).

use triseme_formats::atomic;

#[test]
fn remove_in_flight_deletes_the_temporary_file_of_a_write_in_progress() {
    let dir = tempfile::tempdir().unwrap();
    let target = dir.path().join("x.npy");
    let r = atomic::write_with(&target, |w| {
        w.write_all(b"partial")?;
        w.flush()?;
        assert_eq!(atomic::in_flight().len(), 1);
        // What the signal handler does while the write is in progress.
        assert_eq!(atomic::remove_in_flight(), 1);
        Ok(())
    });
    // The rename then fails (the temporary file is gone): no target, no temporary.
    assert!(r.is_err());
    let left: Vec<_> = std::fs::read_dir(dir.path()).unwrap().collect();
    assert!(left.is_empty(), "{left:?}");
    // A folder being filled is removed too.
    let seq = dir.path().join("seq");
    let r: Result<(), std::io::Error> = atomic::replace_dir_with(&seq, |tmp| {
        std::fs::write(tmp.join("a.obj"), "v 0 0 0\n")?;
        assert_eq!(atomic::remove_in_flight(), 1);
        assert!(!tmp.exists());
        Ok(())
    });
    assert!(r.is_err());
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 0);
    // After the handler has run, the process is exiting: a write that starts now creates no
    // temporary the handler could no longer see (CI once found `.out.*.tmp` left by a SIGTERM
    // that landed between a temporary's creation and its listing).
    let e = atomic::write_with(&target, |w| w.write_all(b"late")).unwrap_err();
    assert_eq!(e.kind(), std::io::ErrorKind::Interrupted, "{e}");
    let e = atomic::replace_dir_with(&seq, |_| Ok::<(), std::io::Error>(())).unwrap_err();
    assert_eq!(e.kind(), std::io::ErrorKind::Interrupted, "{e}");
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 0);
    assert!(atomic::in_flight().is_empty());
}
