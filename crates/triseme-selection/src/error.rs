//! The crate's error type.

use triseme_core::Phoneme;

/// Why a triphone database, a cost table or a lattice search could not be built or run.
///
/// Indices are 0-based. Utterances are named by their id, frames by their index in that
/// utterance's trajectory, slots by their position in the target sequence.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum SelectionError {
    /// The coefficient dimension `k` is 0.
    #[error("coefficient dimension must be at least 1, got {dim}")]
    ZeroDimension {
        /// The offending dimension.
        dim: usize,
    },
    /// An utterance's frame rate is not a positive finite number.
    #[error("utterance {utterance:?}: frame rate {fps} is not a positive finite number")]
    InvalidFps {
        /// Utterance id.
        utterance: String,
        /// The offending frame rate.
        fps: f64,
    },
    /// An utterance has no frames.
    #[error("utterance {utterance:?} has no frames")]
    NoFrames {
        /// Utterance id.
        utterance: String,
    },
    /// The coefficient data does not have the shape `frames × dim`.
    #[error(
        "utterance {utterance:?}: {frames} frames of {dim} coefficients need {expected} values, got {actual}"
    )]
    CoefficientShape {
        /// Utterance id.
        utterance: String,
        /// Number of frames given.
        frames: usize,
        /// Coefficients per frame given.
        dim: usize,
        /// `frames * dim`.
        expected: usize,
        /// Number of values given.
        actual: usize,
    },
    /// An utterance's dimension differs from the database's.
    #[error("utterance {utterance:?} has {actual} coefficients per frame, the database has {expected}")]
    DimensionMismatch {
        /// Utterance id.
        utterance: String,
        /// The database's dimension.
        expected: usize,
        /// The utterance's dimension.
        actual: usize,
    },
    /// A coefficient is NaN or infinite (for example a frame where no face was tracked).
    #[error(
        "utterance {utterance:?}: frame {frame}, coefficient {coefficient} is {value}, expected a finite number"
    )]
    NonFiniteCoefficient {
        /// Utterance id.
        utterance: String,
        /// Frame index.
        frame: usize,
        /// Coefficient index within the frame.
        coefficient: usize,
        /// The offending value.
        value: f64,
    },
    /// A coefficient does not fit in the `f32` storage.
    #[error(
        "utterance {utterance:?}: frame {frame}, coefficient {coefficient} = {value} overflows f32 storage"
    )]
    CoefficientOverflow {
        /// Utterance id.
        utterance: String,
        /// Frame index.
        frame: usize,
        /// Coefficient index within the frame.
        coefficient: usize,
        /// The offending value.
        value: f64,
    },
    /// The alignment runs more than one frame past the end of the trajectory.
    #[error(
        "utterance {utterance:?}: alignment ends at {alignment_end} s, more than one frame after the trajectory ends at {trajectory_end} s"
    )]
    AlignmentBeyondTrajectory {
        /// Utterance id.
        utterance: String,
        /// End of the alignment in seconds.
        alignment_end: f64,
        /// `frames / fps` in seconds.
        trajectory_end: f64,
    },
    /// Two utterances share an id.
    #[error("utterance id {utterance:?} appears twice (at positions {first} and {second})")]
    DuplicateUtterance {
        /// The repeated id.
        utterance: String,
        /// Position of its first occurrence.
        first: usize,
        /// Position of its second occurrence.
        second: usize,
    },
    /// The database would hold more than `u32::MAX` entries or frames.
    #[error("database too large: {what} = {count} exceeds {max}")]
    TooLarge {
        /// What overflowed.
        what: &'static str,
        /// Its count.
        count: usize,
        /// The largest supported count.
        max: usize,
    },
    /// A substitution rule returned a cost that is negative, NaN or infinite.
    #[error("substitution rule: cost of {candidate} for {desired} is {value}, expected a finite number >= 0")]
    InvalidRuleCost {
        /// The desired phoneme.
        desired: Phoneme,
        /// The candidate phoneme.
        candidate: Phoneme,
        /// The offending value.
        value: f64,
    },
    /// A substitution rule returned a triphone cost that is negative, NaN or infinite.
    #[error(
        "substitution rule: cost of triphone {candidate} for {desired} is {value}, expected a finite number >= 0"
    )]
    InvalidTriphoneCost {
        /// The desired triphone, formatted.
        desired: String,
        /// The candidate triphone, formatted.
        candidate: String,
        /// The offending value.
        value: f64,
    },
    /// A cost table was built for a database with another phoneme inventory.
    #[error(
        "cost table covers {table} database phonemes, this database has {database} (built for another database)"
    )]
    CostTableMismatch {
        /// Phonemes the table covers.
        table: usize,
        /// Phonemes the database has.
        database: usize,
    },
    /// A numeric parameter is outside its documented range.
    #[error("{name} = {value} is invalid: expected {expected}")]
    InvalidParameter {
        /// The parameter's name.
        name: &'static str,
        /// The offending value.
        value: f64,
        /// The accepted range, in words.
        expected: &'static str,
    },
    /// A lattice slot has no candidates.
    #[error("lattice slot {slot} has no candidates")]
    EmptySlot {
        /// The slot.
        slot: usize,
    },
    /// A candidate's substitution cost θ is NaN or infinite.
    #[error("lattice slot {slot}, candidate {candidate}: substitution cost {value} is not finite")]
    NonFiniteTheta {
        /// The slot.
        slot: usize,
        /// The candidate's index in its slot.
        candidate: usize,
        /// The offending value.
        value: f64,
    },
    /// The concatenation cost returned NaN or an infinity (a numerical failure).
    #[error(
        "concatenation cost from slot {slot} candidate {from} to slot {} candidate {to} is {value}, expected a finite number", slot + 1
    )]
    NonFiniteConcatenation {
        /// The earlier slot.
        slot: usize,
        /// Candidate index in `slot`.
        from: usize,
        /// Candidate index in `slot + 1`.
        to: usize,
        /// The offending value.
        value: f64,
    },
    /// The concatenation cost declared a range that is negative, NaN or infinite.
    #[error("concatenation cost declares range {value}, expected a finite number >= 0")]
    InvalidRange {
        /// The declared range.
        value: f64,
    },
    /// The concatenation cost returned values further apart than its declared range, so pruning
    /// would not be exact.
    #[error(
        "concatenation cost declares range {range} but returned values from {min} to {max} (at slot {slot}); pruning would not be exact"
    )]
    RangeExceeded {
        /// The declared range.
        range: f64,
        /// Smallest value seen.
        min: f64,
        /// Largest value seen.
        max: f64,
        /// The slot where the violation was noticed.
        slot: usize,
    },
    /// A custom unit selector failed.
    #[error("unit selector: {message}")]
    UnitSelector {
        /// Its error message.
        message: String,
    },
    /// A custom unit selector's choice does not fit the lattice (one index per slot, each
    /// below its slot's candidate count).
    #[error(
        "unit selector chose {choice} in slot {slot}, which has {candidates} candidates (of {slots} slots, {chosen} choices)"
    )]
    InvalidChoice {
        /// The first slot whose choice is wrong (or the first missing/extra one).
        slot: usize,
        /// The chosen index (`usize::MAX`: none).
        choice: usize,
        /// Candidates in that slot (0 beyond the last slot).
        candidates: usize,
        /// Slots in the lattice.
        slots: usize,
        /// Choices returned.
        chosen: usize,
    },
    /// A path cost overflowed to infinity.
    #[error("path cost overflows at slot {slot} ({value})")]
    CostOverflow {
        /// The slot.
        slot: usize,
        /// The non-finite value.
        value: f64,
    },
}
