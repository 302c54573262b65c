//! Shared helpers: the parsed dictionary (once per test binary), GRID loading, small builders.

use std::path::Path;
use std::sync::OnceLock;

use triseme_core::{Alignment, PhoneSegment, Phoneme, WordSegment};
use triseme_lexicon::Dictionary;

/// One training utterance as `DurationModel::fit` takes it.
pub type Utterance = (Alignment, Option<Vec<WordSegment>>);

/// The embedded CMU dictionary, parsed once.
pub fn dict() -> &'static Dictionary {
    static DICT: OnceLock<Dictionary> = OnceLock::new();
    DICT.get_or_init(Dictionary::cmudict)
}

pub use triseme_testdata::{fixture_dir, require_shared_dir, utterances as manifest_ids};

/// Every utterance's phones and words, in manifest order.
pub fn load_grid(dir: &Path) -> Vec<(String, Utterance)> {
    manifest_ids(dir)
        .into_iter()
        .map(|id| {
            let path = dir.join("utterances").join(format!("{id}.TextGrid"));
            let t = triseme_formats::read_textgrid_transcript(&path).expect("TextGrid reads");
            (id, (t.phones, t.words))
        })
        .collect()
}

/// An utterance from words of `(word, [(phoneme, seconds)])`, with `lead`/`trail` silence and
/// an empty word label for each silence, as GRID's TextGrids have.
pub fn utterance(lead: f64, words: &[(&str, &[(Phoneme, f64)])], trail: f64) -> Utterance {
    let mut phones = Vec::new();
    let mut ws = Vec::new();
    let mut t = 0.0;
    let sil = |t: &mut f64, d: f64, phones: &mut Vec<PhoneSegment>, ws: &mut Vec<WordSegment>| {
        if d > 0.0 {
            phones.push(PhoneSegment { phoneme: Phoneme::SIL, start: *t, end: *t + d });
            ws.push(WordSegment { word: String::new(), start: *t, end: *t + d });
            *t += d;
        }
    };
    sil(&mut t, lead, &mut phones, &mut ws);
    for (word, ps) in words {
        let start = t;
        for &(p, d) in *ps {
            phones.push(PhoneSegment { phoneme: p, start: t, end: t + d });
            t += d;
        }
        ws.push(WordSegment { word: (*word).to_owned(), start, end: t });
    }
    sil(&mut t, trail, &mut phones, &mut ws);
    (Alignment::new(phones).expect("valid test alignment"), Some(ws))
}

/// Symbols of phonemes, space-separated.
pub fn symbols(ps: impl IntoIterator<Item = Phoneme>) -> String {
    ps.into_iter().map(Phoneme::symbol).collect::<Vec<_>>().join(" ")
}
