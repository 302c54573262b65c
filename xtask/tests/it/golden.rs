//! `reproduce-table2 --check`: the logic that compares the golden file with what would be
//! written.

use std::fs;

use xtask::fsutil::TempDir;
use xtask::table2::{DEFAULT_GOLDEN, DEFAULT_TABLE, GoldenStatus, TAXONOMIES, check_golden, golden_text};

use crate::root;

fn expected() -> String {
    let r = root();
    golden_text(&r.join(DEFAULT_TABLE), &r.join(TAXONOMIES), &r).unwrap()
}

#[test]
fn the_committed_golden_file_is_what_reproduce_table2_writes() {
    let status = check_golden(&root().join(DEFAULT_GOLDEN), &expected(), "golden").unwrap();
    assert_eq!(status, GoldenStatus::UpToDate);
}

#[test]
fn golden_text_names_its_sources_and_holds_the_15_rows() {
    let text = expected();
    assert!(text.starts_with("# The paper's Table 2"));
    assert!(text.contains("fixtures/paper/table1.tsv and the taxonomies in fixtures/paper/taxonomies.tsv"));
    assert!(text.contains("\n/F,V/                  | /F,V/            | /F,V/              | 1111 3112"));
    let rows = text.lines().filter(|l| l.contains(" | ") && !l.starts_with("MPEG-4")).count();
    assert_eq!(rows, 15);
}

#[test]
fn check_passes_on_a_fresh_file_and_fails_with_a_diff_on_an_edited_one() {
    let tmp = TempDir::new("golden").unwrap();
    let golden = tmp.path().join("table2.txt");
    let text = expected();
    assert_eq!(check_golden(&golden, &text, "g").unwrap(), GoldenStatus::Missing);

    fs::write(&golden, &text).unwrap();
    assert_eq!(check_golden(&golden, &text, "g").unwrap(), GoldenStatus::UpToDate);

    // Someone "fixes" the golden file by hand.
    let edited = text.replace("| F ⊂ V ", "| V ⊂ F ");
    assert_ne!(edited, text);
    fs::write(&golden, &edited).unwrap();
    let GoldenStatus::Differs { diff } = check_golden(&golden, &text, "g").unwrap() else {
        panic!("an edited golden file must not pass");
    };
    assert!(diff.starts_with("--- g (committed)\n+++ g (generated)\n@@ -"), "{diff}");
    let minus: Vec<&str> = diff.lines().filter(|l| l.starts_with('-') && !l.starts_with("---")).collect();
    let plus: Vec<&str> = diff.lines().filter(|l| l.starts_with('+') && !l.starts_with("+++")).collect();
    assert_eq!(minus.len(), 1, "{diff}");
    assert_eq!(plus.len(), 1, "{diff}");
    assert!(minus[0].contains("V ⊂ F") && plus[0].contains("F ⊂ V"), "{diff}");

    // A change in the viseme table changes what would be written: the old golden file fails.
    fs::write(&golden, &text).unwrap();
    let table = tmp.path().join("table1.tsv");
    let changed = fs::read_to_string(root().join(DEFAULT_TABLE)).unwrap().replace("V\t3112", "V\t1111");
    fs::write(&table, changed).unwrap();
    let new_text = golden_text(&table, &root().join(TAXONOMIES), &root()).unwrap();
    assert!(matches!(check_golden(&golden, &new_text, "g").unwrap(), GoldenStatus::Differs { .. }));
}
