//! `--holdout`: the bundled held-out list is what `--holdout 10%` selects on the fixture.

use triseme::holdout::{Holdout, HoldoutError, select, split_order};

use crate::fixture_corpus;

fn fixture() -> triseme::Corpus {
    triseme::corpus::load(&fixture_corpus(), &triseme::BuildConfig::default().corpus, &|| {}).unwrap()
}

#[test]
fn ten_percent_of_the_fixture_is_its_shipped_heldout_list() {
    let corpus = fixture();
    let shipped: Vec<String> = std::fs::read_to_string(fixture_corpus().join("heldout.txt"))
        .unwrap()
        .lines()
        .filter(|l| !l.is_empty() && !l.starts_with('#'))
        .map(str::to_owned)
        .collect();
    assert_eq!(select(&corpus, "10%".parse().unwrap()).unwrap(), shipped);
    assert_eq!(select(&corpus, Holdout::Count(4)).unwrap(), shipped);
    // Manifest order, not name order: the fixture's manifest ends with brwg8p, sbbbzp.
    let order = split_order(&corpus);
    assert_eq!(order.len(), 42);
    assert_eq!(&order[40..], ["brwg8p", "sbbbzp"]);
    assert_eq!(order[0], "pbac3a");
}

#[test]
fn holding_out_everything_is_refused_with_the_numbers() {
    let corpus = fixture();
    let err = select(&corpus, Holdout::Count(42)).unwrap_err();
    assert!(matches!(err, HoldoutError::TooFew { total: 42, wanted: 42, .. }), "{err:?}");
    let msg = err.to_string();
    assert!(msg.contains("has 42 utterances, too few to hold out 42"), "{msg}");
    assert_eq!(select(&corpus, Holdout::Percent(99.0)).unwrap_err().to_string(), {
        let e = select(&corpus, Holdout::Count(42)).unwrap_err().to_string();
        e.replace("holdout 42:", "holdout 99%:")
    });
}
