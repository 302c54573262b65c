//! Plain-text and Markdown renderings of [`Table2`].

use std::fmt::{self, Write as _};

use crate::table2::{Note, Table2, Table2Row};

/// Header of the column with the viseme table's quartets.
pub const MODEL_HEADER: &str = "Nonlinear Model";
/// Header of the inclusion column.
pub const INCLUSION_HEADER: &str = "Inclusion";
/// Header of the "matches closely" column.
pub const CLOSE_HEADER: &str = "Close";

impl Table2Row {
    /// The "Nonlinear Model" cell: the quartets in member order (`----` where missing), then
    /// ` **` when the row carries the paper's `**` note.
    pub fn model_cell(&self) -> String {
        let mut out = self
            .quartets
            .iter()
            .map(|q| q.map_or_else(|| "----".to_owned(), |q| q.to_string()))
            .collect::<Vec<_>>()
            .join(" ");
        if self.matches_no_other() {
            out.push_str(" **");
        }
        out
    }

    /// The "Close" cell: `yes`, `no`, or `n/a` (fewer than two quartets).
    pub fn close_cell(&self) -> &'static str {
        match self.close {
            Some(true) => "yes",
            Some(false) => "no",
            None => "n/a",
        }
    }

    fn cells(&self) -> Vec<String> {
        let mut cells: Vec<String> = self
            .groups
            .iter()
            .map(|g| g.as_ref().map_or_else(|| "-".to_owned(), |g| g.to_string()))
            .collect();
        cells.push(self.model_cell());
        cells.push(self.inclusion.as_ref().map(|i| i.to_string()).unwrap_or_default());
        cells.push(self.close_cell().to_owned());
        cells
    }
}

impl Table2 {
    fn header(&self) -> Vec<String> {
        let mut header: Vec<String> = self.columns.iter().map(|c| c.name.clone()).collect();
        header.extend([MODEL_HEADER, INCLUSION_HEADER, CLOSE_HEADER].map(str::to_owned));
        header
    }

    /// The notes printed under the table: the `*`, `**` and `----` marks that occur, the
    /// criteria of the two annotation columns, and the taxonomies' sources.
    pub fn footnotes(&self) -> Vec<String> {
        let mut notes = Vec::new();
        if self.rows.iter().flat_map(|r| r.groups.iter().flatten()).any(|g| g.context_dependent) {
            notes.push("(*) depends on the vowel context and can thus be further divided [19].".to_owned());
        }
        let distinct: Vec<&str> = self
            .rows
            .iter()
            .filter(|r| r.matches_no_other())
            .flat_map(|r| r.members.iter().map(|p| p.symbol()))
            .collect();
        match distinct.as_slice() {
            [] => {}
            [one] => {
                notes.push(format!("(**) {one} has a specific distribution that matches no other viseme."))
            }
            many => notes.push(format!(
                "(**) {} each have a specific distribution that matches no other viseme.",
                many.join(", ")
            )),
        }
        let missing = self.missing();
        if !missing.is_empty() {
            let names: Vec<&str> = missing.iter().map(|p| p.symbol()).collect();
            notes.push(format!("(----) not in the viseme table: {}.", names.join(", ")));
        }
        notes.push(format!(
            "{INCLUSION_HEADER}: for a group that does not match closely, \"others ⊂ top\" when one member's \
             quartet includes (digit-wise ≥) every other member's and differs from at least one."
        ));
        notes.push(format!(
            "{CLOSE_HEADER}: every pair of members is within one quantisation step (L1 quartet distance ≤ 1); \
             the paper sets these in bold face. n/a: fewer than two quartets."
        ));
        for c in &self.columns {
            notes.push(format!("{}: {}.", c.name, c.citation));
        }
        notes
    }

    /// The plain-text rendering: an aligned table (`|` between columns, `-` for "not in this
    /// taxonomy", `⊂` in UTF-8), a blank line, then the footnotes one per line.
    pub fn render_text(&self) -> String {
        let header = self.header();
        let body: Vec<Vec<String>> = self.rows.iter().map(Table2Row::cells).collect();
        let mut widths: Vec<usize> = header.iter().map(|h| h.chars().count()).collect();
        for row in &body {
            for (w, cell) in widths.iter_mut().zip(row) {
                *w = (*w).max(cell.chars().count());
            }
        }
        let line = |cells: &[String]| {
            let padded: Vec<String> = cells
                .iter()
                .zip(&widths)
                .map(|(c, &w)| format!("{c}{}", " ".repeat(w - c.chars().count())))
                .collect();
            padded.join(" | ").trim_end().to_owned()
        };
        let mut out = String::new();
        out.push_str(&line(&header));
        out.push('\n');
        out.push_str(&widths.iter().map(|&w| "-".repeat(w)).collect::<Vec<_>>().join("-+-"));
        out.push('\n');
        for row in &body {
            out.push_str(&line(row));
            out.push('\n');
        }
        out.push('\n');
        for note in self.footnotes() {
            out.push_str(&note);
            out.push('\n');
        }
        out
    }

    /// The Markdown rendering: a pipe table (quartets of close rows in bold, as in the paper),
    /// then the footnotes as a list. `*` is escaped.
    pub fn render_markdown(&self) -> String {
        let escape = |s: &str| s.replace('*', "\\*").replace('|', "\\|");
        let mut out = String::new();
        let header = self.header();
        let _ = writeln!(out, "| {} |", header.join(" | "));
        let _ = writeln!(out, "|{}|", vec!["---"; header.len()].join("|"));
        for row in &self.rows {
            let mut cells: Vec<String> = row.cells().iter().map(|c| escape(c)).collect();
            let model = self.columns.len();
            if row.close == Some(true) {
                cells[model] = format!("**{}**", cells[model]);
            }
            let _ = writeln!(out, "| {} |", cells.join(" | "));
        }
        out.push('\n');
        for note in self.footnotes() {
            let _ = writeln!(out, "- {}", escape(&note));
        }
        out
    }
}

impl fmt::Display for Table2 {
    /// Same as [`Table2::render_text`].
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.render_text())
    }
}

impl fmt::Display for Note {
    /// `**`, or `----: SH, ZH`.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Note::MatchesNoOther => f.write_str("**"),
            Note::Missing(ps) => {
                f.write_str("----:")?;
                for p in ps {
                    write!(f, " {p}")?;
                }
                Ok(())
            }
        }
    }
}
