//! The star-shaped manifold: its neutral centre, its branches, and projection onto them.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};
use triseme_core::Matrix;

use crate::VisemeModelError;

/// How the star is found in the embedded points. Validated by [`StarParams::validate`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StarParams {
    /// Number of direction clusters to look for. Over-clustering and merging (see
    /// `merge_cosine`) finds branches more reliably than asking k-means for exactly the
    /// paper's five.
    pub clusters: usize,
    /// Two clusters whose mean directions have a cosine above this are one branch.
    pub merge_cosine: f64,
    /// Number of branches kept as axes: four, one per quartet digit. The paper saw five and
    /// ignored the least populated one.
    pub keep: usize,
    /// Bandwidth of the mean-shift search for the centre, as a fraction of the points' RMS
    /// distance from their coordinate-wise median.
    pub centre_bandwidth: f64,
    /// Points farther from the centre than this quantile of all distances define the
    /// branch directions (inner points carry no direction).
    pub outer_quantile: f64,
    /// Points farther than this quantile are ignored when finding branches: LLE on real data
    /// throws a few points far out, and they must not define (or stretch) an axis.
    pub trim_quantile: f64,
    /// Each branch's extremity lies on its mean direction at this quantile of its points'
    /// projections (a robust tip).
    pub extremity_quantile: f64,
    /// k-means restarts (k-means++ seeding from a fixed seed); the best clustering wins.
    pub restarts: usize,
}

impl Default for StarParams {
    fn default() -> Self {
        StarParams {
            clusters: 8,
            merge_cosine: 0.9,
            keep: 4,
            centre_bandwidth: 0.25,
            outer_quantile: 0.5,
            trim_quantile: 0.995,
            extremity_quantile: 0.9,
            restarts: 10,
        }
    }
}

impl StarParams {
    /// Checks the parameters once, before any fitting.
    pub fn validate(&self) -> Result<(), VisemeModelError> {
        let bad = |name: &'static str, value: String| Err(VisemeModelError::InvalidParameter { name, value });
        if self.keep != 4 {
            return bad("keep", format!("{} (a quartet has exactly 4 digits)", self.keep));
        }
        if self.clusters < self.keep {
            return bad("clusters", format!("{} (must be at least keep = {})", self.clusters, self.keep));
        }
        if !(self.merge_cosine > -1.0 && self.merge_cosine <= 1.0) {
            return bad("merge_cosine", self.merge_cosine.to_string());
        }
        if !(self.centre_bandwidth > 0.0 && self.centre_bandwidth.is_finite()) {
            return bad("centre_bandwidth", self.centre_bandwidth.to_string());
        }
        if !(0.0..1.0).contains(&self.outer_quantile) {
            return bad("outer_quantile", self.outer_quantile.to_string());
        }
        if !(self.trim_quantile > self.outer_quantile && self.trim_quantile <= 1.0) {
            return bad("trim_quantile", format!("{} (must be in (outer_quantile, 1])", self.trim_quantile));
        }
        if !(self.extremity_quantile > 0.0 && self.extremity_quantile < 1.0) {
            return bad("extremity_quantile", self.extremity_quantile.to_string());
        }
        if self.restarts == 0 {
            return bad("restarts", "0".into());
        }
        Ok(())
    }
}

/// One branch of the star.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Branch {
    /// The branch's extremity (tip) in embedding coordinates.
    pub extremity: Vec<f64>,
    /// Number of points assigned to this branch by direction clustering.
    pub population: usize,
}

/// The fitted star: a centre and the kept branches in a fixed axis order.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StarAxes {
    /// The neutral centre (the origin of every axis).
    pub centre: Vec<f64>,
    /// The kept branches; axis `i` is the segment from `centre` to `axes[i].extremity`.
    pub axes: Vec<Branch>,
    /// Branches found but not kept (too few points), least populated last.
    pub dropped: Vec<Branch>,
}

/// Where a point falls on the star.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Projection {
    /// Index of the closest axis.
    pub axis: usize,
    /// Position along that axis in units of its length: 0 at the centre, 1 at the
    /// extremity (clamped to `[0, 1]`).
    pub position: f64,
    /// Euclidean distance from the point to the axis segment.
    pub distance: f64,
}

impl StarAxes {
    /// Finds the star in `points` (one row per embedded sample).
    ///
    /// * **Centre:** the mode of the points' density, found by Gaussian mean shift started at
    ///   the coordinate-wise median (the paper: "the central region of the star holds neutral
    ///   mouth configurations", i.e. the densest region).
    /// * **Branches:** the directions `(x − c)/|x − c|` of the points between the
    ///   `outer_quantile` and the `trim_quantile` of distances are clustered by spherical
    ///   k-means into `clusters` groups (k-means++ seeding, `restarts` runs from a fixed seed,
    ///   the lowest total `1 − cos` wins); clusters whose mean directions agree within
    ///   `merge_cosine` are merged into one branch; the `keep` most populated branches become
    ///   the axes, in order of decreasing population (callers may reorder, see
    ///   [`StarAxes::reordered`]).
    /// * **Extremities:** per branch, the point on its mean direction at the
    ///   `extremity_quantile` of its points' projections.
    pub fn fit(points: &Matrix, params: &StarParams) -> Result<StarAxes, VisemeModelError> {
        params.validate()?;
        let n = points.rows();
        let dim = points.cols();
        let min_points = 10 * params.clusters;
        if n < min_points {
            return Err(VisemeModelError::TooFewPoints { found: n, needed: min_points });
        }
        if dim < 2 {
            return Err(VisemeModelError::InvalidParameter { name: "dimension", value: dim.to_string() });
        }
        if let Some(row) = (0..n).find(|&i| points.row(i).iter().any(|v| !v.is_finite())) {
            return Err(VisemeModelError::NonFinite { row });
        }
        let centre = find_centre(points, params.centre_bandwidth);

        // Directions of the outer (but not far-flung) points.
        let dists: Vec<f64> = points.iter_rows().map(|r| norm(&sub(r, &centre))).collect();
        let inner = quantile(&dists, params.outer_quantile);
        let outer_cut = quantile(&dists, params.trim_quantile);
        let outer: Vec<usize> =
            (0..n).filter(|&i| dists[i] > inner && dists[i] <= outer_cut && dists[i] > 0.0).collect();
        if outer.len() < params.clusters * 3 {
            return Err(VisemeModelError::NoStar {
                reason: format!("only {} points lie away from the centre", outer.len()),
            });
        }
        let dirs: Vec<Vec<f64>> =
            outer.iter().map(|&i| scale(&sub(points.row(i), &centre), 1.0 / dists[i])).collect();
        let labels = spherical_kmeans(&dirs, params.clusters, params.restarts);

        // Clusters, most populated first, merged when their directions agree.
        let mut clusters: Vec<(Vec<usize>, Vec<f64>)> = (0..params.clusters)
            .filter_map(|c| {
                let members: Vec<usize> = (0..outer.len()).filter(|&j| labels[j] == c).collect();
                if members.is_empty() {
                    return None;
                }
                let dir = normalize(&mean_rows(members.iter().map(|&j| dirs[j].as_slice()), dim));
                Some((members, dir))
            })
            .collect();
        clusters.sort_by(|a, b| {
            b.0.len().cmp(&a.0.len()).then_with(|| a.1.partial_cmp(&b.1).unwrap_or(std::cmp::Ordering::Equal))
        });
        let mut merged: Vec<(Vec<usize>, Vec<f64>)> = Vec::new();
        for (members, dir) in clusters {
            match merged.iter_mut().find(|(_, d)| dot(d, &dir) > params.merge_cosine) {
                Some((m, d)) => {
                    m.extend(members);
                    *d = normalize(&mean_rows(m.iter().map(|&j| dirs[j].as_slice()), dim));
                }
                None => merged.push((members, dir)),
            }
        }
        merged.sort_by(|a, b| {
            b.0.len().cmp(&a.0.len()).then_with(|| a.1.partial_cmp(&b.1).unwrap_or(std::cmp::Ordering::Equal))
        });

        let mut branches: Vec<Branch> = Vec::with_capacity(merged.len());
        for (members, dir) in &merged {
            let proj: Vec<f64> =
                members.iter().map(|&j| dot(&sub(points.row(outer[j]), &centre), dir)).collect();
            let tip = quantile(&proj, params.extremity_quantile);
            let extremity: Vec<f64> = centre.iter().zip(dir).map(|(c, d)| c + tip * d).collect();
            branches.push(Branch { extremity, population: members.len() });
        }
        if branches.len() < params.keep {
            return Err(VisemeModelError::NoStar {
                reason: format!("found {} branches, need {}", branches.len(), params.keep),
            });
        }
        let dropped = branches.split_off(params.keep);
        for (i, b) in branches.iter().enumerate() {
            if norm(&sub(&b.extremity, &centre)) <= 1e-12 {
                return Err(VisemeModelError::NoStar { reason: format!("axis {} has zero length", i + 1) });
            }
        }
        Ok(StarAxes { centre, axes: branches, dropped })
    }

    /// The same star with its axes in the order `order` (`order[k]` = old index of new axis `k`).
    ///
    /// # Panics
    /// If `order` is not a permutation of the axis indices.
    pub fn reordered(&self, order: &[usize]) -> StarAxes {
        let mut seen = vec![false; self.axes.len()];
        assert_eq!(order.len(), self.axes.len(), "reordered: wrong permutation length");
        for &o in order {
            assert!(!std::mem::replace(&mut seen[o], true), "reordered: not a permutation");
        }
        StarAxes {
            centre: self.centre.clone(),
            axes: order.iter().map(|&o| self.axes[o].clone()).collect(),
            dropped: self.dropped.clone(),
        }
    }

    /// Projects `x` onto its closest axis (the paper: "all samples are projected onto their
    /// closest axis"). An axis is the *segment* from the centre to the extremity, normalised
    /// to length 1, so the position is clamped to `[0, 1]`: a sample beyond an extremity sits
    /// at the extremity (without the clamp, the few far-flung points LLE produces on real data
    /// dominate eq. (2)). Closest = smallest Euclidean distance to the segment; a point behind
    /// the centre of every axis is at position 0.
    pub fn project(&self, x: &[f64]) -> Projection {
        let v = sub(x, &self.centre);
        let mut best = Projection { axis: 0, position: 0.0, distance: f64::INFINITY };
        for (i, b) in self.axes.iter().enumerate() {
            let a = sub(&b.extremity, &self.centre);
            let t = (dot(&v, &a) / dot(&a, &a)).clamp(0.0, 1.0);
            let distance = norm(&sub(&v, &scale(&a, t)));
            if distance < best.distance {
                best = Projection { axis: i, position: t, distance };
            }
        }
        best
    }
}

/// Gaussian mean shift from the coordinate-wise median.
fn find_centre(points: &Matrix, bandwidth_fraction: f64) -> Vec<f64> {
    let dim = points.cols();
    let median: Vec<f64> = (0..dim)
        .map(|j| {
            let col: Vec<f64> = (0..points.rows()).map(|i| points.get(i, j)).collect();
            quantile(&col, 0.5)
        })
        .collect();
    let rms =
        (points.iter_rows().map(|r| norm2(&sub(r, &median))).sum::<f64>() / points.rows() as f64).sqrt();
    if rms == 0.0 {
        return median;
    }
    let h2 = (bandwidth_fraction * rms).powi(2);
    let mut c = median;
    for _ in 0..200 {
        let mut acc = vec![0.0; dim];
        let mut wsum = 0.0;
        for r in points.iter_rows() {
            let w = (-norm2(&sub(r, &c)) / (2.0 * h2)).exp();
            wsum += w;
            for (a, &x) in acc.iter_mut().zip(r) {
                *a += w * x;
            }
        }
        if wsum <= f64::MIN_POSITIVE {
            break;
        }
        let next: Vec<f64> = acc.iter().map(|a| a / wsum).collect();
        let step = norm(&sub(&next, &c));
        c = next;
        if step < 1e-9 * rms {
            break;
        }
    }
    c
}

/// Spherical k-means on unit vectors: `restarts` runs with k-means++ seeding from a fixed
/// seed; returns the labels of the run with the lowest total `1 − cos`.
fn spherical_kmeans(dirs: &[Vec<f64>], k: usize, restarts: usize) -> Vec<usize> {
    let mut rng = ChaCha8Rng::seed_from_u64(0x5eed_57a2);
    let mut best: Option<(f64, Vec<usize>)> = None;
    for _ in 0..restarts {
        let (cost, labels) = kmeans_run(dirs, k, &mut rng);
        if best.as_ref().is_none_or(|(c, _)| cost < *c) {
            best = Some((cost, labels));
        }
    }
    best.map(|(_, l)| l).unwrap_or_default()
}

fn kmeans_run(dirs: &[Vec<f64>], k: usize, rng: &mut ChaCha8Rng) -> (f64, Vec<usize>) {
    // k-means++ seeding with distance 1 − cos.
    let mut centres: Vec<Vec<f64>> = vec![dirs[rng.random_range(0..dirs.len())].clone()];
    let mut d2: Vec<f64> = dirs.iter().map(|d| (1.0 - dot(d, &centres[0])).max(0.0).powi(2)).collect();
    while centres.len() < k {
        let total: f64 = d2.iter().sum();
        let next = if total > 0.0 {
            let mut u = rng.random::<f64>() * total;
            let mut pick = dirs.len() - 1;
            for (i, w) in d2.iter().enumerate() {
                if u < *w {
                    pick = i;
                    break;
                }
                u -= w;
            }
            pick
        } else {
            rng.random_range(0..dirs.len())
        };
        centres.push(dirs[next].clone());
        for (w, d) in d2.iter_mut().zip(dirs) {
            *w = w.min((1.0 - dot(d, &centres[centres.len() - 1])).max(0.0).powi(2));
        }
    }
    let mut labels = vec![usize::MAX; dirs.len()];
    let mut cost = 0.0;
    for _ in 0..100 {
        let mut changed = false;
        cost = 0.0;
        for (i, d) in dirs.iter().enumerate() {
            let (best, sim) = (0..k)
                .map(|c| (c, dot(d, &centres[c])))
                .fold((0, f64::MIN), |acc, x| if x.1 > acc.1 { x } else { acc });
            cost += 1.0 - sim;
            if labels[i] != best {
                labels[i] = best;
                changed = true;
            }
        }
        if !changed {
            break;
        }
        for (c, centre) in centres.iter_mut().enumerate() {
            let members = dirs.iter().zip(&labels).filter(|(_, l)| **l == c).map(|(d, _)| d.as_slice());
            let m = mean_rows(members, centre.len());
            if norm(&m) > 0.0 {
                *centre = normalize(&m);
            }
        }
    }
    (cost, labels)
}

/// The `q`-quantile (0..=1) by linear interpolation between order statistics.
pub(crate) fn quantile(values: &[f64], q: f64) -> f64 {
    if values.is_empty() {
        return f64::NAN;
    }
    let mut v = values.to_vec();
    v.sort_by(f64::total_cmp);
    let pos = q.clamp(0.0, 1.0) * (v.len() - 1) as f64;
    let lo = pos.floor() as usize;
    let hi = pos.ceil() as usize;
    v[lo] + (v[hi] - v[lo]) * (pos - lo as f64)
}

fn mean_rows<'a>(rows: impl Iterator<Item = &'a [f64]>, dim: usize) -> Vec<f64> {
    let mut acc = vec![0.0; dim];
    let mut n = 0usize;
    for r in rows {
        for (a, &x) in acc.iter_mut().zip(r) {
            *a += x;
        }
        n += 1;
    }
    if n > 0 {
        for a in &mut acc {
            *a /= n as f64;
        }
    }
    acc
}

fn sub(a: &[f64], b: &[f64]) -> Vec<f64> {
    a.iter().zip(b).map(|(x, y)| x - y).collect()
}

fn scale(a: &[f64], s: f64) -> Vec<f64> {
    a.iter().map(|x| x * s).collect()
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

fn norm2(a: &[f64]) -> f64 {
    dot(a, a)
}

fn norm(a: &[f64]) -> f64 {
    norm2(a).sqrt()
}

fn normalize(a: &[f64]) -> Vec<f64> {
    let n = norm(a);
    if n > 0.0 { scale(a, 1.0 / n) } else { a.to_vec() }
}
