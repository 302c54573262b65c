//! Fixed viseme classes and exact match only.

use triseme_core::{Phoneme, SubstitutionRule, Triphone};
use triseme_substitution::{AnyRule, ExactMatchRule, SubstitutionError, VisemeClassRule};

fn classes() -> VisemeClassRule {
    use Phoneme::*;
    VisemeClassRule::new(vec![vec![P, B, M], vec![F, V], vec![T, D, N, L], vec![K, G]]).unwrap()
}

#[test]
fn same_class_costs_the_fixed_cost_other_classes_are_invalid() {
    use Phoneme::*;
    let r = classes();
    assert_eq!(r.viseme_cost(P, B), Some(VisemeClassRule::DEFAULT_WITHIN_CLASS_COST));
    assert_eq!(r.viseme_cost(B, M), Some(1.0));
    assert_eq!(r.viseme_cost(P, P), Some(0.0));
    assert_eq!(r.viseme_cost(P, F), None);
    assert_eq!(r.viseme_cost(V, F), Some(1.0));
}

#[test]
fn phonemes_in_no_class_and_silence_only_match_themselves() {
    use Phoneme::*;
    let r = classes();
    assert_eq!(r.viseme_cost(SIL, SIL), Some(0.0));
    assert_eq!(r.viseme_cost(SIL, P), None);
    assert_eq!(r.viseme_cost(P, SIL), None);
    assert_eq!(r.viseme_cost(AA, AA), Some(0.0));
    assert_eq!(r.viseme_cost(AA, AE), None);
}

#[test]
fn triphone_cost_with_classes() {
    use Phoneme::*;
    let r = classes().with_within_class_cost(2.0).unwrap();
    // prev B for P: 2; centre V for F: 2² = 4; next exact.
    assert_eq!(r.triphone_cost(&Triphone::new(P, F, SIL), &Triphone::new(B, V, SIL)), Some(6.0));
}

#[test]
fn duplicates_within_a_class_are_merged_and_ambiguity_is_refused() {
    use Phoneme::*;
    let r = VisemeClassRule::new(vec![vec![P, B, P], vec![F]]).unwrap();
    assert_eq!(r.classes(), &[vec![P, B], vec![F]]);
    assert_eq!(r.class_of(B), Some(0));
    assert_eq!(r.class_of(AA), None);

    let err = VisemeClassRule::new(vec![vec![P, B], vec![], vec![F, B]]).unwrap_err();
    assert_eq!(err, SubstitutionError::AmbiguousClass { phoneme: B, first: 0, second: 2 });
    assert_eq!(err.to_string(), "phoneme B is in viseme class 0 and in viseme class 2 (0-based)");
}

#[test]
fn within_class_cost_must_be_positive_and_finite() {
    for bad in [0.0, -1.0, f64::NAN, f64::INFINITY] {
        let err = classes().with_within_class_cost(bad).unwrap_err();
        assert!(matches!(err, SubstitutionError::InvalidParameter { name: "within_class_cost", .. }));
    }
}

#[test]
fn exact_match_accepts_only_the_identical_phoneme() {
    let r = ExactMatchRule;
    for &a in Phoneme::ALL {
        for &b in Phoneme::ALL {
            assert_eq!(r.viseme_cost(a, b), (a == b).then_some(0.0), "{a} {b}");
        }
    }
}

#[test]
fn any_rule_delegates_and_round_trips() {
    use Phoneme::*;
    let any = AnyRule::from(classes());
    assert_eq!(any.name(), "classes");
    assert_eq!(any.viseme_cost(P, B), Some(1.0));
    let json = serde_json::to_string(&any).unwrap();
    let back: AnyRule = serde_json::from_str(&json).unwrap();
    assert_eq!(back, any);
    assert_eq!(back.viseme_cost(K, G), Some(1.0));
    // Deserialising re-validates: an ambiguous class list is refused.
    let tampered = json.replace("\"F\",\"V\"", "\"F\",\"P\"");
    assert_ne!(tampered, json);
    let err = serde_json::from_str::<AnyRule>(&tampered).unwrap_err();
    assert!(err.to_string().contains("phoneme P"), "{err}");
    let exact = AnyRule::from(ExactMatchRule);
    assert_eq!(exact.viseme_cost(P, B), None);
    assert_eq!(exact.name(), "exact");
}
