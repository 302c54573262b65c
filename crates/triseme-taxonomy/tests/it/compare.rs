//! Comparing a learned table with the paper's.

use triseme_core::{Phoneme, VisemeTable};
use triseme_taxonomy::{DigitAgreement, compare, paper_table1};

use crate::ps;

#[test]
fn a_table_agrees_with_itself_everywhere() {
    let t = paper_table1();
    let c = compare(&t, &t);
    assert_eq!(c.phonemes.len(), 45);
    assert_eq!(c.count(DigitAgreement::Equal), 45);
    assert!(c.only_learned.is_empty() && c.only_reference.is_empty());
    assert_eq!(c.groups.len(), 15);
    assert_eq!(c.groups_agreeing(), 15);
}

#[test]
fn digit_agreement_classifies_per_digit() {
    let q = |s: &str| s.parse().unwrap();
    assert_eq!(DigitAgreement::of(q("2113"), q("2113")), DigitAgreement::Equal);
    assert_eq!(DigitAgreement::of(q("2113"), q("3024")), DigitAgreement::OffByOne);
    assert_eq!(DigitAgreement::of(q("2113"), q("2133")), DigitAgreement::More);
}

#[test]
fn changed_quartets_and_missing_phonemes_are_reported() {
    let reference = paper_table1();
    let mut learned: VisemeTable =
        reference.iter().filter(|(p, _)| !matches!(p, Phoneme::SH | Phoneme::ZH)).collect();
    // V moves one step on the first axis (still includes F), M two steps (P,B,M no longer close).
    learned.insert(Phoneme::V, "2112".parse().unwrap());
    learned.insert(Phoneme::M, "2143".parse().unwrap());
    let c = compare(&learned, &reference);
    assert_eq!(c.phonemes.len(), 43);
    assert_eq!(c.only_reference, ps(&["SH", "ZH"]));
    assert_eq!(
        (c.count(DigitAgreement::Equal), c.count(DigitAgreement::OffByOne), c.count(DigitAgreement::More)),
        (41, 1, 1)
    );
    let m = c.phonemes.iter().find(|p| p.phoneme == Phoneme::M).unwrap();
    assert_eq!((m.distance, m.agreement), (2, DigitAgreement::More));

    let by_members = |m: &[&str]| c.groups.iter().find(|g| g.members == ps(m)).unwrap();
    let pbm = by_members(&["P", "B", "M"]);
    assert!(!pbm.same_close() && !pbm.same_inclusion());
    assert_eq!(pbm.learned_inclusion.as_ref().unwrap().to_string(), "P + B ⊂ M");
    assert!(by_members(&["F", "V"]).agrees());
    // SH missing: "CH ⊂ JH" instead of "CH + SH ⊂ JH".
    assert!(!by_members(&["CH", "JH", "SH"]).same_inclusion());
    assert_eq!(c.groups_agreeing(), 12);
}

#[test]
fn group_separation_of_the_papers_table() {
    use triseme_taxonomy::{group_separation, paper_table1, paper_taxonomies};
    let mpeg4 = paper_taxonomies().into_iter().find(|t| t.id.contains("mpeg")).unwrap();
    let s = group_separation(&paper_table1(), &mpeg4.groups);
    // P,B,M: 0+1+1; F,V: 3; TH,DH: 0; T,D: 3; S,Z: 3; K,G: 4; N,L: 0; CH,JH,SH: 4+4+2 → 25 over 12 pairs.
    assert_eq!(s.within_pairs, 12);
    assert!((s.within - 25.0 / 12.0).abs() < 1e-12, "{s:?}");
    assert!(s.between > s.within, "the paper's own table separates MPEG-4's groups: {s:?}");
    // A table where every phoneme has one quartet separates nothing.
    let flat: triseme_core::VisemeTable =
        paper_table1().iter().map(|(p, _)| (p, triseme_core::Quartet::PIT)).collect();
    let f = group_separation(&flat, &mpeg4.groups);
    assert_eq!((f.within, f.between), (0.0, 0.0));
}
