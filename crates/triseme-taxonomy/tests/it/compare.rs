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
