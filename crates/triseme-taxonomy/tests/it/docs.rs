//! `docs/table2.md` embeds the current Markdown rendering of the paper's Table 2.

use triseme_taxonomy::{Table2, paper_table1, paper_taxonomies};

#[test]
fn table2_md_embeds_the_current_rendering() {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../docs/table2.md");
    let doc = std::fs::read_to_string(&path).unwrap();
    let begin = "<!-- BEGIN GENERATED: cargo xtask reproduce-table2 --markdown -->\n";
    let end = "<!-- END GENERATED -->";
    let start = doc.find(begin).expect("begin marker") + begin.len();
    let stop = doc.find(end).expect("end marker");
    let expected = Table2::build(&paper_table1(), &paper_taxonomies()).render_markdown();
    assert_eq!(
        &doc[start..stop],
        expected,
        "docs/table2.md is stale: paste the output of `cargo xtask reproduce-table2 --markdown` between the markers"
    );
}
