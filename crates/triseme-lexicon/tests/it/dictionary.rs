//! The pronouncing dictionary: the embedded file, lookup rules, the parser's errors.

use triseme_core::Phoneme;
use triseme_lexicon::{CMUDICT, CMUDICT_LICENSE, Dictionary, LexiconError, Phone, Stress, normalize_word};

use crate::support::dict;

fn show(phones: &[Phone]) -> String {
    phones.iter().map(ToString::to_string).collect::<Vec<_>>().join(" ")
}

#[test]
fn embedded_dictionary_has_the_documented_counts() {
    let d = dict();
    // data/README.md: 135,010 entries (lines); 125,929 distinct words.
    assert_eq!(CMUDICT.lines().count(), 135_010);
    assert_eq!(d.pronunciation_count(), 135_010);
    assert_eq!(d.len(), 125_929);
    assert!(!CMUDICT.contains('\r'), "vendored file has LF line endings");
    assert!(CMUDICT_LICENSE.contains("Carnegie Mellon University"));
    assert_eq!(d.origin(), "<embedded cmudict>");
}

#[test]
fn lookup_ignores_case_and_surrounding_punctuation() {
    let d = dict();
    let blue = show(d.pronounce("blue").unwrap());
    assert_eq!(blue, "B L UW1");
    for spelling in ["BLUE", "Blue", "blue,", "\"blue.\"", "(blue)", "blue!?"] {
        assert_eq!(show(d.pronounce(spelling).unwrap()), blue, "{spelling}");
    }
    assert_eq!(normalize_word("  Blue;"), "blue");
    assert!(d.pronounce("").is_none());
    assert!(d.pronounce("...").is_none());
}

#[test]
fn apostrophes_are_kept() {
    let d = dict();
    assert_eq!(show(d.pronounce("don't").unwrap()), "D OW1 N T");
    assert_eq!(show(d.pronounce("Don\u{2019}t").unwrap()), "D OW1 N T", "typographic apostrophe");
    assert_ne!(d.pronounce("dont").map(show), d.pronounce("don't").map(show));
    // An entry that starts with an apostrophe, and quotes around a word that has none.
    assert_eq!(show(d.pronounce("'cause").unwrap()), "K AH0 Z");
    assert_eq!(show(d.pronounce("'blue'").unwrap()), "B L UW1");
}

#[test]
fn variants_are_kept_in_order_and_the_first_is_the_default() {
    let d = dict();
    let white = d.lookup("White").unwrap();
    assert_eq!(white.word(), "white");
    assert_eq!(white.len(), 2);
    assert_eq!(show(white.get(0).unwrap()), "W AY1 T");
    assert_eq!(show(white.get(1).unwrap()), "HH W AY1 T");
    assert!(white.get(2).is_none());
    assert_eq!(white.iter().count(), 2);
    // The article comes first; the letter name is variant 2.
    let a = d.lookup("a").unwrap();
    assert_eq!(show(a.get(0).unwrap()), "AH0");
    assert_eq!(show(a.get(1).unwrap()), "EY1");
}

#[test]
fn stress_is_kept_on_vowels_only() {
    let seven = dict().pronounce("seven").unwrap();
    let stress: Vec<Option<Stress>> = seven.iter().map(|p| p.stress).collect();
    assert_eq!(stress, [None, Some(Stress::Primary), None, Some(Stress::Unstressed), None]);
    assert_eq!(seven[1].phoneme, Phoneme::EH);
}

#[test]
fn abbreviations_with_dots_match() {
    let d = dict();
    // "a.m." is an entry; the tokeniser hands over "a.m" (the final dot is a sentence break).
    assert_eq!(show(d.pronounce("A.M").unwrap()), "EY2 EH1 M");
    assert_eq!(show(d.pronounce("a.m.").unwrap()), "EY2 EH1 M");
}

#[test]
fn parser_reads_comments_variants_out_of_order_and_unicode_words() {
    let text = ";;; old-style comment\n\nfoo(2) F UW1\nfoo F OW1 # a comment\nCafé K AE0 F EY1\n";
    let d = Dictionary::parse(text, "test.dict").unwrap();
    assert_eq!(d.len(), 2);
    let foo = d.lookup("FOO").unwrap();
    assert_eq!(show(foo.get(0).unwrap()), "F OW1", "variant order follows the numbers, not the lines");
    assert_eq!(show(foo.get(1).unwrap()), "F UW1");
    assert_eq!(show(d.pronounce("café").unwrap()), "K AE0 F EY1");
    assert!(d.contains("CAFÉ"));
}

#[test]
fn parser_errors_name_origin_line_and_value() {
    let cases: [(&str, usize, &str); 5] = [
        ("ok OW1 K EY1\nbad B QQ D\n", 2, "QQ"),
        ("ok OW1\nlonely\n", 2, "no phones"),
        ("x EH1 K S\nx EH1 K S\n", 2, "repeats"),
        ("quiet SIL\n", 1, "silence"),
        ("odd(2 AA1\n", 1, "variant"),
    ];
    for (text, line, needle) in cases {
        let err = Dictionary::parse(text, "my.dict").unwrap_err();
        let msg = err.to_string();
        assert!(msg.starts_with(&format!("my.dict:{line}: ")), "{msg}");
        assert!(msg.contains(needle), "{msg} should mention {needle}");
        assert!(!msg.ends_with('.'), "{msg}");
        match err {
            LexiconError::DictionaryLine { line: l, .. } | LexiconError::DictionaryPhone { line: l, .. } => {
                assert_eq!(l, line)
            }
            other => panic!("unexpected {other:?}"),
        }
    }
    // A stress digit on a consonant is not a phone.
    assert!(matches!(Dictionary::parse("s S1\n", "d").unwrap_err(), LexiconError::DictionaryPhone { .. }));
}

#[test]
fn empty_dictionary_parses_and_knows_nothing() {
    let d = Dictionary::parse("# nothing\n", "empty").unwrap();
    assert!(d.is_empty());
    assert!(d.lookup("a").is_none());
}
