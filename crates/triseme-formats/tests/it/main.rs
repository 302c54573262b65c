//! Integration tests of triseme-formats: malformed inputs with exact error kinds and
//! locations, round trips through every writer, no-panic property tests, and the real data.

mod atomic;
mod data;
mod export;
mod fuzz;
mod gltf;
mod htk;
mod interop;
mod json;
mod npy;
mod obj;
mod textgrid;

use std::path::PathBuf;

use triseme_formats::{FormatError, FormatErrorKind};

/// The workspace root (two levels above this crate).
pub fn workspace_root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// The bundled 42-utterance subset, always present.
pub fn fixture_dir() -> PathBuf {
    workspace_root().join("fixtures/grid-s1")
}

/// The full shared GRID folder, when this machine has it: `$TRISEME_GRID_DIR`, else
/// `<workspace>/../shared/data/grid-s1`.
pub fn shared_grid_dir() -> Option<PathBuf> {
    let dir = std::env::var_os("TRISEME_GRID_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| workspace_root().join("../shared/data/grid-s1"));
    dir.join("manifest.tsv").is_file().then_some(dir)
}

/// Asserts that `result` failed at `line` with a kind matching `pred`, and returns the error.
#[track_caller]
pub fn expect_err<T: std::fmt::Debug>(
    result: Result<T, FormatError>,
    line: Option<usize>,
    pred: impl Fn(&FormatErrorKind) -> bool,
) -> FormatError {
    let e = result.expect_err("expected an error");
    assert!(pred(&e.kind), "unexpected error kind: {e} ({:?})", e.kind);
    assert_eq!(e.line, line, "wrong line in: {e}");
    e
}

/// Encodes `text` as UTF-16 with a byte-order mark.
pub fn utf16(text: &str, big_endian: bool) -> Vec<u8> {
    let bom: [u8; 2] = if big_endian { [0xFE, 0xFF] } else { [0xFF, 0xFE] };
    bom.into_iter()
        .chain(text.encode_utf16().flat_map(|u| if big_endian { u.to_be_bytes() } else { u.to_le_bytes() }))
        .collect()
}
