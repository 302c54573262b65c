//! The crate's one error type.

use triseme_core::AlignmentError;

/// Everything that can go wrong reading audio or aligning a transcript to it.
///
/// `origin` fields name where the audio came from: a file path, or `<audio clip>` for an
/// [`triseme_core::AudioClip`] handed over in memory.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum AlignError {
    /// The file could not be opened or read.
    #[error("{origin}: cannot read: {source}")]
    Io {
        /// The file.
        origin: String,
        /// The underlying error.
        #[source]
        source: std::io::Error,
    },
    /// The bytes do not start with a RIFF/WAVE header.
    #[error("{origin}: not a WAV file ({detail})")]
    NotWav {
        /// The file.
        origin: String,
        /// What was found instead.
        detail: String,
    },
    /// The file is a RIFF/WAVE file but its header is inconsistent.
    #[error("{origin}: malformed WAV header: {detail}")]
    Malformed {
        /// The file.
        origin: String,
        /// What is wrong.
        detail: String,
    },
    /// The file ends before the header or the data chunk it announces.
    #[error("{origin}: truncated WAV: {detail}")]
    Truncated {
        /// The file.
        origin: String,
        /// Where it ends.
        detail: String,
    },
    /// A WAV encoding this crate does not decode (compressed formats, 64-bit float, ...).
    #[error("{origin}: unsupported WAV format: {detail}")]
    Unsupported {
        /// The file.
        origin: String,
        /// The format found.
        detail: String,
    },
    /// The audio has no samples.
    #[error("{origin}: audio is empty (0 samples)")]
    Empty {
        /// The file or clip.
        origin: String,
    },
    /// The audio's RMS level is below [`crate::SILENCE_THRESHOLD_DBFS`].
    #[error("{origin}: audio is silent (RMS {rms_dbfs:.1} dBFS, below the {threshold_dbfs} dBFS threshold)")]
    Silent {
        /// The file or clip.
        origin: String,
        /// The measured RMS level in dB relative to full scale (`-inf` for digital silence).
        rms_dbfs: f64,
        /// The threshold it fell below.
        threshold_dbfs: f64,
    },
    /// A sample is finite but absurdly loud (a float WAV far outside its `[-1, 1]` full scale),
    /// beyond [`crate::MAX_SAMPLE_MAGNITUDE`]: resampling it would overflow to infinity.
    #[error(
        "{origin}: sample {index} is {value}, far outside the [-1, 1] full scale (more than {limit} is not audio)"
    )]
    SampleOutOfRange {
        /// The file or clip.
        origin: String,
        /// 0-based sample index (after mixing to mono).
        index: usize,
        /// The offending value.
        value: f32,
        /// The limit, [`crate::MAX_SAMPLE_MAGNITUDE`].
        limit: f32,
    },
    /// A sample is NaN or infinite.
    #[error("{origin}: sample {index} is {value}, not a finite number")]
    NonFiniteSample {
        /// The file or clip.
        origin: String,
        /// 0-based sample index (after mixing to mono).
        index: usize,
        /// The offending value.
        value: f32,
    },
    /// The path is not a regular file (a directory, `/dev/zero`, a FIFO).
    #[error("{origin}: {what}, not a regular file; give the path of a WAV file")]
    NotAFile {
        /// The path.
        origin: String,
        /// What it is, e.g. `a character device`.
        what: &'static str,
    },
    /// The file is larger than [`crate::MAX_WAV_BYTES`].
    #[error(
        "{origin}: {bytes} bytes is more than the {limit}-byte limit for a WAV file (about 2 hours of 16-bit 16 kHz stereo); cut the audio into shorter files"
    )]
    TooLarge {
        /// The file.
        origin: String,
        /// Its size (or the bytes read before giving up).
        bytes: u64,
        /// The limit.
        limit: u64,
    },
    /// The clip's sample rate is outside what speech audio can have.
    #[error(
        "{origin}: sample rate {sample_rate} Hz is not usable (expected {} to {} Hz; speech needs at least 4 kHz)",
        crate::MIN_SAMPLE_RATE,
        crate::MAX_SAMPLE_RATE
    )]
    BadSampleRate {
        /// The file or clip.
        origin: String,
        /// The offending rate.
        sample_rate: u32,
    },
    /// The transcript has no words.
    #[error("transcript {transcript:?} has no words")]
    EmptyTranscript {
        /// The transcript as given.
        transcript: String,
    },
    /// The pronouncer knows no pronunciation for some words.
    #[error("transcript has {} unknown word{}: {}", words.len(), if words.len() == 1 { "" } else { "s" }, list_words(words))]
    UnknownWords {
        /// `(1-based position in the transcript, word)` of every unknown word, in order.
        words: Vec<(usize, String)>,
    },
    /// A pronunciation has no phone the aligner can use (e.g. only `SIL` or `PIT`).
    #[error("word {position} {word:?}: pronunciation {pronunciation:?} has no speech phone")]
    EmptyPronunciation {
        /// 1-based position in the transcript.
        position: usize,
        /// The word.
        word: String,
        /// The pronunciation, as symbols.
        pronunciation: String,
    },
    /// The audio cannot hold the transcript's phones at the aligner's minimum phone length.
    #[error(
        "{origin}: audio of {duration:.3} s is too short for {phones} phones (at least {needed:.3} s at the minimum phone length)"
    )]
    TooShort {
        /// The file or clip.
        origin: String,
        /// Audio length in seconds.
        duration: f64,
        /// Phones in the shortest pronunciation of the transcript.
        phones: usize,
        /// Seconds needed.
        needed: f64,
    },
    /// A pronunciation dictionary line could not be read.
    #[error("{origin}:{line}: {detail}")]
    Dictionary {
        /// The dictionary file.
        origin: String,
        /// 1-based line.
        line: usize,
        /// What is wrong, with the offending text.
        detail: String,
    },
    /// The recogniser's model files are missing or unusable.
    #[error("acoustic model {path}: {detail}")]
    Model {
        /// The model directory.
        path: String,
        /// What is missing.
        detail: String,
    },
    /// The recogniser failed (no path through the grammar, configuration refused, ...).
    #[error("pocketsphinx: {detail}")]
    Decoder {
        /// What failed, with the tail of the recogniser's log when there is one.
        detail: String,
    },
    /// The aligner produced segments that do not form a valid alignment (a bug).
    #[error("aligner produced an invalid alignment: {0}")]
    Alignment(#[from] AlignmentError),
}

fn list_words(words: &[(usize, String)]) -> String {
    words.iter().map(|(i, w)| format!("{w:?} (word {i})")).collect::<Vec<_>>().join(", ")
}
