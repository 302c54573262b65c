//! The concatenation costs.

use proptest::prelude::*;
use triseme_core::{ConcatenationCost, JoinPoint};
use triseme_selection::{CosineWithDistance, NegativeCosine};

fn jp<'a>(position: &'a [f64], tangent: &'a [f64]) -> JoinPoint<'a> {
    JoinPoint { position, tangent }
}

#[test]
fn negative_cosine_of_the_two_centre_tangents() {
    let o = [0.0, 0.0];
    let c = |a: &[f64], b: &[f64]| NegativeCosine.cost(jp(&o, a), jp(&o, b));
    assert_eq!(c(&[1.0, 0.0], &[1.0, 0.0]), -1.0, "parallel: best");
    assert_eq!(c(&[1.0, 0.0], &[-1.0, 0.0]), 1.0, "opposite: worst");
    assert_eq!(c(&[1.0, 0.0], &[0.0, 1.0]), 0.0, "perpendicular");
    assert_eq!(c(&[0.0, 0.0], &[0.0, 1.0]), 0.0, "zero tangent: no direction");
    assert_eq!(c(&[0.0, 1.0], &[0.0, 0.0]), 0.0);
    assert!((c(&[3.0, 0.0], &[2.0, 2.0]) + std::f64::consts::FRAC_1_SQRT_2).abs() < 1e-15, "normalised");
    assert_eq!(NegativeCosine.range(), Some(2.0));
    // Positions do not matter.
    assert_eq!(
        NegativeCosine.cost(jp(&[5.0, 5.0], &[1.0, 0.0]), jp(&[-9.0, 1.0], &[1.0, 0.0])),
        c(&[1.0, 0.0], &[1.0, 0.0])
    );
    assert!(NegativeCosine.cost(jp(&o, &[f64::NAN, 0.0]), jp(&o, &[1.0, 0.0])).is_nan());
}

#[test]
fn cosine_with_distance_adds_the_weighted_centre_distance() {
    let cost = CosineWithDistance { weight: 0.5 };
    let v = cost.cost(jp(&[0.0, 0.0], &[1.0, 0.0]), jp(&[3.0, 4.0], &[0.0, 1.0]));
    assert!((v - 2.5).abs() < 1e-15, "{v}");
    assert_eq!(cost.range(), None, "unbounded: no pruning");
    assert_eq!(CosineWithDistance { weight: 0.0 }.range(), Some(2.0));
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 512, failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn negative_cosine_stays_in_its_range_and_is_symmetric(
        a in prop::collection::vec(-1e3f64..1e3, 4),
        b in prop::collection::vec(-1e3f64..1e3, 4),
    ) {
        let o = [0.0; 4];
        let x = NegativeCosine.cost(jp(&o, &a), jp(&o, &b));
        prop_assert!((-1.0..=1.0).contains(&x));
        prop_assert_eq!(x, NegativeCosine.cost(jp(&o, &b), jp(&o, &a)));
        let self_cost = NegativeCosine.cost(jp(&o, &a), jp(&o, &a));
        prop_assert!(self_cost == 0.0 || (self_cost + 1.0).abs() < 1e-12);
    }
}
