//! The crate's single error type: where it happened ([`FormatError`]) and what ([`FormatErrorKind`]).

use std::fmt;
use std::path::Path;

use triseme_core::{AlignmentError, PhonemeError};

/// The origin used for data parsed from memory without a file name.
pub const MEMORY_ORIGIN: &str = "<memory>";

/// A failure to read or write a file, with its location.
///
/// Displayed as `origin:line: message` (for example
/// `data/bbaf2n.TextGrid:14: expected "xmax = <number>", found "xmax = abc"`), or `origin: message`
/// when there is no line (binary formats, I/O failures).
#[derive(Debug)]
#[non_exhaustive]
pub struct FormatError {
    /// The file path, or `<memory>` (or whatever name the caller of a `parse_*` function gave).
    pub origin: String,
    /// The 1-based line, for text formats, when the failure has one.
    pub line: Option<usize>,
    /// What went wrong.
    pub kind: FormatErrorKind,
}

impl FormatError {
    /// A new error at `origin`, optionally at a 1-based `line`.
    pub fn new(origin: impl Into<String>, line: Option<usize>, kind: FormatErrorKind) -> FormatError {
        FormatError { origin: origin.into(), line, kind }
    }

    /// An I/O failure on `path`.
    pub fn io(path: &Path, error: std::io::Error) -> FormatError {
        FormatError::new(path.display().to_string(), None, FormatErrorKind::Io(error))
    }

    /// The same error, attributed to another origin (e.g. a path instead of `<memory>`).
    pub fn with_origin(mut self, origin: impl Into<String>) -> FormatError {
        self.origin = origin.into();
        self
    }
}

impl fmt::Display for FormatError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.line {
            Some(line) => write!(f, "{}:{}: {}", self.origin, line, self.kind),
            None => write!(f, "{}: {}", self.origin, self.kind),
        }
    }
}

impl std::error::Error for FormatError {}

/// An I/O failure without a known origin (`<memory>`); relabel it with
/// [`FormatError::with_origin`]. This lets [`atomic::try_write_with`](crate::atomic::try_write_with)
/// run writers that fail with a `FormatError`.
impl From<std::io::Error> for FormatError {
    fn from(e: std::io::Error) -> FormatError {
        FormatError::new(MEMORY_ORIGIN, None, FormatErrorKind::Io(e))
    }
}

/// What went wrong. The wrapped errors are shown in the message rather than chained as a
/// `source()`, so a report prints each cause once.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum FormatErrorKind {
    /// Reading or writing the file failed.
    #[error("I/O error: {0}")]
    Io(std::io::Error),
    /// The bytes are not valid text in the detected encoding.
    #[error("invalid {encoding} at byte {byte_offset}: {detail}")]
    Encoding {
        /// `UTF-8`, `UTF-16LE` or `UTF-16BE`.
        encoding: &'static str,
        /// Offset of the offending byte from the start of the file.
        byte_offset: usize,
        /// What is wrong there.
        detail: String,
    },
    /// A value or keyword other than the one the format requires.
    #[error("expected {expected}, found {found:?}")]
    Expected {
        /// What the format requires at this point, e.g. `"xmax = <number>"`.
        expected: String,
        /// The offending text (usually the whole line, trimmed).
        found: String,
    },
    /// The input ended before the format was complete.
    #[error("unexpected end of file, expected {expected}")]
    UnexpectedEof {
        /// What the format still requires.
        expected: String,
    },
    /// Content after the end of the data the header described.
    #[error("unexpected content after the end of the data: {found:?}")]
    TrailingContent {
        /// The offending text.
        found: String,
    },
    /// A variant of the format that this crate does not read, e.g. a binary TextGrid.
    #[error("unsupported format: {detail}")]
    Unsupported {
        /// What was found and why it is not read.
        detail: String,
    },
    /// A number that must be finite is NaN or infinite.
    #[error("{what} is not finite: {value}")]
    NonFinite {
        /// Which value, e.g. `interval 3 xmin`.
        what: String,
        /// The value.
        value: f64,
    },
    /// A time that must not be negative is.
    #[error("{what} is negative: {value}")]
    Negative {
        /// Which value.
        what: String,
        /// The value.
        value: f64,
    },
    /// A span whose end is not after its start.
    #[error("{what}: end {end} is not after start {start}")]
    EmptySpan {
        /// Which span, e.g. `tier "phones" interval 3`.
        what: String,
        /// Its start.
        start: f64,
        /// Its end.
        end: f64,
    },
    /// A span or point that starts before the previous one ends.
    #[error(
        "{what} starts at {start}, before the previous one ends at {previous_end} (overlapping or unsorted)"
    )]
    Unsorted {
        /// Which span or point.
        what: String,
        /// Its start (or time, for a point).
        start: f64,
        /// End of the previous span (or time of the previous point).
        previous_end: f64,
    },
    /// A span or point outside the range of its container.
    #[error("{what} [{start}, {end}] lies outside [{min}, {max}]")]
    OutOfBounds {
        /// Which span or point.
        what: String,
        /// Its start.
        start: f64,
        /// Its end (equal to `start` for a point).
        end: f64,
        /// The container's start.
        min: f64,
        /// The container's end.
        max: f64,
    },
    /// A declared count (`size = 5`) differs from what the file holds.
    #[error("{what}: declared {declared}, found {found}")]
    CountMismatch {
        /// What is counted, e.g. `tier "phones" intervals`.
        what: String,
        /// The declared count.
        declared: usize,
        /// The count found.
        found: usize,
    },
    /// No tier with the requested name.
    #[error(
        "no tier named {name:?} (case-insensitive); tiers: {available:?} (a triseme corpus names its phone tier with `phone_tier` under [corpus] in triseme.toml)"
    )]
    MissingTier {
        /// The requested name.
        name: String,
        /// The names present.
        available: Vec<String>,
    },
    /// The tier exists but is of the wrong class.
    #[error("tier {name:?} is a {found}, expected an {expected}")]
    WrongTierClass {
        /// Tier name.
        name: String,
        /// The class required.
        expected: &'static str,
        /// The class found.
        found: &'static str,
    },
    /// A label that is not a known phoneme.
    #[error("{context}: {error}")]
    Phoneme {
        /// Where, e.g. `tier "phones" interval 3`.
        context: String,
        /// The core error naming the label.
        error: PhonemeError,
    },
    /// Segments that do not form a valid alignment.
    #[error("{context}: {error}")]
    Alignment {
        /// Where, e.g. `tier "phones" interval 3` or `segment 7`.
        context: String,
        /// The core error.
        error: AlignmentError,
    },
    /// A JSON syntax, type or schema error, at the column given here (the line is the error's).
    #[error("column {column}: {message}")]
    Json {
        /// 1-based column.
        column: usize,
        /// serde_json's message, naming the offending field.
        message: String,
    },
    /// The JSON file names another format.
    #[error("\"format\" is {found:?}, expected \"triseme-alignment\"")]
    WrongFormatTag {
        /// The value found.
        found: String,
    },
    /// A format version this crate does not read.
    #[error("unsupported version {found} (supported: {supported})")]
    UnsupportedVersion {
        /// The version in the file.
        found: String,
        /// The versions read.
        supported: &'static str,
    },
    /// The file does not start with `\x93NUMPY`.
    #[error("not an NPY file: bad magic \"{found}\"")]
    NpyMagic {
        /// The first bytes, escaped.
        found: String,
    },
    /// The NPY header is not the dictionary the format requires.
    #[error("bad NPY header: {detail}")]
    NpyHeader {
        /// What is wrong, naming the offending text.
        detail: String,
    },
    /// An NPY dtype other than little-endian float16/32/64.
    #[error("unsupported NPY dtype {descr:?}: {detail}")]
    NpyDtype {
        /// The `descr` value.
        descr: String,
        /// Why it is not read.
        detail: &'static str,
    },
    /// `fortran_order: True`.
    #[error("Fortran-order NPY arrays are not supported (fortran_order is True); save a C-order array")]
    NpyFortranOrder,
    /// The shape's element or byte count does not fit in memory addresses.
    #[error("NPY shape {shape:?} is too large (element or byte count overflows)")]
    ShapeOverflow {
        /// The shape.
        shape: Vec<usize>,
    },
    /// The data section's length differs from what the shape needs.
    #[error("NPY data has {actual} bytes, shape {shape:?} needs {expected} ({})", if actual < expected { "truncated" } else { "trailing bytes" })]
    NpyDataLength {
        /// The shape from the header.
        shape: Vec<usize>,
        /// Bytes the shape needs.
        expected: u64,
        /// Bytes present.
        actual: u64,
    },
    /// Data of the wrong shape for the requested conversion or write.
    #[error("shape {shape:?}: {detail}")]
    Shape {
        /// The shape found.
        shape: Vec<usize>,
        /// What was required.
        detail: String,
    },
    /// An OBJ face index that is 0 or outside the vertices defined so far.
    #[error("face index {index} is invalid: {detail}")]
    FaceIndex {
        /// The index as written.
        index: i64,
        /// Why (0 is not an OBJ index; out of range with the vertex count).
        detail: String,
    },
    /// An OBJ face with fewer than 3 vertices.
    #[error("face has {count} vertices, at least 3 are required")]
    FaceTooSmall {
        /// Vertices given.
        count: usize,
    },
    /// A phone label that the label set in use does not map (alignment readers).
    #[error("{0}")]
    UnmappableLabel(Box<UnmappableLabel>),
    /// Several tiers (or speakers) could be the phone tier.
    #[error("several phone tiers: {}; choose one with {fix}", candidates.iter().map(|c| format!("{c:?}")).collect::<Vec<_>>().join(", "))]
    AmbiguousTier {
        /// The candidate tier names.
        candidates: Vec<String>,
        /// The options that choose one, with an example.
        fix: String,
    },
    /// No tier is recognisably a phone tier, or the requested one is absent.
    #[error("{what}; tiers: {}; choose the phone tier with --tier NAME or --speaker NAME (in a build config: phone_tier = \"NAME\")", available.iter().map(|c| format!("{c:?}")).collect::<Vec<_>>().join(", "))]
    NoPhoneTier {
        /// What was looked for.
        what: String,
        /// The tiers present.
        available: Vec<String>,
    },
    /// A master label file with several utterances and none chosen (or the chosen one absent).
    #[error("{what}: {count} utterances in this master label file ({}{}); choose one with --utterance NAME", names.join(", "), if *count > names.len() { ", ..." } else { "" })]
    AmbiguousUtterance {
        /// What happened.
        what: String,
        /// How many utterances the file holds.
        count: usize,
        /// The first names.
        names: Vec<String>,
    },
    /// Content that is none of the alignment formats read.
    #[error("{detail}")]
    UnknownFormat {
        /// What was found and which formats are read.
        detail: String,
    },
    /// More than one tier has the name asked for, so which one is meant is unclear.
    #[error(
        "{} tiers are named {name:?} (tiers {}, names compared ignoring case); rename all but one",
        positions.len(),
        positions.iter().map(|p| p.to_string()).collect::<Vec<_>>().join(" and ")
    )]
    DuplicateTier {
        /// The name asked for.
        name: String,
        /// The tiers' 1-based positions.
        positions: Vec<usize>,
    },
    /// The path names something other than a regular file (a directory, a device, a FIFO).
    #[error("{what}, not a regular file; give the path of a file")]
    NotAFile {
        /// What the path is, e.g. `a character device`.
        what: &'static str,
    },
    /// The file is larger than a reader accepts (see [`crate::limits`]).
    #[error("{bytes} bytes is more than the {limit}-byte limit for a {kind} file; {hint}")]
    TooLarge {
        /// The file's size (or the bytes read before giving up).
        bytes: u64,
        /// The limit.
        limit: u64,
        /// Which kind of file, e.g. `text`.
        kind: &'static str,
        /// What to do.
        hint: &'static str,
    },
    /// A value this format cannot represent (writers only).
    #[error("cannot write {detail}")]
    Unrepresentable {
        /// What and why.
        detail: String,
    },
}

/// The details of [`FormatErrorKind::UnmappableLabel`] (boxed: the kind stays small).
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{context}: label {label:?} is not a phoneme of the {set} label set (closest: {}); {fix}", closest.join(", "))]
#[non_exhaustive]
pub struct UnmappableLabel {
    /// Where: tier, 1-based interval number and its time span.
    pub context: String,
    /// The label as written.
    pub label: String,
    /// The label set used (`arpabet`, `ipa`, `sampa`), with "detected" when it was guessed.
    pub set: String,
    /// The closest labels of that set.
    pub closest: Vec<String>,
    /// How to fix it.
    pub fix: String,
}
