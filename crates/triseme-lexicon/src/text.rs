//! Text to words and phones: tokenising, dictionary lookup, the unknown-word policy and the
//! pauses that punctuation asks for.

use serde::{Deserialize, Serialize};
use triseme_core::Phoneme;

use crate::LexiconError;
use crate::dictionary::{Dictionary, Phone, split_variant};
use crate::guess::{Guess, guess};

/// What to do with a word the dictionary lacks.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub enum UnknownWords {
    /// Fail with [`LexiconError::UnknownWords`] listing every unknown word (the default).
    #[default]
    Error,
    /// Guess: spell acronyms (all capitals), words without a vowel letter and words with digits
    /// letter by letter through the dictionary's letter entries; pronounce the rest with a
    /// greedy grapheme table. Guessed words are marked ([`WordSource`]) so callers can warn.
    Guess,
}

/// Where a word's phones came from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum WordSource {
    /// The dictionary, with the 1-based variant used (1 unless the text asked for `word(n)`).
    Dictionary {
        /// 1-based pronunciation variant.
        variant: usize,
    },
    /// Spelled letter by letter (fallback).
    Spelled,
    /// Guessed from the spelling by the grapheme rules (fallback).
    LetterToSound,
}

impl WordSource {
    /// True for the two fallbacks.
    pub fn is_guess(self) -> bool {
        !matches!(self, WordSource::Dictionary { .. })
    }

    /// The less reliable of two sources (for compounds whose parts differ).
    fn weaker(self, other: WordSource) -> WordSource {
        let rank = |s: WordSource| match s {
            WordSource::Dictionary { .. } => 0,
            WordSource::Spelled => 1,
            WordSource::LetterToSound => 2,
        };
        if rank(other) > rank(self) { other } else { self }
    }
}

/// A word of the text with its pronunciation.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PronouncedWord {
    /// The word as written, surrounding punctuation and a `(n)` variant suffix removed, case
    /// kept (`"Blue"`).
    pub written: String,
    /// Its phones with the dictionary's stress marks (guessed vowels have none).
    pub phones: Vec<Phone>,
    /// Where the phones came from.
    pub source: WordSource,
}

impl PronouncedWord {
    /// The phonemes without stress.
    pub fn phonemes(&self) -> impl Iterator<Item = Phoneme> + '_ {
        self.phones.iter().map(|p| p.phoneme)
    }
}

/// The strength of a pause that punctuation asks for.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
pub enum Break {
    /// `,` `;` `:` and dashes (`--`, `–`, `—`).
    Minor,
    /// `.` `!` `?` and `…`.
    Major,
}

/// One unit of a transcript.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum Token {
    /// A spoken word.
    Word(PronouncedWord),
    /// A pause asked for by punctuation between two words (never first or last, never two in
    /// a row: neighbouring breaks merge into the stronger).
    Pause(Break),
}

/// The words of a text with their pronunciations and the pauses between them.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Transcript {
    /// Words and pauses in reading order; at least one word, no pause at either end.
    pub tokens: Vec<Token>,
}

impl Transcript {
    /// The spoken words in order.
    pub fn words(&self) -> impl Iterator<Item = &PronouncedWord> + '_ {
        self.tokens.iter().filter_map(|t| match t {
            Token::Word(w) => Some(w),
            Token::Pause(_) => None,
        })
    }

    /// The words whose pronunciation was guessed (for a warning).
    pub fn guessed(&self) -> impl Iterator<Item = &PronouncedWord> + '_ {
        self.words().filter(|w| w.source.is_guess())
    }

    /// Every phoneme of every word, in order, without pauses.
    pub fn phonemes(&self) -> Vec<Phoneme> {
        self.words().flat_map(|w| w.phonemes()).collect()
    }
}

/// A raw piece of text: a word (as written, optional explicit variant) or a break.
#[derive(Debug, PartialEq)]
enum Piece<'a> {
    Word { text: &'a str, variant: Option<usize> },
    Break(Break),
}

fn is_word_char(c: char) -> bool {
    c.is_alphanumeric() || matches!(c, '\'' | '\u{2019}' | '\u{2018}' | '\u{02BC}' | '-' | '.')
}

fn break_of(c: char) -> Option<Break> {
    match c {
        ',' | ';' | ':' | '\u{2013}' | '\u{2014}' => Some(Break::Minor),
        '.' | '!' | '?' | '\u{2026}' => Some(Break::Major),
        _ => None,
    }
}

/// Splits text into words and breaks. A word is a run of letters, digits, apostrophes, inner
/// hyphens and inner dots; `(n)` right after a word picks variant `n`. Trailing dots of a word
/// are a major break (`blue.`); a run of only dashes is a minor break. Other characters
/// (spaces, quotes, brackets, symbols) separate words and say nothing.
fn pieces(text: &str) -> Vec<Piece<'_>> {
    let mut out = Vec::new();
    let mut rest = text;
    while let Some(c) = rest.chars().next() {
        if is_word_char(c) {
            let end = rest.find(|c: char| !is_word_char(c)).unwrap_or(rest.len());
            let (run, after) = rest.split_at(end);
            rest = after;
            let core = run.trim_matches(['-', '.']);
            let tail_start = run.trim_end_matches(['-', '.']).len();
            let trailing = &run[tail_start..];
            let punctuation_break = |s: &str| {
                if s.contains('.') {
                    Some(Break::Major)
                } else if s.contains('-') {
                    Some(Break::Minor)
                } else {
                    None
                }
            };
            if !core.chars().any(char::is_alphanumeric) {
                // Only dashes, dots and apostrophes.
                out.extend(punctuation_break(run).map(Piece::Break));
                continue;
            }
            // An explicit variant: the word is followed directly by "(digits)".
            let mut variant = None;
            if trailing.is_empty()
                && rest.starts_with('(')
                && let Some(close) = rest.find(')')
                && let (_, Some(n)) = split_variant(&format!("w{}", &rest[..=close]))
            {
                variant = Some(n);
                rest = &rest[close + 1..];
            }
            out.push(Piece::Word { text: core, variant });
            out.extend(punctuation_break(trailing).map(Piece::Break));
        } else {
            if let Some(b) = break_of(c) {
                out.push(Piece::Break(b));
            }
            rest = &rest[c.len_utf8()..];
        }
    }
    out
}

/// Options of [`transcribe`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct TranscribeOptions {
    /// What to do with words the dictionary lacks.
    pub unknown_words: UnknownWords,
}

/// Turns `text` into words with pronunciations and the pauses between them.
///
/// Lookup is case-insensitive with surrounding punctuation removed and apostrophes kept
/// (`Don't`); the first pronunciation variant is used unless the word is followed by `(n)`
/// (`a(2)` is the letter name /EY/). A run of digits is read as its number words (`9` is
/// "nine", `42` "forty two"; a leading zero or more than twelve digits: digit by digit). A hyphenated word that is not an entry is looked up part
/// by part (`blue-green`). With [`UnknownWords::Error`], every unknown word is reported at
/// once, in order of first appearance.
pub fn transcribe(
    text: &str,
    dict: &Dictionary,
    options: &TranscribeOptions,
) -> Result<Transcript, LexiconError> {
    let mut tokens: Vec<Token> = Vec::new();
    let mut unknown: Vec<String> = Vec::new();
    let mut pending_break: Option<Break> = None;
    for piece in pieces(text) {
        match piece {
            Piece::Break(b) => {
                if tokens.iter().any(|t| matches!(t, Token::Word(_))) {
                    pending_break = pending_break.max(Some(b));
                }
            }
            Piece::Word { text: written, variant } => {
                let chars = written.chars().count();
                if chars > crate::MAX_WORD_CHARS {
                    return Err(LexiconError::WordTooLong {
                        start: written.chars().take(24).collect(),
                        chars,
                    });
                }
                let word = match pronounce_word(dict, written, variant, options.unknown_words)? {
                    Some(w) => w,
                    None => {
                        for part in unknown_parts(dict, written) {
                            if !unknown.contains(&part) {
                                unknown.push(part);
                            }
                        }
                        continue;
                    }
                };
                if let Some(b) = pending_break.take() {
                    tokens.push(Token::Pause(b));
                }
                tokens.push(Token::Word(word));
            }
        }
    }
    if !unknown.is_empty() {
        return Err(LexiconError::UnknownWords { words: unknown });
    }
    if tokens.is_empty() {
        return Err(LexiconError::EmptyText { text: text.to_owned() });
    }
    Ok(Transcript { tokens })
}

/// The parts of `written` the dictionary lacks (the word itself, or its hyphen parts).
fn unknown_parts(dict: &Dictionary, written: &str) -> Vec<String> {
    let parts: Vec<&str> = written.split('-').filter(|p| !p.is_empty()).collect();
    if parts.len() > 1 && parts.iter().any(|p| dict.contains(p)) {
        parts.into_iter().filter(|p| !dict.contains(p)).map(str::to_owned).collect()
    } else {
        vec![written.to_owned()]
    }
}

/// One word: the dictionary, then its hyphen parts, then (if allowed) the fallback.
/// `Ok(None)` means unknown.
fn pronounce_word(
    dict: &Dictionary,
    written: &str,
    variant: Option<usize>,
    policy: UnknownWords,
) -> Result<Option<PronouncedWord>, LexiconError> {
    if let Some(entry) = dict.lookup(written) {
        let n = variant.unwrap_or(1);
        let phones = entry.get(n - 1).ok_or_else(|| LexiconError::NoSuchVariant {
            word: written.to_owned(),
            variant: n,
            available: entry.len(),
        })?;
        return Ok(Some(PronouncedWord {
            written: written.to_owned(),
            phones: phones.to_vec(),
            source: WordSource::Dictionary { variant: n },
        }));
    }
    // Digits read as number words ("9" is "nine"), each from the dictionary.
    if let Some(words) = crate::numbers::number_words(written) {
        let mut phones = Vec::new();
        for w in words {
            match dict.pronounce(w) {
                Some(p) => phones.extend_from_slice(p),
                None => return Ok(None),
            }
        }
        return Ok(Some(PronouncedWord {
            written: written.to_owned(),
            phones,
            source: WordSource::Dictionary { variant: 1 },
        }));
    }
    let parts: Vec<&str> = written.split('-').filter(|p| !p.is_empty()).collect();
    let mut phones = Vec::new();
    let mut source = WordSource::Dictionary { variant: 1 };
    for part in &parts {
        if let Some(p) = dict.pronounce(part) {
            phones.extend_from_slice(p);
            continue;
        }
        if policy == UnknownWords::Error {
            return Ok(None);
        }
        match guess(dict, part) {
            Some((p, how)) => {
                phones.extend(p);
                source = source.weaker(match how {
                    Guess::Spelled => WordSource::Spelled,
                    Guess::Rules => WordSource::LetterToSound,
                });
            }
            None => return Err(LexiconError::Unpronounceable { word: written.to_owned() }),
        }
    }
    if phones.is_empty() {
        return Err(LexiconError::Unpronounceable { word: written.to_owned() });
    }
    Ok(Some(PronouncedWord { written: written.to_owned(), phones, source }))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn words(text: &str) -> Vec<String> {
        pieces(text)
            .into_iter()
            .map(|p| match p {
                Piece::Word { text, variant: None } => text.to_owned(),
                Piece::Word { text, variant: Some(n) } => format!("{text}#{n}"),
                Piece::Break(Break::Minor) => ",".to_owned(),
                Piece::Break(Break::Major) => ".".to_owned(),
            })
            .collect()
    }

    #[test]
    fn tokeniser() {
        assert_eq!(words("Bin blue, at a(2) now."), ["Bin", "blue", ",", "at", "a#2", "now", "."]);
        assert_eq!(words("don't -- stop"), ["don't", ",", "stop"]);
        assert_eq!(words("\"well-known\" (a.m.)"), ["well-known", "a.m", "."]);
        assert_eq!(words("x(2)y"), ["x#2", "y"]);
        assert_eq!(words("x (2)"), ["x", "2"]);
        assert_eq!(words("... !"), [".", "."]);
        assert_eq!(words("a(0)"), ["a", "0"]);
    }
}
