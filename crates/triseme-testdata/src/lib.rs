//! Access to the GRID data for tests, benchmarks and examples: the bundled 42-utterance
//! fixture (`fixtures/grid-s1`), the full dev set when it is present (`$TRISEME_GRID_DIR`, else
//! `../shared/data/grid-s1` beside the workspace), and landmark loading through
//! `triseme-formats`.
//!
//! Only ever a dev-dependency: the stage crates' tests use it without giving the stages a
//! normal dependency on the formats crate (`.ci/check-layers` checks normal edges). Its
//! functions panic with the file's error, as test helpers should.

use std::path::{Path, PathBuf};

use triseme_core::LandmarkSeq;

/// The workspace root.
pub fn workspace_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// The bundled 42-utterance fixture folder.
pub fn fixture_dir() -> PathBuf {
    workspace_root().join("fixtures/grid-s1")
}

/// The full GRID dev set: `$TRISEME_GRID_DIR`, else `<workspace>/../shared/data/grid-s1`; `None`
/// when it has no `manifest.tsv` (a fresh clone without `../shared`).
pub fn shared_dir() -> Option<PathBuf> {
    let dir = match std::env::var_os("TRISEME_GRID_DIR") {
        Some(d) if !d.is_empty() => PathBuf::from(d),
        _ => workspace_root().join("../shared/data/grid-s1"),
    };
    dir.join("manifest.tsv").is_file().then_some(dir)
}

/// [`shared_dir`], or a panic naming what is missing. For the tests marked
/// `#[ignore = "needs the GRID dev set (../shared/data/grid-s1 or TRISEME_GRID_DIR)"]`: a plain
/// `cargo test` lists them as ignored with that reason, and when they are asked for
/// (`--include-ignored`, as CI does) without the data they fail instead of passing unrun.
pub fn require_shared_dir() -> PathBuf {
    shared_dir().unwrap_or_else(|| {
        panic!(
            "this test needs the GRID dev set: no manifest.tsv in $TRISEME_GRID_DIR or {}",
            workspace_root().join("../shared/data/grid-s1").display()
        )
    })
}

/// Utterance ids of a GRID folder, in manifest order.
pub fn utterances(dir: &Path) -> Vec<String> {
    let path = dir.join("manifest.tsv");
    let manifest = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    manifest.lines().skip(1).filter_map(|l| l.split('\t').next()).map(str::to_owned).collect()
}

/// Reads a `(T, P, 3)` NPY file.
pub fn read_landmarks(path: &Path) -> LandmarkSeq {
    triseme_formats::read_npy_landmarks(path).unwrap_or_else(|e| panic!("{e}"))
}

/// Loads one utterance of a GRID folder (`utterances/<utt>.npy`).
pub fn load(dir: &Path, utt: &str) -> LandmarkSeq {
    read_landmarks(&dir.join("utterances").join(format!("{utt}.npy")))
}
