//! Synthesis from text: words → phonemes through the bundled CMU Pronouncing Dictionary,
//! phone durations from the model's duration model (learned from the corpus alignments).

use std::sync::OnceLock;

use triseme_lexicon::{Dictionary, TimedText, TimingOptions, UnknownWords};

use crate::{Error, Model};

/// The bundled dictionary, parsed once per process (about 30 ms).
pub fn dictionary() -> &'static Dictionary {
    static DICT: OnceLock<Dictionary> = OnceLock::new();
    DICT.get_or_init(triseme_lexicon::Dictionary::cmudict)
}

/// Timed phones (and words) for `text` at speaking `rate` (1 = the corpus's), with the
/// model's durations. Unknown words are an error listing all of them, unless `guess` is set
/// (then they are pronounced by letter-to-sound rules and reported in
/// [`TimedText::transcript`]).
pub fn timing(model: &Model, text: &str, rate: f64, guess: bool) -> Result<TimedText, Error> {
    let options = TimingOptions {
        unknown_words: if guess { UnknownWords::Guess } else { UnknownWords::Error },
        ..TimingOptions::default()
    };
    Ok(triseme_lexicon::synthesize_timing(text, dictionary(), &model.durations, rate, &options)?)
}
