//! The §7 PCA-distance rule: Euclidean costs, validation, normalisation onto the quartet scale.

use std::collections::BTreeMap;

use triseme_core::{Phoneme, SubstitutionRule};
use triseme_substitution::{PcaDistanceRule, QuartetRule, SubstitutionError};

use crate::support::table1_subset;

fn means(rows: &[(Phoneme, &[f64])]) -> BTreeMap<Phoneme, Vec<f64>> {
    rows.iter().map(|&(p, m)| (p, m.to_vec())).collect()
}

fn three() -> PcaDistanceRule {
    PcaDistanceRule::new(means(&[
        (Phoneme::P, &[0.0, 0.0]),
        (Phoneme::F, &[3.0, 4.0]),
        (Phoneme::V, &[6.0, 8.0]),
    ]))
    .unwrap()
}

#[test]
fn cost_is_the_euclidean_distance_between_means_in_both_directions() {
    let r = three();
    assert_eq!(r.viseme_cost(Phoneme::P, Phoneme::F), Some(5.0));
    assert_eq!(r.viseme_cost(Phoneme::F, Phoneme::P), Some(5.0));
    assert_eq!(r.viseme_cost(Phoneme::V, Phoneme::P), Some(10.0));
    assert_eq!(r.viseme_cost(Phoneme::V, Phoneme::V), Some(0.0));
}

#[test]
fn a_phoneme_without_a_mean_only_matches_itself() {
    let r = three();
    assert_eq!(r.viseme_cost(Phoneme::OY, Phoneme::OY), Some(0.0));
    assert_eq!(r.viseme_cost(Phoneme::OY, Phoneme::P), None);
    assert_eq!(r.viseme_cost(Phoneme::P, Phoneme::OY), None);
}

#[test]
fn scale_multiplies_every_cost() {
    let r = three().with_scale(0.2).unwrap();
    let c = r.viseme_cost(Phoneme::P, Phoneme::V).unwrap();
    assert!((c - 2.0).abs() < 1e-12, "{c}");
}

#[test]
fn coinciding_means_cost_the_floor_not_zero() {
    let r = PcaDistanceRule::new(means(&[(Phoneme::P, &[1.0]), (Phoneme::B, &[1.0])])).unwrap();
    assert_eq!(r.viseme_cost(Phoneme::P, Phoneme::B), Some(PcaDistanceRule::DEFAULT_MIN_COST));
    let r = r.with_min_cost(0.5).unwrap();
    assert_eq!(r.viseme_cost(Phoneme::P, Phoneme::B), Some(0.5));
}

#[test]
fn large_finite_means_do_not_overflow_when_the_distance_fits() {
    let r =
        PcaDistanceRule::new(means(&[(Phoneme::P, &[1e300, 0.0]), (Phoneme::B, &[-1e300, 0.0])])).unwrap();
    let c = r.viseme_cost(Phoneme::P, Phoneme::B).unwrap();
    assert!((c / 2e300 - 1.0).abs() < 1e-12, "{c}");
}

#[test]
fn bad_means_are_refused_naming_phoneme_and_value() {
    let err = PcaDistanceRule::new(means(&[(Phoneme::P, &[])])).unwrap_err();
    assert_eq!(err, SubstitutionError::EmptyMean { phoneme: Phoneme::P });

    let err = PcaDistanceRule::new(means(&[(Phoneme::P, &[0.0, f64::NAN])])).unwrap_err();
    assert!(matches!(err, SubstitutionError::NonFiniteMean { phoneme: Phoneme::P, index: 1, .. }));
    assert!(err.to_string().contains("NaN") && err.to_string().contains("coordinate 1"), "{err}");

    let err = PcaDistanceRule::new(means(&[(Phoneme::B, &[0.0, 1.0]), (Phoneme::P, &[0.0])])).unwrap_err();
    assert_eq!(
        err,
        SubstitutionError::MeanDimension {
            phoneme: Phoneme::P,
            found: 1,
            reference: Phoneme::B,
            expected: 2
        }
    );

    let err =
        PcaDistanceRule::new(means(&[(Phoneme::P, &[1.5e308]), (Phoneme::B, &[-1.5e308])])).unwrap_err();
    assert!(matches!(err, SubstitutionError::CostOverflow { .. }), "{err}");
}

#[test]
fn bad_parameters_are_refused() {
    for bad in [0.0, -1.0, f64::NAN, f64::INFINITY] {
        assert!(matches!(
            three().with_scale(bad),
            Err(SubstitutionError::InvalidParameter { name: "scale", .. })
        ));
        assert!(matches!(
            three().with_min_cost(bad),
            Err(SubstitutionError::InvalidParameter { name: "min_cost", .. })
        ));
    }
    // Finite scale, but the largest scaled cost (10 · 1e308) would overflow.
    assert!(matches!(three().with_scale(1e308), Err(SubstitutionError::CostOverflow { .. })));
}

#[test]
fn normalisation_matches_the_median_quartet_distance() {
    // P = 2113, F = 1111, V = 3112: quartet distances P-F 3, P-V 2, F-V 3, median 3.
    // Mean distances P-F 5, P-V 10, F-V 5: median 5. Scale 3 / 5.
    let quartets = QuartetRule::new(table1_subset());
    let r = three().normalised_to(&quartets).unwrap();
    assert!((r.scale() - 0.6).abs() < 1e-12, "{}", r.scale());
    assert!((r.viseme_cost(Phoneme::P, Phoneme::V).unwrap() - 6.0).abs() < 1e-12);
}

#[test]
fn normalisation_uses_only_phonemes_both_rules_know() {
    // OY has a mean but no quartet in the subset: it must not enter the medians.
    let mut m = means(&[(Phoneme::P, &[0.0]), (Phoneme::F, &[2.0])]);
    m.insert(Phoneme::OY, vec![1000.0]);
    let r = PcaDistanceRule::new(m).unwrap().normalised_to(&QuartetRule::new(table1_subset())).unwrap();
    // P-F: quartet distance 3, mean distance 2.
    assert!((r.scale() - 1.5).abs() < 1e-12, "{}", r.scale());
}

#[test]
fn normalisation_refuses_degenerate_inputs() {
    let quartets = QuartetRule::new(table1_subset());
    let one = PcaDistanceRule::new(means(&[(Phoneme::P, &[0.0]), (Phoneme::OY, &[1.0])])).unwrap();
    assert_eq!(
        one.normalised_to(&quartets).unwrap_err(),
        SubstitutionError::TooFewCommonPhonemes { found: 1 }
    );

    let same = PcaDistanceRule::new(means(&[(Phoneme::P, &[1.0]), (Phoneme::F, &[1.0])])).unwrap();
    let err = same.normalised_to(&quartets).unwrap_err();
    assert!(matches!(err, SubstitutionError::DegenerateNormalisation { which: "mean-shape distance", .. }));

    // P and B share 2113; with the paper-exact tie-breaker 0 their quartet distance is 0.
    let paper = QuartetRule::new(table1_subset()).with_same_quartet_cost(0.0).unwrap();
    let pb = PcaDistanceRule::new(means(&[(Phoneme::P, &[0.0]), (Phoneme::B, &[1.0])])).unwrap();
    let err = pb.normalised_to(&paper).unwrap_err();
    assert!(matches!(err, SubstitutionError::DegenerateNormalisation { which: "quartet distance", .. }));
}

#[test]
fn serde_round_trip_and_validation_on_load() {
    let r = three().with_scale(0.5).unwrap();
    let json = serde_json::to_string(&r).unwrap();
    let back: PcaDistanceRule = serde_json::from_str(&json).unwrap();
    assert_eq!(back, r);
    let negative = json.replace("\"scale\":0.5", "\"scale\":-1.0");
    let err = serde_json::from_str::<PcaDistanceRule>(&negative).unwrap_err();
    assert!(err.to_string().contains("scale"), "{err}");
}
