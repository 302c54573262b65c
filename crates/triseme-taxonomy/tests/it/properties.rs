//! Property tests: the layout and the annotations hold for any viseme table.

use proptest::prelude::*;
use triseme_core::{Phoneme, Quartet, VisemeTable};
use triseme_taxonomy::{Table2, inclusion, matches_closely, paper_taxonomies};

fn quartet() -> impl Strategy<Value = Quartet> {
    prop::array::uniform4(0u8..=Quartet::MAX_DIGIT).prop_map(|d| Quartet::new(d).unwrap())
}

fn any_table() -> impl Strategy<Value = VisemeTable> {
    prop::collection::vec((prop::sample::select(Phoneme::ALL.to_vec()), quartet()), 0..60)
        .prop_map(|rows| rows.into_iter().collect())
}

proptest! {
    #[test]
    fn every_group_appears_on_exactly_one_row(table in any_table()) {
        let tax = paper_taxonomies();
        let t2 = Table2::build(&table, &tax);
        // The layout does not depend on the quartets.
        prop_assert_eq!(t2.rows.len(), 15);
        for (i, t) in tax.iter().enumerate() {
            let on_rows: Vec<_> = t2.rows.iter().filter_map(|r| r.groups[i].clone()).collect();
            prop_assert_eq!(&on_rows, &t.groups);
        }
        for row in &t2.rows {
            // Every group on a row has the row's members.
            for g in row.groups.iter().flatten() {
                prop_assert!(g.member_set() == row.members.iter().copied().collect());
            }
            prop_assert_eq!(row.quartets.len(), row.members.len());
            // A close group never carries an inclusion annotation.
            prop_assert!(!(row.close == Some(true) && row.inclusion.is_some()));
            let present = row.quartets.iter().filter(|q| q.is_some()).count();
            prop_assert_eq!(row.close.is_none(), present < 2);
            prop_assert_eq!(row.missing().len(), row.members.len() - present);
        }
    }

    #[test]
    fn an_inclusion_top_includes_every_other_member(qs in prop::collection::vec(quartet(), 0..6)) {
        let members: Vec<(Phoneme, Quartet)> = Phoneme::ALL.iter().copied().zip(qs.iter().copied()).collect();
        if let Some(inc) = inclusion(&members) {
            let top = members.iter().find(|m| m.0 == inc.top).unwrap().1;
            prop_assert_eq!(inc.included.len(), members.len() - 1);
            for p in &inc.included {
                let q = members.iter().find(|m| m.0 == *p).unwrap().1;
                prop_assert!(q.is_included_in(top));
            }
            prop_assert!(inc.included.iter().any(|p| members.iter().find(|m| m.0 == *p).unwrap().1 != top));
        }
        // Closeness is symmetric in the order of the quartets.
        let mut rev = qs.clone();
        rev.reverse();
        prop_assert_eq!(matches_closely(&qs), matches_closely(&rev));
    }
}
