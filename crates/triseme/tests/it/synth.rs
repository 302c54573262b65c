//! Synthesis end to end on the fixture corpus: determinism, awkward targets, evaluation.

use std::sync::OnceLock;

use triseme::synth::{SynthOptions, Synthesizer};
use triseme::{BuildConfig, Model, Quiet, RuleKind};
use triseme_core::{Alignment, PhoneSegment, Phoneme};

/// One model of the fixture corpus, shared by the tests of this module.
pub fn model() -> &'static Model {
    static MODEL: OnceLock<Model> = OnceLock::new();
    MODEL.get_or_init(|| {
        let config = BuildConfig::default();
        let corpus = triseme::corpus::load(&crate::fixture_corpus(), &config.corpus, &|| {}).unwrap();
        triseme::build(&corpus, &config, &Quiet).unwrap().0
    })
}

fn alignment(phones: &[(Phoneme, f64)]) -> Alignment {
    let mut t = 0.0;
    Alignment::new(
        phones
            .iter()
            .map(|&(phoneme, d)| {
                let s = PhoneSegment { phoneme, start: t, end: t + d };
                t += d;
                s
            })
            .collect(),
    )
    .unwrap()
}

#[test]
fn output_is_byte_identical_across_runs_for_every_rule() {
    let m = model();
    let utt = triseme::corpus::read_alignment(
        &crate::fixture_corpus().join("utterances/bbal7s.TextGrid"),
        "phones",
    )
    .unwrap()
    .0;
    for rule in RuleKind::ALL {
        let synth = Synthesizer::new(m, rule).unwrap();
        let a = synth.synthesize(&utt, &SynthOptions::default()).unwrap();
        let b = Synthesizer::new(m, rule).unwrap().synthesize(&utt, &SynthOptions::default()).unwrap();
        assert_eq!(a.animation.frames.as_slice(), b.animation.frames.as_slice(), "{rule}");
        let dir = tempfile::tempdir().unwrap();
        let (p, q) = (dir.path().join("a.glb"), dir.path().join("b.glb"));
        triseme::export::write(m, &a.animation, &p).unwrap();
        triseme::export::write(m, &b.animation, &q).unwrap();
        assert_eq!(std::fs::read(p).unwrap(), std::fs::read(q).unwrap(), "{rule}: .glb bytes");
        // 3.0 s at 25 fps.
        assert_eq!(a.animation.frames.frames(), 75);
        assert!(a.animation.frames.as_slice().iter().all(|v| v.is_finite()));
    }
}

#[test]
fn awkward_targets_synthesise() {
    use Phoneme::*;
    let m = model();
    // Phonemes the corpus lacks (ZH, OY, NG, ER; the fixture lacks more), triphones never seen,
    // 30 ms phones (shorter than a 40 ms frame), a 2 s silence, and a phoneme with no Table 1
    // entry of its own (EL → L).
    let target = alignment(&[
        (SIL, 2.0),
        (ZH, 0.03),
        (OY, 0.12),
        (NG, 0.03),
        (ER, 0.2),
        (EL, 0.03),
        (W, 0.03),
        (SIL, 2.0),
        (B, 0.1),
        (SIL, 0.5),
    ]);
    for rule in RuleKind::ALL {
        for average in [1, 24] {
            let s = Synthesizer::new(m, rule)
                .unwrap()
                .synthesize(&target, &SynthOptions { average, ..SynthOptions::default() })
                .unwrap();
            assert_eq!(s.animation.frames.frames(), (target.end() * 25.0f64).ceil() as usize);
            assert!(s.animation.frames.as_slice().iter().all(|v| v.is_finite()), "{rule} average {average}");
            assert_eq!(s.selection.slots.len(), target.len());
        }
    }
    // Another frame rate.
    let s = Synthesizer::new(m, RuleKind::Quartet)
        .unwrap()
        .synthesize(&target, &SynthOptions { fps: 60.0, ..SynthOptions::default() })
        .unwrap();
    assert_eq!(s.animation.frames.frames(), (target.end() * 60.0f64).ceil() as usize);
}

#[test]
fn the_table_is_complete_and_says_where_quartets_came_from() {
    let m = model();
    for &p in Phoneme::ALL {
        assert!(m.table.get(p).is_some(), "{p} has a quartet");
    }
    // The fixture corpus never says ZH: its quartet is the paper's.
    assert_eq!(m.sources[&Phoneme::ZH], triseme::QuartetSource::PaperTable1);
    assert_eq!(m.table.get(Phoneme::ZH), triseme_taxonomy::paper_table1().get(Phoneme::ZH));
    assert_eq!(m.sources[&Phoneme::B], triseme::QuartetSource::Learned);
    assert!(m.table1().contains("ZH†"));
}

#[test]
fn evaluation_reports_every_method_and_beats_the_mean_face() {
    let m = model();
    let config = BuildConfig::default();
    let corpus = triseme::corpus::load(&crate::fixture_corpus(), &config.corpus, &|| {}).unwrap();
    let (_, few) = corpus.split(&["bbal7s".into(), "lgaf4n".into(), "brwg8p".into()]).unwrap();
    let report = triseme::eval::evaluate(m, &few, &RuleKind::ALL, &SynthOptions::default()).unwrap();
    assert_eq!(report.utterances.len(), 3);
    for method in ["quartet", "pca", "classes", "exact", "keyframes", "mean-face"] {
        let x = report.pooled[method];
        assert!(x.frames > 0 && x.lve.is_finite() && x.lve > 0.0, "{method}: {x:?}");
    }
    // In-sample (these utterances are in the model), synthesis must beat the still mean face.
    assert!(report.pooled["quartet"].lve < report.pooled["mean-face"].lve);
    assert!(report.pooled["quartet"].opening_correlation > 0.5);
    // brwg8p's 12 leading NaN frames were filled by registration and are compared.
    let brwg = report.utterances.iter().find(|u| u.name == "brwg8p").unwrap();
    assert_eq!(brwg.methods["quartet"].frames, 75);
}

#[test]
fn text_and_expressions() {
    let m = model();
    let timed = triseme::text::timing(m, "bin blue at f two now", 1.0, false).unwrap();
    let words: Vec<&str> = timed.words.iter().map(|w| w.word.as_str()).filter(|w| !w.is_empty()).collect();
    assert_eq!(words, ["bin", "blue", "at", "f", "two", "now"]);
    let fast = triseme::text::timing(m, "bin blue at f two now", 2.0, false).unwrap();
    assert!(fast.alignment.end() < timed.alignment.end());
    let err = triseme::text::timing(m, "bin qwzxv now", 1.0, false).unwrap_err().to_string();
    assert!(err.contains("qwzxv"), "{err}");
    // An expression from a file-less library entry, applied over a span.
    let smile = triseme_animation::Expression::new("smile", vec![0.5; 3 * m.points]).unwrap();
    let options = SynthOptions {
        expressions: vec![triseme::synth::parse_expression_use("smile:1.0@0.5-1.0").unwrap()],
        extra_expressions: vec![smile],
        ..SynthOptions::default()
    };
    let synth = Synthesizer::new(m, RuleKind::Quartet).unwrap();
    let plain = synth.synthesize(&timed.alignment, &SynthOptions::default()).unwrap();
    let with = synth.synthesize(&timed.alignment, &options).unwrap();
    let frame = |s: &triseme::Synthesis, t: usize| s.animation.frames.frame(t).to_vec();
    assert_eq!(frame(&plain, 0), frame(&with, 0), "no expression before its span");
    let mid = (0.75 * 25.0) as usize;
    let d: f32 = frame(&with, mid).iter().zip(frame(&plain, mid)).map(|(a, b)| a - b).sum::<f32>()
        / (3 * m.points) as f32;
    assert!((d - 0.5).abs() < 1e-3, "full intensity in the middle of the span: {d}");
    assert!(triseme::synth::parse_expression_use("smile@0.5").is_err());
    assert!(triseme::synth::parse_expression_use("smile:1@2-1").is_err());
}

#[test]
fn the_three_synthesis_methods_differ_and_each_is_deterministic() {
    use triseme::SynthMode;
    let m = model();
    assert!(m.target.is_some(), "the default build trains the target predictor");
    let utt = triseme::corpus::read_alignment(
        &crate::fixture_corpus().join("utterances/bbal7s.TextGrid"),
        "phones",
    )
    .unwrap()
    .0;
    let synth = Synthesizer::new(m, RuleKind::Quartet).unwrap();
    assert!(synth.has_target());
    let run = |mode: SynthMode| synth.synthesize(&utt, &SynthOptions::mode(mode)).unwrap().animation.frames;
    let (h, a, p) = (run(SynthMode::Hybrid), run(SynthMode::Averaged), run(SynthMode::Paper));
    assert_eq!(h, run(SynthMode::Hybrid), "hybrid: same input, same output");
    assert_ne!(h, a);
    assert_ne!(a, p);
    assert!(h.as_slice().iter().all(|v| v.is_finite()));
    // The default is the hybrid synthesis.
    assert_eq!(synth.synthesize(&utt, &SynthOptions::default()).unwrap().animation.frames, h);
    assert_eq!("PAPER".parse::<SynthMode>().unwrap(), SynthMode::Paper);
    assert!("fast".parse::<SynthMode>().unwrap_err().contains("hybrid, averaged or paper"));
}

#[test]
fn a_version_2_bundle_loads_without_a_target_and_says_what_hybrid_needs() {
    let m = model();
    let v2 = m.to_bytes_v2().unwrap();
    assert_eq!(triseme::bundle::version_of(&v2), Some(2));
    let old = Model::from_bytes(&v2, "old.tsm").unwrap();
    assert!(old.target.is_none());
    assert_eq!(Model { target: None, ..m.clone() }, old);
    // The current version keeps the target bit for bit.
    let v3 = Model::from_bytes(&m.to_bytes().unwrap(), "new.tsm").unwrap();
    assert_eq!(&v3, m);
    let utt = alignment(&[(Phoneme::SIL, 0.2), (Phoneme::B, 0.1), (Phoneme::AA, 0.2), (Phoneme::SIL, 0.2)]);
    let synth = Synthesizer::new(&old, RuleKind::Quartet).unwrap();
    assert!(!synth.has_target());
    let err = synth.synthesize(&utt, &SynthOptions::default()).unwrap_err().to_string();
    assert!(err.contains("no target predictor") && err.contains("--synthesis averaged"), "{err}");
    let ok = synth.synthesize(&utt, &SynthOptions::mode(triseme::SynthMode::Averaged)).unwrap();
    assert!(ok.animation.frames.frames() > 0);
}

#[test]
fn the_window_baselines_train_on_the_model_and_predict_finite_trajectories() {
    use triseme::window::{self, WindowKind};
    let m = model();
    let ridge = window::train(m, WindowKind::ridge_baseline()).unwrap();
    let utt = alignment(&[(Phoneme::SIL, 0.2), (Phoneme::B, 0.1), (Phoneme::AA, 0.2), (Phoneme::SIL, 0.2)]);
    let pred = window::predict(&ridge, 25.0, &utt, 0.0, 60.0, 42).unwrap();
    assert_eq!((pred.rows(), pred.cols()), (42, m.face_pca.components()));
    assert!(pred.as_slice().iter().all(|v| v.is_finite()));
    // Frame labels: the phone containing each frame centre, SIL outside.
    let labels = window::frame_labels(&utt, 0.0, 10.0, 8);
    let b = window::label_of(Phoneme::B);
    assert_eq!(labels[2], b, "frame 2's centre 0.25 s lies in B");
    assert_eq!(labels[7], window::label_of(Phoneme::SIL), "beyond the end");
}

#[test]
fn the_table_bootstrap_is_seeded_bounded_and_marks_what_it_does_not_reproduce() {
    let m = model();
    let a = triseme::stability::bootstrap(m, 60, 0).unwrap();
    assert_eq!(a, triseme::stability::bootstrap(m, 60, 0).unwrap(), "same seed, same numbers");
    assert_ne!(a, triseme::stability::bootstrap(m, 60, 1).unwrap(), "another seed draws other resamples");
    assert_eq!(a.len(), m.learned.len(), "one row per learned phoneme");
    for s in &a {
        assert_eq!(m.learned.get(s.phoneme), Some(s.quartet));
        assert!((0.0..=1.0).contains(&s.same) && s.same <= s.within_one, "{s:?}");
        for (lo, hi) in s.digit_interval {
            assert!(lo <= hi && hi <= 6, "{s:?}");
        }
    }
    // The fixture's 42 utterances give some quartets that resampling does not reproduce
    // (docs/results.md) and, with ~1,500 samples, some that it does.
    assert!(a.iter().any(|s| !s.stable()), "{a:?}");
    assert!(a.iter().any(|s| s.stable()), "{a:?}");
    let unstable: std::collections::BTreeSet<_> =
        a.iter().filter(|s| !s.stable()).map(|s| s.phoneme).collect();
    let marked = m.table1_marked(&unstable);
    for p in &unstable {
        assert!(marked.contains(&format!("{p}?")), "{p} unmarked in\n{marked}");
    }
    assert_eq!(m.table1_marked(&Default::default()), m.table1());
}

#[test]
fn every_rule_has_one_name_in_the_facade_and_the_substitution_crate() {
    let m = model();
    for kind in RuleKind::ALL {
        let rule = triseme::synth::rule_for(m, kind).unwrap();
        assert_eq!(rule.name(), kind.name());
        assert_eq!(kind.name().parse::<RuleKind>().unwrap(), kind);
    }
}
