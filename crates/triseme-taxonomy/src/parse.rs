//! Parsing of the two fixture formats: viseme tables (`phoneme<TAB>quartet`) and taxonomy files
//! (`taxonomy` / `group` records). Both are tab-separated, `#` starts a comment line, blank lines
//! are ignored, fields are trimmed, and a trailing `\r` is tolerated.

use std::collections::BTreeMap;
use std::path::Path;

use triseme_core::{Phoneme, Quartet, VisemeTable};

use crate::{Taxonomy, TaxonomyError, VisemeGroup};

/// The paper's Table 1 as bundled in `fixtures/paper/table1.tsv`.
pub(crate) const TABLE1_TSV: &str = include_str!("../../../fixtures/paper/table1.tsv");
/// The paper's Table 2 taxonomies as bundled in `fixtures/paper/taxonomies.tsv`.
pub(crate) const TAXONOMIES_TSV: &str = include_str!("../../../fixtures/paper/taxonomies.tsv");

/// The data rows of a tab-separated text: `(1-based line, trimmed fields)`.
fn rows(text: &str) -> impl Iterator<Item = (usize, Vec<&str>)> {
    text.lines().enumerate().filter_map(|(i, raw)| {
        let line = raw.strip_suffix('\r').unwrap_or(raw);
        let trimmed = line.trim();
        if trimmed.is_empty() || trimmed.starts_with('#') {
            None
        } else {
            Some((i + 1, line.split('\t').map(str::trim).collect()))
        }
    })
}

fn columns(origin: &str, line: usize, fields: &[&str], expected: usize) -> Result<(), TaxonomyError> {
    if fields.len() == expected {
        Ok(())
    } else {
        Err(TaxonomyError::Columns {
            origin: origin.to_owned(),
            line,
            expected,
            found: fields.len(),
            text: fields.join("\t"),
        })
    }
}

fn phoneme(origin: &str, line: usize, label: &str) -> Result<Phoneme, TaxonomyError> {
    // `Phoneme::parse_label` reads the empty label as silence; in these files it is a mistake.
    if label.is_empty() {
        return Err(TaxonomyError::EmptyField { origin: origin.to_owned(), line, field: "phoneme" });
    }
    Phoneme::parse_label(label).map_err(|error| TaxonomyError::Phoneme {
        origin: origin.to_owned(),
        line,
        error,
    })
}

fn read(path: &Path) -> Result<String, TaxonomyError> {
    std::fs::read_to_string(path).map_err(|error| TaxonomyError::Io { path: path.to_owned(), error })
}

/// The paper's Table 1: 45 phonemes (including `PIT` and `SIL`) and their quartets.
pub fn paper_table1() -> VisemeTable {
    parse_table1(TABLE1_TSV, "fixtures/paper/table1.tsv").expect("the bundled Table 1 fixture parses")
}

/// The taxonomies the paper's Table 2 compares with, in its column order: MPEG-4 (Binnie et
/// al., as used by Yau et al. \[29\]), Owens and Blazek \[19\], Walden et al. \[26\].
pub fn paper_taxonomies() -> Vec<Taxonomy> {
    parse_taxonomies(TAXONOMIES_TSV, "fixtures/paper/taxonomies.tsv")
        .expect("the bundled taxonomy fixture parses")
}

/// Parses a viseme table: rows `phoneme<TAB>quartet`, optionally preceded by the header row
/// `phoneme<TAB>quartet`. `origin` names the text in errors (a path, or e.g. `"<stdin>"`).
///
/// Phoneme labels are read with [`Phoneme::parse_label`] (case-insensitive, stress digits
/// stripped). A phoneme listed twice, a malformed quartet, a wrong column count or an input
/// without rows is an error naming the line.
pub fn parse_table1(text: &str, origin: &str) -> Result<VisemeTable, TaxonomyError> {
    let mut table = VisemeTable::new();
    let mut first_line: BTreeMap<Phoneme, usize> = BTreeMap::new();
    for (index, (line, fields)) in rows(text).enumerate() {
        if index == 0
            && fields.len() == 2
            && fields[0].eq_ignore_ascii_case("phoneme")
            && fields[1].eq_ignore_ascii_case("quartet")
        {
            continue;
        }
        columns(origin, line, &fields, 2)?;
        let p = phoneme(origin, line, fields[0])?;
        let q: Quartet = fields[1].parse().map_err(|error| TaxonomyError::Quartet {
            origin: origin.to_owned(),
            line,
            error,
        })?;
        if let Some(&first) = first_line.get(&p) {
            return Err(TaxonomyError::DuplicatePhoneme {
                origin: origin.to_owned(),
                line,
                phoneme: p,
                first_line: first,
            });
        }
        first_line.insert(p, line);
        table.insert(p, q);
    }
    if table.is_empty() {
        return Err(TaxonomyError::Empty { origin: origin.to_owned() });
    }
    Ok(table)
}

/// Reads a viseme table file (see [`parse_table1`]); errors name the path.
pub fn load_table1(path: &Path) -> Result<VisemeTable, TaxonomyError> {
    parse_table1(&read(path)?, &path.display().to_string())
}

/// Parses a taxonomy file.
///
/// * `taxonomy<TAB>ID<TAB>COLUMN HEADER<TAB>CITATION` declares a taxonomy; the result keeps
///   declaration order.
/// * `group<TAB>ID<TAB>MEMBERS<TAB>FLAG` adds a group to the taxonomy `ID` declared earlier;
///   `MEMBERS` are comma-separated phoneme labels, `FLAG` is `*` (depends on the vowel
///   context) or `-`.
///
/// Errors name the line: an unknown record kind, an undeclared or repeated id, an empty field
/// or member, a phoneme in two groups of one taxonomy, a taxonomy without groups, no rows.
pub fn parse_taxonomies(text: &str, origin: &str) -> Result<Vec<Taxonomy>, TaxonomyError> {
    let mut taxonomies: Vec<Taxonomy> = Vec::new();
    let mut declared_on: Vec<usize> = Vec::new();
    // Per taxonomy: phoneme → line of the group that holds it.
    let mut seen: Vec<BTreeMap<Phoneme, usize>> = Vec::new();
    for (line, fields) in rows(text) {
        match fields[0] {
            "taxonomy" => {
                columns(origin, line, &fields, 4)?;
                let (id, name, citation) = (fields[1], fields[2], fields[3]);
                for (field, value) in [("taxonomy id", id), ("column header", name), ("citation", citation)] {
                    if value.is_empty() {
                        return Err(TaxonomyError::EmptyField { origin: origin.to_owned(), line, field });
                    }
                }
                if let Some(t) = taxonomies.iter().position(|t| t.id == id) {
                    return Err(TaxonomyError::DuplicateTaxonomy {
                        origin: origin.to_owned(),
                        line,
                        id: id.to_owned(),
                        first_line: declared_on[t],
                    });
                }
                taxonomies.push(Taxonomy {
                    id: id.to_owned(),
                    name: name.to_owned(),
                    citation: citation.to_owned(),
                    groups: Vec::new(),
                });
                declared_on.push(line);
                seen.push(BTreeMap::new());
            }
            "group" => {
                columns(origin, line, &fields, 4)?;
                let (id, members_text, flag) = (fields[1], fields[2], fields[3]);
                let Some(t) = taxonomies.iter().position(|t| t.id == id) else {
                    return Err(TaxonomyError::UnknownTaxonomy {
                        origin: origin.to_owned(),
                        line,
                        id: id.to_owned(),
                    });
                };
                let context_dependent = match flag {
                    "*" => true,
                    "-" => false,
                    _ => {
                        return Err(TaxonomyError::Flag {
                            origin: origin.to_owned(),
                            line,
                            flag: flag.to_owned(),
                        });
                    }
                };
                let mut members = Vec::new();
                for label in members_text.split(',').map(str::trim) {
                    if label.is_empty() {
                        return Err(TaxonomyError::EmptyMember {
                            origin: origin.to_owned(),
                            line,
                            members: members_text.to_owned(),
                        });
                    }
                    let p = phoneme(origin, line, label)?;
                    if let Some(&first_line) = seen[t].get(&p) {
                        return Err(TaxonomyError::Overlap {
                            origin: origin.to_owned(),
                            line,
                            phoneme: p,
                            taxonomy: id.to_owned(),
                            first_line,
                        });
                    }
                    seen[t].insert(p, line);
                    members.push(p);
                }
                taxonomies[t].groups.push(VisemeGroup { members, context_dependent });
            }
            other => {
                return Err(TaxonomyError::UnknownRecord {
                    origin: origin.to_owned(),
                    line,
                    kind: other.to_owned(),
                });
            }
        }
    }
    if taxonomies.is_empty() {
        return Err(TaxonomyError::Empty { origin: origin.to_owned() });
    }
    if let Some(t) = taxonomies.iter().position(|t| t.groups.is_empty()) {
        return Err(TaxonomyError::NoGroups {
            origin: origin.to_owned(),
            line: declared_on[t],
            id: taxonomies[t].id.clone(),
        });
    }
    Ok(taxonomies)
}

/// Reads a taxonomy file (see [`parse_taxonomies`]); errors name the path.
pub fn load_taxonomies(path: &Path) -> Result<Vec<Taxonomy>, TaxonomyError> {
    parse_taxonomies(&read(path)?, &path.display().to_string())
}
