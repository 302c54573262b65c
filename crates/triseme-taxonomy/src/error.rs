//! The crate's error type: everything a user can get wrong in a viseme table or a taxonomy file.

use std::path::PathBuf;

use triseme_core::{Phoneme, PhonemeError, QuartetError};

/// A viseme table or taxonomy file that cannot be read or parsed.
///
/// Every parse error names its origin (the file path, or the name the caller gave a string)
/// and the 1-based line.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum TaxonomyError {
    /// The file could not be read.
    #[error("cannot read {}: {error}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The operating system's error.
        error: std::io::Error,
    },
    /// A row does not have the expected number of tab-separated columns.
    #[error("{origin}, line {line}: expected {expected} tab-separated columns, found {found} in {text:?}")]
    Columns {
        /// File path or caller-given name.
        origin: String,
        /// 1-based line.
        line: usize,
        /// Columns this kind of row has.
        expected: usize,
        /// Columns found.
        found: usize,
        /// The row as written.
        text: String,
    },
    /// A field that must name a phoneme does not.
    #[error("{origin}, line {line}: {error}")]
    Phoneme {
        /// File path or caller-given name.
        origin: String,
        /// 1-based line.
        line: usize,
        /// Why the label is not a phoneme.
        error: PhonemeError,
    },
    /// A quartet field is not four digits `0..=6`.
    #[error("{origin}, line {line}: {error}")]
    Quartet {
        /// File path or caller-given name.
        origin: String,
        /// 1-based line.
        line: usize,
        /// Why the field is not a quartet.
        error: QuartetError,
    },
    /// A phoneme has a second row in a viseme table.
    #[error("{origin}, line {line}: phoneme {phoneme} already has a quartet on line {first_line}")]
    DuplicatePhoneme {
        /// File path or caller-given name.
        origin: String,
        /// 1-based line of the second row.
        line: usize,
        /// The repeated phoneme.
        phoneme: Phoneme,
        /// 1-based line of the first row.
        first_line: usize,
    },
    /// The input has no data rows.
    #[error("{origin}: no data rows")]
    Empty {
        /// File path or caller-given name.
        origin: String,
    },
    /// A taxonomy file row is neither `taxonomy` nor `group`.
    #[error("{origin}, line {line}: unknown record kind {kind:?} (expected \"taxonomy\" or \"group\")")]
    UnknownRecord {
        /// File path or caller-given name.
        origin: String,
        /// 1-based line.
        line: usize,
        /// The first column as written.
        kind: String,
    },
    /// A required field is empty.
    #[error("{origin}, line {line}: the {field} field is empty")]
    EmptyField {
        /// File path or caller-given name.
        origin: String,
        /// 1-based line.
        line: usize,
        /// Which field (e.g. `"phoneme"`, `"taxonomy id"`).
        field: &'static str,
    },
    /// A taxonomy id is declared twice.
    #[error("{origin}, line {line}: taxonomy {id:?} is already declared on line {first_line}")]
    DuplicateTaxonomy {
        /// File path or caller-given name.
        origin: String,
        /// 1-based line of the second declaration.
        line: usize,
        /// The repeated id.
        id: String,
        /// 1-based line of the first declaration.
        first_line: usize,
    },
    /// A group names a taxonomy that was not declared before it.
    #[error("{origin}, line {line}: group refers to undeclared taxonomy {id:?}")]
    UnknownTaxonomy {
        /// File path or caller-given name.
        origin: String,
        /// 1-based line.
        line: usize,
        /// The taxonomy id as written.
        id: String,
    },
    /// A group's flag column is neither `*` nor `-`.
    #[error("{origin}, line {line}: flag {flag:?} must be \"*\" (depends on the vowel context) or \"-\"")]
    Flag {
        /// File path or caller-given name.
        origin: String,
        /// 1-based line.
        line: usize,
        /// The flag as written.
        flag: String,
    },
    /// A group has no members, or an empty member between commas.
    #[error("{origin}, line {line}: empty member in group {members:?}")]
    EmptyMember {
        /// File path or caller-given name.
        origin: String,
        /// 1-based line.
        line: usize,
        /// The members column as written.
        members: String,
    },
    /// A phoneme appears twice in one taxonomy (in one group or in two).
    #[error(
        "{origin}, line {line}: phoneme {phoneme} is already in a group of taxonomy {taxonomy:?} on line {first_line}"
    )]
    Overlap {
        /// File path or caller-given name.
        origin: String,
        /// 1-based line.
        line: usize,
        /// The repeated phoneme.
        phoneme: Phoneme,
        /// The taxonomy id.
        taxonomy: String,
        /// 1-based line of its first group.
        first_line: usize,
    },
    /// A declared taxonomy has no groups.
    #[error("{origin}, line {line}: taxonomy {id:?} has no groups")]
    NoGroups {
        /// File path or caller-given name.
        origin: String,
        /// 1-based line of the declaration.
        line: usize,
        /// The taxonomy id.
        id: String,
    },
}
