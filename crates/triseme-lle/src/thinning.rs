//! Thinning of redundant samples (paper §3, Fig. 4-right), its decay curve and the knee.
//!
//! **Thinning.** Samples are considered in order. A sample that lies closer than the threshold
//! `k` (Euclidean, strictly `<`) to an already kept sample is dropped and its index ("frame
//! label") is merged into the nearest kept sample; otherwise it is kept. Kept samples are
//! therefore pairwise at least `k` apart, and every sample has a representative within `k`.
//!
//! The nearest-kept query runs on one static k-d tree over all samples that counts, per node,
//! the kept samples below it (`kept_tree`), so a pass costs `O(N log N)` and the decay curve's
//! passes share one tree.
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
use crate::kept_tree::{KeptTree, sq_dist};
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
    Thinner::new(points, &[threshold])?.thin(threshold)
}

fn check_threshold(threshold: f64) -> Result<(), LleError> {
    if threshold.is_finite() && threshold >= 0.0 {
        Ok(())
    } else {
        Err(LleError::InvalidParameter { name: "threshold", value: threshold, expected: "finite and >= 0" })
    }
}

/// Thinning of one set of samples at several thresholds, sharing the work: one static k-d tree
/// over all samples, and, for the thresholds whose neighbourhoods are small, one set of
/// neighbour lists (every sample's earlier samples within the largest such threshold, nearest
/// first). [`Thinner::decay_curve`] and [`Thinner::thin`] give exactly what [`decay_curve`] and
/// [`thin`] give; building the model uses one `Thinner` for the curve and the knee.
pub struct Thinner<'a> {
    points: &'a Matrix,
    thresholds: Vec<f64>,
    tree: KeptTree,
    lists: Option<EarlierWithin>,
}

impl std::fmt::Debug for Thinner<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Thinner")
            .field("samples", &self.points.rows())
            .field("thresholds", &self.thresholds)
            .field("list_pairs", &self.lists.as_ref().map(|l| l.pairs.len()))
            .finish()
    }
}

impl<'a> Thinner<'a> {
    /// Prepares thinning `points` at `thresholds` (each finite and ≥ 0).
    pub fn new(points: &'a Matrix, thresholds: &[f64]) -> Result<Thinner<'a>, LleError> {
        let mut t = thresholds.to_vec();
        t.sort_by(f64::total_cmp);
        for &k in &t {
            check_threshold(k)?;
        }
        check(points)?;
        let n = points.rows();
        let clock = std::time::Instant::now();
        let tree = KeptTree::new(points);
        let t_tree = clock.elapsed().as_secs_f64();
        // The largest threshold whose neighbour lists fit the budget serves all smaller ones.
        let estimates = estimated_pairs(points, &t);
        let t_estimate = clock.elapsed().as_secs_f64();
        let lists = t
            .iter()
            .zip(&estimates)
            .filter(|(k, e)| **k > 0.0 && **e <= pair_budget(n))
            .map(|(k, _)| *k)
            .next_back()
            .map(|r| EarlierWithin::new(&tree, points, r * r));
        if std::env::var_os("TRISEME_LLE_TRACE").is_some() {
            eprintln!(
                "thinning: {n} samples: tree {t_tree:.3} s, pair estimate {:.3} s, lists {:.3} s ({} pairs, radius {:.4})",
                t_estimate - t_tree,
                clock.elapsed().as_secs_f64() - t_estimate,
                lists.as_ref().map_or(0, |l| l.pairs.len()),
                lists.as_ref().map_or(0.0, |l| l.radius2.sqrt()),
            );
        }
        Ok(Thinner { points, thresholds: t, tree, lists })
    }

    /// The neighbour lists when they cover squared threshold `t2`.
    fn lists_for(&self, t2: f64) -> Option<&EarlierWithin> {
        self.lists.as_ref().filter(|l| t2 <= l.radius2)
    }

    /// The decay curve over the thresholds given to [`Thinner::new`] (passes in parallel).
    pub fn decay_curve(&self) -> DecayCurve {
        let n = self.points.rows();
        let trace = std::env::var_os("TRISEME_LLE_TRACE").is_some();
        let kept = self
            .thresholds
            .par_iter()
            .map(|&k| {
                let t2 = k * k;
                let clock = std::time::Instant::now();
                let (how, count) = match self.lists_for(t2) {
                    _ if t2 == 0.0 => ("zero", n),
                    Some(lists) => ("lists", lists.count(t2)),
                    None => ("tree", count_far(&self.tree, self.lists.as_ref(), self.points, t2)),
                };
                if trace {
                    eprintln!(
                        "thinning: k = {k:.4}: {count} of {n} kept ({how}, {:.3} s)",
                        clock.elapsed().as_secs_f64()
                    );
                }
                count
            })
            .collect();
        DecayCurve { thresholds: self.thresholds.clone(), kept }
    }

    /// Thins at `threshold` (any finite value ≥ 0, not only one given to [`Thinner::new`];
    /// those are faster).
    pub fn thin(&self, threshold: f64) -> Result<Thinning, LleError> {
        check_threshold(threshold)?;
        let n = self.points.rows();
        let t2 = threshold * threshold;
        let mut kept = Vec::new();
        let mut rep_orig = Vec::with_capacity(n);
        if let Some(lists) = self.lists_for(t2).filter(|_| t2 > 0.0) {
            // The first kept sample in a sample's list (nearest first, ties by index) is its
            // representative.
            let mut is_kept = vec![false; n];
            for i in 0..n {
                let found =
                    lists.of(i).iter().take_while(|(d, _)| *d < t2).find(|&&(_, j)| is_kept[j as usize]);
                match found {
                    Some(&(_, j)) => rep_orig.push(j as usize),
                    None => {
                        is_kept[i] = true;
                        kept.push(i);
                        rep_orig.push(i);
                    }
                }
            }
        } else {
            let mut pass = self.tree.pass();
            for i in 0..n {
                match pass.nearest_within(self.points.row(i), t2) {
                    Some((j, _)) => rep_orig.push(j),
                    None => {
                        kept.push(i);
                        rep_orig.push(i);
                        pass.keep(i);
                    }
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

/// The decay curve over `thresholds`: the kept count of [`thin`] at each threshold, exactly
/// (see [`Thinner`] for how the passes share their work).
pub fn decay_curve(points: &Matrix, thresholds: &[f64]) -> Result<DecayCurve, LleError> {
    Ok(Thinner::new(points, thresholds)?.decay_curve())
}

/// Pairs of samples the neighbour lists may hold (16 bytes each) before a pass falls back to
/// the k-d tree.
fn pair_budget(n: usize) -> f64 {
    (48 * n + 100_000) as f64
}

/// The estimated number of unordered sample pairs strictly closer than each threshold, from
/// the distances of an even stride of up to 64 samples to all samples (deterministic; it only
/// chooses how a count is computed, never what it is).
fn estimated_pairs(points: &Matrix, thresholds: &[f64]) -> Vec<f64> {
    let n = points.rows();
    if n < 2 {
        return vec![0.0; thresholds.len()];
    }
    let samples = (16_000_000 / n).clamp(16, 64).min(n);
    let stride = n / samples;
    let mut bounds: Vec<f64> = thresholds.iter().map(|k| k * k).collect();
    bounds.sort_by(f64::total_cmp);
    // hist[b]: sampled distances below bounds[b] but not below bounds[b - 1].
    let hist = (0..samples)
        .into_par_iter()
        .fold(
            || vec![0usize; bounds.len() + 1],
            |mut h, s| {
                let q = points.row(s * stride);
                for j in (0..n).filter(|&j| j != s * stride) {
                    let d = sq_dist(q, points.row(j));
                    h[bounds.partition_point(|&b| b <= d)] += 1;
                }
                h
            },
        )
        .reduce(
            || vec![0usize; bounds.len() + 1],
            |mut a, b| {
                a.iter_mut().zip(b).for_each(|(x, y)| *x += y);
                a
            },
        );
    let scale = n as f64 / samples as f64 / 2.0;
    thresholds
        .iter()
        .map(|&k| {
            let below = bounds.partition_point(|&b| b < k * k);
            hist[..=below].iter().sum::<usize>() as f64 * scale
        })
        .collect()
}

/// For every sample, the earlier samples strictly within a radius, sorted by (squared
/// distance, index).
struct EarlierWithin {
    radius2: f64,
    start: Vec<usize>,
    pairs: Vec<(f64, u32)>,
}

impl EarlierWithin {
    fn new(tree: &KeptTree, points: &Matrix, radius2: f64) -> EarlierWithin {
        let n = points.rows();
        let found = tree.pairs_within(radius2);
        // Bucket by the later sample, then sort each list (its earlier samples are distinct, so
        // the order is total).
        let mut start = vec![0usize; n + 1];
        for &(i, _, _) in &found {
            start[i as usize + 1] += 1;
        }
        for i in 0..n {
            start[i + 1] += start[i];
        }
        let mut next = start.clone();
        let mut pairs = vec![(0.0f64, 0u32); found.len()];
        for &(i, j, d) in &found {
            pairs[next[i as usize]] = (d, j);
            next[i as usize] += 1;
        }
        drop(found);
        let mut lists = Vec::with_capacity(n);
        let mut rest = pairs.as_mut_slice();
        for i in 0..n {
            let (list, tail) = rest.split_at_mut(start[i + 1] - start[i]);
            lists.push(list);
            rest = tail;
        }
        lists.par_iter_mut().with_min_len(256).for_each(|list| {
            list.sort_unstable_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        });
        EarlierWithin { radius2, start, pairs }
    }

    fn of(&self, i: usize) -> &[(f64, u32)] {
        &self.pairs[self.start[i]..self.start[i + 1]]
    }

    /// The kept count of thinning at squared threshold `t2 <= radius2`.
    fn count(&self, t2: f64) -> usize {
        let n = self.start.len() - 1;
        let mut kept = vec![false; n];
        let mut count = 0;
        for i in 0..n {
            let covered = self.of(i).iter().take_while(|(d, _)| *d < t2).any(|&(_, j)| kept[j as usize]);
            if !covered {
                kept[i] = true;
                count += 1;
            }
        }
        count
    }
}

/// The kept count of thinning at squared threshold `t2` without neighbour lists: against the
/// kept samples directly while they are few, then through the k-d tree; the last sample's
/// witness and the neighbour lists (a smaller radius) are tried first.
fn count_far(tree: &KeptTree, lists: Option<&EarlierWithin>, points: &Matrix, t2: f64) -> usize {
    const DIRECT: usize = 256;
    let mut pass = tree.pass();
    let mut kept: Vec<usize> = Vec::new();
    let mut witness: Option<usize> = None;
    for i in 0..points.rows() {
        let q = points.row(i);
        if let Some(w) = witness
            && sq_dist(q, points.row(w)) < t2
        {
            continue;
        }
        // A kept sample within the lists' (smaller) radius also lies within the threshold.
        let near = lists.and_then(|l| l.of(i).iter().find(|&&(_, j)| pass.is_kept(j as usize)));
        let found = if let Some(&(_, j)) = near {
            Some(j as usize)
        } else if kept.len() <= DIRECT {
            kept.iter().copied().find(|&j| sq_dist(q, points.row(j)) < t2)
        } else {
            pass.any_within(q, t2)
        };
        match found {
            Some(j) => witness = Some(j),
            None => {
                kept.push(i);
                pass.keep(i);
                witness = Some(i);
            }
        }
    }
    kept.len()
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
