//! Missing frames: filled within the limits, reported beyond them.

use rand::Rng;
use triseme_core::{LandmarkSeq, Pose, Registration};
use triseme_registration::{Registrar, RegistrationConfig};

use crate::{base_face, rng, seq_of, small_rotation, to_frame};

/// 40 frames of a moving face, with missing runs: 0..3 (leading, 3), 10..12 (interior, 2),
/// 20..35 (interior, 15: too long), 38..40 (trailing, 2).
fn gappy_sequence() -> (LandmarkSeq, Vec<bool>) {
    let face = base_face();
    let mut r = rng(3);
    let missing = |t: usize| t < 3 || (10..12).contains(&t) || (20..35).contains(&t) || t >= 38;
    let frames: Vec<Vec<f32>> = (0..40)
        .map(|t| {
            if missing(t) {
                return vec![f32::NAN; 3 * face.len()];
            }
            let pose = Pose {
                rotation: small_rotation(&mut r, 0.1),
                translation: [0; 3].map(|_| r.random_range(-10.0..10.0)),
                scale: r.random_range(0.95..1.05),
            };
            to_frame(&face.iter().map(|p| pose.apply(*p)).collect::<Vec<_>>(), 0.0, &mut r)
        })
        .collect();
    (seq_of(&frames), (0..40).map(|t| !missing(t)).collect())
}

fn config(max_gap: usize, max_edge_gap: usize) -> RegistrationConfig {
    RegistrationConfig { max_gap, max_edge_gap, ..RegistrationConfig::default() }
}

#[test]
fn short_gaps_are_filled_and_long_ones_reported() {
    let (seq, valid) = gappy_sequence();
    let registrar = Registrar::fit(config(12, 3), [&seq]).unwrap();
    let out = registrar.register(&seq).unwrap();
    assert_eq!(out.filled, vec![0, 1, 2, 10, 11, 38, 39]);
    assert_eq!(out.unfilled, (20..35).collect::<Vec<_>>());
    for t in 0..40 {
        assert_eq!(out.poses[t].is_some(), valid[t], "frame {t}: pose only for recorded frames");
        let frame = out.frames.frame(t);
        if out.unfilled.contains(&t) {
            assert!(frame.iter().all(|v| v.is_nan()), "frame {t} must stay NaN");
        } else {
            assert!(frame.iter().all(|v| v.is_finite()), "frame {t} must be finite");
        }
    }
    // Leading run holds frame 3, trailing run holds frame 37.
    for t in 0..3 {
        assert_eq!(out.frames.frame(t), out.frames.frame(3));
    }
    for t in 38..40 {
        assert_eq!(out.frames.frame(t), out.frames.frame(37));
    }
    // Interior run: linear between frames 9 and 12 (weights 1/3, 2/3).
    for (t, w) in [(10, 1.0 / 3.0), (11, 2.0 / 3.0)] {
        for ((v, a), b) in out.frames.frame(t).iter().zip(out.frames.frame(9)).zip(out.frames.frame(12)) {
            let expect = (1.0 - w) * f64::from(*a) + w * f64::from(*b);
            assert!((f64::from(*v) - expect).abs() < 1e-4, "frame {t}: {v} vs {expect}");
        }
    }
}

#[test]
fn limits_decide_what_is_filled() {
    let (seq, _) = gappy_sequence();
    // Edges not allowed, interior up to 15.
    let registrar = Registrar::fit(config(15, 0), [&seq]).unwrap();
    let out = registrar.register(&seq).unwrap();
    let mut filled: Vec<usize> = vec![10, 11];
    filled.extend(20..35);
    assert_eq!(out.filled, filled);
    assert_eq!(out.unfilled, vec![0, 1, 2, 38, 39]);
    // Nothing allowed.
    let registrar = Registrar::fit(config(0, 0), [&seq]).unwrap();
    let out = registrar.register(&seq).unwrap();
    assert!(out.filled.is_empty());
    assert_eq!(out.unfilled.len(), 3 + 2 + 15 + 2);
}

#[test]
fn a_partly_missing_frame_counts_as_missing() {
    let (seq, _) = gappy_sequence();
    let mut data = seq.clone();
    data.frame_mut(5)[100] = f32::INFINITY;
    let registrar = Registrar::fit(config(12, 3), [&seq]).unwrap();
    let out = registrar.register(&data).unwrap();
    assert!(out.poses[5].is_none());
    assert!(out.filled.contains(&5));
}

#[test]
fn unregister_restores_the_recorded_frames() {
    let (seq, valid) = gappy_sequence();
    let registrar = Registrar::fit(config(12, 3), [&seq]).unwrap();
    let out = registrar.register(&seq).unwrap();
    let back = registrar.unregister(&out).unwrap();
    for t in (0..40).filter(|&t| valid[t]) {
        for (a, b) in back.frame(t).iter().zip(seq.frame(t)) {
            assert!((a - b).abs() < 2e-6, "frame {t}: {a} vs {b}");
        }
    }
    // A held leading frame goes back through frame 3's pose, so it equals recorded frame 3.
    for (a, b) in back.frame(0).iter().zip(seq.frame(3)) {
        assert!((a - b).abs() < 2e-6);
    }
    assert!(back.frame(25).iter().all(|v| v.is_nan()));
    // Without a pose, only the coordinate scale is undone.
    let plain = registrar.to_corpus_frame(out.frames.frame(4), None).unwrap();
    for (i, (a, b)) in plain.iter().zip(out.frames.frame(4)).enumerate() {
        let cs = registrar.config().coordinate_scale[i % 3];
        assert!((f64::from(*a) - f64::from(*b) / cs).abs() < 1e-6);
    }
}
