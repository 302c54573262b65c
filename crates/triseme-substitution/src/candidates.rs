//! Candidate lists: the valid substitutes for a desired phoneme or triphone, cheapest first.

use std::collections::BTreeSet;

use serde::{Deserialize, Serialize};
use triseme_core::{Phoneme, SubstitutionRule, Triphone};

/// A valid substitute phoneme and what it costs.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Candidate {
    /// The phoneme that would be shown.
    pub phoneme: Phoneme,
    /// Its viseme substitution cost for the desired phoneme (0 for the desired phoneme itself).
    pub cost: f64,
}

/// A valid substitute triphone and what it costs.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct TriphoneCandidate {
    /// The triphone that would be shown.
    pub triphone: Triphone,
    /// Its triphone substitution cost (prev + centre² + next).
    pub cost: f64,
}

/// The phonemes of `available` that `rule` accepts in place of `desired`, sorted by cost, ties
/// by phoneme order; each phoneme appears once however often it is in `available`. Costs are
/// ordered with [`f64::total_cmp`], so the order is total and deterministic for any rule.
pub fn viseme_candidates<R, I>(rule: &R, desired: Phoneme, available: I) -> Vec<Candidate>
where
    R: SubstitutionRule + ?Sized,
    I: IntoIterator<Item = Phoneme>,
{
    let distinct: BTreeSet<Phoneme> = available.into_iter().collect();
    let mut out: Vec<Candidate> = distinct
        .into_iter()
        .filter_map(|phoneme| rule.viseme_cost(desired, phoneme).map(|cost| Candidate { phoneme, cost }))
        .collect();
    out.sort_by(|x, y| x.cost.total_cmp(&y.cost).then(x.phoneme.cmp(&y.phoneme)));
    out
}

/// The triphones of `available` that `rule` accepts in place of `desired`
/// ([`SubstitutionRule::triphone_cost`]), sorted by cost, ties by triphone order; each triphone
/// appears once.
pub fn triphone_candidates<R, I>(rule: &R, desired: &Triphone, available: I) -> Vec<TriphoneCandidate>
where
    R: SubstitutionRule + ?Sized,
    I: IntoIterator<Item = Triphone>,
{
    let distinct: BTreeSet<Triphone> = available.into_iter().collect();
    let mut out: Vec<TriphoneCandidate> = distinct
        .into_iter()
        .filter_map(|triphone| {
            rule.triphone_cost(desired, &triphone).map(|cost| TriphoneCandidate { triphone, cost })
        })
        .collect();
    out.sort_by(|x, y| x.cost.total_cmp(&y.cost).then(x.triphone.cmp(&y.triphone)));
    out
}
