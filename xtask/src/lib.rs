//! Project automation behind `cargo xtask`: golden files (`reproduce-table2`) and the bundled
//! datasets under `fixtures/` (`build-dataset`, with `fixtures/MANIFEST.sha256`).
//!
//! Design choice: the binary (`src/main.rs`) is only a dispatcher over one module per
//! subcommand; the logic lives in this library as plain functions that return what they found
//! (a diff, a list of problems) so tests call them directly instead of spawning cargo. Few
//! dependencies (anyhow, sha2, triseme-taxonomy) keep `cargo xtask` quick to compile.

pub mod adversarial;
pub mod args;
pub mod bench;
pub mod bench_corpus;
pub mod bench_live;
pub mod datasets;
pub mod diff;
pub mod experiment;
pub mod fsutil;
pub mod fuzz;
pub mod golden;
pub mod manifest;
pub mod permutation;
pub mod table2;
pub mod tune;

use std::path::{Path, PathBuf};

/// The workspace root (the parent of this crate's directory).
pub fn workspace_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("xtask lives one level below the workspace root")
        .to_owned()
}

/// `path` relative to `root` with `/` separators when it lies inside `root`, else as given.
pub fn display_relative(root: &Path, path: &Path) -> String {
    match path.strip_prefix(root) {
        Ok(rel) => rel.components().map(|c| c.as_os_str().to_string_lossy()).collect::<Vec<_>>().join("/"),
        Err(_) => path.display().to_string(),
    }
}
