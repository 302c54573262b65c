//! The paper's rule (§5): inclusion of quartets, cost = sum of digit differences.

use serde::{Deserialize, Serialize};
use triseme_core::{Phoneme, Quartet, SubstitutionRule, VisemeTable};

use crate::SubstitutionError;

/// The paper's substitution rule, built from a phoneme → quartet [`VisemeTable`].
///
/// A candidate viseme `B` may stand in for the desired viseme `A` when `B ⊂ A` (every digit of
/// `B` is ≤ the same digit of `A`: `B` spreads less, so its samples are plausible instances of
/// `A`, "but not vice versa"). The cost is the sum of the digit differences `Σ (aᵢ − bᵢ)`.
///
/// Costs, for a desired `A` and a candidate `B`:
///
/// | case | cost |
/// |---|---|
/// | `A == B` (same phoneme) | `0` |
/// | different phonemes, same quartet (`P` and `B` are both `2113`) | [`same_quartet_cost`](Self::same_quartet_cost), default `0.1` |
/// | `quartet(B) ⊊ quartet(A)` | `Σ (aᵢ − bᵢ)`, an integer ≥ 1 |
/// | `quartet(B) ⊄ quartet(A)` | `None` (not a valid substitute) |
/// | `A` or `B` missing from the table, `A ≠ B` | `None` |
///
/// **Tie-breaker.** The paper's cost for two different phonemes sharing a quartet is 0. We
/// charge [`QuartetRule::DEFAULT_SAME_QUARTET_COST`] instead, so that a triphone costs 0
/// *exactly* when it is the desired triphone, phoneme for phoneme; the value is below any real
/// digit difference (1), so the paper's ordering of candidates is unchanged. Setting it to 0
/// restores the paper's costs exactly.
///
/// **Missing phonemes.** A phoneme without a quartet only matches itself, as desired and as
/// candidate. The facade fills the table (learned quartet, else the paper's Table 1 quartet of
/// its [`Phoneme::table1_proxy`], else PIT) before building the rule, so in a built model every
/// phoneme has a quartet; this rule does not invent one.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "QuartetRuleParts")]
pub struct QuartetRule {
    table: VisemeTable,
    same_quartet_cost: f64,
}

/// The serialised form of a [`QuartetRule`], validated on the way in.
#[derive(Deserialize)]
struct QuartetRuleParts {
    table: VisemeTable,
    same_quartet_cost: f64,
}

impl TryFrom<QuartetRuleParts> for QuartetRule {
    type Error = SubstitutionError;
    fn try_from(parts: QuartetRuleParts) -> Result<Self, Self::Error> {
        QuartetRule::new(parts.table).with_same_quartet_cost(parts.same_quartet_cost)
    }
}

impl QuartetRule {
    /// Default cost of substituting a different phoneme with the same quartet: below any real
    /// digit difference, above 0.
    pub const DEFAULT_SAME_QUARTET_COST: f64 = 0.1;

    /// The rule for `table`, with the default tie-breaker.
    pub fn new(table: VisemeTable) -> QuartetRule {
        QuartetRule { table, same_quartet_cost: Self::DEFAULT_SAME_QUARTET_COST }
    }

    /// Sets the cost of substituting a different phoneme with the same quartet. It must be
    /// finite and in `[0, 1)`: below the smallest real digit difference, so that it never
    /// reorders the paper's candidates. `0` gives the paper's costs exactly (and then two
    /// different triphones can both cost 0).
    pub fn with_same_quartet_cost(mut self, cost: f64) -> Result<QuartetRule, SubstitutionError> {
        if !(cost.is_finite() && (0.0..1.0).contains(&cost)) {
            return Err(SubstitutionError::InvalidParameter {
                name: "same_quartet_cost",
                value: cost,
                expected: "a finite value in [0, 1)",
            });
        }
        self.same_quartet_cost = cost;
        Ok(self)
    }

    /// The table the rule was built from.
    pub fn table(&self) -> &VisemeTable {
        &self.table
    }

    /// The tie-breaking cost between different phonemes that share a quartet.
    pub fn same_quartet_cost(&self) -> f64 {
        self.same_quartet_cost
    }

    /// The quartet of `phoneme`, if the table has one.
    pub fn quartet(&self, phoneme: Phoneme) -> Option<Quartet> {
        self.table.get(phoneme)
    }

    /// The cost this rule would charge between `a` and `b` if inclusion were not required:
    /// the quartet distance `Σ |aᵢ − bᵢ|`, with the tie-breaker for different phonemes that
    /// share a quartet. Symmetric; `None` when either phoneme has no quartet and `a ≠ b`. Used
    /// to put other rules' costs on this rule's scale.
    pub fn unrestricted_cost(&self, a: Phoneme, b: Phoneme) -> Option<f64> {
        if a == b {
            return Some(0.0);
        }
        let (qa, qb) = (self.table.get(a)?, self.table.get(b)?);
        Some(self.digit_cost(qa.distance(qb)))
    }

    fn digit_cost(&self, distance: u32) -> f64 {
        if distance == 0 { self.same_quartet_cost } else { f64::from(distance) }
    }
}

impl SubstitutionRule for QuartetRule {
    fn viseme_cost(&self, desired: Phoneme, candidate: Phoneme) -> Option<f64> {
        if desired == candidate {
            return Some(0.0);
        }
        let (a, b) = (self.table.get(desired)?, self.table.get(candidate)?);
        b.is_included_in(a).then(|| self.digit_cost(a.distance(b)))
    }
}
