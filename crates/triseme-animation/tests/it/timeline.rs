//! Frame-time convention, frame counts, time normalisation and the blend weight.

use triseme_animation::{AnimationError, MAX_FRAMES, Timeline, denormalise, normalise, smoothstep};
use triseme_core::Phoneme;

use crate::support::alignment;

#[test]
fn frame_counts_follow_ceil_of_duration_times_fps() {
    let cases: &[(f64, f64, f64, usize)] = &[
        (0.0, 3.0, 25.0, 75),
        (0.0, 2.96, 25.0, 74), // 2.96·25 is 74.00000000000001 in floating point
        (0.0, 3.0, 30.0, 90),
        (0.0, 3.0, 60.0, 180),
        (0.0, 2.97, 25.0, 75), // 74.25 frames → 75
        (0.0, 0.03, 25.0, 1),  // one 30 ms phone: shorter than a frame, still one frame
        (1.5, 1.51, 25.0, 1),
        (0.0, 1.0 / 3.0, 30.0, 10),
    ];
    for &(start, end, fps, expected) in cases {
        let tl = Timeline::covering(start, end, fps).unwrap();
        assert_eq!(tl.frames(), expected, "[{start}, {end}) at {fps} fps");
    }
}

#[test]
fn frame_n_is_sampled_at_its_centre() {
    let tl = Timeline::covering(0.0, 3.0, 25.0).unwrap();
    assert_eq!(tl.time(0), 0.02);
    assert!((tl.time(74) - 2.98).abs() < 1e-12);
    let tl = Timeline::covering(1.0, 2.0, 60.0).unwrap();
    assert!((tl.time(0) - (1.0 + 0.5 / 60.0)).abs() < 1e-15);
    assert!(tl.time(tl.frames() - 1) < 2.0);
}

#[test]
fn for_alignment_covers_the_alignment() {
    let a = alignment(0.5, &[(Phoneme::SIL, 0.4), (Phoneme::B, 0.03), (Phoneme::AA, 0.27)]);
    let tl = Timeline::for_alignment(&a, 25.0).unwrap();
    assert_eq!(tl.start(), 0.5);
    assert_eq!(tl.frames(), 18); // 0.7 s · 25
    assert_eq!(tl.fps(), 25.0);
}

#[test]
fn invalid_frame_rates_and_spans_are_errors() {
    for fps in [0.0, -25.0, f64::NAN, f64::INFINITY] {
        let err = Timeline::covering(0.0, 1.0, fps).unwrap_err();
        assert!(matches!(err, AnimationError::InvalidParameter { name: "fps", .. }), "{err}");
    }
    for (s, e) in [(1.0, 1.0), (1.0, 0.5), (f64::NAN, 1.0), (0.0, f64::INFINITY)] {
        assert!(Timeline::covering(s, e, 25.0).is_err(), "[{s}, {e})");
    }
    let err = Timeline::covering(0.0, 1e9, 1000.0).unwrap_err();
    assert!(matches!(err, AnimationError::TooManyFrames { limit: MAX_FRAMES, .. }), "{err}");
    assert!(err.to_string().contains("exceed the limit"), "{err}");
}

#[test]
fn frames_in_selects_frames_whose_centre_lies_in_the_span() {
    let tl = Timeline::covering(0.0, 3.0, 25.0).unwrap();
    // Centres at 0.02, 0.06, ...: [0.05, 0.15) holds centres 0.06, 0.10, 0.14.
    assert_eq!(tl.frames_in(0.05, 0.15), 1..4);
    // A centre on the boundary belongs to the span that starts there.
    assert_eq!(tl.frames_in(0.02, 0.06), 0..1);
    assert_eq!(tl.frames_in(-5.0, 0.0), 0..0);
    assert_eq!(tl.frames_in(2.91, 100.0), 73..75);
    assert_eq!(tl.frames_in(1.0, 0.5), 25..25);
    assert_eq!(tl.frames_in(f64::NAN, 1.0).len(), 0);
    for n in 0..tl.frames() {
        let t = tl.time(n);
        assert_eq!(tl.frames_in(t, t + 1e-9), n..n + 1, "frame {n}");
    }
}

#[test]
fn normalisation_maps_spans_exactly() {
    let spans = [(0.0, 1.0), (0.59, 0.66), (0.66, 0.69), (1.234_567, 2.0), (0.1, 0.3)];
    for (s, e) in spans {
        assert_eq!(normalise(s, s, e), 0.0);
        assert_eq!(normalise(e, s, e), 1.0);
        assert!((normalise(0.5 * (s + e), s, e) - 0.5).abs() < 1e-12);
        // Onto another span: endpoints exactly, midpoint to the midpoint.
        let (a, b) = (0.83, 0.88);
        assert_eq!(denormalise(normalise(s, s, e), a, b), a);
        assert_eq!(denormalise(normalise(e, s, e), a, b), b);
        assert!((denormalise(0.5, a, b) - 0.855).abs() < 1e-12);
    }
    // A zero-length source span maps every u to its single time, with no division.
    for u in [0.0, 0.3, 1.0] {
        assert_eq!(denormalise(u, 0.7, 0.7), 0.7);
    }
}

#[test]
fn smoothstep_rises_from_zero_to_one_with_flat_ends() {
    assert_eq!(smoothstep(0.0), 0.0);
    assert_eq!(smoothstep(1.0), 1.0);
    assert_eq!(smoothstep(0.5), 0.5);
    assert_eq!(smoothstep(-1.0), 0.0);
    assert_eq!(smoothstep(2.0), 1.0);
    let h = 1e-6;
    assert!(smoothstep(h) / h < 1e-5, "slope at 0");
    assert!((1.0 - smoothstep(1.0 - h)) / h < 1e-5, "slope at 1");
    let mut prev = 0.0;
    for i in 1..=1000 {
        let v = smoothstep(i as f64 / 1000.0);
        assert!(v >= prev, "monotone at {i}");
        prev = v;
    }
}
