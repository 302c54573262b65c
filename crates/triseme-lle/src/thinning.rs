//! Thinning of redundant samples (paper §3, Fig. 4-right), its decay curve and the knee.
//!
//! **Thinning.** Samples are considered in order. A sample that lies closer than the threshold
//! `k` (Euclidean, strictly `<`) to an already kept sample is dropped and its index ("frame
//! label") is merged into the nearest kept sample; otherwise it is kept. Kept samples are
//! therefore pairwise at least `k` apart, and every sample has a representative within `k`.
//!
//! The nearest-kept query runs on a logarithmic family of static k-d trees (Bentley–Saxe):
//! kept samples go to a small buffer that is merged into trees of sizes `32 · 2^j`, so a pass
//! costs `O(N log² N)` instead of `O(N²)`.
//!
//! **Knee.** The decay curve is the kept count over a grid of thresholds ([`default_thresholds`]:
//! geometric, from half the median nearest-neighbour distance to the data's RMS radius).
//! [`knee`] picks the threshold where the count starts to fall quickly: on the curve
//! `(ln k, ln kept)` (linear `k` if a threshold is 0), both axes normalised to `[0, 1]`, the grid
//! point with the largest distance above the chord from the first to the last point (Kneedle,
//! Satopää et al. 2011, for a concave decreasing curve). When the curve never rises above its
//! chord (no slow phase), the knee is the first grid point.

use rayon::prelude::*;
use triseme_core::Matrix;

use crate::LleError;
use crate::knn::KnnIndex;

/// The result of thinning `n` samples.
#[derive(Debug, Clone, PartialEq)]
pub struct Thinning {
    /// The threshold used.
    pub threshold: f64,
    /// Indices of the kept samples, ascending (the first sample is always kept).
    pub kept: Vec<usize>,
    /// For every input sample, the position in `kept` of the kept sample that represents it
    /// (a kept sample represents itself).
    pub representative: Vec<usize>,
}

impl Thinning {
    /// The input samples merged into kept sample `j` (position in `kept`), itself included.
    pub fn members(&self, j: usize) -> Vec<usize> {
        self.representative.iter().enumerate().filter(|(_, r)| **r == j).map(|(i, _)| i).collect()
    }

    /// The kept rows of `points`.
    pub fn kept_points(&self, points: &Matrix) -> Matrix {
        let rows: Vec<&[f64]> = self.kept.iter().map(|&i| points.row(i)).collect();
        Matrix::from_rows(&rows)
    }
}

const BUFFER: usize = 32;

/// Dynamic nearest-kept-sample structure.
struct KeptSet<'a> {
    points: &'a Matrix,
    buffer: Vec<usize>,
    levels: Vec<Option<(KnnIndex, Vec<usize>)>>,
}

impl<'a> KeptSet<'a> {
    fn nearest(&self, q: &[f64]) -> Option<(usize, f64)> {
        let mut best: Option<(usize, f64)> = None;
        let mut consider = |i: usize, d: f64| {
            if best.is_none_or(|b| d < b.1 || (d == b.1 && i < b.0)) {
                best = Some((i, d));
            }
        };
        for &i in &self.buffer {
            consider(i, sq_dist(q, self.points.row(i)));
        }
        for (tree, ids) in self.levels.iter().flatten() {
            if let Some(&(j, d)) = tree.nearest(q, 1).first() {
                consider(ids[j], d);
            }
        }
        best
    }

    fn insert(&mut self, i: usize) -> Result<(), LleError> {
        self.buffer.push(i);
        if self.buffer.len() < BUFFER {
            return Ok(());
        }
        let mut ids = std::mem::take(&mut self.buffer);
        let mut level = 0;
        while let Some(Some((_, more))) = self.levels.get_mut(level).map(Option::take) {
            ids.extend(more);
            level += 1;
        }
        let rows: Vec<&[f64]> = ids.iter().map(|&j| self.points.row(j)).collect();
        let tree = KnnIndex::new(&Matrix::from_rows(&rows))?;
        if self.levels.len() <= level {
            self.levels.resize_with(level + 1, || None);
        }
        self.levels[level] = Some((tree, ids));
        Ok(())
    }
}

fn sq_dist(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| (x - y) * (x - y)).sum()
}

fn check(points: &Matrix) -> Result<(), LleError> {
    let cols = points.cols();
    if cols == 0 || cols > crate::MAX_DIM {
        return Err(LleError::UnsupportedDimension { dim: cols, max: crate::MAX_DIM });
    }
    if let Some(pos) = points.as_slice().iter().position(|v| !v.is_finite()) {
        return Err(LleError::NonFinite { row: pos / cols, col: pos % cols, value: points.as_slice()[pos] });
    }
    Ok(())
}

/// Thins `points` (one sample per row, in order) with threshold `threshold` (≥ 0; 0 keeps
/// everything).
pub fn thin(points: &Matrix, threshold: f64) -> Result<Thinning, LleError> {
    if !(threshold.is_finite() && threshold >= 0.0) {
        return Err(LleError::InvalidParameter {
            name: "threshold",
            value: threshold,
            expected: "finite and >= 0",
        });
    }
    check(points)?;
    let n = points.rows();
    let t2 = threshold * threshold;
    let mut set = KeptSet { points, buffer: Vec::new(), levels: Vec::new() };
    let mut kept = Vec::new();
    let mut rep_orig = Vec::with_capacity(n);
    for i in 0..n {
        match set.nearest(points.row(i)) {
            Some((j, d)) if d < t2 => rep_orig.push(j),
            _ => {
                kept.push(i);
                rep_orig.push(i);
                set.insert(i)?;
            }
        }
    }
    // Map original indices of representatives to positions in `kept`.
    let mut pos = vec![usize::MAX; n];
    for (p, &i) in kept.iter().enumerate() {
        pos[i] = p;
    }
    let representative = rep_orig.into_iter().map(|j| pos[j]).collect();
    Ok(Thinning { threshold, kept, representative })
}

/// Kept count as a function of the threshold.
#[derive(Debug, Clone, PartialEq)]
pub struct DecayCurve {
    /// Thresholds, ascending.
    pub thresholds: Vec<f64>,
    /// Kept count at each threshold.
    pub kept: Vec<usize>,
}

/// The default threshold grid: `count` geometrically spaced values from half the median
/// nearest-neighbour distance (below it thinning removes almost nothing) to the root-mean-square
/// distance of the points to their centroid (the data's scale; there almost nothing is kept).
pub fn default_thresholds(points: &Matrix, count: usize) -> Result<Vec<f64>, LleError> {
    check(points)?;
    let (n, c) = (points.rows(), points.cols());
    if n < 2 || count == 0 {
        return Ok(Vec::new());
    }
    let mut mean = vec![0.0; c];
    for r in points.iter_rows() {
        mean.iter_mut().zip(r).for_each(|(m, v)| *m += v / n as f64);
    }
    let ms: f64 = points.iter_rows().map(|r| sq_dist(r, &mean)).sum::<f64>() / n as f64;
    let hi = ms.sqrt();
    let index = KnnIndex::new(points)?;
    let nn = index.neighbours_of_all(points, 1);
    let mut d: Vec<f64> = (0..n).map(|i| sq_dist(points.row(i), points.row(nn[i] as usize)).sqrt()).collect();
    d.sort_by(f64::total_cmp);
    let lo = (0.5 * d[n / 2]).max(hi * 1e-6);
    if hi <= lo {
        return Ok(vec![hi.max(f64::MIN_POSITIVE)]);
    }
    if count == 1 {
        return Ok(vec![lo]);
    }
    Ok((0..count).map(|i| lo * (hi / lo).powf(i as f64 / (count - 1) as f64)).collect())
}

/// The decay curve over `thresholds` (each thinning runs independently, in parallel).
pub fn decay_curve(points: &Matrix, thresholds: &[f64]) -> Result<DecayCurve, LleError> {
    let mut t = thresholds.to_vec();
    t.sort_by(f64::total_cmp);
    let kept: Result<Vec<usize>, LleError> =
        t.par_iter().map(|&k| thin(points, k).map(|th| th.kept.len())).collect();
    Ok(DecayCurve { thresholds: t, kept: kept? })
}

/// The knee of a decay curve (see the module docs).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Knee {
    /// Index into the curve's grid.
    pub index: usize,
    /// The threshold there.
    pub threshold: f64,
    /// Kept count there.
    pub kept: usize,
}

/// Finds the knee of `curve`; `None` for a curve with fewer than 3 points or a flat one.
pub fn knee(curve: &DecayCurve) -> Option<Knee> {
    let n = curve.thresholds.len();
    if n < 3 || curve.kept.len() != n {
        return None;
    }
    // Logarithmic threshold axis when every threshold is positive (the default grid is
    // geometric), linear otherwise.
    let log_x = curve.thresholds[0] > 0.0;
    let xs: Vec<f64> = curve.thresholds.iter().map(|&t| if log_x { t.ln() } else { t }).collect();
    let x0 = xs[0];
    let x1 = xs[n - 1];
    let y: Vec<f64> = curve.kept.iter().map(|&c| (c.max(1) as f64).ln()).collect();
    let (y0, y1) = (y[0], y[n - 1]);
    if x1.partial_cmp(&x0) != Some(std::cmp::Ordering::Greater) || y0 <= y1 {
        return None;
    }
    // Normalised: x from 0 to 1, y from 1 down to 0; the chord is y = 1 − x.
    let mut best = (0usize, 0.0f64);
    for (i, (&t, &yi)) in xs.iter().zip(&y).enumerate() {
        let xn = (t - x0) / (x1 - x0);
        let yn = (yi - y1) / (y0 - y1);
        let above = yn - (1.0 - xn);
        if above > best.1 {
            best = (i, above);
        }
    }
    Some(Knee { index: best.0, threshold: curve.thresholds[best.0], kept: curve.kept[best.0] })
}
