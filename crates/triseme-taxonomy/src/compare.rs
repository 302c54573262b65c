//! Comparing a learned viseme table with a reference one (normally the paper's Table 1): per
//! phoneme, how far the quartets are apart; per Table 2 group, whether the learned table gives
//! the same inclusion annotation and closeness flag ("per-group agreement").

use serde::{Deserialize, Serialize};
use triseme_core::{Phoneme, Quartet, VisemeTable};

use crate::{Inclusion, Table2, Taxonomy, paper_taxonomies};

/// How close two quartets are, digit by digit.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
pub enum DigitAgreement {
    /// All four digits equal.
    Equal,
    /// Not equal, but no digit differs by more than one (one quantisation step per axis).
    OffByOne,
    /// Some digit differs by two or more.
    More,
}

impl DigitAgreement {
    /// Classifies a pair of quartets.
    pub fn of(a: Quartet, b: Quartet) -> DigitAgreement {
        let max = a.digits().iter().zip(b.digits()).map(|(&x, y)| x.abs_diff(y)).max().unwrap_or(0);
        match max {
            0 => DigitAgreement::Equal,
            1 => DigitAgreement::OffByOne,
            _ => DigitAgreement::More,
        }
    }
}

/// One phoneme present in both tables.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct PhonemeAgreement {
    /// The phoneme.
    pub phoneme: Phoneme,
    /// Its quartet in the learned table.
    pub learned: Quartet,
    /// Its quartet in the reference table.
    pub reference: Quartet,
    /// L1 distance of the two quartets.
    pub distance: u32,
    /// Digit-wise classification.
    pub agreement: DigitAgreement,
}

/// One row of Table 2, annotated from both tables.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct GroupAgreement {
    /// The row's members.
    pub members: Vec<Phoneme>,
    /// Inclusion annotation from the learned table.
    pub learned_inclusion: Option<Inclusion>,
    /// Inclusion annotation from the reference table.
    pub reference_inclusion: Option<Inclusion>,
    /// Closeness flag from the learned table.
    pub learned_close: Option<bool>,
    /// Closeness flag from the reference table.
    pub reference_close: Option<bool>,
}

impl GroupAgreement {
    /// Both tables give the same inclusion annotation (or both none).
    pub fn same_inclusion(&self) -> bool {
        self.learned_inclusion == self.reference_inclusion
    }

    /// Both tables give the same closeness flag (or both "not applicable").
    pub fn same_close(&self) -> bool {
        self.learned_close == self.reference_close
    }

    /// Both of the above.
    pub fn agrees(&self) -> bool {
        self.same_inclusion() && self.same_close()
    }
}

/// The result of [`compare`].
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct Comparison {
    /// Phonemes present in both tables, in phoneme order.
    pub phonemes: Vec<PhonemeAgreement>,
    /// Phonemes only the learned table has.
    pub only_learned: Vec<Phoneme>,
    /// Phonemes only the reference table has (e.g. those a corpus never contains).
    pub only_reference: Vec<Phoneme>,
    /// Table 2's rows, in Table 2 order.
    pub groups: Vec<GroupAgreement>,
}

impl Comparison {
    /// How many common phonemes have the given agreement.
    pub fn count(&self, agreement: DigitAgreement) -> usize {
        self.phonemes.iter().filter(|p| p.agreement == agreement).count()
    }

    /// How many Table 2 rows agree on both annotations.
    pub fn groups_agreeing(&self) -> usize {
        self.groups.iter().filter(|g| g.agrees()).count()
    }
}

/// Compares `learned` with `reference` over the paper's taxonomies ([`paper_taxonomies`]).
pub fn compare(learned: &VisemeTable, reference: &VisemeTable) -> Comparison {
    compare_with(learned, reference, &paper_taxonomies())
}

/// Compares `learned` with `reference`, with Table 2 built over `taxonomies`. A group's
/// annotations use the members each table has (see [`Table2::build`]).
pub fn compare_with(learned: &VisemeTable, reference: &VisemeTable, taxonomies: &[Taxonomy]) -> Comparison {
    let phonemes = learned
        .iter()
        .filter_map(|(phoneme, l)| {
            reference.get(phoneme).map(|r| PhonemeAgreement {
                phoneme,
                learned: l,
                reference: r,
                distance: l.distance(r),
                agreement: DigitAgreement::of(l, r),
            })
        })
        .collect();
    let only_learned = learned.iter().map(|(p, _)| p).filter(|&p| reference.get(p).is_none()).collect();
    let only_reference = reference.iter().map(|(p, _)| p).filter(|&p| learned.get(p).is_none()).collect();
    let l2 = Table2::build(learned, taxonomies);
    let r2 = Table2::build(reference, taxonomies);
    let groups = l2
        .rows
        .into_iter()
        .zip(r2.rows)
        .map(|(l, r)| {
            debug_assert_eq!(l.members, r.members, "same taxonomies give the same layout");
            GroupAgreement {
                members: l.members,
                learned_inclusion: l.inclusion,
                reference_inclusion: r.inclusion,
                learned_close: l.close,
                reference_close: r.close,
            }
        })
        .collect();
    Comparison { phonemes, only_learned, only_reference, groups }
}

/// How well a table's quartets separate a taxonomy's groups: the mean quartet distance
/// between members of the same group and between members of different groups (over the
/// phonemes the table has). A table that "sees visemes" has `within < between`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Separation {
    /// Mean L1 quartet distance over pairs in the same group.
    pub within: f64,
    /// Number of within-group pairs.
    pub within_pairs: usize,
    /// Mean L1 quartet distance over pairs in different groups.
    pub between: f64,
    /// Number of between-group pairs.
    pub between_pairs: usize,
}

/// The [`Separation`] of `groups` under `table` (NaN means where a kind of pair is absent).
pub fn group_separation(table: &VisemeTable, groups: &[crate::VisemeGroup]) -> Separation {
    let present: Vec<Vec<triseme_core::Quartet>> =
        groups.iter().map(|g| g.members.iter().filter_map(|&p| table.get(p)).collect()).collect();
    let (mut within, mut wn, mut between, mut bn) = (0.0, 0usize, 0.0, 0usize);
    for (i, g) in present.iter().enumerate() {
        for a in 0..g.len() {
            for b in a + 1..g.len() {
                within += f64::from(g[a].distance(g[b]));
                wn += 1;
            }
        }
        for h in &present[i + 1..] {
            for x in g {
                for y in h {
                    between += f64::from(x.distance(*y));
                    bn += 1;
                }
            }
        }
    }
    let mean = |s: f64, n: usize| if n == 0 { f64::NAN } else { s / n as f64 };
    Separation { within: mean(within, wn), within_pairs: wn, between: mean(between, bn), between_pairs: bn }
}
