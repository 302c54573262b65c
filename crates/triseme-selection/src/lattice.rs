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
use triseme_core::ConcatenationCost;

#[cfg(doc)]
use crate::NegativeCosine;
use crate::SelectionError;
use crate::concat::{clamp_cos, dot};

/// One node of the lattice: a candidate's substitution cost and its join point (the core's
/// [`triseme_core::LatticeNode`], which a custom [`triseme_core::UnitSelector`] searches too).
pub use triseme_core::LatticeNode as Node;

/// How the lattice is searched.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct SearchOptions {
    /// Prune exactly (Lemmas 1–3 of [`crate::lattice`]) when the cost declares a range. On by
    /// default; the result is identical either way. (The bound inside
    /// [`shortest_path_negative_cosine`]'s kernel is part of how it evaluates and stays on.)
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
#[inline(always)]
pub(crate) fn margin(x: f64, r: f64) -> f64 {
    1e-9 * (1.0 + x.abs() + r)
}

/// The exact minimum-cost path through `slots` (see the [module docs](crate::lattice)), calling
/// `cost` once per pair it needs. An empty lattice gives an empty path of cost 0.
///
/// Errors: a slot without candidates, a non-finite θ, a non-finite φ, a declared range that is
/// negative or not finite, φ values spanning more than the declared range (only checked when
/// pruning), or a path cost overflowing.
pub fn shortest_path<C: ConcatenationCost + ?Sized>(
    slots: &[Vec<Node<'_>>],
    cost: &C,
    options: &SearchOptions,
) -> Result<Path, SelectionError> {
    validate(slots)?;
    let range = match (options.prune, cost.range()) {
        (false, _) | (true, None) => None,
        (true, Some(r)) if r.is_finite() && r >= 0.0 => Some(r),
        (true, Some(value)) => return Err(SelectionError::InvalidRange { value }),
    };
    let mut joiner =
        PairJoiner { cost, range, order: Vec::new(), phi_min: f64::INFINITY, phi_max: f64::NEG_INFINITY };
    search(slots, options, range, &mut joiner)
}

/// [`shortest_path`] for [`NegativeCosine`], evaluated in bulk: returns exactly (bit for bit) what
/// `shortest_path(slots, &NegativeCosine, options)` returns, usually with far fewer full
/// tangent products.
///
/// **Kernel.** For a node `j` and the predecessors `k` kept by Lemma 1, the dot products over
/// the first `H = 8` coefficients are computed together (vectorised across `k`). With `aₖ`, `b`
/// the two tangents, the rest of the dot product is at most `‖aₖ,tail‖ · ‖b_tail‖`
/// (Cauchy–Schwarz), so `cos αₖ ≤ uₖ = (headₖ + ‖aₖ,tail‖ ‖b_tail‖) / (‖aₖ‖ ‖b‖)` and
/// `D[k] + φ(k, j) ≥ D[k] − uₖ`. The predecessor with the smallest bound is evaluated fully
/// first; every other one is evaluated only if its bound is within the margin of the best value
/// found so far, and otherwise provably loses (rounding in the bound is far below the margin).
/// A full evaluation uses the same fixed-order dot products as [`NegativeCosine`], with the
/// norms computed once per node, so φ has the same bits.
pub fn shortest_path_negative_cosine(
    slots: &[Vec<Node<'_>>],
    options: &SearchOptions,
) -> Result<Path, SelectionError> {
    validate(slots)?;
    let range = options.prune.then_some(2.0);
    let mut joiner = CosineJoiner::default();
    search(slots, options, range, &mut joiner)
}

pub(crate) fn validate(slots: &[Vec<Node<'_>>]) -> Result<(), SelectionError> {
    for (slot, nodes) in slots.iter().enumerate() {
        if nodes.is_empty() {
            return Err(SelectionError::EmptySlot { slot });
        }
        if let Some(candidate) = nodes.iter().position(|c| !c.theta.is_finite()) {
            return Err(SelectionError::NonFiniteTheta { slot, candidate, value: nodes[candidate].theta });
        }
    }
    Ok(())
}

/// What the driver asks of a concatenation cost: the best predecessor of one node.
pub(crate) trait Joiner {
    /// Called once per slot `i ≥ 1` with the previous slot's kept predecessors (positions into
    /// its active list, ascending) and their `D`.
    fn begin(&mut self, prev: &[Node<'_>], prev_active: &[usize], preds: &[usize], prev_d: &[f64]);

    /// `(D[k] + φ(k, j) minimal, its position p, its φ)`, ties to the lowest position.
    #[allow(clippy::too_many_arguments)]
    fn best(
        &mut self,
        slot: usize,
        prev: &[Node<'_>],
        prev_active: &[usize],
        preds: &[usize],
        prev_d: &[f64],
        to: &Node<'_>,
        j: usize,
        stats: &mut SearchStats,
    ) -> Result<(f64, usize, f64), SelectionError>;

    /// [`Joiner::best`] for each node `j` of `nodes` (into slot `to`), in order, into `out`;
    /// on an error, the position in `nodes` of the first failing node and its error. A joiner
    /// whose answers do not depend on the nodes asked before may answer them in parallel.
    #[allow(clippy::too_many_arguments)]
    fn best_all(
        &mut self,
        slot: usize,
        prev: &[Node<'_>],
        prev_active: &[usize],
        preds: &[usize],
        prev_d: &[f64],
        to: &[Node<'_>],
        nodes: &[usize],
        out: &mut Vec<(f64, usize, f64)>,
        stats: &mut SearchStats,
    ) -> Result<(), (usize, SelectionError)> {
        out.clear();
        for (e, &j) in nodes.iter().enumerate() {
            out.push(
                self.best(slot, prev, prev_active, preds, prev_d, &to[j], j, stats)
                    .map_err(|err| (e, err))?,
            );
        }
        Ok(())
    }
}

/// The driver: active lists (cap, Lemma 2), Lemma 1 per slot, back pointers.
fn search<J: Joiner>(
    slots: &[Vec<Node<'_>>],
    options: &SearchOptions,
    range: Option<f64>,
    joiner: &mut J,
) -> Result<Path, SelectionError> {
    let n = slots.len();
    let mut stats = SearchStats { candidates: slots.iter().map(Vec::len).sum(), ..SearchStats::default() };
    if n == 0 {
        return Ok(Path { choice: vec![], theta: vec![], phi: vec![], total: 0.0, stats });
    }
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
    let mut preds: Vec<usize> = Vec::new();
    let mut found: Vec<(f64, usize, f64)> = Vec::new();

    for i in 1..n {
        let prev_d = &d[i - 1];
        preds.clear();
        preds.extend(0..prev_d.len());
        if let Some(r) = range {
            // Lemma 1.
            let best = prev_d.iter().copied().fold(f64::INFINITY, f64::min);
            let limit = best + r + margin(best, r);
            preds.retain(|&p| prev_d[p] <= limit);
        }
        joiner.begin(&slots[i - 1], &active[i - 1], &preds, prev_d);
        let answered = joiner.best_all(
            i - 1,
            &slots[i - 1],
            &active[i - 1],
            &preds,
            prev_d,
            &slots[i],
            &active[i],
            &mut found,
            &mut stats,
        );
        // The first failing node in order, as a node-by-node search would report it: an
        // overflow before the joiner's first error comes first.
        let failed = answered.as_ref().err().map_or(active[i].len(), |(e, _)| *e);
        let mut di = Vec::with_capacity(active[i].len());
        let mut bi = Vec::with_capacity(active[i].len());
        let mut pi = Vec::with_capacity(active[i].len());
        for (&j, &(best, best_p, best_phi)) in active[i][..failed].iter().zip(&found) {
            let total = best + slots[i][j].theta;
            if !total.is_finite() {
                return Err(SelectionError::CostOverflow { slot: i, value: total });
            }
            di.push(total);
            bi.push(best_p);
            pi.push(best_phi);
        }
        if let Err((_, error)) = answered {
            return Err(error);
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

/// Any [`ConcatenationCost`], pair by pair, predecessors in ascending `D` with Lemma 3's exit.
struct PairJoiner<'c, C: ?Sized> {
    cost: &'c C,
    range: Option<f64>,
    /// `preds` sorted by (D, position) when pruning, else as given.
    order: Vec<usize>,
    phi_min: f64,
    phi_max: f64,
}

impl<C: ConcatenationCost + ?Sized> Joiner for PairJoiner<'_, C> {
    fn begin(&mut self, _prev: &[Node<'_>], _prev_active: &[usize], preds: &[usize], prev_d: &[f64]) {
        self.order.clear();
        self.order.extend_from_slice(preds);
        if self.range.is_some() {
            self.order.sort_unstable_by(|&a, &b| prev_d[a].total_cmp(&prev_d[b]).then(a.cmp(&b)));
        }
    }

    fn best(
        &mut self,
        slot: usize,
        prev: &[Node<'_>],
        prev_active: &[usize],
        _preds: &[usize],
        prev_d: &[f64],
        to: &Node<'_>,
        j: usize,
        stats: &mut SearchStats,
    ) -> Result<(f64, usize, f64), SelectionError> {
        let (mut best, mut best_p, mut best_phi) = (f64::INFINITY, usize::MAX, 0.0);
        for &p in &self.order {
            if let Some(r) = self.range
                && self.phi_max.is_finite()
                && prev_d[p] + (self.phi_max - r) > best + margin(best, r)
            {
                // Lemma 3.
                break;
            }
            let k = prev_active[p];
            let phi = self.cost.cost(prev[k].join, to.join);
            stats.evaluations += 1;
            if !phi.is_finite() {
                return Err(SelectionError::NonFiniteConcatenation { slot, from: k, to: j, value: phi });
            }
            self.phi_min = self.phi_min.min(phi);
            self.phi_max = self.phi_max.max(phi);
            if let Some(r) = self.range
                && self.phi_max - self.phi_min > r + margin(0.0, r)
            {
                return Err(SelectionError::RangeExceeded {
                    range: r,
                    min: self.phi_min,
                    max: self.phi_max,
                    slot,
                });
            }
            let value = prev_d[p] + phi;
            // `p` indexes the previous active list, which is ascending in candidate index.
            if value < best || (value == best && p < best_p) {
                (best, best_p, best_phi) = (value, p, phi);
            }
        }
        Ok((best, best_p, best_phi))
    }
}

/// Coefficients in the bulk kernel's head (see [`shortest_path_negative_cosine`]).
const HEAD: usize = 8;

/// The bulk kernel of [`shortest_path_negative_cosine`]. Buffers are reused across slots.
#[derive(Default, Clone)]
pub(crate) struct CosineJoiner {
    dim: usize,
    head: usize,
    /// `head × n`, coefficient-major: the predecessors' first coefficients.
    head_t: Vec<f64>,
    /// Per predecessor: `D`, `√(a·a)` with the dot product of [`NegativeCosine`], its reciprocal
    /// (0 for a zero tangent), and the norm of the tail beyond the head (0 likewise).
    d: Vec<f64>,
    norm: Vec<f64>,
    inv_norm: Vec<f64>,
    tail: Vec<f64>,
    /// Per predecessor, for the current node: the dot product over the head, then the bound.
    dot: Vec<f64>,
    bound: Vec<f64>,
}

/// One chunk's answers of [`CosineJoiner::best_all`]: the answers in order, the evaluations,
/// and the chunk's first failure (its position among all the nodes, its error).
type ChunkAnswers = (Vec<(f64, usize, f64)>, usize, Option<(usize, SelectionError)>);

/// One chunk of [`CosineJoiner::best_all`], run with the widest SIMD the CPU has (`pulp`, detected
/// at run time): the same operations in the same order, so the same bits on every CPU.
struct Chunk<'a, 'n> {
    joiner: &'a CosineJoiner,
    slot: usize,
    prev: &'a [Node<'n>],
    prev_active: &'a [usize],
    preds: &'a [usize],
    prev_d: &'a [f64],
    to: &'a [Node<'n>],
    part: &'a [usize],
    /// The position of `part[0]` among all the nodes.
    first: usize,
}

impl pulp::WithSimd for Chunk<'_, '_> {
    type Output = ChunkAnswers;
    #[inline(always)]
    fn with_simd<S: pulp::Simd>(self, _simd: S) -> ChunkAnswers {
        let mut joiner = self.joiner.clone();
        let mut local = SearchStats::default();
        let mut answers = Vec::with_capacity(self.part.len());
        for (e, &j) in self.part.iter().enumerate() {
            let (prev, active, preds, d) = (self.prev, self.prev_active, self.preds, self.prev_d);
            match joiner.best_inline(self.slot, prev, active, preds, d, &self.to[j], j, &mut local) {
                Ok(a) => answers.push(a),
                Err(err) => return (answers, local.evaluations, Some((self.first + e, err))),
            }
        }
        (answers, local.evaluations, None)
    }
}

/// Predecessor–node pairs in a slot below which [`CosineJoiner::best_all`] stays on the calling
/// thread (splitting costs more than it saves).
const PARALLEL_PAIRS: usize = 1 << 15;

impl Joiner for CosineJoiner {
    /// Each node's answer depends only on [`Joiner::begin`]'s state, so large slots are split
    /// into one chunk per thread, each with its own copy of the scratch buffers; the answers
    /// (and the evaluation count) are the same bits as node by node.
    fn best_all(
        &mut self,
        slot: usize,
        prev: &[Node<'_>],
        prev_active: &[usize],
        preds: &[usize],
        prev_d: &[f64],
        to: &[Node<'_>],
        nodes: &[usize],
        out: &mut Vec<(f64, usize, f64)>,
        stats: &mut SearchStats,
    ) -> Result<(), (usize, SelectionError)> {
        use rayon::prelude::*;
        let threads = rayon::current_num_threads();
        let parallel = threads >= 2 && preds.len() * nodes.len() >= PARALLEL_PAIRS;
        // One chunk per thread, or all the nodes in one chunk on the calling thread.
        let chunk = if parallel { nodes.len().div_ceil(threads) } else { nodes.len().max(1) };
        // The loop runs with the widest SIMD the CPU has (`pulp`, detected at run time): the
        // same operations in the same order, so the same bits on every CPU.
        let answer = |(c, part): (usize, &[usize])| -> ChunkAnswers {
            pulp::Arch::new().dispatch(Chunk {
                joiner: self,
                slot,
                prev,
                prev_active,
                preds,
                prev_d,
                to,
                part,
                first: c * chunk,
            })
        };
        let parts: Vec<ChunkAnswers> = if parallel {
            nodes.par_chunks(chunk).enumerate().map(answer).collect()
        } else {
            nodes.chunks(chunk).enumerate().map(answer).collect()
        };
        out.clear();
        for (answers, evaluations, failed) in parts {
            out.extend(answers);
            stats.evaluations += evaluations;
            if let Some(failed) = failed {
                return Err(failed);
            }
        }
        Ok(())
    }

    fn begin(&mut self, prev: &[Node<'_>], prev_active: &[usize], preds: &[usize], prev_d: &[f64]) {
        struct Begin<'a, 'n> {
            joiner: &'a mut CosineJoiner,
            prev: &'a [Node<'n>],
            prev_active: &'a [usize],
            preds: &'a [usize],
            prev_d: &'a [f64],
        }
        impl pulp::WithSimd for Begin<'_, '_> {
            type Output = ();
            #[inline(always)]
            fn with_simd<S: pulp::Simd>(self, _simd: S) {
                self.joiner.begin_inline(self.prev, self.prev_active, self.preds, self.prev_d);
            }
        }
        pulp::Arch::new().dispatch(Begin { joiner: self, prev, prev_active, preds, prev_d });
    }

    #[inline(always)]
    fn best(
        &mut self,
        slot: usize,
        prev: &[Node<'_>],
        prev_active: &[usize],
        preds: &[usize],
        prev_d: &[f64],
        to: &Node<'_>,
        j: usize,
        stats: &mut SearchStats,
    ) -> Result<(f64, usize, f64), SelectionError> {
        self.best_inline(slot, prev, prev_active, preds, prev_d, to, j, stats)
    }
}

impl CosineJoiner {
    #[inline(always)]
    fn begin_inline(&mut self, prev: &[Node<'_>], prev_active: &[usize], preds: &[usize], prev_d: &[f64]) {
        let n = preds.len();
        self.dim = prev[prev_active[preds[0]]].join.tangent.len();
        self.head = HEAD.min(self.dim);
        self.head_t.clear();
        self.head_t.resize(self.head * n, 0.0);
        for v in [&mut self.d, &mut self.norm, &mut self.inv_norm, &mut self.tail] {
            v.clear();
        }
        for (q, &p) in preds.iter().enumerate() {
            let a = prev[prev_active[p]].join.tangent;
            assert_eq!(a.len(), self.dim, "tangents of different dimension");
            for (c, &x) in a[..self.head].iter().enumerate() {
                self.head_t[c * n + q] = x;
            }
            let aa = dot(a, a);
            let tail2: f64 = a[self.head..].iter().map(|x| x * x).sum();
            let zero = aa == 0.0;
            self.d.push(prev_d[p]);
            self.norm.push(aa.sqrt());
            self.inv_norm.push(if zero { 0.0 } else { 1.0 / aa.sqrt() });
            self.tail.push(if zero { 0.0 } else { tail2.sqrt() });
        }
        self.dot.resize(n, 0.0);
        self.bound.resize(n, 0.0);
    }

    /// [`Joiner::best`], inlined into the SIMD-dispatched loop of [`Joiner::best_all`].
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    fn best_inline(
        &mut self,
        slot: usize,
        prev: &[Node<'_>],
        prev_active: &[usize],
        preds: &[usize],
        _prev_d: &[f64],
        to: &Node<'_>,
        j: usize,
        stats: &mut SearchStats,
    ) -> Result<(f64, usize, f64), SelectionError> {
        let n = preds.len();
        let b = to.join.tangent;
        assert_eq!(b.len(), self.dim, "tangents of different dimension");
        let bb = dot(b, b);
        let d = &self.d[..n];
        if bb == 0.0 {
            // φ = −0 for every predecessor: the lowest D wins, ties to the lowest position.
            let mut q_best = 0;
            for q in 1..n {
                if d[q] + -0.0 < d[q_best] + -0.0 {
                    q_best = q;
                }
            }
            return Ok((d[q_best] + -0.0, preds[q_best], -0.0));
        }
        let norm_b = bb.sqrt();
        let inv_b = 1.0 / norm_b;
        let tail_b = b[self.head..].iter().map(|y| y * y).sum::<f64>().sqrt();
        // Head dot products, vectorised across predecessors, each summed left to right.
        let head = &mut self.dot[..n];
        head.fill(0.0);
        for (c, &y) in b[..self.head].iter().enumerate() {
            for (o, &x) in head.iter_mut().zip(&self.head_t[c * n..(c + 1) * n]) {
                *o += x * y;
            }
        }
        // Lower bounds of D[k] + φ(k, j) (a zero tangent gets D exactly, a NaN one NaN, which is
        // never pruned, so its error surfaces). The smallest is evaluated first.
        let bound = &mut self.bound[..n];
        let per_pred = d.iter().zip(head.iter()).zip(self.tail.iter().zip(&self.inv_norm));
        for (o, ((&dq, &hq), (&tq, &iq))) in bound.iter_mut().zip(per_pred) {
            *o = dq - (hq + tq * tail_b) * (iq * inv_b);
        }
        let mut first = 0;
        for q in 1..n {
            if bound[q] < bound[first] {
                first = q;
            }
        }
        let (norm, inv_norm) = (&self.norm, &self.inv_norm);
        let mut exact = |q: usize| -> Result<f64, SelectionError> {
            stats.evaluations += 1;
            let phi = if inv_norm[q] == 0.0 && norm[q] == 0.0 {
                -0.0
            } else {
                let a = prev[prev_active[preds[q]]].join.tangent;
                -clamp_cos(dot(a, b) / (norm[q] * norm_b))
            };
            if phi.is_finite() {
                Ok(phi)
            } else {
                let k = prev_active[preds[q]];
                Err(SelectionError::NonFiniteConcatenation { slot, from: k, to: j, value: phi })
            }
        };
        let phi = exact(first)?;
        let (mut best, mut best_q, mut best_phi) = (d[first] + phi, first, phi);
        let mut limit = best + margin(best, 2.0);
        for q in 0..n {
            if q == first || bound[q] > limit {
                continue;
            }
            let phi = exact(q)?;
            let value = d[q] + phi;
            if value < best || (value == best && q < best_q) {
                (best, best_q, best_phi) = (value, q, phi);
                limit = best + margin(best, 2.0);
            }
        }
        Ok((best, preds[best_q], best_phi))
    }
}

/// The candidates of one slot that the search considers, ascending: after the cap (the `K`
/// lowest by (θ, index)) and, with a range, Lemma 2's θ pruning.
pub(crate) fn keep(nodes: &[Node<'_>], cap: Option<NonZeroUsize>, range: Option<f64>) -> Vec<usize> {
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
