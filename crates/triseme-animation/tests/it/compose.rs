//! The composition: blend through v2/w2, self-resynthesis identity, resampling, short phones,
//! long silences, neutral fallbacks, validation.

use triseme_animation::{
    AnimationError, Composition, PhoneChoice, SOURCE_TIME_TOLERANCE, Timeline, Track, TriphoneSource,
};
use triseme_core::{Matrix, Phoneme};

use crate::support::{alignment, max_abs_diff, own_choices, random_track, reference_sample};

use Phoneme::*;

const FPS: f64 = 25.0;

/// Three target phones played by triphones cut from three different recordings.
fn three_track_case() -> (triseme_core::Alignment, Vec<Matrix>) {
    let a = alignment(0.0, &[(SIL, 0.31), (B, 0.07), (AA, 0.22), (T, 0.03), (SIL, 0.5)]);
    let tracks = (0..5).map(|s| random_track(100 + s, 40, 4)).collect();
    (a, tracks)
}

fn source(track: &Matrix, prev_start: f64, centre_start: f64, centre_end: f64) -> PhoneChoice<'_> {
    PhoneChoice::Recorded(TriphoneSource {
        track: Track::new(track, FPS),
        prev_start,
        centre_start,
        centre_end,
    })
}

fn mixed_choices(tracks: &[Matrix]) -> Vec<PhoneChoice<'_>> {
    // Source spans of assorted lengths, some shorter than a frame, one of zero length.
    vec![
        source(&tracks[0], 0.10, 0.30, 0.61),
        source(&tracks[1], 0.40, 0.52, 0.555),
        source(&tracks[2], 0.21, 0.33, 0.62),
        source(&tracks[3], 0.80, 0.80, 0.83),
        source(&tracks[4], 0.33, 0.90, 1.40),
    ]
}

#[test]
fn blend_passes_through_v2_and_w2_at_phone_boundaries() {
    let (a, tracks) = three_track_case();
    let choices = mixed_choices(&tracks);
    let c = Composition::new(&a, choices.clone(), 4).unwrap();
    let segs = a.segments();
    for i in 0..segs.len() {
        let PhoneChoice::Recorded(src) = choices[i] else { unreachable!() };
        let mut v2 = vec![0.0; 4];
        src.track.sample_into(src.centre_start, &mut v2);
        // At the phone's start, exactly v2 of its own triphone (from both sides of the join).
        assert_eq!(c.eval_phone(i, 0.0), v2, "phone {i} at u = 0");
        assert_eq!(c.eval(segs[i].start), v2, "phone {i} at its start time");
        if i + 1 < segs.len() {
            // At u = 1 the curve of phone i has arrived at w2, where phone i + 1 starts.
            let PhoneChoice::Recorded(next) = choices[i + 1] else { unreachable!() };
            let mut w2 = vec![0.0; 4];
            next.track.sample_into(next.centre_start, &mut w2);
            assert_eq!(c.eval_phone(i, 1.0), w2, "phone {i} at u = 1");
            // Continuity: just before the boundary the curve is close to w2.
            let before = c.eval(segs[i].end - 1e-9);
            assert!(max_abs_diff(&before, &w2) < 1e-5, "jump at the start of phone {}", i + 1);
        }
    }
}

#[test]
fn blend_is_the_smoothstep_mix_of_both_parts_in_the_middle() {
    let (a, tracks) = three_track_case();
    let choices = mixed_choices(&tracks);
    let c = Composition::new(&a, choices.clone(), 4).unwrap();
    let (PhoneChoice::Recorded(p1), PhoneChoice::Recorded(p2)) = (choices[1], choices[2]) else {
        unreachable!()
    };
    for u in [0.1, 0.25, 0.5, 0.9] {
        let mut part_a = vec![0.0; 4];
        let mut part_b = vec![0.0; 4];
        p1.track.sample_into(p1.centre_start + u * (p1.centre_end - p1.centre_start), &mut part_a);
        p2.track.sample_into(p2.prev_start + u * (p2.centre_start - p2.prev_start), &mut part_b);
        let beta = u * u * (3.0 - 2.0 * u);
        let expected: Vec<f64> =
            part_a.iter().zip(&part_b).map(|(x, y)| (1.0 - beta) * x + beta * y).collect();
        assert!(max_abs_diff(&c.eval_phone(1, u), &expected) < 1e-12, "u = {u}");
    }
}

#[test]
fn the_last_phone_has_only_its_centre_part() {
    let (a, tracks) = three_track_case();
    let choices = mixed_choices(&tracks);
    let c = Composition::new(&a, choices.clone(), 4).unwrap();
    let PhoneChoice::Recorded(last) = choices[4] else { unreachable!() };
    for u in [0.0, 0.5, 1.0] {
        let mut expected = vec![0.0; 4];
        last.track.sample_into(last.centre_start + u * (last.centre_end - last.centre_start), &mut expected);
        assert!(max_abs_diff(&c.eval_phone(4, u), &expected) < 1e-12, "u = {u}");
    }
}

#[test]
fn an_utterance_resynthesised_from_its_own_triphones_is_reproduced() {
    // 30 ms phones (shorter than a frame), a long silence, ordinary phones.
    let a = alignment(
        0.0,
        &[
            (SIL, 0.59),
            (B, 0.07),
            (IH, 0.03),
            (N, 0.1),
            (SIL, 1.2),
            (L, 0.03),
            (UW, 0.03),
            (S, 0.19),
            (SIL, 0.76),
        ],
    );
    let duration = a.end();
    let frames = (duration * FPS).ceil() as usize;
    let track = random_track(7, frames, 6);
    let choices = own_choices(&a, Track::new(&track, FPS));
    let c = Composition::new(&a, choices, 6).unwrap();
    let tl = Timeline::for_alignment(&a, FPS).unwrap();
    assert_eq!(tl.frames(), frames);
    let out = c.render(&tl).unwrap();
    let err = max_abs_diff(out.as_slice(), track.as_slice());
    assert!(err < 1e-9, "resynthesis differs from the recording by {err}");
}

#[test]
fn resynthesis_resamples_the_recording_at_30_and_60_fps() {
    let a = alignment(0.0, &[(SIL, 0.4), (P, 0.03), (AA, 0.21), (M, 0.06), (SIL, 1.3)]);
    let track = random_track(11, 50, 3);
    let c = Composition::new(&a, own_choices(&a, Track::new(&track, FPS)), 3).unwrap();
    for fps in [25.0, 30.0, 60.0, 100.0] {
        let tl = Timeline::for_alignment(&a, fps).unwrap();
        assert_eq!(tl.frames(), (2.0 * fps) as usize, "{fps} fps");
        let out = c.render(&tl).unwrap();
        for n in 0..tl.frames() {
            let expected = reference_sample(&track, FPS, tl.time(n));
            let err = max_abs_diff(out.row(n), &expected);
            assert!(err < 1e-9, "{fps} fps, frame {n}: {err}");
        }
    }
}

#[test]
fn very_short_source_and_target_spans_stay_finite_and_interpolate() {
    // A 30 ms target phone played by a 30 ms source phone between two frame centres, and a
    // source span of zero length: values stay within the neighbouring frames.
    let a = alignment(0.0, &[(SIL, 0.1), (T, 0.03), (IY, 0.03), (SIL, 0.1)]);
    let track = Matrix::from_rows(&[[0.0], [1.0], [2.0], [3.0], [4.0], [5.0], [6.0], [7.0]]);
    let choices = vec![
        source(&track, 0.0, 0.0, 0.07),
        source(&track, 0.05, 0.07, 0.10), // centre spans frame centres 0.06 → 0.10
        source(&track, 0.09, 0.09, 0.09), // zero-length: holds 0.09 (value 1.75)
        source(&track, 0.09, 0.12, 0.2),
    ];
    let c = Composition::new(&a, choices, 1).unwrap();
    assert!((c.eval_phone(1, 0.0)[0] - 1.25).abs() < 1e-12);
    // Phone 1's centre part goes 0.07 → 0.10 (values 1.25 → 2.0), its blended-in part
    // (triphone 2's left context, zero length) is 1.75 throughout.
    assert!((c.eval_phone(1, 1.0)[0] - 1.75).abs() < 1e-12);
    // Phone 2 at u = 0.5: its own zero-length centre (1.75) and triphone 3's left context at
    // 0.105 s (2.125), half each.
    assert!((c.eval_phone(2, 0.5)[0] - (0.5 * 1.75 + 0.5 * 2.125)).abs() < 1e-12);
    let tl = Timeline::for_alignment(&a, 60.0).unwrap();
    let out = c.render(&tl).unwrap();
    assert!(out.as_slice().iter().all(|v| v.is_finite() && (0.0..=7.0).contains(v)));
}

#[test]
fn neutral_phones_use_zero_coefficients_on_both_sides() {
    let a = alignment(0.0, &[(SIL, 0.2), (AA, 0.2), (SIL, 0.2)]);
    let track = Matrix::from_rows(&vec![[3.0, -1.0]; 20]);
    let choices = vec![source(&track, 0.0, 0.0, 0.2), PhoneChoice::Neutral, source(&track, 0.2, 0.4, 0.6)];
    let c = Composition::new(&a, choices, 2).unwrap();
    // Phone 0 blends from the track (u = 0) into the neutral phone's left context (zeros).
    assert_eq!(c.eval_phone(0, 0.0), vec![3.0, -1.0]);
    assert_eq!(c.eval_phone(0, 1.0), vec![0.0, 0.0]);
    assert!(max_abs_diff(&c.eval_phone(0, 0.5), &[1.5, -0.5]) < 1e-12);
    // The neutral phone starts at zero and blends into the next triphone's left context.
    assert_eq!(c.eval_phone(1, 0.0), vec![0.0, 0.0]);
    assert_eq!(c.eval_phone(1, 1.0), vec![3.0, -1.0]);
    // All neutral: the mean everywhere.
    let c = Composition::new(&a, vec![PhoneChoice::Neutral; 3], 2).unwrap();
    let out = c.render(&Timeline::for_alignment(&a, 30.0).unwrap()).unwrap();
    assert!(out.as_slice().iter().all(|&v| v == 0.0));
    assert_eq!(out.rows(), 18);
}

#[test]
fn a_long_silence_is_stretched_from_a_short_source() {
    let a = alignment(0.0, &[(SIL, 4.0), (M, 0.1), (SIL, 2.0)]);
    let track = random_track(3, 30, 2);
    let choices = vec![
        source(&track, 0.0, 0.1, 0.3), // 4 s of silence played by 0.2 s of recording
        source(&track, 0.1, 0.3, 0.4),
        source(&track, 0.3, 0.4, 0.6),
    ];
    let c = Composition::new(&a, choices, 2).unwrap();
    let tl = Timeline::for_alignment(&a, 25.0).unwrap();
    let out = c.render(&tl).unwrap();
    assert_eq!(out.rows(), 153);
    // Frame times map linearly: the middle of the silence samples the middle of both of its
    // sources, which here are the same recorded time, 0.2 s.
    let mut expected = vec![0.0; 2];
    Track::new(&track, FPS).sample_into(0.2, &mut expected);
    assert!(max_abs_diff(&c.eval(2.0), &expected) < 1e-12);
}

#[test]
fn a_frame_centre_past_the_alignment_end_extrapolates_the_last_phone() {
    // 0.97 s at 25 fps: 25 frames, the last centre at 0.98 > 0.97.
    let a = alignment(0.0, &[(SIL, 0.5), (AA, 0.47)]);
    let track = random_track(5, 25, 2);
    let c = Composition::new(&a, own_choices(&a, Track::new(&track, FPS)), 2).unwrap();
    let tl = Timeline::for_alignment(&a, FPS).unwrap();
    assert_eq!(tl.frames(), 25);
    let out = c.render(&tl).unwrap();
    assert!(max_abs_diff(out.as_slice(), track.as_slice()) < 1e-9);
}

#[test]
fn a_nan_frame_is_an_error_that_names_the_frame_unless_its_weight_is_zero() {
    let a = alignment(0.0, &[(SIL, 0.2), (AA, 0.2)]);
    let mut track = random_track(1, 10, 2);
    track.row_mut(7)[1] = f64::NAN;
    let c = Composition::new(&a, own_choices(&a, Track::new(&track, FPS)), 2).unwrap();
    let err = c.render(&Timeline::for_alignment(&a, 100.0).unwrap()).unwrap_err();
    match err {
        AnimationError::NonFiniteComposed { frame, phone: 1, column: 1, .. } => {
            // Frame 7 of the recording sits at 0.30 s; 100 fps frames between 0.26 and 0.34 see it.
            assert!((26..34).contains(&frame), "frame {frame}");
        }
        other => panic!("unexpected {other}"),
    }
    // An exact frame time does not read the NaN neighbour.
    let mut out = vec![0.0; 2];
    Track::new(&track, FPS).sample_into(0.26, &mut out);
    assert_eq!(out, track.row(6).to_vec());
}

#[test]
fn invalid_inputs_are_errors_naming_the_phone_and_value() {
    let a = alignment(0.0, &[(SIL, 0.2), (AA, 0.2)]);
    let track = random_track(2, 10, 2);
    let empty = Matrix::zeros(0, 2);
    let good = source(&track, 0.0, 0.2, 0.4);
    let check = |choices: Vec<PhoneChoice<'_>>, dim: usize, want: &str| {
        let err = Composition::new(&a, choices, dim).unwrap_err();
        let msg = err.to_string();
        assert!(msg.contains(want), "{msg:?} should contain {want:?}");
        assert!(!msg.ends_with('.'), "{msg}");
    };
    check(vec![good], 2, "2 phones but 1 phone choices");
    check(vec![good, good], 3, "phone 0: the source track has 2 coefficients per frame, expected 3");
    check(vec![good, good], 0, "dim = 0");
    check(vec![good, source(&empty, 0.0, 0.0, 0.0)], 2, "phone 1: the source track has no frames");
    check(vec![good, source(&track, 0.3, 0.2, 0.4)], 2, "phone 1: source times prev_start 0.3");
    check(vec![good, source(&track, 0.0, 0.2, 0.1)], 2, "centre_end 0.1 do not hold");
    check(vec![source(&track, 0.0, f64::NAN, 0.4), good], 2, "phone 0: source time centre_start = NaN");
    check(vec![good, source(&track, 0.0, 0.2, 0.5)], 2, "centre_end = 0.5 lies outside the track");
    let bad_fps = PhoneChoice::Recorded(TriphoneSource {
        track: Track { frames: &track, fps: 0.0, origin: 0.0 },
        prev_start: 0.0,
        centre_start: 0.0,
        centre_end: 0.0,
    });
    check(vec![good, bad_fps], 2, "phone 1: source track fps = 0");
    // Within the tolerance a time just past the recording is accepted (TextGrid rounding).
    let edge = source(&track, 0.0, 0.2, 0.4 + 0.5 * SOURCE_TIME_TOLERANCE);
    assert!(Composition::new(&a, vec![good, edge], 2).is_ok());
}

#[test]
fn a_track_with_an_origin_is_sampled_in_its_own_time() {
    // The same recording, once whole and once as a slice starting at frame 4 (origin 0.16 s).
    let a = alignment(0.0, &[(SIL, 0.2), (AA, 0.2)]);
    let whole = random_track(9, 20, 2);
    let slice = Matrix::new(16, 2, whole.as_slice()[8..].to_vec()).unwrap();
    let sliced = Track { frames: &slice, fps: FPS, origin: 0.16 };
    let src = |track| {
        PhoneChoice::Recorded(TriphoneSource { track, prev_start: 0.2, centre_start: 0.3, centre_end: 0.5 })
    };
    let c1 = Composition::new(&a, vec![src(Track::new(&whole, FPS)); 2], 2).unwrap();
    let c2 = Composition::new(&a, vec![src(sliced); 2], 2).unwrap();
    let tl = Timeline::for_alignment(&a, 50.0).unwrap();
    assert!(max_abs_diff(c1.render(&tl).unwrap().as_slice(), c2.render(&tl).unwrap().as_slice()) < 1e-12);
}

#[test]
fn rendering_is_deterministic_to_the_bit() {
    let (a, tracks) = three_track_case();
    let tl = Timeline::for_alignment(&a, 60.0).unwrap();
    let render = || Composition::new(&a, mixed_choices(&tracks), 4).unwrap().render(&tl).unwrap();
    let (x, y) = (render(), render());
    let bits = |m: &Matrix| m.as_slice().iter().map(|v| v.to_bits()).collect::<Vec<_>>();
    assert_eq!(bits(&x), bits(&y));
}
