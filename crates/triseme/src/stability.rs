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

/// A learned quartet is marked unstable (`?` in `triseme table1`) when fewer than this share of
/// the bootstrap resamples reproduce it.
pub const STABLE_SHARE: f64 = 0.5;

/// Default number of bootstrap resamples of [`bootstrap`] (`triseme table1`).
pub const DEFAULT_RESAMPLES: usize = 200;

/// How sure one learned quartet is: the phoneme's viseme samples (and every other phoneme's,
/// since they share the normalisation) resampled with replacement and coded again on the
/// model's own star and axis order, so no axis-order ambiguity enters.
#[derive(Debug, Clone, PartialEq)]
pub struct QuartetStability {
    /// The phoneme.
    pub phoneme: triseme_core::Phoneme,
    /// The model's learned quartet.
    pub quartet: triseme_core::Quartet,
    /// Its viseme samples.
    pub samples: usize,
    /// Share of resamples that give the same quartet.
    pub same: f64,
    /// Share of resamples whose every digit is within 1 of the model's.
    pub within_one: f64,
    /// Per digit, the 2.5 % and 97.5 % quantiles over the resamples (a 95 % interval).
    pub digit_interval: [(u8, u8); 4],
}

impl QuartetStability {
    /// Whether at least [`STABLE_SHARE`] of the resamples reproduce the quartet.
    pub fn stable(&self) -> bool {
        self.same >= STABLE_SHARE
    }
}

/// The star coder the model was built with, on its own star, keeping the star's axis order
/// (the model's `coding.axis_order` is applied to the digits afterwards).
fn coder_of(model: &Model) -> Result<triseme_viseme_model::StarCoder, crate::Error> {
    let config = model.config()?;
    Ok(triseme_viseme_model::StarCoder {
        star: model.star.clone(),
        weighting: triseme_viseme_model::Weighting::ParticipationRatio {
            exponent: config.viseme.weighting_exponent,
        },
        max_digit: config.viseme.max_digit,
        order: triseme_viseme_model::AxisOrder::AsFitted,
        scale_min_samples: config.viseme.scale_min_samples,
    })
}

fn ordered(q: triseme_core::Quartet, order: [usize; 4]) -> [u8; 4] {
    let d = q.digits();
    order.map(|o| d[o])
}

/// Codes `samples` as the model's build did (star, weighting, normalisation, axis order).
fn code(
    coder: &triseme_viseme_model::StarCoder,
    order: [usize; 4],
    samples: &std::collections::BTreeMap<triseme_core::Phoneme, triseme_core::Matrix>,
) -> Result<std::collections::BTreeMap<triseme_core::Phoneme, [u8; 4]>, crate::Error> {
    let coding = coder.code_detailed(samples)?;
    Ok(coding.spreads.iter().map(|(&p, s)| (p, ordered(s.quartet, order))).collect())
}

/// The bootstrap of the model's learned table (see [`QuartetStability`]): `resamples` draws,
/// seeded, the same bytes for the same model, count and seed. Errors if the model's own samples
/// do not reproduce its learned table (a model from another coder).
pub fn bootstrap(model: &Model, resamples: usize, seed: u64) -> Result<Vec<QuartetStability>, crate::Error> {
    use rand::{Rng, SeedableRng};
    let coder = coder_of(model)?;
    let order = model.coding.axis_order;
    let own = code(&coder, order, &model.viseme_samples)?;
    for (p, q) in model.learned.iter() {
        if own.get(&p) != Some(&q.digits()) {
            return Err(crate::Error::Insufficient(format!(
                "the model's viseme samples do not reproduce its learned quartet of {p} ({q}); \
                 rebuild the model to get its stability"
            )));
        }
    }
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    let mut draws: std::collections::BTreeMap<triseme_core::Phoneme, Vec<[u8; 4]>> = Default::default();
    for _ in 0..resamples {
        let resampled: std::collections::BTreeMap<_, _> = model
            .viseme_samples
            .iter()
            .map(|(&p, m)| {
                let rows: Vec<Vec<f64>> =
                    (0..m.rows()).map(|_| m.row(rng.random_range(0..m.rows())).to_vec()).collect();
                (p, triseme_core::Matrix::from_rows(&rows))
            })
            .collect();
        for (p, d) in code(&coder, order, &resampled)? {
            draws.entry(p).or_default().push(d);
        }
    }
    let mut out = Vec::new();
    for (p, q) in model.learned.iter() {
        let list = draws.get(&p).map(Vec::as_slice).unwrap_or_default();
        let n = list.len().max(1) as f64;
        let d = q.digits();
        let same = list.iter().filter(|x| **x == d).count() as f64 / n;
        let within_one =
            list.iter().filter(|x| x.iter().zip(&d).all(|(a, b)| a.abs_diff(*b) <= 1)).count() as f64 / n;
        let digit_interval = std::array::from_fn(|k| {
            let mut v: Vec<u8> = list.iter().map(|x| x[k]).collect();
            v.sort_unstable();
            if v.is_empty() {
                return (d[k], d[k]);
            }
            let at = |f: f64| v[((v.len() - 1) as f64 * f).round() as usize];
            (at(0.025), at(0.975))
        });
        out.push(QuartetStability {
            phoneme: p,
            quartet: q,
            samples: model.viseme_samples.get(&p).map_or(0, |m| m.rows()),
            same,
            within_one,
            digit_interval,
        });
    }
    Ok(out)
}
