use std::collections::BTreeMap;

use proptest::prelude::*;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use triseme_core::{Matrix, Phoneme, Quartet, VisemeCoder, VisemeTable};
use triseme_viseme_model::{AxisOrder, Branch, StarAxes, StarCoder, VisemeModelError, Weighting};

use crate::gauss;

/// A star with its centre at the origin and unit axes along the first four coordinates.
fn unit_star(dim: usize) -> StarAxes {
    let axes = (0..4)
        .map(|i| {
            let mut e = vec![0.0; dim];
            e[i] = 1.0;
            Branch { extremity: e, population: 100 }
        })
        .collect();
    StarAxes { centre: vec![0.0; dim], axes, dropped: vec![] }
}

fn q(s: &str) -> Quartet {
    s.parse().unwrap()
}

fn participation(d: [u8; 4]) -> f64 {
    let s: f64 = d.iter().map(|&x| f64::from(x)).sum();
    let s2: f64 = d.iter().map(|&x| f64::from(x).powi(2)).sum();
    if s2 > 0.0 { s * s / s2 } else { 1.0 }
}

/// Samples whose eq. (2) spreads, after participation-ratio weighting, are exactly
/// proportional to the planted digits: `10·dᵢ` samples on axis i and 10 at the centre, all at
/// the same radius r with r² ∝ PR(d)·(Σd + 1).
fn planted_samples(table: &[(Phoneme, &str)], jitter: f64, seed: u64) -> BTreeMap<Phoneme, Matrix> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let c = table
        .iter()
        .map(|(_, s)| {
            let d = q(s).digits();
            participation(d) * (d.iter().map(|&x| f64::from(x)).sum::<f64>() + 1.0)
        })
        .fold(0.0, f64::max);
    let mut out = BTreeMap::new();
    for &(p, s) in table {
        let d = q(s).digits();
        let r = (participation(d) * (d.iter().map(|&x| f64::from(x)).sum::<f64>() + 1.0) / c).sqrt();
        let mut rows: Vec<Vec<f64>> = vec![];
        for _ in 0..10 {
            rows.push((0..6).map(|_| jitter * 0.1 * gauss(&mut rng)).collect());
        }
        for (axis, &digit) in d.iter().enumerate() {
            for _ in 0..10 * usize::from(digit) {
                let mut x: Vec<f64> = (0..6).map(|_| jitter * 0.1 * gauss(&mut rng)).collect();
                x[axis] = r * (1.0 + jitter * gauss(&mut rng));
                rows.push(x);
            }
        }
        out.insert(p, Matrix::from_rows(&rows));
    }
    out
}

const SOME_OF_TABLE1: &[(Phoneme, &str)] = &[
    (Phoneme::W, "6111"),
    (Phoneme::F, "1111"),
    (Phoneme::V, "3112"),
    (Phoneme::P, "2113"),
    (Phoneme::M, "2123"),
    (Phoneme::CH, "1011"),
    (Phoneme::JH, "1312"),
    (Phoneme::SH, "0212"),
    (Phoneme::ZH, "0002"),
    (Phoneme::G, "2411"),
    (Phoneme::EY, "3331"),
    (Phoneme::IX, "3031"),
    (Phoneme::SIL, "2223"),
];

#[test]
fn planted_quartets_are_recovered_exactly() {
    let samples = planted_samples(SOME_OF_TABLE1, 0.0, 1);
    let coder = StarCoder::new(unit_star(6), AxisOrder::AsFitted);
    let coding = coder.code_detailed(&samples).unwrap();
    for &(p, s) in SOME_OF_TABLE1 {
        assert_eq!(coding.table.get(p), Some(q(s)), "{p}");
    }
    // Eq. (2) bookkeeping: n_i and N.
    let w = &coding.spreads[&Phoneme::W];
    // The 10 samples exactly at the centre are equally close to every axis; ties go to the
    // first axis (they add nothing to q).
    assert_eq!(w.per_axis, [70, 10, 10, 10]);
    assert_eq!(w.samples, 100);
    assert!((w.participation - participation([6, 1, 1, 1])).abs() < 1e-12);
    assert!((w.q[0] - 70.0 / 100.0 * w.mean_square[0]).abs() < 1e-12, "q = n_i/N · d_X_i");
}

#[test]
fn noisy_planted_quartets_are_mostly_recovered() {
    let samples = planted_samples(SOME_OF_TABLE1, 0.05, 2);
    let coding = StarCoder::new(unit_star(6), AxisOrder::AsFitted).code_detailed(&samples).unwrap();
    let mut exact = 0;
    let mut total = 0;
    for &(p, s) in SOME_OF_TABLE1 {
        let got = coding.table.get(p).unwrap().digits();
        for (g, w) in got.iter().zip(q(s).digits()) {
            total += 1;
            exact += usize::from(*g == w);
            assert!(g.abs_diff(w) <= 1, "{p}: {got:?} vs {s}");
        }
    }
    assert!(exact * 10 >= total * 9, "{exact}/{total} digits exact");
}

#[test]
fn down_weighting_lowers_clusters_that_spread_over_several_axes() {
    let samples = planted_samples(SOME_OF_TABLE1, 0.0, 1);
    let mut coder = StarCoder::new(unit_star(6), AxisOrder::AsFitted);
    coder.weighting = Weighting::None;
    let plain = coder.code_detailed(&samples).unwrap();
    let weighted = StarCoder::new(unit_star(6), AxisOrder::AsFitted).code_detailed(&samples).unwrap();
    // EY spreads on three axes: without the weighting it comes out larger relative to W.
    let ey_plain: u32 = plain.table.get(Phoneme::EY).unwrap().spread();
    let ey_weighted: u32 = weighted.table.get(Phoneme::EY).unwrap().spread();
    assert!(ey_plain > ey_weighted, "{ey_plain} vs {ey_weighted}");
    // Normalisation: the largest digit is Q = 6 in both.
    for c in [&plain, &weighted] {
        assert_eq!(c.table.iter().flat_map(|(_, q)| q.digits()).max(), Some(6));
    }
}

#[test]
fn axis_order_is_matched_to_a_reference() {
    let samples = planted_samples(SOME_OF_TABLE1, 0.0, 1);
    let reference: VisemeTable = SOME_OF_TABLE1.iter().map(|&(p, s)| (p, q(s))).collect();
    let shuffled = unit_star(6).reordered(&[2, 0, 3, 1]);
    let as_fitted = StarCoder::new(shuffled.clone(), AxisOrder::AsFitted).code(&samples).unwrap();
    assert_ne!(as_fitted, reference);
    assert_eq!(as_fitted.get(Phoneme::W), Some(q("1611")), "W's axis is now second");
    let coding = StarCoder::new(shuffled, AxisOrder::MatchReference(reference.clone()))
        .code_detailed(&samples)
        .unwrap();
    assert_eq!(coding.table, reference);
    assert_eq!(coding.axis_order, [1, 3, 0, 2]);
}

#[test]
fn coder_errors() {
    let coder = StarCoder::new(unit_star(6), AxisOrder::AsFitted);
    assert!(matches!(coder.code(&BTreeMap::new()), Err(VisemeModelError::NoSamples)));
    let mut wrong = BTreeMap::new();
    wrong.insert(Phoneme::B, Matrix::zeros(3, 5));
    assert!(matches!(
        coder.code(&wrong),
        Err(VisemeModelError::DimensionMismatch { phoneme: Phoneme::B, .. })
    ));
    let mut nan = BTreeMap::new();
    let mut m = Matrix::zeros(3, 6);
    m.row_mut(1)[0] = f64::NAN;
    nan.insert(Phoneme::AA, m);
    let err = coder.code(&nan).unwrap_err();
    assert_eq!(err.to_string(), "viseme sample 1 of AA has a non-finite coordinate");
    let mut centre_only = BTreeMap::new();
    centre_only.insert(Phoneme::AA, Matrix::zeros(4, 6));
    assert!(matches!(coder.code(&centre_only), Err(VisemeModelError::NoStar { .. })));
    // Empty matrices are skipped, not coded.
    let mut some = planted_samples(&SOME_OF_TABLE1[..2], 0.0, 1);
    some.insert(Phoneme::ZH, Matrix::zeros(0, 6));
    assert_eq!(coder.code(&some).unwrap().get(Phoneme::ZH), None);
}

proptest! {
    #[test]
    fn digits_are_in_range_and_the_maximum_is_q(
        seed in 0u64..1000,
        n_phonemes in 1usize..8,
        max_digit in 1u8..=6,
    ) {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let mut samples = BTreeMap::new();
        for &p in Phoneme::ALL.iter().take(n_phonemes) {
            let rows: Vec<Vec<f64>> = (0..rng.random_range(1..30))
                .map(|_| (0..6).map(|_| rng.random_range(-1.0..1.5)).collect())
                .collect();
            samples.insert(p, Matrix::from_rows(&rows));
        }
        let mut coder = StarCoder::new(unit_star(6), AxisOrder::AsFitted);
        coder.max_digit = max_digit;
        match coder.code(&samples) {
            Ok(table) => {
                prop_assert_eq!(table.len(), n_phonemes);
                let max = table.iter().flat_map(|(_, q)| q.digits()).max().unwrap();
                prop_assert_eq!(max, max_digit);
            }
            Err(VisemeModelError::NoStar { .. }) => {}
            Err(e) => prop_assert!(false, "unexpected error {e}"),
        }
    }
}
