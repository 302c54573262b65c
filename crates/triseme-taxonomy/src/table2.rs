//! The paper's Table 2: taxonomies side by side, each row annotated from a viseme table.
//!
//! # Row order
//!
//! Walk the first taxonomy's groups in order. Each becomes a row, shared by every group of the
//! other taxonomies with the same members. After each row, emit (taxonomy by taxonomy, group by
//! group) every not yet emitted group of the other taxonomies whose members *that the first
//! taxonomy has* are all covered by the rows emitted so far; it too shares its row with the
//! not yet emitted groups of later taxonomies with the same members. Groups with no member in
//! the first taxonomy come last. For the paper's three taxonomies this yields the paper's 15
//! rows in the paper's order.
//!
//! # Annotations (see [`matches_closely`], [`inclusion`], [`matches_no_other`])
//!
//! * **Close** (the paper's bold face): every pair of members lies within one quantisation
//!   step, L1 quartet distance ≤ 1. Not applicable to singletons.
//! * **Inclusion**: when the group does not match closely and one member's quartet includes
//!   (digit-wise ≥) every other member's and differs from at least one: `others ⊂ top`.
//! * **`**`**: a singleton whose quartet is included in no other phoneme's quartet of the whole
//!   viseme table "has a specific distribution that matches no other viseme".
//! * Members missing from the viseme table show `----`; the annotations use the members that
//!   are present, and the row carries a [`Note::Missing`].

use std::collections::BTreeSet;
use std::fmt;

use serde::{Deserialize, Serialize};
use triseme_core::{Phoneme, Quartet, VisemeTable};

use crate::{Taxonomy, VisemeGroup};

/// `others ⊂ top`: every quartet of `included` is digit-wise ≤ the quartet of `top`.
#[derive(Debug, Clone, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub struct Inclusion {
    /// The included members, in member order (at least one).
    pub included: Vec<Phoneme>,
    /// The member whose quartet includes all the others.
    pub top: Phoneme,
}

impl fmt::Display for Inclusion {
    /// `CH + SH ⊂ JH`.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for (i, p) in self.included.iter().enumerate() {
            if i > 0 {
                f.write_str(" + ")?;
            }
            f.write_str(p.symbol())?;
        }
        write!(f, " ⊂ {}", self.top)
    }
}

/// A remark on one row of Table 2.
#[derive(Debug, Clone, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[non_exhaustive]
pub enum Note {
    /// The paper's `**`: a singleton whose quartet is included in no other phoneme's quartet.
    MatchesNoOther,
    /// Members that have no quartet in the viseme table (shown as `----`).
    Missing(Vec<Phoneme>),
}

/// One row of Table 2.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct Table2Row {
    /// Per taxonomy (in column order), its group on this row, or `None` (`-` in the paper).
    pub groups: Vec<Option<VisemeGroup>>,
    /// The row's members, in the order of the first group on the row.
    pub members: Vec<Phoneme>,
    /// The members' quartets in member order; `None` for a phoneme missing from the table.
    pub quartets: Vec<Option<Quartet>>,
    /// The inclusion annotation (see the module docs).
    pub inclusion: Option<Inclusion>,
    /// Whether the quartets match closely; `None` when fewer than two members have a quartet.
    pub close: Option<bool>,
    /// Remarks: the `**` note, missing phonemes.
    pub notes: Vec<Note>,
}

impl Table2Row {
    /// True when the row carries the paper's `**` note.
    pub fn matches_no_other(&self) -> bool {
        self.notes.contains(&Note::MatchesNoOther)
    }

    /// Members missing from the viseme table.
    pub fn missing(&self) -> &[Phoneme] {
        self.notes
            .iter()
            .find_map(|n| match n {
                Note::Missing(m) => Some(m.as_slice()),
                _ => None,
            })
            .unwrap_or(&[])
    }
}

/// A taxonomy's column: its header and its citation.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct Column {
    /// Taxonomy id.
    pub id: String,
    /// Column header.
    pub name: String,
    /// Citation.
    pub citation: String,
}

/// The paper's Table 2, built from a viseme table and a list of taxonomies.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct Table2 {
    /// One column per taxonomy, in the given order.
    pub columns: Vec<Column>,
    /// The rows, in the order described in the module docs.
    pub rows: Vec<Table2Row>,
}

impl Table2 {
    /// Builds the table: row merging and order as in the module docs, every row annotated
    /// from `table`. Never fails: phonemes missing from `table` are reported in the rows.
    pub fn build(table: &VisemeTable, taxonomies: &[Taxonomy]) -> Table2 {
        let columns = taxonomies
            .iter()
            .map(|t| Column { id: t.id.clone(), name: t.name.clone(), citation: t.citation.clone() })
            .collect();
        let rows = layout(taxonomies).into_iter().map(|slots| annotate(table, taxonomies, &slots)).collect();
        Table2 { columns, rows }
    }

    /// Every phoneme of the rows that is missing from the viseme table, in row order.
    pub fn missing(&self) -> Vec<Phoneme> {
        let mut out: Vec<Phoneme> = Vec::new();
        for p in self.rows.iter().flat_map(|r| r.missing()) {
            if !out.contains(p) {
                out.push(*p);
            }
        }
        out
    }
}

/// Rows as `(taxonomy index → group index)` slots, in the paper's order.
fn layout(taxonomies: &[Taxonomy]) -> Vec<Vec<Option<usize>>> {
    let Some(first) = taxonomies.first() else { return Vec::new() };
    let first_phonemes = first.phonemes();
    let mut emitted: Vec<Vec<bool>> = taxonomies.iter().map(|t| vec![false; t.groups.len()]).collect();
    let mut covered: BTreeSet<Phoneme> = BTreeSet::new();
    let mut rows = Vec::new();

    // A row holding group `g` of taxonomy `t` and the identical not yet emitted groups of the
    // taxonomies after `t`.
    let make_row = |t: usize, g: usize, emitted: &mut Vec<Vec<bool>>| {
        let mut slots = vec![None; taxonomies.len()];
        slots[t] = Some(g);
        emitted[t][g] = true;
        let group = &taxonomies[t].groups[g];
        for (u, other) in taxonomies.iter().enumerate().skip(t + 1) {
            if let Some(h) =
                other.groups.iter().enumerate().position(|(h, o)| !emitted[u][h] && o.same_members(group))
            {
                slots[u] = Some(h);
                emitted[u][h] = true;
            }
        }
        slots
    };

    for g in 0..first.groups.len() {
        rows.push(make_row(0, g, &mut emitted));
        covered.extend(first.groups[g].members.iter().copied());
        for t in 1..taxonomies.len() {
            for h in 0..taxonomies[t].groups.len() {
                if emitted[t][h] {
                    continue;
                }
                let shared: Vec<&Phoneme> =
                    taxonomies[t].groups[h].members.iter().filter(|p| first_phonemes.contains(p)).collect();
                if !shared.is_empty() && shared.iter().all(|p| covered.contains(p)) {
                    rows.push(make_row(t, h, &mut emitted));
                }
            }
        }
    }
    // Groups that share no phoneme with the first taxonomy.
    for t in 1..taxonomies.len() {
        for h in 0..taxonomies[t].groups.len() {
            if !emitted[t][h] {
                rows.push(make_row(t, h, &mut emitted));
            }
        }
    }
    rows
}

fn annotate(table: &VisemeTable, taxonomies: &[Taxonomy], slots: &[Option<usize>]) -> Table2Row {
    let groups: Vec<Option<VisemeGroup>> =
        slots.iter().zip(taxonomies).map(|(slot, t)| slot.map(|g| t.groups[g].clone())).collect();
    let members = groups.iter().flatten().next().map(|g| g.members.clone()).unwrap_or_default();
    let quartets: Vec<Option<Quartet>> = members.iter().map(|&p| table.get(p)).collect();
    let present: Vec<(Phoneme, Quartet)> =
        members.iter().zip(&quartets).filter_map(|(&p, q)| q.map(|q| (p, q))).collect();
    let present_quartets: Vec<Quartet> = present.iter().map(|&(_, q)| q).collect();
    let close = matches_closely(&present_quartets);
    let inclusion = if close == Some(true) { None } else { inclusion(&present) };
    let mut notes = Vec::new();
    if let [only] = members.as_slice()
        && matches_no_other(table, *only)
    {
        notes.push(Note::MatchesNoOther);
    }
    let missing: Vec<Phoneme> =
        members.iter().zip(&quartets).filter(|(_, q)| q.is_none()).map(|(&p, _)| p).collect();
    if !missing.is_empty() {
        notes.push(Note::Missing(missing));
    }
    Table2Row { groups, members, quartets, inclusion, close, notes }
}

/// The paper's "matches closely" (bold face in Table 2): every pair of quartets is within one
/// quantisation step, `Quartet::distance ≤ 1`. `None` for fewer than two quartets.
pub fn matches_closely(quartets: &[Quartet]) -> Option<bool> {
    if quartets.len() < 2 {
        return None;
    }
    Some(quartets.iter().enumerate().all(|(i, a)| quartets[i + 1..].iter().all(|b| a.distance(*b) <= 1)))
}

/// The inclusion annotation of a group: the first member (in member order) whose quartet
/// includes every other member's quartet and differs from at least one of them, with the other
/// members as `included`. `None` when no member qualifies (or fewer than two members).
///
/// [`Table2::build`] only annotates groups that do not match closely.
pub fn inclusion(members: &[(Phoneme, Quartet)]) -> Option<Inclusion> {
    members.iter().enumerate().find_map(|(i, &(top, tq))| {
        let others = || members.iter().enumerate().filter(move |&(j, _)| j != i).map(|(_, m)| *m);
        let includes_all = others().all(|(_, q)| q.is_included_in(tq));
        let differs = others().any(|(_, q)| q != tq);
        (includes_all && differs).then(|| Inclusion { included: others().map(|(p, _)| p).collect(), top })
    })
}

/// The paper's `**`: `phoneme` has a quartet and it is included in no other phoneme's quartet
/// of `table` (an identical quartet counts as included). False when `phoneme` is missing.
pub fn matches_no_other(table: &VisemeTable, phoneme: Phoneme) -> bool {
    let Some(q) = table.get(phoneme) else { return false };
    table.iter().all(|(p, other)| p == phoneme || !q.is_included_in(other))
}
