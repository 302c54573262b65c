//! The star-shaped manifold: its neutral centre, its branches, and projection onto them.

use serde::{Deserialize, Serialize};
use triseme_core::Matrix;

use crate::VisemeModelError;

/// How the star is found in the embedded points. Validated by [`StarParams::validate`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StarParams {
    /// Number of branches to look for. The paper saw five and ignored the least populated one.
    pub branches: usize,
    /// Number of branches kept as axes: four, one per quartet digit.
    pub keep: usize,
    /// Bandwidth of the mean-shift search for the centre, as a fraction of the points' RMS
    /// distance from their coordinate-wise median.
    pub centre_bandwidth: f64,
    /// Points farther from the centre than this quantile of all distances define the
    /// branch directions (inner points carry no direction).
    pub outer_quantile: f64,
    /// Each branch's extremity is the mean of its points whose projection on the branch
    /// direction is at or above this quantile of the branch's projections (a robust tip).
    pub extremity_quantile: f64,
}

impl Default for StarParams {
    fn default() -> Self {
        StarParams {
            branches: 5,
            keep: 4,
            centre_bandwidth: 0.25,
            outer_quantile: 0.5,
            extremity_quantile: 0.95,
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
        if self.branches < self.keep {
            return bad("branches", format!("{} (must be at least keep = {})", self.branches, self.keep));
        }
        if !(self.centre_bandwidth > 0.0 && self.centre_bandwidth.is_finite()) {
            return bad("centre_bandwidth", self.centre_bandwidth.to_string());
        }
        if !(0.0..1.0).contains(&self.outer_quantile) {
            return bad("outer_quantile", self.outer_quantile.to_string());
        }
        if !(self.extremity_quantile > 0.0 && self.extremity_quantile < 1.0) {
            return bad("extremity_quantile", self.extremity_quantile.to_string());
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
    /// extremity (may exceed 1; never negative).
    pub position: f64,
    /// Euclidean distance from the point to the axis's ray.
    pub distance: f64,
}

impl StarAxes {
    /// Finds the star in `points` (one row per embedded sample).
    ///
    /// * **Centre:** the mode of the points' density, found by Gaussian mean shift started at
    ///   the coordinate-wise median (the paper: "the central region of the star holds neutral
    ///   mouth configurations", i.e. the densest region).
    /// * **Branches:** the directions `(x − c)/|x − c|` of the points beyond the
    ///   `outer_quantile` of distances are clustered by spherical k-means into `branches`
    ///   groups (deterministic farthest-point initialisation); the `keep` most populated
    ///   become the axes, in order of decreasing population (callers may reorder, see
    ///   [`StarAxes::reordered`]).
    /// * **Extremities:** per branch, the mean of its points whose projection on the branch
    ///   direction reaches the `extremity_quantile`.
    pub fn fit(points: &Matrix, params: &StarParams) -> Result<StarAxes, VisemeModelError> {
        params.validate()?;
        let n = points.rows();
        let dim = points.cols();
        let min_points = 10 * params.branches;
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

        // Directions of the outer points.
        let dists: Vec<f64> = points.iter_rows().map(|r| norm(&sub(r, &centre))).collect();
        let cut = quantile(&dists, params.outer_quantile);
        let outer: Vec<usize> = (0..n).filter(|&i| dists[i] > cut && dists[i] > 0.0).collect();
        if outer.len() < params.branches * 3 {
            return Err(VisemeModelError::NoStar {
                reason: format!("only {} points lie away from the centre", outer.len()),
            });
        }
        let dirs: Vec<Vec<f64>> =
            outer.iter().map(|&i| scale(&sub(points.row(i), &centre), 1.0 / dists[i])).collect();
        let labels = spherical_kmeans(&dirs, params.branches);

        let mut branches: Vec<Branch> = Vec::with_capacity(params.branches);
        for b in 0..params.branches {
            let members: Vec<usize> = (0..outer.len()).filter(|&j| labels[j] == b).collect();
            if members.is_empty() {
                continue;
            }
            let mean_dir = normalize(&mean_rows(members.iter().map(|&j| dirs[j].as_slice()), dim));
            let proj: Vec<f64> =
                members.iter().map(|&j| dot(&sub(points.row(outer[j]), &centre), &mean_dir)).collect();
            let tip_cut = quantile(&proj, params.extremity_quantile);
            let tips =
                members.iter().zip(&proj).filter(|&(_, &p)| p >= tip_cut).map(|(&j, _)| points.row(outer[j]));
            let extremity = mean_rows(tips, dim);
            branches.push(Branch { extremity, population: members.len() });
        }
        // Most populated first; ties broken by the extremity's coordinates for determinism.
        branches.sort_by(|a, b| {
            b.population
                .cmp(&a.population)
                .then_with(|| a.extremity.partial_cmp(&b.extremity).unwrap_or(std::cmp::Ordering::Equal))
        });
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
    /// closest axis"). Closest = smallest Euclidean distance to the axis's ray from the
    /// centre; a point behind the centre of every axis is at position 0.
    pub fn project(&self, x: &[f64]) -> Projection {
        let v = sub(x, &self.centre);
        let mut best = Projection { axis: 0, position: 0.0, distance: f64::INFINITY };
        for (i, b) in self.axes.iter().enumerate() {
            let a = sub(&b.extremity, &self.centre);
            let t = (dot(&v, &a) / dot(&a, &a)).max(0.0);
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

/// Spherical k-means on unit vectors with farthest-point initialisation. Returns labels.
fn spherical_kmeans(dirs: &[Vec<f64>], k: usize) -> Vec<usize> {
    // Init: the first direction, then repeatedly the direction least similar to all chosen.
    let mut centres: Vec<Vec<f64>> = vec![dirs[0].clone()];
    while centres.len() < k {
        let next = (0..dirs.len())
            .max_by(|&a, &b| {
                let sa = centres.iter().map(|c| dot(&dirs[a], c)).fold(f64::MIN, f64::max);
                let sb = centres.iter().map(|c| dot(&dirs[b], c)).fold(f64::MIN, f64::max);
                sb.partial_cmp(&sa).unwrap_or(std::cmp::Ordering::Equal).then(b.cmp(&a))
            })
            .unwrap_or(0);
        centres.push(dirs[next].clone());
    }
    let mut labels = vec![usize::MAX; dirs.len()];
    for _ in 0..100 {
        let mut changed = false;
        for (i, d) in dirs.iter().enumerate() {
            let best = (0..k)
                .max_by(|&a, &b| {
                    dot(d, &centres[a])
                        .partial_cmp(&dot(d, &centres[b]))
                        .unwrap_or(std::cmp::Ordering::Equal)
                        .then(b.cmp(&a))
                })
                .unwrap_or(0);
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
    labels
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
