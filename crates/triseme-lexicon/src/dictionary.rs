//! The pronouncing dictionary: the embedded CMU Pronouncing Dictionary (or any file in its
//! layout), parsed once into a flat arena of phones.

use std::collections::HashMap;
use std::fmt;
use std::hash::{BuildHasherDefault, Hasher};

use serde::{Deserialize, Serialize};
use triseme_core::{Phoneme, PhonemeClass, PhonemeError};

use crate::LexiconError;

/// The CMU Pronouncing Dictionary as vendored in `data/cmudict.dict` (see `data/README.md`
/// for its source and version).
pub const CMUDICT: &str = include_str!("../data/cmudict.dict");

/// The CMU Pronouncing Dictionary's licence. Binaries that embed [`CMUDICT`] must reproduce it.
pub const CMUDICT_LICENSE: &str = include_str!("../data/LICENSE");

/// The origin that errors name for the embedded dictionary.
pub const CMUDICT_ORIGIN: &str = "<embedded cmudict>";

/// Lexical stress of a vowel, as the dictionary's digit writes it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
pub enum Stress {
    /// `0`: unstressed.
    Unstressed,
    /// `1`: primary stress.
    Primary,
    /// `2`: secondary stress.
    Secondary,
}

/// One phone of a pronunciation: the phoneme and, for vowels, the stress the dictionary gives.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub struct Phone {
    /// The phoneme (stress digit stripped).
    pub phoneme: Phoneme,
    /// The stress digit of a vowel; `None` for consonants and for vowels written without one.
    pub stress: Option<Stress>,
}

impl fmt::Display for Phone {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.phoneme.symbol())?;
        match self.stress {
            Some(Stress::Unstressed) => f.write_str("0"),
            Some(Stress::Primary) => f.write_str("1"),
            Some(Stress::Secondary) => f.write_str("2"),
            None => Ok(()),
        }
    }
}

/// FNV-1a: the dictionary's keys are short, and SipHash (the std default, which resists
/// hash flooding) made hashing a large part of the parse. A dictionary is trusted data.
#[derive(Clone, Copy)]
struct Fnv(u64);

impl Default for Fnv {
    fn default() -> Self {
        Fnv(0xcbf2_9ce4_8422_2325)
    }
}

impl Hasher for Fnv {
    fn finish(&self) -> u64 {
        self.0
    }
    fn write(&mut self, bytes: &[u8]) {
        for &b in bytes {
            self.0 = (self.0 ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01b3);
        }
    }
}

type FastMap<K, V> = HashMap<K, V, BuildHasherDefault<Fnv>>;

/// Where a word's entry sits in the arenas: `count` variants from `first`.
#[derive(Debug, Clone, Copy)]
struct Entry {
    first: u32,
    count: u32,
}

/// A pronouncing dictionary: lower-case words to one or more pronunciations, in the order of
/// their variant numbers (`word`, `word(2)`, `word(3)`, ...).
///
/// Parsing the embedded CMU dictionary takes tens of milliseconds (see `docs/text.md` for the
/// measured figure); parse it once and share the value.
#[derive(Clone)]
pub struct Dictionary {
    origin: String,
    index: FastMap<Box<str>, Entry>,
    /// `(start, len)` of each variant in `phones`, grouped per word.
    variants: Vec<(u32, u32)>,
    phones: Vec<Phone>,
}

impl fmt::Debug for Dictionary {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("Dictionary")
            .field("origin", &self.origin)
            .field("words", &self.index.len())
            .field("pronunciations", &self.variants.len())
            .finish()
    }
}

/// A word written with an explicit variant, `word(2)`: the base and the 1-based variant.
pub(crate) fn split_variant(word: &str) -> (&str, Option<usize>) {
    if let Some(body) = word.strip_suffix(')')
        && let Some(open) = body.rfind('(')
    {
        let digits = &body[open + 1..];
        if !digits.is_empty() && digits.len() <= 3 && digits.bytes().all(|b| b.is_ascii_digit()) {
            let n: usize = digits.parse().unwrap_or(0);
            if n >= 1 && open > 0 {
                return (&body[..open], Some(n));
            }
        }
    }
    (word, None)
}

/// The dictionary key of a word: lower case, typographic apostrophes (`’ ‘ ʼ`) made ASCII,
/// and leading/trailing characters other than letters, digits and apostrophes removed
/// (`"Don’t,"` → `don't`). Interior punctuation is kept (`a.m`, `x-ray`).
pub fn normalize_word(word: &str) -> String {
    let mapped: String = word
        .chars()
        .map(|c| match c {
            '\u{2019}' | '\u{2018}' | '\u{02BC}' | '`' | '\u{00B4}' => '\'',
            c => c,
        })
        .collect();
    let keep = |c: char| c.is_alphanumeric() || c == '\'';
    mapped.trim_matches(|c: char| !keep(c)).to_lowercase()
}

impl Dictionary {
    /// The embedded CMU Pronouncing Dictionary ([`CMUDICT`]), parsed.
    pub fn cmudict() -> Dictionary {
        // The vendored file is checked by this crate's tests, so a failure here is a build defect.
        Dictionary::parse(CMUDICT, CMUDICT_ORIGIN).expect("the embedded CMU dictionary parses")
    }

    /// Parses a dictionary in the CMU layout: one pronunciation per line,
    /// `word[(n)] PH1 PH2 ...`, separated by whitespace, an optional `# comment` at the end of a
    /// line, blank lines and lines starting with `;;;` (the old CMU comment) ignored. Words are
    /// lower-cased; phones go through [`Phoneme::parse_label`] and a vowel's trailing stress
    /// digit is kept as [`Stress`]. Errors name `origin` and the 1-based line.
    pub fn parse(text: &str, origin: &str) -> Result<Dictionary, LexiconError> {
        // Offsets are u32 (the arenas stay compact); no real dictionary comes near 4 GiB.
        if u32::try_from(text.len()).is_err() {
            return Err(LexiconError::DictionaryLine {
                origin: origin.to_owned(),
                line: 0,
                message: "dictionary text is larger than 4 GiB",
                text: format!("{} bytes", text.len()),
            });
        }
        let mut index: FastMap<Box<str>, Entry> =
            FastMap::with_capacity_and_hasher(text.len() / 28, BuildHasherDefault::default());
        // (word id, variant number, start, len, line), sorted into per-word blocks afterwards.
        let mut raw: Vec<(u32, u32, u32, u32, u32)> = Vec::with_capacity(text.len() / 26);
        let mut phones: Vec<Phone> = Vec::with_capacity(text.len() / 5);
        let mut cache = LabelCache::default();
        let mut lower = String::new();
        let line_error = |line: usize, message: &'static str, text: &str| LexiconError::DictionaryLine {
            origin: origin.to_owned(),
            line,
            message,
            text: text.to_owned(),
        };
        for (i, line) in text.lines().enumerate() {
            let line_no = i + 1;
            let body = line.find('#').map_or(line, |i| &line[..i]);
            let body = body.trim_ascii();
            if body.is_empty() || body.starts_with(";;;") {
                continue;
            }
            let mut fields = body.split_ascii_whitespace();
            let head = fields.next().unwrap_or_default();
            let (word, variant) = split_variant(head);
            if word.contains(['(', ')']) {
                return Err(line_error(line_no, "malformed variant suffix (expected word(2))", head));
            }
            let start = phones.len() as u32;
            for label in fields {
                let phone = cache.parse(label).map_err(|error| LexiconError::DictionaryPhone {
                    origin: origin.to_owned(),
                    line: line_no,
                    error,
                })?;
                if phone.phoneme.is_silence() || phone.phoneme == Phoneme::PIT {
                    return Err(line_error(line_no, "a pronunciation cannot contain silence", label));
                }
                phones.push(phone);
            }
            let len = phones.len() as u32 - start;
            if len == 0 {
                return Err(line_error(line_no, "word has no phones", line));
            }
            lower.clear();
            if word.is_ascii() {
                lower.push_str(word);
                lower.make_ascii_lowercase();
            } else {
                lower.extend(word.chars().flat_map(char::to_lowercase));
            }
            let next_id = index.len() as u32;
            let id = match index.get(lower.as_str()) {
                Some(e) => e.first,
                None => {
                    index.insert(lower.as_str().into(), Entry { first: next_id, count: 0 });
                    next_id
                }
            };
            let number = variant.unwrap_or(1) as u32;
            raw.push((id, number, start, len, line_no as u32));
        }
        // Stable: a repeated (word, variant) keeps file order, so the later line is reported.
        raw.sort_by_key(|&(id, number, ..)| (id, number));
        for pair in raw.windows(2) {
            if pair[0].0 == pair[1].0 && pair[0].1 == pair[1].1 {
                let line = pair[1].4 as usize;
                let text = text.lines().nth(line - 1).unwrap_or_default();
                return Err(line_error(line, "repeats a word and variant number of an earlier line", text));
            }
        }
        // Word ids become positions of the first variant; counts follow from the sorted blocks.
        let mut first_of = vec![(0u32, 0u32); index.len()];
        for (pos, &(id, ..)) in raw.iter().enumerate() {
            let slot = &mut first_of[id as usize];
            if slot.1 == 0 {
                slot.0 = pos as u32;
            }
            slot.1 += 1;
        }
        for entry in index.values_mut() {
            let (first, count) = first_of[entry.first as usize];
            *entry = Entry { first, count };
        }
        let variants = raw.into_iter().map(|(_, _, start, len, _)| (start, len)).collect();
        Ok(Dictionary { origin: origin.to_owned(), index, variants, phones })
    }

    /// Where the dictionary was read from.
    pub fn origin(&self) -> &str {
        &self.origin
    }

    /// Number of distinct words.
    pub fn len(&self) -> usize {
        self.index.len()
    }

    /// True when the dictionary has no word.
    pub fn is_empty(&self) -> bool {
        self.index.is_empty()
    }

    /// Number of pronunciations (all variants of all words).
    pub fn pronunciation_count(&self) -> usize {
        self.variants.len()
    }

    fn entry(&self, key: &str) -> Option<(&str, Entry)> {
        self.index.get_key_value(key).map(|(k, e)| (&**k, *e))
    }

    /// Finds the entry for `word` after [`normalize_word`]; a key with interior dots also
    /// matches the entry with a final dot (`a.m` → `a.m.`), and a key with leading or trailing
    /// apostrophes also matches without them (`'hello'` → `hello`, while `'cause` is an entry).
    fn find(&self, word: &str) -> Option<(&str, Entry)> {
        let key = normalize_word(word);
        if key.is_empty() {
            return None;
        }
        if let Some(hit) = self.entry(&key) {
            return Some(hit);
        }
        if key.contains('.')
            && let Some(hit) = self.entry(&format!("{key}."))
        {
            return Some(hit);
        }
        let bare = key.trim_matches('\'');
        if bare != key && !bare.is_empty() {
            return self.entry(bare);
        }
        None
    }

    /// Every pronunciation of `word` (case-insensitive, surrounding punctuation ignored; see
    /// [`normalize_word`]), in variant order, or `None` when the word is not in the dictionary.
    pub fn lookup(&self, word: &str) -> Option<Pronunciations<'_>> {
        self.find(word).map(|(key, entry)| Pronunciations { dict: self, key, entry })
    }

    /// The first (default) pronunciation of `word`, or `None`.
    pub fn pronounce(&self, word: &str) -> Option<&[Phone]> {
        self.lookup(word).and_then(|p| p.get(0))
    }

    /// True when `word` has an entry.
    pub fn contains(&self, word: &str) -> bool {
        self.find(word).is_some()
    }

    /// Every word with its pronunciations, in no particular order.
    pub fn iter(&self) -> impl Iterator<Item = Pronunciations<'_>> + '_ {
        self.index.iter().map(|(k, e)| Pronunciations { dict: self, key: k, entry: *e })
    }

    fn variant(&self, entry: Entry, i: usize) -> Option<&[Phone]> {
        if i >= entry.count as usize {
            return None;
        }
        let (start, len) = self.variants[entry.first as usize + i];
        Some(&self.phones[start as usize..(start + len) as usize])
    }
}

/// The pronunciations of one dictionary word.
#[derive(Debug, Clone, Copy)]
pub struct Pronunciations<'a> {
    dict: &'a Dictionary,
    key: &'a str,
    entry: Entry,
}

impl<'a> Pronunciations<'a> {
    /// The dictionary key (lower case) that matched.
    pub fn word(&self) -> &'a str {
        self.key
    }

    /// Number of variants (at least 1).
    pub fn len(&self) -> usize {
        self.entry.count as usize
    }

    /// Always false: a word in the dictionary has a pronunciation.
    pub fn is_empty(&self) -> bool {
        false
    }

    /// The variant at 0-based `index` (`word(2)` is index 1).
    pub fn get(&self, index: usize) -> Option<&'a [Phone]> {
        self.dict.variant(self.entry, index)
    }

    /// The variants in order.
    pub fn iter(&self) -> impl Iterator<Item = &'a [Phone]> + 'a {
        let (dict, entry) = (self.dict, self.entry);
        (0..entry.count as usize).filter_map(move |i| dict.variant(entry, i))
    }
}

/// Memoises [`Phoneme::parse_label`] for the few dozen distinct labels a dictionary uses, so
/// parsing a 135k-line file does not allocate per phone. Labels of up to 4 bytes (all of
/// ARPAbet's, with a stress digit) are keyed by their length and bytes packed into a `u64`.
#[derive(Default)]
struct LabelCache {
    seen: FastMap<u64, Phone>,
}

fn pack(label: &str) -> Option<u64> {
    let b = label.as_bytes();
    (b.len() <= 4).then(|| b.iter().fold((b.len() as u64) << 32, |acc, &x| (acc << 8) | u64::from(x)))
}

impl LabelCache {
    fn parse(&mut self, label: &str) -> Result<Phone, PhonemeError> {
        let key = pack(label);
        if let Some(p) = key.and_then(|k| self.seen.get(&k)) {
            return Ok(*p);
        }
        let phoneme = Phoneme::parse_label(label)?;
        let stress = if phoneme.class() == PhonemeClass::Vowel {
            match label.as_bytes().last() {
                Some(b'0') => Some(Stress::Unstressed),
                Some(b'1') => Some(Stress::Primary),
                Some(b'2') => Some(Stress::Secondary),
                _ => None,
            }
        } else {
            None
        };
        let phone = Phone { phoneme, stress };
        if let Some(k) = key {
            self.seen.insert(k, phone);
        }
        Ok(phone)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn variant_suffixes() {
        assert_eq!(split_variant("a(2)"), ("a", Some(2)));
        assert_eq!(split_variant("white(12)"), ("white", Some(12)));
        assert_eq!(split_variant("a"), ("a", None));
        assert_eq!(split_variant("(2)"), ("(2)", None));
        assert_eq!(split_variant("a(0)"), ("a(0)", None));
        assert_eq!(split_variant("a()"), ("a()", None));
    }

    #[test]
    fn normalisation() {
        assert_eq!(normalize_word("Don’t,"), "don't");
        assert_eq!(normalize_word("\"Blue.\""), "blue");
        assert_eq!(normalize_word("A.M."), "a.m");
        assert_eq!(normalize_word("--"), "");
    }
}
