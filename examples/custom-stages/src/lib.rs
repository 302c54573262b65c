//! Stages of our own, swapped into triseme through the facade alone (`triseme` and
//! `triseme-core` are this package's only triseme dependencies): see `docs/ARCHITECTURE.md`,
//! "How to swap a stage", and the tests, which build and synthesise the bundled GRID fixture
//! with each stage swapped.
//!
//! - [`CentroidRegistration`]: translation only (the stable landmarks' centroid to the origin),
//!   in place of the similarity registrar (`triseme::Builder::registration`);
//! - [`KeyShapes`]: a linear basis of the most extreme sample shapes (pivoted Gram–Schmidt), in
//!   place of PCA (`triseme::Builder::face_basis`, `lip_basis`);
//! - [`PcaEmbedding`]: PCA in place of LLE (`triseme::Builder::embedding`);
//! - [`RangeCoder`]: quartets from each phoneme's mean position in the embedding, in place of
//!   the star coder (`triseme::Builder::viseme_coder`);
//! - [`SameClassRule`]: substitution within the phoneme's broad class (vowel / consonant /
//!   silence) at a flat cost (`triseme::Synthesizer::with_rule`);
//! - [`PositionJump`]: the concatenation cost as the distance between the two join positions, in
//!   place of −cos α (`triseme::Synthesizer::with_cost`);
//! - [`Greedy`]: a unit selector that takes each slot's best candidate given the previous choice,
//!   in place of the exact shortest path (`triseme::Synthesizer::with_selector`);
//! - [`MouthCsv`]: an exporter of one line per frame (`triseme::export::write_with`).

use std::collections::BTreeMap;
use std::io::Write;

use triseme_core::{
    Animation, ConcatenationCost, Embedded, Embedding, Exporter, FitBasis, JoinPoint, LandmarkSeq,
    LatticeNode, LinearBasis, Matrix, Phoneme, Pose, Quartet, Registered, Registration, SubstitutionRule,
    UnitSelector, VisemeCoder, VisemeTable,
};

/// Why one of this package's stages failed.
#[derive(Debug)]
pub struct StageError(pub String);

impl std::fmt::Display for StageError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for StageError {}

/// Registration by translation alone: every frame (scaled by `scale` into the model's
/// pixel-like frame) is shifted so that the centroid of its `stable` landmarks is the origin; no
/// rotation, no scaling. A frame with a non-finite coordinate is missing and is filled with the
/// nearest valid frame (the earlier one on a tie).
#[derive(Debug, Clone)]
pub struct CentroidRegistration {
    /// The landmarks whose centroid is moved to the origin.
    pub stable: Vec<usize>,
    /// Multiplies each coordinate first (the corpus's `coordinate_scale`).
    pub scale: [f64; 3],
}

impl Registration for CentroidRegistration {
    type Error = StageError;

    fn register(&self, seq: &LandmarkSeq) -> Result<Registered, StageError> {
        let (n, p) = (seq.frames(), seq.points());
        if let Some(&i) = self.stable.iter().find(|&&i| i >= p) {
            return Err(StageError(format!("stable landmark {i} is beyond the {p} points")));
        }
        if self.stable.is_empty() {
            return Err(StageError("no stable landmarks".into()));
        }
        let mut data = vec![f32::NAN; n * 3 * p];
        let mut poses = vec![None; n];
        for t in 0..n {
            let frame = seq.frame(t);
            if frame.iter().any(|v| !v.is_finite()) {
                continue;
            }
            let mut centre = [0.0f64; 3];
            for &i in &self.stable {
                for k in 0..3 {
                    centre[k] += self.scale[k] * f64::from(frame[3 * i + k]) / self.stable.len() as f64;
                }
            }
            for (out, v) in
                data[t * 3 * p..(t + 1) * 3 * p].iter_mut().zip(frame).enumerate().map(|(j, (o, v))| {
                    let k = j % 3;
                    (o, self.scale[k] * f64::from(*v) - centre[k])
                })
            {
                *out = v as f32;
            }
            // The pose of the scaled frame, as the default registrar's: a pure translation.
            let mut pose = Pose::IDENTITY;
            pose.translation = [-centre[0], -centre[1], -centre[2]];
            poses[t] = Some(pose);
        }
        let valid: Vec<usize> = (0..n).filter(|&t| poses[t].is_some()).collect();
        if valid.is_empty() {
            return Err(StageError(format!("none of the {n} frames is complete")));
        }
        let mut filled = Vec::new();
        for t in (0..n).filter(|&t| poses[t].is_none()) {
            let nearest = valid
                .iter()
                .copied()
                .min_by_key(|&v| (v.abs_diff(t), v))
                .ok_or_else(|| StageError("no valid frame".into()))?;
            data.copy_within(nearest * 3 * p..(nearest + 1) * 3 * p, t * 3 * p);
            filled.push(t);
        }
        let frames = LandmarkSeq::new(n, p, data).map_err(|e| StageError(e.to_string()))?;
        Ok(Registered { frames, poses, filled, unfilled: Vec::new(), outliers: Vec::new() })
    }
}

/// A linear basis of key shapes: the sample farthest from the mean, then repeatedly the sample
/// farthest from the span found so far (pivoted Gram–Schmidt; ties to the first sample), each
/// orthonormalised against the earlier ones. Spans the most extreme shapes, not the directions
/// of largest variance, so it explains less variance than PCA with as many components.
#[derive(Debug, Clone, Copy, Default)]
pub struct KeyShapes;

/// A fitted [`KeyShapes`] basis: `x ≈ mean + Σ cᵢ·axisᵢ`, orthonormal axes.
#[derive(Debug, Clone, PartialEq)]
pub struct KeyShapeBasis {
    mean: Vec<f64>,
    axes: Vec<Vec<f64>>,
}

impl KeyShapeBasis {
    /// The orthonormal axes, in the order they were found.
    pub fn axes(&self) -> &[Vec<f64>] {
        &self.axes
    }
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(a, b)| a * b).sum()
}

impl FitBasis for KeyShapes {
    type Basis = KeyShapeBasis;
    type Error = StageError;

    fn fit(&self, samples: &Matrix, components: usize) -> Result<KeyShapeBasis, StageError> {
        let (n, d) = (samples.rows(), samples.cols());
        if n < 2 || d == 0 || components == 0 {
            return Err(StageError(format!(
                "{components} key shapes of {n} samples of {d} values: need ≥ 2 samples and ≥ 1 shape"
            )));
        }
        let mut mean = vec![0.0; d];
        for r in samples.iter_rows() {
            mean.iter_mut().zip(r).for_each(|(m, v)| *m += v / n as f64);
        }
        let mut residuals: Vec<Vec<f64>> =
            samples.iter_rows().map(|r| r.iter().zip(&mean).map(|(x, m)| x - m).collect()).collect();
        let mut axes: Vec<Vec<f64>> = Vec::new();
        while axes.len() < components.min(d) {
            let (best, norm) = residuals
                .iter()
                .map(|r| dot(r, r).sqrt())
                .enumerate()
                .fold((0, 0.0f64), |(bi, bn), (i, v)| if v > bn { (i, v) } else { (bi, bn) });
            if norm <= 1e-9 {
                break;
            }
            let axis: Vec<f64> = residuals[best].iter().map(|v| v / norm).collect();
            for r in &mut residuals {
                let c = dot(r, &axis);
                r.iter_mut().zip(&axis).for_each(|(v, a)| *v -= c * a);
            }
            axes.push(axis);
        }
        Ok(KeyShapeBasis { mean, axes })
    }
}

impl LinearBasis for KeyShapeBasis {
    type Error = StageError;

    fn project(&self, x: &[f64]) -> Result<Vec<f64>, StageError> {
        if x.len() != self.mean.len() {
            return Err(StageError(format!("a shape of {} values, got {}", self.mean.len(), x.len())));
        }
        let centred: Vec<f64> = x.iter().zip(&self.mean).map(|(x, m)| x - m).collect();
        Ok(self.axes.iter().map(|a| dot(a, &centred)).collect())
    }

    fn reconstruct(&self, coefficients: &[f64]) -> Result<Vec<f64>, StageError> {
        if coefficients.len() != self.axes.len() {
            return Err(StageError(format!("{} coefficients, got {}", self.axes.len(), coefficients.len())));
        }
        let mut out = self.mean.clone();
        for (c, a) in coefficients.iter().zip(&self.axes) {
            out.iter_mut().zip(a).for_each(|(o, a)| *o += c * a);
        }
        Ok(out)
    }

    fn dims(&self) -> Option<(usize, usize)> {
        Some((self.axes.len(), self.mean.len()))
    }
}

/// PCA as an embedding: the `dim` directions of largest variance of the training points
/// (eigenvectors of their covariance by cyclic Jacobi rotations, sign-normalised so the largest
/// entry of each is positive; ties in order by index).
#[derive(Debug, Clone, Copy)]
pub struct PcaEmbedding {
    /// Output dimension.
    pub dim: usize,
}

/// A fitted [`PcaEmbedding`].
#[derive(Debug, Clone)]
pub struct FittedPca {
    mean: Vec<f64>,
    /// `dim` unit vectors of the input dimension.
    axes: Vec<Vec<f64>>,
    coordinates: Matrix,
}

impl FittedPca {
    fn project(&self, x: &[f64]) -> Vec<f64> {
        self.axes
            .iter()
            .map(|a| a.iter().zip(x).zip(&self.mean).map(|((a, x), m)| a * (x - m)).sum())
            .collect()
    }
}

impl Embedded for FittedPca {
    type Error = StageError;

    fn coordinates(&self) -> &Matrix {
        &self.coordinates
    }

    fn place(&self, point: &[f64]) -> Result<Vec<f64>, StageError> {
        if point.len() != self.mean.len() || point.iter().any(|v| !v.is_finite()) {
            return Err(StageError(format!(
                "a point of {} finite values is needed, got {} values",
                self.mean.len(),
                point.len()
            )));
        }
        Ok(self.project(point))
    }
}

impl Embedding for PcaEmbedding {
    type Embedded = FittedPca;
    type Error = StageError;

    fn fit(&self, points: &Matrix) -> Result<FittedPca, StageError> {
        let (n, d) = (points.rows(), points.cols());
        if n < 2 || self.dim == 0 || self.dim > d {
            return Err(StageError(format!(
                "PCA to {} dimensions needs ≥ 2 points of ≥ {} values",
                self.dim, self.dim
            )));
        }
        let mut mean = vec![0.0; d];
        for r in points.iter_rows() {
            mean.iter_mut().zip(r).for_each(|(m, v)| *m += v / n as f64);
        }
        let mut cov = vec![vec![0.0; d]; d];
        for r in points.iter_rows() {
            let centred: Vec<f64> = r.iter().zip(&mean).map(|(x, m)| x - m).collect();
            for (row, &ci) in cov.iter_mut().zip(&centred) {
                for (c, &cj) in row.iter_mut().zip(&centred) {
                    *c += ci * cj / (n - 1) as f64;
                }
            }
        }
        let (values, vectors) = jacobi_eigen(cov);
        let mut order: Vec<usize> = (0..d).collect();
        order.sort_by(|&a, &b| values[b].total_cmp(&values[a]).then(a.cmp(&b)));
        let axes: Vec<Vec<f64>> = order[..self.dim]
            .iter()
            .map(|&k| {
                let mut a: Vec<f64> = (0..d).map(|i| vectors[i][k]).collect();
                let big = a.iter().copied().fold(0.0f64, |m, v| if v.abs() > m.abs() { v } else { m });
                if big < 0.0 {
                    a.iter_mut().for_each(|v| *v = -*v);
                }
                a
            })
            .collect();
        let mut fitted = FittedPca { mean, axes, coordinates: Matrix::zeros(0, self.dim) };
        let rows: Vec<Vec<f64>> = points.iter_rows().map(|r| fitted.project(r)).collect();
        fitted.coordinates = Matrix::from_rows(&rows);
        Ok(fitted)
    }
}

/// Eigenvalues and eigenvectors (columns) of a small symmetric matrix by cyclic Jacobi rotations.
fn jacobi_eigen(mut a: Vec<Vec<f64>>) -> (Vec<f64>, Vec<Vec<f64>>) {
    let d = a.len();
    let mut v: Vec<Vec<f64>> =
        (0..d).map(|i| (0..d).map(|j| f64::from(u8::from(i == j))).collect()).collect();
    for _sweep in 0..100 {
        let off: f64 = (0..d)
            .flat_map(|i| (0..d).filter(move |&j| j != i).map(move |j| (i, j)))
            .map(|(i, j)| a[i][j].powi(2))
            .sum();
        if off < 1e-30 {
            break;
        }
        for p in 0..d {
            for q in p + 1..d {
                if a[p][q].abs() < 1e-300 {
                    continue;
                }
                let theta = (a[q][q] - a[p][p]) / (2.0 * a[p][q]);
                let t = theta.signum() / (theta.abs() + (theta * theta + 1.0).sqrt());
                let t = if theta == 0.0 { 1.0 } else { t };
                let (c, s) = (1.0 / (t * t + 1.0).sqrt(), t / (t * t + 1.0).sqrt());
                for row in a.iter_mut() {
                    let (akp, akq) = (row[p], row[q]);
                    row[p] = c * akp - s * akq;
                    row[q] = s * akp + c * akq;
                }
                let (row_p, row_q) = (a[p].clone(), a[q].clone());
                for (k, (&apk, &aqk)) in row_p.iter().zip(&row_q).enumerate() {
                    a[p][k] = c * apk - s * aqk;
                    a[q][k] = s * apk + c * aqk;
                }
                for row in v.iter_mut() {
                    let (vkp, vkq) = (row[p], row[q]);
                    row[p] = c * vkp - s * vkq;
                    row[q] = s * vkp + c * vkq;
                }
            }
        }
    }
    ((0..d).map(|i| a[i][i]).collect(), v)
}

/// Quartets from each phoneme's mean position: digit `i` is the mean of coordinate `i` mapped
/// linearly from the range of all phonemes' means onto 0..=6 (rounded).
#[derive(Debug, Clone, Copy, Default)]
pub struct RangeCoder;

impl RangeCoder {
    /// The mean of each phoneme's samples (first four coordinates, fewer when the space has fewer).
    pub fn means(samples: &BTreeMap<Phoneme, Matrix>) -> BTreeMap<Phoneme, Vec<f64>> {
        samples
            .iter()
            .filter(|(_, m)| m.rows() > 0)
            .map(|(&p, m)| {
                let cols = m.cols().min(4);
                let mean =
                    (0..cols).map(|c| m.iter_rows().map(|r| r[c]).sum::<f64>() / m.rows() as f64).collect();
                (p, mean)
            })
            .collect()
    }
}

impl VisemeCoder for RangeCoder {
    type Error = StageError;

    fn code(&self, samples: &BTreeMap<Phoneme, Matrix>) -> Result<VisemeTable, StageError> {
        let means = RangeCoder::means(samples);
        let mut lo = [f64::INFINITY; 4];
        let mut hi = [f64::NEG_INFINITY; 4];
        for m in means.values() {
            for (i, &v) in m.iter().enumerate() {
                lo[i] = lo[i].min(v);
                hi[i] = hi[i].max(v);
            }
        }
        let mut table = VisemeTable::new();
        for (&p, m) in &means {
            let mut digits = [0u8; 4];
            for (i, &v) in m.iter().enumerate() {
                let span = hi[i] - lo[i];
                digits[i] = if span > 0.0 { (6.0 * (v - lo[i]) / span).round() as u8 } else { 0 };
            }
            table.insert(p, Quartet::new(digits).map_err(|e| StageError(e.to_string()))?);
        }
        Ok(table)
    }
}

/// The broad class of a phoneme for [`SameClassRule`]: 0 silence/pause, 1 vowel, 2 consonant.
pub fn broad_class(p: Phoneme) -> u8 {
    if p == Phoneme::SIL || p == Phoneme::PIT {
        0
    } else if p.is_vowel() {
        1
    } else {
        2
    }
}

/// Any phoneme of the same broad class (silence, vowel, consonant) may stand in, at `cost`.
#[derive(Debug, Clone, Copy)]
pub struct SameClassRule {
    /// Cost of a substitute (an exact match costs 0).
    pub cost: f64,
}

impl SubstitutionRule for SameClassRule {
    fn viseme_cost(&self, desired: Phoneme, candidate: Phoneme) -> Option<f64> {
        if desired == candidate {
            Some(0.0)
        } else if broad_class(desired) == broad_class(candidate) {
            Some(self.cost)
        } else {
            None
        }
    }
}

/// φ as the Euclidean distance between the two join positions, scaled by `scale` (no bound, so
/// `range()` is `None`).
#[derive(Debug, Clone, Copy)]
pub struct PositionJump {
    /// Multiplies the distance.
    pub scale: f64,
}

impl ConcatenationCost for PositionJump {
    fn cost(&self, from: JoinPoint<'_>, to: JoinPoint<'_>) -> f64 {
        self.scale * from.position.iter().zip(to.position).map(|(a, b)| (a - b).powi(2)).sum::<f64>().sqrt()
    }
}

/// A greedy unit selector: slot 0's lowest-θ candidate, then in each slot the candidate with
/// the least θ + φ from the previous choice (ties to the lower index). Linear in the lattice's
/// size, and no better than the exact shortest path.
#[derive(Debug, Clone, Copy, Default)]
pub struct Greedy;

impl UnitSelector for Greedy {
    type Error = StageError;

    fn select(
        &self,
        slots: &[Vec<LatticeNode<'_>>],
        cost: &dyn ConcatenationCost,
    ) -> Result<Vec<usize>, StageError> {
        let mut choice: Vec<usize> = Vec::with_capacity(slots.len());
        for (s, nodes) in slots.iter().enumerate() {
            let local = |j: usize| match choice.last() {
                None => nodes[j].theta,
                Some(&p) => nodes[j].theta + cost.cost(slots[s - 1][p].join, nodes[j].join),
            };
            let best = (0..nodes.len())
                .map(|j| (local(j), j))
                .min_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)))
                .ok_or_else(|| StageError(format!("slot {s} has no candidates")))?;
            choice.push(best.1);
        }
        Ok(choice)
    }
}

/// One CSV line per frame: `frame,mean_y` (the mean vertical position of the landmarks).
#[derive(Debug, Clone, Copy, Default)]
pub struct MouthCsv;

impl Exporter for MouthCsv {
    type Error = std::io::Error;

    fn export(&self, animation: &Animation, out: &mut dyn Write) -> Result<(), std::io::Error> {
        writeln!(out, "frame,mean_y")?;
        let frames = &animation.frames;
        for t in 0..frames.frames() {
            let mean_y: f64 = (0..frames.points()).map(|p| f64::from(frames.point(t, p)[1])).sum::<f64>()
                / frames.points().max(1) as f64;
            writeln!(out, "{t},{mean_y:.6}")?;
        }
        Ok(())
    }
}
