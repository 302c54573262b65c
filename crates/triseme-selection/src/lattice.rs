//! The exact shortest path through the candidate lattice (paper eq. (3), Fig. 8).
//!
//! # Problem
//!
//! Slots `i = 0..N` (one per target triphone) hold candidates `C[i][j]` with substitution costs
//! `θ[i][j]`; consecutive choices pay the concatenation cost `φ(C[i−1][k], C[i][j])`. Eq. (3) is
//! read as the cost of a path `j₀, …, j_{N−1}` through the layered DAG of Fig. 8:
//!
//! ```text
//! cost(j₀..j_{N−1}) = θ[0][j₀] + Σ_{i≥1} ( φ(C[i−1][j_{i−1}], C[i][j_i]) + θ[i][j_i] )
//! ```
//!
//! and the search returns its exact minimum (Viterbi / dynamic programming over the slots,
//! which is the shortest path of the DAG). `D[i][j]`, the cheapest prefix ending at `C[i][j]`,
//! obeys `D[0][j] = θ[0][j]` and `D[i][j] = min_k (D[i−1][k] + φ(k, j)) + θ[i][j]`, evaluated in
//! exactly that order, so `D` equals the brute-force minimum bit for bit (adding a constant is
//! monotone under rounding, so it commutes with `min`).
//!
//! **Ties** are resolved towards the lowest candidate index: the last slot's lowest index among
//! the minimal `D`, then for each node the lowest predecessor index among those reaching it at
//! its `D`. Equivalently, of all optimal paths, the one whose index sequence read backwards
//! (last slot first) is lexicographically smallest. The result is a pure function of the input.
//!
//! # Exact pruning
//!
//! Suppose the concatenation cost declares a range `r` ([`ConcatenationCost::range`]): all its
//! values lie in some interval `[m, m + r]`. Let `D*ᵢ = min_k D[i][k]`.
//!
//! **Lemma 1 (prefix pruning).** If `D[i][k] > D*ᵢ + r`, no optimal path passes through
//! `C[i][k]`. *Proof.* Take any path through `C[i][k]` and replace its prefix up to slot `i` by
//! the cheapest prefix ending at the best node `C[i][k*]`. The prefix gets cheaper by
//! `D[i][k] − D*ᵢ > r`; the suffix from slot `i + 1` on is unchanged except for the one join
//! into slot `i + 1`, whose cost changes by at most `r` (both values lie in `[m, m + r]`). So the
//! new path is strictly cheaper. ∎ Such nodes are dropped before extending to slot `i + 1`.
//!
//! **Lemma 2 (θ pruning).** If `θ[i][j] > min_l θ[i][l] + 2r`, no optimal path passes through
//! `C[i][j]`, so it can be skipped before any φ is computed. *Proof.* Let `l` attain the minimal
//! θ. For `i = 0`, `D[0][j] − D[0][l] = θ[0][j] − θ[0][l] > 2r ≥ r`. For `i ≥ 1`,
//! `D[i][j] ≥ D*_{i−1} + m + θ[i][j]` and `D[i][l] ≤ D*_{i−1} + (m + r) + θ[i][l]`, so
//! `D[i][j] − D[i][l] > 2r − r = r`, and Lemma 1 applies. ∎
//!
//! **Lemma 3 (early exit).** Predecessors are visited in ascending `D[i−1][k]`. Every value
//! `φ` seen so far bounds all values from below by `φ_max_seen − r`. Once
//! `D[i−1][k] + φ_max_seen − r` exceeds the best value found for node `j`, no later predecessor
//! (with a larger `D`) can reach `j` more cheaply, and the scan for `j` stops.
//!
//! Every comparison adds a relative margin of `1e-9 · (1 + |x| + r)`, so a pruned node is worse
//! than the kept ones by far more than rounding: it can never even tie with them, and the
//! pruned search returns exactly (bit for bit, ties included) what the full search returns.
//! The search checks that the φ values it sees span at most `r` (plus that margin) and fails
//! with [`SelectionError::RangeExceeded`] otherwise, instead of pruning on a false premise.
//!
//! # Capping
//!
//! [`SearchOptions::max_candidates`] (off by default) keeps only the `K` lowest-θ candidates of
//! each slot (ties by index). It is a heuristic: with a cap the result is the exact optimum of
//! the capped lattice, not of the full one.

use std::num::NonZeroUsize;

use serde::{Deserialize, Serialize};
use triseme_core::{ConcatenationCost, JoinPoint};

use crate::SelectionError;

/// One node of the lattice: a candidate's substitution cost and its join point.
#[derive(Debug, Clone, Copy)]
pub struct Node<'a> {
    /// Substitution cost θ.
    pub theta: f64,
    /// Where the candidate joins its neighbours.
    pub join: JoinPoint<'a>,
}

/// How the lattice is searched.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct SearchOptions {
    /// Prune exactly (Lemmas 1–3 of [`crate::lattice`]) when the cost declares a range. On by
    /// default; the result is identical either way.
    pub prune: bool,
    /// Keep only the `K` lowest-θ candidates per slot (a heuristic). Off by default.
    pub max_candidates: Option<NonZeroUsize>,
}

impl Default for SearchOptions {
    fn default() -> Self {
        SearchOptions { prune: true, max_candidates: None }
    }
}

/// Counters of one search, for benchmarks and reports.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct SearchStats {
    /// Candidates given, over all slots.
    pub candidates: usize,
    /// Candidates left after the cap and θ pruning.
    pub kept: usize,
    /// Concatenation costs evaluated.
    pub evaluations: usize,
}

/// The optimal path.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Path {
    /// The chosen candidate's index, per slot.
    pub choice: Vec<usize>,
    /// θ of the chosen candidate, per slot.
    pub theta: Vec<f64>,
    /// φ of each join: `phi[i]` is between slots `i` and `i + 1` (`len − 1` values).
    pub phi: Vec<f64>,
    /// The path's cost, accumulated as in the [module docs](crate::lattice).
    pub total: f64,
    /// Counters.
    pub stats: SearchStats,
}

/// The relative margin of every pruning comparison.
pub(crate) fn margin(x: f64, r: f64) -> f64 {
    1e-9 * (1.0 + x.abs() + r)
}

/// The exact minimum-cost path through `slots` (see the [module docs](crate::lattice)). An empty
/// lattice gives an empty path of cost 0.
///
/// Errors: a slot without candidates, a non-finite θ, a non-finite φ, a declared range that is
/// negative or not finite, φ values spanning more than the declared range (only checked when
/// pruning), or a path cost overflowing.
pub fn shortest_path<C: ConcatenationCost + ?Sized>(
    slots: &[Vec<Node<'_>>],
    cost: &C,
    options: &SearchOptions,
) -> Result<Path, SelectionError> {
    let n = slots.len();
    let mut stats = SearchStats::default();
    if n == 0 {
        return Ok(Path { choice: vec![], theta: vec![], phi: vec![], total: 0.0, stats });
    }
    for (slot, nodes) in slots.iter().enumerate() {
        if nodes.is_empty() {
            return Err(SelectionError::EmptySlot { slot });
        }
        if let Some(candidate) = nodes.iter().position(|c| !c.theta.is_finite()) {
            return Err(SelectionError::NonFiniteTheta { slot, candidate, value: nodes[candidate].theta });
        }
        stats.candidates += nodes.len();
    }
    let range = match (options.prune, cost.range()) {
        (false, _) | (true, None) => None,
        (true, Some(r)) if r.is_finite() && r >= 0.0 => Some(r),
        (true, Some(value)) => return Err(SelectionError::InvalidRange { value }),
    };

    // The candidates of each slot that take part, ascending indices.
    let active: Vec<Vec<usize>> =
        slots.iter().map(|nodes| keep(nodes, options.max_candidates, range)).collect();
    stats.kept = active.iter().map(Vec::len).sum();

    // Per slot, per active node: D, best predecessor (position in the previous active list), φ in.
    let mut d: Vec<Vec<f64>> = Vec::with_capacity(n);
    let mut back: Vec<Vec<usize>> = Vec::with_capacity(n);
    let mut phi_in: Vec<Vec<f64>> = Vec::with_capacity(n);
    d.push(active[0].iter().map(|&j| slots[0][j].theta).collect());
    back.push(vec![usize::MAX; active[0].len()]);
    phi_in.push(vec![0.0; active[0].len()]);
    let (mut phi_min, mut phi_max) = (f64::INFINITY, f64::NEG_INFINITY);

    for i in 1..n {
        let prev_d = &d[i - 1];
        let prev_active = &active[i - 1];
        // Predecessors, visited in ascending (D, index) when pruning, in index order otherwise.
        let mut preds: Vec<usize> = (0..prev_d.len()).collect();
        if let Some(r) = range {
            let best = prev_d.iter().copied().fold(f64::INFINITY, f64::min);
            let limit = best + r + margin(best, r);
            preds.retain(|&p| prev_d[p] <= limit);
            preds.sort_unstable_by(|&a, &b| prev_d[a].total_cmp(&prev_d[b]).then(a.cmp(&b)));
        }
        let mut di = Vec::with_capacity(active[i].len());
        let mut bi = Vec::with_capacity(active[i].len());
        let mut pi = Vec::with_capacity(active[i].len());
        for &j in &active[i] {
            let to = slots[i][j].join;
            let (mut best, mut best_p, mut best_phi) = (f64::INFINITY, usize::MAX, 0.0);
            for &p in &preds {
                if let Some(r) = range
                    && phi_max.is_finite()
                    && prev_d[p] + (phi_max - r) > best + margin(best, r)
                {
                    break;
                }
                let k = prev_active[p];
                let phi = cost.cost(slots[i - 1][k].join, to);
                stats.evaluations += 1;
                if !phi.is_finite() {
                    return Err(SelectionError::NonFiniteConcatenation {
                        slot: i - 1,
                        from: k,
                        to: j,
                        value: phi,
                    });
                }
                phi_min = phi_min.min(phi);
                phi_max = phi_max.max(phi);
                if let Some(r) = range
                    && phi_max - phi_min > r + margin(0.0, r)
                {
                    return Err(SelectionError::RangeExceeded {
                        range: r,
                        min: phi_min,
                        max: phi_max,
                        slot: i - 1,
                    });
                }
                let value = prev_d[p] + phi;
                // `p` indexes the previous active list, which is ascending in candidate index.
                if value < best || (value == best && p < best_p) {
                    (best, best_p, best_phi) = (value, p, phi);
                }
            }
            let total = best + slots[i][j].theta;
            if !total.is_finite() {
                return Err(SelectionError::CostOverflow { slot: i, value: total });
            }
            di.push(total);
            bi.push(best_p);
            pi.push(best_phi);
        }
        d.push(di);
        back.push(bi);
        phi_in.push(pi);
    }

    // Lowest index among the minimal D of the last slot, then follow the back pointers.
    let last = &d[n - 1];
    let mut pos = 0;
    for (p, &v) in last.iter().enumerate() {
        if v < last[pos] {
            pos = p;
        }
    }
    let total = last[pos];
    let mut choice = vec![0; n];
    let mut phi = vec![0.0; n - 1];
    for i in (0..n).rev() {
        choice[i] = active[i][pos];
        if i > 0 {
            phi[i - 1] = phi_in[i][pos];
            pos = back[i][pos];
        }
    }
    let theta = choice.iter().enumerate().map(|(i, &j)| slots[i][j].theta).collect();
    Ok(Path { choice, theta, phi, total, stats })
}

/// The candidates of one slot that the search considers, ascending: after the cap (the `K`
/// lowest by (θ, index)) and, with a range, Lemma 2's θ pruning.
fn keep(nodes: &[Node<'_>], cap: Option<NonZeroUsize>, range: Option<f64>) -> Vec<usize> {
    let mut idx: Vec<usize> = (0..nodes.len()).collect();
    if let Some(cap) = cap
        && cap.get() < nodes.len()
    {
        idx.sort_by(|&a, &b| nodes[a].theta.total_cmp(&nodes[b].theta).then(a.cmp(&b)));
        idx.truncate(cap.get());
        idx.sort_unstable();
    }
    if let Some(r) = range {
        let min = idx.iter().map(|&j| nodes[j].theta).fold(f64::INFINITY, f64::min);
        let limit = min + 2.0 * r + margin(min, 2.0 * r);
        idx.retain(|&j| nodes[j].theta <= limit);
    }
    idx
}
