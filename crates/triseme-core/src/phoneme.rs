//! The phoneme inventory: ARPAbet, the TIMIT extras the paper's Table 1 uses, and the two
//! pseudo-phonemes SIL (silence) and PIT (the paper's neutral "non-viseme").

use std::fmt;
use std::str::FromStr;

use serde::{Deserialize, Serialize};

/// A label that is not a phoneme this crate knows.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error(
    "unknown phoneme label {label:?} (expected an ARPAbet symbol such as AH, AH0 or a silence label such as sil)"
)]
#[non_exhaustive]
pub struct PhonemeError {
    /// The label exactly as it was given.
    pub label: String,
}

impl PhonemeError {
    /// An error for `label`.
    pub fn new(label: impl Into<String>) -> PhonemeError {
        PhonemeError { label: label.into() }
    }
}

/// Broad phonetic class, used by plots and by fallbacks.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
pub enum PhonemeClass {
    /// Monophthongs, diphthongs and r-coloured vowels.
    Vowel,
    /// Stops, fricatives, affricates, nasals, liquids, glides.
    Consonant,
    /// Silence (`SIL`).
    Silence,
    /// The neutral pseudo-viseme `PIT`.
    Neutral,
}

macro_rules! phonemes {
    ($( $(#[$doc:meta])* $name:ident = $sym:literal, $class:ident, $proxy:ident; )*) => {
        /// One phoneme. The symbol set is ARPAbet (upper case, no stress digits) plus the
        /// paper's extras: TIMIT's `DX`, `IX`, `AX`, `AXR`, the silence `SIL` and the
        /// neutral pseudo-viseme `PIT`.
        #[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
        #[non_exhaustive]
        pub enum Phoneme {
            $( $(#[$doc])* $name, )*
        }

        impl Phoneme {
            /// Every phoneme, in declaration order (vowels, consonants, then SIL and PIT).
            pub const ALL: &'static [Phoneme] = &[ $( Phoneme::$name, )* ];

            /// The canonical upper-case symbol, e.g. `"AH"`.
            pub const fn symbol(self) -> &'static str {
                match self { $( Phoneme::$name => $sym, )* }
            }

            /// Broad phonetic class.
            pub const fn class(self) -> PhonemeClass {
                match self { $( Phoneme::$name => PhonemeClass::$class, )* }
            }

            /// The phoneme of the paper's Table 1 that stands in for this one. Every symbol of
            /// Table 1 maps to itself; the ARPAbet symbols the paper does not list map to their
            /// closest listed relative (syllabic `EL` → `L`, `UX` → `UW`, `Q` → `PIT`, ...).
            pub const fn table1_proxy(self) -> Phoneme {
                match self { $( Phoneme::$name => Phoneme::$proxy, )* }
            }

            fn from_symbol(s: &str) -> Option<Phoneme> {
                match s { $( $sym => Some(Phoneme::$name), )* _ => None }
            }
        }
    };
}

phonemes! {
    /// /ɑ/ as in *father*.
    AA = "AA", Vowel, AA;
    /// /æ/ as in *at*.
    AE = "AE", Vowel, AE;
    /// /ʌ/ as in *hut*.
    AH = "AH", Vowel, AH;
    /// /ɔ/ as in *ought*.
    AO = "AO", Vowel, AO;
    /// /aʊ/ as in *cow*.
    AW = "AW", Vowel, AW;
    /// /ə/ schwa (TIMIT).
    AX = "AX", Vowel, AX;
    /// /ɚ/ r-coloured schwa (TIMIT).
    AXR = "AXR", Vowel, AXR;
    /// /aɪ/ as in *hide*.
    AY = "AY", Vowel, AY;
    /// /ɛ/ as in *Ed*.
    EH = "EH", Vowel, EH;
    /// /ɝ/ as in *hurt*.
    ER = "ER", Vowel, ER;
    /// /eɪ/ as in *ate*.
    EY = "EY", Vowel, EY;
    /// /ɪ/ as in *it*.
    IH = "IH", Vowel, IH;
    /// /ɨ/ reduced *i* (TIMIT).
    IX = "IX", Vowel, IX;
    /// /i/ as in *eat*.
    IY = "IY", Vowel, IY;
    /// /oʊ/ as in *oat*.
    OW = "OW", Vowel, OW;
    /// /ɔɪ/ as in *toy*.
    OY = "OY", Vowel, OY;
    /// /ʊ/ as in *hood*.
    UH = "UH", Vowel, UH;
    /// /u/ as in *two*.
    UW = "UW", Vowel, UW;
    /// /ʉ/ fronted *u* (TIMIT); Table 1 proxy `UW`.
    UX = "UX", Vowel, UW;
    /// /b/.
    B = "B", Consonant, B;
    /// /tʃ/ as in *cheese*.
    CH = "CH", Consonant, CH;
    /// /d/.
    D = "D", Consonant, D;
    /// /ð/ as in *thee*.
    DH = "DH", Consonant, DH;
    /// /ɾ/ flap (TIMIT).
    DX = "DX", Consonant, DX;
    /// Syllabic /l̩/; Table 1 proxy `L`.
    EL = "EL", Consonant, L;
    /// Syllabic /m̩/; Table 1 proxy `M`.
    EM = "EM", Consonant, M;
    /// Syllabic /n̩/; Table 1 proxy `N`.
    EN = "EN", Consonant, N;
    /// /f/.
    F = "F", Consonant, F;
    /// /g/.
    G = "G", Consonant, G;
    /// /h/.
    HH = "HH", Consonant, HH;
    /// /dʒ/ as in *gee*.
    JH = "JH", Consonant, JH;
    /// /k/.
    K = "K", Consonant, K;
    /// /l/.
    L = "L", Consonant, L;
    /// /m/.
    M = "M", Consonant, M;
    /// /n/.
    N = "N", Consonant, N;
    /// /ŋ/ as in *ping*.
    NG = "NG", Consonant, NG;
    /// Nasal flap /ɾ̃/ (TIMIT); Table 1 proxy `N`.
    NX = "NX", Consonant, N;
    /// /p/.
    P = "P", Consonant, P;
    /// Glottal stop /ʔ/ (TIMIT); no lip gesture, Table 1 proxy `PIT`.
    Q = "Q", Consonant, PIT;
    /// /r/.
    R = "R", Consonant, R;
    /// /s/.
    S = "S", Consonant, S;
    /// /ʃ/ as in *she*.
    SH = "SH", Consonant, SH;
    /// /t/.
    T = "T", Consonant, T;
    /// /θ/ as in *theta*.
    TH = "TH", Consonant, TH;
    /// /v/.
    V = "V", Consonant, V;
    /// /w/.
    W = "W", Consonant, W;
    /// /ʍ/ as in *which*; Table 1 proxy `W`.
    WH = "WH", Consonant, W;
    /// /j/ as in *yield*.
    Y = "Y", Consonant, Y;
    /// /z/.
    Z = "Z", Consonant, Z;
    /// /ʒ/ as in *seizure*.
    ZH = "ZH", Consonant, ZH;
    /// Silence.
    SIL = "SIL", Silence, SIL;
    /// The paper's neutral head (slightly open mouth): the bottom of the substitution graph.
    PIT = "PIT", Neutral, PIT;
}

/// Labels that aligners and corpora write for silence or non-speech, compared after
/// trimming and lower-casing. The empty label is silence too.
pub const SILENCE_LABELS: &[&str] =
    &["sil", "sp", "<sil>", "<s>", "</s>", "h#", "pau", "epi", "+nsn+", "+breath+", "+cough+"];

/// TIMIT spellings that are not ARPAbet symbols but name one (compared lower-case).
const ALIASES: &[(&str, Phoneme)] =
    &[("ax-h", Phoneme::AX), ("axh", Phoneme::AX), ("eng", Phoneme::NG), ("hv", Phoneme::HH)];

impl Phoneme {
    /// Parses a phone label as aligners write it.
    ///
    /// * case-insensitive (`ah`, `Ah`, `AH`);
    /// * one trailing stress digit `0`, `1` or `2` is stripped (`AH0` → `AH`);
    /// * the silence labels in [`SILENCE_LABELS`] and the empty label map to [`Phoneme::SIL`];
    /// * the spoken-noise labels in [`SPOKEN_NOISE_LABELS`](crate::SPOKEN_NOISE_LABELS)
    ///   (`spn`, `<unk>`, ...) map to [`Phoneme::PIT`]: someone speaks there, so the face is
    ///   the neutral, slightly open one, not closed silence;
    /// * TIMIT's `ax-h`, `eng` and `hv` map to `AX`, `NG`, `HH`;
    /// * anything else is a [`PhonemeError`] naming the label.
    pub fn parse_label(label: &str) -> Result<Phoneme, PhonemeError> {
        let trimmed = label.trim();
        let lower = trimmed.to_ascii_lowercase();
        if lower.is_empty() || SILENCE_LABELS.contains(&lower.as_str()) {
            return Ok(Phoneme::SIL);
        }
        if crate::labels::SPOKEN_NOISE_LABELS.contains(&lower.as_str()) {
            return Ok(Phoneme::PIT);
        }
        if let Some(&(_, p)) = ALIASES.iter().find(|(a, _)| *a == lower) {
            return Ok(p);
        }
        let upper = trimmed.to_ascii_uppercase();
        if let Some(p) = Phoneme::from_symbol(&upper) {
            return Ok(p);
        }
        let stripped = upper.strip_suffix(['0', '1', '2']);
        if let Some(p) = stripped.and_then(Phoneme::from_symbol) {
            // Stress marks only make sense on vowels; `S1` is not a phoneme.
            if p.class() == PhonemeClass::Vowel {
                return Ok(p);
            }
        }
        Err(PhonemeError { label: label.to_owned() })
    }

    /// True for [`Phoneme::SIL`].
    pub const fn is_silence(self) -> bool {
        matches!(self, Phoneme::SIL)
    }

    /// True for vowels.
    pub fn is_vowel(self) -> bool {
        self.class() == PhonemeClass::Vowel
    }
}

impl fmt::Display for Phoneme {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.symbol())
    }
}

impl FromStr for Phoneme {
    type Err = PhonemeError;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        Phoneme::parse_label(s)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn symbols_round_trip() {
        for &p in Phoneme::ALL {
            assert_eq!(Phoneme::parse_label(p.symbol()), Ok(p));
            assert_eq!(Phoneme::parse_label(&p.symbol().to_lowercase()), Ok(p));
        }
    }
}
