//! PocketSphinx alignment (feature `pocketsphinx`): the accuracy acceptance on the 40
//! GRID WAVs, word spans, resampled input, and errors.

use std::path::Path;

use triseme_align::{
    AlignError, BoundaryComparison, DEFAULT_DICT, PocketSphinxAligner, PronunciationMap, compare_boundaries,
    decode_wav, read_wav,
};
use triseme_core::{Aligner, AudioClip, Phoneme};

use crate::support::{fixture_dir, grid_dir, reference, tone, utterances_with_audio, wav_bytes};

/// The entries of Debian's CMUdict for the words of `texts` (parsing only those lines keeps
/// the debug-build test fast).
fn cmudict_for(texts: &[&str]) -> PronunciationMap {
    let text = std::fs::read_to_string(DEFAULT_DICT)
        .unwrap_or_else(|e| panic!("{DEFAULT_DICT}: {e} (install Debian's pocketsphinx-en-us)"));
    let wanted: std::collections::BTreeSet<String> =
        texts.iter().flat_map(|t| t.split_whitespace()).map(str::to_lowercase).collect();
    let lines: String = text
        .lines()
        .filter(|l| {
            let head = l.split_whitespace().next().unwrap_or_default();
            wanted.contains(head.split('(').next().unwrap_or_default())
        })
        .map(|l| format!("{l}\n"))
        .collect();
    PronunciationMap::from_sphinx_dict(&lines, DEFAULT_DICT).unwrap()
}

#[test]
fn phone_boundaries_match_the_grid_textgrids() {
    let dir = grid_dir();
    let utts = utterances_with_audio(&dir);
    assert_eq!(utts.len(), 40);
    let texts: Vec<&str> = utts.iter().map(|(_, t)| t.as_str()).collect();
    let aligner = PocketSphinxAligner::new(cmudict_for(&texts)).unwrap();
    let mut phones = BoundaryComparison::default();
    let mut words_within = (0usize, 0usize);
    for (utt, text) in &utts {
        let clip = read_wav(&dir.join("audio").join(format!("{utt}.wav"))).unwrap();
        let got = aligner.align_words(&clip, text).unwrap();
        let r = reference(&dir, utt);
        phones.extend(compare_boundaries(&r.phones, &got.alignment));
        // Covers the audio exactly.
        assert_eq!(got.alignment.start(), 0.0);
        assert!((got.alignment.end() - clip.samples.len() as f64 / 16_000.0).abs() < 1e-9, "{utt}");
        // The words are the transcript's, in order; their edges are phone boundaries.
        let spoken: Vec<&str> =
            got.words.iter().filter(|w| !w.word.is_empty()).map(|w| w.word.as_str()).collect();
        assert_eq!(spoken, text.split_whitespace().collect::<Vec<_>>(), "{utt}");
        let ref_words: Vec<_> = r.words.unwrap().into_iter().filter(|w| !w.word.is_empty()).collect();
        for (a, b) in got.words.iter().filter(|w| !w.word.is_empty()).zip(&ref_words) {
            for (x, y) in [(a.start, b.start), (a.end, b.end)] {
                words_within.1 += 1;
                words_within.0 += usize::from((x - y).abs() <= 0.040 + 1e-9);
            }
        }
    }
    let within = phones.within(0.040).unwrap();
    let median = phones.quantile(0.5).unwrap();
    let p95 = phones.quantile(0.95).unwrap();
    println!(
        "pocketsphinx 0.8 on {} GRID WAVs: {} phone boundaries ({} unpaired), {:.1}% within 40 ms, median {:.1} ms, p95 {:.1} ms; word boundaries {:.1}% within 40 ms",
        utts.len(),
        phones.errors.len() + phones.unpaired,
        phones.unpaired,
        100.0 * within,
        1000.0 * median,
        1000.0 * p95,
        100.0 * words_within.0 as f64 / words_within.1 as f64
    );
    assert!(within >= 0.80, "only {:.1}% of phone boundaries within 40 ms", 100.0 * within);
    assert!(median <= 0.020, "median {median}");
    assert!(words_within.0 * 10 >= words_within.1 * 8, "word boundaries {words_within:?}");
}

#[test]
fn resampled_stereo_input_aligns_like_the_original() {
    let dir = fixture_dir();
    let (utt, text) = ("bbal7s", "bin blue at l seven soon");
    let path = dir.join("audio").join(format!("{utt}.wav"));
    let aligner = PocketSphinxAligner::new(cmudict_for(&[text])).unwrap();
    let original = aligner.align(&read_wav(&path).unwrap(), text).unwrap();
    // The same audio as a 44.1 kHz stereo float file.
    let mono = read_wav(&path).unwrap();
    let up: Vec<f64> =
        triseme_align::resample(&mono.samples, 16_000, 44_100).iter().map(|&v| f64::from(v)).collect();
    let bytes = wav_bytes(&[up.clone(), up], 44_100, 32, true);
    let again = aligner.align(&decode_wav(&bytes, "stereo.wav").unwrap(), text).unwrap();
    let c = compare_boundaries(&original, &again);
    assert_eq!(c.unpaired, 0);
    assert!(c.within(0.020).unwrap() >= 0.9, "{:?}", c.errors);
}

#[test]
fn errors_are_clear() {
    let text = "bin blue at l seven soon";
    let aligner = PocketSphinxAligner::new(cmudict_for(&[text])).unwrap();
    let clip = read_wav(&fixture_dir().join("audio/bbal7s.wav")).unwrap();
    let e = aligner.align(&clip, "bin blue at l seven blorptastic").unwrap_err();
    assert_eq!(e.to_string(), "transcript has 1 unknown word: \"blorptastic\" (word 6)");
    let silent = AudioClip { sample_rate: 16_000, samples: vec![0.0; 16_000] };
    assert!(matches!(aligner.align(&silent, text).unwrap_err(), AlignError::Silent { .. }));
    let short = AudioClip { sample_rate: 16_000, samples: clip.samples[..4_000].to_vec() };
    assert!(matches!(aligner.align(&short, text).unwrap_err(), AlignError::TooShort { .. }));
    let e = PocketSphinxAligner::with_model_dir(PronunciationMap::new(), Path::new("/nonexistent/model"))
        .unwrap_err();
    assert!(matches!(e, AlignError::Model { .. }));
    assert!(e.to_string().starts_with("acoustic model /nonexistent/model: missing mdef, means"), "{e}");
    let bad = PocketSphinxAligner::new(cmudict_for(&[text])).unwrap().with_extra_args(["-nosuchoption", "1"]);
    let e = bad.align(&clip, text).unwrap_err();
    assert!(e.to_string().starts_with("pocketsphinx: the options were refused"), "{e}");
}

#[test]
fn a_tone_still_gets_a_valid_alignment_or_a_clear_error() {
    // Not speech: whatever the decoder does, the caller gets a valid alignment or an error.
    let mut m = PronunciationMap::new();
    m.insert("go", vec![Phoneme::G, Phoneme::OW]);
    let aligner = PocketSphinxAligner::new(m).unwrap();
    let samples = tone(440.0, 0.3, 16_000, 1.0).iter().map(|&v| v as f32).collect();
    match aligner.align_words(&AudioClip { sample_rate: 16_000, samples }, "go") {
        Ok(u) => {
            assert_eq!(u.alignment.start(), 0.0);
            assert!((u.alignment.end() - 1.0).abs() < 1e-9);
        }
        Err(e) => assert!(matches!(e, AlignError::Decoder { .. }), "{e:?}"),
    }
}
