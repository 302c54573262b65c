//! One enum over the crate's rules, for configuration and model bundles.

use serde::{Deserialize, Serialize};
use triseme_core::{Phoneme, SubstitutionRule};

use crate::{ExactMatchRule, PcaDistanceRule, QuartetRule, VisemeClassRule};

/// Any of this crate's rules, chosen at run time (e.g. from a config file) and serialisable into
/// a model bundle. Every variant validates itself again when deserialised.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[non_exhaustive]
pub enum AnyRule {
    /// The paper's quartet inclusion rule.
    Quartet(QuartetRule),
    /// The paper's §7 PCA-distance rule.
    PcaDistance(PcaDistanceRule),
    /// Fixed viseme classes.
    VisemeClass(VisemeClassRule),
    /// Exact match only.
    ExactMatch(ExactMatchRule),
}

impl AnyRule {
    /// A short name for reports: `quartet`, `pca`, `classes` or `exact`, the names the CLI
    /// (`--rule`), the facade's `RuleKind`, the evaluation reports and the docs use. (Before
    /// issue 12 this said `pca-distance`, `viseme-class`, `exact-match`; those names were never
    /// written to a file or accepted as input.)
    pub fn name(&self) -> &'static str {
        match self {
            AnyRule::Quartet(_) => "quartet",
            AnyRule::PcaDistance(_) => "pca",
            AnyRule::VisemeClass(_) => "classes",
            AnyRule::ExactMatch(_) => "exact",
        }
    }
}

impl SubstitutionRule for AnyRule {
    fn viseme_cost(&self, desired: Phoneme, candidate: Phoneme) -> Option<f64> {
        match self {
            AnyRule::Quartet(r) => r.viseme_cost(desired, candidate),
            AnyRule::PcaDistance(r) => r.viseme_cost(desired, candidate),
            AnyRule::VisemeClass(r) => r.viseme_cost(desired, candidate),
            AnyRule::ExactMatch(r) => r.viseme_cost(desired, candidate),
        }
    }
}

impl From<QuartetRule> for AnyRule {
    fn from(rule: QuartetRule) -> Self {
        AnyRule::Quartet(rule)
    }
}

impl From<PcaDistanceRule> for AnyRule {
    fn from(rule: PcaDistanceRule) -> Self {
        AnyRule::PcaDistance(rule)
    }
}

impl From<VisemeClassRule> for AnyRule {
    fn from(rule: VisemeClassRule) -> Self {
        AnyRule::VisemeClass(rule)
    }
}

impl From<ExactMatchRule> for AnyRule {
    fn from(rule: ExactMatchRule) -> Self {
        AnyRule::ExactMatch(rule)
    }
}
