//! Text to a timed alignment: transcribe, predict durations, lay the phones end to end.

use serde::{Deserialize, Serialize};
use triseme_core::{Alignment, PhoneSegment, Phoneme, WordSegment};

use crate::LexiconError;
use crate::dictionary::Dictionary;
use crate::duration::{DurationModel, Unit};
use crate::text::{Break, Token, TranscribeOptions, Transcript, UnknownWords, transcribe};

/// Options of [`synthesize_timing`]. All durations are seconds.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct TimingOptions {
    /// What to do with words the dictionary lacks (default: error).
    pub unknown_words: UnknownWords,
    /// Silence before the first word (default 0.3 s; 0 for none). Not scaled by the rate.
    pub leading_silence: f64,
    /// Silence after the last word (default 0.3 s; 0 for none). Not scaled by the rate.
    pub trailing_silence: f64,
    /// Pause at `,` `;` `:` and dashes (default 0.15 s, about GRID's few inner pauses; 0 for
    /// none). Divided by the rate.
    pub minor_pause: f64,
    /// Pause at `.` `!` `?` between words (default 0.3 s; 0 for none). Divided by the rate.
    pub major_pause: f64,
}

impl Default for TimingOptions {
    fn default() -> Self {
        TimingOptions {
            unknown_words: UnknownWords::Error,
            leading_silence: 0.3,
            trailing_silence: 0.3,
            minor_pause: 0.15,
            major_pause: 0.3,
        }
    }
}

impl TimingOptions {
    fn validate(&self) -> Result<(), LexiconError> {
        for (name, value) in [
            ("leading_silence", self.leading_silence),
            ("trailing_silence", self.trailing_silence),
            ("minor_pause", self.minor_pause),
            ("major_pause", self.major_pause),
        ] {
            if !(value.is_finite() && value >= 0.0) {
                return Err(LexiconError::InvalidOption { name, value });
            }
        }
        Ok(())
    }

    fn pause(&self, b: Break) -> f64 {
        match b {
            Break::Minor => self.minor_pause,
            Break::Major => self.major_pause,
        }
    }
}

/// A text with its timing: the phone alignment, the words tier and the transcript they came
/// from.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TimedText {
    /// The phones, from 0 s: optional leading silence, the words' phones with `SIL` at pauses,
    /// optional trailing silence.
    pub alignment: Alignment,
    /// One segment per spoken word (its written form) and one empty-label segment per silence,
    /// tiling exactly the alignment's span, as a TextGrid `words` tier does.
    pub words: Vec<WordSegment>,
    /// The words with their pronunciations and sources.
    pub transcript: Transcript,
}

impl TimedText {
    /// The alignment and the words.
    pub fn into_parts(self) -> (Alignment, Vec<WordSegment>) {
        (self.alignment, self.words)
    }
}

/// Slowest speaking rate accepted (a tenth of the model's pace).
pub const MIN_RATE: f64 = 0.1;
/// Fastest speaking rate accepted (ten times the model's pace: phones of a few milliseconds).
pub const MAX_RATE: f64 = 10.0;

/// Checks a speaking rate: finite, within [`MIN_RATE`]..=[`MAX_RATE`].
pub fn validate_rate(rate: f64) -> Result<f64, LexiconError> {
    if (MIN_RATE..=MAX_RATE).contains(&rate) { Ok(rate) } else { Err(LexiconError::InvalidRate { rate }) }
}

/// Text to timed phones: [`transcribe`], then [`time_transcript`].
///
/// `rate` scales the speaking rate: every phone duration and punctuation pause is divided by
/// it (2.0 speaks twice as fast); the leading and trailing silences are not. Deterministic.
pub fn synthesize_timing(
    text: &str,
    dict: &Dictionary,
    model: &DurationModel,
    rate: f64,
    options: &TimingOptions,
) -> Result<TimedText, LexiconError> {
    validate_rate(rate)?;
    options.validate()?;
    let transcript = transcribe(text, dict, &TranscribeOptions { unknown_words: options.unknown_words })?;
    time_transcript(transcript, model, rate, options)
}

/// Times a transcript (see [`synthesize_timing`]). Phone durations come from
/// [`DurationModel::predict`] in context: a pause of length 0 is not a silence for the model
/// either.
pub fn time_transcript(
    transcript: Transcript,
    model: &DurationModel,
    rate: f64,
    options: &TimingOptions,
) -> Result<TimedText, LexiconError> {
    validate_rate(rate)?;
    options.validate()?;
    let phonemes: Vec<Vec<Phoneme>> = transcript
        .tokens
        .iter()
        .map(|t| match t {
            Token::Word(w) => w.phonemes().collect(),
            Token::Pause(_) => Vec::new(),
        })
        .collect();
    let pause_of = |t: &Token| match t {
        Token::Pause(b) => options.pause(*b) / rate,
        Token::Word(_) => 0.0,
    };
    let units: Vec<Unit<'_>> = transcript
        .tokens
        .iter()
        .zip(&phonemes)
        .filter(|(t, _)| !matches!(t, Token::Pause(_)) || pause_of(t) > 0.0)
        .map(|(t, p)| match t {
            Token::Word(_) => Unit::Word(p),
            Token::Pause(_) => Unit::Pause,
        })
        .collect();
    let mut durations = model.predict_units(&units).into_iter();

    let mut segments: Vec<PhoneSegment> = Vec::new();
    let mut words: Vec<WordSegment> = Vec::new();
    let mut t = 0.0_f64;
    fn silence(t: &mut f64, d: f64, segments: &mut Vec<PhoneSegment>, words: &mut Vec<WordSegment>) {
        if d > 0.0 {
            let end = *t + d;
            segments.push(PhoneSegment { phoneme: Phoneme::SIL, start: *t, end });
            words.push(WordSegment { word: String::new(), start: *t, end });
            *t = end;
        }
    }
    silence(&mut t, options.leading_silence, &mut segments, &mut words);
    for (token, phones) in transcript.tokens.iter().zip(&phonemes) {
        match token {
            Token::Pause(_) => silence(&mut t, pause_of(token), &mut segments, &mut words),
            Token::Word(w) => {
                let start = t;
                for &phoneme in phones {
                    let d = durations.next().unwrap_or(model.min_duration()) / rate;
                    let end = t + d;
                    segments.push(PhoneSegment { phoneme, start: t, end });
                    t = end;
                }
                words.push(WordSegment { word: w.written.clone(), start, end: t });
            }
        }
    }
    silence(&mut t, options.trailing_silence, &mut segments, &mut words);
    let alignment = Alignment::new(segments)?;
    Ok(TimedText { alignment, words, transcript })
}
