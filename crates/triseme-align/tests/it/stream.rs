//! The streaming recogniser (feature `pocketsphinx`): phones out before the input ends, tiling
//! the audio, in transcript order, near the reference boundaries; phone decoding; errors.

use triseme_align::{
    BoundaryComparison, DEFAULT_DICT, PronunciationMap, RecognizerStream, StreamOptions, StreamPhone,
    compare_boundaries, read_wav,
};
use triseme_core::{Alignment, PhoneSegment};

use crate::support::{grid_dir, reference, utterances_with_audio};

fn cmudict() -> PronunciationMap {
    let text = std::fs::read_to_string(DEFAULT_DICT)
        .unwrap_or_else(|e| panic!("{DEFAULT_DICT}: {e} (install Debian's pocketsphinx-en-us)"));
    PronunciationMap::from_sphinx_dict(&text, DEFAULT_DICT).unwrap()
}

fn pcm(path: &std::path::Path) -> (Vec<i16>, f64) {
    let clip = read_wav(path).unwrap();
    let pcm: Vec<i16> = clip
        .samples
        .iter()
        .map(|&s| (f64::from(s) * 32767.0).round().clamp(-32768.0, 32767.0) as i16)
        .collect();
    let seconds = pcm.len() as f64 / 16_000.0;
    (pcm, seconds)
}

/// Streams `pcm` in 10 ms blocks: every phone with the audio pushed when it came out
/// (`None` for the flush).
fn stream(mut s: RecognizerStream, pcm: &[i16]) -> (Vec<(StreamPhone, Option<f64>)>, RecognizerStream) {
    let mut out = Vec::new();
    for block in pcm.chunks(160) {
        let new = s.push(block).unwrap();
        let now = s.pushed_seconds();
        out.extend(new.into_iter().map(|p| (p, Some(now))));
    }
    out.extend(s.finish().unwrap().into_iter().map(|p| (p, None)));
    (out, s)
}

fn tiles(phones: &[(StreamPhone, Option<f64>)], seconds: f64) -> Alignment {
    let segs: Vec<PhoneSegment> = phones.iter().map(|(p, _)| p.segment).collect();
    assert_eq!(segs[0].start, 0.0);
    for w in segs.windows(2) {
        assert_eq!(w[0].end, w[1].start, "{w:?}");
    }
    assert!((segs.last().unwrap().end - seconds).abs() < 1e-9);
    Alignment::new(segs).unwrap()
}

#[test]
fn transcript_stream_emits_phones_early_in_order_and_near_the_reference() {
    let dir = grid_dir();
    let utts = utterances_with_audio(&dir);
    let dict = cmudict();
    let options = StreamOptions::default();
    let mut boundaries = BoundaryComparison::default();
    let (mut early, mut total, mut late) = (0usize, 0usize, 0usize);
    for (utt, text) in utts.iter().take(10) {
        let (pcm, seconds) = pcm(&dir.join("audio").join(format!("{utt}.wav")));
        let s = RecognizerStream::with_transcript(&dict, text, &options).unwrap();
        let (phones, s) = stream(s, &pcm);
        assert_eq!(s.reached_end_of_transcript(), Some(true), "{utt}");
        let alignment = tiles(&phones, seconds);
        // Words come in transcript order, every word of the transcript appears.
        let words: Vec<usize> = phones.iter().filter_map(|(p, _)| p.word).collect();
        assert!(words.windows(2).all(|w| w[0] <= w[1]), "{utt}: {words:?}");
        assert_eq!(words.first(), Some(&0));
        assert_eq!(words.last(), Some(&(text.split_whitespace().count() - 1)));
        for (p, at) in &phones {
            total += 1;
            if let Some(at) = at {
                early += 1;
                // Out no later than the lag, the feature window and a frame after its end.
                late += usize::from(at - p.segment.end > 0.100 + 0.060 + 1e-9);
            }
        }
        boundaries.extend(compare_boundaries(&reference(&dir, utt).phones, &alignment));
    }
    let within = boundaries.within(0.040).unwrap();
    println!(
        "stream with transcript, 10 GRID WAVs: {early} of {total} phones before the end of the input, {late} later than 160 ms after their end; {:.1}% of boundaries within 40 ms",
        100.0 * within
    );
    // Most phones are final before the input ends (the last word and silence may wait for
    // the flush), and the boundaries stay near the offline aligner's (95.7% within 40 ms).
    assert!(early * 10 >= total * 7, "{early} of {total}");
    assert!(late * 10 <= early, "{late} of {early} phones came out late");
    assert!(within >= 0.75, "{within}");
}

#[test]
fn phone_stream_decodes_speech_phones_and_tiles_the_audio() {
    let dir = grid_dir();
    let (utt, _) = &utterances_with_audio(&dir)[0];
    let (pcm, seconds) = pcm(&dir.join("audio").join(format!("{utt}.wav")));
    let (phones, _) = stream(RecognizerStream::phones(&StreamOptions::default()).unwrap(), &pcm);
    let alignment = tiles(&phones, seconds);
    let speech = alignment.segments().iter().filter(|s| !s.phoneme.is_silence()).count();
    // A GRID sentence has about 17 phones.
    assert!((8..=40).contains(&speech), "{speech} speech phones: {alignment:?}");
    assert!(phones.iter().all(|(p, _)| p.word.is_none()));
    assert!(phones.iter().filter(|(_, at)| at.is_some()).count() * 2 >= phones.len());
}

#[test]
fn stream_refuses_push_after_finish_and_bad_models() {
    let mut s = RecognizerStream::phones(&StreamOptions::default()).unwrap();
    assert!(s.push(&[0; 160]).unwrap().is_empty());
    let flushed = s.finish().unwrap();
    assert_eq!(flushed.last().unwrap().segment.end, 0.01);
    let e = s.push(&[0; 160]).unwrap_err().to_string();
    assert!(e.contains("push after finish"), "{e}");
    // Audio that is not a whole number of frames: the phones still end at its last sample.
    let dir = grid_dir();
    let (utt, _) = &utterances_with_audio(&dir)[1];
    let (pcm, _) = pcm(&dir.join("audio").join(format!("{utt}.wav")));
    let cut = &pcm[..16_000 + 250];
    let (phones, _) = stream(RecognizerStream::phones(&StreamOptions::default()).unwrap(), cut);
    tiles(&phones, cut.len() as f64 / 16_000.0);
    let options = StreamOptions { phone_lm: "/nonexistent/phone.lm.bin".into(), ..StreamOptions::default() };
    let e = RecognizerStream::phones(&options).unwrap_err().to_string();
    assert!(e.contains("/nonexistent/phone.lm.bin") && e.contains("pocketsphinx-en-us"), "{e}");
    let options = StreamOptions { model_dir: "/nonexistent".into(), ..StreamOptions::default() };
    let e = RecognizerStream::with_transcript(&cmudict(), "bin blue", &options).unwrap_err().to_string();
    assert!(e.contains("/nonexistent") && e.contains("mdef"), "{e}");
    let e = RecognizerStream::with_transcript(&cmudict(), "bin zzyzxq", &StreamOptions::default())
        .unwrap_err()
        .to_string();
    assert!(e.contains("zzyzxq"), "{e}");
}

#[test]
fn recognisers_without_transcript_find_most_phones() {
    use triseme_align::{PhoneErrors, PocketSphinxRecognizer, Recognizer, phone_errors};
    let dir = grid_dir();
    let utts = utterances_with_audio(&dir);
    for (method, count) in [(Recognizer::Phones, 8), (Recognizer::Words, 3)] {
        let r = PocketSphinxRecognizer::new(method, cmudict()).unwrap();
        let mut errors = PhoneErrors::default();
        for (utt, _) in utts.iter().take(count) {
            let clip = read_wav(&dir.join("audio").join(format!("{utt}.wav"))).unwrap();
            let got = r.recognize(&clip).unwrap();
            assert_eq!(got.alignment.start(), 0.0);
            assert!((got.alignment.end() - clip.samples.len() as f64 / 16_000.0).abs() < 1e-9);
            assert_eq!(got.words.is_some(), method == Recognizer::Words);
            assert_eq!(got.transcript.is_some(), method == Recognizer::Words);
            errors.extend(phone_errors(&reference(&dir, utt).phones, &got.alignment));
        }
        let per = errors.rate().unwrap();
        println!("{method} on {count} GRID WAVs: PER {:.1}% ({errors:?})", 100.0 * per);
        // Far from perfect on GRID (docs/align.md: 60-70 %), but most phones are found: a
        // recogniser that returned silence or noise would score 100 % or more.
        assert!(per < 0.85, "{method}: PER {per}");
        assert!(errors.substitutions + errors.deletions < errors.reference_phones * 9 / 10);
    }
}

#[test]
fn a_carried_cepstral_mean_is_read_back_and_brings_the_boundaries_closer() {
    let dir = grid_dir();
    let utts = utterances_with_audio(&dir);
    let dict = cmudict();
    // One session: each utterance's decoder starts the running mean where the previous one left it.
    let (mut carried, mut model) = (BoundaryComparison::default(), BoundaryComparison::default());
    let mut mean: Option<Vec<f64>> = None;
    for (i, (utt, text)) in utts.iter().take(10).enumerate() {
        let (pcm, seconds) = pcm(&dir.join("audio").join(format!("{utt}.wav")));
        let options = StreamOptions { cepstral_mean: mean.clone(), ..StreamOptions::default() };
        let (phones, s) = stream(RecognizerStream::with_transcript(&dict, text, &options).unwrap(), &pcm);
        let next =
            s.cepstral_mean().unwrap_or_else(|| panic!("{utt}: no cepstral mean in the decoder's log"));
        assert_eq!(next.len(), triseme_align::CEPSTRA);
        assert!(next.iter().all(|v| v.is_finite()), "{next:?}");
        if i > 0 {
            let alone = RecognizerStream::with_transcript(&dict, text, &StreamOptions::default()).unwrap();
            let (plain, _) = stream(alone, &pcm);
            carried.extend(compare_boundaries(&reference(&dir, utt).phones, &tiles(&phones, seconds)));
            model.extend(compare_boundaries(&reference(&dir, utt).phones, &tiles(&plain, seconds)));
        }
        mean = Some(next);
    }
    let (c, m) = (carried.within(0.040).unwrap(), model.within(0.040).unwrap());
    println!(
        "9 GRID WAVs, boundaries within 40 ms: {:.1}% with a carried mean, {:.1}% from the model's",
        100.0 * c,
        100.0 * m
    );
    assert!(c > m, "carrying the mean should help on GRID's channel: {c} vs {m}");
    // A mean of the wrong length or with a NaN is refused with the reason.
    for bad in [vec![0.0; 12], vec![f64::NAN; 13]] {
        let options = StreamOptions { cepstral_mean: Some(bad), ..StreamOptions::default() };
        let err = RecognizerStream::with_transcript(&dict, "bin blue", &options).unwrap_err().to_string();
        assert!(err.contains("cepstral mean needs 13 finite values"), "{err}");
    }
}
