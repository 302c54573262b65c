//! The star-shaped manifold: its neutral centre, its branches, and projection onto them.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};
use triseme_core::Matrix;
use triseme_util::stats::{dot, quantile};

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
    /// Inner radii (as quantiles of the distances from the centre) tried when looking for
    /// branches as connected pieces of the outer shell; see [`StarAxes::fit`].
    pub shell_quantiles: Vec<f64>,
    /// Neighbours per point in the shell's k-NN graph.
    pub graph_neighbors: usize,
    /// At most this many shell points (an even stride) are used to find the branches.
    pub max_shell_points: usize,
    /// How branches are found (see [`StarAxes::fit`]).
    pub strategy: BranchStrategy,
}

/// How [`StarAxes::fit`] finds the branches.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum BranchStrategy {
    /// Try every finder below and keep the star that explains the most of the points
    /// (the largest [`StarAxes::explained`]).
    Auto,
    /// Connected pieces of the outer shell, "outer" measured by this metric.
    Pieces(ShellMetric),
    /// Merged spherical k-means clusters of the outer points' directions.
    Directions,
}

/// How the distance from the centre is measured when looking for branches.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum ShellMetric {
    /// Straight-line distance in the embedding.
    Euclidean,
    /// Distance along the k-NN graph: an arm that LLE folds back towards the centre still
    /// leads away from it along the graph.
    Geodesic,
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
            extremity_quantile: 0.8,
            restarts: 10,
            shell_quantiles: vec![0.5, 0.6, 0.7, 0.8, 0.9],
            graph_neighbors: 8,
            max_shell_points: 12000,
            strategy: BranchStrategy::Auto,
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
        if self.shell_quantiles.iter().any(|q| !(0.0..self.trim_quantile).contains(q)) {
            return bad(
                "shell_quantiles",
                format!("{:?} (each in [0, trim_quantile))", self.shell_quantiles),
            );
        }
        if self.graph_neighbors == 0 {
            return bad("graph_neighbors", "0".into());
        }
        if self.max_shell_points < 10 * self.keep {
            return bad("max_shell_points", self.max_shell_points.to_string());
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
    /// * **Branches**, first as *connected pieces of the outer shell*: for each inner radius
    ///   in `shell_quantiles`, the points between it and the `trim_quantile` radius are linked
    ///   to their `graph_neighbors` nearest shell points; once the centre is cut out, each arm
    ///   of a star is one connected piece, however it bends (LLE bends arms). The radius giving
    ///   the most pieces of at least `max(20, 2 %)` of the shell wins (the smallest on a tie).
    ///   When fewer than `keep` pieces exist at every radius (a blob rather than a star, as on
    ///   some real data), the directions `(x − c)/|x − c|` of the shell beyond the
    ///   `outer_quantile` are clustered instead by spherical k-means into `clusters` groups
    ///   (k-means++ seeding, `restarts` runs from a fixed seed, the lowest total `1 − cos`
    ///   wins), merging clusters whose mean directions agree within `merge_cosine`. Either way
    ///   the `keep` most populated branches become the axes, in order of decreasing population
    ///   (callers may reorder, see [`StarAxes::reordered`]).
    /// * **Extremities:** per branch, the point on its mean direction (the mean of its points'
    ///   offsets from the centre, normalised) at the `extremity_quantile` of its points'
    ///   projections.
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

        let dists: Vec<f64> = points.iter_rows().map(|r| norm(&sub(r, &centre))).collect();
        let outer_cut = quantile(&dists, params.trim_quantile);
        let strategies: &[BranchStrategy] = match params.strategy {
            BranchStrategy::Auto => &[
                BranchStrategy::Pieces(ShellMetric::Geodesic),
                BranchStrategy::Pieces(ShellMetric::Euclidean),
                BranchStrategy::Directions,
            ],
            ref one => std::slice::from_ref(one),
        };
        let mut best: Option<(f64, StarAxes)> = None;
        let mut last_error = None;
        for &strategy in strategies {
            let branches = match strategy {
                BranchStrategy::Pieces(metric) => {
                    match shell_pieces(points, &centre, &dists, outer_cut, metric, params) {
                        Some(pieces) => pieces_to_branches(points, &centre, pieces, params),
                        None => continue,
                    }
                }
                _ => match direction_clusters(points, &centre, &dists, outer_cut, params) {
                    Ok(clusters) => clusters_to_branches(points, &centre, clusters, params),
                    Err(e) => {
                        last_error = Some(e);
                        continue;
                    }
                },
            };
            if branches.len() < params.keep {
                last_error = Some(VisemeModelError::NoStar {
                    reason: format!("found {} branches, need {}", branches.len(), params.keep),
                });
                continue;
            }
            let mut branches = branches;
            let dropped = branches.split_off(params.keep);
            if let Some(i) = branches.iter().position(|b| norm(&sub(&b.extremity, &centre)) <= 1e-12) {
                last_error =
                    Some(VisemeModelError::NoStar { reason: format!("axis {} has zero length", i + 1) });
                continue;
            }
            let star = StarAxes { centre: centre.clone(), axes: branches, dropped };
            let score = star.explained_within(points, outer_cut);
            if best.as_ref().is_none_or(|(b, _)| score > *b) {
                best = Some((score, star));
            }
        }
        match best {
            Some((_, star)) => Ok(star),
            None => {
                Err(last_error.unwrap_or(VisemeModelError::NoStar { reason: "no branches found".into() }))
            }
        }
    }

    /// How much of the points' spread around the centre the star explains:
    /// `1 − Σ d(x, star)² / Σ |x − c|²` over the points within the `trim_quantile` radius
    /// (`d` = distance to the closest axis segment). 1 for points exactly on the axes.
    pub fn explained(&self, points: &Matrix, params: &StarParams) -> f64 {
        let dists: Vec<f64> = points.iter_rows().map(|r| norm(&sub(r, &self.centre))).collect();
        self.explained_within(points, quantile(&dists, params.trim_quantile))
    }

    fn explained_within(&self, points: &Matrix, radius: f64) -> f64 {
        let (mut residual, mut total) = (0.0, 0.0);
        for x in points.iter_rows() {
            let r2 = norm2(&sub(x, &self.centre));
            if r2.sqrt() <= radius {
                residual += self.project(x).distance.powi(2);
                total += r2;
            }
        }
        if total > 0.0 { 1.0 - residual / total } else { 0.0 }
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

/// Branches as connected pieces of the outer shell of the k-NN graph (see
/// [`StarAxes::fit`]), most populated first; `None` when no shell gives `keep` pieces.
///
/// "Outer" is measured by the *geodesic* distance from the centre along the graph, not by the
/// Euclidean radius: LLE bends arms and can fold one back towards the centre, but along the
/// graph an arm still leads away from it, so cutting out a geodesic ball leaves every arm in
/// one piece.
fn shell_pieces(
    points: &Matrix,
    centre: &[f64],
    dists: &[f64],
    outer_cut: f64,
    metric: ShellMetric,
    params: &StarParams,
) -> Option<Vec<Vec<usize>>> {
    let n = points.rows();
    let mut nodes: Vec<usize> = (0..n).filter(|&i| dists[i] <= outer_cut).collect();
    if nodes.len() > params.max_shell_points {
        let stride = nodes.len().div_ceil(params.max_shell_points);
        nodes = nodes.into_iter().step_by(stride).collect();
    }
    if nodes.len() < 10 * params.keep {
        return None;
    }
    let m = nodes.len();
    let k = params.graph_neighbors.min(m - 1);
    // Symmetric k-NN graph with Euclidean edge lengths.
    let mut adjacency: Vec<Vec<(usize, f64)>> = vec![Vec::new(); m];
    // The k nearest by (squared distance, index), from a k-d tree: the same set as sorting
    // all pairs, in O(m log m).
    let tree = crate::knn::Tree::new(points, &nodes);
    for a in 0..m {
        for (d2, b) in tree.nearest(points.row(nodes[a]), k, a) {
            let w = d2.sqrt();
            adjacency[a].push((b, w));
            adjacency[b].push((a, w));
        }
    }
    // Geodesic distance from the node nearest the centre (Dijkstra); replaced by the
    // Euclidean radius below when that is the chosen metric.
    let source = (0..m)
        .min_by(|&a, &b| {
            norm2(&sub(points.row(nodes[a]), centre)).total_cmp(&norm2(&sub(points.row(nodes[b]), centre)))
        })
        .expect("at least one node");
    let mut geo = vec![f64::INFINITY; m];
    geo[source] = 0.0;
    let mut heap = std::collections::BinaryHeap::new();
    heap.push(std::cmp::Reverse((OrdF64(0.0), source)));
    while let Some(std::cmp::Reverse((OrdF64(d), a))) = heap.pop() {
        if d > geo[a] {
            continue;
        }
        for &(b, w) in &adjacency[a] {
            let nd = d + w;
            if nd < geo[b] {
                geo[b] = nd;
                heap.push(std::cmp::Reverse((OrdF64(nd), b)));
            }
        }
    }
    if metric == ShellMetric::Euclidean {
        for (g, &node) in geo.iter_mut().zip(&nodes) {
            *g = dists[node];
        }
    }
    let reachable: Vec<f64> = geo.iter().copied().filter(|g| g.is_finite()).collect();
    let mut quantiles = params.shell_quantiles.clone();
    quantiles.sort_by(f64::total_cmp);
    let mut best: Option<Vec<Vec<usize>>> = None;
    for q in quantiles {
        let cut = quantile(&reachable, q);
        let inside: Vec<bool> = geo.iter().map(|&g| g.is_finite() && g > cut).collect();
        let members = inside.iter().filter(|&&x| x).count();
        let mut parent: Vec<usize> = (0..m).collect();
        fn root(parent: &mut [usize], mut a: usize) -> usize {
            while parent[a] != a {
                parent[a] = parent[parent[a]];
                a = parent[a];
            }
            a
        }
        for a in 0..m {
            if !inside[a] {
                continue;
            }
            for &(b, _) in &adjacency[a] {
                if inside[b] {
                    let (ra, rb) = (root(&mut parent, a), root(&mut parent, b));
                    if ra != rb {
                        parent[ra.max(rb)] = ra.min(rb);
                    }
                }
            }
        }
        let mut groups: std::collections::BTreeMap<usize, Vec<usize>> = std::collections::BTreeMap::new();
        for (a, _) in inside.iter().enumerate().filter(|(_, inside)| **inside) {
            let r = root(&mut parent, a);
            groups.entry(r).or_default().push(a);
        }
        let min_size = 20usize.max(members / 50);
        let mut pieces: Vec<Vec<usize>> = groups.into_values().filter(|g| g.len() >= min_size).collect();
        pieces.sort_by(|a, b| b.len().cmp(&a.len()).then(a[0].cmp(&b[0])));
        if best.as_ref().is_none_or(|b| pieces.len() > b.len()) {
            // Keep each piece's geodesic tip (its farthest `1 − extremity_quantile` share)
            // first, so the caller's extremity is where the arm ends along the graph.
            let with_tips: Vec<Vec<usize>> = pieces
                .into_iter()
                .map(|piece| {
                    let g: Vec<f64> = piece.iter().map(|&a| geo[a]).collect();
                    let tip = quantile(&g, params.extremity_quantile);
                    let mut v: Vec<usize> =
                        piece.iter().filter(|&&a| geo[a] >= tip).map(|&a| nodes[a]).collect();
                    let tips = v.len();
                    v.extend(piece.iter().filter(|&&a| geo[a] < tip).map(|&a| nodes[a]));
                    v.insert(0, tips);
                    v
                })
                .collect();
            best = Some(with_tips);
        }
    }
    best.filter(|b| b.len() >= params.keep)
}

/// Axes from shell pieces (each listing its tip count, then its tip points, then the rest):
/// direction towards the piece's far end, length the extremity quantile of all its points'
/// projections on it.
fn pieces_to_branches(
    points: &Matrix,
    centre: &[f64],
    pieces: Vec<Vec<usize>>,
    params: &StarParams,
) -> Vec<Branch> {
    let dim = points.cols();
    // (tip direction, member points); pieces pointing the same way (one arm cut in two) merge.
    let mut arms: Vec<(Vec<f64>, Vec<usize>)> = Vec::new();
    for piece in pieces {
        let tips = piece[0];
        let tip_offsets: Vec<Vec<f64>> =
            piece[1..=tips].iter().map(|&i| sub(points.row(i), centre)).collect();
        let dir = normalize(&mean_rows(tip_offsets.iter().map(Vec::as_slice), dim));
        match arms.iter_mut().find(|(d, _)| dot(d, &dir) > params.merge_cosine) {
            Some((_, members)) => members.extend_from_slice(&piece[1..]),
            None => arms.push((dir, piece[1..].to_vec())),
        }
    }
    let mut branches: Vec<Branch> = arms
        .into_iter()
        .map(|(dir, members)| {
            let proj: Vec<f64> = members.iter().map(|&i| dot(&sub(points.row(i), centre), &dir)).collect();
            let tip = quantile(&proj, params.extremity_quantile);
            Branch {
                extremity: centre.iter().zip(&dir).map(|(c, d)| c + tip * d).collect(),
                population: members.len(),
            }
        })
        .collect();
    branches.sort_by(|a, b| {
        b.population
            .cmp(&a.population)
            .then_with(|| a.extremity.partial_cmp(&b.extremity).unwrap_or(std::cmp::Ordering::Equal))
    });
    branches
}

/// Axes from direction clusters: their mean offset direction, length the extremity quantile
/// of the projections.
fn clusters_to_branches(
    points: &Matrix,
    centre: &[f64],
    clusters: Vec<Vec<usize>>,
    params: &StarParams,
) -> Vec<Branch> {
    let dim = points.cols();
    clusters
        .into_iter()
        .map(|members| {
            let offsets: Vec<Vec<f64>> = members.iter().map(|&i| sub(points.row(i), centre)).collect();
            let dir = normalize(&mean_rows(offsets.iter().map(Vec::as_slice), dim));
            let proj: Vec<f64> = offsets.iter().map(|o| dot(o, &dir)).collect();
            let tip = quantile(&proj, params.extremity_quantile);
            Branch {
                extremity: centre.iter().zip(&dir).map(|(c, d)| c + tip * d).collect(),
                population: members.len(),
            }
        })
        .collect()
}

/// An `f64` ordered by `total_cmp`, for the Dijkstra heap.
#[derive(Debug, Clone, Copy, PartialEq)]
struct OrdF64(f64);

impl Eq for OrdF64 {}

impl PartialOrd for OrdF64 {
    fn partial_cmp(&self, other: &Self) -> Option<std::cmp::Ordering> {
        Some(self.cmp(other))
    }
}

impl Ord for OrdF64 {
    fn cmp(&self, other: &Self) -> std::cmp::Ordering {
        self.0.total_cmp(&other.0)
    }
}

/// Branches as merged spherical k-means clusters of the outer points' directions (the
/// fallback of [`StarAxes::fit`]), most populated first.
fn direction_clusters(
    points: &Matrix,
    centre: &[f64],
    dists: &[f64],
    outer_cut: f64,
    params: &StarParams,
) -> Result<Vec<Vec<usize>>, VisemeModelError> {
    let dim = points.cols();
    let inner = quantile(dists, params.outer_quantile);
    let outer: Vec<usize> =
        (0..points.rows()).filter(|&i| dists[i] > inner && dists[i] <= outer_cut && dists[i] > 0.0).collect();
    if outer.len() < params.clusters * 3 {
        return Err(VisemeModelError::NoStar {
            reason: format!("only {} points lie away from the centre", outer.len()),
        });
    }
    let dirs: Vec<Vec<f64>> =
        outer.iter().map(|&i| scale(&sub(points.row(i), centre), 1.0 / dists[i])).collect();
    let labels = spherical_kmeans(&dirs, params.clusters, params.restarts);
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
    let order = |a: &(Vec<usize>, Vec<f64>), b: &(Vec<usize>, Vec<f64>)| {
        b.0.len().cmp(&a.0.len()).then_with(|| a.1.partial_cmp(&b.1).unwrap_or(std::cmp::Ordering::Equal))
    };
    clusters.sort_by(order);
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
    merged.sort_by(order);
    Ok(merged.into_iter().map(|(m, _)| m.into_iter().map(|j| outer[j]).collect()).collect())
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
