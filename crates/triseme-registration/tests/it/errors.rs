//! User errors are `Result`s whose messages name the sequence, frame and value.

use triseme_core::{LandmarkSeq, Registration};
use triseme_registration::{Registrar, RegistrationConfig, RegistrationError};

use crate::{base_face, rng, seq_of, to_frame};

fn face_seq(frames: usize) -> LandmarkSeq {
    let face = base_face();
    let mut r = rng(1);
    seq_of(&(0..frames).map(|_| to_frame(&face, 0.05, &mut r)).collect::<Vec<_>>())
}

fn fitted() -> Registrar {
    Registrar::fit(RegistrationConfig::default(), [face_seq(5)]).unwrap()
}

#[test]
fn wrong_point_count_names_the_sequence() {
    let registrar = fitted();
    let short = LandmarkSeq::new(2, 467, vec![0.5; 2 * 467 * 3]).unwrap();
    let err = registrar.register_named("bbaf2n", &short).unwrap_err();
    assert_eq!(err, RegistrationError::PointCount { sequence: "bbaf2n".into(), expected: 468, actual: 467 });
    assert_eq!(err.to_string(), "bbaf2n: frames have 467 points, expected 468");
    // Inside a corpus too.
    let err =
        Registrar::fit_named(RegistrationConfig::default(), [("a", face_seq(2)), ("b", short)]).unwrap_err();
    assert!(matches!(err, RegistrationError::PointCount { ref sequence, .. } if sequence == "b"), "{err}");
}

#[test]
fn all_nan_sequence_is_an_error_naming_it() {
    let registrar = fitted();
    let nan = LandmarkSeq::new(3, 468, vec![f32::NAN; 3 * 468 * 3]).unwrap();
    let err = registrar.register_named("lrarzn", &nan).unwrap_err();
    assert_eq!(err, RegistrationError::NoValidFrame { sequence: "lrarzn".into(), frames: 3 });
    assert!(err.to_string().starts_with("lrarzn: none of its 3 frames is valid"), "{err}");
    let err = Registrar::fit(RegistrationConfig::default(), [face_seq(2), nan]).unwrap_err();
    assert!(err.to_string().starts_with("sequence 1: "), "{err}");
    let empty: [LandmarkSeq; 0] = [];
    assert_eq!(
        Registrar::fit(RegistrationConfig::default(), empty).unwrap_err(),
        RegistrationError::EmptyCorpus { sequences: 0 }
    );
}

#[test]
fn too_few_bad_or_repeated_stable_points() {
    let seq = face_seq(2);
    let fit = |stable: Vec<usize>| {
        Registrar::fit(RegistrationConfig { stable, ..RegistrationConfig::default() }, [&seq]).unwrap_err()
    };
    assert_eq!(fit(vec![1, 2]), RegistrationError::TooFewStablePoints { count: 2 });
    assert_eq!(fit(vec![]), RegistrationError::TooFewStablePoints { count: 0 });
    let err = fit(vec![1, 2, 468]);
    assert_eq!(err.to_string(), "region stable: landmark index 468 is out of range for 468 points");
    assert_eq!(fit(vec![1, 2, 1]), RegistrationError::DuplicateIndex { region: "stable".into(), index: 1 });
}

#[test]
fn a_collapsed_frame_is_an_outlier_dropped_as_missing_not_an_error() {
    // Frame 1 collapses every point onto one spot: before outlier detection this was a
    // `Degenerate` error for the whole sequence; now the frame is dropped, reported and filled.
    let mut seq = face_seq(3);
    seq.frame_mut(1).iter_mut().for_each(|v| *v = 0.5);
    let registrar = Registrar::fit_named(RegistrationConfig::default(), [("bgbh4n", &seq)]).unwrap();
    assert_eq!(registrar.reference().frames, 2, "the collapsed frame is not in the reference");
    let r = registrar.register_named("x", &seq).unwrap();
    assert_eq!(r.outliers, [1]);
    assert_eq!(r.filled, [1]);
    assert!(r.poses[1].is_none());
}

#[test]
fn implausible_frames_are_dropped_and_reported() {
    let registrar = fitted();
    let clean = registrar.register_named("clean", &face_seq(20)).unwrap();
    assert!(clean.outliers.is_empty(), "{:?}", clean.outliers);
    // One lip landmark at 1e30 (finite), one stable landmark at -1e30, one frame scaled 100x.
    let mut seq = face_seq(20);
    seq.frame_mut(4)[3 * 13 + 1] = 1e30;
    seq.frame_mut(9)[3 * 151] = -1e30;
    seq.frame_mut(15).iter_mut().for_each(|v| *v *= 100.0);
    let r = registrar.register_named("u", &seq).unwrap();
    assert_eq!(r.outliers, [4, 9, 15]);
    assert_eq!(r.filled, [4, 9, 15]);
    // Nothing of the outliers reaches the output: every coordinate stays near the face.
    let max = r.frames.as_slice().iter().fold(0.0f32, |m, v| m.max(v.abs()));
    assert!(max < 1e4, "largest registered coordinate {max}");
    // A frame whose stable landmarks do not fit the reference (shuffled among themselves:
    // same extent, wrong shape) is a residual outlier.
    let mut seq = face_seq(20);
    let stable = RegistrationConfig::default().stable;
    let frame = seq.frame(7).to_vec();
    for (k, &i) in stable.iter().enumerate() {
        let j = stable[(k + 5) % stable.len()];
        seq.frame_mut(7)[3 * i..3 * i + 3].copy_from_slice(&frame[3 * j..3 * j + 3]);
    }
    let r = registrar.register_named("v", &seq).unwrap();
    assert_eq!(r.outliers, [7]);
    // Every frame implausible: the sequence is refused, by name.
    let mut seq = face_seq(3);
    for t in 0..3 {
        seq.frame_mut(t)[0] = 1e30;
    }
    let r = registrar.register_named("w", &seq).unwrap_err();
    assert_eq!(
        r.to_string(),
        "w: none of its 3 frames is valid (every frame has a NaN or infinite coordinate, or implausible coordinates far outside the face)"
    );
}

#[test]
fn invalid_configuration_values() {
    let seq = face_seq(2);
    let bad = [
        RegistrationConfig { coordinate_scale: [360.0, 0.0, 360.0], ..RegistrationConfig::default() },
        RegistrationConfig { coordinate_scale: [f64::NAN, 1.0, 1.0], ..RegistrationConfig::default() },
        RegistrationConfig { gpa_every: 0, ..RegistrationConfig::default() },
        RegistrationConfig { gpa_max_iterations: 0, ..RegistrationConfig::default() },
        RegistrationConfig { gpa_tolerance: -1.0, ..RegistrationConfig::default() },
    ];
    for config in bad {
        let err = Registrar::fit(config.clone(), [&seq]).unwrap_err();
        assert!(matches!(err, RegistrationError::InvalidConfig { .. }), "{config:?}: {err}");
    }
    let err = fitted().to_corpus_frame(&[0.0; 6], None).unwrap_err();
    assert_eq!(err.to_string(), "frame has 6 values, expected 1404 (3 per point)");
}

#[test]
fn never_panics_on_garbage_frames() {
    let registrar = fitted();
    let mut seq = face_seq(4);
    seq.frame_mut(0).iter_mut().for_each(|v| *v = f32::MAX);
    seq.frame_mut(2).iter_mut().enumerate().for_each(|(i, v)| *v = if i % 2 == 0 { 1e-30 } else { -1e-30 });
    // Either an error or a result; never a panic, never a NaN pose.
    if let Ok(out) = registrar.register(&seq) {
        assert!(out.poses.iter().flatten().all(|p| p.scale.is_finite() && p.scale > 0.0));
    }
}
