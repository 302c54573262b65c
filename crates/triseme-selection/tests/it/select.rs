//! Selection end to end on hand-built and random databases.

use std::num::NonZeroUsize;

use triseme_core::{ConcatenationCost, Phoneme, SubstitutionRule, Triphone};
use triseme_selection::{
    CandidateOptions, CosineWithDistance, CostTable, EntryId, NegativeCosine, SearchOptions, SelectOptions,
    SelectionError, Selector, Tier, Unit,
};

use crate::support::{ExactOnly, SameClass, alignment, ph, random_db, tiny_db};

fn targets(symbols: &[&str]) -> Vec<Triphone> {
    Triphone::sequence(&symbols.iter().map(|s| ph(s)).collect::<Vec<_>>())
}

#[test]
fn resynthesising_a_recorded_sequence_uses_exact_triphones_and_reports_the_costs() {
    let db = tiny_db();
    let sel = Selector::new(&db, &ExactOnly).unwrap();
    let t = targets(&["sil", "B", "IH", "N", "sil"]);
    let s = sel.select(&t).unwrap();
    assert_eq!(s.slots.len(), 5);
    assert!(s.slots.iter().all(|x| x.candidate.tier == Tier::Rule && x.candidate.theta == 0.0));
    let units: Vec<Unit> = s.slots.iter().map(|x| x.candidate.unit).collect();
    // ⟨SIL,SIL,B⟩ and ⟨SIL,B,IH⟩ exist in both utterances; the rest only in u1.
    assert_eq!(&units[2..], &[Unit::Entry(EntryId(2)), Unit::Entry(EntryId(3)), Unit::Entry(EntryId(4))]);
    for (i, x) in s.slots.iter().enumerate() {
        assert_eq!(x.target, t[i]);
        if let Unit::Entry(id) = x.candidate.unit {
            assert_eq!(db.entry(id).unwrap().triphone, t[i]);
        }
    }
    // φ is NegativeCosine of the chosen join points, and the total their sum.
    for i in 0..4 {
        let a = db.join_point(s.slots[i].candidate.unit);
        let b = db.join_point(s.slots[i + 1].candidate.unit);
        assert_eq!(s.phi[i], NegativeCosine.cost(a, b));
    }
    let sum: f64 = s.phi.iter().sum();
    assert!((s.total - sum).abs() < 1e-12);
    // Slot 1: u1's ⟨SIL,B,IH⟩ shares its centre frame (3) with slot 2's ⟨B,IH,N⟩, so their tangents
    // are parallel (φ = −1); u2's copy sits on a still stretch (zero tangent, φ = 0).
    assert_eq!(s.slots[1].candidate.unit, Unit::Entry(EntryId(1)));
}

#[test]
fn targets_the_corpus_never_saw_still_synthesise() {
    let db = tiny_db();
    for rule in [&ExactOnly as &dyn SubstitutionRule, &SameClass] {
        let sel = Selector::new(&db, rule).unwrap();
        // ZH and NG are absent, ⟨B,IH,B⟩ is unseen, long silences, a one-phone utterance.
        for seq in [
            &["sil", "ZH", "sil"][..],
            &["NG", "B", "IH", "B", "ZH", "AA"],
            &["sil"],
            &["sil", "sil", "sil", "B", "sil", "sil"],
        ] {
            let s = sel.select(&targets(seq)).unwrap();
            assert_eq!(s.slots.len(), seq.len());
            assert!(s.total.is_finite());
            for x in &s.slots {
                assert!(x.listed >= 1);
                if x.candidate.unit == Unit::Neutral {
                    assert_eq!(x.candidate.tier, Tier::Neutral);
                }
            }
        }
    }
    let sel = Selector::new(&db, &ExactOnly).unwrap();
    let s = sel.select(&targets(&["sil", "ZH", "sil"])).unwrap();
    assert_eq!(s.slots[1].candidate.unit, Unit::Neutral);
    assert_eq!(s.slots[1].candidate.theta, CandidateOptions::DEFAULT_NEUTRAL_THETA);
    assert!(sel.select(&[]).unwrap().slots.is_empty());
}

#[test]
fn select_alignment_uses_the_phone_sequence_with_silence_beyond_the_ends() {
    let db = tiny_db();
    let sel = Selector::new(&db, &ExactOnly).unwrap();
    let al = alignment(&[("B", 0.0, 0.03), ("IH", 0.03, 0.2), ("T", 0.2, 0.5)]);
    let s = sel.select_alignment(&al).unwrap();
    let got: Vec<Triphone> = s.slots.iter().map(|x| x.target).collect();
    assert_eq!(got, targets(&["B", "IH", "T"]));
    assert_eq!(got[0].prev, Phoneme::SIL);
    assert_eq!(s.slots[1].candidate.unit, Unit::Entry(EntryId(7)));
}

fn alphabet() -> Vec<Phoneme> {
    ["AA", "AE", "IY", "UW", "B", "P", "M", "T", "D", "N", "S", "Z", "L", "K", "G", "F", "V", "W"]
        .map(ph)
        .to_vec()
}

#[test]
fn pruned_and_full_selection_agree_and_repeat_exactly() {
    let db = random_db(11, 120, &alphabet(), 6);
    // Target sequences: the phone sequences of another random corpus.
    let other = random_db(12, 12, &alphabet(), 1);
    let seqs: Vec<Vec<Triphone>> = other
        .utterances()
        .iter()
        .map(|u| Triphone::sequence(&u.alignment().segments().iter().map(|s| s.phoneme).collect::<Vec<_>>()))
        .collect();
    for rule in [&ExactOnly as &dyn SubstitutionRule, &SameClass] {
        let table = CostTable::new(&db, rule).unwrap();
        let pruned = Selector::with_table(&db, rule, &table).unwrap();
        // The generic pair-by-pair search, unpruned: the reference.
        let full = Selector::with_table(&db, rule, &table)
            .unwrap()
            .with_cost(&NegativeCosine)
            .with_options(SelectOptions {
                search: SearchOptions { prune: false, max_candidates: None },
                ..SelectOptions::default()
            })
            .unwrap();
        for t in &seqs {
            let a = pruned.select(t).unwrap();
            let b = full.select(t).unwrap();
            let ids = |s: &triseme_selection::Selection| {
                s.slots.iter().map(|x| (x.candidate.unit, x.index)).collect::<Vec<_>>()
            };
            assert_eq!(ids(&a), ids(&b));
            assert_eq!(a.total.to_bits(), b.total.to_bits());
            assert_eq!(a.phi, b.phi);
            assert!(a.stats.evaluations <= b.stats.evaluations);
            // The windowed lists are prefixes of the full ones: same indices, same candidates.
            for x in &a.slots {
                assert_eq!(pruned.candidates(&x.target).unwrap()[x.index], x.candidate);
            }
            let again = pruned.select(t).unwrap();
            assert_eq!(serde_json::to_string(&again).unwrap(), serde_json::to_string(&a).unwrap());
        }
    }
}

#[test]
fn the_distance_cost_and_the_cap_are_honoured() {
    let db = random_db(21, 60, &alphabet(), 4);
    let t = targets(&["sil", "B", "AA", "T", "S", "IY", "N", "sil"]);
    let near = CosineWithDistance { weight: 100.0 };
    let s = Selector::new(&db, &SameClass).unwrap().with_cost(&near).select(&t).unwrap();
    let plain = Selector::new(&db, &SameClass).unwrap().select(&t).unwrap();
    assert_eq!(s.slots.len(), plain.slots.len());
    assert_eq!(s.stats.kept, s.stats.candidates, "an unbounded cost cannot prune");
    let capped = Selector::new(&db, &SameClass)
        .unwrap()
        .with_options(SelectOptions {
            search: SearchOptions { prune: true, max_candidates: NonZeroUsize::new(1) },
            ..SelectOptions::default()
        })
        .unwrap()
        .select(&t)
        .unwrap();
    assert!(capped.slots.iter().all(|x| x.index == 0), "K = 1 keeps the first (cheapest) candidate");
    assert!(capped.total >= plain.total);
}

#[test]
fn a_foreign_table_and_bad_options_are_refused() {
    let db = tiny_db();
    let other = random_db(3, 4, &alphabet(), 2);
    let table = CostTable::new(&other, &ExactOnly).unwrap();
    let e = Selector::with_table(&db, &ExactOnly, &table).unwrap_err();
    assert!(matches!(e, SelectionError::CostTableMismatch { .. }), "{e}");
    let bad = SelectOptions {
        candidates: CandidateOptions { neutral_theta: f64::NAN, ..CandidateOptions::default() },
        ..SelectOptions::default()
    };
    let e = Selector::new(&db, &ExactOnly).unwrap().with_options(bad).unwrap_err();
    assert!(matches!(e, SelectionError::InvalidParameter { name: "neutral_theta", .. }), "{e}");
}

/// A unit selector that runs the exact search itself (so `select_with` must reproduce
/// `select`), or returns a fixed choice.
enum Chooser {
    Exact,
    Fixed(Vec<usize>),
    Fails,
}

impl triseme_core::UnitSelector for Chooser {
    type Error = SelectionError;

    fn select(
        &self,
        slots: &[Vec<triseme_core::LatticeNode<'_>>],
        cost: &dyn ConcatenationCost,
    ) -> Result<Vec<usize>, SelectionError> {
        match self {
            Chooser::Exact => {
                let options = SearchOptions { prune: false, max_candidates: None };
                Ok(triseme_selection::shortest_path(slots, cost, &options)?.choice)
            }
            Chooser::Fixed(choice) => Ok(choice.clone()),
            Chooser::Fails => Err(SelectionError::EmptySlot { slot: 7 }),
        }
    }
}

#[test]
fn a_custom_unit_selector_is_scored_like_the_exact_search_and_its_bad_choices_are_refused() {
    let db = random_db(31, 80, &alphabet(), 4);
    let t = targets(&["sil", "B", "AA", "T", "S", "IY", "N", "sil"]);
    let sel = Selector::new(&db, &SameClass).unwrap();
    let exact = sel.select(&t).unwrap();
    let custom = sel.select_with(&t, &Chooser::Exact).unwrap();
    let units =
        |s: &triseme_selection::Selection| s.slots.iter().map(|x| x.candidate.unit).collect::<Vec<_>>();
    assert_eq!(units(&custom), units(&exact));
    assert_eq!(custom.phi, exact.phi);
    assert!((custom.total - exact.total).abs() <= 1e-9 * exact.total.abs().max(1.0));
    // Always the first candidate: never cheaper than the optimum, scored as θ + φ.
    let first = sel.select_with(&t, &Chooser::Fixed(vec![0; t.len()])).unwrap();
    let theta: f64 = first.slots.iter().map(|x| x.candidate.theta).sum();
    assert!((first.total - theta - first.phi.iter().sum::<f64>()).abs() < 1e-9);
    assert!(first.total >= exact.total - 1e-9);
    // Too few choices, an index beyond its slot, the selector's own error.
    let e = sel.select_with(&t, &Chooser::Fixed(vec![0; 3])).unwrap_err();
    assert!(matches!(e, SelectionError::InvalidChoice { slot: 3, chosen: 3, .. }), "{e}");
    let mut beyond = vec![0; t.len()];
    beyond[2] = usize::MAX - 1;
    let e = sel.select_with(&t, &Chooser::Fixed(beyond)).unwrap_err();
    assert!(matches!(e, SelectionError::InvalidChoice { slot: 2, .. }), "{e}");
    let e = sel.select_with(&t, &Chooser::Fails).unwrap_err().to_string();
    assert!(e.contains("unit selector") && e.contains("slot 7"), "{e}");
}
