//! Shared fixtures: a hand-copied subset of the paper's Table 1.

use triseme_core::{Phoneme, Quartet, VisemeTable};

/// `q("2113")`.
pub fn q(text: &str) -> Quartet {
    text.parse().expect("valid quartet literal")
}

/// Rows of the paper's Table 1 (hand-copied from the paper; a subset, not the whole table).
pub const TABLE1_ROWS: &[(&str, &[Phoneme])] = {
    use Phoneme::*;
    &[
        ("0000", &[PIT]),
        ("0002", &[ZH]),
        ("1011", &[CH]),
        ("1111", &[F]),
        ("1112", &[AH]),
        ("1122", &[AE]),
        ("1123", &[D]),
        ("2113", &[P, B]),
        ("2122", &[TH, L, N, S, IY, DH]),
        ("2123", &[M]),
        ("2222", &[K, T]),
        ("2223", &[SIL]),
        ("3112", &[V]),
        ("6111", &[W]),
    ]
};

/// The subset of Table 1 above as a table.
pub fn table1_subset() -> VisemeTable {
    TABLE1_ROWS
        .iter()
        .flat_map(|&(quartet, phonemes)| phonemes.iter().map(move |&p| (p, q(quartet))))
        .collect()
}
