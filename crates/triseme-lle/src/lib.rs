//! Thinning and Locally Linear Embedding for triseme (paper §3).
//!
//! This crate owns: the paper's thinning of redundant samples with its decay curve and an
//! automatic threshold at the knee ([`thinning`]), k-nearest neighbours on kiddo's k-d tree,
//! scikit-learn-compatible regularised local weights, the bottom eigenvectors of the sparse
//! `M = (I − W)ᵀ(I − W)`, and out-of-sample placement of any point. It knows nothing about
//! phonemes: points in, coordinates out.
//!
//! Design choice: `M` is never dense. Its bottom eigenvectors come from LOBPCG preconditioned
//! by the exact sparse Cholesky factor of `M + τI` (shift-and-invert), chosen when the symbolic
//! analysis says the factor fits the budget; above it, the exact LLE of a subset with every
//! other point placed out of sample, an approximation that is reported as such (see
//! [`EigenSolver`] and `docs/lle.md`). Every solve is verified (orthonormality, residuals,
//! orthogonality to the constant vector) and a failure is an [`LleError`], never a silent
//! result. Parameters are validated once ([`LleParams::validate`] → [`Lle`]) before any fit.
//! Setting `TRISEME_LLE_TRACE=1` prints factor sizes, timings and LOBPCG residuals to stderr.

pub mod compare;
mod eigen;
mod error;
mod kept_tree;
mod knn;
mod model;
mod sparse;
pub mod stages;
mod subset;
pub mod thinning;
mod weights;

pub use error::LleError;
pub use knn::{KnnIndex, MAX_DIM};
pub use model::{EigenSolver, FitReport, Lle, LleEmbedding, LleParams, SolverUsed};
pub use thinning::{DecayCurve, Knee, Thinner, Thinning, decay_curve, default_thresholds, knee, thin};
