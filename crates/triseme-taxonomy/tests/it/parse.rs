//! Parsing the two fixture formats: round trips and errors that name the line.

use triseme_core::Phoneme;
use triseme_taxonomy::{
    TaxonomyError, load_table1, load_taxonomies, paper_table1, paper_taxonomies, parse_table1,
    parse_taxonomies,
};

fn workspace_file(rel: &str) -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../..").join(rel)
}

#[test]
fn the_fixture_files_load_from_disk_like_the_bundled_copies() {
    assert_eq!(load_table1(&workspace_file("fixtures/paper/table1.tsv")).unwrap(), paper_table1());
    assert_eq!(
        load_taxonomies(&workspace_file("fixtures/paper/taxonomies.tsv")).unwrap(),
        paper_taxonomies()
    );
}

#[test]
fn table1_accepts_comments_blank_lines_crlf_and_no_header() {
    let t = parse_table1("# comment\n\nah\t1112\r\nW\t6111\n", "x").unwrap();
    assert_eq!(t.len(), 2);
    assert_eq!(t.get(Phoneme::AH).unwrap().to_string(), "1112");
}

fn table1_error(text: &str) -> String {
    parse_table1(text, "t.tsv").unwrap_err().to_string()
}

#[test]
fn table1_errors_name_the_file_and_line() {
    assert_eq!(
        table1_error("phoneme\tquartet\nAH\t1112\nQQ\t1111\n"),
        "t.tsv, line 3: unknown phoneme label \"QQ\" (expected an ARPAbet symbol such as AH, AH0 or a silence label such as sil)"
    );
    assert_eq!(
        table1_error("# c\nAH\t1172\n"),
        "t.tsv, line 2: quartet \"1172\": '7' at position 3 is not a digit 0..=6"
    );
    assert_eq!(table1_error("AH\t111\n"), "t.tsv, line 1: quartet \"111\" must have exactly 4 digits");
    assert_eq!(
        table1_error("AH 1112\n"),
        "t.tsv, line 1: expected 2 tab-separated columns, found 1 in \"AH 1112\""
    );
    assert_eq!(
        table1_error("AH\t1112\nB\t2113\nah\t1111\n"),
        "t.tsv, line 3: phoneme AH already has a quartet on line 1"
    );
    assert_eq!(table1_error("\t1112\n"), "t.tsv, line 1: the phoneme field is empty");
    assert_eq!(table1_error("# nothing\n\n"), "t.tsv: no data rows");
    assert_eq!(table1_error("phoneme\tquartet\n"), "t.tsv: no data rows");
}

#[test]
fn a_missing_file_is_an_io_error_naming_the_path() {
    let err = load_table1(std::path::Path::new("/nonexistent/table1.tsv")).unwrap_err();
    assert!(matches!(err, TaxonomyError::Io { .. }));
    assert!(err.to_string().starts_with("cannot read /nonexistent/table1.tsv: "), "{err}");
}

const HEAD: &str = "taxonomy\ta\tA\t[1] A\n";

fn tax_error(body: &str) -> String {
    parse_taxonomies(&format!("{HEAD}{body}"), "tax.tsv").unwrap_err().to_string()
}

#[test]
fn taxonomies_parse_groups_in_order_with_flags() {
    let t = parse_taxonomies(&format!("{HEAD}group\ta\tp, b ,M\t-\ngroup\ta\tW\t*\n"), "x").unwrap();
    assert_eq!(t.len(), 1);
    assert_eq!(t[0].groups.len(), 2);
    assert_eq!(t[0].groups[0].to_string(), "/P,B,M/");
    assert_eq!(t[0].groups[1].to_string(), "/W/*");
    assert_eq!(t[0].group_of(Phoneme::B), Some(&t[0].groups[0]));
}

#[test]
fn taxonomy_errors_name_the_file_and_line() {
    assert_eq!(
        tax_error("grup\ta\tP\t-\n"),
        "tax.tsv, line 2: unknown record kind \"grup\" (expected \"taxonomy\" or \"group\")"
    );
    assert_eq!(tax_error("group\tb\tP\t-\n"), "tax.tsv, line 2: group refers to undeclared taxonomy \"b\"");
    assert_eq!(
        tax_error("group\ta\tP\t+\n"),
        "tax.tsv, line 2: flag \"+\" must be \"*\" (depends on the vowel context) or \"-\""
    );
    assert_eq!(tax_error("group\ta\tP,,B\t-\n"), "tax.tsv, line 2: empty member in group \"P,,B\"");
    assert_eq!(tax_error("group\ta\t\t-\n"), "tax.tsv, line 2: empty member in group \"\"");
    assert_eq!(
        tax_error("group\ta\tP,B\t-\n\ngroup\ta\tM,P\t-\n"),
        "tax.tsv, line 4: phoneme P is already in a group of taxonomy \"a\" on line 2"
    );
    assert_eq!(
        tax_error("group\ta\tP,XX\t-\n"),
        "tax.tsv, line 2: unknown phoneme label \"XX\" (expected an ARPAbet symbol such as AH, AH0 or a silence label such as sil)"
    );
    assert_eq!(
        tax_error("group\ta\tP\n"),
        "tax.tsv, line 2: expected 4 tab-separated columns, found 3 in \"group\\ta\\tP\""
    );
    assert_eq!(
        tax_error("group\ta\tP\t-\ntaxonomy\ta\tB\t[2] B\n"),
        "tax.tsv, line 3: taxonomy \"a\" is already declared on line 1"
    );
    assert_eq!(tax_error("taxonomy\tb\t\t[2] B\n"), "tax.tsv, line 2: the column header field is empty");
    assert_eq!(
        tax_error("group\ta\tP\t-\ntaxonomy\tb\tB\t[2] B\n"),
        "tax.tsv, line 3: taxonomy \"b\" has no groups"
    );
    assert_eq!(
        parse_taxonomies("# only a comment\n", "tax.tsv").unwrap_err().to_string(),
        "tax.tsv: no data rows"
    );
}
