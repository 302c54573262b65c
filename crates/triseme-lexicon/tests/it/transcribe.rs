//! Text to words: tokenising, pauses, unknown words, variants and the fallback.

use triseme_lexicon::{
    Break, LexiconError, Token, TranscribeOptions, Transcript, UnknownWords, WordSource, transcribe,
};

use crate::support::{dict, symbols};

fn strict(text: &str) -> Result<Transcript, LexiconError> {
    transcribe(text, dict(), &TranscribeOptions::default())
}

fn guessing(text: &str) -> Result<Transcript, LexiconError> {
    transcribe(text, dict(), &TranscribeOptions { unknown_words: UnknownWords::Guess })
}

/// Words as `written:PHONES` and pauses as `,` / `.`.
fn render(t: &Transcript) -> Vec<String> {
    t.tokens
        .iter()
        .map(|tok| match tok {
            Token::Word(w) => format!("{}:{}", w.written, symbols(w.phonemes())),
            Token::Pause(Break::Minor) => ",".to_owned(),
            Token::Pause(Break::Major) => ".".to_owned(),
        })
        .collect()
}

#[test]
fn grid_sentence() {
    let t = strict("Bin blue at F two now.").unwrap();
    assert_eq!(
        render(&t),
        ["Bin:B IH N", "blue:B L UW", "at:AE T", "F:EH F", "two:T UW", "now:N AW"],
        "no pause after the last word"
    );
    assert!(t.words().all(|w| w.source == WordSource::Dictionary { variant: 1 }));
    assert_eq!(t.guessed().count(), 0);
    assert_eq!(symbols(t.phonemes()), "B IH N B L UW AE T EH F T UW N AW");
}

#[test]
fn punctuation_makes_pauses_that_merge() {
    let t = strict(", bin,, blue. at -- red; now?!").unwrap();
    assert_eq!(
        render(&t),
        ["bin:B IH N", ",", "blue:B L UW", ".", "at:AE T", ",", "red:R EH D", ",", "now:N AW"]
    );
    let t = strict("bin ,. blue").unwrap();
    assert_eq!(render(&t), ["bin:B IH N", ".", "blue:B L UW"], "the stronger break wins");
}

#[test]
fn explicit_variants() {
    let t = strict("place blue at a(2) one now").unwrap();
    let a = t.words().nth(3).unwrap();
    assert_eq!(a.written, "a");
    assert_eq!(symbols(a.phonemes()), "EY");
    assert_eq!(a.source, WordSource::Dictionary { variant: 2 });
    assert_eq!(symbols(strict("a").unwrap().phonemes()), "AH", "the first variant by default");
    match strict("a(3)").unwrap_err() {
        LexiconError::NoSuchVariant { word, variant: 3, available: 2 } => assert_eq!(word, "a"),
        other => panic!("unexpected {other:?}"),
    }
}

#[test]
fn unknown_words_are_all_listed_once_in_order() {
    let err = strict("bin zqxv blue Florbit, zqxv now snarpy").unwrap_err();
    match &err {
        LexiconError::UnknownWords { words } => assert_eq!(words, &["zqxv", "Florbit", "snarpy"]),
        other => panic!("unexpected {other:?}"),
    }
    let msg = err.to_string();
    assert!(msg.contains("\"zqxv\", \"Florbit\", \"snarpy\""), "{msg}");
    assert!(msg.contains("letter-to-sound"), "the message names the way out: {msg}");
    let one = strict("zqxv").unwrap_err().to_string();
    assert!(one.starts_with("word not in"), "{one}");
}

#[test]
fn empty_text_is_an_error() {
    for text in ["", "   ", ", . -- !", "\"\" ()"] {
        match strict(text) {
            Err(LexiconError::EmptyText { text: t }) => assert_eq!(t, text),
            other => panic!("{text:?}: {other:?}"),
        }
    }
}

#[test]
fn hyphenated_words_fall_back_to_their_parts() {
    assert!(!dict().contains("blue-green"));
    let t = strict("blue-green").unwrap();
    assert_eq!(render(&t), ["blue-green:B L UW G R IY N"]);
    // An entry with a hyphen is used whole.
    assert!(dict().contains("x-ray"));
    assert_eq!(strict("X-ray").unwrap().words().count(), 1);
    match strict("blue-zqxv").unwrap_err() {
        LexiconError::UnknownWords { words } => assert_eq!(words, ["zqxv"]),
        other => panic!("unexpected {other:?}"),
    }
}

#[test]
fn fallback_spells_acronyms_and_vowelless_words() {
    for w in ["ZQX", "BVKE", "zqxv", "r2d2"] {
        assert!(!dict().contains(w), "{w} must be unknown for this test");
    }
    let t = guessing("bin ZQX blue").unwrap();
    let w = t.words().nth(1).unwrap();
    assert_eq!(w.source, WordSource::Spelled);
    assert_eq!(symbols(w.phonemes()), "Z IY K Y UW EH K S");
    // All capitals spell even with vowel letters; the letter A is its name, not the article.
    assert_eq!(symbols(guessing("BVKE").unwrap().phonemes()), "B IY V IY K EY IY");
    assert_eq!(symbols(guessing("ABQ").unwrap().phonemes()), "EY B IY K Y UW");
    // Digits are their number words.
    assert_eq!(symbols(guessing("r2d2").unwrap().phonemes()), "AA R T UW D IY T UW");
    assert_eq!(guessing("zqxv").unwrap().words().next().unwrap().source, WordSource::Spelled);
}

#[test]
fn fallback_rules_for_the_rest_and_marks_guesses() {
    let t = guessing("place florbit at snate now").unwrap();
    let guessed: Vec<_> =
        t.guessed().map(|w| (w.written.as_str(), symbols(w.phonemes()), w.source)).collect();
    assert_eq!(
        guessed,
        [
            ("florbit", "F L AO R B IH T".to_owned(), WordSource::LetterToSound),
            ("snate", "S N EY T".to_owned(), WordSource::LetterToSound),
        ]
    );
    assert!(t.guessed().all(|w| w.phones.iter().all(|p| p.stress.is_none())));
    assert_eq!(t.words().count(), 5);
    // A compound with one guessed part is marked guessed.
    let c = guessing("blue-florbit").unwrap();
    assert_eq!(c.words().next().unwrap().source, WordSource::LetterToSound);
    assert!(WordSource::Spelled.is_guess() && !WordSource::Dictionary { variant: 1 }.is_guess());
}

#[test]
fn fallback_cannot_pronounce_what_has_no_letters_it_knows() {
    match guessing("bin ññ").unwrap_err() {
        LexiconError::Unpronounceable { word } => assert_eq!(word, "ññ"),
        other => panic!("unexpected {other:?}"),
    }
}

#[test]
fn transcripts_are_deterministic_and_serialisable() {
    let a = guessing("Lay white, in Q seven, please... florbit!").unwrap();
    let b = guessing("Lay white, in Q seven, please... florbit!").unwrap();
    assert_eq!(a, b);
    let json = serde_json::to_string(&a).unwrap();
    let back: Transcript = serde_json::from_str(&json).unwrap();
    assert_eq!(back, a);
}

#[test]
fn digits_are_read_as_number_words_without_the_fallback() {
    // GRID's digit slot typed as a digit: the same phones as the word.
    let typed = strict("bin blue at f 9 now").unwrap();
    let spelled = strict("bin blue at f nine now").unwrap();
    assert_eq!(symbols(typed.phonemes()), symbols(spelled.phonemes()));
    let nine = typed.words().nth(4).unwrap();
    assert_eq!((nine.written.as_str(), nine.source), ("9", WordSource::Dictionary { variant: 1 }));
    assert!(typed.guessed().next().is_none());
    assert_eq!(symbols(strict("42").unwrap().phonemes()), symbols(strict("forty two").unwrap().phonemes()));
    assert_eq!(
        symbols(strict("2008").unwrap().phonemes()),
        symbols(strict("two thousand eight").unwrap().phonemes())
    );
    // Mixed letters and digits are still unknown without the fallback.
    match strict("r2d2").unwrap_err() {
        LexiconError::UnknownWords { words } => assert_eq!(words, ["r2d2"]),
        other => panic!("unexpected {other:?}"),
    }
}

#[test]
fn the_unknown_word_message_names_the_flag() {
    let msg = strict("bin zqxv now").unwrap_err().to_string();
    assert!(msg.contains("--guess-unknown"), "{msg}");
}

#[test]
fn an_absurdly_long_word_is_refused_quickly_and_not_printed_back() {
    let word = "a".repeat(100_000);
    let t0 = std::time::Instant::now();
    for result in [guessing(&format!("place {word} now")), strict(&word)] {
        let e = result.unwrap_err();
        assert!(matches!(e, LexiconError::WordTooLong { chars: 100_000, .. }), "{e:?}");
        assert_eq!(
            e.to_string(),
            "word \"aaaaaaaaaaaaaaaaaaaaaaaa\"… has 100000 characters, more than the 64 a word may have (is a space missing?)"
        );
    }
    assert!(t0.elapsed().as_secs_f64() < 1.0, "took {:?}", t0.elapsed());
    // The longest dictionary-style word still goes through the fallback.
    assert!(guessing("pneumonoultramicroscopicsilicovolcanoconiosis").is_ok());
    assert!(guessing(&"b".repeat(64)).is_ok());
}
