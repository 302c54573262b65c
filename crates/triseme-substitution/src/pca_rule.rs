//! The paper's comparison rule (§7): Euclidean distance between the mean shapes of clusters.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};
use triseme_core::{Phoneme, SubstitutionRule};
use triseme_util::stats::median;

use crate::{QuartetRule, SubstitutionError};

/// The PCA-based similarity rule of the paper's §7: every phoneme has a mean shape (e.g. the
/// PCA coefficients of its cluster's average frame), and the cost of showing `B` for `A` is the
/// Euclidean distance between their means, times a [`scale`](Self::scale). Unlike the quartet
/// rule it "allows substitutions between any cluster with varying costs": every pair of
/// phonemes with means is valid, in both directions.
///
/// | case | cost |
/// |---|---|
/// | `A == B` | `0` |
/// | both have means, `A ≠ B` | `max(scale · ‖mean(A) − mean(B)‖, min_cost)` |
/// | either has no mean, `A ≠ B` | `None` |
///
/// **Normalisation.** Raw distances are in the units of the shape space, while selection adds a
/// concatenation cost in `[−1, 1]` and the quartet rule's costs are digit counts. So the scale
/// matters. [`normalised_to`](Self::normalised_to) (what the facade uses) picks the scale that
/// makes the *median pairwise cost* of this rule equal the median of the quartet rule's
/// [unrestricted cost](QuartetRule::unrestricted_cost) `Σ |aᵢ − bᵢ|`, both taken over the
/// unordered pairs of different phonemes that have a mean and a quartet. Both medians are over
/// all pairs because this rule accepts all pairs; the median, not the mean, so that one outlying
/// cluster (W, with its `6` digit) does not set the scale. A user scale is
/// [`with_scale`](Self::with_scale); the default is 1 (raw distances).
///
/// **Floor.** Two different phonemes never cost less than [`min_cost`](Self::min_cost)
/// (default [`PcaDistanceRule::DEFAULT_MIN_COST`]), so that a cost of 0 still means an exact
/// match when two means coincide. It only matters for means closer than the floor.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "PcaDistanceRuleParts")]
pub struct PcaDistanceRule {
    means: BTreeMap<Phoneme, Vec<f64>>,
    scale: f64,
    min_cost: f64,
    /// Largest unscaled pairwise distance (checked finite), to check scaled costs stay finite.
    #[serde(skip_serializing)]
    max_distance: f64,
}

/// The serialised form of a [`PcaDistanceRule`], validated on the way in.
#[derive(Deserialize)]
struct PcaDistanceRuleParts {
    means: BTreeMap<Phoneme, Vec<f64>>,
    scale: f64,
    min_cost: f64,
}

impl TryFrom<PcaDistanceRuleParts> for PcaDistanceRule {
    type Error = SubstitutionError;
    fn try_from(parts: PcaDistanceRuleParts) -> Result<Self, Self::Error> {
        PcaDistanceRule::new(parts.means)?.with_scale(parts.scale)?.with_min_cost(parts.min_cost)
    }
}

impl PcaDistanceRule {
    /// Default floor of the cost between two different phonemes.
    pub const DEFAULT_MIN_COST: f64 = 1e-6;

    /// The rule for these mean shapes, with scale 1. Every mean must be non-empty, finite and
    /// as long as the others; the pairwise distances must fit in an `f64`. An empty map is
    /// allowed (the rule then only accepts exact matches).
    pub fn new(means: BTreeMap<Phoneme, Vec<f64>>) -> Result<PcaDistanceRule, SubstitutionError> {
        let mut reference: Option<(Phoneme, usize)> = None;
        for (&phoneme, mean) in &means {
            if mean.is_empty() {
                return Err(SubstitutionError::EmptyMean { phoneme });
            }
            if let Some(index) = mean.iter().position(|v| !v.is_finite()) {
                return Err(SubstitutionError::NonFiniteMean { phoneme, index, value: mean[index] });
            }
            match reference {
                None => reference = Some((phoneme, mean.len())),
                Some((r, expected)) if mean.len() != expected => {
                    return Err(SubstitutionError::MeanDimension {
                        phoneme,
                        found: mean.len(),
                        reference: r,
                        expected,
                    });
                }
                Some(_) => {}
            }
        }
        let mut max_distance = 0.0f64;
        let entries: Vec<(&Phoneme, &Vec<f64>)> = means.iter().collect();
        for (i, &(&a, ma)) in entries.iter().enumerate() {
            for &(&b, mb) in &entries[i + 1..] {
                let d = euclidean(ma, mb);
                if !d.is_finite() {
                    return Err(SubstitutionError::CostOverflow { a, b, value: d });
                }
                max_distance = max_distance.max(d);
            }
        }
        Ok(PcaDistanceRule { means, scale: 1.0, min_cost: Self::DEFAULT_MIN_COST, max_distance })
    }

    /// Sets the factor applied to every distance: finite and > 0, and small enough that the
    /// largest scaled distance stays finite.
    pub fn with_scale(mut self, scale: f64) -> Result<PcaDistanceRule, SubstitutionError> {
        if !(scale.is_finite() && scale > 0.0) {
            return Err(SubstitutionError::InvalidParameter {
                name: "scale",
                value: scale,
                expected: "a finite value > 0",
            });
        }
        if !(scale * self.max_distance).is_finite() {
            let (a, b) = self.farthest_pair();
            return Err(SubstitutionError::CostOverflow { a, b, value: scale * self.max_distance });
        }
        self.scale = scale;
        Ok(self)
    }

    /// Sets the floor of the cost between two different phonemes: finite and > 0.
    pub fn with_min_cost(mut self, min_cost: f64) -> Result<PcaDistanceRule, SubstitutionError> {
        if !(min_cost.is_finite() && min_cost > 0.0) {
            return Err(SubstitutionError::InvalidParameter {
                name: "min_cost",
                value: min_cost,
                expected: "a finite value > 0",
            });
        }
        self.min_cost = min_cost;
        Ok(self)
    }

    /// Sets the scale so that the median pairwise cost of this rule equals the median
    /// [unrestricted cost](QuartetRule::unrestricted_cost) of `quartets`, both over the
    /// unordered pairs of different phonemes that have a mean here and a quartet there.
    ///
    /// Fails when fewer than 2 phonemes are common to both, or when either median is 0.
    pub fn normalised_to(self, quartets: &QuartetRule) -> Result<PcaDistanceRule, SubstitutionError> {
        let common: Vec<Phoneme> =
            self.means.keys().copied().filter(|&p| quartets.quartet(p).is_some()).collect();
        if common.len() < 2 {
            return Err(SubstitutionError::TooFewCommonPhonemes { found: common.len() });
        }
        let mut distances = Vec::new();
        let mut quartet_costs = Vec::new();
        for (i, &a) in common.iter().enumerate() {
            for &b in &common[i + 1..] {
                distances.push(self.distance(a, b).expect("both phonemes have means"));
                quartet_costs.push(quartets.unrestricted_cost(a, b).expect("both phonemes have quartets"));
            }
        }
        // No common phoneme pair has no median: refused below like a zero one.
        let median_distance = median(&mut distances).unwrap_or(0.0);
        if median_distance <= 0.0 {
            return Err(SubstitutionError::DegenerateNormalisation {
                which: "mean-shape distance",
                phonemes: common.len(),
            });
        }
        let median_quartet = median(&mut quartet_costs).unwrap_or(0.0);
        if median_quartet <= 0.0 {
            return Err(SubstitutionError::DegenerateNormalisation {
                which: "quartet distance",
                phonemes: common.len(),
            });
        }
        let scale = median_quartet / median_distance;
        self.with_scale(scale)
    }

    /// The mean shapes.
    pub fn means(&self) -> &BTreeMap<Phoneme, Vec<f64>> {
        &self.means
    }

    /// The factor applied to every distance.
    pub fn scale(&self) -> f64 {
        self.scale
    }

    /// The floor of the cost between two different phonemes.
    pub fn min_cost(&self) -> f64 {
        self.min_cost
    }

    /// The unscaled Euclidean distance between the means of `a` and `b`, if both have one.
    pub fn distance(&self, a: Phoneme, b: Phoneme) -> Option<f64> {
        Some(euclidean(self.means.get(&a)?, self.means.get(&b)?))
    }

    fn farthest_pair(&self) -> (Phoneme, Phoneme) {
        let keys: Vec<Phoneme> = self.means.keys().copied().collect();
        let mut best = (Phoneme::PIT, Phoneme::PIT, -1.0);
        for (i, &a) in keys.iter().enumerate() {
            for &b in &keys[i + 1..] {
                let d = self.distance(a, b).unwrap_or(0.0);
                if d > best.2 {
                    best = (a, b, d);
                }
            }
        }
        (best.0, best.1)
    }
}

impl SubstitutionRule for PcaDistanceRule {
    fn viseme_cost(&self, desired: Phoneme, candidate: Phoneme) -> Option<f64> {
        if desired == candidate {
            return Some(0.0);
        }
        let d = self.distance(desired, candidate)?;
        Some((self.scale * d).max(self.min_cost))
    }
}

/// Euclidean distance, computed without intermediate overflow for large finite inputs: the
/// halved differences are scaled by their largest magnitude before squaring.
fn euclidean(a: &[f64], b: &[f64]) -> f64 {
    assert_eq!(a.len(), b.len(), "means were checked to have equal lengths");
    let half: Vec<f64> = a.iter().zip(b).map(|(&x, &y)| x / 2.0 - y / 2.0).collect();
    let m = half.iter().fold(0.0f64, |m, d| m.max(d.abs()));
    if m == 0.0 {
        return 0.0;
    }
    let sum: f64 = half.iter().map(|d| (d / m) * (d / m)).sum();
    2.0 * m * sum.sqrt()
}
