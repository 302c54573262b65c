//! Table 2 built from the paper's Table 1 equals the paper's Table 2, row by row.

use triseme_core::Phoneme;
use triseme_taxonomy::{Note, Table2, paper_table1, paper_taxonomies};

/// The paper's Table 2, typed by hand from the paper: the three taxonomy columns (`-` where a
/// taxonomy has no group on the row), the "Nonlinear Model" quartets, the inclusion remark and
/// the bold face ("matches closely"; `None` for singletons).
/// `(MPEG-4, Owens and Blazek, Walden et al., quartets, inclusion, close)`.
type PaperRow = (&'static str, &'static str, &'static str, &'static str, &'static str, Option<bool>);

const PAPER_TABLE2: &[PaperRow] = &[
    ("/P,B,M/", "/P,B,M/", "/P,B,M/", "2113 2113 2123", "", Some(true)),
    ("/F,V/", "/F,V/", "/F,V/", "1111 3112", "F ⊂ V", Some(false)),
    ("/TH,DH/", "/TH,DH/", "/TH,DH/", "2122 2122", "", Some(true)),
    ("/T,D/", "-", "-", "2222 1123", "", Some(false)),
    ("/S,Z/", "-", "-", "2122 1032", "", Some(false)),
    ("-", "/T,D,S,Z/*", "-", "2222 1123 2122 1032", "", Some(false)),
    ("/K,G/", "-", "-", "2222 2411", "", Some(false)),
    ("/N,L/", "-", "-", "2122 2122", "", Some(true)),
    ("-", "/K,G,N,L/*", "-", "2222 2411 2122 2122", "", Some(false)),
    ("-", "-", "/T,D,S,Z,K,G,N,L/*", "2222 1123 2122 1032 2222 2411 2122 2122", "", Some(false)),
    ("/CH,JH,SH/", "-", "-", "1011 1312 0212", "CH + SH ⊂ JH", Some(false)),
    ("-", "/CH,JH,SH,ZH/*", "/CH,JH,SH,ZH/*", "1011 1312 0212 0002", "CH + SH + ZH ⊂ JH", Some(false)),
    ("/W/", "-", "-", "6111 **", "", None),
    ("/R/", "-", "-", "3212", "", None),
    ("-", "/W,R/*", "/W,R/*", "6111 3212", "", Some(false)),
];

#[test]
fn paper_table1_has_45_phonemes_with_the_decoded_quartets() {
    let t = paper_table1();
    assert_eq!(t.len(), 45);
    for (p, q) in
        [("PIT", "0000"), ("W", "6111"), ("Y", "3312"), ("EY", "3331"), ("SIL", "2223"), ("AO", "2112")]
    {
        assert_eq!(t.get(p.parse().unwrap()).unwrap().to_string(), q, "{p}");
    }
    assert_eq!(t.get(Phoneme::PIT), Some(triseme_core::Quartet::PIT));
}

#[test]
fn table2_from_table1_equals_the_paper() {
    let t2 = Table2::build(&paper_table1(), &paper_taxonomies());
    let names: Vec<&str> = t2.columns.iter().map(|c| c.name.as_str()).collect();
    assert_eq!(names, ["MPEG-4 (Binnie et al.)", "Owens and Blazek", "Walden et al."]);
    assert_eq!(t2.rows.len(), PAPER_TABLE2.len());
    for (i, (row, &(mpeg, owens, walden, quartets, inclusion, close))) in
        t2.rows.iter().zip(PAPER_TABLE2).enumerate()
    {
        let groups: Vec<String> =
            row.groups.iter().map(|g| g.as_ref().map_or("-".to_owned(), |g| g.to_string())).collect();
        assert_eq!(groups, [mpeg, owens, walden], "row {}", i + 1);
        assert_eq!(row.model_cell(), quartets, "row {}", i + 1);
        assert_eq!(
            row.inclusion.as_ref().map(|x| x.to_string()).unwrap_or_default(),
            inclusion,
            "row {}",
            i + 1
        );
        assert_eq!(row.close, close, "row {}", i + 1);
    }
    assert!(t2.missing().is_empty());
}

#[test]
fn only_w_carries_the_double_star_note() {
    let t2 = Table2::build(&paper_table1(), &paper_taxonomies());
    let noted: Vec<String> =
        t2.rows.iter().filter(|r| r.notes.contains(&Note::MatchesNoOther)).map(|r| r.model_cell()).collect();
    assert_eq!(noted, ["6111 **"]);
}

#[test]
fn paper_taxonomies_are_the_three_of_table2() {
    let tax = paper_taxonomies();
    let ids: Vec<&str> = tax.iter().map(|t| t.id.as_str()).collect();
    assert_eq!(ids, ["mpeg4", "owens", "walden"]);
    let counts: Vec<usize> = tax.iter().map(|t| t.groups.len()).collect();
    assert_eq!(counts, [10, 7, 6]);
    // Only Owens and Blazek and Walden et al. flag groups as vowel-context dependent.
    let flagged: Vec<usize> =
        tax.iter().map(|t| t.groups.iter().filter(|g| g.context_dependent).count()).collect();
    assert_eq!(flagged, [0, 4, 3]);
    assert!(
        tax[0].citation.contains("[29]")
            && tax[1].citation.contains("[19]")
            && tax[2].citation.contains("[26]")
    );
}
