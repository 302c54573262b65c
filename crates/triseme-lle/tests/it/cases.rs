//! The agreement data sets: each is a way to make the input points and the name of the
//! scikit-learn reference in `fixtures/reference/`. Adding a data set is one line here (and one
//! run of `make_lle_reference`).
#![allow(dead_code)]

use std::path::{Path, PathBuf};

use triseme_core::Matrix;
use triseme_synthetic::star::{self, StarConfig};

/// Where the input points of a case come from.
pub enum Input {
    /// The deterministic star set `StarConfig::new(n, seed)`.
    Star { n: usize, seed: u64 },
    /// An NPY file relative to the workspace root (e.g. the GRID lip vectors).
    Npy(&'static str),
}

/// One agreement case.
pub struct Case {
    /// Reference name: `fixtures/reference/<name>.npy` and `<name>.json`.
    pub name: &'static str,
    /// The input points.
    pub input: Input,
}

/// Every case the agreement test checks.
pub const CASES: &[Case] = &[
    Case { name: "lle-star-17000", input: Input::Star { n: 17_000, seed: 42 } },
    Case { name: "lle-grid-lips", input: Input::Npy("fixtures/reference/grid-lips-8d.npy") },
];

/// Where the references live: `fixtures/reference`, or `$TRISEME_REFERENCE_OUT` when set (so
/// `cargo xtask build-dataset --check` can regenerate them into a scratch directory).
pub fn reference_dir() -> PathBuf {
    std::env::var_os("TRISEME_REFERENCE_OUT")
        .map(PathBuf::from)
        .unwrap_or_else(|| workspace_root().join("fixtures/reference"))
}

/// The workspace root.
pub fn workspace_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

impl Case {
    /// The input points and the exact bytes of their f64 NPY encoding (whose SHA-256 the
    /// reference records).
    pub fn points(&self) -> (Matrix, Vec<u8>) {
        match self.input {
            Input::Star { n, seed } => {
                let m = star::points(&StarConfig::new(n, seed)).expect("star config");
                let bytes = crate::npy::f64_bytes(&m);
                (m, bytes)
            }
            Input::Npy(path) => {
                let bytes = std::fs::read(workspace_root().join(path)).expect("read input NPY");
                let m = crate::npy::parse(&bytes).expect("parse input NPY");
                (m, bytes)
            }
        }
    }

    /// Path of the reference embedding.
    pub fn reference_path(&self) -> PathBuf {
        reference_dir().join(format!("{}.npy", self.name))
    }

    /// Path of the reference's metadata (the script's JSON record).
    pub fn meta_path(&self) -> PathBuf {
        reference_dir().join(format!("{}.json", self.name))
    }
}
