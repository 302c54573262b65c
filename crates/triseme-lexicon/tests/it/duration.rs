//! The duration model: contexts, fitting on planted data and on the GRID fixtures, back-off,
//! the floor, serialisation, errors.

use std::sync::OnceLock;

use proptest::prelude::*;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use triseme_core::{Alignment, PhoneSegment, Phoneme, WordSegment};
use triseme_lexicon::{
    Backoff, DurationClass, DurationModel, DurationParams, LexiconError, MIN_DURATION, MannerClass,
    Neighbour, PhoneContext, Unit, WordPosition, contexts, evaluate_durations, training_contexts,
};

use crate::support::{Utterance, fixture_dir, load_grid, utterance};

use Phoneme::*;

/// The fixture utterances: the first 32 to fit, the last 10 to evaluate.
fn fixture_split() -> &'static (Vec<Utterance>, Vec<Utterance>) {
    static SPLIT: OnceLock<(Vec<Utterance>, Vec<Utterance>)> = OnceLock::new();
    SPLIT.get_or_init(|| {
        let all: Vec<Utterance> = load_grid(&fixture_dir()).into_iter().map(|(_, u)| u).collect();
        assert_eq!(all.len(), 42);
        let (a, b) = all.split_at(32);
        (a.to_vec(), b.to_vec())
    })
}

fn fixture_model() -> &'static DurationModel {
    static MODEL: OnceLock<DurationModel> = OnceLock::new();
    MODEL.get_or_init(|| DurationModel::fit(&fixture_split().0).expect("fixture fit"))
}

#[test]
fn contexts_of_a_hand_made_sequence() {
    let units = [Unit::Pause, Unit::Word(&[B, IH, N]), Unit::Word(&[AY]), Unit::Pause, Unit::Word(&[AE, T])];
    let c = contexts(&units);
    assert_eq!(c.len(), 6);
    let summary: Vec<(Phoneme, WordPosition, bool, bool, Neighbour, Neighbour, usize)> = c
        .iter()
        .map(|c| (c.phoneme, c.position, c.phrase_initial, c.phrase_final, c.previous, c.next, c.word_length))
        .collect();
    use Neighbour::*;
    use WordPosition::*;
    assert_eq!(
        summary,
        [
            (B, Initial, true, false, Silence, Vowel, 3),
            (IH, Medial, true, false, VoicedConsonant, VoicedConsonant, 3),
            (N, Final, true, false, Vowel, Vowel, 3),
            (AY, Single, false, true, VoicedConsonant, Silence, 1),
            (AE, Initial, true, true, Silence, VoicelessConsonant, 2),
            (T, Final, true, true, Vowel, Silence, 2),
        ]
    );
    // Unknown word boundaries: no position, no phrase flags, neighbours still seen.
    let u = contexts(&[Unit::Phones(&[S, EH, T])]);
    assert!(
        u.iter().all(|c| c.position == Unknown && !c.phrase_final && !c.phrase_initial && c.word_length == 0)
    );
    assert_eq!(u[1].previous, VoicelessConsonant);
    // Empty units are skipped, so they do not break a phrase.
    assert!(!contexts(&[Unit::Word(&[AY]), Unit::Word(&[]), Unit::Word(&[AY])])[0].phrase_final);
}

#[test]
fn classes() {
    assert_eq!(DurationClass::of(Z), Some(DurationClass::VoicedConsonant));
    assert_eq!(DurationClass::of(S), Some(DurationClass::VoicelessConsonant));
    assert_eq!(DurationClass::of(ER), Some(DurationClass::Vowel));
    assert_eq!(DurationClass::of(SIL), None);
    assert_eq!(DurationClass::of(PIT), None);
    assert_eq!(MannerClass::of(NG), MannerClass::Nasal);
    assert_eq!(MannerClass::of(OY), MannerClass::Diphthong);
    assert_eq!(MannerClass::of(ZH), MannerClass::Fricative);
}

/// Base durations for the planted corpus (seconds).
fn base(p: Phoneme) -> f64 {
    match p {
        AA | IY | UW => 0.12,
        IH | EH => 0.07,
        S | F => 0.10,
        T | P | B | D => 0.05,
        N | M | L => 0.06,
        _ => 0.08,
    }
}

/// Utterances of random words whose phrase-final word is 1.8 times longer, with +-15% noise.
fn planted(seed: u64, count: usize) -> Vec<(Utterance, Vec<f64>)> {
    let vocab: [&[Phoneme]; 8] =
        [&[B, IH, N], &[S, IY], &[T, UW], &[F, AA, L], &[M, EH, S, T], &[D, IY, P], &[N, AA], &[L, IH, F, T]];
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    (0..count)
        .map(|_| {
            let n = rng.random_range(3..7);
            let words: Vec<&[Phoneme]> = (0..n).map(|_| vocab[rng.random_range(0..vocab.len())]).collect();
            let mut truth = Vec::new();
            let timed: Vec<Vec<(Phoneme, f64)>> = words
                .iter()
                .enumerate()
                .map(|(i, w)| {
                    w.iter()
                        .map(|&p| {
                            let clean = base(p) * if i + 1 == n { 1.8 } else { 1.0 };
                            truth.push(clean);
                            (p, clean * (1.0 + rng.random_range(-0.15..0.15)))
                        })
                        .collect()
                })
                .collect();
            let spec: Vec<(&str, &[(Phoneme, f64)])> = timed.iter().map(|t| ("w", t.as_slice())).collect();
            (utterance(0.3, &spec, 0.4), truth)
        })
        .collect()
}

#[test]
fn recovers_planted_final_lengthening() {
    let train: Vec<Utterance> = planted(7, 300).into_iter().map(|(u, _)| u).collect();
    let model = DurationModel::fit(&train).unwrap();
    let no_context =
        DurationModel::fit_with(&train, &DurationParams { iterations: 0, ..DurationParams::default() })
            .unwrap();
    let test = planted(8, 100);
    // Mean relative error against the noise-free durations: [all phones, phrase-final words].
    let (mut err, mut err0, mut n) = ([0.0; 2], [0.0; 2], [0.0; 2]);
    for ((alignment, words), truth) in &test {
        let obs = training_contexts(alignment, words.as_deref()).unwrap();
        assert_eq!(obs.len(), truth.len());
        for ((ctx, _), clean) in obs.iter().zip(truth) {
            for k in 0..=usize::from(ctx.phrase_final) {
                err[k] += (model.predict(ctx) / clean - 1.0).abs();
                err0[k] += (no_context.predict(ctx) / clean - 1.0).abs();
                n[k] += 1.0;
            }
        }
    }
    let rel = [err[0] / n[0], err[1] / n[1]];
    let rel0 = [err0[0] / n[0], err0[1] / n[1]];
    println!("planted: relative error with context {rel:.3?}, without {rel0:.3?}");
    assert!(rel[0] < 0.05 && rel[1] < 0.05, "with context: {rel:.3?}");
    assert!(rel0[1] > 0.3, "without context the planted lengthening is missed: {rel0:.3?}");
}

#[test]
fn beats_the_global_mean_on_the_grid_fixtures() {
    let (train, test) = fixture_split();
    let model = fixture_model();
    let phones: Vec<f64> =
        train.iter().flat_map(|(a, w)| training_contexts(a, w.as_deref()).unwrap()).map(|(_, d)| d).collect();
    let global = phones.iter().sum::<f64>() / phones.len() as f64;
    let base = evaluate_durations(test, |_| global).unwrap().unwrap();
    let m = evaluate_durations(test, |c| model.predict(c)).unwrap().unwrap();
    println!(
        "fixtures: global mean MAE {:.2} ms; model MAE {:.2} ms, r {:.3}",
        base.mae_ms, m.mae_ms, m.correlation
    );
    assert_eq!(m.phones, base.phones);
    assert!(m.mae_ms < 0.8 * base.mae_ms, "model {:.2} ms vs global mean {:.2} ms", m.mae_ms, base.mae_ms);
    assert!(m.correlation > 0.5, "correlation {:.3}", m.correlation);
    assert_eq!(base.correlation, 0.0, "a constant predictor has no correlation");
}

#[test]
fn phonemes_grid_lacks_back_off_to_their_class() {
    let model = fixture_model();
    let expected = [
        (ER, MannerClass::Monophthong),
        (NG, MannerClass::Nasal),
        (OY, MannerClass::Diphthong),
        (SH, MannerClass::Fricative),
        (UH, MannerClass::Monophthong),
        (ZH, MannerClass::Fricative),
    ];
    for (p, class) in expected {
        assert_eq!(model.backoff(p), Backoff::Class(class), "{p}");
        let e = model.explain(&ctx(p));
        let class_stat = model.classes().iter().find(|s| s.class == class).unwrap();
        assert_eq!(e.intercept, class_stat.log_duration);
        assert!(e.seconds.is_finite() && e.seconds >= MIN_DURATION);
    }
    assert_eq!(model.backoff(N), Backoff::Phoneme);
    assert!(model.phonemes().iter().any(|s| s.phoneme == N && s.count > 50));
    // A model that has seen only vowels backs consonants off to the global value.
    let vowels = utterance(0.2, &[("oh", &[(OW, 0.2)]), ("ah", &[(AA, 0.15)])], 0.2);
    let m = DurationModel::fit(&[vowels]).unwrap();
    assert_eq!(m.backoff(B), Backoff::Global);
    assert_eq!(m.explain(&ctx(B)).intercept, m.global_log_duration());
    assert_eq!(m.backoff(SIL), Backoff::Global);
}

fn ctx(phoneme: Phoneme) -> PhoneContext {
    PhoneContext {
        phoneme,
        position: WordPosition::Medial,
        phrase_initial: false,
        phrase_final: false,
        previous: Neighbour::VoicedConsonant,
        next: Neighbour::Vowel,
        word_length: 3,
    }
}

#[test]
fn floor_applies() {
    let short = utterance(0.2, &[("a", &[(T, 0.005), (AA, 0.004)])], 0.2);
    let m = DurationModel::fit(std::slice::from_ref(&short)).unwrap();
    assert_eq!(m.predict(&ctx(T)), MIN_DURATION);
    let m = DurationModel::fit_with(
        &[short],
        &DurationParams { min_duration: 0.001, ..DurationParams::default() },
    )
    .unwrap();
    assert!(m.predict(&ctx(T)) < 0.01);
}

#[test]
fn fits_without_words() {
    let (train, _) = fixture_split();
    let bare: Vec<Utterance> = train.iter().map(|(a, _)| (a.clone(), None)).collect();
    let m = DurationModel::fit(&bare).unwrap();
    let (a, _) = &train[0];
    let obs = training_contexts(a, None).unwrap();
    assert!(obs.iter().all(|(c, _)| c.position == WordPosition::Unknown));
    assert_eq!(m.samples(), fixture_model().samples());
}

#[test]
fn fit_is_deterministic() {
    let (train, _) = fixture_split();
    let a = DurationModel::fit(train).unwrap();
    let b = DurationModel::fit(train).unwrap();
    assert_eq!(a, b);
    let cfg = bincode::config::standard();
    assert_eq!(
        bincode::serde::encode_to_vec(&a, cfg).unwrap(),
        bincode::serde::encode_to_vec(&b, cfg).unwrap()
    );
}

#[test]
fn serde_round_trips_and_validates() {
    let model = fixture_model();
    let json = serde_json::to_string(model).unwrap();
    // serde_json's default float parser may miss the last bit; bincode is exact.
    let back: DurationModel = serde_json::from_str(&json).unwrap();
    assert_eq!(back.phonemes().len(), model.phonemes().len());
    let close = |a: f64, b: f64| (a - b).abs() <= 1e-12 * b.abs();
    for p in [N, ER, AW, T] {
        assert!(close(back.predict(&ctx(p)), model.predict(&ctx(p))), "{p}");
    }
    let cfg = bincode::config::standard().with_limit::<{ 1 << 20 }>();
    let bytes = bincode::serde::encode_to_vec(model, cfg).unwrap();
    let (back, used): (DurationModel, usize) = bincode::serde::decode_from_slice(&bytes, cfg).unwrap();
    assert_eq!(used, bytes.len());
    assert_eq!(&back, model);
    assert_eq!(back.predict(&ctx(ER)), model.predict(&ctx(ER)));

    let mut value: serde_json::Value = serde_json::from_str(&json).unwrap();
    value["effects"][2] = serde_json::json!([0.0, 1.0]);
    let err = serde_json::from_value::<DurationModel>(value).unwrap_err().to_string();
    assert!(err.contains("effect table 2 (previous phone) has 2 entries, expected 12"), "{err}");
    let mut value: serde_json::Value = serde_json::from_str(&json).unwrap();
    value["min_duration"] = serde_json::json!(-1.0);
    assert!(serde_json::from_value::<DurationModel>(value).unwrap_err().to_string().contains("min_duration"));
    let mut value: serde_json::Value = serde_json::from_str(&json).unwrap();
    let first = value["phonemes"][0].clone();
    value["phonemes"].as_array_mut().unwrap().push(first);
    assert!(
        serde_json::from_value::<DurationModel>(value).unwrap_err().to_string().contains("appears twice")
    );
}

#[test]
fn fit_errors() {
    assert_eq!(DurationModel::fit(&[]).unwrap_err(), LexiconError::NoTrainingData { utterances: 0 });
    let silent = Alignment::new(vec![PhoneSegment { phoneme: SIL, start: 0.0, end: 1.0 }]).unwrap();
    assert_eq!(
        DurationModel::fit(&[(silent.clone(), None)]).unwrap_err(),
        LexiconError::NoTrainingData { utterances: 1 }
    );
    let (a, _) = utterance(0.1, &[("bin", &[(B, 0.05), (IH, 0.08), (N, 0.07)])], 0.1);
    let bad_words = vec![WordSegment { word: "bin".into(), start: 0.1, end: f64::NAN }];
    let err = DurationModel::fit(&[(silent, None), (a.clone(), Some(bad_words))]).unwrap_err();
    assert!(matches!(err, LexiconError::InvalidWord { utterance: 1, index: 0, .. }), "{err:?}");
    assert!(err.to_string().starts_with("training utterance 2 word 1 (\"bin\")"), "{err}");
    for params in [
        DurationParams { min_duration: 0.0, ..DurationParams::default() },
        DurationParams { shrinkage: f64::NAN, ..DurationParams::default() },
        DurationParams { prior: -1.0, ..DurationParams::default() },
    ] {
        assert!(matches!(
            DurationModel::fit_with(&[(a.clone(), None)], &params).unwrap_err(),
            LexiconError::InvalidOption { .. }
        ));
    }
}

#[test]
fn silence_labels_in_words_are_pauses() {
    // A words tier that writes "sil" for pauses: its phones are not a word.
    let (a, words) = utterance(0.2, &[("bin", &[(B, 0.05), (IH, 0.08), (N, 0.07)])], 0.2);
    let mut words = words.unwrap();
    words[0].word = "sil".into();
    let obs = training_contexts(&a, Some(&words)).unwrap();
    assert!(obs.iter().all(|(c, _)| c.position != WordPosition::Unknown));
    assert_eq!(obs[0].0.position, WordPosition::Initial);
}

fn arb_context() -> impl Strategy<Value = PhoneContext> {
    let phoneme = proptest::sample::select(Phoneme::ALL.to_vec());
    let position = proptest::sample::select(vec![
        WordPosition::Single,
        WordPosition::Initial,
        WordPosition::Medial,
        WordPosition::Final,
        WordPosition::Unknown,
    ]);
    let neighbour = proptest::sample::select(vec![
        Neighbour::Silence,
        Neighbour::Vowel,
        Neighbour::VoicedConsonant,
        Neighbour::VoicelessConsonant,
    ]);
    (phoneme, position, any::<bool>(), any::<bool>(), neighbour.clone(), neighbour, 0usize..12).prop_map(
        |(phoneme, position, phrase_initial, phrase_final, previous, next, word_length)| PhoneContext {
            phoneme,
            position,
            phrase_initial,
            phrase_final,
            previous,
            next,
            word_length,
        },
    )
}

proptest! {
    #[test]
    fn predictions_are_finite_and_above_the_floor(c in arb_context()) {
        let m = fixture_model();
        let d = m.predict(&c);
        prop_assert!((MIN_DURATION..2.0).contains(&d), "{d}");
        let e = m.explain(&c);
        prop_assert_eq!(e.seconds, d);
        prop_assert!(e.effects.iter().all(|x| x.is_finite()));
    }
}

#[test]
fn factors_can_be_left_out() {
    let (train, _) = fixture_split();
    let none =
        DurationModel::fit_with(train, &DurationParams { factors: [false; 5], ..DurationParams::default() })
            .unwrap();
    let no_sweep =
        DurationModel::fit_with(train, &DurationParams { iterations: 0, ..DurationParams::default() })
            .unwrap();
    assert_eq!(none, no_sweep, "no factor fitted = the per-phoneme intercepts alone");
    let mut only_position = [false; 5];
    only_position[0] = true;
    let m = DurationModel::fit_with(
        train,
        &DurationParams { factors: only_position, ..DurationParams::default() },
    )
    .unwrap();
    for f in 1..5 {
        for class in [DurationClass::Vowel, DurationClass::VoicedConsonant, DurationClass::VoicelessConsonant]
        {
            assert!((0..12).filter_map(|l| m.effect(f, class, l)).all(|e| e == 0.0));
        }
    }
    assert!((0..10).filter_map(|l| m.effect(0, DurationClass::Vowel, l)).any(|e| e != 0.0));
    assert_eq!(m.effect(5, DurationClass::Vowel, 0), None);
    assert_eq!(m.effect(1, DurationClass::Vowel, 2), None);
}
