//! Integration tests of `triseme-registration`.

// Small fixed-size vectors read best with explicit indices.
#![allow(clippy::needless_range_loop)]

mod errors;
mod gaps;
mod grid;
use triseme_testdata as npy;
mod planted;
mod regions;

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use triseme_core::{LandmarkSeq, Pose};

/// GRID's coordinate scale.
pub const CS: [f64; 3] = [360.0, 288.0, 360.0];

/// A realistic face in pixel-like coordinates: the first frame of the first fixture utterance.
pub fn base_face() -> Vec<[f64; 3]> {
    let dir = npy::fixture_dir();
    let utt = &npy::utterances(&dir)[0];
    let seq = npy::load(&dir, utt);
    (0..seq.points()).map(|p| seq.point(0, p)).map(|q| [0, 1, 2].map(|k| f64::from(q[k]) * CS[k])).collect()
}

/// A uniformly random proper rotation (from a random unit quaternion).
pub fn random_rotation(rng: &mut ChaCha8Rng) -> [[f64; 3]; 3] {
    let q: [f64; 4] = loop {
        let q = [0; 4].map(|_| rng.random_range(-1.0..1.0));
        let n = q.iter().map(|x| x * x).sum::<f64>();
        if n > 1e-3 && n <= 1.0 {
            let n = n.sqrt();
            break q.map(|x| x / n);
        }
    };
    let [w, x, y, z] = q;
    [
        [1.0 - 2.0 * (y * y + z * z), 2.0 * (x * y - w * z), 2.0 * (x * z + w * y)],
        [2.0 * (x * y + w * z), 1.0 - 2.0 * (x * x + z * z), 2.0 * (y * z - w * x)],
        [2.0 * (x * z - w * y), 2.0 * (y * z + w * x), 1.0 - 2.0 * (x * x + y * y)],
    ]
}

/// A random rotation by at most `max_angle` radians (small head motions).
pub fn small_rotation(rng: &mut ChaCha8Rng, max_angle: f64) -> [[f64; 3]; 3] {
    let axis = loop {
        let a = [0; 3].map(|_| rng.random_range(-1.0..1.0));
        let n = a.iter().map(|x: &f64| x * x).sum::<f64>().sqrt();
        if n > 0.1 && n <= 1.0 {
            break a.map(|x| x / n);
        }
    };
    let angle = rng.random_range(-max_angle..max_angle);
    let (s, c) = angle.sin_cos();
    let [x, y, z] = axis;
    [
        [c + x * x * (1.0 - c), x * y * (1.0 - c) - z * s, x * z * (1.0 - c) + y * s],
        [y * x * (1.0 - c) + z * s, c + y * y * (1.0 - c), y * z * (1.0 - c) - x * s],
        [z * x * (1.0 - c) - y * s, z * y * (1.0 - c) + x * s, c + z * z * (1.0 - c)],
    ]
}

/// Standard normal sample (Box–Muller).
pub fn gauss(rng: &mut ChaCha8Rng) -> f64 {
    let u: f64 = rng.random_range(f64::EPSILON..1.0);
    let v: f64 = rng.random_range(0.0..1.0);
    (-2.0 * u.ln()).sqrt() * (2.0 * std::f64::consts::PI * v).cos()
}

/// Turns pixel-like points into one corpus-convention frame, with Gaussian noise of `sigma` px.
pub fn to_frame(points: &[[f64; 3]], sigma: f64, rng: &mut ChaCha8Rng) -> Vec<f32> {
    points
        .iter()
        .flat_map(|p| [0, 1, 2].map(|k| p[k] + sigma * gauss(rng)))
        .enumerate()
        .map(|(i, v)| (v / CS[i % 3]) as f32)
        .collect()
}

/// A sequence of frames from pixel-like point sets.
pub fn seq_of(frames: &[Vec<f32>]) -> LandmarkSeq {
    let points = frames[0].len() / 3;
    LandmarkSeq::new(frames.len(), points, frames.concat()).unwrap()
}

/// The seeded test RNG.
pub fn rng(seed: u64) -> ChaCha8Rng {
    ChaCha8Rng::seed_from_u64(seed)
}

/// Composition `a ∘ b` of two similarities.
pub fn compose(a: &Pose, b: &Pose) -> Pose {
    let mut rotation = [[0.0; 3]; 3];
    for i in 0..3 {
        for j in 0..3 {
            rotation[i][j] = (0..3).map(|k| a.rotation[i][k] * b.rotation[k][j]).sum();
        }
    }
    let translation = a.apply(b.translation);
    Pose { rotation, translation, scale: a.scale * b.scale }
}

/// Largest absolute difference between the rotations, relative scale difference and
/// translation difference of two poses.
pub fn pose_error(a: &Pose, b: &Pose) -> (f64, f64, f64) {
    let r = (0..9).map(|i| (a.rotation[i / 3][i % 3] - b.rotation[i / 3][i % 3]).abs()).fold(0.0, f64::max);
    let s = (a.scale / b.scale - 1.0).abs();
    let t = (0..3).map(|k| (a.translation[k] - b.translation[k]).abs()).fold(0.0, f64::max);
    (r, s, t)
}
