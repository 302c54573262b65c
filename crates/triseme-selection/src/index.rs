//! The candidate-lookup index of a [`crate::TriphoneDb`].

use triseme_core::{Phoneme, Triphone};

use crate::{EntryId, TriphoneEntry};

/// A run of entries sharing one triphone, inside [`TriphoneIndex`]'s sorted entry list.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct TripleRun {
    pub(crate) triphone: Triphone,
    /// Positions of `triphone.prev`, `.centre`, `.next` in [`TriphoneIndex::phonemes`].
    pub(crate) slots: [u16; 3],
    pub(crate) start: u32,
    pub(crate) end: u32,
}

/// The runs of triples and entries sharing one centre phoneme.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct CentreRun {
    pub(crate) centre: Phoneme,
    pub(crate) triples: (u32, u32),
    pub(crate) entries: (u32, u32),
}

/// Where the entries of each triphone and of each centre phoneme are.
///
/// All entry ids are kept in one list sorted by (centre, prev, next, id), so the entries of one
/// triphone, and those of one centre phoneme, are contiguous runs of it. Lookup of a triphone
/// is a binary search among the (few hundred) distinct triphones; candidate generation walks
/// the distinct triphones of the rule-valid centres only, never the entries of the whole
/// database. The index is derived from the entries and rebuilt, identically, whenever a
/// database is built or deserialised.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct TriphoneIndex {
    phonemes: Vec<Phoneme>,
    order: Vec<EntryId>,
    triples: Vec<TripleRun>,
    centres: Vec<CentreRun>,
}

fn key(t: &Triphone) -> (Phoneme, Phoneme, Phoneme) {
    (t.centre, t.prev, t.next)
}

impl TriphoneIndex {
    pub(crate) fn build(entries: &[TriphoneEntry]) -> TriphoneIndex {
        let mut phonemes: Vec<Phoneme> =
            entries.iter().flat_map(|e| [e.triphone.prev, e.triphone.centre, e.triphone.next]).collect();
        phonemes.sort_unstable();
        phonemes.dedup();
        let slot = |p: Phoneme| phonemes.binary_search(&p).expect("phoneme collected above") as u16;

        let mut order: Vec<EntryId> = (0..entries.len() as u32).map(EntryId).collect();
        order.sort_unstable_by_key(|&id| (key(&entries[id.index()].triphone), id));

        let mut triples: Vec<TripleRun> = Vec::new();
        for (pos, &id) in order.iter().enumerate() {
            let t = entries[id.index()].triphone;
            match triples.last_mut() {
                Some(run) if run.triphone == t => run.end = pos as u32 + 1,
                _ => triples.push(TripleRun {
                    triphone: t,
                    slots: [slot(t.prev), slot(t.centre), slot(t.next)],
                    start: pos as u32,
                    end: pos as u32 + 1,
                }),
            }
        }
        let mut centres: Vec<CentreRun> = Vec::new();
        for (i, run) in triples.iter().enumerate() {
            match centres.last_mut() {
                Some(c) if c.centre == run.triphone.centre => {
                    c.triples.1 = i as u32 + 1;
                    c.entries.1 = run.end;
                }
                _ => centres.push(CentreRun {
                    centre: run.triphone.centre,
                    triples: (i as u32, i as u32 + 1),
                    entries: (run.start, run.end),
                }),
            }
        }
        TriphoneIndex { phonemes, order, triples, centres }
    }

    /// Every phoneme that occurs in some entry, in any position (contexts included), sorted.
    pub fn phonemes(&self) -> &[Phoneme] {
        &self.phonemes
    }

    /// The phonemes that are the centre of some entry, sorted.
    pub fn centres(&self) -> impl ExactSizeIterator<Item = Phoneme> + '_ {
        self.centres.iter().map(|c| c.centre)
    }

    /// Number of distinct triphones.
    pub fn distinct_triphones(&self) -> usize {
        self.triples.len()
    }

    /// Every distinct triphone with its entries (ascending ids), in (centre, prev, next) order.
    pub fn triphones(&self) -> impl ExactSizeIterator<Item = (Triphone, &[EntryId])> + '_ {
        self.triples.iter().map(|r| (r.triphone, self.run(r.start, r.end)))
    }

    /// The entries (ascending ids) of exactly `triphone`; empty when it never occurs.
    pub fn entries_of(&self, triphone: &Triphone) -> &[EntryId] {
        let Some(c) = self.centre_run(triphone.centre) else { return &[] };
        let runs = &self.triples[c.triples.0 as usize..c.triples.1 as usize];
        match runs.binary_search_by_key(&key(triphone), |r| key(&r.triphone)) {
            Ok(i) => self.run(runs[i].start, runs[i].end),
            Err(_) => &[],
        }
    }

    /// The entries whose centre is `centre`, in (prev, next, id) order; empty when none.
    pub fn entries_with_centre(&self, centre: Phoneme) -> &[EntryId] {
        self.centre_run(centre).map_or(&[], |c| self.run(c.entries.0, c.entries.1))
    }

    pub(crate) fn centre_runs(&self) -> &[CentreRun] {
        &self.centres
    }

    pub(crate) fn triple_runs(&self, c: &CentreRun) -> &[TripleRun] {
        &self.triples[c.triples.0 as usize..c.triples.1 as usize]
    }

    pub(crate) fn run(&self, start: u32, end: u32) -> &[EntryId] {
        &self.order[start as usize..end as usize]
    }

    fn centre_run(&self, centre: Phoneme) -> Option<&CentreRun> {
        self.centres.binary_search_by_key(&centre, |c| c.centre).ok().map(|i| &self.centres[i])
    }
}
