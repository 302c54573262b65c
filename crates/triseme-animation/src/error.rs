//! The crate's error type.

/// Why an animation could not be composed, filtered, decorated with expressions or
/// reconstructed. Indices are 0-based.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum AnimationError {
    /// A numeric parameter is outside its documented range.
    #[error("{name} = {value} is invalid: expected {expected}")]
    InvalidParameter {
        /// The parameter's name, e.g. `fps`.
        name: &'static str,
        /// The offending value.
        value: f64,
        /// The accepted range, in words.
        expected: &'static str,
    },
    /// The number of phone choices differs from the number of target phones.
    #[error("the alignment has {phones} phones but {choices} phone choices were given")]
    ChoiceCount {
        /// Number of phones in the target alignment.
        phones: usize,
        /// Number of choices given.
        choices: usize,
    },
    /// A source track has no frames.
    #[error("phone {phone}: the source track has no frames")]
    EmptyTrack {
        /// Target phone index.
        phone: usize,
    },
    /// A source track's frames have another width than the composition's.
    #[error("phone {phone}: the source track has {actual} coefficients per frame, expected {expected}")]
    TrackDimension {
        /// Target phone index.
        phone: usize,
        /// The composition's number of coefficients.
        expected: usize,
        /// The track's number of coefficients.
        actual: usize,
    },
    /// A source track's frame rate or time origin is not usable.
    #[error("phone {phone}: source track {name} = {value} is invalid: expected {expected}")]
    InvalidTrack {
        /// Target phone index.
        phone: usize,
        /// `fps` or `origin`.
        name: &'static str,
        /// The offending value.
        value: f64,
        /// The accepted range, in words.
        expected: &'static str,
    },
    /// A source time is NaN or infinite.
    #[error("phone {phone}: source time {name} = {value} is not finite")]
    NonFiniteSourceTime {
        /// Target phone index.
        phone: usize,
        /// `prev_start`, `centre_start` or `centre_end`.
        name: &'static str,
        /// The offending value.
        value: f64,
    },
    /// The source times of a triphone are not in order (a negative source span).
    #[error(
        "phone {phone}: source times prev_start {prev_start} <= centre_start {centre_start} <= centre_end {centre_end} do not hold"
    )]
    SourceOrder {
        /// Target phone index.
        phone: usize,
        /// Start of the triphone's left-context phone.
        prev_start: f64,
        /// Start of the triphone's centre phone.
        centre_start: f64,
        /// End of the triphone's centre phone.
        centre_end: f64,
    },
    /// A source time lies outside the recorded track (beyond [`crate::SOURCE_TIME_TOLERANCE`]).
    #[error(
        "phone {phone}: source time {name} = {value} lies outside the track, which covers [{track_start}, {track_end}]"
    )]
    SourceOutOfRange {
        /// Target phone index.
        phone: usize,
        /// `prev_start`, `centre_start` or `centre_end`.
        name: &'static str,
        /// The offending value.
        value: f64,
        /// Start of the track's first frame.
        track_start: f64,
        /// End of the track's last frame.
        track_end: f64,
    },
    /// The output would have more frames than [`crate::MAX_FRAMES`].
    #[error("{frames} output frames ({duration} s at {fps} fps) exceed the limit of {limit}")]
    TooManyFrames {
        /// The number of frames asked for.
        frames: f64,
        /// Duration in seconds.
        duration: f64,
        /// Frames per second.
        fps: f64,
        /// [`crate::MAX_FRAMES`].
        limit: usize,
    },
    /// The composed curve is NaN or infinite at an output frame: a source track holds NaN
    /// (e.g. an unfilled missing frame) or infinite values near the source times of `phone`.
    #[error(
        "composed coefficients: output frame {frame} (phone {phone}), column {column} is {value}; the source track of phone {phone} or {next} holds non-finite values there"
    )]
    NonFiniteComposed {
        /// Output frame index.
        frame: usize,
        /// The target phone containing that frame.
        phone: usize,
        /// The phone whose left-context part is blended in (`phone + 1`, or `phone` for the last).
        next: usize,
        /// Column (coefficient) index.
        column: usize,
        /// The offending value.
        value: f64,
    },
    /// A computed or given value is NaN or infinite (numerical failure or bad input data).
    #[error("{what}: frame {frame}, column {column} is {value}, expected a finite number")]
    NonFinite {
        /// What holds the value, e.g. `composed coefficients`.
        what: &'static str,
        /// Row / frame index.
        frame: usize,
        /// Column index within the frame.
        column: usize,
        /// The offending value.
        value: f64,
    },
    /// An expression's name is empty or has characters outside `[A-Za-z0-9_-]`.
    #[error("expression name {name:?} is invalid: expected 1 or more of A-Z a-z 0-9 _ -")]
    ExpressionName {
        /// The offending name.
        name: String,
    },
    /// Two expressions in a library share a name.
    #[error("expression {name:?} is defined twice (entries {first} and {second})")]
    DuplicateExpression {
        /// The repeated name.
        name: String,
        /// Index of the first definition.
        first: usize,
        /// Index of the second definition.
        second: usize,
    },
    /// An expression's deformation has another length than a frame.
    #[error("expression {name:?} has {actual} values, but a frame has {expected}")]
    ExpressionLength {
        /// The expression's name.
        name: String,
        /// Values per frame.
        expected: usize,
        /// Values in the expression.
        actual: usize,
    },
    /// An expression's deformation holds NaN or an infinity.
    #[error("expression {name:?}: value {index} is {value}, expected a finite number")]
    NonFiniteExpression {
        /// The expression's name.
        name: String,
        /// 0-based index in the deformation vector.
        index: usize,
        /// The offending value.
        value: f64,
    },
    /// An expression use names an expression that is not in the library.
    #[error("expression use {index}: unknown expression {name:?} (known: {known})")]
    UnknownExpression {
        /// Index of the use.
        index: usize,
        /// The name asked for.
        name: String,
        /// The library's names, comma separated (or a note that it is empty).
        known: String,
    },
    /// An expression use has a non-finite intensity or time.
    #[error("expression use {index} ({name}): {field} = {value} is not finite")]
    NonFiniteUse {
        /// Index of the use.
        index: usize,
        /// Its expression's name.
        name: String,
        /// `intensity`, `start` or `end`.
        field: &'static str,
        /// The offending value.
        value: f64,
    },
    /// An expression use whose end is not after its start.
    #[error("expression use {index} ({name}): end {end} is not after start {start}")]
    ExpressionSpan {
        /// Index of the use.
        index: usize,
        /// Its expression's name.
        name: String,
        /// Start time in seconds.
        start: f64,
        /// End time in seconds.
        end: f64,
    },
    /// A marked corpus segment reaches beyond its sequence.
    #[error("marked segment {segment}: frames {first}..{end} are not within the sequence's {frames} frames")]
    SegmentRange {
        /// Index of the segment.
        segment: usize,
        /// First frame of the segment.
        first: usize,
        /// One past its last frame.
        end: usize,
        /// Frames in the sequence.
        frames: usize,
    },
    /// Marked segments or a reference whose frame layouts disagree.
    #[error("{what} has {actual} values per frame, expected {expected}")]
    FrameLength {
        /// What disagrees, e.g. `marked segment 2`.
        what: String,
        /// Expected values per frame.
        expected: usize,
        /// Actual values per frame.
        actual: usize,
    },
    /// The marked segments hold no frame without missing values.
    #[error(
        "expression {name:?}: the marked segments hold no complete frame ({skipped} frames with NaN skipped)"
    )]
    NoMarkedFrames {
        /// The expression's name.
        name: String,
        /// Frames skipped because they held NaN.
        skipped: usize,
    },
    /// A region point index is not a point of the face.
    #[error("region entry {entry}: point {point} is not below the face's {points} points")]
    RegionPoint {
        /// Position in the region list.
        entry: usize,
        /// The offending point index.
        point: usize,
        /// Points in the face.
        points: usize,
    },
    /// A region lists a point twice.
    #[error("region lists point {point} twice (entries {first} and {second})")]
    DuplicateRegionPoint {
        /// The repeated point.
        point: usize,
        /// First entry.
        first: usize,
        /// Second entry.
        second: usize,
    },
    /// The mean face's length is not a multiple of 3 or is zero.
    #[error("the mean face has {len} values, expected a positive multiple of 3")]
    MeanFaceLength {
        /// Its length.
        len: usize,
    },
    /// The basis returned a region vector of the wrong length.
    #[error(
        "frame {frame}: the basis reconstructed {actual} values, expected {expected} (3 per region point)"
    )]
    BasisOutput {
        /// Frame index.
        frame: usize,
        /// `3 · region points`.
        expected: usize,
        /// What the basis returned.
        actual: usize,
    },
    /// The linear basis refused a frame's coefficients (its own error, as text: this enum is
    /// `Clone + PartialEq`).
    #[error("frame {frame}: the linear basis cannot reconstruct it: {reason}")]
    Basis {
        /// Frame index.
        frame: usize,
        /// The basis's error message.
        reason: String,
    },
}
