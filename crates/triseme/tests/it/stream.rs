//! Streaming synthesis (`triseme::stream`): offline synthesis is its limit case, frames come out
//! within the look-ahead, memory stays bounded on an endless stream, bad pushes are refused.

use triseme::stream::{DEFAULT_LOOKAHEAD, Stream, StreamFrame};
use triseme::synth::{SynthOptions, Synthesizer};
use triseme::{RuleKind, SynthMode};
use triseme_core::{Alignment, Phoneme};

fn utterance(name: &str) -> Alignment {
    triseme::corpus::read_alignment(
        &crate::fixture_corpus().join(format!("utterances/{name}.TextGrid")),
        "phones",
    )
    .unwrap()
    .0
}

/// Streams `alignment` phone by phone; returns the frames and, per frame, the horizon (end of
/// the newest phone) when it came out (`None`: at finish).
fn stream(
    synth: &Synthesizer<'_>,
    options: &SynthOptions,
    lookahead: Option<f64>,
    alignment: &Alignment,
) -> (Vec<StreamFrame>, Vec<Option<f64>>) {
    let mut s = Stream::new(synth, options, lookahead).unwrap();
    let (mut frames, mut when) = (Vec::new(), Vec::new());
    for seg in alignment.segments() {
        let out = s.push(seg.phoneme, seg.start, seg.end).unwrap();
        when.extend(out.iter().map(|_| Some(seg.end)));
        frames.extend(out);
    }
    let out = s.finish().unwrap();
    when.extend(out.iter().map(|_| None));
    frames.extend(out);
    (frames, when)
}

#[test]
fn an_unbounded_look_ahead_gives_the_offline_frames_bit_for_bit() {
    let m = crate::synth::model();
    for name in ["bbal7s", "bgbh4n", "bbwt1a"] {
        let utt = utterance(name);
        for mode in SynthMode::ALL {
            let synth = Synthesizer::new(m, RuleKind::Quartet).unwrap();
            let options = SynthOptions::mode(mode);
            let offline = synth.synthesize(&utt, &options).unwrap();
            let c = offline.animation.coefficients.as_ref().unwrap();
            let (frames, when) = stream(&synth, &options, None, &utt);
            assert!(when.iter().all(Option::is_none), "nothing before finish");
            assert_eq!(frames.len(), c.rows(), "{name} {mode}");
            for (f, frame) in frames.iter().enumerate() {
                assert_eq!(frame.index, f);
                assert_eq!(frame.coefficients.as_slice(), c.row(f), "{name} {mode}: frame {f}");
            }
        }
    }
}

#[test]
fn a_bounded_look_ahead_emits_each_frame_once_within_it_and_stays_close_to_offline() {
    let m = crate::synth::model();
    let synth = Synthesizer::new(m, RuleKind::Quartet).unwrap();
    let options = SynthOptions::default();
    let utt = utterance("bbal7s");
    let offline = synth.synthesize(&utt, &options).unwrap();
    let c = offline.animation.coefficients.unwrap();
    let (frames, when) = stream(&synth, &options, Some(DEFAULT_LOOKAHEAD), &utt);
    assert_eq!(frames.len(), c.rows());
    let early = when.iter().filter(|w| w.is_some()).count();
    assert!(early > frames.len() / 2, "only {early} of {} frames came before the end", frames.len());
    for ((f, frame), w) in frames.iter().enumerate().zip(&when) {
        assert_eq!(frame.index, f, "in order, each once");
        if let Some(h) = w {
            assert!(
                frame.time <= h - DEFAULT_LOOKAHEAD + 1e-9,
                "frame {f} at {} before its look-ahead",
                frame.time
            );
        }
    }
    // Every frame within the look-ahead of a horizon came out by then: the latency is bounded.
    for (seg_end, f) in utt.segments().iter().map(|s| s.end).zip(0..) {
        let due = frames.iter().filter(|fr| fr.time <= seg_end - DEFAULT_LOOKAHEAD).count();
        let out = when.iter().filter(|w| w.is_some_and(|h| h <= seg_end)).count();
        assert!(out >= due, "after phone {f}: {out} frames out, {due} due");
    }
    // Close to offline: the mean squared difference is a small share of the motion's variance.
    let k = c.cols();
    let mut mean = vec![0.0; k];
    for r in c.iter_rows() {
        mean.iter_mut().zip(r).for_each(|(m, v)| *m += v / c.rows() as f64);
    }
    let var: f64 = c.iter_rows().flat_map(|r| r.iter().zip(&mean).map(|(v, m)| (v - m).powi(2))).sum();
    let diff: f64 = frames
        .iter()
        .zip(c.iter_rows())
        .flat_map(|(f, r)| f.coefficients.iter().zip(r).map(|(a, b)| (a - b).powi(2)))
        .sum();
    assert!(diff > 0.0, "a bounded look-ahead cannot see the future: it differs somewhere");
    // Measured: 0.20 on this utterance at 150 ms (docs/live.md has the LVE on held-out data).
    assert!(diff / var < 0.35, "stream differs from offline by {:.3} of the variance", diff / var);
}

#[test]
fn memory_stays_bounded_on_an_endless_stream() {
    let m = crate::synth::model();
    let synth = Synthesizer::new(m, RuleKind::Quartet).unwrap();
    let options = SynthOptions::default();
    let utt = utterance("bbal7s");
    let mut s = Stream::new(&synth, &options, Some(DEFAULT_LOOKAHEAD)).unwrap();
    let (mut t, mut frames, mut most) = (0.0, 0usize, (0usize, 0usize));
    // 20 000 phones (about 30 minutes of speech): the utterance's phones over and over.
    for seg in utt.segments().iter().cycle().take(20_000) {
        let d = seg.end - seg.start;
        frames += s.push(seg.phoneme, t, t + d).unwrap().len();
        t += d;
        most = (most.0.max(s.held_phones()), most.1.max(s.held_slots()));
    }
    frames += s.finish().unwrap().len();
    assert!(frames as f64 >= t * 25.0 - 1.0, "{frames} frames for {t} s");
    assert!(most.0 <= 32 && most.1 <= 32, "held at most {most:?} phones/slots");
}

#[test]
fn bad_pushes_are_refused_with_a_reason() {
    let m = crate::synth::model();
    let synth = Synthesizer::new(m, RuleKind::Quartet).unwrap();
    let options = SynthOptions::default();
    let mut s = Stream::new(&synth, &options, Some(0.1)).unwrap();
    let e = s.finish().unwrap_err().to_string();
    assert!(e.contains("no phones"), "{e}");
    let mut s = Stream::new(&synth, &options, Some(0.1)).unwrap();
    let mut frames = s.push(Phoneme::SIL, 0.0, 0.3).unwrap();
    let e = s.push(Phoneme::AA, 0.2, 0.4).unwrap_err().to_string();
    assert!(e.contains("before the previous phone"), "{e}");
    let e = s.push(Phoneme::AA, 0.3, 0.3).unwrap_err().to_string();
    assert!(e.contains("empty"), "{e}");
    let e = s.push(Phoneme::AA, f64::NAN, 0.5).unwrap_err().to_string();
    assert!(e.contains("finite"), "{e}");
    // A gap is filled with silence, and the frames still come out in order.
    frames.extend(s.push(Phoneme::AA, 0.5, 0.7).unwrap());
    frames.extend(s.finish().unwrap());
    assert_eq!(frames.len(), 18);
    assert!(frames.iter().enumerate().all(|(i, f)| f.index == i));
    let e = s.push(Phoneme::AA, 0.7, 0.8).unwrap_err().to_string();
    assert!(e.contains("after finish"), "{e}");
    let e = Stream::new(&synth, &options, Some(-1.0)).unwrap_err().to_string();
    assert!(e.contains("look-ahead"), "{e}");
}

/// A simulated recogniser on `alignment`: a 10 ms clock, the search 50 ms behind it, a phone final
/// 100 ms after its end, and the tail (the true phones after the final ones, the last cut at the
/// search) given to `LiveStream::guess` at every tick. Returns each frame with the search time
/// when it was written (`None`: at finish).
fn live(
    synth: &Synthesizer<'_>,
    options: &SynthOptions,
    guess: triseme::live::Guess,
    alignment: &Alignment,
) -> Vec<(StreamFrame, Option<f64>)> {
    let segs = alignment.segments();
    let start = segs[0].start;
    let mut s = triseme::live::LiveStream::new(synth, options, DEFAULT_LOOKAHEAD, start, guess)
        .unwrap()
        .with_average_from(DEFAULT_LOOKAHEAD - 0.04);
    let (mut out, mut next) = (Vec::new(), 0);
    let end = alignment.end();
    let mut tick = 0usize;
    while start + tick as f64 * 0.01 < end {
        tick += 1;
        let heard = (start + tick as f64 * 0.01 - 0.05).max(start);
        while next < segs.len() && segs[next].end + 0.1 <= heard + 1e-9 {
            out.extend(
                s.push(segs[next].phoneme, segs[next].start, segs[next].end)
                    .unwrap()
                    .into_iter()
                    .map(|f| (f, Some(heard))),
            );
            next += 1;
        }
        let tail: Vec<triseme_core::PhoneSegment> = segs[next..]
            .iter()
            .filter(|p| p.start < heard)
            .map(|p| triseme_core::PhoneSegment { end: p.end.min(heard), ..*p })
            .collect();
        out.extend(s.guess(&tail, heard, &[]).unwrap().into_iter().map(|f| (f, Some(heard))));
    }
    for p in &segs[next..] {
        out.extend(s.push(p.phoneme, p.start, p.end).unwrap().into_iter().map(|f| (f, None)));
    }
    out.extend(s.finish().unwrap().into_iter().map(|f| (f, None)));
    out
}

#[test]
fn guesses_write_each_frame_once_a_look_ahead_after_the_search_and_earlier_than_the_final_phones() {
    let m = crate::synth::model();
    let synth = Synthesizer::new(m, RuleKind::Quartet).unwrap();
    let options = SynthOptions::default();
    for name in ["bbal7s", "bgbh4n"] {
        let utt = utterance(name);
        let offline = synth.synthesize(&utt, &options).unwrap();
        let c = offline.animation.coefficients.unwrap();
        let guessed = live(&synth, &options, triseme::live::Guess::Tail, &utt);
        let finals = live(&synth, &options, triseme::live::Guess::Off, &utt);
        for run in [&guessed, &finals] {
            assert_eq!(run.len(), c.rows(), "{name}: every frame once");
            for (f, (frame, when)) in run.iter().enumerate() {
                assert_eq!(frame.index, f, "{name}: in order");
                if let Some(h) = when {
                    assert!(
                        frame.time <= h - DEFAULT_LOOKAHEAD + 1e-9,
                        "{name}: frame {f} before its look-ahead"
                    );
                }
            }
        }
        // The same input gives the same frames.
        assert_eq!(
            guessed,
            live(&synth, &options, triseme::live::Guess::Tail, &utt),
            "{name}: deterministic"
        );
        // A guessed frame is written a look-ahead after the search reaches it; with the final
        // phones alone it waits for the phone a look-ahead past it to be final.
        let delay = |run: &[(StreamFrame, Option<f64>)]| {
            run.iter().map(|(f, w)| w.unwrap_or(utt.end() + 0.1) - f.time).sum::<f64>() / run.len() as f64
        };
        let (dg, df) = (delay(&guessed), delay(&finals));
        assert!(dg < DEFAULT_LOOKAHEAD + 0.03, "{name}: guesses {dg:.3} s after the search");
        assert!(df > dg + 0.05, "{name}: final phones {df:.3} s, guesses {dg:.3} s");
        // A true tail keeps the frames close to offline synthesis (the open phone is cut at
        // the search, so they are not equal).
        let diff = |run: &[(StreamFrame, Option<f64>)]| -> f64 {
            run.iter()
                .zip(c.iter_rows())
                .flat_map(|((f, _), r)| f.coefficients.iter().zip(r).map(|(a, b)| (a - b).powi(2)))
                .sum()
        };
        let (eg, ef) = (diff(&guessed), diff(&finals));
        // Measured: 1.14 (bbal7s) and 1.23 (bgbh4n) times the final phones' difference; mean
        // delay 0.153 s against 0.469 and 0.450 s.
        assert!(eg > 0.0);
        assert!(eg < 1.5 * ef, "{name}: guesses differ from offline by {eg:.1}, final phones by {ef:.1}");
    }
}
