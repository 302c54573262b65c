//! Text to timed phones for triseme: the CMU Pronouncing Dictionary (embedded), an opt-in
//! letter-to-sound fallback, and a phone-duration model learned from corpus alignments.
//!
//! ```text
//! "Bin blue, at F two now."
//!   ─ transcribe ─▶ Transcript: words with phones (and where they came from), pauses
//!   ─ DurationModel::predict (context-aware, log domain) ─▶ seconds per phone
//!   ─ time_transcript ─▶ TimedText { Alignment, words tier }
//! ```
//!
//! Design choices:
//!
//! * **The dictionary is data, embedded once.** `data/cmudict.dict` is included with
//!   `include_str!` and parsed by [`Dictionary::cmudict`] into a flat arena (one hash map from
//!   word to a block of variants, one vector of phones): no file to find at run time, one
//!   allocation per word. The facade parses it once.
//! * **Unknown words fail loudly by default.** [`LexiconError::UnknownWords`] lists all of
//!   them; the fallback ([`UnknownWords::Guess`]) must be asked for, and every guessed word is
//!   marked ([`WordSource`]) so a front end can warn.
//! * **Durations are medians in the log domain with additive context offsets** (position in
//!   the word, phrase-final lengthening, neighbours, word length), fitted by backfitting: robust
//!   to the aligner's outliers, multiplicative in effect, and serialisable as a few small
//!   tables. Phonemes a corpus lacks back off to their manner class, then to a global value.
//!
//! This is a stage crate: it depends on `triseme-core` only, and knows nothing about faces,
//! visemes or files.

mod dictionary;
mod duration;
mod error;
mod guess;
mod numbers;
mod text;
mod timing;

pub use dictionary::{
    CMUDICT, CMUDICT_LICENSE, CMUDICT_ORIGIN, Dictionary, Phone, Pronunciations, Stress, normalize_word,
};
pub use duration::{
    Backoff, ClassStat, DurationClass, DurationMetrics, DurationModel, DurationParams, Explanation,
    FACTOR_NAMES, FACTORS, MIN_DURATION, MannerClass, Neighbour, PhoneContext, PhonemeStat, Unit,
    WordPosition, contexts, evaluate_durations, training_contexts,
};
pub use error::LexiconError;
pub use text::{
    Break, PronouncedWord, Token, TranscribeOptions, Transcript, UnknownWords, WordSource, transcribe,
};
pub use timing::{
    MAX_RATE, MIN_RATE, TimedText, TimingOptions, synthesize_timing, time_transcript, validate_rate,
};

/// Longest word accepted, in characters (the longest word of English dictionaries,
/// *pneumonoultramicroscopicsilicovolcanoconiosis*, has 45). A longer "word" is refused before
/// any lookup or guess, and the error shows only its start.
pub const MAX_WORD_CHARS: usize = 64;
