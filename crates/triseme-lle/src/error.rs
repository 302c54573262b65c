//! The crate's error type.

/// What can go wrong in thinning, LLE fitting or placement.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum LleError {
    /// A parameter is outside its valid range.
    #[error("LLE parameter {name} = {value} is invalid ({expected})")]
    InvalidParameter {
        /// Parameter name.
        name: &'static str,
        /// The offending value.
        value: f64,
        /// What it must satisfy.
        expected: &'static str,
    },
    /// The input has too few points for the requested neighbourhood or dimension.
    #[error("LLE needs more than {needed} points (neighbors + 1 and dim + 1), got {got}")]
    TooFewPoints {
        /// Minimum number of points minus one.
        needed: usize,
        /// Number of points given.
        got: usize,
    },
    /// The points have no columns, or more than the k-d tree supports.
    #[error("points have {dim} columns; LLE supports 1 to {max}")]
    UnsupportedDimension {
        /// Number of columns given.
        dim: usize,
        /// Largest supported number of columns.
        max: usize,
    },
    /// A coordinate is NaN or infinite.
    #[error("point {row} column {col} is not finite ({value})")]
    NonFinite {
        /// Row of the offending value.
        row: usize,
        /// Column of the offending value.
        col: usize,
        /// The value.
        value: f64,
    },
    /// A point placed out of sample has the wrong length.
    #[error("point has {got} coordinates, the embedding was fitted on {expected}")]
    WrongLength {
        /// Expected length.
        expected: usize,
        /// Length given.
        got: usize,
    },
    /// A point has at least `neighbors` exact duplicates, so its neighbourhood is degenerate.
    #[error(
        "point {row} has all of its {neighbors} nearest neighbours at distance 0 (exact duplicates); thin the data first"
    )]
    Duplicates {
        /// Row of the point.
        row: usize,
        /// Number of neighbours.
        neighbors: usize,
    },
    /// The k-nearest-neighbour graph falls apart into several pieces.
    #[error(
        "the {neighbors}-nearest-neighbour graph has {components} connected components (the one of point {example_row} has {example_size} points); LLE of a disconnected graph is meaningless: increase neighbors or thin the data"
    )]
    Disconnected {
        /// Neighbourhood size.
        neighbors: usize,
        /// Number of components.
        components: usize,
        /// A point of the smallest component.
        example_row: usize,
        /// Size of the smallest component.
        example_size: usize,
    },
    /// A numerical step failed (factorization, local weights, non-finite values).
    #[error("LLE numerical failure in {stage}: {detail}")]
    Numerical {
        /// Which step failed.
        stage: &'static str,
        /// What was observed.
        detail: String,
    },
    /// The eigen-solver did not reach the tolerance.
    #[error(
        "LLE eigen-solver did not converge after {iterations} iterations (largest relative residual {residual:e}, tolerance {tol:e})"
    )]
    NoConvergence {
        /// Iterations performed.
        iterations: usize,
        /// Largest relative residual of the wanted eigenpairs.
        residual: f64,
        /// Requested tolerance.
        tol: f64,
    },
    /// A solve produced vectors that fail the orthonormality or residual check.
    #[error("LLE eigen-solver result failed verification: {detail}")]
    Verification {
        /// What failed.
        detail: String,
    },
}
