//! `cargo xtask experiment reduction`: the paper's §7 corpus-reduction experiment, made
//! quantitative, written to `docs/results.md` and `docs/results-reduction.svg`.
//!
//! The paper halves its corpus three times and judges by eye that LLE-based (quartet)
//! substitution degrades more gracefully than PCA-based. Here: models are built from the 400
//! training utterances of the GRID development set (the last 100 manifest rows are held out, as
//! everywhere in the project) and from halves, quarters and eighths of them — the training
//! utterances in name order split by position modulo 2, 4 and 8, every part a model of its own
//! (2 × 200, 4 × 100, 8 × 50 utterances, disjoint), so a reduced size's value is the mean over
//! its parts rather than one subset's luck. Each model resynthesises the same 100 held-out
//! utterances under every rule with `triseme eval --json`, and the per-utterance numbers are
//! bootstrapped here (utterances resampled with replacement, the same draws for every model and
//! rule, so the comparisons are paired) into 95 % percentile intervals.
//!
//! The models and evaluations are produced by the release `triseme` binary as subprocesses:
//! xtask links nothing that pulls in faer. Everything after the evaluations — the bootstrap,
//! the tables, the plot, the generated paragraph — is a plain function of the JSON reports, so
//! the same reports always give the same bytes.

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::{Command, ExitCode};

use anyhow::{Context, Result, bail, ensure};
use rand_chacha::ChaCha8Rng;
use rand_chacha::rand_core::{RngCore, SeedableRng};

use crate::args::Args;
use crate::bench::{self, ManifestRow};
use crate::fsutil::write_output;
use crate::workspace_root;

/// Usage text.
pub const USAGE: &str = "\
cargo xtask experiment reduction [--grid DIR] [--average LIST] [--resamples N] [--seed S]
                                 [--held-out N] [--work DIR] [--out PATH] [--svg PATH]
                                 [--first-subset-only] [--reuse]

The paper's corpus-reduction experiment (its section 7) with numbers: builds models from the
GRID training utterances (all manifest rows but the last N) and from each half, quarter and
eighth of them (name order, position modulo 2, 4, 8: 15 models), evaluates each on the
held-out N with every substitution rule (`triseme eval --json`, release build), bootstraps
95 % intervals over utterances, and writes the tables, a generated summary and an SVG plot.
About a minute on 2 cores once the release binary is built.

  --grid DIR       the GRID corpus (default $TRISEME_GRID_DIR, else ../shared/data/grid-s1)
  --average LIST   values of `triseme eval --average`, one table each (default 24,1: the
                   default averaging, then the paper's single optimal path)
  --resamples N    bootstrap resamples (default 2000, at least 1000)
  --seed S         bootstrap seed (default 2007)
  --held-out N     manifest rows held out at the end (default 100)
  --work DIR       models, lists, logs and JSON reports (default <target>/xtask-experiment)
  --out PATH       the report (default docs/results.md)
  --svg PATH       the plot (default docs/results-reduction.svg, linked from the report)
  --first-subset-only  one model per size (every 2nd, 4th, 8th utterance from the first)
  --reuse          keep models and reports already in the work directory (same options)";

/// Corpus divisors: the full training corpus, then 1/2, 1/4, 1/8 of it.
pub const DIVISORS: [usize; 4] = [1, 2, 4, 8];
/// The substitution rules, as `triseme eval` names them.
pub const RULES: [&str; 4] = ["quartet", "pca", "classes", "exact"];
/// The two baselines `triseme eval` always adds.
pub const BASELINES: [&str; 2] = ["keyframes", "mean-face"];
/// Default `--average` values.
pub const DEFAULT_AVERAGES: [usize; 2] = [24, 1];
/// Default bootstrap resamples.
pub const DEFAULT_RESAMPLES: usize = 2000;
/// Fewest resamples accepted.
pub const MIN_RESAMPLES: usize = 1000;
/// Default bootstrap seed.
pub const DEFAULT_SEED: u64 = 2007;
/// Default number of held-out manifest rows.
pub const DEFAULT_HELD_OUT: usize = 100;
/// The report, relative to the workspace root.
pub const DEFAULT_OUT: &str = "docs/results.md";
/// The plot, relative to the workspace root.
pub const DEFAULT_SVG: &str = "docs/results-reduction.svg";

/// One of the four reported metrics.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Metric {
    /// Lip vertex error (px²), pooled over frames.
    Lve,
    /// Mean lip landmark error (px), pooled over frames.
    Lip,
    /// Mean lower-face landmark error (px), pooled over frames.
    Lower,
    /// Lip-opening correlation, averaged over utterances.
    Opening,
}

impl Metric {
    /// All four, in table order.
    pub const ALL: [Metric; 4] = [Metric::Lve, Metric::Lip, Metric::Lower, Metric::Opening];

    /// The key in `triseme eval --json`.
    pub fn key(self) -> &'static str {
        match self {
            Metric::Lve => "lve",
            Metric::Lip => "lip_error",
            Metric::Lower => "lower_face_error",
            Metric::Opening => "opening_correlation",
        }
    }

    /// Column heading.
    pub fn label(self) -> &'static str {
        match self {
            Metric::Lve => "LVE px²",
            Metric::Lip => "lip px",
            Metric::Lower => "lower face px",
            Metric::Opening => "opening r̄",
        }
    }

    /// Index in [`Metric::ALL`].
    pub fn index(self) -> usize {
        self as usize
    }

    /// Whether a larger value is better (only the correlation).
    pub fn higher_is_better(self) -> bool {
        self == Metric::Opening
    }
}

/// One utterance's numbers for one method.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Row {
    /// Frames compared.
    pub frames: f64,
    /// Values in [`Metric::ALL`] order; `None` where the report has `null` (NaN).
    pub values: [Option<f64>; 4],
}

/// The per-utterance part of one `triseme eval --json` report.
#[derive(Debug, Clone, PartialEq)]
pub struct Eval {
    /// Utterance names, in report order.
    pub names: Vec<String>,
    /// Per method, one row per utterance (same order as `names`).
    pub methods: BTreeMap<String, Vec<Row>>,
    /// The report's pooled values per method (the correlation there is over all frames).
    pub pooled: BTreeMap<String, [Option<f64>; 4]>,
}

fn metric_values(obj: &serde_json::Value, origin: &str, at: &str) -> Result<(f64, [Option<f64>; 4])> {
    let frames = obj
        .get("frames")
        .and_then(serde_json::Value::as_f64)
        .with_context(|| format!("{origin}: {at} has no numeric \"frames\""))?;
    let mut values = [None; 4];
    for m in Metric::ALL {
        values[m.index()] = match obj.get(m.key()) {
            Some(serde_json::Value::Null) => None,
            Some(v) => {
                Some(v.as_f64().with_context(|| format!("{origin}: {at}.{} is {v}, not a number", m.key()))?)
            }
            None => bail!("{origin}: {at} has no \"{}\"", m.key()),
        };
    }
    Ok((frames, values))
}

/// Parses a `triseme eval --json` report; `origin` names it in errors. Skipped utterances are
/// an error: every evaluation must cover the same utterances for the pairing to hold.
pub fn parse_eval(text: &str, origin: &str) -> Result<Eval> {
    let v: serde_json::Value = serde_json::from_str(text).with_context(|| format!("{origin}: not JSON"))?;
    if let Some(skipped) = v.get("skipped").and_then(serde_json::Value::as_array)
        && let Some(first) = skipped.first()
    {
        bail!("{origin}: {} utterance(s) skipped, e.g. {first}", skipped.len());
    }
    let utterances = v
        .get("utterances")
        .and_then(serde_json::Value::as_array)
        .with_context(|| format!("{origin}: no \"utterances\" array"))?;
    ensure!(!utterances.is_empty(), "{origin}: the report has no utterances");
    let mut names = Vec::with_capacity(utterances.len());
    let mut methods: BTreeMap<String, Vec<Row>> = BTreeMap::new();
    for (i, u) in utterances.iter().enumerate() {
        let name = u
            .get("name")
            .and_then(serde_json::Value::as_str)
            .with_context(|| format!("{origin}: utterances[{i}] has no \"name\""))?;
        let ms = u
            .get("methods")
            .and_then(serde_json::Value::as_object)
            .with_context(|| format!("{origin}: utterances[{i}] ({name}) has no \"methods\""))?;
        if i > 0 && ms.len() != methods.len() {
            bail!(
                "{origin}: utterances[{i}] ({name}) has {} methods, the first has {}",
                ms.len(),
                methods.len()
            );
        }
        for (method, obj) in ms {
            let (frames, values) = metric_values(obj, origin, &format!("utterances[{i}].methods.{method}"))?;
            let rows = methods.entry(method.clone()).or_default();
            if rows.len() != i {
                bail!("{origin}: utterances[{i}] ({name}) has method {method:?}, earlier utterances do not");
            }
            rows.push(Row { frames, values });
        }
        names.push(name.to_owned());
    }
    let mut pooled = BTreeMap::new();
    if let Some(p) = v.get("pooled").and_then(serde_json::Value::as_object) {
        for (method, obj) in p {
            pooled.insert(method.clone(), metric_values(obj, origin, &format!("pooled.{method}"))?.1);
        }
    }
    Ok(Eval { names, methods, pooled })
}

/// A point estimate with a 95 % bootstrap percentile interval (all NaN when undefined).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Interval {
    /// On the original sample.
    pub point: f64,
    /// 2.5th percentile of the resampled statistic.
    pub lo: f64,
    /// 97.5th percentile.
    pub hi: f64,
}

impl Interval {
    /// Undefined.
    pub const NAN: Interval = Interval { point: f64::NAN, lo: f64::NAN, hi: f64::NAN };

    /// The interval lies strictly below zero.
    pub fn below_zero(&self) -> bool {
        self.hi < 0.0
    }

    /// The interval lies strictly above zero.
    pub fn above_zero(&self) -> bool {
        self.lo > 0.0
    }
}

/// The `p`-quantile of `values` by linear interpolation, ignoring NaN (`triseme-util`'s).
pub use triseme_util::stats::quantile;

fn interval(point: f64, samples: &[f64]) -> Interval {
    if point.is_nan() {
        return Interval::NAN;
    }
    Interval { point, lo: quantile(samples, 0.025), hi: quantile(samples, 0.975) }
}

/// The statistic of one method and metric under utterance weights `counts` (how often each
/// utterance is drawn): frame-weighted mean for the error metrics (for the original sample
/// this is exactly the report's pooled value), plain mean over utterances for the correlation
/// (the pooled correlation over all frames cannot be rebuilt from per-utterance values).
/// Utterances whose value is missing are left out; NaN when none is left.
pub fn statistic(rows: &[Row], counts: &[u32], metric: Metric) -> f64 {
    let (mut num, mut den) = (0.0, 0.0);
    for (row, &c) in rows.iter().zip(counts) {
        if c == 0 {
            continue;
        }
        let Some(v) = row.values[metric.index()] else { continue };
        let w = if metric == Metric::Opening { f64::from(c) } else { f64::from(c) * row.frames };
        num += w * v;
        den += w;
    }
    if den > 0.0 { num / den } else { f64::NAN }
}

/// A uniform index below `n` from 64 random bits (multiply-shift; the bias is below 2⁻⁵⁰ for
/// the sizes used here).
fn below(rng: &mut ChaCha8Rng, n: usize) -> usize {
    ((u128::from(rng.next_u64()) * n as u128) >> 64) as usize
}

/// `resamples` bootstrap draws of `n` utterances: the multiplicity of each utterance per draw.
/// Deterministic in `seed`.
pub fn draws(n: usize, resamples: usize, seed: u64) -> Vec<Vec<u32>> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    (0..resamples)
        .map(|_| {
            let mut counts = vec![0u32; n];
            for _ in 0..n {
                counts[below(&mut rng, n)] += 1;
            }
            counts
        })
        .collect()
}

/// The bootstrap analysis of one `--average` setting over all corpus sizes.
#[derive(Debug, Clone, PartialEq)]
pub struct Analysis {
    /// Corpus divisors, in the order of the evaluations given.
    pub divisors: Vec<usize>,
    /// Models (disjoint subsets) evaluated per size.
    pub models: Vec<usize>,
    /// Methods: the rules, then the baselines.
    pub methods: Vec<String>,
    /// Held-out utterances.
    pub utterances: usize,
    /// `[size][method][metric]`: the mean over the size's models, with its interval.
    pub cells: Vec<Vec<[Interval; 4]>>,
    /// `[size][method][metric]`: the lowest and highest point value among the size's models.
    pub spread: Vec<Vec<[(f64, f64); 4]>>,
    /// `[size][method][model]`: each model's point value of LVE (for the plot).
    pub model_lve: Vec<Vec<Vec<f64>>>,
    /// The reports' pooled correlation (over all frames), mean over the size's models,
    /// `[size][method]`.
    pub pooled_opening: Vec<Vec<Option<f64>>>,
    /// Change from the full corpus (size 0), `[size][method][metric]`: value − full value.
    pub change: Vec<Vec<[Interval; 4]>>,
    /// quartet − pca at each size, `[size][metric]`.
    pub gap: Vec<[Interval; 4]>,
    /// The quartet rule's change minus the pca rule's change, `[size][metric]` (size 0 is 0).
    pub extra: Vec<[Interval; 4]>,
}

impl Analysis {
    /// Index of a method.
    pub fn method(&self, name: &str) -> usize {
        self.methods.iter().position(|m| m == name).unwrap_or_else(|| panic!("no method {name}"))
    }
}

use triseme_util::stats::mean;

/// Bootstraps `evals`: per corpus size (`divisors[i]` for `evals[i]`, the full corpus first)
/// the evaluations of its models, one per disjoint subset. A size's value is the mean over its
/// models. Every evaluation must cover the same utterances in the same order, with all four
/// rules and both baselines; the same draws apply to all of them, so differences are paired.
pub fn analyse(evals: &[Vec<Eval>], divisors: &[usize], resamples: usize, seed: u64) -> Result<Analysis> {
    ensure!(!evals.is_empty() && evals.len() == divisors.len(), "one list of evaluations per corpus size");
    ensure!(divisors[0] == 1, "the first evaluations must be the full corpus");
    ensure!(evals.iter().all(|e| !e.is_empty()), "every corpus size needs an evaluation");
    let names = &evals[0][0].names;
    let methods: Vec<String> = RULES.iter().chain(&BASELINES).map(|s| (*s).to_owned()).collect();
    for (es, d) in evals.iter().zip(divisors) {
        for (o, e) in es.iter().enumerate() {
            if &e.names != names {
                let i = e
                    .names
                    .iter()
                    .zip(names)
                    .position(|(a, b)| a != b)
                    .unwrap_or(e.names.len().min(names.len()));
                bail!(
                    "the evaluation of 1/{d} model {o} covers other utterances than the full one ({} vs {}, \
                     first difference at {i})",
                    e.names.len(),
                    names.len()
                );
            }
            for m in &methods {
                ensure!(e.methods.contains_key(m), "the evaluation of 1/{d} model {o} has no method {m:?}");
            }
            for (m, pooled) in methods.iter().filter_map(|m| e.pooled.get(m).map(|p| (m, p))) {
                for k in [Metric::Lve, Metric::Lip, Metric::Lower] {
                    if let Some(v) = pooled[k.index()] {
                        let ours = statistic(&e.methods[m], &vec![1; names.len()], k);
                        ensure!(
                            (ours - v).abs() <= 1e-9 * v.abs().max(1.0),
                            "1/{d} model {o}, {m} {}: the frame-weighted mean {ours} differs from the report's \
                             pooled {v}",
                            k.key()
                        );
                    }
                }
            }
        }
    }
    let n = names.len();
    let all = vec![1u32; n];
    let draws = draws(n, resamples, seed);
    // per_model[size][model][method][metric] on the original sample.
    let per_model: Vec<Vec<Vec<[f64; 4]>>> = evals
        .iter()
        .map(|es| {
            es.iter()
                .map(|e| {
                    methods.iter().map(|m| Metric::ALL.map(|k| statistic(&e.methods[m], &all, k))).collect()
                })
                .collect()
        })
        .collect();
    let points: Vec<Vec<[f64; 4]>> = per_model
        .iter()
        .map(|models| {
            (0..methods.len())
                .map(|m| Metric::ALL.map(|k| mean(models.iter().map(|x| x[m][k.index()]))))
                .collect()
        })
        .collect();
    // samples[size][method][metric][draw]: the mean over the size's models under each draw.
    let samples: Vec<Vec<Vec<Vec<f64>>>> = evals
        .iter()
        .map(|es| {
            methods
                .iter()
                .map(|m| {
                    Metric::ALL
                        .iter()
                        .map(|&k| {
                            draws
                                .iter()
                                .map(|c| mean(es.iter().map(|e| statistic(&e.methods[m], c, k))))
                                .collect()
                        })
                        .collect()
                })
                .collect()
        })
        .collect();
    let spread = per_model
        .iter()
        .map(|models| {
            (0..methods.len())
                .map(|m| Metric::ALL.map(|k| min_max(models.iter().map(|x| x[m][k.index()]))))
                .collect()
        })
        .collect();
    let model_lve = per_model
        .iter()
        .map(|models| {
            (0..methods.len()).map(|m| models.iter().map(|x| x[m][Metric::Lve.index()]).collect()).collect()
        })
        .collect();
    let sub = |a: &[f64], b: &[f64]| -> Vec<f64> { a.iter().zip(b).map(|(x, y)| x - y).collect() };
    let sizes = evals.len();
    let cells = (0..sizes)
        .map(|s| {
            (0..methods.len())
                .map(|m| Metric::ALL.map(|k| interval(points[s][m][k.index()], &samples[s][m][k.index()])))
                .collect()
        })
        .collect();
    let change = (0..sizes)
        .map(|s| {
            (0..methods.len())
                .map(|m| {
                    Metric::ALL.map(|k| {
                        let i = k.index();
                        interval(
                            points[s][m][i] - points[0][m][i],
                            &sub(&samples[s][m][i], &samples[0][m][i]),
                        )
                    })
                })
                .collect()
        })
        .collect();
    let (q, p) = (0, 1);
    let gap_samples = |s: usize, i: usize| sub(&samples[s][q][i], &samples[s][p][i]);
    let gap = (0..sizes)
        .map(|s| {
            Metric::ALL.map(|k| {
                let i = k.index();
                interval(points[s][q][i] - points[s][p][i], &gap_samples(s, i))
            })
        })
        .collect();
    let extra = (0..sizes)
        .map(|s| {
            Metric::ALL.map(|k| {
                let i = k.index();
                let point = (points[s][q][i] - points[s][p][i]) - (points[0][q][i] - points[0][p][i]);
                interval(point, &sub(&gap_samples(s, i), &gap_samples(0, i)))
            })
        })
        .collect();
    let pooled_opening = evals
        .iter()
        .map(|es| {
            methods
                .iter()
                .map(|m| {
                    let v: Option<Vec<f64>> =
                        es.iter().map(|e| e.pooled.get(m).and_then(|v| v[Metric::Opening.index()])).collect();
                    v.map(mean)
                })
                .collect()
        })
        .collect();
    Ok(Analysis {
        divisors: divisors.to_vec(),
        models: evals.iter().map(Vec::len).collect(),
        methods,
        utterances: n,
        cells,
        spread,
        model_lve,
        pooled_opening,
        change,
        gap,
        extra,
    })
}

fn min_max(values: impl IntoIterator<Item = f64>) -> (f64, f64) {
    values.into_iter().filter(|v| !v.is_nan()).fold((f64::NAN, f64::NAN), |(lo, hi), v| {
        (if lo.is_nan() { v } else { lo.min(v) }, if hi.is_nan() { v } else { hi.max(v) })
    })
}

/// The training utterances of subset `offset` at divisor `d`: every `d`-th of `train` (in its
/// order, which is name order), starting with the `offset`-th. Offsets `0..d` partition
/// `train` into `d` disjoint subsets.
pub fn subset(train: &[String], d: usize, offset: usize) -> Vec<String> {
    train.iter().skip(offset).step_by(d.max(1)).cloned().collect()
}

/// One model of the experiment: a subset of the training corpus.
#[derive(Debug, Clone, PartialEq)]
pub struct Model {
    /// Training utterances.
    pub utterances: usize,
    /// Their frames (from the manifest).
    pub frames: usize,
    /// Triphones in the model's database, when the build reported it.
    pub triphones: Option<usize>,
    /// How this model's viseme table compares with the full-corpus model's (`None` when
    /// `triseme table1` could not be read).
    pub quartets: Option<TableAgreement>,
}

/// One corpus size of the experiment and its models.
#[derive(Debug, Clone, PartialEq)]
pub struct Size {
    /// 1, 2, 4 or 8.
    pub divisor: usize,
    /// One per disjoint subset evaluated (offset 0 first).
    pub models: Vec<Model>,
}

impl Size {
    /// Training utterances per model: `n`, or `lo–hi` when the subsets differ.
    pub fn utterances(&self) -> String {
        let (lo, hi) = min_max(self.models.iter().map(|m| m.utterances as f64));
        if lo == hi { format!("{lo:.0}") } else { format!("{lo:.0}–{hi:.0}") }
    }

    /// Mean of `f` over the models that have it.
    fn mean_of(&self, f: impl Fn(&Model) -> Option<f64>) -> Option<f64> {
        let v: Vec<f64> = self.models.iter().filter_map(f).collect();
        (!v.is_empty()).then(|| mean(v))
    }
}

/// A model's viseme table from `triseme table1` (lines `QQQQ  P, P†, …`): phoneme → (quartet,
/// learned from the corpus). A `†` or `‡` marks a fallback quartet, not a learned one.
pub fn parse_table1(text: &str) -> BTreeMap<String, (String, bool)> {
    let mut out = BTreeMap::new();
    for line in text.lines() {
        let Some((quartet, members)) = line.split_once("  ") else { continue };
        if quartet.len() != 4 || !quartet.bytes().all(|b| b.is_ascii_digit()) {
            continue;
        }
        for m in members.split(',').map(str::trim).filter(|m| !m.is_empty()) {
            // `?` marks a learned quartet the bootstrap does not reproduce: still learned.
            let m = m.trim_end_matches('?');
            let name = m.trim_end_matches(['†', '‡']);
            out.insert(name.to_owned(), (quartet.to_owned(), name == m));
        }
    }
    out
}

/// How a model's viseme table compares with the full-corpus model's.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct TableAgreement {
    /// Phonemes whose quartet the model learned from its own samples.
    pub learned: usize,
    /// Of those, how many the full model learned with the same quartet (after the axes are
    /// matched, see [`quartet_agreement`]).
    pub same: usize,
    /// Of those, how many the full model learned with every digit within one.
    pub within_one: usize,
    /// Ordered pairs (desired, candidate) of distinct phonemes learned by both models.
    pub pairs: usize,
    /// Of those, how many the quartet inclusion rule (candidate ⊂ desired, digit-wise ≤) judges
    /// the same way in both models.
    pub pairs_same: usize,
}

impl TableAgreement {
    /// `pairs_same` as a percentage of `pairs` (NaN without pairs).
    pub fn percent_pairs(&self) -> f64 {
        100.0 * self.pairs_same as f64 / self.pairs as f64
    }
}

fn included(candidate: &str, desired: &str) -> bool {
    candidate.len() == desired.len() && candidate.bytes().zip(desired.bytes()).all(|(c, d)| c <= d)
}

/// The order of `model`'s four digits that agrees best (least L1 over the phonemes both learned)
/// with `full`'s, the first in lexicographic order among equals: two builds' star axes come out
/// in arbitrary order, so digits are only comparable once the axes are matched.
pub fn match_axes(
    full: &BTreeMap<String, (String, bool)>,
    model: &BTreeMap<String, (String, bool)>,
) -> [usize; 4] {
    let digits = |q: &str| -> Option<[u8; 4]> {
        let b = q.as_bytes();
        (b.len() == 4 && b.iter().all(u8::is_ascii_digit))
            .then(|| [b[0] - b'0', b[1] - b'0', b[2] - b'0', b[3] - b'0'])
    };
    let both: Vec<([u8; 4], [u8; 4])> = model
        .iter()
        .filter(|(_, v)| v.1)
        .filter_map(|(p, v)| full.get(p).filter(|f| f.1).and_then(|f| Some((digits(&v.0)?, digits(&f.0)?))))
        .collect();
    let mut best = ([0, 1, 2, 3], u32::MAX);
    for a in 0..4 {
        for b in 0..4 {
            for c in 0..4 {
                for d in 0..4 {
                    let perm = [a, b, c, d];
                    if (0..4).any(|i| (0..i).any(|j| perm[i] == perm[j])) {
                        continue;
                    }
                    let cost: u32 = both
                        .iter()
                        .map(|(m, f)| (0..4).map(|k| u32::from(m[perm[k]].abs_diff(f[k]))).sum::<u32>())
                        .sum();
                    if cost < best.1 {
                        best = (perm, cost);
                    }
                }
            }
        }
    }
    best.0
}

/// Compares `model`'s table with `full`'s after matching `model`'s axes to `full`'s
/// ([`match_axes`]): equal quartets, quartets within one digit, and agreement of the inclusion
/// rule over every ordered pair of phonemes both learned.
pub fn quartet_agreement(
    full: &BTreeMap<String, (String, bool)>,
    model: &BTreeMap<String, (String, bool)>,
) -> TableAgreement {
    let order = match_axes(full, model);
    let permuted: BTreeMap<String, (String, bool)> = model
        .iter()
        .map(|(p, (q, l))| {
            let b = q.as_bytes();
            let q = if b.len() == 4 { order.iter().map(|&o| char::from(b[o])).collect() } else { q.clone() };
            (p.clone(), (q, *l))
        })
        .collect();
    let model = &permuted;
    let learned: Vec<(&String, &String)> =
        model.iter().filter(|(_, v)| v.1).map(|(p, v)| (p, &v.0)).collect();
    let same = learned.iter().filter(|(p, q)| full.get(*p).is_some_and(|f| f.1 && &f.0 == *q)).count();
    let within_one = learned
        .iter()
        .filter(|(p, q)| {
            full.get(*p).is_some_and(|f| {
                f.1 && f.0.len() == q.len() && f.0.bytes().zip(q.bytes()).all(|(a, b)| a.abs_diff(b) <= 1)
            })
        })
        .count();
    let both: Vec<(&String, &String)> =
        learned.iter().filter_map(|&(p, q)| full.get(p).filter(|f| f.1).map(|f| (q, &f.0))).collect();
    let (mut pairs, mut pairs_same) = (0, 0);
    for (i, (qa, fa)) in both.iter().enumerate() {
        for (j, (qb, fb)) in both.iter().enumerate() {
            if i != j {
                pairs += 1;
                pairs_same += usize::from(included(qb, qa) == included(fb, fa));
            }
        }
    }
    TableAgreement { learned: learned.len(), same, within_one, pairs, pairs_same }
}

/// What the report says about its inputs.
#[derive(Debug, Clone, PartialEq)]
pub struct ReportInputs {
    /// The corpus directory as shown (relative to the workspace root when possible).
    pub grid: String,
    /// Rows of the manifest.
    pub manifest_rows: usize,
    /// Held-out utterances and their frames.
    pub held_out: (usize, usize),
    /// Corpus sizes, full first.
    pub sizes: Vec<Size>,
    /// The commands run, with `$GRID` and `$WORK` placeholders.
    pub commands: Vec<String>,
    /// The plot's path relative to the report.
    pub svg_link: String,
    /// The command line that regenerates the report.
    pub invocation: String,
    /// Bootstrap resamples and seed.
    pub resamples: usize,
    /// Bootstrap seed.
    pub seed: u64,
}

/// A number with `digits` decimals; "n/a" for NaN.
fn num(v: f64, digits: usize) -> String {
    if v.is_nan() { "n/a".to_owned() } else { format!("{v:.digits$}") }
}

/// Signed, for changes.
fn signed(v: f64, digits: usize) -> String {
    if v.is_nan() { "n/a".to_owned() } else { format!("{v:+.digits$}") }
}

fn digits(metric: Metric) -> usize {
    match metric {
        Metric::Lve => 3,
        _ => 3,
    }
}

fn models_phrase(n: usize) -> String {
    const WORDS: [&str; 9] = ["no", "one", "two", "three", "four", "five", "six", "seven", "eight"];
    let count = WORDS.get(n).map_or_else(|| n.to_string(), |w| (*w).to_owned());
    if n == 1 { "one model".to_owned() } else { format!("{count} disjoint models") }
}

/// `point [lo, hi]`.
pub fn show(iv: &Interval, digits: usize) -> String {
    if iv.point.is_nan() {
        return "n/a".to_owned();
    }
    format!("{} [{}, {}]", num(iv.point, digits), num(iv.lo, digits), num(iv.hi, digits))
}

fn show_signed(iv: &Interval, digits: usize) -> String {
    if iv.point.is_nan() {
        return "n/a".to_owned();
    }
    format!("{} [{}, {}]", signed(iv.point, digits), signed(iv.lo, digits), signed(iv.hi, digits))
}

fn fraction(d: usize) -> String {
    if d == 1 { "full".to_owned() } else { format!("1/{d}") }
}

fn join_words(items: &[String]) -> String {
    match items.len() {
        0 => String::new(),
        1 => items[0].clone(),
        n => format!("{} and {}", items[..n - 1].join(", "), items[n - 1]),
    }
}

/// The generated paragraph for one `--average` setting: what the intervals say about the
/// paper's claim that quartet (LLE-based) substitution degrades more gracefully than pca.
pub fn findings(a: &Analysis, sizes: &[Size], average: usize) -> String {
    let (q, p, kf) = (a.method("quartet"), a.method("pca"), a.method("keyframes"));
    let (lve, r) = (Metric::Lve.index(), Metric::Opening.index());
    let last = a.divisors.len() - 1;
    let mut s = String::new();
    let mode = if average == 1 {
        "With the paper's single optimal path (`--average 1`)".to_owned()
    } else {
        format!("With `--average {average}`")
    };
    let _ = write!(
        s,
        "{mode} and the full training corpus ({} utterances), LVE is {} px² for quartet and {} px² for \
         pca (paired difference quartet − pca {}). ",
        sizes[0].utterances(),
        show(&a.cells[0][q][lve], 3),
        show(&a.cells[0][p][lve], 3),
        show_signed(&a.gap[0][lve], 3),
    );
    if last > 0 {
        let _ = write!(
            s,
            "At 1/{} of the corpus ({}, {} utterances each, values averaged over them) LVE has changed by \
             {} px² for quartet and by {} px² for pca, and the opening correlation r̄ by {} and {}. ",
            a.divisors[last],
            models_phrase(a.models[last]),
            sizes[last].utterances(),
            show_signed(&a.change[last][q][lve], 3),
            show_signed(&a.change[last][p][lve], 3),
            show_signed(&a.change[last][q][r], 3),
            show_signed(&a.change[last][p][r], 3),
        );
        if a.models[last] > 1 {
            let (ql, qh) = a.spread[last][q][lve];
            let (pl, ph) = a.spread[last][p][lve];
            let _ = write!(
                s,
                "Between those models LVE ranges over {}–{} px² for quartet and {}–{} px² for pca (the intervals \
                 below cover the held-out sampling only, with the models fixed). ",
                num(ql, 3),
                num(qh, 3),
                num(pl, 3),
                num(ph, 3)
            );
        }
    }
    // Who degraded less, size by size, on LVE (lower is better) and r̄ (higher is better).
    let (mut for_q, mut for_p) = (Vec::new(), Vec::new());
    for i in 1..a.divisors.len() {
        let (e_lve, e_r) = (&a.extra[i][lve], &a.extra[i][r]);
        let tag =
            |what: &str, iv: &Interval| format!("{what} at 1/{} ({})", a.divisors[i], show_signed(iv, 3));
        if e_lve.below_zero() {
            for_q.push(tag("LVE", e_lve));
        }
        if e_lve.above_zero() {
            for_p.push(tag("LVE", e_lve));
        }
        if e_r.above_zero() {
            for_q.push(tag("r̄", e_r));
        }
        if e_r.below_zero() {
            for_p.push(tag("r̄", e_r));
        }
    }
    let total = 2 * (a.divisors.len() - 1);
    let strength = |n: usize, side: &str| {
        if n >= 2 {
            format!("on these metrics the data {side}")
        } else {
            format!(
                "that is one of the {total} size × metric comparisons, and one interval excluding zero among \
                 {total} can arise by chance: weak evidence, which on its own only leans {}",
                if side.starts_with("support") { "towards the claim" } else { "against the claim" }
            )
        }
    };
    let verdict = match (for_q.is_empty(), for_p.is_empty()) {
        (true, true) => {
            "At every reduction the 95 % interval of the difference between the two rules' changes \
             (quartet's minus pca's) contains zero, for LVE and for r̄: within what the held-out utterances \
             can resolve, the two rules degrade alike, and this data neither supports nor refutes the \
             paper's claim."
                .to_owned()
        }
        (false, true) => format!(
            "The quartet rule fared better than pca under reduction (its change from the full corpus was the \
             more favourable one, with the interval of the difference excluding zero) for {}, and at no size \
             measurably worse: {}.",
            join_words(&for_q),
            strength(for_q.len(), "support the paper's claim")
        ),
        (true, false) => format!(
            "The pca rule fared better than quartet under reduction (its change from the full corpus was the \
             more favourable one, with the interval of the difference excluding zero) for {}, and at no size \
             measurably worse: {}.",
            join_words(&for_p),
            strength(for_p.len(), "go against the paper's claim")
        ),
        (false, false) => format!(
            "The evidence is mixed: quartet fared measurably better under reduction for {}, pca for {}.",
            join_words(&for_q),
            join_words(&for_p)
        ),
    };
    s.push_str(&verdict);
    if last > 0 && RULES.iter().all(|m| a.change[last][a.method(m)][lve].below_zero()) {
        let _ = write!(
            s,
            " Note that in this setting every rule's LVE is lower at 1/{} than with the full corpus (intervals \
             excluding zero): the error did not grow as the corpus shrank, so the comparison is between \
             improvements, not degradations.",
            a.divisors[last]
        );
    }
    let same = sizes.get(last).and_then(|z| z.mean_of(|m| m.quartets.map(|t| t.same as f64)));
    let learned = sizes.get(last).and_then(|z| z.mean_of(|m| m.quartets.map(|t| t.learned as f64)));
    let pairs = sizes.get(last).and_then(|z| z.mean_of(|m| m.quartets.map(|t| t.percent_pairs())));
    if let (Some(same), Some(learned), Some(pairs), true) = (same, learned, pairs, last > 0) {
        let _ = write!(
            s,
            " Each reduced model re-learns its viseme table too: at 1/{} on average {same:.1} of its \
             {learned:.0} learned quartets equal the full model's, and the inclusion rule judges {pairs:.0} % \
             of the phoneme pairs as the full model's table does; so the quartet rule's change mixes fewer \
             candidates with a different table.",
            a.divisors[last]
        );
    }
    if last > 0 {
        let mut ranked: Vec<(usize, f64)> =
            RULES.iter().map(|m| a.method(m)).map(|m| (m, a.cells[last][m][lve].point)).collect();
        ranked.sort_by(|x, y| x.1.total_cmp(&y.1));
        let order: Vec<String> =
            ranked.iter().map(|&(m, v)| format!("{} {}", a.methods[m], num(v, 3))).collect();
        let key = &a.cells[last][kf][lve];
        let beat: Vec<&str> =
            RULES.iter().filter(|m| a.cells[last][a.method(m)][lve].hi < key.lo).copied().collect();
        let _ = write!(
            s,
            " At 1/{} the rules rank by LVE as {}; the keyframe baseline is at {} px², and {} of the four \
             rules stay below it with non-overlapping intervals.",
            a.divisors[last],
            order.join(" < "),
            show(key, 3),
            beat.len()
        );
    }
    s.push_str(
        " Intervals are per cell and not corrected for the several comparisons. The paper judged the \
         difference by eye (credibility of each phoneme's movement); these are geometric errors against \
         the recording, which is not the same thing.",
    );
    s
}

/// The Markdown report: setup, then per `--average` setting the table, the degradation table
/// and the generated paragraph, then the plot.
pub fn render_markdown(ctx: &ReportInputs, analyses: &[(usize, Analysis)]) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "# Results: the corpus-reduction experiment (paper §7)\n");
    let _ = writeln!(
        s,
        "Generated by `{}`; do not edit by hand. Inputs: the per-utterance JSON of `triseme eval`; \
         every number below is computed from them.\n",
        ctx.invocation
    );
    let _ = writeln!(s, "## Setup\n");
    let _ = writeln!(
        s,
        "- Corpus: `{}` ({} manifest rows). The last {} rows of `manifest.tsv` ({} frames) are the \
         held-out set, as everywhere in the project; models are built from the other {}.",
        ctx.grid,
        ctx.manifest_rows,
        ctx.held_out.0,
        ctx.held_out.1,
        ctx.sizes[0].utterances()
    );
    let all_subsets = ctx.sizes.iter().all(|z| z.models.len() == z.divisor);
    let _ = writeln!(
        s,
        "- Reduced corpora: the training utterances in name order, split by position modulo 2, 4 and 8 \
         (deterministic; the paper halves its corpus three times). {}",
        if all_subsets {
            "Every part is a model of its own (2 models of 200 utterances, 4 of 100, 8 of 50, disjoint), and \
             a reduced size's value is the mean over its models, so no single lucky or unlucky subset decides \
             it."
        } else {
            "Only the first part at each size is built (every 2nd, 4th, 8th utterance, starting with the first)."
        }
    );
    let _ = writeln!(
        s,
        "- Each model resynthesises every held-out utterance from its own alignment under the four \
         substitution rules and the two baselines (phoneme keyframes, static mean face)."
    );
    let _ = writeln!(
        s,
        "- Metrics (docs: `crates/triseme/src/eval.rs`): LVE, lip and lower-face error are pooled over \
         frames (frame-weighted, identical to `triseme eval`'s pooled values); the opening correlation \
         r̄ is the mean of the per-utterance correlations (the pooled correlation over all frames, \
         which `triseme eval` prints, cannot be rebuilt from per-utterance values; it is given as \
         \"pooled r\" without an interval)."
    );
    let _ = writeln!(
        s,
        "- Intervals: 95 % bootstrap percentile intervals, {} resamples of the {} held-out utterances \
         (with replacement, ChaCha8 seed {}). The same draws are used for every model, rule and \
         setting, so differences between cells are paired. They cover the sampling of held-out \
         utterances with the models fixed; how much the choice of training subset moves a cell is the \
         separate \"LVE across models\" column.\n",
        ctx.resamples, ctx.held_out.0, ctx.seed
    );
    let _ = writeln!(
        s,
        "Every model is built from its subset alone, as `triseme build` does: the PCA bases, the LLE, the \
         star and the viseme table are re-learned along with the triphone database. The last two columns \
         show how much of the viseme table survives the reduction (means over the size's models): of the \
         phonemes whose quartet a model learned from its own samples, how many have the full model's \
         quartet, exactly and within one digit, once the model's star axes are matched to the full \
         model's (the order of digits that agrees best; two builds' axes come out in arbitrary order); and over every ordered pair of phonemes learned by both models, how often the quartet \
         inclusion rule (may the candidate stand in for the desired phoneme?) gives the same answer with \
         both tables.\n"
    );
    let _ = writeln!(
        s,
        "| corpus | models | training utterances each | frames each (mean) | triphones per model (mean) | \
         learned quartets as in the full model | substitution pairs judged as in the full model |"
    );
    let _ = writeln!(s, "|---|---:|---:|---:|---:|---:|---:|");
    for z in &ctx.sizes {
        let or_unknown = |v: Option<f64>, digits: usize| v.map_or_else(|| "?".to_owned(), |v| num(v, digits));
        let frames = or_unknown(z.mean_of(|m| Some(m.frames as f64)), 0);
        let tri = or_unknown(z.mean_of(|m| m.triphones.map(|t| t as f64)), 0);
        let same = z.mean_of(|m| m.quartets.map(|t| t.same as f64));
        let learned = z.mean_of(|m| m.quartets.map(|t| t.learned as f64));
        let within = z.mean_of(|m| m.quartets.map(|t| t.within_one as f64));
        let q = match (same, learned, within) {
            (Some(a), Some(b), Some(w)) => {
                format!("{} of {} ({} within one digit)", num(a, 1), num(b, 0), num(w, 1))
            }
            _ => "?".to_owned(),
        };
        let pairs = z
            .mean_of(|m| m.quartets.map(|t| t.percent_pairs()))
            .map_or_else(|| "?".to_owned(), |v| format!("{v:.0} %"));
        let _ = writeln!(
            s,
            "| {} | {} | {} | {frames} | {tri} | {q} | {pairs} |",
            fraction(z.divisor),
            z.models.len(),
            z.utterances()
        );
    }
    let _ = writeln!(
        s,
        "\nCommands (release build of `triseme-cli`; `$GRID` is the corpus, `$WORK` the work directory):\n"
    );
    let _ = writeln!(s, "```sh");
    for c in &ctx.commands {
        let _ = writeln!(s, "{c}");
    }
    let _ = writeln!(s, "```\n");
    for (average, a) in analyses {
        let title = if *average == 1 {
            "`--average 1` (the paper's single optimal path)".to_owned()
        } else {
            format!("`--average {average}`")
        };
        let _ = writeln!(s, "## {title}\n");
        let _ = writeln!(s, "### Findings\n");
        let _ = writeln!(s, "{}\n", findings(a, &ctx.sizes, *average));
        let _ = writeln!(
            s,
            "### All cells (point [95 % interval]; a reduced size's point is the mean over its models)\n"
        );
        let _ = write!(s, "| corpus | method |");
        for m in Metric::ALL {
            let _ = write!(s, " {} |", m.label());
        }
        let _ = writeln!(s, " LVE across models | pooled r |");
        let _ = writeln!(s, "|---|---|---:|---:|---:|---:|---:|---:|");
        for (si, d) in a.divisors.iter().enumerate() {
            for (mi, m) in a.methods.iter().enumerate() {
                let _ = write!(s, "| {} | {m} |", fraction(*d));
                for k in Metric::ALL {
                    let _ = write!(s, " {} |", show(&a.cells[si][mi][k.index()], digits(k)));
                }
                let (lo, hi) = a.spread[si][mi][Metric::Lve.index()];
                let across = if a.models[si] > 1 {
                    format!("{}–{}", num(lo, 3), num(hi, 3))
                } else {
                    "–".to_owned()
                };
                let pr = a.pooled_opening[si][mi].map_or_else(|| "n/a".to_owned(), |v| num(v, 3));
                let _ = writeln!(s, " {across} | {pr} |");
            }
        }
        let _ = writeln!(s, "\n### Degradation: quartet against pca\n");
        let _ = writeln!(
            s,
            "Change from the full corpus (reduced − full) per rule, and the difference of the two changes \
             (quartet − pca): for LVE a negative difference means quartet degraded less, for r̄ a positive \
             one does.\n"
        );
        let _ = writeln!(
            s,
            "| corpus | ΔLVE quartet | ΔLVE pca | ΔLVE quartet − pca | Δr̄ quartet | Δr̄ pca | Δr̄ quartet − pca |"
        );
        let _ = writeln!(s, "|---|---:|---:|---:|---:|---:|---:|");
        let (q, p) = (a.method("quartet"), a.method("pca"));
        for si in 1..a.divisors.len() {
            let _ = write!(s, "| {} |", fraction(a.divisors[si]));
            for k in [Metric::Lve, Metric::Opening] {
                let i = k.index();
                let _ = write!(
                    s,
                    " {} | {} | {} |",
                    show_signed(&a.change[si][q][i], 3),
                    show_signed(&a.change[si][p][i], 3),
                    show_signed(&a.extra[si][i], 3)
                );
            }
            let _ = writeln!(s);
        }
        let _ = writeln!(s);
    }
    let _ = writeln!(s, "## Plot\n");
    let _ = writeln!(
        s,
        "![LVE and opening correlation against training-corpus size, per rule, with 95 % intervals]({})\n",
        ctx.svg_link
    );
    let _ = writeln!(
        s,
        "LVE (top) and r̄ (bottom) against the number of training utterances per model (log scale), one \
         column per `--average` setting; filled dots are a size's mean over its models with the 95 % \
         interval as a bar, hollow dots (LVE only) the individual models of a reduced size, and the dashed \
         line is the keyframe baseline (the mean face, far above, is left out of the plot)."
    );
    s
}

fn xml_escape(s: &str) -> String {
    s.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;")
}

/// Ticks at 1, 2 or 5 × 10ᵏ covering `[lo, hi]`, about five of them.
pub fn nice_ticks(lo: f64, hi: f64) -> Vec<f64> {
    if !(lo.is_finite() && hi.is_finite()) || hi <= lo {
        return vec![lo];
    }
    let raw = (hi - lo) / 5.0;
    let mag = 10f64.powf(raw.log10().floor());
    let step = [1.0, 2.0, 5.0, 10.0].iter().map(|m| m * mag).find(|s| *s >= raw).unwrap_or(10.0 * mag);
    let first = (lo / step).ceil() as i64;
    let last = (hi / step).floor() as i64;
    (first..=last).map(|i| i as f64 * step).collect()
}

const COLOURS: [(&str, &str); 5] = [
    ("quartet", "#1b9e77"),
    ("pca", "#d95f02"),
    ("classes", "#7570b3"),
    ("exact", "#e7298a"),
    ("keyframes", "#555555"),
];

/// The plot: rows LVE and r̄, one column per `--average` setting; x is the number of training
/// utterances on a log scale.
pub fn render_svg(analyses: &[(usize, Analysis)], sizes: &[Size]) -> String {
    let (pw, ph) = (420.0, 260.0);
    let (ml, mr, mt, mb) = (70.0, 20.0, 40.0, 50.0);
    let legend_h = 30.0;
    let cols = analyses.len().max(1);
    let rows = [Metric::Lve, Metric::Opening];
    let width = cols as f64 * (pw + ml + mr);
    let height = legend_h + rows.len() as f64 * (ph + mt + mb) + 10.0;
    let mut s = String::new();
    let _ = writeln!(
        s,
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{width:.0}\" height=\"{height:.0}\" \
         viewBox=\"0 0 {width:.0} {height:.0}\" font-family=\"DejaVu Sans, Arial, sans-serif\" font-size=\"12\">"
    );
    let _ = writeln!(s, "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>");
    // One legend for the figure, above the panels.
    for (j, (name, colour)) in COLOURS.iter().enumerate() {
        let lx = ml + j as f64 * 110.0;
        let dashed = if *name == "keyframes" { " stroke-dasharray=\"5,4\"" } else { "" };
        let _ = writeln!(
            s,
            "<line x1=\"{lx:.1}\" x2=\"{:.1}\" y1=\"16\" y2=\"16\" stroke=\"{colour}\" stroke-width=\"2\"{dashed}/>\
             <text x=\"{:.1}\" y=\"20\">{}</text>",
            lx + 18.0,
            lx + 22.0,
            xml_escape(name)
        );
    }
    let _ = writeln!(
        s,
        "<circle cx=\"{:.1}\" cy=\"16\" r=\"2.6\" fill=\"none\" stroke=\"#555\"/><text x=\"{:.1}\" y=\"20\">one \
         model (reduced sizes)</text>",
        ml + COLOURS.len() as f64 * 110.0 + 6.0,
        ml + COLOURS.len() as f64 * 110.0 + 14.0
    );
    let xs: Vec<f64> = sizes
        .iter()
        .map(|z| z.mean_of(|m| Some(m.utterances as f64)).unwrap_or(1.0).max(1.0).log2())
        .collect();
    let (xmin, xmax) = xs.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| (a.min(x), b.max(x)));
    let (xmin, xmax) = if xmax > xmin { (xmin - 0.3, xmax + 0.3) } else { (xmin - 1.0, xmax + 1.0) };
    for (c, (average, a)) in analyses.iter().enumerate() {
        let series: Vec<usize> =
            COLOURS.iter().filter_map(|(m, _)| a.methods.iter().position(|x| x == m)).collect();
        let used = a.divisors.len().min(xs.len());
        for (r, metric) in rows.iter().enumerate() {
            let k = metric.index();
            let x0 = c as f64 * (pw + ml + mr) + ml;
            let y0 = legend_h + r as f64 * (ph + mt + mb) + mt;
            let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
            let mut widen = |v: f64| {
                if v.is_finite() {
                    lo = lo.min(v);
                    hi = hi.max(v);
                }
            };
            for &m in &series {
                for si in 0..used {
                    let cell = &a.cells[si][m][k];
                    [cell.lo, cell.hi, cell.point].into_iter().for_each(&mut widen);
                    if *metric == Metric::Lve {
                        a.model_lve[si][m].iter().copied().for_each(&mut widen);
                    }
                }
            }
            if !lo.is_finite() {
                (lo, hi) = (0.0, 1.0);
            }
            let pad = ((hi - lo) * 0.08).max(1e-6);
            let (lo, hi) = (lo - pad, hi + pad);
            let px = |x: f64| x0 + (x - xmin) / (xmax - xmin) * pw;
            let py = |y: f64| y0 + ph - (y - lo) / (hi - lo) * ph;
            let _ = writeln!(
                s,
                "<rect x=\"{x0:.1}\" y=\"{y0:.1}\" width=\"{pw:.1}\" height=\"{ph:.1}\" fill=\"none\" stroke=\"#999\"/>"
            );
            let setting = if *average == 1 {
                "--average 1 (single path)".to_owned()
            } else {
                format!("--average {average}")
            };
            let _ = writeln!(
                s,
                "<text x=\"{:.1}\" y=\"{:.1}\" text-anchor=\"middle\" font-size=\"14\">{}</text>",
                x0 + pw / 2.0,
                y0 - 12.0,
                xml_escape(&format!("{} — {setting}", metric.label()))
            );
            for t in nice_ticks(lo, hi) {
                let y = py(t);
                let _ = writeln!(
                    s,
                    "<line x1=\"{x0:.1}\" x2=\"{:.1}\" y1=\"{y:.1}\" y2=\"{y:.1}\" stroke=\"#eee\"/>\
                     <text x=\"{:.1}\" y=\"{:.1}\" text-anchor=\"end\">{}</text>",
                    x0 + pw,
                    x0 - 6.0,
                    y + 4.0,
                    trim_number(t)
                );
            }
            for (z, &x) in sizes.iter().zip(&xs) {
                let _ = writeln!(
                    s,
                    "<text x=\"{:.1}\" y=\"{:.1}\" text-anchor=\"middle\">{} ({})</text>",
                    px(x),
                    y0 + ph + 18.0,
                    fraction(z.divisor),
                    z.utterances()
                );
            }
            let _ = writeln!(
                s,
                "<text x=\"{:.1}\" y=\"{:.1}\" text-anchor=\"middle\">training utterances per model</text>",
                x0 + pw / 2.0,
                y0 + ph + 36.0
            );
            for (j, &m) in series.iter().enumerate() {
                let colour = COLOURS.iter().find(|(n, _)| *n == a.methods[m]).map_or("#000", |c| c.1);
                let dx = (j as f64 - (series.len() as f64 - 1.0) / 2.0) * 5.0;
                let dashed = if a.methods[m] == "keyframes" { " stroke-dasharray=\"5,4\"" } else { "" };
                let pts: Vec<String> = (0..used)
                    .filter(|&si| a.cells[si][m][k].point.is_finite())
                    .map(|si| format!("{:.1},{:.1}", px(xs[si]) + dx, py(a.cells[si][m][k].point)))
                    .collect();
                let _ = writeln!(
                    s,
                    "<polyline points=\"{}\" fill=\"none\" stroke=\"{colour}\" stroke-width=\"1.8\"{dashed}/>",
                    pts.join(" ")
                );
                for (si, &xv) in xs.iter().enumerate().take(used) {
                    let cell = &a.cells[si][m][k];
                    if !(cell.point.is_finite() && cell.lo.is_finite() && cell.hi.is_finite()) {
                        continue;
                    }
                    let x = px(xv) + dx;
                    let _ = writeln!(
                        s,
                        "<line x1=\"{x:.1}\" x2=\"{x:.1}\" y1=\"{:.1}\" y2=\"{:.1}\" stroke=\"{colour}\"/>\
                         <circle cx=\"{x:.1}\" cy=\"{:.1}\" r=\"2.6\" fill=\"{colour}\"/>",
                        py(cell.lo),
                        py(cell.hi),
                        py(cell.point)
                    );
                    if *metric == Metric::Lve && a.models[si] > 1 {
                        for v in a.model_lve[si][m].iter().filter(|v| v.is_finite()) {
                            let _ = writeln!(
                                s,
                                "<circle cx=\"{:.1}\" cy=\"{:.1}\" r=\"2.2\" fill=\"none\" stroke=\"{colour}\" \
                                 stroke-opacity=\"0.6\"/>",
                                x + 2.5,
                                py(*v)
                            );
                        }
                    }
                }
            }
        }
    }
    let _ = writeln!(s, "</svg>");
    s
}

fn trim_number(v: f64) -> String {
    let t = format!("{v:.3}");
    let t = t.trim_end_matches('0').trim_end_matches('.');
    if t == "-0" { "0".to_owned() } else { t.to_owned() }
}

/// Options of `experiment reduction`.
#[derive(Debug, Clone)]
struct Options {
    grid: PathBuf,
    averages: Vec<usize>,
    resamples: usize,
    seed: u64,
    held_out: usize,
    work: PathBuf,
    out: PathBuf,
    svg: PathBuf,
    reuse: bool,
    all_subsets: bool,
    invocation: String,
}

fn parse_number<T: std::str::FromStr>(name: &str, v: &str) -> Result<T> {
    v.parse().map_err(|_| anyhow::anyhow!("option {name}: {v:?} is not a valid number"))
}

impl Options {
    fn parse(mut args: Args, root: &Path) -> Result<Options> {
        let reuse = args.flag("--reuse");
        let first_only = args.flag("--first-subset-only");
        let cwd = std::env::current_dir().context("cannot determine the current directory")?;
        let at = |v: Option<String>, default: PathBuf| v.map_or(default, |p| cwd.join(p));
        let mut invocation = vec!["cargo xtask experiment reduction".to_owned()];
        let grid_arg = args.value("--grid")?;
        let grid = bench::grid_dir(grid_arg.as_deref().map(|p| cwd.join(p)), root);
        let averages = match args.value("--average")? {
            Some(list) => {
                invocation.push(format!("--average {list}"));
                list.split(',')
                    .map(|v| parse_number("--average", v.trim()))
                    .collect::<Result<Vec<usize>>>()?
            }
            None => DEFAULT_AVERAGES.to_vec(),
        };
        ensure!(
            !averages.is_empty() && averages.iter().all(|&k| k >= 1),
            "option --average: values must be ≥ 1"
        );
        let resamples = match args.value("--resamples")? {
            Some(v) => {
                invocation.push(format!("--resamples {v}"));
                parse_number("--resamples", &v)?
            }
            None => DEFAULT_RESAMPLES,
        };
        ensure!(resamples >= MIN_RESAMPLES, "option --resamples: {resamples} is below {MIN_RESAMPLES}");
        let seed = match args.value("--seed")? {
            Some(v) => {
                invocation.push(format!("--seed {v}"));
                parse_number("--seed", &v)?
            }
            None => DEFAULT_SEED,
        };
        let held_out = match args.value("--held-out")? {
            Some(v) => {
                invocation.push(format!("--held-out {v}"));
                parse_number("--held-out", &v)?
            }
            None => DEFAULT_HELD_OUT,
        };
        ensure!(held_out >= 2, "option --held-out: {held_out} is too few utterances to bootstrap");
        let work = at(args.value("--work")?, bench::target_dir(root).join("xtask-experiment"));
        let out = at(args.value("--out")?, root.join(DEFAULT_OUT));
        let svg = at(args.value("--svg")?, root.join(DEFAULT_SVG));
        args.finish()?;
        Ok(Options {
            grid,
            averages,
            resamples,
            seed,
            held_out,
            work,
            out,
            svg,
            reuse,
            all_subsets: !first_only,
            invocation: {
                if first_only {
                    invocation.push("--first-subset-only".to_owned());
                }
                invocation.join(" ")
            },
        })
    }
}

/// The triphone count from `triseme build`'s summary ("…, N triphones").
pub fn triphones_from_build_log(log: &str) -> Option<usize> {
    log.lines()
        .filter_map(|l| l.trim_end().strip_suffix(" triphones"))
        .find_map(|l| l.rsplit([' ', ',']).next().and_then(|n| n.parse().ok()))
}

/// A path relative to `base` (a directory) when they share a prefix, with `..` steps.
pub fn relative_path(base: &Path, path: &Path) -> String {
    let (b, p): (Vec<_>, Vec<_>) = (base.components().collect(), path.components().collect());
    let common = b.iter().zip(&p).take_while(|(x, y)| x == y).count();
    if common == 0 {
        return path.display().to_string();
    }
    let mut parts: Vec<String> = vec!["..".to_owned(); b.len() - common];
    parts.extend(p[common..].iter().map(|c| c.as_os_str().to_string_lossy().into_owned()));
    if parts.is_empty() { ".".to_owned() } else { parts.join("/") }
}

/// Runs `cmd` (described as `what`), writing its output to `log`; its stdout and stderr on
/// success, an error with the log's tail on failure.
pub fn run_tool(cmd: &mut Command, what: &str, log: &Path) -> Result<String> {
    let out = cmd.output().with_context(|| format!("cannot start {what}"))?;
    let text = format!("{}{}", String::from_utf8_lossy(&out.stdout), String::from_utf8_lossy(&out.stderr));
    write_output(log, text.as_bytes())?;
    if !out.status.success() {
        let tail: Vec<&str> = text.lines().rev().take(15).collect::<Vec<_>>().into_iter().rev().collect();
        bail!("{what} failed ({}); log {}:\n{}", out.status, log.display(), tail.join("\n"));
    }
    Ok(text)
}

/// Writes `names`, one per line.
pub fn write_list(path: &Path, names: &[String]) -> Result<()> {
    let mut text = names.join("\n");
    text.push('\n');
    write_output(path, text.as_bytes())
}

/// Marks the end of the generated report in `docs/results.md`: what follows it is written by
/// hand (or by other commands) and kept when the report is regenerated.
pub const TAIL_MARKER: &str = "<!-- end of the generated report: what follows is kept -->";

/// `report` followed by the marker and whatever followed the marker in `previous`.
pub fn keep_tail(report: &str, previous: &str) -> String {
    let tail = previous.find(TAIL_MARKER).map_or("\n", |i| &previous[i + TAIL_MARKER.len()..]);
    format!("{}\n\n{TAIL_MARKER}{tail}", report.trim_end())
}

/// Entry point of `cargo xtask experiment`.
pub fn run(mut args: Args) -> Result<ExitCode> {
    if args.flag("tune") {
        return crate::tune::run(args);
    }
    if args.flag("permutation") {
        return crate::permutation::run(args);
    }
    if !args.flag("reduction") {
        bail!(
            "expected `cargo xtask experiment reduction|tune|permutation [OPTIONS]`\n\n{USAGE}\n\n{}\n\n{}",
            crate::tune::USAGE,
            crate::permutation::USAGE
        );
    }
    let root = workspace_root();
    let opts = Options::parse(args, &root)?;
    let manifest = opts.grid.join("manifest.tsv");
    if !manifest.is_file() {
        bail!(
            "{}: no GRID manifest (pass --grid DIR or set TRISEME_GRID_DIR; the bundled fixture subset is too \
             small for a 1/8 corpus)",
            manifest.display()
        );
    }
    let rows = bench::read_manifest(&manifest)?;
    let (train, held) = bench::held_out_split(&rows, opts.held_out)?;
    let frames_of = |names: &[String]| -> usize {
        names.iter().map(|n| rows.iter().find(|r| &r.name == n).map_or(0, |r: &ManifestRow| r.frames)).sum()
    };
    let held_frames = frames_of(&held);
    std::fs::create_dir_all(&opts.work).with_context(|| format!("cannot create {}", opts.work.display()))?;
    let work = &opts.work;
    let held_list = work.join("heldout.txt");
    write_list(&held_list, &held)?;

    eprintln!("experiment: building the release triseme binary");
    let triseme = bench::build_cli(&root)?;
    let offsets = |d: usize| if opts.all_subsets { 0..d } else { 0..1 };
    let ids: Vec<String> =
        DIVISORS.iter().flat_map(|&d| offsets(d).map(move |o| format!("1of{d}-{o}"))).collect();
    let rules = RULES.join(",");
    let averages: Vec<String> = opts.averages.iter().map(usize::to_string).collect();
    let commands = vec![
        "cargo build --release -p triseme-cli".to_owned(),
        "# $WORK/heldout.txt: the last 100 manifest rows; $WORK/exclude-1of<d>-<o>.txt: the held-out"
            .to_owned(),
        "# utterances and every training utterance not in part <o> of <d> (name order, position mod <d>)"
            .to_owned(),
        format!("for id in {}; do", ids.join(" ")),
        "  triseme build $GRID -o $WORK/model-$id.tsm --exclude $WORK/exclude-$id.txt".to_owned(),
        "  triseme table1 $WORK/model-$id.tsm".to_owned(),
        format!("  for k in {}; do", averages.join(" ")),
        format!(
            "    triseme eval $WORK/model-$id.tsm --corpus $GRID --only $WORK/heldout.txt --rules {rules} \
             --average $k --json $WORK/eval-$id-avg$k.json -q"
        ),
        "  done".to_owned(),
        "done".to_owned(),
    ];
    let mut sizes = Vec::new();
    let mut full_table = None;
    for &d in &DIVISORS {
        let mut models = Vec::new();
        for o in offsets(d) {
            let kept = subset(&train, d, o);
            ensure!(kept.len() >= 2, "1/{d} of {} training utterances leaves {}", train.len(), kept.len());
            let mut exclude: Vec<String> =
                held.iter().chain(train.iter().filter(|n| !kept.contains(n))).cloned().collect();
            exclude.sort();
            let id = format!("1of{d}-{o}");
            let list = work.join(format!("exclude-{id}.txt"));
            write_list(&list, &exclude)?;
            let model = work.join(format!("model-{id}.tsm"));
            let log = work.join(format!("build-{id}.log"));
            let text = if opts.reuse && model.is_file() && log.is_file() {
                eprintln!("experiment: reusing {}", model.display());
                std::fs::read_to_string(&log).with_context(|| format!("cannot read {}", log.display()))?
            } else {
                eprintln!("experiment: building model {id} ({} utterances)", kept.len());
                run_tool(
                    Command::new(&triseme)
                        .arg("build")
                        .arg(&opts.grid)
                        .arg("-o")
                        .arg(&model)
                        .arg("--exclude")
                        .arg(&list),
                    &format!("triseme build ({id})"),
                    &log,
                )?
            };
            let table =
                Command::new(&triseme).arg("table1").arg(&model).output().ok().filter(|o| o.status.success());
            let table =
                table.map(|o| parse_table1(&String::from_utf8_lossy(&o.stdout))).filter(|t| !t.is_empty());
            if d == 1 {
                full_table = table.clone();
            }
            let quartets = table.as_ref().zip(full_table.as_ref()).map(|(t, f)| quartet_agreement(f, t));
            models.push(Model {
                utterances: kept.len(),
                frames: frames_of(&kept),
                triphones: triphones_from_build_log(&text),
                quartets,
            });
        }
        sizes.push(Size { divisor: d, models });
    }
    let mut expected = held.clone();
    expected.sort();
    let mut analyses = Vec::new();
    for &k in &opts.averages {
        let mut evals = Vec::new();
        for &d in &DIVISORS {
            let mut per_size = Vec::new();
            for o in offsets(d) {
                let id = format!("1of{d}-{o}");
                let json = work.join(format!("eval-{id}-avg{k}.json"));
                if !(opts.reuse && json.is_file()) {
                    eprintln!("experiment: evaluating model {id} with --average {k}");
                    run_tool(
                        Command::new(&triseme)
                            .arg("eval")
                            .arg(work.join(format!("model-{id}.tsm")))
                            .arg("--corpus")
                            .arg(&opts.grid)
                            .arg("--only")
                            .arg(&held_list)
                            .arg("--rules")
                            .arg(&rules)
                            .arg("--average")
                            .arg(k.to_string())
                            .arg("--json")
                            .arg(&json)
                            .arg("-q"),
                        &format!("triseme eval ({id}, --average {k})"),
                        &work.join(format!("eval-{id}-avg{k}.log")),
                    )?;
                }
                let text = std::fs::read_to_string(&json)
                    .with_context(|| format!("cannot read {}", json.display()))?;
                let e = parse_eval(&text, &json.display().to_string())?;
                let mut got = e.names.clone();
                got.sort();
                ensure!(
                    got == expected,
                    "{}: the evaluated utterances are not the held-out set",
                    json.display()
                );
                per_size.push(e);
            }
            evals.push(per_size);
        }
        analyses.push((k, analyse(&evals, &DIVISORS, opts.resamples, opts.seed)?));
    }
    let out_dir = opts.out.parent().unwrap_or(Path::new("."));
    let ctx = ReportInputs {
        grid: relative_path(&root, &opts.grid),
        manifest_rows: rows.len(),
        held_out: (held.len(), held_frames),
        sizes: sizes.clone(),
        commands,
        svg_link: relative_path(out_dir, &opts.svg),
        invocation: opts.invocation.clone(),
        resamples: opts.resamples,
        seed: opts.seed,
    };
    let md = render_markdown(&ctx, &analyses);
    let md = keep_tail(&md, &std::fs::read_to_string(&opts.out).unwrap_or_default());
    write_output(&opts.out, md.as_bytes())?;
    write_output(&opts.svg, render_svg(&analyses, &sizes).as_bytes())?;
    for (k, a) in &analyses {
        println!("--average {k}: {}\n", findings(a, &sizes, *k));
    }
    println!("wrote {} and {}", opts.out.display(), opts.svg.display());
    Ok(ExitCode::SUCCESS)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn row(frames: f64, lve: f64, r: Option<f64>) -> Row {
        Row { frames, values: [Some(lve), Some(lve / 2.0), Some(lve / 3.0), r] }
    }

    #[test]
    fn statistic_weights_frames_for_errors_and_utterances_for_correlation() {
        let rows = [row(10.0, 1.0, Some(0.5)), row(30.0, 3.0, Some(0.9)), row(20.0, 5.0, None)];
        let all = [1, 1, 1];
        assert!((statistic(&rows, &all, Metric::Lve) - (10.0 + 90.0 + 100.0) / 60.0).abs() < 1e-12);
        assert!((statistic(&rows, &all, Metric::Opening) - 0.7).abs() < 1e-12);
        // Multiplicity counts like repetition; a zero count drops the utterance.
        assert!((statistic(&rows, &[2, 0, 0], Metric::Lve) - 1.0).abs() < 1e-12);
        assert!(statistic(&rows, &[0, 0, 1], Metric::Opening).is_nan());
    }

    #[test]
    fn draws_are_seeded_and_resample_n_each() {
        let a = draws(7, 50, 3);
        assert_eq!(a, draws(7, 50, 3));
        assert_ne!(a, draws(7, 50, 4));
        assert!(a.iter().all(|c| c.iter().sum::<u32>() == 7));
        // Every utterance gets drawn somewhere in 50 resamples of 7.
        assert!((0..7).all(|i| a.iter().any(|c| c[i] > 0)));
    }

    #[test]
    fn quantile_interpolates_and_ignores_nan() {
        let v = [3.0, 1.0, f64::NAN, 2.0, 4.0];
        assert_eq!(quantile(&v, 0.0), 1.0);
        assert_eq!(quantile(&v, 1.0), 4.0);
        assert!((quantile(&v, 0.5) - 2.5).abs() < 1e-12);
        assert!(quantile(&[f64::NAN], 0.5).is_nan());
    }

    /// A report where quartet's LVE is raised by `shift` and every method's by `all`.
    fn report_with(names: &[&str], shift: f64, all: f64, skipped: bool) -> String {
        let methods = RULES.iter().chain(&BASELINES);
        let utts: Vec<String> = names
            .iter()
            .enumerate()
            .map(|(i, n)| {
                let ms: Vec<String> = methods
                    .clone()
                    .enumerate()
                    .map(|(j, m)| {
                        let lve = 1.0
                            + all
                            + 0.1 * i as f64
                            + 0.5 * j as f64
                            + if *m == "quartet" { shift } else { 0.0 };
                        let r = if *m == "mean-face" { "null".to_owned() } else { format!("{}", 0.8 - 0.01 * j as f64) };
                        format!(
                            "\"{m}\": {{\"frames\": {}, \"lve\": {lve}, \"lip_error\": {}, \"lower_face_error\": {}, \
                             \"opening_correlation\": {r}}}",
                            70 + i,
                            lve / 2.0,
                            lve / 3.0
                        )
                    })
                    .collect();
                format!("{{\"name\": \"{n}\", \"methods\": {{{}}}}}", ms.join(", "))
            })
            .collect();
        let skipped = if skipped { "[[\"x\", \"why\"]]" } else { "[]" };
        format!("{{\"utterances\": [{}], \"pooled\": {{}}, \"skipped\": {skipped}}}", utts.join(", "))
    }

    fn report(names: &[&str], shift: f64, skipped: bool) -> String {
        report_with(names, shift, 0.0, skipped)
    }

    #[test]
    fn parse_eval_reads_the_report_and_rejects_skips() {
        let e = parse_eval(&report(&["a", "b"], 0.0, false), "r.json").unwrap();
        assert_eq!(e.names, ["a", "b"]);
        assert_eq!(e.methods.len(), 6);
        assert_eq!(e.methods["mean-face"][1].values[3], None);
        assert_eq!(e.methods["quartet"][1].frames, 71.0);
        let err = parse_eval(&report(&["a"], 0.0, true), "r.json").unwrap_err().to_string();
        assert!(err.starts_with("r.json: 1 utterance(s) skipped"), "{err}");
        let err = parse_eval("{\"utterances\": [{\"name\": \"a\"}]}", "r.json").unwrap_err().to_string();
        assert_eq!(err, "r.json: utterances[0] (a) has no \"methods\"");
    }

    /// Size i has `DIVISORS[i]` models; model o raises every method's LVE by 0.05·o, and
    /// quartet's by `quartet_shift[i]` on top.
    fn analysis(quartet_shift: &[f64]) -> Analysis {
        let names: Vec<String> = (0..40).map(|i| format!("u{i:02}")).collect();
        let refs: Vec<&str> = names.iter().map(String::as_str).collect();
        let evals: Vec<Vec<Eval>> = quartet_shift
            .iter()
            .zip(DIVISORS)
            .map(|(&s, d)| {
                (0..d)
                    .map(|o| parse_eval(&report_with(&refs, s, 0.05 * o as f64, false), "t").unwrap())
                    .collect()
            })
            .collect();
        analyse(&evals, &DIVISORS[..evals.len()], 1000, 1).unwrap()
    }

    fn sizes(quartets: Option<TableAgreement>) -> Vec<Size> {
        DIVISORS
            .iter()
            .map(|&d| Size {
                divisor: d,
                models: vec![
                    Model {
                        utterances: 400 / d,
                        frames: 30000 / d,
                        triphones: Some(9000 / d),
                        quartets
                    };
                    d
                ],
            })
            .collect()
    }

    #[test]
    fn paired_differences_of_a_constant_shift_have_zero_width() {
        // Quartet's LVE is shifted by the same amount on every utterance: the paired difference
        // is exact, whatever the draw, while the cells themselves have real width.
        let a = analysis(&[0.0, 0.2, 0.4, 0.8]);
        let lve = Metric::Lve.index();
        let e = &a.extra[3][lve];
        assert!(
            (e.point - 0.8).abs() < 1e-9 && (e.lo - 0.8).abs() < 1e-9 && (e.hi - 0.8).abs() < 1e-9,
            "{e:?}"
        );
        assert!(e.above_zero());
        let q = &a.cells[0][0][lve];
        assert!(q.lo < q.point && q.point < q.hi, "{q:?}");
        assert_eq!(a.extra[0][lve].point, 0.0);
        assert!(a.cells[0][a.method("mean-face")][Metric::Opening.index()].point.is_nan());
        // The models of a size differ: their spread is reported, and the mean is the point.
        let pca = a.method("pca");
        let (lo, hi) = a.spread[3][pca][lve];
        assert!((hi - lo - 0.35).abs() < 1e-9, "{lo} {hi}");
        assert!((a.cells[3][pca][lve].point - (lo + hi) / 2.0).abs() < 1e-9);
        assert_eq!(a.models, [1, 2, 4, 8]);
        // quartet degraded more on LVE: the paragraph says so without claiming support.
        let sizes =
            sizes(Some(TableAgreement { learned: 34, same: 4, within_one: 20, pairs: 100, pairs_same: 90 }));
        let text = findings(&a, &sizes, 1);
        assert!(text.contains("The pca rule fared better than quartet"), "{text}");
        assert!(text.contains("go against the paper's claim"), "{text}");
        assert!(
            text.contains("at 1/8 on average 4.0 of its 34 learned quartets equal the full model's"),
            "{text}"
        );
        assert!(text.contains("eight disjoint models, 50 utterances each"), "{text}");
        assert!(text.contains("judges 90 % of the phoneme pairs"), "{text}");
        // A single interval excluding zero among the six comparisons is called weak.
        let one = findings(&analysis(&[0.0, 0.0, 0.0, 0.8]), &sizes, 24);
        assert!(one.contains("for LVE at 1/8 (+0.800 [+0.800, +0.800])"), "{one}");
        assert!(one.contains("weak evidence, which on its own only leans against the claim"), "{one}");
        let same = findings(&analysis(&[0.0, 0.0, 0.0, 0.0]), &sizes, 24);
        assert!(same.contains("neither supports nor refutes"), "{same}");
    }

    #[test]
    fn analyse_rejects_mismatched_utterances() {
        let a = parse_eval(&report(&["a", "b"], 0.0, false), "a").unwrap();
        let b = parse_eval(&report(&["a", "c"], 0.0, false), "b").unwrap();
        let err = analyse(&[vec![a], vec![b]], &[1, 2], 1000, 1).unwrap_err().to_string();
        assert!(err.contains("the evaluation of 1/2 model 0 covers other utterances"), "{err}");
    }

    #[test]
    fn report_and_plot_are_deterministic_and_complete() {
        let a = analysis(&[0.0, 0.1, 0.2, 0.3]);
        let sizes = sizes(None);
        let ctx = ReportInputs {
            grid: "../shared/data/grid-s1".into(),
            manifest_rows: 500,
            held_out: (100, 7499),
            sizes: sizes.clone(),
            commands: vec!["triseme build $GRID".into()],
            svg_link: "results-reduction.svg".into(),
            invocation: "cargo xtask experiment reduction".into(),
            resamples: 1000,
            seed: 1,
        };
        let analyses = vec![(24, a.clone()), (1, a)];
        let md = render_markdown(&ctx, &analyses);
        assert_eq!(md, render_markdown(&ctx, &analyses));
        // Rows for full and 1/8: 6 methods × 2 settings in the cell tables, the size table, and
        // one degradation row (1/8) per setting.
        assert_eq!(
            md.lines().filter(|l| l.starts_with("| 1/8 | ") || l.starts_with("| full | ")).count(),
            2 * 2 * 6 + 2 + 2
        );
        assert!(md.contains("## `--average 1` (the paper's single optimal path)"));
        assert!(md.contains("![LVE and opening correlation"));
        let svg = render_svg(&analyses, &sizes);
        assert!(svg.starts_with("<svg ") && svg.trim_end().ends_with("</svg>"));
        assert_eq!(svg.matches("<polyline").count(), 2 * 2 * 5);
        // Each reduced size's models as hollow dots on the LVE panels: (2 + 4 + 8) × 5 series × 2.
        assert_eq!(svg.matches("stroke-opacity=\"0.6\"").count(), 14 * 5 * 2);
        assert!(!svg.contains("NaN") && !svg.contains("inf"));
    }

    #[test]
    fn the_hand_written_tail_survives_a_regenerated_report() {
        let first = keep_tail("# Report\nv1\n", "");
        assert_eq!(first, format!("# Report\nv1\n\n{TAIL_MARKER}\n"));
        let edited = format!("{first}\n## Mine\nkept\n");
        let second = keep_tail("# Report\nv2\n", &edited);
        assert_eq!(second, format!("# Report\nv2\n\n{TAIL_MARKER}\n\n## Mine\nkept\n"));
    }

    #[test]
    fn small_helpers() {
        let train: Vec<String> = (0..9).map(|i| format!("u{i}")).collect();
        assert_eq!(subset(&train, 4, 0), ["u0", "u4", "u8"]);
        assert_eq!(subset(&train, 4, 3), ["u3", "u7"]);
        assert_eq!(subset(&train, 1, 0).len(), 9);
        let mut parts: Vec<String> = (0..4).flat_map(|o| subset(&train, 4, o)).collect();
        parts.sort();
        assert_eq!(parts, train, "the parts partition the training set");
        assert_eq!(nice_ticks(1.93, 4.1), [2.0, 2.5, 3.0, 3.5, 4.0]);
        assert_eq!(trim_number(2.50), "2.5");
        let log = "built m.tsm from 400 utterances\n  star: axis populations [1, 2], 0 dropped branch(es); 39 phonemes learned, 9433 triphones\n";
        assert_eq!(triphones_from_build_log(log), Some(9433));
        assert_eq!(triphones_from_build_log("nothing"), None);
        let full = parse_table1("0000  AA, IY, Q†\n0001  IH, M\n(† no samples in the corpus)\n");
        assert_eq!(full["Q"], ("0000".to_owned(), false));
        assert_eq!(full["M"], ("0001".to_owned(), true));
        let other = parse_table1("0000  AA, M, Q\n0002  IH\n");
        // AA, M, Q and IH learned; only AA keeps its quartet (Q was a fallback in the full model).
        // Pairs over AA, M, IH (learned by both): full AA 0000, IH 0001, M 0001; other AA 0000,
        // M 0000, IH 0002. Candidate ⊂ desired per ordered pair, full vs other:
        // (AA←IH) F/F, (AA←M) F/T, (IH←AA) T/T, (IH←M) T/T, (M←AA) T/T, (M←IH) T/F → 4 of 6.
        let t = quartet_agreement(&full, &other);
        assert_eq!(t, TableAgreement { learned: 4, same: 1, within_one: 3, pairs: 6, pairs_same: 4 });
        // A table whose axes come out in another order matches once the axes are matched.
        let swapped = parse_table1("0000  AA\n0100  IH, M\n");
        assert_eq!(match_axes(&full, &swapped), [0, 2, 3, 1]);
        let t = quartet_agreement(&full, &swapped);
        assert_eq!((t.learned, t.same, t.within_one), (3, 3, 3));
        assert_eq!(relative_path(Path::new("/w/main"), Path::new("/w/shared/grid")), "../shared/grid");
        assert_eq!(relative_path(Path::new("/w/main/docs"), Path::new("/w/main/docs/a.svg")), "a.svg");
    }
}
