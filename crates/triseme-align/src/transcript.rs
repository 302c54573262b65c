//! Transcripts: splitting into words, looking the words up in a [`Pronouncer`], and turning an
//! aligned phone sequence back into word spans.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};
use triseme_core::{Alignment, PhoneSegment, Phoneme, WordSegment};

use crate::AlignError;

/// Where pronunciations come from. The aligner takes one at construction, so this crate needs
/// no dictionary of its own (the facade connects `triseme-lexicon`).
///
/// Any `Fn(&str) -> Option<Vec<Phoneme>>` is a pronouncer with one pronunciation per word;
/// [`PronunciationMap`] holds several.
pub trait Pronouncer: Send + Sync {
    /// Every pronunciation of `word` (already lower-cased, see [`split_transcript`]), preferred
    /// first; empty when the word is unknown.
    fn pronunciations(&self, word: &str) -> Vec<Vec<Phoneme>>;
}

impl<F> Pronouncer for F
where
    F: Fn(&str) -> Option<Vec<Phoneme>> + Send + Sync,
{
    fn pronunciations(&self, word: &str) -> Vec<Vec<Phoneme>> {
        self(word).into_iter().collect()
    }
}

/// A word → pronunciations table; keys are lower case.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct PronunciationMap {
    entries: BTreeMap<String, Vec<Vec<Phoneme>>>,
}

impl PronunciationMap {
    /// An empty map.
    pub fn new() -> PronunciationMap {
        PronunciationMap::default()
    }

    /// Adds a pronunciation of `word` (lower-cased) after those it already has; a repeat of an
    /// existing pronunciation is ignored.
    pub fn insert(&mut self, word: &str, pronunciation: Vec<Phoneme>) {
        let list = self.entries.entry(word.to_lowercase()).or_default();
        if !list.contains(&pronunciation) {
            list.push(pronunciation);
        }
    }

    /// Number of words.
    pub fn len(&self) -> usize {
        self.entries.len()
    }

    /// True when the map has no word.
    pub fn is_empty(&self) -> bool {
        self.entries.is_empty()
    }

    /// Parses a CMU Sphinx dictionary (`word PH ON ES` per line, variants written `word(2)`,
    /// stress digits allowed, `#` and `;;;` comments, blank lines ignored), such as the
    /// `cmudict-en-us.dict` that Debian's `pocketsphinx-en-us` ships. `origin` names the text
    /// in errors.
    pub fn from_sphinx_dict(text: &str, origin: &str) -> Result<PronunciationMap, AlignError> {
        let mut map = PronunciationMap::new();
        for (i, line) in text.lines().enumerate() {
            let line = line.trim();
            if line.is_empty() || line.starts_with('#') || line.starts_with(";;;") {
                continue;
            }
            let mut fields = line.split_whitespace();
            let head = fields.next().unwrap_or_default();
            let word = match head.find('(') {
                Some(p) if head.ends_with(')') => &head[..p],
                _ => head,
            };
            let mut phones = Vec::new();
            for label in fields {
                // A trailing `#` starts a comment in newer cmudict files.
                if label.starts_with('#') {
                    break;
                }
                let p = Phoneme::parse_label(label).map_err(|e| AlignError::Dictionary {
                    origin: origin.to_owned(),
                    line: i + 1,
                    detail: format!("word {word:?}: {e}"),
                })?;
                phones.push(p);
            }
            if word.is_empty() || phones.is_empty() {
                return Err(AlignError::Dictionary {
                    origin: origin.to_owned(),
                    line: i + 1,
                    detail: format!("expected \"word PHONE ...\", found {line:?}"),
                });
            }
            map.insert(word, phones);
        }
        Ok(map)
    }
}

impl Pronouncer for PronunciationMap {
    fn pronunciations(&self, word: &str) -> Vec<Vec<Phoneme>> {
        self.entries.get(word).cloned().unwrap_or_default()
    }
}

/// One transcript word with its pronunciations.
#[derive(Debug, Clone, PartialEq)]
pub struct TranscriptWord {
    /// The word as written (punctuation around it removed, case kept).
    pub written: String,
    /// Its pronunciations, preferred first; each has at least one speech phone.
    pub pronunciations: Vec<Vec<Phoneme>>,
}

/// Splits a transcript into words: whitespace separates words, and ASCII punctuation other
/// than `'` is stripped from both ends of each (`"Now."` → `Now`); what is left empty is
/// dropped.
pub fn split_transcript(transcript: &str) -> Vec<&str> {
    transcript
        .split_whitespace()
        .map(|w| w.trim_matches(|c: char| c.is_ascii_punctuation() && c != '\''))
        .filter(|w| !w.is_empty())
        .collect()
}

/// Splits `transcript` and looks every word up (lower-cased) in `pronouncer`. Every unknown
/// word is listed in one [`AlignError::UnknownWords`]. `SIL` and `PIT` inside a pronunciation
/// are dropped (they are not speech); a pronunciation left empty is an
/// [`AlignError::EmptyPronunciation`].
pub fn lookup_transcript(
    transcript: &str,
    pronouncer: &dyn Pronouncer,
) -> Result<Vec<TranscriptWord>, AlignError> {
    let words = split_transcript(transcript);
    if words.is_empty() {
        return Err(AlignError::EmptyTranscript { transcript: transcript.to_owned() });
    }
    let mut unknown = Vec::new();
    let mut out = Vec::with_capacity(words.len());
    for (i, &written) in words.iter().enumerate() {
        let prons = pronouncer.pronunciations(&written.to_lowercase());
        if prons.is_empty() {
            unknown.push((i + 1, written.to_owned()));
            continue;
        }
        let mut kept: Vec<Vec<Phoneme>> = Vec::with_capacity(prons.len());
        for pron in prons {
            let speech: Vec<Phoneme> =
                pron.iter().copied().filter(|p| !matches!(p, Phoneme::SIL | Phoneme::PIT)).collect();
            if speech.is_empty() {
                return Err(AlignError::EmptyPronunciation {
                    position: i + 1,
                    word: written.to_owned(),
                    pronunciation: pron.iter().map(|p| p.symbol()).collect::<Vec<_>>().join(" "),
                });
            }
            if !kept.contains(&speech) {
                kept.push(speech);
            }
        }
        out.push(TranscriptWord { written: written.to_owned(), pronunciations: kept });
    }
    if !unknown.is_empty() {
        return Err(AlignError::UnknownWords { words: unknown });
    }
    Ok(out)
}

/// A phone alignment with the word spans derived from it.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct AlignedUtterance {
    /// Phones covering the whole audio, silences merged (`SIL` at the start and end when the
    /// audio has leading or trailing silence).
    pub alignment: Alignment,
    /// Words tiling the same span as `alignment`: each transcript word from its first phone's
    /// start to its last phone's end, and an empty word (a pause, as in a TextGrid `words`
    /// tier) over every silence between or around them.
    pub words: Vec<WordSegment>,
}

/// One aligned phone with the transcript word it belongs to (`None` for silence).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct WordPhone {
    pub segment: PhoneSegment,
    pub word: Option<usize>,
}

/// Builds the utterance from phones in time order: gaps and the stretches before the first
/// and after the last phone (up to `duration`) become `SIL`, neighbouring silences merge, and
/// each word spans its phones.
pub(crate) fn assemble(
    phones: Vec<WordPhone>,
    words: &[TranscriptWord],
    duration: f64,
) -> Result<AlignedUtterance, AlignError> {
    let mut filled: Vec<WordPhone> = Vec::with_capacity(phones.len() + 2);
    let mut cursor = 0.0f64;
    for wp in phones {
        let seg = wp.segment;
        let (start, end) = (seg.start.max(cursor), seg.end.min(duration));
        if end <= start {
            continue;
        }
        if start > cursor {
            push_silence(&mut filled, cursor, start);
        }
        if seg.phoneme.is_silence() {
            push_silence(&mut filled, start, end);
        } else {
            filled.push(WordPhone {
                segment: PhoneSegment { phoneme: seg.phoneme, start, end },
                word: wp.word,
            });
        }
        cursor = end;
    }
    if cursor < duration {
        push_silence(&mut filled, cursor, duration);
    }
    let mut word_segments: Vec<WordSegment> = Vec::new();
    let mut current: Option<usize> = None;
    for wp in &filled {
        let seg = wp.segment;
        match (wp.word, current) {
            (Some(w), Some(c)) if w == c => {
                if let Some(last) = word_segments.last_mut() {
                    last.end = seg.end;
                }
            }
            (Some(w), _) => {
                word_segments.push(WordSegment {
                    word: words[w].written.clone(),
                    start: seg.start,
                    end: seg.end,
                });
            }
            (None, _) => {
                word_segments.push(WordSegment { word: String::new(), start: seg.start, end: seg.end });
            }
        }
        current = wp.word;
    }
    let alignment = Alignment::new(filled.into_iter().map(|wp| wp.segment).collect())?;
    Ok(AlignedUtterance { alignment, words: word_segments })
}

fn push_silence(out: &mut Vec<WordPhone>, start: f64, end: f64) {
    if let Some(last) = out.last_mut()
        && last.segment.phoneme.is_silence()
    {
        last.segment.end = end;
        return;
    }
    out.push(WordPhone { segment: PhoneSegment { phoneme: Phoneme::SIL, start, end }, word: None });
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn split_strips_punctuation_but_keeps_apostrophes() {
        assert_eq!(split_transcript("  Bin blue, at F two now. "), ["Bin", "blue", "at", "F", "two", "now"]);
        assert_eq!(split_transcript("don't -- 'quote'"), ["don't", "'quote'"]);
        assert!(split_transcript(" ... ").is_empty());
    }

    #[test]
    fn sphinx_dict_reads_variants_and_rejects_bad_lines() {
        let map = PronunciationMap::from_sphinx_dict("a AH\na(2) EY\n\nbin B IH1 N\n", "d.dict").unwrap();
        assert_eq!(map.pronunciations("a"), vec![vec![Phoneme::AH], vec![Phoneme::EY]]);
        assert_eq!(map.pronunciations("bin"), vec![vec![Phoneme::B, Phoneme::IH, Phoneme::N]]);
        let e = PronunciationMap::from_sphinx_dict("a AH\nb XQ\n", "d.dict").unwrap_err().to_string();
        assert!(e.starts_with("d.dict:2: word \"b\""), "{e}");
        let e = PronunciationMap::from_sphinx_dict("lonely\n", "d.dict").unwrap_err().to_string();
        assert_eq!(e, "d.dict:1: expected \"word PHONE ...\", found \"lonely\"");
    }

    #[test]
    fn assemble_fills_edges_and_derives_words() {
        let words = vec![
            TranscriptWord { written: "bin".into(), pronunciations: vec![] },
            TranscriptWord { written: "at".into(), pronunciations: vec![] },
        ];
        let seg = |phoneme, start, end| PhoneSegment { phoneme, start, end };
        let phones = vec![
            WordPhone { segment: seg(Phoneme::B, 0.1, 0.2), word: Some(0) },
            WordPhone { segment: seg(Phoneme::N, 0.2, 0.3), word: Some(0) },
            WordPhone { segment: seg(Phoneme::SIL, 0.3, 0.35), word: None },
            WordPhone { segment: seg(Phoneme::AE, 0.4, 0.5), word: Some(1) },
        ];
        let u = assemble(phones, &words, 1.0).unwrap();
        let labels: Vec<_> = u.alignment.segments().iter().map(|s| (s.phoneme, s.start, s.end)).collect();
        assert_eq!(
            labels,
            vec![
                (Phoneme::SIL, 0.0, 0.1),
                (Phoneme::B, 0.1, 0.2),
                (Phoneme::N, 0.2, 0.3),
                (Phoneme::SIL, 0.3, 0.4),
                (Phoneme::AE, 0.4, 0.5),
                (Phoneme::SIL, 0.5, 1.0),
            ]
        );
        let w: Vec<_> = u.words.iter().map(|w| (w.word.as_str(), w.start, w.end)).collect();
        assert_eq!(
            w,
            vec![("", 0.0, 0.1), ("bin", 0.1, 0.3), ("", 0.3, 0.4), ("at", 0.4, 0.5), ("", 0.5, 1.0)]
        );
    }
}
