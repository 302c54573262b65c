//! Expression vectors: ramps, application, building from marked segments, validation.

use triseme_animation::{
    AnimationError, DEFAULT_RAMP_SECONDS, Expression, ExpressionUse, MarkedSegment, Timeline,
    apply_expressions, apply_expressions_to_coefficients, ramp,
};
use triseme_core::{LandmarkSeq, Matrix};

fn use_of(name: &str, intensity: f64, start: f64, end: f64) -> ExpressionUse {
    ExpressionUse { name: name.into(), intensity, start, end }
}

#[test]
fn ramp_is_zero_outside_one_inside_and_continuous() {
    let (s, e, r) = (1.0, 2.0, DEFAULT_RAMP_SECONDS);
    assert_eq!(DEFAULT_RAMP_SECONDS, 0.2);
    for t in [-1.0, 0.0, 0.999, 1.0, 2.0, 2.5] {
        assert_eq!(ramp(t, s, e, r), 0.0, "t = {t}");
    }
    for t in [1.2, 1.5, 1.8] {
        assert_eq!(ramp(t, s, e, r), 1.0, "t = {t}");
    }
    assert!((ramp(1.1, s, e, r) - 0.5).abs() < 1e-12, "half way up the onset");
    assert!((ramp(1.9, s, e, r) - 0.5).abs() < 1e-12, "half way down the offset");
    // Continuous with a continuous slope: dense samples never jump, and the weight is flat at
    // the ends of each ramp.
    let h = 1e-4;
    let mut prev = ramp(0.9, s, e, r);
    let mut t = 0.9;
    while t < 2.1 {
        t += h;
        let v = ramp(t, s, e, r);
        assert!((v - prev).abs() < 1e-3, "jump at {t}: {prev} → {v}");
        prev = v;
    }
    assert!(ramp(1.0 + 1e-4, s, e, r) < 1e-6);
    assert!(1.0 - ramp(1.2 - 1e-4, s, e, r) < 1e-6);
}

#[test]
fn a_short_span_peaks_at_full_intensity_in_the_middle() {
    // 0.1 s span, ramps shortened to 0.05 s each.
    assert_eq!(ramp(1.05, 1.0, 1.1, 0.2), 1.0);
    assert!((ramp(1.025, 1.0, 1.1, 0.2) - 0.5).abs() < 1e-12);
    assert!(ramp(1.04, 1.0, 1.1, 0.2) < 1.0);
    // A ramp length of zero is a box.
    assert_eq!(ramp(1.0001, 1.0, 1.1, 0.0), 1.0);
    assert_eq!(ramp(1.1, 1.0, 1.1, 0.0), 0.0);
}

fn library() -> Vec<Expression> {
    vec![
        Expression::new("smile", vec![1.0, 0.0, 0.0, 0.0, 2.0, 0.0]).unwrap(),
        Expression::new("fear-2", vec![0.0, -1.0, 0.0, 0.0, 0.0, 1.0]).unwrap(),
    ]
}

#[test]
fn expressions_add_intensity_times_delta_inside_their_span_only() {
    let tl = Timeline::covering(0.0, 2.0, 25.0).unwrap();
    let base = LandmarkSeq::new(50, 2, (0..300).map(|i| i as f32 * 0.01).collect()).unwrap();
    let mut frames = base.clone();
    let uses = [use_of("smile", 0.5, 0.4, 1.4), use_of("fear-2", -2.0, 1.0, 1.8)];
    apply_expressions(&mut frames, &tl, &library(), &uses, DEFAULT_RAMP_SECONDS).unwrap();
    for n in 0..50 {
        let t = tl.time(n);
        let w0 = 0.5 * ramp(t, 0.4, 1.4, 0.2);
        let w1 = -2.0 * ramp(t, 1.0, 1.8, 0.2);
        let (lib, got, orig) = (library(), frames.frame(n), base.frame(n));
        for j in 0..6 {
            let want = orig[j] as f64 + w0 * lib[0].delta[j] as f64 + w1 * lib[1].delta[j] as f64;
            assert!((got[j] as f64 - want).abs() < 1e-6, "frame {n} value {j}: {} vs {want}", got[j]);
        }
        if t <= 0.4 || t >= 1.8 {
            assert_eq!(got, orig, "frame {n} at {t} s is outside both spans");
        }
    }
    // Frame 20 (0.82 s) is in the plateau of the smile only: exactly intensity · delta.
    assert!((frames.frame(20)[4] - (base.frame(20)[4] + 1.0)).abs() < 1e-6);
}

#[test]
fn expressions_apply_to_coefficients_too() {
    let tl = Timeline::covering(0.0, 1.0, 10.0).unwrap();
    let mut m = Matrix::zeros(10, 6);
    apply_expressions_to_coefficients(&mut m, &tl, &library(), &[use_of("smile", 2.0, 0.0, 1.0)], 0.2)
        .unwrap();
    assert_eq!(m.row(5), &[2.0, 0.0, 0.0, 0.0, 4.0, 0.0]);
    assert_eq!(m.row(0)[0], 2.0 * ramp(0.05, 0.0, 1.0, 0.2));
}

#[test]
fn invalid_uses_and_libraries_are_errors() {
    let tl = Timeline::covering(0.0, 1.0, 25.0).unwrap();
    let mut frames = LandmarkSeq::new(25, 2, vec![0.0; 150]).unwrap();
    let run = |lib: &[Expression], uses: &[ExpressionUse], frames: &mut LandmarkSeq| {
        apply_expressions(frames, &tl, lib, uses, 0.2).unwrap_err().to_string()
    };
    let msg = run(&library(), &[use_of("smile", 1.0, 0.0, 1.0), use_of("anger", 1.0, 0.0, 1.0)], &mut frames);
    assert_eq!(msg, "expression use 1: unknown expression \"anger\" (known: fear-2, smile)");
    let msg = run(&[], &[use_of("smile", 1.0, 0.0, 1.0)], &mut frames);
    assert_eq!(
        msg,
        "expression use 0: unknown expression \"smile\" (known: none, the expression library is empty)"
    );
    let msg = run(&library(), &[use_of("smile", 1.0, 0.8, 0.3)], &mut frames);
    assert_eq!(msg, "expression use 0 (smile): end 0.3 is not after start 0.8");
    let msg = run(&library(), &[use_of("smile", 1.0, 0.5, 0.5)], &mut frames);
    assert!(msg.contains("end 0.5 is not after start 0.5"), "{msg}");
    let msg = run(&library(), &[use_of("smile", f64::NAN, 0.0, 1.0)], &mut frames);
    assert_eq!(msg, "expression use 0 (smile): intensity = NaN is not finite");
    let msg = run(&library(), &[use_of("smile", 1.0, 0.0, f64::INFINITY)], &mut frames);
    assert!(msg.contains("end = inf is not finite"), "{msg}");
    let short = [Expression { name: "x".into(), delta: vec![1.0; 5] }];
    let msg = run(&short, &[], &mut frames);
    assert_eq!(msg, "expression \"x\" has 5 values, but a frame has 6");
    let twice = [library()[0].clone(), library()[0].clone()];
    let msg = run(&twice, &[], &mut frames);
    assert!(msg.contains("defined twice (entries 0 and 1)"), "{msg}");
    let nan = [Expression { name: "x".into(), delta: vec![0.0, 0.0, f32::NAN, 0.0, 0.0, 0.0] }];
    assert!(run(&nan, &[], &mut frames).contains("value 2 is NaN"));
    let err = apply_expressions(&mut frames, &tl, &library(), &[], -1.0).unwrap_err();
    assert!(matches!(err, AnimationError::InvalidParameter { name: "ramp_seconds", .. }));
    assert!(frames.as_slice().iter().all(|&v| v == 0.0), "a failed call leaves the frames unchanged");
    for bad in ["", "two words", "a:b", "é"] {
        assert!(
            matches!(Expression::new(bad, vec![]), Err(AnimationError::ExpressionName { .. })),
            "{bad:?}"
        );
    }
}

#[test]
fn an_expression_is_built_from_marked_segments_minus_the_neutral_face() {
    // Two sequences of 2 points; the marked frames average to (2, 2, 2, 4, 4, 4).
    let a = LandmarkSeq::new(
        4,
        2,
        [[9.0f32; 6], [1.0, 1.0, 1.0, 3.0, 3.0, 3.0], [3.0, 3.0, 3.0, 5.0, 5.0, 5.0], [9.0; 6]].concat(),
    )
    .unwrap();
    let mut b_data = [[f32::NAN; 6], [2.0, 2.0, 2.0, 4.0, 4.0, 4.0]].concat();
    b_data.extend_from_slice(&[7.0; 6]);
    let b = LandmarkSeq::new(3, 2, b_data).unwrap();
    let neutral = [1.0f32, 1.0, 1.0, 1.0, 1.0, 1.0];
    let segments = [MarkedSegment { frames: &a, range: 1..3 }, MarkedSegment { frames: &b, range: 0..2 }];
    let e = Expression::from_segments("smile", &segments, &neutral).unwrap();
    assert_eq!(e.name, "smile");
    assert_eq!(e.delta, vec![1.0, 1.0, 1.0, 3.0, 3.0, 3.0]);
    // Errors: no complete frame, a range past the end, a layout mismatch, a NaN reference.
    let only_nan = [MarkedSegment { frames: &b, range: 0..1 }];
    let err = Expression::from_segments("smile", &only_nan, &neutral).unwrap_err();
    assert_eq!(
        err.to_string(),
        "expression \"smile\": the marked segments hold no complete frame (1 frames with NaN skipped)"
    );
    let past = [MarkedSegment { frames: &b, range: 1..4 }];
    let err = Expression::from_segments("smile", &past, &neutral).unwrap_err();
    assert_eq!(err.to_string(), "marked segment 0: frames 1..4 are not within the sequence's 3 frames");
    let err = Expression::from_segments("smile", &segments, &neutral[..3]).unwrap_err();
    assert_eq!(err.to_string(), "marked segment 0 has 6 values per frame, expected 3");
    let err = Expression::from_segments("smile", &segments, &[f32::NAN; 6]).unwrap_err();
    assert!(err.to_string().starts_with("neutral reference"), "{err}");
}

#[test]
fn marked_spans_in_seconds_become_frames_through_the_timeline() {
    let tl = Timeline::covering(0.0, 3.0, 25.0).unwrap();
    let range = tl.frames_in(1.0, 1.4);
    assert_eq!(range, 25..35);
}
