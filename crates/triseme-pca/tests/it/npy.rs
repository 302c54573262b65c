//! Access to the GRID data for the tests and benchmarks: the bundled fixture, the shared dev
//! set when present, and NPY loading through `triseme-formats` (a dev-dependency only).

use std::path::{Path, PathBuf};

use triseme_core::LandmarkSeq;

/// Reads a `(T, P, 3)` NPY file with `triseme-formats`.
pub fn read_landmarks(path: &Path) -> LandmarkSeq {
    triseme_formats::read_npy_landmarks(path).unwrap_or_else(|e| panic!("{e}"))
}

/// The bundled 42-utterance fixture folder.
pub fn fixture_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fixtures/grid-s1")
}

/// The full GRID dev set: `$TRISEME_GRID_DIR`, else `<workspace>/../shared/data/grid-s1`.
pub fn shared_dir() -> Option<PathBuf> {
    let dir = match std::env::var_os("TRISEME_GRID_DIR") {
        Some(d) => PathBuf::from(d),
        None => Path::new(env!("CARGO_MANIFEST_DIR")).join("../../../shared/data/grid-s1"),
    };
    dir.join("manifest.tsv").is_file().then_some(dir)
}

/// Utterance ids of a GRID folder, in manifest order.
pub fn utterances(dir: &Path) -> Vec<String> {
    let manifest = std::fs::read_to_string(dir.join("manifest.tsv")).expect("manifest.tsv");
    manifest.lines().skip(1).filter_map(|l| l.split('\t').next()).map(str::to_owned).collect()
}

/// Loads one utterance of a GRID folder.
pub fn load(dir: &Path, utt: &str) -> LandmarkSeq {
    read_landmarks(&dir.join("utterances").join(format!("{utt}.npy")))
}
