//! Linear shape models: principal component analysis fitted on a subsample of frames, with
//! streaming projection and reconstruction (paper §2: "a PCA on the set of every 100th shape
//! vector … we use the 50 coefficients"; §3: nine lip points, 27-D, reduced to 8).
//!
//! What it owns: [`Pca`] (mean, orthonormal components, explained variance and its ratio),
//! [`PcaParams`] (components `k`, subsampling step `m`), and the [`triseme_core::LinearBasis`]
//! implementation. The same type serves the region model (3·211-D → 50) and the lip model
//! (27-D → 8).
//!
//! Design choices:
//! * **Fit small, project everything.** Only the subsample is materialised for the SVD;
//!   [`Pca::project_all`] takes frames one at a time from an iterator and keeps a fixed-size
//!   chunk, so projecting a corpus costs `O(k·dim + T·k)` memory, never a dense `T × dim`.
//! * **Stable bytes.** faer's SVD runs sequentially, and each component's largest-magnitude
//!   entry is made positive, so the same input gives the same model bit for bit.
//!
//! This crate knows nothing about phonemes, landmarks or regions: it sees plain vectors.

mod error;
mod pca;

pub use error::PcaError;
pub use pca::{CHUNK, Pca, PcaParams, PcaParts};
