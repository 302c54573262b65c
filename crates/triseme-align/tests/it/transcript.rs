//! Transcript lookup: unknown words are listed, pronouncers of both kinds work.

use triseme_align::{AlignError, Pronouncer, PronunciationMap, lookup_transcript};
use triseme_core::Phoneme;

fn tiny() -> PronunciationMap {
    let mut m = PronunciationMap::new();
    m.insert("bin", vec![Phoneme::B, Phoneme::IH, Phoneme::N]);
    m.insert("a", vec![Phoneme::AH]);
    m.insert("a", vec![Phoneme::EY]);
    m.insert("a", vec![Phoneme::AH]);
    m
}

#[test]
fn every_unknown_word_is_listed_with_its_position() {
    let e = lookup_transcript("bin Blorf a zzyzx.", &tiny()).unwrap_err();
    match &e {
        AlignError::UnknownWords { words } => {
            assert_eq!(words, &vec![(2, "Blorf".to_owned()), (4, "zzyzx".to_owned())]);
        }
        other => panic!("{other:?}"),
    }
    assert_eq!(e.to_string(), "transcript has 2 unknown words: \"Blorf\" (word 2), \"zzyzx\" (word 4)");
    let e = lookup_transcript("qq", &tiny()).unwrap_err();
    assert_eq!(e.to_string(), "transcript has 1 unknown word: \"qq\" (word 1)");
}

#[test]
fn empty_transcripts_are_errors() {
    for t in ["", "   ", " , . "] {
        let e = lookup_transcript(t, &tiny()).unwrap_err();
        assert!(matches!(e, AlignError::EmptyTranscript { .. }), "{t:?}: {e:?}");
    }
}

#[test]
fn lookup_lower_cases_and_keeps_the_written_form() {
    let words = lookup_transcript("BIN, A", &tiny()).unwrap();
    assert_eq!(words[0].written, "BIN");
    assert_eq!(words[1].pronunciations, vec![vec![Phoneme::AH], vec![Phoneme::EY]]);
}

#[test]
fn closures_are_pronouncers() {
    let p = |w: &str| (w == "go").then(|| vec![Phoneme::G, Phoneme::SIL, Phoneme::OW]);
    assert_eq!(p.pronunciations("go"), vec![vec![Phoneme::G, Phoneme::SIL, Phoneme::OW]]);
    assert!(p.pronunciations("stop").is_empty());
    // SIL inside a pronunciation is dropped; a pronunciation of silence only is an error.
    let words = lookup_transcript("go", &p).unwrap();
    assert_eq!(words[0].pronunciations, vec![vec![Phoneme::G, Phoneme::OW]]);
    let silent = |_: &str| Some(vec![Phoneme::SIL]);
    let e = lookup_transcript("hush", &silent).unwrap_err();
    assert_eq!(e.to_string(), "word 1 \"hush\": pronunciation \"SIL\" has no speech phone");
}
