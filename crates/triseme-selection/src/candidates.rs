//! Candidate lists: the database entries that may stand in for a target triphone under a
//! substitution rule, each with its substitution cost θ, found through the index.

use serde::{Deserialize, Serialize};
use triseme_core::{Phoneme, SubstitutionRule, Triphone};

use crate::index::TripleRun;
use crate::lattice::margin;
use crate::{EntryId, SelectionError, TriphoneDb};

/// What a candidate shows: a recorded triphone occurrence, or the neutral face.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
pub enum Unit {
    /// A database entry.
    Entry(EntryId),
    /// The neutral face (the paper: "if we reach PIT without having found a fitting quartet,
    /// the neutral face will be used"). The animation stage renders it as the mean face (all
    /// coefficients 0); its join point has a zero tangent.
    Neutral,
}

/// How a candidate was found: the fallback ladder, from best to last resort.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
pub enum Tier {
    /// All three visemes are valid substitutes under the rule; θ is the rule's triphone cost.
    Rule,
    /// No triphone of the database is valid; the centre is, the context is relaxed: θ is the
    /// centre's cost squared plus, per context position, the rule's cost where it accepts the
    /// context and [`CandidateOptions::context_penalty`] where it does not.
    RelaxedContext,
    /// The rule accepts no centre phoneme of the database: the neutral face, with θ =
    /// [`CandidateOptions::neutral_theta`].
    Neutral,
}

/// One candidate of a lattice slot.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Candidate {
    /// What it shows.
    pub unit: Unit,
    /// Its substitution cost θ for the target.
    pub theta: f64,
    /// Which rung of the fallback ladder it comes from. All candidates of one list share it.
    pub tier: Tier,
}

/// Parameters of the fallback ladder.
///
/// A list holds candidates of a single [`Tier`], so these values shift every θ of a fallback
/// slot by the same amount within the slot's choice; they never change which path is chosen,
/// only the θ reported for it (and how context mismatches compare with each other, for
/// [`Tier::RelaxedContext`]).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct CandidateOptions {
    /// Cost of a context phoneme the rule rejects, in a [`Tier::RelaxedContext`] candidate.
    pub context_penalty: f64,
    /// θ of the [`Tier::Neutral`] candidate.
    pub neutral_theta: f64,
}

impl CandidateOptions {
    /// Default [`CandidateOptions::context_penalty`]: 10, above any single-digit quartet
    /// difference a context usually costs, so one rejected context costs more than most valid
    /// ones.
    pub const DEFAULT_CONTEXT_PENALTY: f64 = 10.0;
    /// Default [`CandidateOptions::neutral_theta`]: 100, above a relaxed candidate with both
    /// contexts rejected and a centre cost up to 8.
    pub const DEFAULT_NEUTRAL_THETA: f64 = 100.0;

    /// Checks that both values are finite and ≥ 0.
    pub fn validate(&self) -> Result<(), SelectionError> {
        for (name, value) in
            [("context_penalty", self.context_penalty), ("neutral_theta", self.neutral_theta)]
        {
            if !(value.is_finite() && value >= 0.0) {
                return Err(SelectionError::InvalidParameter {
                    name,
                    value,
                    expected: "a finite number >= 0",
                });
            }
        }
        Ok(())
    }
}

impl Default for CandidateOptions {
    fn default() -> Self {
        CandidateOptions {
            context_penalty: Self::DEFAULT_CONTEXT_PENALTY,
            neutral_theta: Self::DEFAULT_NEUTRAL_THETA,
        }
    }
}

/// A rule's viseme costs precomputed for one database: for every phoneme of the inventory
/// as the desired viseme, and every phoneme the database has (in any position) as the
/// candidate, `rule.viseme_cost(desired, candidate)`. Build it once per (database, rule) pair
/// and reuse it for every synthesis; it validates every cost once (finite, ≥ 0).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CostTable {
    columns: Vec<Phoneme>,
    /// `Phoneme::ALL.len() × columns.len()`, row = desired.
    costs: Vec<Option<f64>>,
}

fn row_of(p: Phoneme) -> usize {
    Phoneme::ALL.iter().position(|&q| q == p).expect("Phoneme::ALL lists every phoneme")
}

impl CostTable {
    /// Evaluates `rule` on every (inventory phoneme, database phoneme) pair.
    pub fn new(db: &TriphoneDb, rule: &dyn SubstitutionRule) -> Result<CostTable, SelectionError> {
        let columns = db.index().phonemes().to_vec();
        let mut costs = Vec::with_capacity(Phoneme::ALL.len() * columns.len());
        for &desired in Phoneme::ALL {
            for &candidate in &columns {
                let c = rule.viseme_cost(desired, candidate);
                if let Some(value) = c
                    && !(value.is_finite() && value >= 0.0)
                {
                    return Err(SelectionError::InvalidRuleCost { desired, candidate, value });
                }
                costs.push(c);
            }
        }
        Ok(CostTable { columns, costs })
    }

    /// The database phonemes the table covers (its columns).
    pub fn phonemes(&self) -> &[Phoneme] {
        &self.columns
    }

    /// The rule's cost of `candidate` for `desired`; `None` when the rule rejects it or
    /// `candidate` is not a phoneme of the database.
    pub fn cost(&self, desired: Phoneme, candidate: Phoneme) -> Option<f64> {
        let col = self.columns.binary_search(&candidate).ok()?;
        self.costs[row_of(desired) * self.columns.len() + col]
    }

    fn at(&self, row: usize, col: u16) -> Option<f64> {
        self.costs[row * self.columns.len() + usize::from(col)]
    }

    pub(crate) fn check(&self, db: &TriphoneDb) -> Result<(), SelectionError> {
        if self.columns != db.index().phonemes()
            || self.costs.len() != Phoneme::ALL.len() * self.columns.len()
        {
            return Err(SelectionError::CostTableMismatch {
                table: self.columns.len(),
                database: db.index().phonemes().len(),
            });
        }
        Ok(())
    }
}

/// The candidates for `target` under `rule`, cheapest first: ordered by θ, ties by triphone
/// (core's `Triphone` order) then by entry id. Never empty.
///
/// The fallback ladder ([`Tier`]): every entry whose three phonemes the rule accepts, with θ =
/// `rule.triphone_cost(target, entry)`; if there is none, every entry whose centre the rule
/// accepts, with relaxed context; if there is none either, the single neutral candidate.
///
/// Found through the index: for each centre phoneme the table accepts, the distinct triphones
/// with that centre are checked (three table look-ups, one `triphone_cost` call per valid
/// distinct triphone) and their runs of entries are copied out; no entry is looked at unless
/// it is a candidate. `table` must have been built for `db` (and for `rule`, which is not
/// checked).
pub fn candidates(
    db: &TriphoneDb,
    rule: &dyn SubstitutionRule,
    table: &CostTable,
    target: &Triphone,
    options: &CandidateOptions,
) -> Result<Vec<Candidate>, SelectionError> {
    candidates_within(db, rule, table, target, options, None)
}

/// Like [`candidates`], keeping only those with `θ <= θ_min + window` (the lattice search's
/// exact θ pruning, applied before any entry is copied).
pub(crate) fn candidates_within(
    db: &TriphoneDb,
    rule: &dyn SubstitutionRule,
    table: &CostTable,
    target: &Triphone,
    options: &CandidateOptions,
    window: Option<f64>,
) -> Result<Vec<Candidate>, SelectionError> {
    table.check(db)?;
    options.validate()?;
    let index = db.index();
    let rows = [row_of(target.prev), row_of(target.centre), row_of(target.next)];
    let mut found: Vec<(f64, &TripleRun)> = Vec::new();
    let mut tier = Tier::Rule;
    for c in index.centre_runs() {
        let runs = index.triple_runs(c);
        if table.at(rows[1], runs[0].slots[1]).is_none() {
            continue;
        }
        for run in runs {
            if table.at(rows[0], run.slots[0]).is_none() || table.at(rows[2], run.slots[2]).is_none() {
                continue;
            }
            let Some(theta) = rule.triphone_cost(target, &run.triphone) else { continue };
            if !(theta.is_finite() && theta >= 0.0) {
                return Err(SelectionError::InvalidTriphoneCost {
                    desired: target.to_string(),
                    candidate: run.triphone.to_string(),
                    value: theta,
                });
            }
            found.push((theta, run));
        }
    }
    if found.is_empty() {
        tier = Tier::RelaxedContext;
        let context = |row: usize, slot: u16| table.at(row, slot).unwrap_or(options.context_penalty);
        for c in index.centre_runs() {
            let runs = index.triple_runs(c);
            let Some(centre) = table.at(rows[1], runs[0].slots[1]) else { continue };
            for run in runs {
                let theta = context(rows[0], run.slots[0]) + centre * centre + context(rows[2], run.slots[2]);
                found.push((theta, run));
            }
        }
    }
    if found.is_empty() {
        return Ok(vec![Candidate {
            unit: Unit::Neutral,
            theta: options.neutral_theta,
            tier: Tier::Neutral,
        }]);
    }
    if let Some(window) = window {
        let min = found.iter().map(|f| f.0).fold(f64::INFINITY, f64::min);
        // The same bound as the search's own θ pruning, so both keep the same prefix.
        let limit = min + window + margin(min, window);
        found.retain(|f| f.0 <= limit);
    }
    found.sort_unstable_by(|a, b| a.0.total_cmp(&b.0).then(a.1.triphone.cmp(&b.1.triphone)));
    let total: usize = found.iter().map(|f| (f.1.end - f.1.start) as usize).sum();
    let mut out = Vec::with_capacity(total);
    for (theta, run) in found {
        out.extend(index.run(run.start, run.end).iter().map(|&id| Candidate {
            unit: Unit::Entry(id),
            theta,
            tier,
        }));
    }
    Ok(out)
}
