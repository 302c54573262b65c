//! Eq. (1)–(2), the down-weighting of clusters that spread over several axes, and the
//! quantisation to quartets (paper §4, Table 1).

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};
use triseme_core::{Matrix, Phoneme, Quartet, VisemeCoder, VisemeTable};

use crate::VisemeModelError;
use crate::star::StarAxes;

/// How `q_p(i)` is lowered for clusters that spread along several axes.
///
/// The paper: "when a cluster has a large spreading along several axes, we lower their
/// quantization to favor other clusters which spread on lesser axes". It gives no formula.
/// We measure "how many axes" by the participation ratio of the four spreads,
/// `PR_p = (Σᵢ q_p(i))² / Σᵢ q_p(i)²` — 1 when the cluster spreads on one axis only, 4 when it
/// spreads equally on all four — and divide every `q_p(i)` by `PR_p^exponent`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub enum Weighting {
    /// No down-weighting: eq. (2) as written.
    None,
    /// Divide by the participation ratio raised to `exponent` (default 1).
    ParticipationRatio {
        /// Strength of the down-weighting; 0 is the same as `None`.
        exponent: f64,
    },
}

impl Default for Weighting {
    fn default() -> Self {
        Weighting::ParticipationRatio { exponent: 1.0 }
    }
}

/// The spread of one phoneme's viseme cluster along the star's axes (the paper's Fig. 6).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct AxisSpread {
    /// Number of viseme samples `N`.
    pub samples: usize,
    /// Samples projected onto each axis, `n_i`.
    pub per_axis: [usize; 4],
    /// Eq. (1): mean squared position of the samples on each axis, `d_{X_i}` (0 where `n_i = 0`).
    pub mean_square: [f64; 4],
    /// Eq. (2): `q_p(i) = n_i / N · d_{X_i}`.
    pub q: [f64; 4],
    /// The participation ratio of `q` (1..=4).
    pub participation: f64,
    /// `q` after down-weighting, before the global normalisation.
    pub weighted: [f64; 4],
    /// The quantised digits.
    pub quartet: Quartet,
}

/// A full coding: the table and everything behind it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Coding {
    /// Phoneme → quartet.
    pub table: VisemeTable,
    /// Per phoneme, the spreads behind its quartet.
    pub spreads: BTreeMap<Phoneme, AxisSpread>,
    /// The global factor that maps the largest weighted spread to `Q`.
    pub scale: f64,
    /// The axis permutation that was applied (`order[k]` = index of the star's axis used as
    /// digit `k`).
    pub axis_order: [usize; 4],
}

/// How the four axes are ordered into quartet digits ("by taking the segments in a fixed
/// order").
///
/// The paper fixes an order but does not say how. An embedding's axes come out in arbitrary
/// order, so a table learned from one corpus is only comparable digit by digit with another
/// (e.g. the paper's Table 1) once the axes are matched. `MatchReference` chooses, among the
/// 24 permutations, the one whose digits are closest (L1 over the phonemes both tables have)
/// to a reference table; `AsFitted` keeps the star's order (most populated axis first).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum AxisOrder {
    /// Keep the order of [`StarAxes::axes`].
    AsFitted,
    /// Permute to agree best with this table.
    MatchReference(VisemeTable),
}

/// The paper's viseme coder: projects each phoneme's samples onto the star axes and
/// quantises eq. (2) to quartets with `Q = max_digit`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StarCoder {
    /// The fitted star.
    pub star: StarAxes,
    /// Down-weighting of multi-axis clusters.
    pub weighting: Weighting,
    /// The quantisation steps `Q` (the paper uses 6; at most [`Quartet::MAX_DIGIT`]).
    pub max_digit: u8,
    /// Axis order rule.
    pub order: AxisOrder,
    /// Only phonemes with at least this many samples set the normalisation (the largest
    /// weighted spread becomes `Q`); rarer ones are scaled the same way and clamped at `Q`.
    /// The paper normalises by the maximum over all phonemes, which lets a phoneme seen a
    /// dozen times decide every other quartet. When no phoneme has enough samples, all count.
    pub scale_min_samples: usize,
}

impl StarCoder {
    /// A coder with the paper's defaults (`Q = 6`, participation-ratio weighting).
    pub fn new(star: StarAxes, order: AxisOrder) -> StarCoder {
        StarCoder {
            star,
            weighting: Weighting::default(),
            max_digit: Quartet::MAX_DIGIT,
            order,
            scale_min_samples: 30,
        }
    }

    /// Codes every phoneme with at least one sample and returns the spreads behind it.
    pub fn code_detailed(&self, samples: &BTreeMap<Phoneme, Matrix>) -> Result<Coding, VisemeModelError> {
        if self.star.axes.len() != 4 {
            return Err(VisemeModelError::InvalidParameter {
                name: "axes",
                value: format!("{} (a quartet needs 4)", self.star.axes.len()),
            });
        }
        if self.max_digit == 0 || self.max_digit > Quartet::MAX_DIGIT {
            return Err(VisemeModelError::InvalidParameter {
                name: "max_digit",
                value: self.max_digit.to_string(),
            });
        }
        let dim = self.star.centre.len();
        let mut raw: BTreeMap<Phoneme, ([usize; 4], [f64; 4], usize)> = BTreeMap::new();
        for (&phoneme, m) in samples {
            if m.rows() == 0 {
                continue;
            }
            if m.cols() != dim {
                return Err(VisemeModelError::DimensionMismatch { phoneme, expected: dim, found: m.cols() });
            }
            let mut count = [0usize; 4];
            let mut sum_sq = [0.0f64; 4];
            for (row, x) in m.iter_rows().enumerate() {
                if x.iter().any(|v| !v.is_finite()) {
                    return Err(VisemeModelError::NonFiniteSample { phoneme, row });
                }
                let p = self.star.project(x);
                count[p.axis] += 1;
                sum_sq[p.axis] += p.position * p.position;
            }
            raw.insert(phoneme, (count, sum_sq, m.rows()));
        }
        if raw.is_empty() {
            return Err(VisemeModelError::NoSamples);
        }

        let mut spreads: BTreeMap<Phoneme, AxisSpread> = BTreeMap::new();
        for (&phoneme, &(per_axis, sum_sq, n)) in &raw {
            let mut mean_square = [0.0; 4];
            let mut q = [0.0; 4];
            for i in 0..4 {
                if per_axis[i] > 0 {
                    mean_square[i] = sum_sq[i] / per_axis[i] as f64; // eq. (1)
                }
                q[i] = sum_sq[i] / n as f64; // eq. (2) = n_i/N · d_{X_i}
            }
            let total: f64 = q.iter().sum();
            let squares: f64 = q.iter().map(|v| v * v).sum();
            let participation = if squares > 0.0 { total * total / squares } else { 1.0 };
            let factor = match self.weighting {
                Weighting::None => 1.0,
                Weighting::ParticipationRatio { exponent } => participation.powf(-exponent),
            };
            let weighted = q.map(|v| v * factor);
            spreads.insert(
                phoneme,
                AxisSpread {
                    samples: n,
                    per_axis,
                    mean_square,
                    q,
                    participation,
                    weighted,
                    quartet: Quartet::PIT,
                },
            );
        }

        let frequent = spreads.values().any(|s| s.samples >= self.scale_min_samples);
        let max = spreads
            .values()
            .filter(|s| !frequent || s.samples >= self.scale_min_samples)
            .flat_map(|s| s.weighted)
            .fold(0.0f64, f64::max);
        if max <= 0.0 || !max.is_finite() {
            return Err(VisemeModelError::NoStar {
                reason: "every viseme sample lies at the centre".to_owned(),
            });
        }
        let scale = f64::from(self.max_digit) / max;
        for s in spreads.values_mut() {
            let digits = s.weighted.map(|v| (v * scale).round().clamp(0.0, f64::from(self.max_digit)) as u8);
            s.quartet = Quartet::new(digits).expect("digits are clamped to 0..=max_digit");
        }

        let axis_order = match &self.order {
            AxisOrder::AsFitted => [0, 1, 2, 3],
            AxisOrder::MatchReference(reference) => best_permutation(&spreads, reference),
        };
        let mut table = VisemeTable::new();
        for (&p, s) in spreads.iter_mut() {
            s.per_axis = axis_order.map(|o| s.per_axis[o]);
            s.mean_square = axis_order.map(|o| s.mean_square[o]);
            s.q = axis_order.map(|o| s.q[o]);
            s.weighted = axis_order.map(|o| s.weighted[o]);
            let d = s.quartet.digits();
            s.quartet = Quartet::new(axis_order.map(|o| d[o])).expect("a permutation of valid digits");
            table.insert(p, s.quartet);
        }
        Ok(Coding { table, spreads, scale, axis_order })
    }
}

impl VisemeCoder for StarCoder {
    type Error = VisemeModelError;
    fn code(&self, samples: &BTreeMap<Phoneme, Matrix>) -> Result<VisemeTable, Self::Error> {
        Ok(self.code_detailed(samples)?.table)
    }
}

/// All 24 orders of four axes, in lexicographic order.
fn permutations() -> Vec<[usize; 4]> {
    let mut out = Vec::with_capacity(24);
    for a in 0..4 {
        for b in 0..4 {
            for c in 0..4 {
                for d in 0..4 {
                    let p = [a, b, c, d];
                    if (0..4).all(|i| p.contains(&i)) {
                        out.push(p);
                    }
                }
            }
        }
    }
    out
}

/// The permutation whose digits are closest (L1) to `reference`; the first in lexicographic
/// order wins ties. Without common phonemes it is the identity.
fn best_permutation(spreads: &BTreeMap<Phoneme, AxisSpread>, reference: &VisemeTable) -> [usize; 4] {
    let mut best = ([0, 1, 2, 3], u32::MAX);
    for perm in permutations() {
        let mut cost = 0u32;
        for (&p, s) in spreads {
            if let Some(r) = reference.get(p) {
                let d = s.quartet.digits();
                let permuted = Quartet::new(perm.map(|o| d[o])).unwrap_or(Quartet::PIT);
                cost += permuted.distance(r);
            }
        }
        if cost < best.1 {
            best = (perm, cost);
        }
    }
    best.0
}
