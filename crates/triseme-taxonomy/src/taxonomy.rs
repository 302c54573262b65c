//! Viseme taxonomies from the literature: named lists of viseme groups.

use std::collections::BTreeSet;
use std::fmt;

use serde::{Deserialize, Serialize};
use triseme_core::Phoneme;

/// One viseme class of a taxonomy: phonemes that look alike on the lips.
#[derive(Debug, Clone, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub struct VisemeGroup {
    /// The members, in the order the source lists them (Table 2 prints quartets in this order).
    pub members: Vec<Phoneme>,
    /// The paper's `*`: the grouping depends on the vowel context and can be further divided.
    pub context_dependent: bool,
}

impl VisemeGroup {
    /// A group with the given members.
    pub fn new(members: Vec<Phoneme>, context_dependent: bool) -> VisemeGroup {
        VisemeGroup { members, context_dependent }
    }

    /// True when both groups have the same members, in any order (flags are not compared).
    pub fn same_members(&self, other: &VisemeGroup) -> bool {
        self.member_set() == other.member_set()
    }

    /// The members as a set.
    pub fn member_set(&self) -> BTreeSet<Phoneme> {
        self.members.iter().copied().collect()
    }

    /// True for a group of one phoneme.
    pub fn is_singleton(&self) -> bool {
        self.members.len() == 1
    }
}

impl fmt::Display for VisemeGroup {
    /// The paper's notation: `/P,B,M/`, with a trailing `*` when context dependent.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("/")?;
        for (i, p) in self.members.iter().enumerate() {
            if i > 0 {
                f.write_str(",")?;
            }
            f.write_str(p.symbol())?;
        }
        f.write_str("/")?;
        if self.context_dependent {
            f.write_str("*")?;
        }
        Ok(())
    }
}

/// A viseme taxonomy: a named partition of (some of) the phonemes into viseme groups.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct Taxonomy {
    /// Short identifier, e.g. `"mpeg4"`.
    pub id: String,
    /// Column header, e.g. `"MPEG-4 (Binnie et al.)"`.
    pub name: String,
    /// Where it comes from, with the paper's reference number, e.g. `"[19] Owens and Blazek 1985"`.
    pub citation: String,
    /// The groups, in the source's order.
    pub groups: Vec<VisemeGroup>,
}

impl Taxonomy {
    /// The group that holds `phoneme`, if any.
    pub fn group_of(&self, phoneme: Phoneme) -> Option<&VisemeGroup> {
        self.groups.iter().find(|g| g.members.contains(&phoneme))
    }

    /// Every phoneme some group of this taxonomy holds.
    pub fn phonemes(&self) -> BTreeSet<Phoneme> {
        self.groups.iter().flat_map(|g| g.members.iter().copied()).collect()
    }
}
