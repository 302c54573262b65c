//! Phone label sets other tools write, mapped to the [`Phoneme`] inventory: ARPAbet (with
//! stress digits, as CMUdict, P2FA, FAVE, MFA's `english_us_arpa` and Gentle write it), IPA
//! (MFA 2.x's `english_mfa` inventory, and the IPA that eSpeak NG and Piper print) and
//! SAMPA / X-SAMPA for English (WebMAUS, SPPAS, Festival voices).
//!
//! Pauses and noise are shared by every set: the pause labels (`sil`, `sp`, `#`, `<p:>`, ...)
//! are [`Phoneme::SIL`]; the spoken-noise labels ([`SPOKEN_NOISE_LABELS`]: MFA's `spn`, Kaldi's
//! `<unk>`, SPPAS's `*`, ...) are [`Phoneme::PIT`], the paper's neutral, slightly open face,
//! because someone is speaking there (an out-of-vocabulary word, a laugh) and a closed mouth
//! would be wrong. The mapping tables and their sources are in `docs/formats.md`.

use std::fmt;
use std::str::FromStr;

use crate::phoneme::{Phoneme, PhonemeError};

/// A phone label set.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum LabelSet {
    /// ARPAbet, case-insensitive, stress digits stripped, TIMIT's extras included.
    Arpabet,
    /// IPA (Unicode), as MFA's `english_mfa` model, eSpeak NG and Piper write it.
    Ipa,
    /// SAMPA / X-SAMPA for English (case-sensitive: `T` is /θ/, `t` is /t/).
    Sampa,
}

impl LabelSet {
    /// Every set, in the order auto-detection prefers them.
    pub const ALL: [LabelSet; 3] = [LabelSet::Arpabet, LabelSet::Ipa, LabelSet::Sampa];

    /// The name used on the command line: `arpabet`, `ipa`, `sampa`.
    pub const fn name(self) -> &'static str {
        match self {
            LabelSet::Arpabet => "arpabet",
            LabelSet::Ipa => "ipa",
            LabelSet::Sampa => "sampa",
        }
    }

    /// Maps one label of this set to a phoneme; see the module docs. The error names the
    /// label; [`LabelSet::closest`] gives suggestions.
    pub fn parse(self, label: &str) -> Result<Phoneme, PhonemeError> {
        let trimmed = label.trim();
        if let Some(p) = shared(trimmed) {
            return Ok(p);
        }
        let found = match self {
            LabelSet::Arpabet => return Phoneme::parse_label(label),
            LabelSet::Ipa => ipa(trimmed),
            LabelSet::Sampa => sampa(trimmed),
        };
        found.ok_or_else(|| PhonemeError { label: label.to_owned() })
    }

    /// Up to `n` labels of this set closest to `label` (edit distance on characters, ties in
    /// table order), for error messages.
    pub fn closest(self, label: &str, n: usize) -> Vec<&'static str> {
        let candidates: Vec<&'static str> = match self {
            LabelSet::Arpabet => Phoneme::ALL
                .iter()
                .filter(|p| !matches!(p, Phoneme::PIT))
                .map(|p| if p.is_silence() { "sil" } else { p.symbol() })
                .collect(),
            LabelSet::Ipa => IPA.iter().map(|(s, _)| *s).collect(),
            LabelSet::Sampa => SAMPA.iter().map(|(s, _)| *s).collect(),
        };
        let key: Vec<char> = match self {
            LabelSet::Arpabet => label.trim().to_ascii_uppercase().chars().collect(),
            _ => label.trim().chars().collect(),
        };
        let mut scored: Vec<(usize, usize, usize, &'static str)> = candidates
            .into_iter()
            .enumerate()
            .map(|(i, c)| {
                let cmp: Vec<char> = match self {
                    LabelSet::Arpabet => c.to_ascii_uppercase().chars().collect(),
                    _ => c.chars().collect(),
                };
                let folded: Vec<char> = cmp.iter().flat_map(|c| c.to_lowercase()).collect();
                let key_folded: Vec<char> = key.iter().flat_map(|c| c.to_lowercase()).collect();
                (edit_distance(&key_folded, &folded), edit_distance(&key, &cmp), i, c)
            })
            .collect();
        scored.sort();
        let mut out: Vec<&'static str> = Vec::with_capacity(n);
        for (_, _, _, c) in scored {
            if !out.contains(&c) {
                out.push(c);
            }
            if out.len() == n {
                break;
            }
        }
        out
    }
}

impl fmt::Display for LabelSet {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for LabelSet {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        LabelSet::ALL
            .into_iter()
            .find(|l| {
                l.name().eq_ignore_ascii_case(s.trim())
                    || (s.trim().eq_ignore_ascii_case("x-sampa") && *l == LabelSet::Sampa)
            })
            .ok_or_else(|| format!("unknown label set {s:?} (expected arpabet, ipa or sampa)"))
    }
}

/// Labels written for spoken noise or unknown speech, compared after trimming and
/// lower-casing: they map to [`Phoneme::PIT`] in every set (neutral speech, not silence).
pub const SPOKEN_NOISE_LABELS: &[&str] = &[
    "spn",
    "+spn+",
    "<spn>",
    "[spn]",
    "<unk>",
    "[unk]",
    "unk",
    "<oov>",
    "oov",
    "+noise+",
    "<noise>",
    "[noise]",
    "noise",
    "<v-noise>",
    "[laughter]",
    "<laugh>",
    "+laugh+",
    "<usb>",
    "*",
    "@@",
    "gb",
];

/// Pause labels of the sets beyond ARPAbet's (which [`Phoneme::parse_label`] knows): SPPAS's
/// `#` and `+`, (Web)MAUS's `<p:>`, `<p>` and `<nib>` (non-human noise), X-SAMPA's `_`,
/// eSpeak NG's `_:`.
const EXTRA_PAUSES: &[&str] = &["#", "+", "<p:>", "<p>", "<nib>", "_", "_:", "silence", "<sil>", "pause"];

/// Pauses and noise, the same in every set.
fn shared(label: &str) -> Option<Phoneme> {
    let lower = label.to_lowercase();
    if SPOKEN_NOISE_LABELS.contains(&lower.as_str()) {
        return Some(Phoneme::PIT);
    }
    if lower.is_empty()
        || EXTRA_PAUSES.contains(&lower.as_str())
        || crate::SILENCE_LABELS.contains(&lower.as_str())
    {
        return Some(Phoneme::SIL);
    }
    None
}

/// Whether `label` is a spoken-noise label (see [`SPOKEN_NOISE_LABELS`]).
pub fn is_spoken_noise(label: &str) -> bool {
    SPOKEN_NOISE_LABELS.contains(&label.trim().to_lowercase().as_str())
}

use Phoneme as P;

/// IPA symbols (after [`ipa_base`]: length, aspiration, palatalisation, labialisation, stress
/// and tie bars removed) and their phonemes. MFA `english_mfa` writes `aj aw ej ow ɔj` for the
/// diphthongs, `tʃ dʒ` for the affricates, `ɫ` for dark l, `ɾ` for the flap, `ɚ ɝ` for the
/// r-coloured vowels.
const IPA: &[(&str, Phoneme)] = &[
    ("i", P::IY),
    ("ɪ", P::IH),
    ("ɨ", P::IX),
    ("ᵻ", P::IX),
    ("œ", P::ER),
    ("ø", P::ER),
    ("e", P::EY),
    ("ɛ", P::EH),
    ("æ", P::AE),
    ("a", P::AA),
    ("ɑ", P::AA),
    ("ɒ", P::AA),
    ("ɐ", P::AH),
    ("ʌ", P::AH),
    ("ə", P::AX),
    ("ɚ", P::AXR),
    ("ɝ", P::ER),
    ("ɜ", P::ER),
    ("ɔ", P::AO),
    ("o", P::OW),
    ("ɵ", P::OW),
    ("ʊ", P::UH),
    ("u", P::UW),
    ("ʉ", P::UX),
    ("y", P::UW),
    ("aj", P::AY),
    ("ai", P::AY),
    ("aɪ", P::AY),
    ("ɑɪ", P::AY),
    ("aw", P::AW),
    ("au", P::AW),
    ("aʊ", P::AW),
    ("ej", P::EY),
    ("ei", P::EY),
    ("eɪ", P::EY),
    ("ow", P::OW),
    ("ou", P::OW),
    ("oʊ", P::OW),
    ("əw", P::OW),
    ("əʊ", P::OW),
    ("ɔj", P::OY),
    ("ɔɪ", P::OY),
    ("oj", P::OY),
    ("oɪ", P::OY),
    ("ɪə", P::IH),
    ("iə", P::IY),
    ("ɛə", P::EH),
    ("eə", P::EH),
    ("ʊə", P::UH),
    ("p", P::P),
    ("b", P::B),
    ("t", P::T),
    ("d", P::D),
    ("ɾ", P::DX),
    ("ɾ̃", P::NX),
    ("k", P::K),
    ("c", P::K),
    ("ɡ", P::G),
    ("g", P::G),
    ("ɟ", P::G),
    ("ʔ", P::Q),
    ("m", P::M),
    ("ɱ", P::M),
    ("m̩", P::EM),
    ("n", P::N),
    ("n̩", P::EN),
    ("ɲ", P::N),
    ("ŋ", P::NG),
    ("f", P::F),
    ("v", P::V),
    ("ʋ", P::V),
    ("θ", P::TH),
    ("ð", P::DH),
    ("s", P::S),
    ("z", P::Z),
    ("ʃ", P::SH),
    ("ʒ", P::ZH),
    ("h", P::HH),
    ("ɦ", P::HH),
    ("ç", P::HH),
    ("x", P::HH),
    ("tʃ", P::CH),
    ("ʧ", P::CH),
    ("dʒ", P::JH),
    ("ʤ", P::JH),
    ("l", P::L),
    ("ɫ", P::L),
    ("ʎ", P::L),
    ("l̩", P::EL),
    ("ɫ̩", P::EL),
    ("ɹ", P::R),
    ("r", P::R),
    ("ɻ", P::R),
    ("w", P::W),
    ("ʍ", P::WH),
    ("j", P::Y),
];

/// Modifier letters and combining marks that do not change the viseme: length `ː ˑ`,
/// aspiration `ʰ`, palatalisation `ʲ`, labialisation `ʷ`, stress `ˈ ˌ`, tie bars, dental,
/// unreleased, devoiced, advanced/retracted, nasalised and non-syllabic marks.
fn is_ipa_modifier(c: char) -> bool {
    matches!(
        c,
        'ː' | 'ˑ'
            | 'ʰ'
            | 'ʲ'
            | 'ʷ'
            | 'ˈ'
            | 'ˌ'
            | '\u{0361}'
            | '\u{035C}'
            | '\u{032A}'
            | '\u{031A}'
            | '\u{0325}'
            | '\u{030A}'
            | '\u{031F}'
            | '\u{0320}'
            | '\u{0303}'
            | '\u{032F}'
            | '\u{0334}'
            | '\u{02DE}'
            | ':'
            | '\''
    )
}

fn ipa_lookup(s: &str) -> Option<Phoneme> {
    IPA.iter().find(|(k, _)| *k == s).map(|(_, p)| *p)
}

/// The IPA label without modifiers (see [`is_ipa_modifier`]); `˞` (rhoticity) after a schwa
/// makes `ɚ`, after `ɜ` makes `ɝ`.
fn ipa_base(label: &str) -> String {
    let mut out = String::with_capacity(label.len());
    for c in label.chars() {
        if c == '\u{02DE}' {
            // ə˞ → ɚ, ɜ˞ → ɝ.
            if out.ends_with('ə') {
                out.pop();
                out.push('ɚ');
            } else if out.ends_with('ɜ') {
                out.pop();
                out.push('ɝ');
            }
            continue;
        }
        if !is_ipa_modifier(c) {
            out.push(c);
        }
    }
    out
}

fn ipa(label: &str) -> Option<Phoneme> {
    if label.is_empty() {
        return Some(P::SIL);
    }
    if let Some(p) = ipa_lookup(label) {
        return Some(p);
    }
    let base = ipa_base(label);
    if let Some(p) = ipa_lookup(&base) {
        return Some(p);
    }
    // A syllabic mark on another consonant: the consonant.
    let plain: String = base.chars().filter(|&c| c != '\u{0329}' && c != '\u{030D}').collect();
    ipa_lookup(&plain)
}

/// SAMPA for English (Wells) and the X-SAMPA spellings that differ, with SPPAS's and
/// (Web)MAUS's English variants (`3:r`, `@r`, `Ar`).
const SAMPA: &[(&str, Phoneme)] = &[
    ("i:", P::IY),
    ("i", P::IY),
    ("I", P::IH),
    ("e", P::EH),
    ("E", P::EH),
    ("{", P::AE),
    ("a", P::AA),
    ("A:", P::AA),
    ("A", P::AA),
    ("Q", P::AA),
    ("V", P::AH),
    ("6", P::AH),
    ("@", P::AX),
    ("@`", P::AXR),
    ("@r", P::AXR),
    ("3:", P::ER),
    ("3", P::ER),
    ("3`", P::ER),
    ("3:r", P::ER),
    ("3r", P::ER),
    ("O:", P::AO),
    ("O", P::AO),
    ("o:", P::OW),
    ("o", P::OW),
    ("U", P::UH),
    ("u:", P::UW),
    ("u", P::UW),
    ("}", P::UX),
    ("}:", P::UX),
    ("1", P::IX),
    ("eI", P::EY),
    ("ei", P::EY),
    ("aI", P::AY),
    ("ai", P::AY),
    ("OI", P::OY),
    ("Oi", P::OY),
    ("@U", P::OW),
    ("oU", P::OW),
    ("ou", P::OW),
    ("aU", P::AW),
    ("au", P::AW),
    ("I@", P::IH),
    ("i@", P::IY),
    ("e@", P::EH),
    ("E@", P::EH),
    ("U@", P::UH),
    ("p", P::P),
    ("b", P::B),
    ("t", P::T),
    ("d", P::D),
    ("4", P::DX),
    ("k", P::K),
    ("g", P::G),
    ("?", P::Q),
    ("tS", P::CH),
    ("dZ", P::JH),
    ("f", P::F),
    ("v", P::V),
    ("T", P::TH),
    ("D", P::DH),
    ("s", P::S),
    ("z", P::Z),
    ("S", P::SH),
    ("Z", P::ZH),
    ("h", P::HH),
    ("x", P::HH),
    ("m", P::M),
    ("m=", P::EM),
    ("n", P::N),
    ("n=", P::EN),
    ("N", P::NG),
    ("l", P::L),
    ("5", P::L),
    ("l=", P::EL),
    ("r", P::R),
    ("r\\", P::R),
    ("R", P::R),
    ("w", P::W),
    ("W", P::WH),
    ("j", P::Y),
];

fn sampa_lookup(s: &str) -> Option<Phoneme> {
    SAMPA.iter().find(|(k, _)| *k == s).map(|(_, p)| *p)
}

fn sampa(label: &str) -> Option<Phoneme> {
    if label.is_empty() {
        return Some(P::SIL);
    }
    if let Some(p) = sampa_lookup(label) {
        return Some(p);
    }
    // Stress marks and X-SAMPA diacritics that do not change the viseme: `"` and `%` (stress),
    // `_h` (aspiration), `_j`, `_w`, `_0` (devoiced), `:` (length), `'` (palatalised).
    let mut s = label.trim_start_matches(['"', '%', '\'']).to_owned();
    for d in ["_h", "_j", "_w", "_0", "_d", "_}", "_~", "'"] {
        s = s.replace(d, "");
    }
    if let Some(p) = sampa_lookup(&s) {
        return Some(p);
    }
    let no_length = s.replace(':', "");
    sampa_lookup(&no_length)
}

/// Levenshtein distance on characters.
fn edit_distance(a: &[char], b: &[char]) -> usize {
    let mut prev: Vec<usize> = (0..=b.len()).collect();
    let mut cur = vec![0; b.len() + 1];
    for (i, ca) in a.iter().enumerate() {
        cur[0] = i + 1;
        for (j, cb) in b.iter().enumerate() {
            let sub = prev[j] + usize::from(ca != cb);
            cur[j + 1] = sub.min(prev[j + 1] + 1).min(cur[j] + 1);
        }
        std::mem::swap(&mut prev, &mut cur);
    }
    prev[b.len()]
}

/// The label sets under which every label of `labels` maps, in [`LabelSet::ALL`] order.
pub fn sets_accepting<'a>(labels: impl IntoIterator<Item = &'a str> + Clone) -> Vec<LabelSet> {
    LabelSet::ALL.into_iter().filter(|set| labels.clone().into_iter().all(|l| set.parse(l).is_ok())).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn edit_distance_basics() {
        let c = |s: &str| s.chars().collect::<Vec<_>>();
        assert_eq!(edit_distance(&c("kitten"), &c("sitting")), 3);
        assert_eq!(edit_distance(&c(""), &c("ab")), 2);
        assert_eq!(edit_distance(&c("ɑ"), &c("ɑ")), 0);
    }

    /// MFA 2.x's `english_mfa` phone set (the US and UK dictionaries' inventory, as listed on
    /// the model card) maps completely.
    #[test]
    fn english_mfa_inventory_maps() {
        let inventory = "aj aw b bʲ c cʰ cʷ d dʒ dʲ ej f fʲ h i iː j k kʰ kʷ l m mʲ m̩ n n̩ ow p pʰ pʲ pʷ s t tʃ \
                         tʰ tʲ tʷ v vʲ w z æ ç ð ŋ ɐ ɑ ɑː ɒ ɒː ɔj ə ɚ ɛ ɝ ɟ ɟʷ ɡ ɡʷ ɪ ɫ ɫ̩ ɲ ɹ ɾ ɾʲ ɾ̃ ʃ ʉ \
                         ʉː ʊ ʎ ʒ ʔ θ e eː o oː ɛː ɜ ɜː ɔ ɔː əw ʋ ɪə ɛə ʊə";
        for label in inventory.split_whitespace() {
            assert!(LabelSet::Ipa.parse(label).is_ok(), "{label}");
        }
        assert_eq!(LabelSet::Ipa.parse("tʲ"), Ok(P::T));
        assert_eq!(LabelSet::Ipa.parse("ɫ̩"), Ok(P::EL));
        assert_eq!(LabelSet::Ipa.parse("t͡ʃ"), Ok(P::CH));
        assert_eq!(LabelSet::Ipa.parse("ˈaɪ"), Ok(P::AY));
    }

    #[test]
    fn sampa_is_case_sensitive_and_arpabet_is_not() {
        assert_eq!(LabelSet::Sampa.parse("T"), Ok(P::TH));
        assert_eq!(LabelSet::Sampa.parse("t"), Ok(P::T));
        assert_eq!(LabelSet::Arpabet.parse("t"), Ok(P::T));
        assert_eq!(LabelSet::Arpabet.parse("T"), Ok(P::T));
        assert_eq!(LabelSet::Sampa.parse("3:r"), Ok(P::ER));
        assert_eq!(LabelSet::Sampa.parse("\"i:"), Ok(P::IY));
        assert!(LabelSet::Sampa.parse("AA1").is_err());
    }

    #[test]
    fn pauses_and_noise_are_shared() {
        for set in LabelSet::ALL {
            assert_eq!(set.parse("<p:>"), Ok(P::SIL), "{set}");
            assert_eq!(set.parse("#"), Ok(P::SIL), "{set}");
            assert_eq!(set.parse("sil"), Ok(P::SIL), "{set}");
            assert_eq!(set.parse(""), Ok(P::SIL), "{set}");
            assert_eq!(set.parse("spn"), Ok(P::PIT), "{set}");
            assert_eq!(set.parse("<unk>"), Ok(P::PIT), "{set}");
        }
    }

    #[test]
    fn suggestions_are_close() {
        assert_eq!(LabelSet::Arpabet.closest("AHH", 1), vec!["AH"]);
        assert!(LabelSet::Ipa.closest("ɑ̈", 3).contains(&"ɑ"));
        assert_eq!(LabelSet::Arpabet.closest("PT", 3).len(), 3);
        assert_eq!(LabelSet::Sampa.closest("K", 1), vec!["k"]);
    }

    #[test]
    fn detection_prefers_arpabet_then_ipa() {
        assert_eq!(sets_accepting(["s", "ih", "z"]), vec![LabelSet::Arpabet]);
        assert_eq!(sets_accepting(["m", "ɑ", "tʲ"]), vec![LabelSet::Ipa]);
        assert_eq!(sets_accepting(["D", "@", "eI"]), vec![LabelSet::Sampa]);
    }

    #[test]
    fn every_table_entry_parses_to_its_phoneme() {
        for (s, p) in IPA {
            assert_eq!(LabelSet::Ipa.parse(s), Ok(*p), "ipa {s}");
        }
        for (s, p) in SAMPA {
            assert_eq!(LabelSet::Sampa.parse(s), Ok(*p), "sampa {s}");
        }
    }
}
