//! A star-shaped, talking-mouth-like trajectory in `dim` dimensions (paper §3, Fig. 3).
//!
//! The model: a neutral centre (the origin) and `branches` one-dimensional, gently curved
//! branches `c_b(s) = L_b · (s · d_b + κ s² · e_b)`, `s ∈ [0, 1]`, with mutually orthogonal unit
//! directions `d_b`, a bend direction `e_b ⊥ d_b`, bend `κ = 0.25` and decreasing lengths
//! `L_b = 1 − 0.1 b`. The mouth moves as a sequence of *gestures*, sampled at `fps` Hz:
//!
//! 1. optionally a rest at the centre (probability 0.6; 2–12 frames),
//! 2. an excursion along one branch chosen with the branch weights: `s(t) = a · sin²(π (t + ½) / T)`
//!    over `T` frames (0.15–0.45 s), amplitude `a ∈ [0.35, 1]`, so the trajectory leaves the
//!    centre smoothly, reaches `a · L_b` and returns.
//!
//! The last branch gets weight `rare_weight` (default 0.04): it is the paper's "fifth direction
//! that represents too few samples"; the other branches share the rest with a mild tilt
//! (weights ∝ `1 + 0.25 · (B − 2 − b) / (B − 1)`). Every sample then gets i.i.d. Gaussian noise of
//! standard deviation `noise` in every coordinate.
//!
//! Everything is drawn from one `ChaCha8Rng` seeded with `seed`, in a fixed order, with
//! hand-written Box–Muller normals: the same config gives the same bits everywhere.

use std::f64::consts::PI;

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use triseme_core::Matrix;
use triseme_util::stats::dot;

/// A configuration the star generator cannot use.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum StarError {
    /// A parameter is outside its valid range.
    #[error("star config: {name} = {value} is invalid ({expected})")]
    InvalidParameter {
        /// Field name.
        name: &'static str,
        /// The offending value.
        value: f64,
        /// What the value must satisfy.
        expected: &'static str,
    },
}

/// Parameters of the star-shaped trajectory. `StarConfig::new(n, seed)` gives the defaults.
#[derive(Debug, Clone, PartialEq)]
pub struct StarConfig {
    /// Number of samples (frames).
    pub n: usize,
    /// Ambient dimension (8, like the paper's lip vectors).
    pub dim: usize,
    /// Number of branches (5: four main ones and a rare one); at most `dim`.
    pub branches: usize,
    /// Standard deviation of the i.i.d. Gaussian noise added to every coordinate.
    pub noise: f64,
    /// Seed of the `ChaCha8Rng`.
    pub seed: u64,
    /// Sampling rate in frames per second (40).
    pub fps: f64,
    /// Probability that a gesture goes along the last (rare) branch, in `[0, 1)`.
    pub rare_weight: f64,
}

impl StarConfig {
    /// The default configuration with `n` samples: 8-D, 5 branches, noise 0.01, 40 Hz,
    /// rare-branch weight 0.04.
    pub fn new(n: usize, seed: u64) -> StarConfig {
        StarConfig { n, dim: 8, branches: 5, noise: 0.01, seed, fps: 40.0, rare_weight: 0.04 }
    }

    fn validate(&self) -> Result<(), StarError> {
        let bad = |name, value: f64, expected| Err(StarError::InvalidParameter { name, value, expected });
        if self.dim < 2 {
            return bad("dim", self.dim as f64, "at least 2");
        }
        if self.branches == 0 || self.branches > self.dim {
            return bad("branches", self.branches as f64, "between 1 and dim");
        }
        if !(self.noise.is_finite() && self.noise >= 0.0) {
            return bad("noise", self.noise, "finite and >= 0");
        }
        if !(self.fps.is_finite() && self.fps >= 4.0) {
            return bad("fps", self.fps, "finite and >= 4");
        }
        if !(self.rare_weight.is_finite() && (0.0..1.0).contains(&self.rare_weight)) {
            return bad("rare_weight", self.rare_weight, "in [0, 1)");
        }
        Ok(())
    }
}

/// A generated star data set with its ground truth.
#[derive(Debug, Clone, PartialEq)]
pub struct Star {
    /// `n × dim` samples in time order.
    pub points: Matrix,
    /// Per sample: the branch of the gesture it belongs to, or `None` while resting at the centre.
    pub branch: Vec<Option<usize>>,
    /// Per sample: the noise-free position `s ∈ [0, 1]` along its branch (0 at rest).
    pub position: Vec<f64>,
    /// The branches' unit directions `d_b` (one row each).
    pub directions: Matrix,
    /// The branches' lengths `L_b`.
    pub lengths: Vec<f64>,
}

/// Bend of every branch (`κ`).
const BEND: f64 = 0.25;

/// Generates the star data set described in the module docs.
pub fn generate(cfg: &StarConfig) -> Result<Star, StarError> {
    cfg.validate()?;
    let (dim, nb) = (cfg.dim, cfg.branches);
    let mut rng = ChaCha8Rng::seed_from_u64(cfg.seed);

    // Orthonormal directions d_b (Gram-Schmidt on Gaussian vectors), then bends e_b ⊥ d_b.
    let mut dirs: Vec<Vec<f64>> = Vec::with_capacity(nb);
    while dirs.len() < nb {
        let mut v: Vec<f64> = (0..dim).map(|_| normal(&mut rng)).collect();
        for d in &dirs {
            let p = dot(&v, d);
            v.iter_mut().zip(d).for_each(|(x, y)| *x -= p * y);
        }
        let norm = dot(&v, &v).sqrt();
        if norm > 1e-6 {
            dirs.push(v.iter().map(|x| x / norm).collect());
        }
    }
    let mut bends: Vec<Vec<f64>> = Vec::with_capacity(nb);
    while bends.len() < nb {
        let d = &dirs[bends.len()];
        let mut v: Vec<f64> = (0..dim).map(|_| normal(&mut rng)).collect();
        let p = dot(&v, d);
        v.iter_mut().zip(d).for_each(|(x, y)| *x -= p * y);
        let norm = dot(&v, &v).sqrt();
        if norm > 1e-6 {
            bends.push(v.iter().map(|x| x / norm).collect());
        }
    }
    let lengths: Vec<f64> = (0..nb).map(|b| 1.0 - 0.1 * b as f64).collect();

    // Cumulative branch weights: the last branch is the rare one.
    let mut weights = vec![0.0; nb];
    if nb == 1 {
        weights[0] = 1.0;
    } else {
        let tilt: Vec<f64> =
            (0..nb - 1).map(|b| 1.0 + 0.25 * (nb as f64 - 2.0 - b as f64) / (nb as f64 - 1.0)).collect();
        let total: f64 = tilt.iter().sum();
        for b in 0..nb - 1 {
            weights[b] = (1.0 - cfg.rare_weight) * tilt[b] / total;
        }
        weights[nb - 1] = cfg.rare_weight;
    }

    let mut data = Vec::with_capacity(cfg.n * dim);
    let mut branch: Vec<Option<usize>> = Vec::with_capacity(cfg.n);
    let mut position = Vec::with_capacity(cfg.n);
    let geometry: Geometry<'_> = (&dirs, &bends, &lengths);
    while branch.len() < cfg.n {
        if rng.random::<f64>() < 0.6 {
            let rest = rng.random_range(2..=12usize);
            for _ in 0..rest.min(cfg.n - branch.len()) {
                sample(geometry, None, 0.0, cfg.noise, &mut rng, &mut data);
                branch.push(None);
                position.push(0.0);
            }
        }
        let u = rng.random::<f64>();
        let mut b = 0;
        let mut acc = weights[0];
        while u >= acc && b + 1 < nb {
            b += 1;
            acc += weights[b];
        }
        let amplitude = 0.35 + 0.65 * rng.random::<f64>();
        let frames = ((0.15 + 0.3 * rng.random::<f64>()) * cfg.fps).round().max(3.0) as usize;
        for t in 0..frames.min(cfg.n - branch.len()) {
            let phase = (PI * (t as f64 + 0.5) / frames as f64).sin();
            let s = amplitude * phase * phase;
            sample(geometry, Some(b), s, cfg.noise, &mut rng, &mut data);
            branch.push(Some(b));
            position.push(s);
        }
    }

    let points = Matrix::new(cfg.n, dim, data).expect("n * dim values were pushed");
    let directions = Matrix::from_rows(&dirs);
    Ok(Star { points, branch, position, directions, lengths })
}

/// The points of [`generate`] only.
pub fn points(cfg: &StarConfig) -> Result<Matrix, StarError> {
    Ok(generate(cfg)?.points)
}

type Geometry<'a> = (&'a [Vec<f64>], &'a [Vec<f64>], &'a [f64]);

/// Appends one noisy sample at position `s` of branch `b` (the centre when `None`).
fn sample(
    geometry: Geometry<'_>,
    b: Option<usize>,
    s: f64,
    noise: f64,
    rng: &mut ChaCha8Rng,
    out: &mut Vec<f64>,
) {
    let (dirs, bends, lengths) = geometry;
    for j in 0..dirs[0].len() {
        let clean = match b {
            Some(b) => lengths[b] * (s * dirs[b][j] + BEND * s * s * bends[b][j]),
            None => 0.0,
        };
        out.push(clean + noise * normal(rng));
    }
}

/// A standard normal deviate by Box–Muller (one of the pair; simple and reproducible).
fn normal(rng: &mut ChaCha8Rng) -> f64 {
    let u1: f64 = 1.0 - rng.random::<f64>(); // (0, 1]
    let u2: f64 = rng.random::<f64>();
    (-2.0 * u1.ln()).sqrt() * (2.0 * PI * u2).cos()
}
