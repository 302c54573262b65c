//! The crate's error type.

/// Everything that can go wrong when fitting or applying a PCA.
///
/// Rows are 0-based indices into the sequence of rows handed to the call (before any
/// subsampling); columns are 0-based indices into a row.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum PcaError {
    /// A parameter is out of its valid range.
    #[error("invalid parameter: {field} = {value}, {expected}")]
    InvalidParams {
        /// The parameter's name.
        field: &'static str,
        /// The offending value, formatted.
        value: String,
        /// What a valid value looks like.
        expected: &'static str,
    },
    /// The subsample has fewer than two rows, so no variance can be estimated.
    #[error("{samples} samples (every {every}-th of {rows} rows), at least 2 are needed")]
    TooFewSamples {
        /// Rows in the subsample.
        samples: usize,
        /// Rows offered.
        rows: usize,
        /// The subsampling step.
        every: usize,
    },
    /// Rows with no columns.
    #[error("row 0 has no columns")]
    EmptyDimension,
    /// A row's length differs from the model's (or the first row's) dimension.
    #[error("row {row} has {actual} values, expected {expected}")]
    DimensionMismatch {
        /// The row's index.
        row: usize,
        /// The expected dimension.
        expected: usize,
        /// The row's length.
        actual: usize,
    },
    /// A NaN or infinite value in data handed to a fit or a projection.
    #[error("row {row}, column {column}: non-finite value {value}")]
    NonFinite {
        /// The row's index.
        row: usize,
        /// The column's index.
        column: usize,
        /// The value.
        value: f64,
    },
    /// Every sample of the fit is the same vector: there is no direction of variance.
    #[error("all {samples} samples are identical, there is no variance to model")]
    NoVariance {
        /// Rows in the subsample.
        samples: usize,
    },
    /// The SVD did not converge.
    #[error("the SVD of the {samples}×{dim} centred sample matrix did not converge")]
    Svd {
        /// Rows of the sample matrix.
        samples: usize,
        /// Its columns.
        dim: usize,
    },
    /// Stored model parts that do not form a valid model (e.g. a corrupted bundle).
    #[error("invalid PCA model: {reason}")]
    InvalidModel {
        /// What is wrong.
        reason: String,
    },
}
