//! Hand-built databases, stub substitution rules and helpers shared by the tests.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use triseme_core::{Alignment, PhoneSegment, Phoneme, SubstitutionRule};
use triseme_selection::{TriphoneDb, UtteranceTrack};

/// Frames per second of every hand-built utterance (GRID's).
pub const FPS: f64 = 25.0;

/// `Phoneme::parse_label`, panicking on a typo in a test.
pub fn ph(symbol: &str) -> Phoneme {
    Phoneme::parse_label(symbol).expect("test phoneme")
}

/// An alignment from `(symbol, start, end)` rows.
pub fn alignment(rows: &[(&str, f64, f64)]) -> Alignment {
    Alignment::new(rows.iter().map(|&(p, start, end)| PhoneSegment { phoneme: ph(p), start, end }).collect())
        .expect("valid test alignment")
}

/// Angle step of the circle trajectory of utterance `u1`.
pub const STEP: f64 = std::f64::consts::PI / 8.0;

/// Frame `f` of `u1`: the point at angle `f · STEP` on the unit circle (2 coefficients).
pub fn circle(f: usize) -> [f64; 2] {
    let a = f as f64 * STEP;
    [a.cos(), a.sin()]
}

/// `u1`: sil B IH N sil over 12 frames (0.48 s), B only 30 ms long, on a unit-circle trajectory.
pub fn u1() -> UtteranceTrack {
    let al = alignment(&[
        ("sil", 0.0, 0.12),
        ("B", 0.12, 0.15),
        ("IH", 0.15, 0.28),
        ("N", 0.28, 0.40),
        ("sil", 0.40, 0.48),
    ]);
    let data: Vec<f32> = (0..12).flat_map(circle).map(|v| v as f32).collect();
    UtteranceTrack::from_f32("u1", FPS, al, 12, 2, data).expect("u1")
}

/// `u2`: sil B IH T over 10 frames (0.40 s), no final silence, on a still (constant) trajectory
/// for its first 6 frames and a straight line after.
pub fn u2() -> UtteranceTrack {
    let al = alignment(&[("sil", 0.0, 0.08), ("B", 0.08, 0.20), ("IH", 0.20, 0.30), ("T", 0.30, 0.40)]);
    let data: Vec<f32> = (0..10)
        .flat_map(|f| if f < 6 { [0.5f32, 0.5] } else { [0.5 + (f - 5) as f32 * 0.25, 0.5] })
        .collect();
    UtteranceTrack::from_f32("u2", FPS, al, 10, 2, data).expect("u2")
}

/// The two-utterance database `[u1, u2]`.
pub fn tiny_db() -> TriphoneDb {
    TriphoneDb::new(2, vec![u1(), u2()]).expect("tiny db")
}

/// Only the desired phoneme itself is a valid substitute, at cost 0.
pub struct ExactOnly;

impl SubstitutionRule for ExactOnly {
    fn viseme_cost(&self, desired: Phoneme, candidate: Phoneme) -> Option<f64> {
        (desired == candidate).then_some(0.0)
    }
}

/// Fixed classes: the same phoneme costs 0, another phoneme of the same class costs 1,
/// anything else is invalid. Classes: bilabials {P, B, M}, alveolars {T, D, N, S, Z, L},
/// velars {K, G, NG}, vowels (all), silence {SIL, PIT}; every other phoneme is alone.
pub struct SameClass;

fn class(p: Phoneme) -> u32 {
    use Phoneme as P;
    match p {
        P::P | P::B | P::M => 1,
        P::T | P::D | P::N | P::S | P::Z | P::L => 2,
        P::K | P::G | P::NG => 3,
        P::SIL | P::PIT => 4,
        p if p.is_vowel() => 5,
        other => 100 + Phoneme::ALL.iter().position(|&q| q == other).expect("inventory") as u32,
    }
}

impl SubstitutionRule for SameClass {
    fn viseme_cost(&self, desired: Phoneme, candidate: Phoneme) -> Option<f64> {
        if desired == candidate { Some(0.0) } else { (class(desired) == class(candidate)).then_some(1.0) }
    }
}

/// A seeded random database: `utterances` utterances of 3–12 phones drawn from `alphabet`
/// (with `SIL` at both ends), 40 ms to 200 ms each (some 30 ms), on a random smooth
/// `dim`-coefficient trajectory at 25 fps.
pub fn random_db(seed: u64, utterances: usize, alphabet: &[Phoneme], dim: usize) -> TriphoneDb {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let tracks = (0..utterances)
        .map(|u| {
            let n = rng.random_range(3..=12usize);
            let mut t = 0.0f64;
            let mut segs = Vec::with_capacity(n + 2);
            for i in 0..n + 2 {
                let phoneme = if i == 0 || i == n + 1 {
                    Phoneme::SIL
                } else {
                    alphabet[rng.random_range(0..alphabet.len())]
                };
                let ms: u32 = if rng.random_bool(0.15) { 30 } else { rng.random_range(40..=200) };
                let end = t + f64::from(ms) / 1000.0;
                segs.push(PhoneSegment { phoneme, start: t, end });
                t = end;
            }
            let al = Alignment::new(segs).expect("random alignment");
            let frames = (t * FPS).ceil() as usize;
            let phase: Vec<f64> = (0..dim).map(|_| rng.random_range(0.0..std::f64::consts::TAU)).collect();
            let freq: Vec<f64> = (0..dim).map(|_| rng.random_range(0.5..4.0)).collect();
            let data: Vec<f32> = (0..frames)
                .flat_map(|f| {
                    let time = (f as f64 + 0.5) / FPS;
                    (0..dim)
                        .map(|d| {
                            ((std::f64::consts::TAU * freq[d] * time + phase[d]).sin() / (d as f64 + 1.0))
                                as f32
                        })
                        .collect::<Vec<_>>()
                })
                .collect();
            UtteranceTrack::from_f32(format!("r{u}"), FPS, al, frames, dim, data).expect("random track")
        })
        .collect();
    TriphoneDb::new(dim, tracks).expect("random db")
}

/// Asserts `|a − b| <= tol` elementwise.
pub fn assert_close(a: &[f64], b: &[f64], tol: f64) {
    assert_eq!(a.len(), b.len(), "lengths differ: {a:?} vs {b:?}");
    for (i, (x, y)) in a.iter().zip(b).enumerate() {
        assert!((x - y).abs() <= tol, "element {i}: {x} vs {y} (tolerance {tol}); {a:?} vs {b:?}");
    }
}
