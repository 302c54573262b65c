//! Fixed-lag decoding of the candidate lattice: the shortest path of [`crate::lattice`], fed one
//! slot at a time, for streaming synthesis.
//!
//! [`FixedLag::push`] extends the forward recursion `D[i][j] = min_k (D[i−1][k] + φ(k, j)) + θ[i][j]`
//! by one slot with exactly the operations, in exactly the order, of
//! [`shortest_path_negative_cosine`](crate::shortest_path_negative_cosine) (the same active
//! lists, Lemma 1, the same bulk kernel), so `D` has the same bits. [`FixedLag::backtrack`]
//! follows the back pointers from the best node of the newest slot (optionally of one more,
//! provisional slot that is not kept), with the same tie rule as the full search: when every
//! slot of an utterance has been pushed, it returns the full search's choice, bit for bit
//! (tested). A streaming caller backtracks whenever it must decide a slot and freezes what it
//! used; [`FixedLag::forget_before`] then drops the state of decided slots, so memory is bounded
//! by the slots still undecided.

use std::collections::VecDeque;
use std::num::NonZeroUsize;

use crate::SelectionError;
use crate::lattice::{CosineJoiner, Joiner, Node, SearchOptions, SearchStats, keep, margin};

/// The forward state of the lattice search over the slots pushed so far (see the module docs).
/// Cloning it forks the search (a streaming synthesis tries a guessed continuation on a copy).
#[derive(Clone)]
pub struct FixedLag<'a> {
    range: Option<f64>,
    cap: Option<NonZeroUsize>,
    /// Global index of the oldest slot still held.
    first: usize,
    /// Per held slot: the active candidates (ascending) and each one's best predecessor
    /// (position in the previous slot's active list; `usize::MAX` for slot 0).
    active: VecDeque<Vec<usize>>,
    back: VecDeque<Vec<usize>>,
    /// The newest slot's nodes and `D` (what the next push extends).
    last_nodes: Vec<Node<'a>>,
    last_d: Vec<f64>,
    joiner: CosineJoiner,
    preds: Vec<usize>,
    stats: SearchStats,
}

impl std::fmt::Debug for FixedLag<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("FixedLag")
            .field("first", &self.first)
            .field("held", &self.active.len())
            .field("stats", &self.stats)
            .finish_non_exhaustive()
    }
}

/// One forward step: the active list, `D` and back pointers of `nodes` after `prev`.
struct Step {
    active: Vec<usize>,
    d: Vec<f64>,
    back: Vec<usize>,
}

impl<'a> FixedLag<'a> {
    /// An empty search with the paper's cost ([`crate::NegativeCosine`]) under `options`.
    pub fn new(options: &SearchOptions) -> FixedLag<'a> {
        FixedLag {
            range: options.prune.then_some(2.0),
            cap: options.max_candidates,
            first: 0,
            active: VecDeque::new(),
            back: VecDeque::new(),
            last_nodes: Vec::new(),
            last_d: Vec::new(),
            joiner: CosineJoiner::default(),
            preds: Vec::new(),
            stats: SearchStats::default(),
        }
    }

    /// Slots pushed so far (global count).
    pub fn len(&self) -> usize {
        self.first + self.active.len()
    }

    /// Whether no slot was pushed.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The oldest slot whose state is still held (see [`FixedLag::forget_before`]).
    pub fn first_held(&self) -> usize {
        self.first
    }

    /// Slots whose state is held now.
    pub fn held(&self) -> usize {
        self.active.len()
    }

    /// Counters so far.
    pub fn stats(&self) -> SearchStats {
        self.stats
    }

    fn step(&mut self, slot: usize, nodes: &[Node<'a>]) -> Result<Step, SelectionError> {
        if nodes.is_empty() {
            return Err(SelectionError::EmptySlot { slot });
        }
        if let Some(candidate) = nodes.iter().position(|c| !c.theta.is_finite()) {
            return Err(SelectionError::NonFiniteTheta { slot, candidate, value: nodes[candidate].theta });
        }
        let active = keep(nodes, self.cap, self.range);
        if self.active.is_empty() {
            let d = active.iter().map(|&j| nodes[j].theta).collect();
            let back = vec![usize::MAX; active.len()];
            return Ok(Step { active, d, back });
        }
        let prev_active = self.active.back().expect("a previous slot");
        let prev_d = &self.last_d;
        self.preds.clear();
        self.preds.extend(0..prev_d.len());
        if let Some(r) = self.range {
            // Lemma 1.
            let best = prev_d.iter().copied().fold(f64::INFINITY, f64::min);
            let limit = best + r + margin(best, r);
            self.preds.retain(|&p| prev_d[p] <= limit);
        }
        self.joiner.begin(&self.last_nodes, prev_active, &self.preds, prev_d);
        let mut d = Vec::with_capacity(active.len());
        let mut back = Vec::with_capacity(active.len());
        for &j in &active {
            let (best, best_p, _phi) = self.joiner.best(
                slot - 1,
                &self.last_nodes,
                prev_active,
                &self.preds,
                prev_d,
                &nodes[j],
                j,
                &mut self.stats,
            )?;
            let total = best + nodes[j].theta;
            if !total.is_finite() {
                return Err(SelectionError::CostOverflow { slot, value: total });
            }
            d.push(total);
            back.push(best_p);
        }
        Ok(Step { active, d, back })
    }

    /// Appends the next slot (its candidates in list order, as [`crate::Selector::select`]
    /// searches them). Errors as the full search's: an empty slot, a non-finite θ or φ, an
    /// overflowing cost.
    pub fn push(&mut self, nodes: Vec<Node<'a>>) -> Result<(), SelectionError> {
        let slot = self.len();
        let step = self.step(slot, &nodes)?;
        self.stats.candidates += nodes.len();
        self.stats.kept += step.active.len();
        self.active.push_back(step.active);
        self.back.push_back(step.back);
        self.last_nodes = nodes;
        self.last_d = step.d;
        Ok(())
    }

    /// The optimal path's candidate indices for the held slots (`first_held()..len()`), followed
    /// by one for `extra` if given: backtracked from the best node (lowest index among the
    /// minimal `D`) of `extra`, or of the newest slot. `extra` is a provisional slot that is not
    /// kept (a caller that does not know the next target yet). Empty when nothing is held.
    pub fn backtrack(&mut self, extra: Option<&[Node<'a>]>) -> Result<Vec<usize>, SelectionError> {
        let held = self.active.len();
        let extra_step = match extra {
            Some(nodes) => Some(self.step(self.len(), nodes)?),
            None => None,
        };
        let (last_d, mut choice_tail) = match &extra_step {
            Some(step) => (&step.d, 1),
            None => (&self.last_d, 0),
        };
        if held + choice_tail == 0 {
            return Ok(Vec::new());
        }
        let mut pos = 0;
        for (p, &v) in last_d.iter().enumerate() {
            if v < last_d[pos] {
                pos = p;
            }
        }
        let mut choice = vec![0usize; held + choice_tail];
        if let Some(step) = &extra_step {
            choice[held] = step.active[pos];
            pos = step.back[pos];
            choice_tail = 0;
        }
        debug_assert_eq!(choice_tail, 0);
        for i in (0..held).rev() {
            choice[i] = self.active[i][pos];
            if i > 0 {
                pos = self.back[i][pos];
            }
        }
        Ok(choice)
    }

    /// Drops the state of the slots before `slot` (decided ones the caller will not backtrack
    /// into again). The newest slot is always kept.
    pub fn forget_before(&mut self, slot: usize) {
        while self.first < slot && self.active.len() > 1 {
            self.active.pop_front();
            self.back.pop_front();
            self.first += 1;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use triseme_core::JoinPoint;

    fn lattice(seed: u64, slots: usize, width: usize, dim: usize) -> (Vec<Vec<f64>>, Vec<Vec<f64>>) {
        // A small deterministic generator (xorshift) so the test needs no dependency.
        let mut s = seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1;
        let mut next = move || {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            (s >> 11) as f64 / (1u64 << 53) as f64
        };
        let thetas = (0..slots).map(|_| (0..width).map(|_| (next() * 5.0).floor() / 2.0).collect()).collect();
        let tangents = (0..slots * width).map(|_| (0..dim).map(|_| next() - 0.5).collect()).collect();
        (thetas, tangents)
    }

    #[test]
    fn pushing_every_slot_gives_the_full_search_s_path() {
        let zeros = vec![0.0; 12];
        for seed in 0..20 {
            let (thetas, tangents) = lattice(seed, 9, 7 + seed as usize % 5, 12);
            let slots: Vec<Vec<Node<'_>>> = thetas
                .iter()
                .enumerate()
                .map(|(i, th)| {
                    th.iter()
                        .enumerate()
                        .map(|(j, &theta)| Node {
                            theta,
                            join: JoinPoint { position: &zeros, tangent: &tangents[i * th.len().max(1) + j] },
                        })
                        .collect()
                })
                .collect();
            for prune in [true, false] {
                let options = SearchOptions { prune, max_candidates: None };
                let full = crate::shortest_path_negative_cosine(&slots, &options).unwrap();
                let mut fl = FixedLag::new(&options);
                for s in &slots {
                    fl.push(s.clone()).unwrap();
                }
                assert_eq!(fl.backtrack(None).unwrap(), full.choice, "seed {seed}, prune {prune}");
                // The last slot given as provisional gives the same path too.
                let mut fl = FixedLag::new(&options);
                for s in &slots[..slots.len() - 1] {
                    fl.push(s.clone()).unwrap();
                }
                assert_eq!(fl.backtrack(Some(&slots[slots.len() - 1])).unwrap(), full.choice);
                // ... and forgetting decided slots keeps the tail of the path.
                fl.forget_before(4);
                assert_eq!(fl.first_held(), 4);
                assert_eq!(fl.backtrack(Some(&slots[slots.len() - 1])).unwrap(), full.choice[4..]);
            }
        }
    }

    #[test]
    fn an_empty_slot_is_an_error_naming_it() {
        let mut fl = FixedLag::new(&SearchOptions::default());
        assert!(fl.backtrack(None).unwrap().is_empty());
        assert!(matches!(fl.push(Vec::new()), Err(SelectionError::EmptySlot { slot: 0 })));
    }
}
