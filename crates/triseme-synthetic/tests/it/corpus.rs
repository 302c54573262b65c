use triseme_core::{Phoneme, Quartet, VisemeTable};
use triseme_synthetic::corpus::{CorpusConfig, CorpusError, LIPS9, generate};

/// A small planted table (a few Table 1 rows) and a toy face: the nine lip points plus a
/// ring of "upper face" points far from the lips.
fn config(seed: u64) -> CorpusConfig {
    let table: VisemeTable = [
        (Phoneme::W, "6111"),
        (Phoneme::F, "1111"),
        (Phoneme::V, "3112"),
        (Phoneme::JH, "1312"),
        (Phoneme::ZH, "0002"),
        (Phoneme::SIL, "2223"),
        (Phoneme::PIT, "0000"),
    ]
    .into_iter()
    .map(|(p, s)| (p, s.parse::<Quartet>().unwrap()))
    .collect();
    let mut face = vec![[0.0; 3]; 468];
    for (i, v) in face.iter_mut().enumerate() {
        let a = i as f64 * 0.1;
        *v = [6.0 * a.cos(), 6.0 + 2.0 * a.sin(), 3.0];
    }
    let lip = [
        [-2.0, -3.0, 5.0],
        [2.0, -3.0, 5.0],
        [-0.7, -2.6, 5.6],
        [0.7, -2.6, 5.6],
        [-0.7, -3.6, 5.5],
        [0.7, -3.6, 5.5],
        [0.0, -2.9, 5.6],
        [0.0, -3.1, 5.6],
        [0.0, -3.8, 5.4],
    ];
    for (j, &i) in LIPS9.iter().enumerate() {
        face[i] = lip[j];
    }
    let mut cfg = CorpusConfig::new(table, face, seed);
    cfg.utterances = 30;
    cfg
}

#[test]
fn shapes_alignments_and_determinism() {
    let cfg = config(3);
    let a = generate(&cfg).unwrap();
    let b = generate(&cfg).unwrap();
    assert_eq!(a, b, "same seed, same corpus");
    assert_ne!(generate(&config(4)).unwrap(), a, "another seed, another corpus");
    assert_eq!(a.len(), 30);
    for u in &a {
        let frames = u.landmarks.frames();
        assert_eq!(u.landmarks.points(), 468);
        assert!((u.phones.end() - frames as f64 / 25.0).abs() < 1e-9, "alignment ends with the last frame");
        assert_eq!(u.phones.start(), 0.0);
        assert!(
            u.phones.segments()[0].phoneme.is_silence()
                && u.phones.segments().last().unwrap().phoneme.is_silence()
        );
        assert!(u.landmarks.as_slice().iter().all(|v| v.is_finite()));
        // GRID's convention: normalised image coordinates.
        for t in 0..frames {
            let [x, y, _] = u.landmarks.point(t, 61);
            assert!((0.0..1.0).contains(&x) && (0.0..1.0).contains(&y));
        }
    }
    // No PIT in a recorded corpus; every speech phoneme of the table occurs.
    let phones: Vec<Phoneme> = a.iter().flat_map(|u| u.phones.segments().iter().map(|s| s.phoneme)).collect();
    assert!(!phones.contains(&Phoneme::PIT));
    for p in [Phoneme::W, Phoneme::F, Phoneme::V, Phoneme::JH, Phoneme::ZH] {
        assert!(phones.iter().filter(|&&x| x == p).count() >= 40, "{p} occurs often");
    }
}

#[test]
fn the_lips_move_and_the_far_face_does_not() {
    let mut cfg = config(5);
    cfg.head_motion = false;
    cfg.noise_px = 0.0;
    let u = &generate(&cfg).unwrap()[0];
    let spread = |p: usize| {
        let xs: Vec<f32> = (0..u.landmarks.frames()).map(|t| u.landmarks.point(t, p)[1]).collect();
        let (lo, hi) = xs.iter().fold((f32::MAX, f32::MIN), |(a, b), &x| (a.min(x), b.max(x)));
        f64::from(hi - lo) * 288.0
    };
    assert!(spread(14) > 1.0, "inner lower lip moves by pixels: {}", spread(14));
    assert!(spread(200) < 1e-3, "a point far from the lips stays put: {}", spread(200));
}

#[test]
fn invalid_configs_are_errors() {
    let mut cfg = config(1);
    cfg.utterances = 0;
    assert!(matches!(generate(&cfg), Err(CorpusError::InvalidParameter { name: "utterances", .. })));
    let mut cfg = config(1);
    cfg.base_face.truncate(300);
    assert!(matches!(generate(&cfg), Err(CorpusError::InvalidParameter { name: "lip_points", .. })));
    let mut cfg = config(1);
    cfg.table = [(Phoneme::SIL, Quartet::PIT)].into_iter().collect();
    assert!(matches!(generate(&cfg), Err(CorpusError::InvalidParameter { name: "table", .. })));
}

#[test]
fn a_streamed_utterance_depends_on_the_seed_and_its_index_alone() {
    use triseme_synthetic::corpus::Streamed;
    let s = Streamed::new(&config(3)).unwrap();
    let (a, b) = (s.utterance(5, None), s.utterance(2, None));
    assert_eq!(Streamed::new(&config(3)).unwrap().utterance(5, None), a, "regenerated in another order");
    assert_ne!(a.landmarks, b.landmarks);
    assert_ne!(Streamed::new(&config(4)).unwrap().utterance(5, None).landmarks, a.landmarks);
    let plan = s.plan(5, None);
    assert_eq!((plan.phones.clone(), plan.frames), (a.phones.clone(), a.landmarks.frames()));
    assert!((a.phones.end() - a.landmarks.frames() as f64 / 25.0).abs() < 1e-9);
    assert!(a.landmarks.as_slice().iter().all(|v| v.is_finite()));
    // A cut keeps the first frames' phones and ends the alignment with the last kept frame.
    let cut = s.utterance(5, Some(10));
    assert_eq!(cut.landmarks.frames(), 10);
    assert_eq!(s.plan(5, Some(10)).frames, 10);
    assert!((cut.phones.end() - 0.4).abs() < 1e-12);
    assert_eq!(cut.phones.segments()[0].phoneme, a.phones.segments()[0].phoneme);
}
