use proptest::prelude::*;
use triseme_core::{Quartet, QuartetError};

fn q(s: &str) -> Quartet {
    s.parse().unwrap()
}

fn arb_quartet() -> impl Strategy<Value = Quartet> {
    prop::array::uniform4(0u8..=6).prop_map(|d| Quartet::new(d).unwrap())
}

#[test]
fn parse_and_display() {
    assert_eq!(q("2113").digits(), [2, 1, 1, 3]);
    assert_eq!(q("2113").to_string(), "2113");
    assert_eq!(Quartet::PIT.to_string(), "0000");
    assert!(matches!("211".parse::<Quartet>(), Err(QuartetError::Length { .. })));
    assert!(matches!("21134".parse::<Quartet>(), Err(QuartetError::Length { .. })));
    assert!(matches!("2173".parse::<Quartet>(), Err(QuartetError::Digit { found: '7', position: 3, .. })));
    assert!(matches!("21a3".parse::<Quartet>(), Err(QuartetError::Digit { found: 'a', position: 3, .. })));
    assert!(Quartet::new([0, 0, 0, 7]).is_err());
    let msg = "21x3".parse::<Quartet>().unwrap_err().to_string();
    assert!(msg.contains("21x3") && msg.contains("position 3"), "{msg}");
}

#[test]
fn the_papers_inclusions() {
    // F ⊂ V, CH + SH ⊂ JH, CH + SH + ZH ⊂ JH (Table 2).
    assert!(q("1111").is_included_in(q("3112")));
    assert!(!q("3112").is_included_in(q("1111")));
    for s in ["1011", "0212", "0002"] {
        assert!(q(s).is_included_in(q("1312")), "{s} ⊂ JH");
    }
    // K,G (2222, 2411) are incomparable.
    assert!(!q("2222").is_included_in(q("2411")) && !q("2411").is_included_in(q("2222")));
    assert!(Quartet::PIT.is_included_in(q("6111")));
}

#[test]
fn the_papers_distance() {
    assert_eq!(q("3112").distance(q("1111")), 3);
    assert_eq!(q("1312").distance(q("1011")), 4);
    assert_eq!(q("2113").distance(q("2113")), 0);
    assert_eq!(q("6111").spread(), 9);
}

#[test]
fn serde_uses_the_four_digit_string() {
    // The serde form is the display form, and invalid strings are rejected.
    let v: Quartet = Quartet::try_from("2113".to_owned()).unwrap();
    assert_eq!(String::from(v), "2113");
    assert!(Quartet::try_from("9999".to_owned()).is_err());
}

proptest! {
    #[test]
    fn inclusion_is_a_partial_order(a in arb_quartet(), b in arb_quartet(), c in arb_quartet()) {
        prop_assert!(a.is_included_in(a));
        if a.is_included_in(b) && b.is_included_in(a) { prop_assert_eq!(a, b); }
        if a.is_included_in(b) && b.is_included_in(c) { prop_assert!(a.is_included_in(c)); }
    }

    #[test]
    fn distance_is_a_metric(a in arb_quartet(), b in arb_quartet(), c in arb_quartet()) {
        prop_assert_eq!(a.distance(b), b.distance(a));
        prop_assert_eq!(a.distance(b) == 0, a == b);
        prop_assert!(a.distance(c) <= a.distance(b) + b.distance(c));
        if b.is_included_in(a) { prop_assert_eq!(a.distance(b), a.spread() - b.spread()); }
    }

    #[test]
    fn display_parse_round_trip(a in arb_quartet()) {
        prop_assert_eq!(a.to_string().parse::<Quartet>().unwrap(), a);
    }

    #[test]
    fn parse_never_panics(s in "\\PC{0,8}") {
        let _ = s.parse::<Quartet>();
    }
}
