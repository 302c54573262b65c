//! The choice of recogniser for audio without a transcript (always built, so a command line can
//! parse it; the recognisers themselves need the `pocketsphinx` feature).

use std::str::FromStr;

/// How phones are recognised without a transcript.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Recognizer {
    /// Phone decoding with the phone language model.
    Phones,
    /// Word recognition, then forced alignment of the recognised words.
    Words,
}

impl Recognizer {
    /// The method `triseme align` and `triseme synth --audio` use without a transcript.
    pub const DEFAULT: Recognizer = Recognizer::Words;

    /// `phones` or `words`.
    pub fn name(self) -> &'static str {
        match self {
            Recognizer::Phones => "phones",
            Recognizer::Words => "words",
        }
    }
}

impl std::fmt::Display for Recognizer {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for Recognizer {
    type Err = String;

    fn from_str(s: &str) -> Result<Recognizer, String> {
        match s.trim().to_ascii_lowercase().as_str() {
            "phones" => Ok(Recognizer::Phones),
            "words" => Ok(Recognizer::Words),
            _ => Err(format!("recognizer {s:?}: expected phones or words")),
        }
    }
}
