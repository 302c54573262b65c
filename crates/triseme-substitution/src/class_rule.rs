//! Fixed viseme classes (as Video Rewrite substitutes within a class) and exact match only.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};
use triseme_core::{Phoneme, SubstitutionRule};

use crate::SubstitutionError;

/// Substitution within fixed viseme classes, as *Video Rewrite* does: a candidate may stand in
/// for the desired phoneme when both are in the same class, at one fixed cost.
///
/// | case | cost |
/// |---|---|
/// | `A == B` (SIL for SIL included) | `0` |
/// | `A ≠ B`, same class | [`within_class_cost`](Self::within_class_cost), default `1` |
/// | different classes, or either in no class | `None` |
///
/// The default cost 1 is the smallest real cost of the quartet rule (one digit), so this rule's
/// costs sit on the same scale as the paper's and a substituted centre costs `1² = 1` in a
/// triphone. The classes are plain phoneme lists (the facade passes the MPEG-4 viseme classes);
/// a phoneme in no class only matches itself.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "VisemeClassRuleParts")]
pub struct VisemeClassRule {
    classes: Vec<Vec<Phoneme>>,
    within_class_cost: f64,
    #[serde(skip_serializing)]
    class_of: BTreeMap<Phoneme, usize>,
}

/// The serialised form of a [`VisemeClassRule`], validated on the way in.
#[derive(Deserialize)]
struct VisemeClassRuleParts {
    classes: Vec<Vec<Phoneme>>,
    within_class_cost: f64,
}

impl TryFrom<VisemeClassRuleParts> for VisemeClassRule {
    type Error = SubstitutionError;
    fn try_from(parts: VisemeClassRuleParts) -> Result<Self, Self::Error> {
        VisemeClassRule::new(parts.classes)?.with_within_class_cost(parts.within_class_cost)
    }
}

impl VisemeClassRule {
    /// Default cost of substituting a different phoneme of the same class.
    pub const DEFAULT_WITHIN_CLASS_COST: f64 = 1.0;

    /// The rule for these classes. A phoneme listed twice in one class is kept once; a phoneme
    /// listed in two different classes is an error. Empty classes are kept (they match nothing),
    /// so class indices stay those of the input.
    pub fn new(classes: Vec<Vec<Phoneme>>) -> Result<VisemeClassRule, SubstitutionError> {
        let mut class_of = BTreeMap::new();
        let mut cleaned = Vec::with_capacity(classes.len());
        for (index, class) in classes.into_iter().enumerate() {
            let mut members = Vec::with_capacity(class.len());
            for phoneme in class {
                match class_of.insert(phoneme, index) {
                    Some(first) if first != index => {
                        return Err(SubstitutionError::AmbiguousClass { phoneme, first, second: index });
                    }
                    Some(_) => {}
                    None => members.push(phoneme),
                }
            }
            cleaned.push(members);
        }
        Ok(VisemeClassRule { classes: cleaned, within_class_cost: Self::DEFAULT_WITHIN_CLASS_COST, class_of })
    }

    /// Sets the cost of a within-class substitution: finite and > 0 (0 would make a substitute
    /// as good as an exact match).
    pub fn with_within_class_cost(mut self, cost: f64) -> Result<VisemeClassRule, SubstitutionError> {
        if !(cost.is_finite() && cost > 0.0) {
            return Err(SubstitutionError::InvalidParameter {
                name: "within_class_cost",
                value: cost,
                expected: "a finite value > 0",
            });
        }
        self.within_class_cost = cost;
        Ok(self)
    }

    /// The classes, duplicates removed, in input order.
    pub fn classes(&self) -> &[Vec<Phoneme>] {
        &self.classes
    }

    /// The cost of a within-class substitution.
    pub fn within_class_cost(&self) -> f64 {
        self.within_class_cost
    }

    /// The 0-based index of the class of `phoneme`, if it is in one.
    pub fn class_of(&self, phoneme: Phoneme) -> Option<usize> {
        self.class_of.get(&phoneme).copied()
    }
}

impl SubstitutionRule for VisemeClassRule {
    fn viseme_cost(&self, desired: Phoneme, candidate: Phoneme) -> Option<f64> {
        if desired == candidate {
            return Some(0.0);
        }
        let class = self.class_of(desired)?;
        (self.class_of(candidate) == Some(class)).then_some(self.within_class_cost)
    }
}

/// No substitution at all: cost 0 for the identical phoneme, anything else is invalid. The
/// baseline that shows what substitution buys.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct ExactMatchRule;

impl SubstitutionRule for ExactMatchRule {
    fn viseme_cost(&self, desired: Phoneme, candidate: Phoneme) -> Option<f64> {
        (desired == candidate).then_some(0.0)
    }
}
