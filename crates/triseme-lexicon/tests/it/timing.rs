//! Text to alignment: layout, silences, pauses, rate, errors, invariants.

use std::sync::OnceLock;

use proptest::prelude::*;
use triseme_core::{BOUNDARY_TOLERANCE, Phoneme};
use triseme_lexicon::{
    DurationModel, LexiconError, TimedText, TimingOptions, UnknownWords, WordSource, synthesize_timing,
};

use crate::support::{Utterance, dict, fixture_dir, load_grid, symbols};

fn model() -> &'static DurationModel {
    static MODEL: OnceLock<DurationModel> = OnceLock::new();
    MODEL.get_or_init(|| {
        let train: Vec<Utterance> = load_grid(&fixture_dir()).into_iter().map(|(_, u)| u).collect();
        DurationModel::fit(&train).unwrap()
    })
}

fn timed(text: &str, rate: f64, options: &TimingOptions) -> Result<TimedText, LexiconError> {
    synthesize_timing(text, dict(), model(), rate, options)
}

/// The checks every result must pass: words tile the alignment; a word's span holds exactly
/// its phones; empty words are exactly the silences.
fn check_layout(t: &TimedText) {
    let a = &t.alignment;
    assert_eq!(a.start(), 0.0);
    assert_eq!(t.words.first().unwrap().start, 0.0);
    assert_eq!(t.words.last().unwrap().end, a.end());
    for pair in t.words.windows(2) {
        assert_eq!(pair[0].end, pair[1].start, "words abut exactly");
    }
    let mut spoken = t.transcript.words();
    for w in &t.words {
        let inside: Vec<Phoneme> = a
            .segments()
            .iter()
            .filter(|s| s.start >= w.start - BOUNDARY_TOLERANCE && s.end <= w.end + BOUNDARY_TOLERANCE)
            .map(|s| s.phoneme)
            .collect();
        if w.word.is_empty() {
            assert_eq!(inside, [Phoneme::SIL]);
        } else {
            let p = spoken.next().expect("as many spoken words as word segments");
            assert_eq!(w.word, p.written);
            assert_eq!(inside, p.phonemes().collect::<Vec<_>>());
        }
    }
    assert!(spoken.next().is_none());
}

#[test]
fn grid_sentence_layout() {
    let t = timed("Bin blue at F two now.", 1.0, &TimingOptions::default()).unwrap();
    check_layout(&t);
    let s = t.alignment.segments();
    assert_eq!(s.first().unwrap().phoneme, Phoneme::SIL);
    assert!((s[0].end - 0.3).abs() < 1e-12);
    assert_eq!(s.last().unwrap().phoneme, Phoneme::SIL);
    assert!((s.last().unwrap().duration() - 0.3).abs() < 1e-12);
    assert_eq!(symbols(s.iter().map(|s| s.phoneme)), "SIL B IH N B L UW AE T EH F T UW N AW SIL");
    let names: Vec<&str> = t.words.iter().map(|w| w.word.as_str()).collect();
    assert_eq!(names, ["", "Bin", "blue", "at", "F", "two", "now", ""]);
    assert!(s.iter().all(|seg| seg.duration() >= 0.03 - 1e-12));
    // The parts.
    let (alignment, words) = t.clone().into_parts();
    assert_eq!((alignment, words), (t.alignment, t.words));
}

#[test]
fn punctuation_pauses_and_their_options() {
    let t = timed("bin, blue. now", 1.0, &TimingOptions::default()).unwrap();
    check_layout(&t);
    let sil: Vec<f64> =
        t.alignment.segments().iter().filter(|s| s.phoneme.is_silence()).map(|s| s.duration()).collect();
    assert_eq!(sil.len(), 4);
    assert!((sil[1] - 0.15).abs() < 1e-12 && (sil[2] - 0.3).abs() < 1e-12, "{sil:?}");
    // Pauses off, silences off: only speech, and the words still tile it.
    let none = TimingOptions {
        leading_silence: 0.0,
        trailing_silence: 0.0,
        minor_pause: 0.0,
        major_pause: 0.0,
        ..TimingOptions::default()
    };
    let t = timed("bin, blue. now", 1.0, &none).unwrap();
    check_layout(&t);
    assert!(t.alignment.segments().iter().all(|s| !s.phoneme.is_silence()));
    assert_eq!(t.words.len(), 3);
}

#[test]
fn a_pause_changes_the_context_of_the_word_before_it() {
    // "blue" before a pause is phrase-final (lengthened in GRID's final words) and its UW is
    // followed by silence; the model sees that.
    let opts = TimingOptions::default();
    let plain = timed("bin blue now", 1.0, &opts).unwrap();
    let paused = timed("bin blue, now", 1.0, &opts).unwrap();
    let uw =
        |t: &TimedText| t.alignment.segments().iter().find(|s| s.phoneme == Phoneme::UW).unwrap().duration();
    assert_ne!(uw(&plain), uw(&paused));
}

#[test]
fn rate_divides_speech_but_not_the_edges() {
    let text = "lay white, with q seven again";
    let opts = TimingOptions::default();
    let base = timed(text, 1.0, &opts).unwrap();
    for rate in [0.5, 1.7, 3.0] {
        let fast = timed(text, rate, &opts).unwrap();
        check_layout(&fast);
        let (a, b) = (base.alignment.segments(), fast.alignment.segments());
        assert_eq!(a.len(), b.len());
        let last = a.len() - 1;
        for (i, (x, y)) in a.iter().zip(b).enumerate() {
            assert_eq!(x.phoneme, y.phoneme);
            let expected = if i == 0 || i == last { x.duration() } else { x.duration() / rate };
            assert!((y.duration() - expected).abs() < 1e-9, "segment {i} at rate {rate}");
        }
    }
}

#[test]
fn invalid_rates_and_options() {
    for rate in [0.0, -1.0, f64::NAN, f64::INFINITY, 1e9, 10.001, 0.099] {
        match timed("bin", rate, &TimingOptions::default()) {
            Err(LexiconError::InvalidRate { rate: r }) => assert!(r.to_bits() == rate.to_bits()),
            other => panic!("rate {rate}: {other:?}"),
        }
    }
    let msg = timed("bin", 0.0, &TimingOptions::default()).unwrap_err().to_string();
    assert_eq!(msg, "speaking rate 0 is outside 0.1 to 10 (1 = the pace of the corpus, 2 = twice as fast)");
    let msg = timed("bin", 1e9, &TimingOptions::default()).unwrap_err().to_string();
    assert_eq!(
        msg,
        "speaking rate 1000000000 is outside 0.1 to 10 (1 = the pace of the corpus, 2 = twice as fast)"
    );
    for rate in [0.1, 10.0] {
        assert!(timed("bin", rate, &TimingOptions::default()).is_ok(), "rate {rate}");
    }
    let bad = TimingOptions { leading_silence: -0.1, ..TimingOptions::default() };
    assert_eq!(
        timed("bin", 1.0, &bad).unwrap_err(),
        LexiconError::InvalidOption { name: "leading_silence", value: -0.1 }
    );
    let bad = TimingOptions { major_pause: f64::NAN, ..TimingOptions::default() };
    assert!(matches!(timed("bin", 1.0, &bad), Err(LexiconError::InvalidOption { name: "major_pause", .. })));
}

#[test]
fn text_errors_pass_through() {
    assert!(matches!(timed("", 1.0, &TimingOptions::default()), Err(LexiconError::EmptyText { .. })));
    assert!(matches!(
        timed("bin zqxv", 1.0, &TimingOptions::default()),
        Err(LexiconError::UnknownWords { .. })
    ));
    let guess = TimingOptions { unknown_words: UnknownWords::Guess, ..TimingOptions::default() };
    let t = timed("bin zqxv florbit", 1.0, &guess).unwrap();
    check_layout(&t);
    let sources: Vec<WordSource> = t.transcript.guessed().map(|w| w.source).collect();
    assert_eq!(sources, [WordSource::Spelled, WordSource::LetterToSound]);
}

#[test]
fn deterministic_and_writable_as_a_textgrid() {
    let a = timed("Place red in g nine soon.", 1.3, &TimingOptions::default()).unwrap();
    let b = timed("Place red in g nine soon.", 1.3, &TimingOptions::default()).unwrap();
    assert_eq!(a, b);
    let grid = triseme_formats::TextGrid::from_alignment(&a.alignment, Some(&a.words)).unwrap();
    let text = grid.to_text(triseme_formats::TextGridFormat::Long);
    let back = triseme_formats::parse_textgrid(text.as_bytes(), "timed.TextGrid").unwrap();
    let words = back.words().unwrap();
    assert_eq!(words.len(), a.words.len());
    assert!(words.iter().zip(&a.words).all(|(x, y)| x.word == y.word && (x.end - y.end).abs() < 1e-3));
}

/// A GRID-vocabulary word list with optional punctuation.
fn arb_text() -> impl Strategy<Value = (String, usize)> {
    let words = [
        "bin", "lay", "place", "set", "blue", "green", "red", "white", "at", "by", "in", "with", "a", "f",
        "q", "x", "zero", "seven", "nine", "again", "now", "please", "soon", "Don't", "W",
    ];
    let punct = ["", "", "", ",", ".", "?", " --", ";"];
    proptest::collection::vec(
        (proptest::sample::select(words.to_vec()), proptest::sample::select(punct.to_vec())),
        1..12,
    )
    .prop_map(|items| {
        let n = items.len();
        let text = items.iter().map(|(w, p)| format!("{w}{p}")).collect::<Vec<_>>().join(" ");
        (text, n)
    })
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, ..ProptestConfig::default() })]

    #[test]
    fn random_word_lists_give_valid_covering_alignments((text, n) in arb_text(), rate in 0.25f64..4.0) {
        let opts = TimingOptions::default();
        let t = timed(&text, rate, &opts).unwrap();
        check_layout(&t);
        prop_assert_eq!(t.transcript.words().count(), n);
        prop_assert_eq!(t.words.iter().filter(|w| !w.word.is_empty()).count(), n);
        // Speech time (everything between the edge silences) scales exactly with 1/rate.
        let unit = timed(&text, 1.0, &opts).unwrap();
        let inner = |t: &TimedText| t.alignment.end() - opts.leading_silence - opts.trailing_silence;
        prop_assert!((inner(&t) - inner(&unit) / rate).abs() < 1e-9);
        // Every phone lasts at least the floor divided by the rate.
        prop_assert!(t.alignment.segments().iter().all(|s| s.duration() >= 0.03 / rate - 1e-12));
    }
}
