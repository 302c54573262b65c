//! Planted low-rank data are recovered; projection and reconstruction round-trip; a subsample
//! fit agrees with the full fit.

use triseme_core::LinearBasis;
use triseme_pca::{Pca, PcaParams};

use crate::{planted, principal_cosines};

const VARIANCES: [f64; 5] = [100.0, 50.0, 20.0, 10.0, 5.0];
const SIGMA: f64 = 0.05;
const D: usize = 60;

fn components(p: &Pca, k: usize) -> Vec<&[f64]> {
    (0..k).map(|i| p.component(i)).collect()
}

/// 4,000 samples of a rank-5 signal in 60-D plus noise σ = 0.05: the leading variances match the
/// planted ones within 10% (the sampling error of a variance from 4,000 samples is about
/// √(2/4000) ≈ 2.2%), the trailing ones lie in the Marchenko–Pastur band of the noise,
/// σ²·(1 ± √γ)² with γ = 55/4000 (±5% slack), the span is the
/// planted span (every principal-angle cosine ≥ 0.9999), and 5 components reconstruct every
/// sample to the noise left outside the span, σ·√(55/60), within 5%.
#[test]
fn planted_low_rank_structure_is_recovered() {
    let data = planted(1, 4000, D, &VARIANCES, SIGMA);
    let pca = Pca::fit(&PcaParams { components: 10, every: 1 }, &data.rows).unwrap();
    assert_eq!((pca.components(), pca.dim(), pca.samples()), (10, D, 4000));
    for (got, want) in pca.explained_variance().iter().zip(VARIANCES) {
        assert!((got / (want + SIGMA * SIGMA) - 1.0).abs() < 0.1, "variance {got} vs planted {want}");
    }
    let gamma = (D - 5) as f64 / 4000.0;
    let (lo, hi) =
        (SIGMA * SIGMA * (1.0 - gamma.sqrt()).powi(2), SIGMA * SIGMA * (1.0 + gamma.sqrt()).powi(2));
    for got in &pca.explained_variance()[5..] {
        assert!(*got > 0.95 * lo && *got < 1.05 * hi, "noise variance {got} outside [{lo}, {hi}]");
    }
    let planted_basis: Vec<&[f64]> = data.basis.iter().map(Vec::as_slice).collect();
    let cos = principal_cosines(&components(&pca, 5), &planted_basis);
    assert!(cos[0] >= 0.9999, "principal cosines {cos:?}");
    let ratio: f64 = pca.explained_variance_ratio()[..5].iter().sum();
    let total_planted: f64 = VARIANCES.iter().sum::<f64>() + D as f64 * SIGMA * SIGMA;
    assert!((ratio - VARIANCES.iter().sum::<f64>() / total_planted).abs() < 0.01, "ratio {ratio}");
    for (m, p) in pca.mean().iter().zip(&data.mean) {
        assert!((m - p).abs() < 0.5, "mean {m} vs {p}");
    }
    let five = pca.truncated(5);
    let mut ss = 0.0;
    for x in &data.rows {
        let back = LinearBasis::reconstruct(&five, &five.project(x).unwrap()).unwrap();
        ss += x.iter().zip(&back).map(|(a, b)| (a - b).powi(2)).sum::<f64>();
    }
    let rms = (ss / (data.rows.len() * D) as f64).sqrt();
    let expect = SIGMA * ((D - 5) as f64 / D as f64).sqrt();
    assert!((rms / expect - 1.0).abs() < 0.05, "reconstruction RMS {rms} vs noise {expect}");
}

/// Inside the span, reconstruct ∘ project is the identity and project ∘ reconstruct is too;
/// streaming projection equals row-by-row projection.
#[test]
fn projection_reconstruction_round_trip() {
    let data = planted(2, 700, D, &VARIANCES, 0.0);
    let pca = Pca::fit(&PcaParams::default(), &data.rows).unwrap();
    assert_eq!(pca.components(), 5, "noise-free rank-5 data keep 5 components");
    for x in data.rows.iter().take(50) {
        let c = pca.try_project(x).unwrap();
        let back = pca.try_reconstruct(&c).unwrap();
        for (a, b) in x.iter().zip(&back) {
            assert!((a - b).abs() < 1e-9, "{a} vs {b}");
        }
        let again = pca.try_project(&back).unwrap();
        for (a, b) in c.iter().zip(&again) {
            assert!((a - b).abs() < 1e-9);
        }
        assert_eq!(pca.project(x).unwrap(), c, "trait and inherent projection agree");
    }
    let all = pca.project_all(&data.rows).unwrap();
    assert_eq!((all.rows(), all.cols()), (700, 5));
    for (i, x) in data.rows.iter().enumerate() {
        for (a, b) in all.row(i).iter().zip(pca.try_project(x).unwrap()) {
            assert!((a - b).abs() < 1e-10, "row {i}: {a} vs {b}");
        }
    }
    // Fewer coefficients use the leading components only.
    let c = pca.try_project(&data.rows[0]).unwrap();
    let head = pca.try_reconstruct(&c[..2]).unwrap();
    let full = pca.truncated(2).try_reconstruct(&c[..2]).unwrap();
    assert_eq!(head, full);
}

/// Fitting on every 10th of 5,000 samples finds the same span (every cosine ≥ 0.999) and
/// variances within 20% of the full fit (500 samples: sampling error about √(2/500) ≈ 6%).
#[test]
fn subsample_fit_agrees_with_full_fit() {
    let data = planted(3, 5000, D, &VARIANCES, SIGMA);
    let full = Pca::fit(&PcaParams { components: 5, every: 1 }, &data.rows).unwrap();
    let sub = Pca::fit(&PcaParams { components: 5, every: 10 }, &data.rows).unwrap();
    assert_eq!(sub.samples(), 500);
    let cos = principal_cosines(&components(&full, 5), &components(&sub, 5));
    assert!(cos[0] >= 0.999, "principal cosines {cos:?}");
    for (a, b) in full.explained_variance().iter().zip(sub.explained_variance()) {
        assert!((b / a - 1.0).abs() < 0.2, "subsample variance {b} vs full {a}");
    }
    // The subsample is rows 0, 10, 20, …: the same as fitting those rows directly.
    let picked: Vec<&Vec<f64>> = data.rows.iter().step_by(10).collect();
    let direct = Pca::fit(&PcaParams { components: 5, every: 1 }, picked).unwrap();
    assert_eq!(direct, sub);
}

/// The same input gives the same bytes, and the sign convention holds.
#[test]
fn fits_are_deterministic_and_sign_normalised() {
    let data = planted(4, 1500, D, &VARIANCES, SIGMA);
    let a = Pca::fit(&PcaParams { components: 8, every: 3 }, &data.rows).unwrap();
    let b = Pca::fit(&PcaParams { components: 8, every: 3 }, data.rows.clone()).unwrap();
    let bits = |p: &Pca| -> Vec<u64> {
        (0..p.components())
            .flat_map(|i| p.component(i).iter().map(|v| v.to_bits()).collect::<Vec<_>>())
            .collect()
    };
    assert_eq!(bits(&a), bits(&b));
    assert_eq!(a, b);
    // Flipping the data's sign must not flip the stored components: each one's largest entry
    // is positive whatever the SVD returned.
    for i in 0..a.components() {
        let c = a.component(i);
        let best = c.iter().copied().fold(0.0f64, |m, v| if v.abs() > m.abs() { v } else { m });
        assert!(best > 0.0, "component {i}: largest-magnitude entry {best}");
    }
    let negated: Vec<Vec<f64>> = data.rows.iter().map(|r| r.iter().map(|v| -v).collect()).collect();
    let n = Pca::fit(&PcaParams { components: 8, every: 3 }, &negated).unwrap();
    for i in 0..a.components() {
        for (x, y) in a.component(i).iter().zip(n.component(i)) {
            assert!((x - y).abs() < 1e-9, "component {i} changed sign under negated data");
        }
    }
}

/// k is capped by the rank: 4 samples give at most 3 components, rank-2 data give 2.
#[test]
fn components_are_capped_by_rank() {
    let data = planted(5, 4, D, &VARIANCES, SIGMA);
    let pca = Pca::fit(&PcaParams::default(), &data.rows).unwrap();
    assert_eq!(pca.components(), 3);
    let data = planted(6, 100, D, &VARIANCES[..2], 0.0);
    let pca = Pca::fit(&PcaParams::default(), &data.rows).unwrap();
    assert_eq!(pca.components(), 2);
    assert!((pca.explained_variance_ratio().iter().sum::<f64>() - 1.0).abs() < 1e-9);
}

/// Projection consumes an iterator lazily: 20,000 rows generated on the fly.
#[test]
fn projection_streams_from_an_iterator() {
    let data = planted(7, 300, D, &VARIANCES, SIGMA);
    let pca = Pca::fit(&PcaParams { components: 5, every: 1 }, &data.rows).unwrap();
    let rows = (0..20_000).map(|i| data.rows[i % 300].clone());
    let coeffs = pca.project_all(rows).unwrap();
    assert_eq!((coeffs.rows(), coeffs.cols()), (20_000, 5));
    let single = pca.project_all([&data.rows[19_999 % 300]]).unwrap();
    for (a, b) in coeffs.row(19_999).iter().zip(single.row(0)) {
        assert!((a - b).abs() < 1e-10, "{a} vs {b}");
    }
}
