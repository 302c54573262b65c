//! The literature's viseme data and the paper's Table 2 comparison.
//!
//! This crate owns:
//!
//! * the paper's Table 1 (phoneme → quartet), bundled from `fixtures/paper/table1.tsv`
//!   ([`paper_table1`]);
//! * the viseme taxonomies Table 2 compares with, bundled from `fixtures/paper/taxonomies.tsv`
//!   ([`paper_taxonomies`]): MPEG-4 (Binnie et al., as used by Yau et al. \[29\]), Owens and
//!   Blazek \[19\], Walden et al. \[26\];
//! * parsers for both formats, from a string or a path, with errors naming the line
//!   ([`parse_table1`], [`parse_taxonomies`], [`load_table1`], [`load_taxonomies`]);
//! * [`Table2`]: the rows of the paper's Table 2 built from any viseme table, annotated by
//!   explicit rules (see [`Table2`] and the functions [`matches_closely`],
//!   [`inclusion`], [`matches_no_other`]), rendered as plain text or Markdown;
//! * [`compare`]: a learned viseme table against a reference one, per phoneme and per group.
//!
//! Design choice: the paper prints Table 2 with hand-made judgements (bold face for "matches
//! closely", inclusion remarks, a `**` note). Here each judgement is a small, documented
//! function of the quartets, so the same table can be rebuilt from a table learned from any
//! corpus and compared with the paper's. The crate knows nothing about LLE, corpora or files
//! other than its own two fixture formats; it never fails on a phoneme missing from a table
//! (it shows `----` and reports it).

mod compare;
mod error;
mod parse;
mod render;
mod table2;
mod taxonomy;

pub use compare::{
    Comparison, DigitAgreement, GroupAgreement, PhonemeAgreement, Separation, compare, compare_with,
    group_separation,
};
pub use error::TaxonomyError;
pub use parse::{
    load_table1, load_taxonomies, paper_table1, paper_taxonomies, parse_table1, parse_taxonomies,
};
pub use render::{CLOSE_HEADER, INCLUSION_HEADER, MODEL_HEADER};
pub use table2::{Column, Inclusion, Note, Table2, Table2Row, inclusion, matches_closely, matches_no_other};
pub use taxonomy::{Taxonomy, VisemeGroup};
