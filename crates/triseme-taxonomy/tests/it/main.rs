//! Integration tests of `triseme-taxonomy`: the paper's Table 2 reproduced exactly, the
//! annotation rules, parsing errors, rendering and the learned-vs-reference comparison.

mod compare;
mod docs;
mod paper;
mod parse;
mod properties;
mod render;
mod rules;

use triseme_core::{Phoneme, Quartet, VisemeTable};

/// A viseme table from `("AH", "1112")` pairs.
pub fn table(rows: &[(&str, &str)]) -> VisemeTable {
    rows.iter().map(|&(p, q)| (p.parse::<Phoneme>().unwrap(), q.parse::<Quartet>().unwrap())).collect()
}

/// Phonemes from symbols.
pub fn ps(symbols: &[&str]) -> Vec<Phoneme> {
    symbols.iter().map(|s| s.parse().unwrap()).collect()
}
