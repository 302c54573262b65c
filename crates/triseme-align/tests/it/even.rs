//! The even-spacing aligner, exercised through the core `Aligner` trait.

use triseme_align::{AlignError, EvenAligner, PronunciationMap, compare_boundaries, read_wav};
use triseme_core::{Aligner, AudioClip, Phoneme};

use crate::support::{
    fixture_dir, grid_dir, reference, reference_pronunciations, tone, utterances_with_audio,
};

/// Any aligner, through the trait only.
fn align_with<A: Aligner>(aligner: &A, clip: &AudioClip, text: &str) -> triseme_core::Alignment {
    aligner.align(clip, text).unwrap()
}

fn speech(a: &triseme_core::Alignment) -> Vec<Phoneme> {
    a.segments().iter().filter(|s| !s.phoneme.is_silence()).map(|s| s.phoneme).collect()
}

#[test]
fn covers_the_audio_with_the_transcripts_phones() {
    let dir = fixture_dir();
    let utts = utterances_with_audio(&dir);
    assert_eq!(utts.len(), 40);
    let aligner = EvenAligner::new(reference_pronunciations(&dir, &utts));
    for (utt, text) in &utts[..5] {
        let clip = read_wav(&dir.join("audio").join(format!("{utt}.wav"))).unwrap();
        let duration = clip.samples.len() as f64 / 16_000.0;
        let got = aligner.align_words(&clip, text).unwrap();
        let a = &got.alignment;
        assert_eq!(a.start(), 0.0);
        assert!((a.end() - duration).abs() < 1e-9, "{utt}: ends at {} not {duration}", a.end());
        assert_eq!(a.segments()[0].phoneme, Phoneme::SIL, "{utt}: GRID clips start with silence");
        assert_eq!(a.segments()[a.len() - 1].phoneme, Phoneme::SIL);
        let r = reference(&dir, utt);
        assert_eq!(speech(a), speech(&r.phones), "{utt}");
        // Speech phones share the region evenly.
        let d: Vec<f64> =
            a.segments().iter().filter(|s| !s.phoneme.is_silence()).map(|s| s.duration()).collect();
        for x in &d {
            assert!((x - d[0]).abs() < 1e-9, "{utt}: uneven {d:?}");
        }
        // Words: the transcript's words in order, tiling the alignment with pauses.
        let written: Vec<&str> =
            got.words.iter().filter(|w| !w.word.is_empty()).map(|w| w.word.as_str()).collect();
        assert_eq!(written, text.split_whitespace().collect::<Vec<_>>());
        assert_eq!(got.words[0].start, 0.0);
        assert_eq!(got.words.last().unwrap().end, a.end());
        for pair in got.words.windows(2) {
            assert_eq!(pair[0].end, pair[1].start);
        }
        // The speech region is found: the first phone starts within 150 ms of the reference's.
        let first = |al: &triseme_core::Alignment| {
            al.segments().iter().find(|s| !s.phoneme.is_silence()).unwrap().start
        };
        assert!(
            (first(a) - first(&r.phones)).abs() < 0.15,
            "{utt}: onset {} vs {}",
            first(a),
            first(&r.phones)
        );
        // Through the trait: the same alignment.
        assert_eq!(&align_with(&aligner, &clip, text), a);
    }
}

#[test]
fn baseline_accuracy_is_measurable() {
    // Not an acceptance bar: the baseline's numbers, so the recogniser's can be compared.
    let dir = grid_dir();
    let utts = utterances_with_audio(&dir);
    let aligner = EvenAligner::new(reference_pronunciations(&dir, &utts));
    let mut total = triseme_align::BoundaryComparison::default();
    for (utt, text) in &utts {
        let clip = read_wav(&dir.join("audio").join(format!("{utt}.wav"))).unwrap();
        total.extend(compare_boundaries(&reference(&dir, utt).phones, &aligner.align(&clip, text).unwrap()));
    }
    let within = total.within(0.040).unwrap();
    println!(
        "even aligner on {} GRID WAVs: {} boundaries, {:.1}% within 40 ms, median {:.0} ms, p95 {:.0} ms",
        utts.len(),
        total.errors.len() + total.unpaired,
        100.0 * within,
        1000.0 * total.quantile(0.5).unwrap(),
        1000.0 * total.quantile(0.95).unwrap()
    );
    // The reference map holds every variant a word had (`a`: AH and EY); the aligner takes the
    // first, so a few phones differ from the reference's.
    assert!(total.unpaired * 20 < total.errors.len(), "{} unpaired", total.unpaired);
    assert!(within > 0.05 && within < 0.80, "{within}");
}

#[test]
fn errors_reach_the_caller() {
    let mut m = PronunciationMap::new();
    m.insert("go", vec![Phoneme::G, Phoneme::OW]);
    let aligner = EvenAligner::new(m);
    let clip = AudioClip {
        sample_rate: 16_000,
        samples: tone(200.0, 0.3, 16_000, 0.5).iter().map(|&v| v as f32).collect(),
    };
    let e = aligner.align(&clip, "go went").unwrap_err();
    assert!(matches!(e, AlignError::UnknownWords { .. }), "{e:?}");
    let silent = AudioClip { sample_rate: 16_000, samples: vec![0.0; 8000] };
    assert!(matches!(aligner.align(&silent, "go").unwrap_err(), AlignError::Silent { .. }));
    let short = AudioClip { sample_rate: 16_000, samples: clip.samples[..800].to_vec() };
    let e = aligner.align(&short, "go go go").unwrap_err();
    assert_eq!(
        e.to_string(),
        "<audio clip>: audio of 0.050 s is too short for 6 phones (at least 0.180 s at the minimum phone length)"
    );
}

#[test]
fn other_sample_rates_are_resampled_first() {
    let mut m = PronunciationMap::new();
    m.insert("go", vec![Phoneme::G, Phoneme::OW]);
    let aligner = EvenAligner::new(m);
    let mut samples = vec![0.0f32; 44_100];
    for (i, s) in samples.iter_mut().enumerate().skip(11_025).take(22_050) {
        *s = 0.3 * (i as f32 * 0.05).sin();
    }
    let got = aligner.align_words(&AudioClip { sample_rate: 44_100, samples }, "go").unwrap();
    let segs = got.alignment.segments();
    assert_eq!(
        segs.iter().map(|s| s.phoneme).collect::<Vec<_>>(),
        [Phoneme::SIL, Phoneme::G, Phoneme::OW, Phoneme::SIL]
    );
    assert!((segs[1].start - 0.25).abs() <= 0.011, "{}", segs[1].start);
    assert!((segs[2].end - 0.75).abs() <= 0.011, "{}", segs[2].end);
    assert!((got.alignment.end() - 1.0).abs() < 1e-9);
}
