//! Audio + transcript → phone alignment for triseme (issue 6): WAV input at any rate, depth
//! and channel count, and forced aligners behind `triseme_core::Aligner`.
//!
//! Owns:
//!
//! * WAV input ([`read_wav`], [`decode_wav`]): 8/16/24/32-bit integer and 32-bit float PCM,
//!   channels averaged to mono, resampled to 16 kHz by a Kaiser-windowed sinc ([`resample()`]),
//!   with distinct errors for a file that is not a WAV, a truncated one, one with no samples,
//!   a silent one (RMS below [`SILENCE_THRESHOLD_DBFS`]) and unsupported encodings;
//! * transcripts ([`lookup_transcript`]) through a [`Pronouncer`] given at construction, with
//!   every unknown word listed in one error;
//! * [`EvenAligner`], the recogniser-free baseline (speech found by energy, phones evenly
//!   spaced), always built;
//! * `PocketSphinxAligner` (cargo feature `pocketsphinx`, off by default): phone-level forced
//!   alignment with CMU PocketSphinx, the recogniser the paper used, through Debian's
//!   `libpocketsphinx-dev` and `pocketsphinx-en-us`.
//!
//! [`compare_boundaries`] measures an alignment's phone boundaries against a reference (the
//! issue's acceptance measure: the share within 40 ms, the median and the 95th percentile).
//!
//! Both aligners implement [`triseme_core::Aligner`] and have an inherent `align_words`
//! returning an [`AlignedUtterance`]: the alignment plus word spans derived from it.
//!
//! Design choices: pronunciations come from outside (a [`Pronouncer`]), so this stage depends
//! on `triseme-core` alone and the facade plugs in the lexicon; the resampler is hand-written
//! (a windowed sinc is forty lines, needs no dependency, and its integer phase arithmetic makes
//! it bit-reproducible), and PocketSphinx is optional, so the default build links no system
//! library. Nothing here knows about TextGrids or any other alignment file format.

mod error;
mod eval;
mod even;
mod recognizer;
mod resample;
#[cfg(feature = "pocketsphinx")]
mod sphinx;
mod transcript;
mod wav;

pub use error::AlignError;
pub use eval::{BoundaryComparison, PhoneErrors, compare_boundaries, phone_errors};
pub use even::{EVEN_FRAME_STEP, EvenAligner};
pub use recognizer::Recognizer;
pub use resample::{TABLE_RESOLUTION, ZERO_CROSSINGS, cutoff_hz, output_len, resample};
#[cfg(feature = "pocketsphinx")]
pub use sphinx::{
    CEPSTRA, DEFAULT_DICT, DEFAULT_LAG_FRAMES, DEFAULT_MODEL_DIR, DEFAULT_PHONE_LM, DEFAULT_QUIET_DB,
    DEFAULT_STABLE_FRAMES, DEFAULT_WORD_LM, FRAME_RATE, HARD_UTTERANCE_SECONDS, MAX_TRANSCRIPT_SECONDS,
    MIN_PHONE_SECONDS, PocketSphinxAligner, PocketSphinxRecognizer, Recognized, RecognizerStream,
    SOFT_UTTERANCE_SECONDS, StreamOptions, StreamPhone, model_phone,
};
pub use transcript::{
    AlignedUtterance, Pronouncer, PronunciationMap, TranscriptWord, lookup_transcript, split_transcript,
};
pub use wav::{
    CLIP_ORIGIN, MAX_SAMPLE_MAGNITUDE, MAX_SAMPLE_RATE, MAX_WAV_BYTES, MIN_SAMPLE_RATE,
    SILENCE_THRESHOLD_DBFS, TARGET_SAMPLE_RATE, decode_wav, decode_wav_native, prepare_clip, read_wav,
    rms_dbfs,
};
