//! `fixtures/MANIFEST.sha256`: generation and verification.

use std::fs;

use xtask::fsutil::TempDir;
use xtask::manifest::{MANIFEST_NAME, Problem, generate, sha256_hex, verify, write};

use crate::write as put;

fn scratch() -> TempDir {
    let tmp = TempDir::new("manifest").unwrap();
    put(&tmp.path().join("b/data.bin"), &[0u8, 1, 2, 3]);
    put(&tmp.path().join("a.txt"), b"alpha\n");
    put(&tmp.path().join("b/c/deep.txt"), b"deep\n");
    tmp
}

#[test]
fn manifest_lines_are_sha256sum_format_sorted_and_exclude_itself() {
    let tmp = scratch();
    assert_eq!(write(tmp.path()).unwrap(), 3);
    let text = fs::read_to_string(tmp.path().join(MANIFEST_NAME)).unwrap();
    assert_eq!(
        text,
        format!(
            "{}  a.txt\n{}  b/c/deep.txt\n{}  b/data.bin\n",
            sha256_hex(b"alpha\n"),
            sha256_hex(b"deep\n"),
            sha256_hex(&[0, 1, 2, 3])
        )
    );
    // Regenerating with the manifest present gives the same text.
    assert_eq!(generate(tmp.path()).unwrap(), text);
    assert_eq!(verify(tmp.path()).unwrap(), vec![]);
}

#[test]
fn verify_detects_a_changed_byte() {
    let tmp = scratch();
    write(tmp.path()).unwrap();
    let f = tmp.path().join("b/data.bin");
    fs::write(&f, [0u8, 1, 2, 4]).unwrap();
    let problems = verify(tmp.path()).unwrap();
    assert_eq!(problems.len(), 1, "{problems:?}");
    let Problem::Mismatch { path, expected, actual } = &problems[0] else { panic!("{problems:?}") };
    assert_eq!(path, "b/data.bin");
    assert_eq!(expected, &sha256_hex(&[0, 1, 2, 3]));
    assert_eq!(actual, &sha256_hex(&[0, 1, 2, 4]));
    assert!(problems[0].to_string().starts_with("b/data.bin: sha256 is "));
}

#[test]
fn verify_detects_missing_unlisted_duplicate_and_unsorted_entries() {
    let tmp = scratch();
    assert_eq!(verify(tmp.path()).unwrap(), vec![Problem::NoManifest]);
    write(tmp.path()).unwrap();
    fs::remove_file(tmp.path().join("a.txt")).unwrap();
    put(&tmp.path().join("new.txt"), b"new");
    assert_eq!(
        verify(tmp.path()).unwrap(),
        vec![Problem::Missing { path: "a.txt".into() }, Problem::Unlisted { path: "new.txt".into() }]
    );

    let tmp = scratch();
    write(tmp.path()).unwrap();
    let m = tmp.path().join(MANIFEST_NAME);
    let lines: Vec<String> = fs::read_to_string(&m).unwrap().lines().map(str::to_owned).collect();
    fs::write(&m, format!("{}\n{}\n{}\n{}\n", lines[1], lines[0], lines[2], lines[2])).unwrap();
    assert_eq!(
        verify(tmp.path()).unwrap(),
        vec![Problem::Unsorted { line: 2 }, Problem::Duplicate { path: "b/data.bin".into(), line: 4 }]
    );
}
