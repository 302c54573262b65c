//! The crate's error type.

use triseme_core::{AlignmentError, PhonemeError};

/// Everything that can go wrong turning text into timed phones.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum LexiconError {
    /// A line of a pronouncing dictionary could not be read.
    #[error("{origin}:{line}: {message}: {text:?}")]
    DictionaryLine {
        /// Where the dictionary came from (a path or `<embedded cmudict>`).
        origin: String,
        /// 1-based line number.
        line: usize,
        /// What is wrong.
        message: &'static str,
        /// The offending text.
        text: String,
    },
    /// A phone label of a dictionary line is not a phoneme.
    #[error("{origin}:{line}: {error}")]
    DictionaryPhone {
        /// Where the dictionary came from.
        origin: String,
        /// 1-based line number.
        line: usize,
        /// The phoneme parser's error (it names the label).
        error: PhonemeError,
    },
    /// The text has no words.
    #[error("the text has no words to speak: {text:?}")]
    EmptyText {
        /// The text as given.
        text: String,
    },
    /// Words of the text are not in the dictionary (every one of them is listed, in order of
    /// first appearance, without repeats).
    #[error(
        "{} not in the pronouncing dictionary: {} (pass --guess-unknown to triseme synth, or use UnknownWords::Guess, to pronounce by letter-to-sound rules)",
        if words.len() == 1 { "word" } else { "words" },
        words.iter().map(|w| format!("{w:?}")).collect::<Vec<_>>().join(", ")
    )]
    UnknownWords {
        /// The unknown words as written in the text (punctuation stripped).
        words: Vec<String>,
    },
    /// A word longer than [`crate::MAX_WORD_CHARS`] (shown shortened).
    #[error(
        "word {start:?}… has {chars} characters, more than the {} a word may have (is a space missing?)",
        crate::MAX_WORD_CHARS
    )]
    WordTooLong {
        /// Its first 24 characters.
        start: String,
        /// Its length in characters.
        chars: usize,
    },
    /// A word asks for a pronunciation variant the dictionary does not have, e.g. `a(3)`.
    #[error("word {word:?} has {available} pronunciation(s) in the dictionary, not variant {variant}")]
    NoSuchVariant {
        /// The word as written.
        word: String,
        /// The 1-based variant asked for.
        variant: usize,
        /// How many variants the dictionary has.
        available: usize,
    },
    /// Even the fallback found nothing to pronounce in a word (e.g. it has no Latin letters).
    #[error("word {word:?} cannot be pronounced: it has no letters or digits the fallback knows")]
    Unpronounceable {
        /// The word as written.
        word: String,
    },
    /// A speaking rate that is not a finite positive number.
    #[error("speaking rate {rate} is outside 0.1 to 10 (1 = the pace of the corpus, 2 = twice as fast)")]
    InvalidRate {
        /// The offending value.
        rate: f64,
    },
    /// A timing option that is negative or not finite.
    #[error("timing option {name} = {value} is not a finite number of seconds >= 0")]
    InvalidOption {
        /// The option's name.
        name: &'static str,
        /// The offending value.
        value: f64,
    },
    /// A word segment of a training utterance has a non-finite time or ends before it starts.
    #[error("training utterance {} word {} ({word:?}): span [{start}, {end}] is not a finite increasing span", utterance + 1, index + 1)]
    InvalidWord {
        /// 0-based utterance index (the message counts from 1).
        utterance: usize,
        /// 0-based word index (the message counts from 1).
        index: usize,
        /// The word.
        word: String,
        /// Its start.
        start: f64,
        /// Its end.
        end: f64,
    },
    /// The training utterances contain no speech phone to learn from.
    #[error("cannot fit a duration model: the {utterances} training utterance(s) contain no speech phone")]
    NoTrainingData {
        /// How many utterances were given.
        utterances: usize,
    },
    /// A deserialised duration model is inconsistent (wrong table sizes, non-finite values).
    #[error("invalid duration model: {message}")]
    InvalidModel {
        /// What is wrong.
        message: String,
    },
    /// The timed phones do not form a valid alignment (e.g. a rate so high that phones vanish).
    #[error("the timed phones are not a valid alignment: {0}")]
    Alignment(#[from] AlignmentError),
}
