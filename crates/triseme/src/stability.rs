//! Whether a model's corpus is large enough for a stable viseme table: the build's warnings
//! (`triseme build` prints them), each with the numbers behind it.
//!
//! A quartet is quantised from the spread of a phoneme's viseme samples along the four star
//! axes (paper eqs. (1)-(2)); with a handful of samples one utterance more or less moves a
//! digit, and an axis that few samples reach has spreads of almost 0 for every phoneme. On the
//! bundled 42-utterance fixture, 40 and 42 utterances give tables that differ (docs/results.md,
//! "How stable is a small table").

use crate::{BuildReport, Model};

/// A learned phoneme with fewer viseme samples than this is reported as unstable.
pub const MIN_PHONEME_SAMPLES: usize = 20;

/// A star axis holding less than this share of the kept samples is reported as thin.
pub const MIN_AXIS_SHARE: f64 = 0.05;

/// The warnings for `model` (built as `report` says); empty when nothing looks unstable.
pub fn warnings(model: &Model, report: &BuildReport) -> Vec<String> {
    let mut out = Vec::new();
    let spreads = &model.coding.spreads;
    let mut few: Vec<(usize, String)> = spreads
        .iter()
        .filter(|(_, s)| s.samples < MIN_PHONEME_SAMPLES)
        .map(|(p, s)| (s.samples, p.to_string()))
        .collect();
    few.sort();
    if !few.is_empty() {
        let shown: Vec<String> = few.iter().take(6).map(|(n, p)| format!("{p} {n}")).collect();
        out.push(format!(
            "{} of {} learned phonemes rest on fewer than {MIN_PHONEME_SAMPLES} viseme samples ({}{}): \
             their quartets (Table 1) can change when utterances are added or removed; \
             {} utterances were used (more give a stabler table)",
            few.len(),
            spreads.len(),
            shown.join(", "),
            if few.len() > shown.len() { ", ..." } else { "" },
            report.utterances
        ));
    }
    let populations: Vec<usize> = model.star.axes.iter().map(|a| a.population).collect();
    let total: usize = populations.iter().sum();
    if total > 0 {
        for (i, &n) in populations.iter().enumerate() {
            let share = n as f64 / total as f64;
            if share < MIN_AXIS_SHARE {
                out.push(format!(
                    "star axis {} holds {n} of the {total} samples assigned to the axes ({:.1}%): \
                     spreads along it (Fig. 6) are near 0 and its quartet digit rests on few samples",
                    i + 1,
                    100.0 * share
                ));
            }
        }
    }
    out
}
