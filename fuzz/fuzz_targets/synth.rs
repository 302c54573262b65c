//! Fuzz target: synthesis (`triseme::Synthesizer::synthesize`) of arbitrary alignments with the
//! fixture model, under every rule and arbitrary options.
//!
//! The input is structured (`arbitrary`): a start time, up to 48 phones of any phoneme in the
//! inventory (SIL, PIT and the phonemes GRID never has included) with durations from 0 to 6.5 s
//! in 0.1 ms steps (invalid lists are refused by `Alignment::new`, which is the point), any
//! rule, averaging width, frame rate and low-pass cut-off (NaN, negative and zero included) and
//! expression uses. Every call must return `Ok` with finite frames of the model's shape, or an
//! `Err`: never panic. Frame rates that would make more than 4,000 frames are skipped (that is
//! a request for a large output, not bad input).

#![no_main]

use std::sync::OnceLock;

use arbitrary::Arbitrary;
use triseme::RuleKind;
use triseme::synth::{SynthOptions, Synthesizer};
use triseme_animation::ExpressionUse;
use triseme_core::{Alignment, PhoneSegment, Phoneme};

#[derive(Debug, Arbitrary)]
enum Fps {
    Corpus,
    Common(u8),
    Any(f64),
}

#[derive(Debug, Arbitrary)]
struct Input {
    rule: u8,
    average: u8,
    fps: Fps,
    cutoff: Option<f64>,
    start_ms: u16,
    phones: Vec<(u8, u16)>,
    expressions: Vec<(bool, f64, f64, f64)>,
}

const MAX_FRAMES: f64 = 4_000.0;

fn synthesizers() -> &'static [Synthesizer<'static>] {
    static S: OnceLock<Vec<Synthesizer<'static>>> = OnceLock::new();
    S.get_or_init(|| {
        let model = &triseme_fuzz::fixture().model;
        RuleKind::ALL.iter().map(|&r| Synthesizer::new(model, r).expect("every rule builds")).collect()
    })
}

libfuzzer_sys::fuzz_target!(|input: Input| {
    let segments: Vec<PhoneSegment> = {
        let mut t = f64::from(input.start_ms) / 1000.0;
        input
            .phones
            .iter()
            .take(48)
            .map(|&(p, d)| {
                let start = t;
                t += f64::from(d) * 1e-4;
                PhoneSegment { phoneme: Phoneme::ALL[usize::from(p) % Phoneme::ALL.len()], start, end: t }
            })
            .collect()
    };
    let Ok(alignment) = Alignment::new(segments) else { return };
    let fps = match input.fps {
        Fps::Corpus => 25.0,
        Fps::Common(i) => [24.0, 25.0, 29.97, 30.0, 50.0, 60.0, 100.0, 1.0][usize::from(i) % 8],
        Fps::Any(f) => f,
    };
    if fps.is_finite() && fps > 0.0 && (alignment.end() - alignment.start()) * fps > MAX_FRAMES {
        return;
    }
    let expressions = input
        .expressions
        .iter()
        .take(3)
        .map(|&(known, intensity, start, end)| ExpressionUse {
            name: if known { "smile".into() } else { String::new() },
            intensity,
            start,
            end,
        })
        .collect();
    let options = SynthOptions {
        fps,
        cutoff_hz: input.cutoff,
        expressions,
        extra_expressions: Vec::new(),
        average: usize::from(input.average % 33),
        // Odd averages also run the default hybrid synthesis (the fixture model has a target).
        guide: (input.average % 2 == 1)
            .then(|| triseme::guided::GuideOptions { average: usize::from(input.average % 33), ..triseme::synth::DEFAULT_GUIDE }),
    };
    let synth = &synthesizers()[usize::from(input.rule) % RuleKind::ALL.len()];
    if let Ok(out) = synth.synthesize(&alignment, &options) {
        let frames = &out.animation.frames;
        assert!(frames.frames() > 0, "an animation has frames");
        assert_eq!(frames.points(), triseme_fuzz::fixture().model.points);
        assert!(
            frames.as_slice().iter().all(|v| v.is_finite()),
            "synthesis returned non-finite coordinates instead of an error"
        );
    }
});
