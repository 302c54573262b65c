//! The paper's nonlinear viseme model (§4): viseme samples in LLE space are described by how
//! far each phoneme's cluster spreads along the four branches of the star-shaped manifold,
//! quantised to quartets (Table 1).
//!
//! Design choice: the model is two small, separately testable steps — [`StarAxes::fit`] finds
//! the star (centre, branches, extremities) in *all* embedded points, and [`StarCoder`]
//! (a [`triseme_core::VisemeCoder`]) turns per-phoneme samples into quartets with eq. (1)–(2).
//! Every place where the paper is vague is a documented, parameterised decision:
//! the centre (density mode by mean shift), branch detection (spherical k-means on outer
//! directions, keep the 4 most populated of 5), the down-weighting of multi-axis clusters
//! ([`Weighting`]), and the axis order ([`AxisOrder`]). This crate knows nothing about
//! triphones, frames or files.

mod coder;
mod knn;
mod star;

pub use coder::{AxisOrder, AxisSpread, Coding, StarCoder, Weighting};
pub use star::{Branch, BranchStrategy, Projection, ShellMetric, StarAxes, StarParams};
use triseme_core::Phoneme;

/// Why a viseme model could not be built.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum VisemeModelError {
    /// A parameter is out of range.
    #[error("invalid viseme-model parameter {name} = {value}")]
    InvalidParameter {
        /// Parameter name.
        name: &'static str,
        /// Offending value (with the reason).
        value: String,
    },
    /// Too few embedded points to find a star.
    #[error("{found} embedded points are too few to find the star's branches (need at least {needed})")]
    TooFewPoints {
        /// Points given.
        found: usize,
        /// Points needed.
        needed: usize,
    },
    /// An embedded point has a NaN or infinite coordinate.
    #[error("embedded point {row} has a non-finite coordinate")]
    NonFinite {
        /// Row index.
        row: usize,
    },
    /// A viseme sample has a NaN or infinite coordinate.
    #[error("viseme sample {row} of {phoneme} has a non-finite coordinate")]
    NonFiniteSample {
        /// Its phoneme.
        phoneme: Phoneme,
        /// Row index within that phoneme's samples.
        row: usize,
    },
    /// Samples of a different dimension than the star.
    #[error("viseme samples of {phoneme} have {found} coordinates, the star has {expected}")]
    DimensionMismatch {
        /// Its phoneme.
        phoneme: Phoneme,
        /// The star's dimension.
        expected: usize,
        /// The samples' dimension.
        found: usize,
    },
    /// The points do not form a star with enough branches.
    #[error("the embedded points do not form a star: {reason}")]
    NoStar {
        /// What was missing.
        reason: String,
    },
    /// No phoneme has any sample.
    #[error("no phoneme has a viseme sample")]
    NoSamples,
}
