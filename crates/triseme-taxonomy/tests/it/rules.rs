//! The annotation rules, one at a time, on small hand-made tables.

use triseme_core::{Phoneme, Quartet};
use triseme_taxonomy::{
    Inclusion, Note, Table2, Taxonomy, VisemeGroup, inclusion, matches_closely, matches_no_other,
    paper_table1, paper_taxonomies,
};

use crate::{ps, table};

fn q(s: &str) -> Quartet {
    s.parse().unwrap()
}

fn taxonomy(id: &str, groups: &[(&[&str], bool)]) -> Taxonomy {
    Taxonomy {
        id: id.to_owned(),
        name: id.to_uppercase(),
        citation: format!("[0] {id}"),
        groups: groups.iter().map(|&(m, flag)| VisemeGroup::new(ps(m), flag)).collect(),
    }
}

#[test]
fn close_means_every_pair_within_one_step() {
    assert_eq!(matches_closely(&[q("2113"), q("2113"), q("2123")]), Some(true));
    assert_eq!(matches_closely(&[q("2122"), q("2122")]), Some(true));
    // Each neighbour within one step is not enough: 2112 and 2132 are two steps apart.
    assert_eq!(matches_closely(&[q("2112"), q("2122"), q("2132")]), Some(false));
    // Two digits off by one each is an L1 distance of 2.
    assert_eq!(matches_closely(&[q("1111"), q("2211")]), Some(false));
    assert_eq!(matches_closely(&[q("6111")]), None);
    assert_eq!(matches_closely(&[]), None);
}

#[test]
fn inclusion_names_the_including_member_and_the_others_in_order() {
    let m = |rows: &[(&str, &str)]| -> Vec<(Phoneme, Quartet)> {
        rows.iter().map(|&(p, s)| (p.parse().unwrap(), q(s))).collect()
    };
    assert_eq!(
        inclusion(&m(&[("CH", "1011"), ("JH", "1312"), ("SH", "0212")])),
        Some(Inclusion { included: ps(&["CH", "SH"]), top: Phoneme::JH })
    );
    assert_eq!(inclusion(&m(&[("F", "1111"), ("V", "3112")])).unwrap().to_string(), "F ⊂ V");
    // No member includes all others (K,G,N,L).
    assert_eq!(inclusion(&m(&[("K", "2222"), ("G", "2411"), ("N", "2122"), ("L", "2122")])), None);
    // Identical quartets: nothing to annotate.
    assert_eq!(inclusion(&m(&[("TH", "2122"), ("DH", "2122")])), None);
    // A tie at the top: the first including member in member order is the top.
    assert_eq!(
        inclusion(&m(&[("AA", "1111"), ("B", "2222"), ("K", "2222")])).unwrap().to_string(),
        "AA + K ⊂ B"
    );
    assert_eq!(inclusion(&m(&[("W", "6111")])), None);
}

#[test]
fn close_groups_get_no_inclusion_annotation() {
    // P,B ⊂ M holds digit-wise, but the group matches closely, so the paper writes nothing.
    let t2 = Table2::build(&paper_table1(), &paper_taxonomies());
    assert_eq!(t2.rows[0].members, ps(&["P", "B", "M"]));
    assert_eq!(t2.rows[0].close, Some(true));
    assert_eq!(t2.rows[0].inclusion, None);
    assert!(
        inclusion(&[(Phoneme::P, q("2113")), (Phoneme::B, q("2113")), (Phoneme::M, q("2123"))]).is_some()
    );
}

#[test]
fn singleton_note_needs_a_quartet_included_in_no_other() {
    let t = paper_table1();
    assert!(matches_no_other(&t, Phoneme::W));
    // R = 3212 ⊂ 3312 = Y.
    assert!(!matches_no_other(&t, Phoneme::R));
    // An identical quartet elsewhere counts as included.
    let twins = table(&[("W", "6111"), ("R", "6111")]);
    assert!(!matches_no_other(&twins, Phoneme::W));
    // A missing phoneme gets no note.
    assert!(!matches_no_other(&table(&[("R", "3212")]), Phoneme::W));
    // Only singletons carry the note, even when the group's quartets match nothing else.
    let t2 =
        Table2::build(&table(&[("W", "6111"), ("R", "5000")]), &[taxonomy("x", &[(&["W", "R"], false)])]);
    assert!(!t2.rows[0].matches_no_other());
}

#[test]
fn missing_phonemes_show_dashes_and_are_reported() {
    // The GRID corpus has no SH and no ZH.
    let mut t = paper_table1();
    let without: triseme_core::VisemeTable =
        t.iter().filter(|(p, _)| !matches!(p, Phoneme::SH | Phoneme::ZH)).collect();
    t = without;
    let t2 = Table2::build(&t, &paper_taxonomies());
    assert_eq!(t2.rows.len(), 15);
    let ch = &t2.rows[10];
    assert_eq!(ch.model_cell(), "1011 1312 ----");
    assert_eq!(ch.missing(), ps(&["SH"]).as_slice());
    // The annotations use the members that are present.
    assert_eq!(ch.inclusion.as_ref().unwrap().to_string(), "CH ⊂ JH");
    let chzh = &t2.rows[11];
    assert_eq!(chzh.model_cell(), "1011 1312 ---- ----");
    assert_eq!(chzh.notes, vec![Note::Missing(ps(&["SH", "ZH"]))]);
    assert_eq!(t2.missing(), ps(&["SH", "ZH"]));
    assert!(t2.render_text().contains("(----) not in the viseme table: SH, ZH."));
}

#[test]
fn an_empty_table_builds_every_row_without_annotations() {
    let t2 = Table2::build(&triseme_core::VisemeTable::new(), &paper_taxonomies());
    assert_eq!(t2.rows.len(), 15);
    for row in &t2.rows {
        assert!(row.quartets.iter().all(Option::is_none));
        assert_eq!((row.close, &row.inclusion), (None, &None));
        assert_eq!(row.missing(), row.members.as_slice());
    }
    assert_eq!(t2.rows[12].model_cell(), "----");
}

#[test]
fn identical_groups_share_a_row_and_partial_covers_wait_for_their_members() {
    let a = taxonomy("a", &[(&["P", "B"], false), (&["F"], false), (&["V"], false)]);
    let b = taxonomy("b", &[(&["F", "V"], true), (&["B", "P"], false)]);
    let c = taxonomy("c", &[(&["F", "V"], false), (&["ZH"], false)]);
    let t2 = Table2::build(&paper_table1(), &[a, b, c]);
    let layout: Vec<Vec<String>> = t2
        .rows
        .iter()
        .map(|r| r.groups.iter().map(|g| g.as_ref().map_or("-".to_owned(), |g| g.to_string())).collect())
        .collect();
    assert_eq!(
        layout,
        vec![
            vec!["/P,B/", "/B,P/", "-"],
            vec!["/F/", "-", "-"],
            vec!["/V/", "-", "-"],
            vec!["-", "/F,V/*", "/F,V/"],
            // A group with no phoneme in the first taxonomy comes last.
            vec!["-", "-", "/ZH/"],
        ]
    );
    // Row members follow the first group on the row.
    assert_eq!(t2.rows[0].members, ps(&["P", "B"]));
}

#[test]
fn no_taxonomies_no_rows() {
    let t2 = Table2::build(&paper_table1(), &[]);
    assert!(t2.rows.is_empty() && t2.columns.is_empty());
}
