//! The paper's quartet rule, against hand-checked rows of Table 1.

use triseme_core::{Phoneme, Quartet, SubstitutionRule, Triphone, VisemeTable};
use triseme_substitution::{QuartetRule, SubstitutionError};

use crate::support::{q, table1_subset};

fn rule() -> QuartetRule {
    QuartetRule::new(table1_subset())
}

#[track_caller]
fn check(desired: Phoneme, candidate: Phoneme, expect: Option<f64>) {
    let got = rule().viseme_cost(desired, candidate);
    match (got, expect) {
        (Some(g), Some(e)) => {
            assert!((g - e).abs() < 1e-12, "{candidate} for {desired}: got {g}, expected {e}")
        }
        (g, e) => assert_eq!(g, e, "{candidate} for {desired}"),
    }
}

#[test]
fn f_may_stand_in_for_v_at_cost_3_but_not_vice_versa() {
    // F = 1111 ⊂ V = 3112: (3-1) + 0 + 0 + (2-1) = 3.
    check(Phoneme::V, Phoneme::F, Some(3.0));
    check(Phoneme::F, Phoneme::V, None);
}

#[test]
fn hand_checked_table1_pairs() {
    use Phoneme::*;
    // P = 2113 ⊂ M = 2123 at cost 1; M ⊄ P.
    check(M, P, Some(1.0));
    check(P, M, None);
    // K = 2222 ⊂ SIL = 2223 at cost 1.
    check(SIL, K, Some(1.0));
    // S = 2122 ⊂ K = 2222 at cost 1; AH = 1112 ⊂ D = 1123 at cost 2.
    check(K, S, Some(1.0));
    check(D, AH, Some(2.0));
    // ZH = 0002 ⊂ AH = 1112 at cost 3; CH = 1011 ⊂ F = 1111 at cost 1.
    check(AH, ZH, Some(3.0));
    check(F, CH, Some(1.0));
    // W = 6111 (its 6 is on the first axis) stands in for nothing here, but F = 1111 and
    // CH = 1011 stand in for W at costs 5 and 6.
    check(V, W, None);
    check(W, F, Some(5.0));
    check(W, CH, Some(6.0));
}

#[test]
fn pit_stands_in_for_everything_at_its_spread() {
    for (p, quartet) in table1_subset().iter() {
        let expect = if p == Phoneme::PIT { 0.0 } else { f64::from(quartet.spread()) };
        check(p, Phoneme::PIT, Some(expect));
    }
}

#[test]
fn same_quartet_different_phoneme_costs_the_tie_breaker() {
    check(Phoneme::P, Phoneme::B, Some(QuartetRule::DEFAULT_SAME_QUARTET_COST));
    check(Phoneme::K, Phoneme::T, Some(0.1));
    check(Phoneme::P, Phoneme::P, Some(0.0));
    let paper = rule().with_same_quartet_cost(0.0).unwrap();
    assert_eq!(paper.viseme_cost(Phoneme::P, Phoneme::B), Some(0.0));
}

#[test]
fn tie_breaker_keeps_the_papers_order() {
    // A same-quartet substitute is cheaper than any one-digit substitute, also in the centre.
    let r = rule();
    let same = r.viseme_cost(Phoneme::K, Phoneme::T).unwrap();
    let one_digit = r.viseme_cost(Phoneme::K, Phoneme::S).unwrap();
    assert!(same < one_digit && same * same < one_digit * one_digit);
}

#[test]
fn triphone_cost_squares_the_centre() {
    use Phoneme::*;
    let desired = Triphone::new(SIL, V, K);
    let candidate = Triphone::new(K, F, S);
    // prev: K for SIL = 1; centre: F for V = 3, squared 9; next: S for K = 1.
    assert_eq!(rule().triphone_cost(&desired, &candidate), Some(11.0));
    assert_eq!(rule().triphone_cost(&desired, &desired), Some(0.0));
    // One invalid viseme makes the whole triphone invalid.
    assert_eq!(rule().triphone_cost(&desired, &Triphone::new(K, W, S)), None);
}

#[test]
fn a_phoneme_missing_from_the_table_only_matches_itself() {
    let table: VisemeTable = [(Phoneme::P, q("2113")), (Phoneme::PIT, Quartet::PIT)].into_iter().collect();
    let r = QuartetRule::new(table);
    assert_eq!(r.viseme_cost(Phoneme::OY, Phoneme::OY), Some(0.0));
    assert_eq!(r.viseme_cost(Phoneme::OY, Phoneme::PIT), None);
    assert_eq!(r.viseme_cost(Phoneme::P, Phoneme::OY), None);
    assert_eq!(r.viseme_cost(Phoneme::P, Phoneme::PIT), Some(7.0));
}

#[test]
fn unrestricted_cost_is_the_symmetric_quartet_distance() {
    let r = rule();
    assert_eq!(r.unrestricted_cost(Phoneme::F, Phoneme::V), Some(3.0));
    assert_eq!(r.unrestricted_cost(Phoneme::V, Phoneme::F), Some(3.0));
    // M = 2123 vs V = 3112: 1 + 0 + 1 + 1 = 3 though neither includes the other.
    assert_eq!(r.unrestricted_cost(Phoneme::M, Phoneme::V), Some(3.0));
    assert_eq!(r.unrestricted_cost(Phoneme::P, Phoneme::B), Some(0.1));
    assert_eq!(r.unrestricted_cost(Phoneme::OY, Phoneme::P), None);
}

#[test]
fn tie_breaker_out_of_range_is_refused_with_its_value() {
    for bad in [1.0, 1.5, -0.1, f64::NAN, f64::INFINITY] {
        let err = rule().with_same_quartet_cost(bad).unwrap_err();
        assert!(matches!(err, SubstitutionError::InvalidParameter { name: "same_quartet_cost", .. }));
        let msg = err.to_string();
        assert!(msg.contains("same_quartet_cost") && msg.contains(&bad.to_string()), "{msg}");
        assert!(!msg.ends_with('.'));
    }
    assert!(rule().with_same_quartet_cost(0.999).is_ok());
}

#[test]
fn serde_round_trip_and_validation_on_load() {
    let r = rule().with_same_quartet_cost(0.25).unwrap();
    let json = serde_json::to_string(&r).unwrap();
    let back: QuartetRule = serde_json::from_str(&json).unwrap();
    assert_eq!(back, r);
    let tampered = json.replace("0.25", "7.0");
    let err = serde_json::from_str::<QuartetRule>(&tampered).unwrap_err();
    assert!(err.to_string().contains("same_quartet_cost"), "{err}");
}
