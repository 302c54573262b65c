//! Integration tests of `triseme-pca`.

mod errors;
mod grid;
use triseme_testdata as npy;
mod planted;
mod properties;

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// The seeded test RNG.
pub fn rng(seed: u64) -> ChaCha8Rng {
    ChaCha8Rng::seed_from_u64(seed)
}

/// Standard normal sample (Box–Muller).
pub fn gauss(rng: &mut ChaCha8Rng) -> f64 {
    let u: f64 = rng.random_range(f64::EPSILON..1.0);
    let v: f64 = rng.random_range(0.0..1.0);
    (-2.0 * u.ln()).sqrt() * (2.0 * std::f64::consts::PI * v).cos()
}

/// `r` random orthonormal vectors of dimension `d` (Gram–Schmidt on Gaussian vectors).
pub fn orthonormal(rng: &mut ChaCha8Rng, r: usize, d: usize) -> Vec<Vec<f64>> {
    let mut basis: Vec<Vec<f64>> = Vec::new();
    while basis.len() < r {
        let mut v: Vec<f64> = (0..d).map(|_| gauss(rng)).collect();
        for b in &basis {
            let p: f64 = v.iter().zip(b).map(|(x, y)| x * y).sum();
            v.iter_mut().zip(b).for_each(|(x, y)| *x -= p * y);
        }
        let n = v.iter().map(|x| x * x).sum::<f64>().sqrt();
        if n > 1e-6 {
            basis.push(v.into_iter().map(|x| x / n).collect());
        }
    }
    basis
}

/// Planted low-rank data: `mean + Σⱼ aⱼ·bⱼ + noise`, with `aⱼ ~ N(0, variances[j])` and
/// isotropic Gaussian noise of standard deviation `sigma`.
pub struct Planted {
    /// The planted orthonormal directions.
    pub basis: Vec<Vec<f64>>,
    /// The planted mean.
    pub mean: Vec<f64>,
    /// The samples.
    pub rows: Vec<Vec<f64>>,
}

/// `n` samples in `d` dimensions with the given planted variances (see [`Planted`]).
pub fn planted(seed: u64, n: usize, d: usize, variances: &[f64], sigma: f64) -> Planted {
    let mut r = rng(seed);
    let basis = orthonormal(&mut r, variances.len(), d);
    let mean: Vec<f64> = (0..d).map(|_| r.random_range(-10.0..10.0)).collect();
    let rows = (0..n)
        .map(|_| {
            let mut x: Vec<f64> = mean.iter().map(|m| m + sigma * gauss(&mut r)).collect();
            for (b, v) in basis.iter().zip(variances) {
                let a = v.sqrt() * gauss(&mut r);
                x.iter_mut().zip(b).for_each(|(xi, bi)| *xi += a * bi);
            }
            x
        })
        .collect();
    Planted { basis, mean, rows }
}

/// Cosines of the principal angles between the spans of two orthonormal sets (smallest first),
/// from the singular values of `AᵀB`.
pub fn principal_cosines(a: &[&[f64]], b: &[&[f64]]) -> Vec<f64> {
    let m =
        faer::Mat::<f64>::from_fn(a.len(), b.len(), |i, j| a[i].iter().zip(b[j]).map(|(x, y)| x * y).sum());
    let mut s = m.singular_values().unwrap();
    s.sort_by(f64::total_cmp);
    s
}
