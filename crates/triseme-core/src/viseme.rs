//! Viseme tables (phoneme → quartet, the paper's Table 1) and triphones.

use std::collections::BTreeMap;
use std::fmt;

use serde::{Deserialize, Serialize};

use crate::{Phoneme, Quartet};

/// A phoneme → quartet table such as the paper's Table 1, or one learned from a corpus.
#[derive(Debug, Clone, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct VisemeTable {
    entries: BTreeMap<Phoneme, Quartet>,
}

impl VisemeTable {
    /// An empty table.
    pub fn new() -> VisemeTable {
        VisemeTable::default()
    }

    /// Sets the quartet of `phoneme`, returning the previous one.
    pub fn insert(&mut self, phoneme: Phoneme, quartet: Quartet) -> Option<Quartet> {
        self.entries.insert(phoneme, quartet)
    }

    /// The quartet of `phoneme`, if the table has one.
    pub fn get(&self, phoneme: Phoneme) -> Option<Quartet> {
        self.entries.get(&phoneme).copied()
    }

    /// Entries in phoneme order.
    pub fn iter(&self) -> impl Iterator<Item = (Phoneme, Quartet)> + '_ {
        self.entries.iter().map(|(&p, &q)| (p, q))
    }

    /// Number of phonemes with a quartet.
    pub fn len(&self) -> usize {
        self.entries.len()
    }

    /// True when no phoneme has a quartet.
    pub fn is_empty(&self) -> bool {
        self.entries.is_empty()
    }

    /// Groups the phonemes by quartet, in quartet order (the layout of the paper's Table 1).
    pub fn by_quartet(&self) -> BTreeMap<Quartet, Vec<Phoneme>> {
        let mut out: BTreeMap<Quartet, Vec<Phoneme>> = BTreeMap::new();
        for (p, q) in self.iter() {
            out.entry(q).or_default().push(p);
        }
        out
    }
}

impl FromIterator<(Phoneme, Quartet)> for VisemeTable {
    fn from_iter<I: IntoIterator<Item = (Phoneme, Quartet)>>(iter: I) -> Self {
        VisemeTable { entries: iter.into_iter().collect() }
    }
}

/// Three consecutive phonemes `⟨prev, centre, next⟩`. Utterance edges use `SIL` as context.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
pub struct Triphone {
    /// Left context.
    pub prev: Phoneme,
    /// The phoneme this triphone is about.
    pub centre: Phoneme,
    /// Right context.
    pub next: Phoneme,
}

impl Triphone {
    /// `⟨prev, centre, next⟩`.
    pub const fn new(prev: Phoneme, centre: Phoneme, next: Phoneme) -> Triphone {
        Triphone { prev, centre, next }
    }

    /// The target triphones of a phone sequence: one per phone, with `SIL` beyond the ends.
    pub fn sequence(phones: &[Phoneme]) -> Vec<Triphone> {
        (0..phones.len())
            .map(|i| Triphone {
                prev: if i == 0 { Phoneme::SIL } else { phones[i - 1] },
                centre: phones[i],
                next: phones.get(i + 1).copied().unwrap_or(Phoneme::SIL),
            })
            .collect()
    }
}

impl fmt::Display for Triphone {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "⟨{},{},{}⟩", self.prev, self.centre, self.next)
    }
}
