//! The opt-in fallback for words the dictionary lacks: spelling (acronyms, words without a
//! vowel letter, digits) through the dictionary's own letter and number entries, and a greedy
//! grapheme-to-phoneme table for everything else.
//!
//! The rules are deliberately simple (a longest-match table of English spellings, a final
//! silent `e` that lengthens the vowel before it, soft `c`/`g` before `e i y`): they give a
//! plausible mouth shape sequence, not a correct pronunciation, which is why the output is
//! marked as guessed and the CLI warns.

use triseme_core::Phoneme;

use crate::dictionary::{Dictionary, Phone, Stress};

/// How a fallback pronunciation was made.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Guess {
    /// Letter by letter, through the dictionary's letter and digit-word entries.
    Spelled,
    /// Through the grapheme table.
    Rules,
}

const DIGIT_WORDS: [&str; 10] =
    ["zero", "one", "two", "three", "four", "five", "six", "seven", "eight", "nine"];

/// The letter-name pronunciation of `letter` (`a` → `EY1`, not the article's `AH0`): the first
/// variant of the dictionary's entry that carries a primary stress, else its first variant.
pub(crate) fn letter_name(dict: &Dictionary, letter: char) -> Option<&[Phone]> {
    let mut buf = [0u8; 4];
    let entry = dict.lookup(letter.encode_utf8(&mut buf))?;
    entry.iter().find(|v| v.iter().any(|p| p.stress == Some(Stress::Primary))).or_else(|| entry.get(0))
}

/// Guesses a pronunciation of `written` (as written, so capitals can mark an acronym), or
/// `None` when nothing in it is pronounceable.
pub(crate) fn guess(dict: &Dictionary, written: &str) -> Option<(Vec<Phone>, Guess)> {
    let letters: Vec<char> = written.chars().filter(|c| c.is_alphanumeric()).collect();
    if letters.is_empty() {
        return None;
    }
    let ascii_letters = letters.iter().filter(|c| c.is_ascii_alphabetic()).count();
    let upper = letters.iter().filter(|c| c.is_ascii_uppercase()).count();
    let has_vowel =
        letters.iter().any(|c| matches!(c.to_ascii_lowercase(), 'a' | 'e' | 'i' | 'o' | 'u' | 'y'));
    let has_digit = letters.iter().any(|c| c.is_ascii_digit());
    let acronym = ascii_letters >= 2 && upper == ascii_letters;
    if acronym || !has_vowel || has_digit {
        let phones = spell(dict, &letters);
        return (!phones.is_empty()).then_some((phones, Guess::Spelled));
    }
    let lower: Vec<char> =
        written.to_lowercase().chars().filter(|c| c.is_ascii_alphabetic() || *c == '\'').collect();
    let phones = rules(&lower);
    (!phones.is_empty()).then_some((phones, Guess::Rules))
}

/// Letter by letter (digits as their number words); characters without an entry are skipped.
fn spell(dict: &Dictionary, letters: &[char]) -> Vec<Phone> {
    let mut out = Vec::new();
    for &c in letters {
        let c = c.to_ascii_lowercase();
        if let Some(d) = c.to_digit(10) {
            if let Some(p) = dict.pronounce(DIGIT_WORDS[d as usize]) {
                out.extend_from_slice(p);
            }
        } else if c.is_ascii_alphabetic()
            && let Some(p) = letter_name(dict, c)
        {
            out.extend_from_slice(p);
        }
    }
    out
}

fn v(phoneme: Phoneme) -> Phone {
    Phone { phoneme, stress: None }
}

/// Multi-letter spellings, longest first within each first letter (checked in this order).
const GRAPHEMES: &[(&str, &[Phoneme])] = {
    use Phoneme::*;
    &[
        ("tion", &[SH, AH, N]),
        ("sion", &[ZH, AH, N]),
        ("ough", &[AO]),
        ("tch", &[CH]),
        ("dge", &[JH]),
        ("igh", &[AY]),
        ("sch", &[S, K]),
        ("ch", &[CH]),
        ("sh", &[SH]),
        ("th", &[TH]),
        ("ph", &[F]),
        ("wh", &[W]),
        ("ck", &[K]),
        ("ng", &[NG]),
        ("qu", &[K, W]),
        ("gh", &[]),
        ("kn", &[N]),
        ("wr", &[R]),
        ("ee", &[IY]),
        ("ea", &[IY]),
        ("oo", &[UW]),
        ("ou", &[AW]),
        ("ow", &[OW]),
        ("oi", &[OY]),
        ("oy", &[OY]),
        ("ai", &[EY]),
        ("ay", &[EY]),
        ("au", &[AO]),
        ("aw", &[AO]),
        ("ei", &[EY]),
        ("ey", &[IY]),
        ("ie", &[IY]),
        ("oa", &[OW]),
        ("ue", &[UW]),
        ("ew", &[UW]),
        ("er", &[ER]),
        ("ir", &[ER]),
        ("ur", &[ER]),
        ("ar", &[AA, R]),
        ("or", &[AO, R]),
    ]
};

fn is_vowel_letter(c: char) -> bool {
    matches!(c, 'a' | 'e' | 'i' | 'o' | 'u')
}

/// The greedy grapheme table on lower-case ASCII letters (apostrophes allowed).
fn rules(word: &[char]) -> Vec<Phone> {
    use Phoneme::*;
    let mut w: Vec<char> = word.to_vec();
    // A final "'s" is a /z/; other apostrophes are silent.
    let mut suffix_z = false;
    if w.len() > 2 && w[w.len() - 2] == '\'' && w[w.len() - 1] == 's' {
        w.truncate(w.len() - 2);
        suffix_z = true;
    }
    w.retain(|c| *c != '\'');
    // Final silent e: "-Ce" with a single vowel letter before the consonant lengthens that vowel
    // ("make", "bike"); "-le" after a consonant is a syllabic /ah l/ ("table").
    let mut long_at = None;
    let mut final_le = false;
    let n = w.len();
    if n >= 3 && w[n - 1] == 'e' && !is_vowel_letter(w[n - 2]) {
        if w[n - 2] == 'l' && !is_vowel_letter(w[n - 3]) {
            final_le = true;
            w.truncate(n - 2);
        } else {
            if is_vowel_letter(w[n - 3]) && (n < 4 || !is_vowel_letter(w[n - 4])) {
                long_at = Some(n - 3);
            }
            w.truncate(n - 1);
        }
    }
    let mut out = Vec::new();
    let mut i = 0;
    while i < w.len() {
        let rest: String = w[i..].iter().collect();
        if let Some((g, ps)) = GRAPHEMES.iter().find(|(g, _)| rest.starts_with(g)) {
            out.extend(ps.iter().map(|&p| v(p)));
            i += g.len();
            continue;
        }
        let c = w[i];
        let next = w.get(i + 1).copied();
        // Doubled consonants are one sound ("ll", "ss", "tt").
        if next == Some(c) && !is_vowel_letter(c) {
            i += 1;
            continue;
        }
        let soft = matches!(next, Some('e' | 'i' | 'y'));
        let long = long_at == Some(i);
        let phones: &[Phoneme] = match c {
            'a' if long => &[EY],
            'e' if long => &[IY],
            'i' if long => &[AY],
            'o' if long => &[OW],
            'u' if long => &[UW],
            'a' => &[AE],
            'e' => &[EH],
            'i' => &[IH],
            'o' => &[AA],
            'u' => &[AH],
            'b' => &[B],
            'c' if soft => &[S],
            'c' | 'k' | 'q' => &[K],
            'd' => &[D],
            'f' => &[F],
            'g' if soft => &[JH],
            'g' => &[G],
            'h' => &[HH],
            'j' => &[JH],
            'l' => &[L],
            'm' => &[M],
            'n' => &[N],
            'p' => &[P],
            'r' => &[R],
            's' => &[S],
            't' => &[T],
            'v' => &[V],
            'w' => &[W],
            'x' => &[K, S],
            'y' if i == 0 || next.is_some_and(is_vowel_letter) => &[Y],
            'y' => &[IY],
            'z' => &[Z],
            _ => &[],
        };
        out.extend(phones.iter().map(|&p| v(p)));
        i += 1;
    }
    if final_le {
        out.extend([v(AH), v(L)]);
    }
    if suffix_z {
        out.push(v(Z));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn symbols(word: &str) -> String {
        let chars: Vec<char> = word.chars().collect();
        rules(&chars).iter().map(|p| p.phoneme.symbol()).collect::<Vec<_>>().join(" ")
    }

    #[test]
    fn grapheme_rules() {
        assert_eq!(symbols("blick"), "B L IH K");
        assert_eq!(symbols("snate"), "S N EY T");
        assert_eq!(symbols("shoon"), "SH UW N");
        assert_eq!(symbols("gible"), "JH IH B AH L");
        assert_eq!(symbols("zorp's"), "Z AO R P Z");
        assert_eq!(symbols("thrass"), "TH R AE S");
        assert_eq!(symbols("yex"), "Y EH K S");
    }
}
