//! Candidate lists and the fallback ladder, under stub rules.

use proptest::prelude::*;
use triseme_core::{Phoneme, SubstitutionRule, Triphone};
use triseme_selection::{
    Candidate, CandidateOptions, CostTable, EntryId, SelectionError, Tier, TriphoneDb, Unit, candidates,
};

use crate::support::{ExactOnly, SameClass, ph, random_db, tiny_db};

fn tri(p: &str, c: &str, n: &str) -> Triphone {
    Triphone::new(ph(p), ph(c), ph(n))
}

fn list(db: &TriphoneDb, rule: &dyn SubstitutionRule, target: Triphone) -> Vec<Candidate> {
    let table = CostTable::new(db, rule).unwrap();
    candidates(db, rule, &table, &target, &CandidateOptions::default()).unwrap()
}

fn entries(list: &[Candidate]) -> Vec<(u32, f64, Tier)> {
    list.iter()
        .map(|c| match c.unit {
            Unit::Entry(id) => (id.0, c.theta, c.tier),
            Unit::Neutral => (u32::MAX, c.theta, c.tier),
        })
        .collect()
}

#[test]
fn exact_rule_finds_every_occurrence_of_the_target() {
    let db = tiny_db();
    let got = entries(&list(&db, &ExactOnly, tri("SIL", "B", "IH")));
    assert_eq!(got, vec![(1, 0.0, Tier::Rule), (6, 0.0, Tier::Rule)]);
    let got = entries(&list(&db, &ExactOnly, tri("IH", "T", "SIL")));
    assert_eq!(got, vec![(8, 0.0, Tier::Rule)]);
}

#[test]
fn unseen_triphone_relaxes_the_context_with_a_penalty_per_rejected_position() {
    let db = tiny_db();
    // ⟨SIL,B,AA⟩ never occurs; B does, twice, as ⟨SIL,B,IH⟩: the next context is rejected.
    let got = entries(&list(&db, &ExactOnly, tri("SIL", "B", "AA")));
    assert_eq!(got, vec![(1, 10.0, Tier::RelaxedContext), (6, 10.0, Tier::RelaxedContext)]);
    // Both contexts rejected: 2 penalties; sorted by θ, then triphone, then id.
    let got = entries(&list(&db, &ExactOnly, tri("AA", "IH", "AA")));
    assert_eq!(got, vec![(2, 20.0, Tier::RelaxedContext), (7, 20.0, Tier::RelaxedContext)]);
    let got = entries(&list(&db, &ExactOnly, tri("B", "SIL", "AA")));
    // centre SIL: ⟨N,SIL,SIL⟩ (4), ⟨SIL,SIL,B⟩ (0, 5); prev B rejected everywhere, next AA too.
    assert_eq!(got.iter().map(|g| g.1).collect::<Vec<_>>(), vec![20.0; 3]);
    assert_eq!(got.iter().map(|g| g.0).collect::<Vec<_>>(), vec![4, 0, 5], "⟨N,SIL,SIL⟩ < ⟨SIL,SIL,B⟩");
}

#[test]
fn a_centre_nothing_can_stand_in_for_gives_the_neutral_face() {
    let db = tiny_db();
    for rule in [&ExactOnly as &dyn SubstitutionRule, &SameClass] {
        let got = list(&db, rule, tri("SIL", "ZH", "SIL"));
        assert_eq!(got, vec![Candidate { unit: Unit::Neutral, theta: 100.0, tier: Tier::Neutral }]);
    }
    let empty = TriphoneDb::new(2, vec![]).unwrap();
    let got = list(&empty, &SameClass, tri("SIL", "AA", "SIL"));
    assert_eq!(got, vec![Candidate { unit: Unit::Neutral, theta: 100.0, tier: Tier::Neutral }]);
    let options = CandidateOptions { context_penalty: 3.0, neutral_theta: 7.5 };
    let table = CostTable::new(&db, &ExactOnly).unwrap();
    let got = candidates(&db, &ExactOnly, &table, &tri("SIL", "ZH", "SIL"), &options).unwrap();
    assert_eq!(got[0].theta, 7.5);
    let got = candidates(&db, &ExactOnly, &table, &tri("SIL", "B", "AA"), &options).unwrap();
    assert_eq!(got[0].theta, 3.0);
}

#[test]
fn same_class_rule_substitutes_with_the_paper_triphone_cost() {
    let db = tiny_db();
    // P for B: centre cost 1, squared.
    let got = entries(&list(&db, &SameClass, tri("SIL", "P", "IH")));
    assert_eq!(got, vec![(1, 1.0, Tier::Rule), (6, 1.0, Tier::Rule)]);
    // D in the next position: N and T are alveolars, cost 1 each, ties by triphone order (N < T).
    let got = entries(&list(&db, &SameClass, tri("B", "IH", "D")));
    assert_eq!(got, vec![(2, 1.0, Tier::Rule), (7, 1.0, Tier::Rule)]);
    // Exact first, then substitutes: ⟨B,IH,N⟩ costs 0, ⟨B,IH,T⟩ 1.
    let got = entries(&list(&db, &SameClass, tri("B", "IH", "N")));
    assert_eq!(got, vec![(2, 0.0, Tier::Rule), (7, 1.0, Tier::Rule)]);
    // M as centre and S as next: ⟨SIL,B,IH⟩ has next IH (vowel) ≠ S class → invalid; nothing else
    // has a bilabial centre, so the context is relaxed: 1 (centre²) + 0 + 10.
    let got = entries(&list(&db, &SameClass, tri("SIL", "M", "S")));
    assert_eq!(got, vec![(1, 11.0, Tier::RelaxedContext), (6, 11.0, Tier::RelaxedContext)]);
}

#[test]
fn cost_table_matches_the_rule_and_rejects_bad_costs() {
    let db = tiny_db();
    let table = CostTable::new(&db, &SameClass).unwrap();
    assert_eq!(table.phonemes(), db.index().phonemes());
    for &d in Phoneme::ALL {
        for &c in db.index().phonemes() {
            assert_eq!(table.cost(d, c), SameClass.viseme_cost(d, c), "{d} <- {c}");
        }
        assert_eq!(table.cost(d, ph("AA")), None, "AA is not in the database");
    }
    struct Bad(f64);
    impl SubstitutionRule for Bad {
        fn viseme_cost(&self, _: Phoneme, _: Phoneme) -> Option<f64> {
            Some(self.0)
        }
    }
    for v in [f64::NAN, -1.0, f64::INFINITY] {
        let e = CostTable::new(&db, &Bad(v)).unwrap_err();
        assert!(matches!(e, SelectionError::InvalidRuleCost { .. }), "{e}");
    }
    // A table for another database is refused.
    let other = random_db(1, 3, &[ph("AA"), ph("M")], 2);
    let foreign = CostTable::new(&other, &SameClass).unwrap();
    let e = candidates(&db, &SameClass, &foreign, &tri("SIL", "B", "IH"), &CandidateOptions::default());
    assert!(matches!(e, Err(SelectionError::CostTableMismatch { .. })), "{e:?}");
    // Bad options are refused.
    let bad = CandidateOptions { context_penalty: -1.0, ..CandidateOptions::default() };
    let e = candidates(&db, &SameClass, &table, &tri("SIL", "B", "IH"), &bad).unwrap_err();
    assert!(matches!(e, SelectionError::InvalidParameter { name: "context_penalty", .. }), "{e}");
}

#[test]
fn an_overridden_triphone_cost_is_used_and_checked() {
    struct Doubled;
    impl SubstitutionRule for Doubled {
        fn viseme_cost(&self, d: Phoneme, c: Phoneme) -> Option<f64> {
            SameClass.viseme_cost(d, c)
        }
        fn triphone_cost(&self, d: &Triphone, c: &Triphone) -> Option<f64> {
            if c.next == ph("T") {
                Some(f64::NAN)
            } else {
                SameClass.triphone_cost(d, c).map(|v| 2.0 * v + 0.5)
            }
        }
    }
    let db = tiny_db();
    let got = entries(&list(&db, &Doubled, tri("SIL", "P", "IH")));
    assert_eq!(got, vec![(1, 2.5, Tier::Rule), (6, 2.5, Tier::Rule)]);
    let table = CostTable::new(&db, &Doubled).unwrap();
    let e =
        candidates(&db, &Doubled, &table, &tri("B", "IH", "N"), &CandidateOptions::default()).unwrap_err();
    assert!(matches!(e, SelectionError::InvalidTriphoneCost { .. }), "{e}");
    assert!(e.to_string().contains("⟨B,IH,T⟩"), "{e}");
}

const ALPHABET: [&str; 9] = ["AA", "IY", "B", "P", "M", "T", "S", "F", "K"];

fn any_phoneme() -> impl Strategy<Value = Phoneme> {
    prop::sample::select(Phoneme::ALL)
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, failure_persistence: None, ..ProptestConfig::default() })]

    /// Against a scan of the whole database: the rule tier lists exactly the entries whose
    /// triphone the rule accepts, with θ = rule.triphone_cost, sorted; lists are never empty and
    /// hold a single tier.
    #[test]
    fn candidates_equal_a_full_scan(prev in any_phoneme(), centre in any_phoneme(), next in any_phoneme(), exact in any::<bool>()) {
        let db = random_db(7, 25, &ALPHABET.map(ph), 3);
        let rule: &dyn SubstitutionRule = if exact { &ExactOnly } else { &SameClass };
        let target = Triphone::new(prev, centre, next);
        let got = list(&db, rule, target);
        prop_assert!(!got.is_empty());
        prop_assert!(got.iter().all(|c| c.tier == got[0].tier && c.theta.is_finite()));
        let mut scan: Vec<(f64, Triphone, u32)> = db
            .entries()
            .iter()
            .enumerate()
            .filter_map(|(i, e)| rule.triphone_cost(&target, &e.triphone).map(|t| (t, e.triphone, i as u32)))
            .collect();
        scan.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)).then(a.2.cmp(&b.2)));
        if scan.is_empty() {
            prop_assert_ne!(got[0].tier, Tier::Rule);
        } else {
            prop_assert_eq!(got[0].tier, Tier::Rule);
            let got: Vec<(f64, Triphone, u32)> = got
                .iter()
                .map(|c| match c.unit {
                    Unit::Entry(id) => (c.theta, db.entry(id).unwrap().triphone, id.0),
                    Unit::Neutral => unreachable!("rule tier"),
                })
                .collect();
            prop_assert_eq!(got, scan);
        }
        if got[0].tier == Tier::RelaxedContext {
            let ids: Vec<EntryId> = got.iter().map(|c| match c.unit { Unit::Entry(id) => id, Unit::Neutral => unreachable!() }).collect();
            prop_assert!(ids.iter().all(|&id| rule.viseme_cost(centre, db.entry(id).unwrap().triphone.centre).is_some()));
            let with_valid_centre = db.entries().iter().filter(|e| rule.viseme_cost(centre, e.triphone.centre).is_some()).count();
            prop_assert_eq!(ids.len(), with_valid_centre);
        }
        if got[0].tier == Tier::Neutral {
            prop_assert!(db.entries().iter().all(|e| rule.viseme_cost(centre, e.triphone.centre).is_none()));
        }
        // Deterministic.
        prop_assert_eq!(list(&db, rule, target), list(&db, rule, target));
    }
}
