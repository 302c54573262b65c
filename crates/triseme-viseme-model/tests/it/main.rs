//! Integration tests of triseme-viseme-model: planted stars and planted quartets.

mod coder;
mod star;

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use triseme_core::Matrix;

/// Deterministic pseudo-random unit vectors in `dim` dimensions, pairwise |cos| < 0.5.
pub fn directions(dim: usize, k: usize, seed: u64) -> Vec<Vec<f64>> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut out: Vec<Vec<f64>> = Vec::new();
    while out.len() < k {
        let v: Vec<f64> = (0..dim).map(|_| rng.random_range(-1.0..1.0)).collect();
        let n = v.iter().map(|x| x * x).sum::<f64>().sqrt();
        let v: Vec<f64> = v.iter().map(|x| x / n).collect();
        if out.iter().all(|u| u.iter().zip(&v).map(|(a, b)| a * b).sum::<f64>().abs() < 0.5) {
            out.push(v);
        }
    }
    out
}

/// A star: `centre_share` of the points near `centre`, the rest spread along `dirs` with
/// relative populations `weights`, positions uniform in (0, 1], perpendicular noise `noise`.
pub fn star_points(
    centre: &[f64],
    dirs: &[Vec<f64>],
    weights: &[f64],
    n: usize,
    noise: f64,
    seed: u64,
) -> Matrix {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let dim = centre.len();
    let total: f64 = weights.iter().sum();
    let mut rows = Vec::with_capacity(n);
    for _ in 0..n {
        let mut x: Vec<f64> = centre.iter().map(|c| c + noise * gauss(&mut rng)).collect();
        if rng.random::<f64>() > 0.3 {
            let mut u = rng.random::<f64>() * total;
            let mut b = 0;
            while b + 1 < weights.len() && u > weights[b] {
                u -= weights[b];
                b += 1;
            }
            let t: f64 = rng.random::<f64>();
            for j in 0..dim {
                x[j] += t * dirs[b][j];
            }
        }
        rows.push(x);
    }
    Matrix::from_rows(&rows)
}

/// A standard normal sample.
pub fn gauss(rng: &mut ChaCha8Rng) -> f64 {
    // Box–Muller.
    let u1: f64 = rng.random::<f64>().max(1e-300);
    let u2: f64 = rng.random();
    (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
}

/// Cosine of the angle between two vectors.
pub fn cos(a: &[f64], b: &[f64]) -> f64 {
    let d: f64 = a.iter().zip(b).map(|(x, y)| x * y).sum();
    let na = a.iter().map(|x| x * x).sum::<f64>().sqrt();
    let nb = b.iter().map(|x| x * x).sum::<f64>().sqrt();
    d / (na * nb)
}
