//! A held-out set chosen by count or fraction (`triseme build --holdout 10%`, `triseme eval
//! --holdout 10%`): the last utterances of the corpus's `manifest.tsv` when it has one (the
//! project's split, e.g. "the last 100 manifest rows" of the GRID dev set), else the last ones in
//! name order. The same corpus and the same `--holdout` give the same names, so a build that
//! excludes them and an evaluation that keeps only them agree without a list file.

use std::path::Path;
use std::str::FromStr;

use crate::Corpus;

/// How many utterances to hold out.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Holdout {
    /// This many utterances.
    Count(usize),
    /// This percentage of the corpus (rounded to the nearest count, at least one).
    Percent(f64),
}

/// A `--holdout` value that cannot be used.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum HoldoutError {
    /// Not `N` nor `P%`.
    #[error("holdout {0:?}: expected a count (e.g. 4) or a percentage (e.g. 10%)")]
    Syntax(String),
    /// Zero utterances, or a percentage outside (0, 100).
    #[error("holdout {0:?}: hold out at least one utterance and less than 100%")]
    Range(String),
    /// The corpus has too few utterances to hold out that many and train on the rest.
    #[error(
        "holdout {holdout}: the corpus {corpus} has {total} utterances, too few to hold out {wanted} and train on the rest"
    )]
    TooFew {
        /// The value as given.
        holdout: String,
        /// The corpus directory.
        corpus: String,
        /// Utterances in the corpus.
        total: usize,
        /// Utterances the value asks for.
        wanted: usize,
    },
}

impl FromStr for Holdout {
    type Err = HoldoutError;

    fn from_str(s: &str) -> Result<Holdout, HoldoutError> {
        let t = s.trim();
        if let Some(p) = t.strip_suffix('%') {
            let p: f64 = p.trim().parse().map_err(|_| HoldoutError::Syntax(s.into()))?;
            if !(p > 0.0 && p < 100.0) {
                return Err(HoldoutError::Range(s.into()));
            }
            Ok(Holdout::Percent(p))
        } else {
            let n: usize = t.parse().map_err(|_| HoldoutError::Syntax(s.into()))?;
            if n == 0 {
                return Err(HoldoutError::Range(s.into()));
            }
            Ok(Holdout::Count(n))
        }
    }
}

impl std::fmt::Display for Holdout {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Holdout::Count(n) => write!(f, "{n}"),
            Holdout::Percent(p) => write!(f, "{p}%"),
        }
    }
}

impl Holdout {
    /// How many of `total` utterances this holds out (before checking that some are left).
    pub fn count(self, total: usize) -> usize {
        match self {
            Holdout::Count(n) => n,
            Holdout::Percent(p) => ((total as f64 * p / 100.0).round() as usize).max(1),
        }
    }
}

/// The corpus's utterance names in split order: the rows of `root/manifest.tsv` (first
/// column, header line skipped) that name an utterance, then any others in name order.
pub fn split_order(corpus: &Corpus) -> Vec<String> {
    let names: Vec<&str> = corpus.utterances.iter().map(|u| u.name.as_str()).collect();
    let mut order: Vec<String> = Vec::with_capacity(names.len());
    for id in manifest_ids(&corpus.root) {
        if names.contains(&id.as_str()) && !order.contains(&id) {
            order.push(id);
        }
    }
    for n in names {
        if !order.iter().any(|o| o == n) {
            order.push(n.to_owned());
        }
    }
    order
}

fn manifest_ids(root: &Path) -> Vec<String> {
    let Ok(text) = std::fs::read_to_string(root.join("manifest.tsv")) else { return Vec::new() };
    let mut lines = text.lines();
    if lines.next().is_none_or(|h| h.split('\t').next() != Some("utt")) {
        return Vec::new();
    }
    lines.filter_map(|l| l.split('\t').next()).filter(|id| !id.is_empty()).map(str::to_owned).collect()
}

/// The held-out names: the last [`Holdout::count`] of [`split_order`], in that order. At least
/// one utterance must be left to train on.
pub fn select(corpus: &Corpus, holdout: Holdout) -> Result<Vec<String>, HoldoutError> {
    let order = split_order(corpus);
    let wanted = holdout.count(order.len());
    if wanted >= order.len() {
        return Err(HoldoutError::TooFew {
            holdout: holdout.to_string(),
            corpus: corpus.root.display().to_string(),
            total: order.len(),
            wanted,
        });
    }
    Ok(order[order.len() - wanted..].to_vec())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_counts_and_percentages() {
        assert_eq!("4".parse::<Holdout>(), Ok(Holdout::Count(4)));
        assert_eq!(" 10% ".parse::<Holdout>(), Ok(Holdout::Percent(10.0)));
        assert_eq!("12.5%".parse::<Holdout>(), Ok(Holdout::Percent(12.5)));
        for bad in ["", "x", "10 %x", "-3", "1e2%x"] {
            assert!(matches!(bad.parse::<Holdout>(), Err(HoldoutError::Syntax(_))), "{bad:?}");
        }
        for bad in ["0", "0%", "100%", "-5%", "NaN%"] {
            assert!(matches!(bad.parse::<Holdout>(), Err(HoldoutError::Range(_))), "{bad:?}");
        }
    }

    #[test]
    fn counts_round_to_the_nearest_and_hold_out_at_least_one() {
        assert_eq!(Holdout::Percent(10.0).count(42), 4);
        assert_eq!(Holdout::Percent(20.0).count(500), 100);
        assert_eq!(Holdout::Percent(1.0).count(10), 1);
        assert_eq!(Holdout::Count(7).count(3), 7);
    }
}
