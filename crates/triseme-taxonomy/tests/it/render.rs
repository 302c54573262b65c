//! The plain-text and Markdown renderings.

use triseme_taxonomy::{Table2, paper_table1, paper_taxonomies};

fn paper() -> Table2 {
    Table2::build(&paper_table1(), &paper_taxonomies())
}

#[test]
fn text_rendering_has_a_header_a_rule_15_rows_and_footnotes() {
    let text = paper().render_text();
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(
        lines[0],
        "MPEG-4 (Binnie et al.) | Owens and Blazek | Walden et al.      | Nonlinear Model                         | Inclusion         | Close"
    );
    assert!(lines[1].chars().all(|c| c == '-' || c == '+'), "{}", lines[1]);
    assert_eq!(
        lines[3],
        "/F,V/                  | /F,V/            | /F,V/              | 1111 3112                               | F ⊂ V             | no"
    );
    assert_eq!(
        lines[14],
        "/W/                    | -                | -                  | 6111 **                                 |                   | n/a"
    );
    assert_eq!(lines[17], "");
    assert_eq!(lines[18], "(*) depends on the vowel context and can thus be further divided [19].");
    assert_eq!(lines[19], "(**) W has a specific distribution that matches no other viseme.");
    assert!(lines.iter().all(|l| l.trim_end() == *l), "no trailing spaces");
    // Every table line has the same number of columns.
    for l in &lines[..17] {
        let bars = l.matches(" | ").count() + l.matches("-+-").count();
        assert_eq!(bars, 5, "{l}");
    }
    assert!(text.ends_with("Walden et al.: [26] Walden et al. 1981, as reported in [19].\n"));
    assert_eq!(text, paper().to_string());
}

#[test]
fn markdown_rendering_bolds_close_rows_and_escapes_stars() {
    let md = paper().render_markdown();
    let lines: Vec<&str> = md.lines().collect();
    assert_eq!(
        lines[0],
        "| MPEG-4 (Binnie et al.) | Owens and Blazek | Walden et al. | Nonlinear Model | Inclusion | Close |"
    );
    assert_eq!(lines[1], "|---|---|---|---|---|---|");
    assert_eq!(lines[2], "| /P,B,M/ | /P,B,M/ | /P,B,M/ | **2113 2113 2123** |  | yes |");
    assert_eq!(lines[7], "| - | /T,D,S,Z/\\* | - | 2222 1123 2122 1032 |  | no |");
    assert_eq!(lines[14], "| /W/ | - | - | 6111 \\*\\* |  | n/a |");
    assert_eq!(lines.iter().filter(|l| l.starts_with("| ")).count(), 16);
    assert!(md.contains("- (\\*) depends on the vowel context"));
}
