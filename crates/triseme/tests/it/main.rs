//! Integration tests of the triseme facade.

mod bad_input;
mod bundle;
mod characters;
mod figures;
mod holdout;
mod interop;
mod planted;
mod reliability;
mod source;
mod stream;
mod synth;

use std::path::{Path, PathBuf};

/// The workspace root.
pub fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// The bundled GRID subset.
pub fn fixture_corpus() -> PathBuf {
    root().join("fixtures/grid-s1")
}
