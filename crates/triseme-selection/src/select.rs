//! Selection end to end: target triphones → candidate lists → lattice → optimal path.

use std::borrow::Cow;

use serde::{Deserialize, Serialize};
use triseme_core::{Alignment, ConcatenationCost, Phoneme, SubstitutionRule, Triphone, UnitSelector};

use crate::candidates::candidates_within;
use crate::lattice::{Node, SearchOptions, SearchStats, shortest_path, shortest_path_negative_cosine};
use crate::{Candidate, CandidateOptions, CostTable, SelectionError, TriphoneDb};

/// Options of a [`Selector`].
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct SelectOptions {
    /// How the lattice is searched (pruning, cap).
    pub search: SearchOptions,
    /// The fallback ladder's costs.
    pub candidates: CandidateOptions,
}

/// The choice made for one target.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SelectedSlot {
    /// The target triphone.
    pub target: Triphone,
    /// The chosen candidate (its θ and tier included).
    pub candidate: Candidate,
    /// Its index in the slot's candidate list (see [`Selector::candidates`]).
    pub index: usize,
    /// Length of the slot's candidate list as searched (after the exact θ window when pruning).
    pub listed: usize,
}

/// The optimal selection for a target sequence, with its cost breakdown.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Selection {
    /// One choice per target, in order.
    pub slots: Vec<SelectedSlot>,
    /// φ of each join: `phi[i]` is between slots `i` and `i + 1`.
    pub phi: Vec<f64>,
    /// `Σ θ + Σ φ`, accumulated slot by slot.
    pub total: f64,
    /// Search counters.
    pub stats: SearchStats,
}

/// Picks the optimal candidate sequence for target triphones from a database, under a
/// substitution rule and a concatenation cost: the paper's [`crate::NegativeCosine`] by default
/// (searched with the bulk kernel of [`shortest_path_negative_cosine`]), any other
/// [`ConcatenationCost`] through [`Selector::with_cost`].
///
/// Cheap to create from a prebuilt [`CostTable`] ([`Selector::with_table`]); the facade keeps one
/// table per (model, rule) and makes a selector per synthesis.
#[derive(Clone)]
pub struct Selector<'a> {
    db: &'a TriphoneDb,
    rule: &'a dyn SubstitutionRule,
    table: Cow<'a, CostTable>,
    /// `None`: [`crate::NegativeCosine`] through its bulk kernel.
    cost: Option<&'a dyn ConcatenationCost>,
    options: SelectOptions,
}

impl std::fmt::Debug for Selector<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Selector")
            .field("entries", &self.db.len())
            .field("range", &self.cost.map_or(Some(2.0), |c| c.range()))
            .field("options", &self.options)
            .finish_non_exhaustive()
    }
}

impl<'a> Selector<'a> {
    /// A selector with the paper's cost that builds its own cost table for `rule` (one rule
    /// call per pair of inventory phoneme and database phoneme).
    pub fn new(db: &'a TriphoneDb, rule: &'a dyn SubstitutionRule) -> Result<Selector<'a>, SelectionError> {
        let table = CostTable::new(db, rule)?;
        Ok(Selector { db, rule, table: Cow::Owned(table), cost: None, options: SelectOptions::default() })
    }

    /// A selector with the paper's cost over a table built by [`CostTable::new`] for `db` and
    /// `rule`.
    pub fn with_table(
        db: &'a TriphoneDb,
        rule: &'a dyn SubstitutionRule,
        table: &'a CostTable,
    ) -> Result<Selector<'a>, SelectionError> {
        table.check(db)?;
        Ok(Selector { db, rule, table: Cow::Borrowed(table), cost: None, options: SelectOptions::default() })
    }

    /// Uses `cost` instead of the default, evaluated pair by pair with [`shortest_path`]
    /// (passing `&NegativeCosine` here gives the same result as the default, more slowly).
    pub fn with_cost(mut self, cost: &'a dyn ConcatenationCost) -> Selector<'a> {
        self.cost = Some(cost);
        self
    }

    /// Replaces the options, validating them.
    pub fn with_options(mut self, options: SelectOptions) -> Result<Selector<'a>, SelectionError> {
        options.candidates.validate()?;
        self.options = options;
        Ok(self)
    }

    /// The options in use.
    pub fn options(&self) -> &SelectOptions {
        &self.options
    }

    /// The full candidate list of `target` (see [`crate::candidates()`]). Never empty.
    pub fn candidates(&self, target: &Triphone) -> Result<Vec<Candidate>, SelectionError> {
        candidates_within(self.db, self.rule, &self.table, target, &self.options.candidates, None)
    }

    /// The candidate list [`Selector::select`] searches for `target`: with pruning, the prefix
    /// of [`Selector::candidates`] within Lemma 2's θ window. For streaming selection with
    /// [`crate::FixedLag`] (which needs the default cost).
    pub fn slot_candidates(&self, target: &Triphone) -> Result<Vec<Candidate>, SelectionError> {
        candidates_within(self.db, self.rule, &self.table, target, &self.options.candidates, self.window())
    }

    /// The lattice nodes of a candidate list.
    pub fn nodes(&self, list: &[Candidate]) -> Vec<Node<'a>> {
        list.iter().map(|c| Node { theta: c.theta, join: self.db.join_point(c.unit) }).collect()
    }

    fn window(&self) -> Option<f64> {
        let range = self.cost.map_or(Some(2.0), |c| c.range());
        match (self.options.search.prune, range) {
            (true, Some(r)) if r.is_finite() && r >= 0.0 => Some(2.0 * r),
            _ => None,
        }
    }

    /// The optimal candidate per target (exact minimum of `Σ θ + Σ φ`). An empty target list
    /// gives an empty selection.
    ///
    /// With pruning on and a cost with a range `r`, each slot's list is cut to the exact θ
    /// window of Lemma 2 ([`crate::lattice`]) before any entry is copied; the list is sorted by
    /// θ, so the cut is a prefix and indices agree with [`Selector::candidates`].
    pub fn select(&self, targets: &[Triphone]) -> Result<Selection, SelectionError> {
        let range = self.cost.map_or(Some(2.0), |c| c.range());
        let window = match (self.options.search.prune, range) {
            (true, Some(r)) if r.is_finite() && r >= 0.0 => Some(2.0 * r),
            _ => None,
        };
        let lists: Vec<Vec<Candidate>> = targets
            .iter()
            .map(|t| candidates_within(self.db, self.rule, &self.table, t, &self.options.candidates, window))
            .collect::<Result<_, _>>()?;
        let slots: Vec<Vec<Node<'_>>> = lists
            .iter()
            .map(|list| {
                list.iter().map(|c| Node { theta: c.theta, join: self.db.join_point(c.unit) }).collect()
            })
            .collect();
        let path = match self.cost {
            None => shortest_path_negative_cosine(&slots, &self.options.search)?,
            Some(cost) => shortest_path(&slots, cost, &self.options.search)?,
        };
        let slots = selected_slots(targets, &lists, &path.choice);
        Ok(Selection { slots, phi: path.phi, total: path.total, stats: path.stats })
    }

    /// [`Selector::select`] with another search: `unit_selector` picks one candidate per slot of
    /// the full candidate lists ([`Selector::candidates`]: no θ window, since a search other
    /// than the exact one may want any candidate), and the selection's φ and total are
    /// evaluated under this selector's cost, accumulated slot by slot as in the lattice search
    /// (`D₀ = θ₀`, `Dᵢ = (Dᵢ₋₁ + φ) + θᵢ`). [`Selection::stats`] stay zero (the search is not
    /// ours to count).
    ///
    /// Errors: the unit selector's own (as [`SelectionError::UnitSelector`]), a choice that does
    /// not fit the lattice ([`SelectionError::InvalidChoice`]), a non-finite φ or total.
    pub fn select_with<U: UnitSelector + ?Sized>(
        &self,
        targets: &[Triphone],
        unit_selector: &U,
    ) -> Result<Selection, SelectionError> {
        let lists: Vec<Vec<Candidate>> =
            targets.iter().map(|t| self.candidates(t)).collect::<Result<_, _>>()?;
        let slots: Vec<Vec<Node<'_>>> = lists.iter().map(|list| self.nodes(list)).collect();
        crate::lattice::validate(&slots)?;
        let default_cost = crate::NegativeCosine;
        let cost: &dyn ConcatenationCost = self.cost.unwrap_or(&default_cost);
        let choice = unit_selector
            .select(&slots, cost)
            .map_err(|e| SelectionError::UnitSelector { message: e.to_string() })?;
        let invalid = |slot: usize| SelectionError::InvalidChoice {
            slot,
            choice: choice.get(slot).copied().unwrap_or(usize::MAX),
            candidates: slots.get(slot).map_or(0, Vec::len),
            slots: slots.len(),
            chosen: choice.len(),
        };
        if choice.len() != slots.len() {
            return Err(invalid(choice.len().min(slots.len())));
        }
        if let Some(slot) = (0..slots.len()).find(|&i| choice[i] >= slots[i].len()) {
            return Err(invalid(slot));
        }
        let mut phi = Vec::with_capacity(slots.len().saturating_sub(1));
        let mut total = 0.0;
        for (i, &j) in choice.iter().enumerate() {
            if i > 0 {
                let from = choice[i - 1];
                let value = cost.cost(slots[i - 1][from].join, slots[i][j].join);
                if !value.is_finite() {
                    return Err(SelectionError::NonFiniteConcatenation { slot: i - 1, from, to: j, value });
                }
                phi.push(value);
                total += value;
            }
            total += slots[i][j].theta;
            if !total.is_finite() {
                return Err(SelectionError::CostOverflow { slot: i, value: total });
            }
        }
        let slots = selected_slots(targets, &lists, &choice);
        Ok(Selection { slots, phi, total, stats: SearchStats::default() })
    }

    /// [`Selector::select`] for the target triphones of an alignment's phones
    /// ([`Triphone::sequence`]: `SIL` beyond the ends).
    pub fn select_alignment(&self, alignment: &Alignment) -> Result<Selection, SelectionError> {
        let phones: Vec<Phoneme> = alignment.segments().iter().map(|s| s.phoneme).collect();
        self.select(&Triphone::sequence(&phones))
    }
}

/// The chosen candidate of each slot: `choice[i]` indexes `lists[i]`, the candidates of
/// `targets[i]`.
fn selected_slots(targets: &[Triphone], lists: &[Vec<Candidate>], choice: &[usize]) -> Vec<SelectedSlot> {
    targets
        .iter()
        .zip(lists)
        .zip(choice)
        .map(|((&target, list), &index)| SelectedSlot {
            target,
            candidate: list[index],
            index,
            listed: list.len(),
        })
        .collect()
}
