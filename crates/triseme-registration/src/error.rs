//! The crate's error type.

/// Everything that can go wrong when fitting a reference or registering a sequence.
///
/// Messages name the sequence (its caller-given name, or `sequence <i>` with a 0-based index
/// into the corpus), the frame and the offending value.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum RegistrationError {
    /// The stable set has fewer than three landmarks (a similarity needs at least three).
    #[error("the stable set has {count} landmarks, at least 3 are needed")]
    TooFewStablePoints {
        /// Number of stable landmarks given.
        count: usize,
    },
    /// A landmark index is not below the point count.
    #[error("region {region}: landmark index {index} is out of range for {points} points")]
    IndexOutOfRange {
        /// Name of the index set (`stable`, `lips`, ...).
        region: String,
        /// The offending index.
        index: usize,
        /// Points per frame.
        points: usize,
    },
    /// A landmark index appears twice in one index set.
    #[error("region {region}: landmark index {index} appears more than once")]
    DuplicateIndex {
        /// Name of the index set.
        region: String,
        /// The repeated index.
        index: usize,
    },
    /// No region has this name.
    #[error("unknown region {name:?}, expected one of stable, lips9, lips, lower_face")]
    UnknownRegion {
        /// The name that was asked for.
        name: String,
    },
    /// A configuration value is out of its valid range.
    #[error("invalid configuration: {field} = {value}, {expected}")]
    InvalidConfig {
        /// The field's name.
        field: &'static str,
        /// The offending value, formatted.
        value: String,
        /// What a valid value looks like.
        expected: &'static str,
    },
    /// A sequence's point count differs from the reference's.
    #[error("{sequence}: frames have {actual} points, expected {expected}")]
    PointCount {
        /// The sequence's name.
        sequence: String,
        /// The reference's point count.
        expected: usize,
        /// The sequence's point count.
        actual: usize,
    },
    /// A sequence with no frame that has all coordinates finite.
    #[error(
        "{sequence}: none of its {frames} frames is valid (every frame has a NaN or infinite coordinate, or implausible coordinates far outside the face)"
    )]
    NoValidFrame {
        /// The sequence's name.
        sequence: String,
        /// Its number of frames.
        frames: usize,
    },
    /// The corpus holds no valid frame at all, so no reference can be fitted.
    #[error("the corpus has no valid frame ({sequences} sequences)")]
    EmptyCorpus {
        /// Number of sequences seen.
        sequences: usize,
    },
    /// The stable landmarks of a frame are (nearly) collinear or coincident, so the rotation is
    /// not determined.
    #[error(
        "{sequence}: frame {frame}: the stable landmarks are degenerate (singular values {singular_values:?})"
    )]
    Degenerate {
        /// The sequence's name (`reference` for the fitted reference itself).
        sequence: String,
        /// The frame index (0 for the reference).
        frame: usize,
        /// Singular values of the cross-covariance, largest first.
        singular_values: [f64; 3],
    },
    /// A frame handed to the inverse map has the wrong length.
    #[error("frame has {actual} values, expected {expected} (3 per point)")]
    FrameLength {
        /// 3 × the reference's point count.
        expected: usize,
        /// The frame's length.
        actual: usize,
    },
}
