//! Evaluation: resynthesise held-out utterances from their own alignments and compare with the
//! recorded landmarks, next to baselines.
//!
//! Metrics, per utterance and pooled over all frames, in the model's aligned reference frame
//! (pixels for GRID; both the synthesis and the registered recording are similarity-aligned on
//! the stable landmarks to the model's reference), in **3-D** (x, y and FaceMesh's relative z,
//! as the independent evaluator of `shared/QUALITY.md` scores them):
//! * **LVE** (lip vertex error, VOCA / FaceFormer / CodeTalker): per frame the maximum over the
//!   lip landmarks of the squared L2 error, averaged over frames (px²);
//! * **lip error** and **lower-face error**: mean L2 error over the lip landmarks and over the
//!   face-PCA region (px);
//! * **lip-opening correlation**: Pearson correlation over frames of the inner-lip opening, the
//!   distance between the configured inner-lip midline pair (landmarks 13/14 for GRID);
//! * liveliness, from the same opening: **amplitude** = std predicted / std recorded, **speed**
//!   = mean |Δ opening| per frame, predicted / recorded; **bilabial closure** = share of P/B/M
//!   phones whose predicted opening at the phone's middle frame is at most the recorded one
//!   plus 1 px; **open-vowel reach** = share of AA AE AH AO AW AY EY phones whose predicted opening
//!   there is at least 75 % of the recorded one.
//!
//! Methods are pluggable ([`Method`]): the synthesizer under each rule, the **static mean face**,
//! **phoneme keyframes** (each phone's mean shape over the training corpus placed at the phone's
//! midpoint, linearly interpolated) and the learned **sliding-window** regressors
//! ([`crate::window`]). [`bootstrap`] gives percentile intervals over utterances.

use std::collections::BTreeMap;

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;
use serde::Serialize;
use triseme_core::{Alignment, LandmarkSeq, Matrix, Phoneme};

use crate::corpus::Corpus;
use crate::synth::{RuleKind, SynthOptions, Synthesizer};
use crate::{Error, Model};

/// Error and liveliness statistics of one method on some frames.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct Metrics {
    /// Frames compared.
    pub frames: usize,
    /// Lip vertex error (px²).
    pub lve: f64,
    /// Mean lip landmark error (px).
    pub lip_error: f64,
    /// Mean lower-face landmark error (px).
    pub lower_face_error: f64,
    /// Pearson correlation of the inner-lip opening.
    pub opening_correlation: f64,
    /// Std of the predicted opening / std of the recorded one.
    pub amplitude: f64,
    /// Mean |Δ opening| per frame, predicted / recorded.
    pub speed: f64,
    /// Share of P/B/M phones closed at their middle (within 1 px of the recording).
    pub bilabial_closure: f64,
    /// Share of open-vowel phones reaching 75 % of the recorded opening at their middle.
    pub open_vowel_reach: f64,
}

/// Per-frame sums from which [`Metrics`] are computed (so pooling is exact).
#[derive(Debug, Clone, Default)]
pub struct Sums {
    frames: usize,
    lve: f64,
    lip: f64,
    lower: f64,
    opening_pred: Vec<f64>,
    opening_true: Vec<f64>,
    speed_pred: f64,
    speed_true: f64,
    closure: (usize, usize),
    reach: (usize, usize),
}

impl Sums {
    fn add(&mut self, other: &Sums) {
        self.frames += other.frames;
        self.lve += other.lve;
        self.lip += other.lip;
        self.lower += other.lower;
        self.opening_pred.extend(&other.opening_pred);
        self.opening_true.extend(&other.opening_true);
        self.speed_pred += other.speed_pred;
        self.speed_true += other.speed_true;
        self.closure.0 += other.closure.0;
        self.closure.1 += other.closure.1;
        self.reach.0 += other.reach.0;
        self.reach.1 += other.reach.1;
    }

    fn metrics(&self) -> Metrics {
        let n = self.frames.max(1) as f64;
        let share = |(hit, all): (usize, usize)| if all == 0 { f64::NAN } else { hit as f64 / all as f64 };
        let std_true = std_dev(&self.opening_true);
        Metrics {
            frames: self.frames,
            lve: self.lve / n,
            lip_error: self.lip / n,
            lower_face_error: self.lower / n,
            opening_correlation: pearson(&self.opening_pred, &self.opening_true),
            amplitude: if std_true > 0.0 { std_dev(&self.opening_pred) / std_true } else { f64::NAN },
            speed: if self.speed_true > 0.0 { self.speed_pred / self.speed_true } else { f64::NAN },
            bilabial_closure: share(self.closure),
            open_vowel_reach: share(self.reach),
        }
    }
}

fn std_dev(a: &[f64]) -> f64 {
    if a.len() < 2 {
        return f64::NAN;
    }
    let n = a.len() as f64;
    let m = a.iter().sum::<f64>() / n;
    (a.iter().map(|x| (x - m).powi(2)).sum::<f64>() / n).sqrt()
}

/// Pearson correlation (the evaluation's and the character validation's; one implementation,
/// in `triseme-util`).
pub(crate) use triseme_util::stats::pearson;

/// An utterance's name and per-method sums.
type UtteranceSums = (String, BTreeMap<String, Sums>);

/// One evaluated utterance: metrics per method.
#[derive(Debug, Clone, Serialize)]
pub struct UtteranceReport {
    /// Utterance name.
    pub name: String,
    /// Metrics per method (`quartet`, `pca`, `classes`, `exact`, `mean-face`, `keyframes`, …).
    pub methods: BTreeMap<String, Metrics>,
    /// The sums behind the metrics (for pooling and bootstrap).
    #[serde(skip)]
    pub sums: BTreeMap<String, Sums>,
}

/// A whole evaluation.
#[derive(Debug, Clone, Serialize)]
pub struct EvalReport {
    /// Per utterance.
    pub utterances: Vec<UtteranceReport>,
    /// Pooled over all frames of all utterances, per method.
    pub pooled: BTreeMap<String, Metrics>,
    /// Utterances skipped (no frame could be compared), with the reason.
    pub skipped: Vec<(String, String)>,
    /// Method names in the order they were given.
    pub order: Vec<String>,
}

/// Which landmarks the metrics use.
#[derive(Debug, Clone)]
pub struct EvalLayout {
    /// Lip landmarks (LVE, lip error).
    pub lips: Vec<usize>,
    /// Lower-face landmarks.
    pub lower_face: Vec<usize>,
    /// Inner-lip midline (upper, lower).
    pub inner_lips: [usize; 2],
}

impl EvalLayout {
    /// The layout a model was built with.
    pub fn of(model: &Model) -> Result<EvalLayout, Error> {
        let config = model.config()?;
        let lips = crate::build::resolve_set(&config.regions.eval_lips, model.points)?;
        Ok(EvalLayout { lips, lower_face: model.face_region.clone(), inner_lips: config.regions.inner_lips })
    }
}

const BILABIALS: [Phoneme; 3] = [Phoneme::P, Phoneme::B, Phoneme::M];
const OPEN_VOWELS: [Phoneme; 7] =
    [Phoneme::AA, Phoneme::AE, Phoneme::AH, Phoneme::AO, Phoneme::AW, Phoneme::AY, Phoneme::EY];

/// Compares predicted frames with recorded ones (both aligned, frame `f` at `(f + ½)/fps` of the
/// recording) frame by frame; NaN frames are skipped.
fn compare(
    pred: &LandmarkSeq,
    truth: &LandmarkSeq,
    layout: &EvalLayout,
    phones: &Alignment,
    fps: f64,
) -> Sums {
    let mut s = Sums::default();
    let frames = pred.frames().min(truth.frames());
    let err = |t: usize, p: usize| {
        let (a, b) = (pred.point(t, p), truth.point(t, p));
        let d: f64 = (0..3).map(|c| (f64::from(a[c]) - f64::from(b[c])).powi(2)).sum();
        d.sqrt()
    };
    let opening = |seq: &LandmarkSeq, t: usize| {
        let (a, b) = (seq.point(t, layout.inner_lips[0]), seq.point(t, layout.inner_lips[1]));
        (0..3).map(|c| (f64::from(a[c]) - f64::from(b[c])).powi(2)).sum::<f64>().sqrt()
    };
    let valid = |t: usize| t < frames && !truth.is_missing(t) && !pred.is_missing(t);
    for t in 0..frames {
        if !valid(t) {
            continue;
        }
        s.frames += 1;
        let lip: Vec<f64> = layout.lips.iter().map(|&p| err(t, p)).collect();
        s.lve += lip.iter().map(|e| e * e).fold(0.0, f64::max);
        s.lip += lip.iter().sum::<f64>() / lip.len() as f64;
        s.lower += layout.lower_face.iter().map(|&p| err(t, p)).sum::<f64>() / layout.lower_face.len() as f64;
        s.opening_pred.push(opening(pred, t));
        s.opening_true.push(opening(truth, t));
        if t > 0 && valid(t - 1) {
            s.speed_pred += (opening(pred, t) - opening(pred, t - 1)).abs();
            s.speed_true += (opening(truth, t) - opening(truth, t - 1)).abs();
        }
    }
    for seg in phones.segments() {
        let mid = ((seg.start + seg.end) / 2.0 * fps).floor();
        if mid.is_nan() || mid < 0.0 || !valid(mid as usize) {
            continue;
        }
        let t = mid as usize;
        let (p, r) = (opening(pred, t), opening(truth, t));
        if BILABIALS.contains(&seg.phoneme) {
            s.closure.1 += 1;
            s.closure.0 += usize::from(p <= r + 1.0);
        } else if OPEN_VOWELS.contains(&seg.phoneme) {
            s.reach.1 += 1;
            s.reach.0 += usize::from(p >= 0.75 * r);
        }
    }
    s
}

/// A method under evaluation: a name and a function from a held-out utterance's alignment to
/// face coefficients (`frames × k`) on the timeline `start + (n + ½)/fps`, `n < frames`.
pub struct Method<'a> {
    /// Its name in the report.
    pub name: String,
    /// The prediction.
    #[allow(clippy::type_complexity)]
    pub predict: Box<dyn Fn(&Alignment, f64, usize) -> Result<Matrix, Error> + Sync + 'a>,
}

impl<'a> Method<'a> {
    /// The synthesizer with `options` (fps is overridden by the corpus's).
    pub fn synth(name: impl Into<String>, synth: &'a Synthesizer<'a>, options: SynthOptions) -> Method<'a> {
        Method {
            name: name.into(),
            predict: Box::new(move |a, fps, _| {
                let selection = synth.select(a)?;
                synth.coefficients(a, &selection, &SynthOptions { fps, ..options.clone() })
            }),
        }
    }

    /// The static mean face.
    pub fn mean_face(model: &'a Model) -> Method<'a> {
        let k = model.face_pca.components();
        Method { name: "mean-face".into(), predict: Box::new(move |_, _, n| Ok(Matrix::zeros(n, k))) }
    }

    /// Phoneme keyframes.
    pub fn keyframes(model: &'a Model) -> Method<'a> {
        Method {
            name: "keyframes".into(),
            predict: Box::new(move |a, fps, n| Ok(keyframe_coefficients(model, a, fps, n))),
        }
    }

    /// A learned sliding-window regressor.
    pub fn window(
        name: impl Into<String>,
        model: &'a Model,
        window: &'a triseme_window::WindowModel,
    ) -> Method<'a> {
        let model_fps = model.db.utterances().first().map_or(25.0, |u| u.fps());
        Method {
            name: name.into(),
            predict: Box::new(move |a, fps, n| {
                crate::window::predict(window, model_fps, a, a.start(), fps, n)
            }),
        }
    }
}

/// The phoneme-keyframe baseline's coefficients: each phone's training mean at its midpoint,
/// linearly interpolated, at frame centres `start + (n + 0.5)/fps`.
pub fn keyframe_coefficients(model: &Model, alignment: &Alignment, fps: f64, frames: usize) -> Matrix {
    let k = model.face_pca.components();
    let keys: Vec<(f64, Vec<f64>)> = alignment
        .segments()
        .iter()
        .map(|s| {
            (
                (s.start + s.end) / 2.0,
                model.phone_means.get(&s.phoneme).cloned().unwrap_or_else(|| vec![0.0; k]),
            )
        })
        .collect();
    let mut out = Matrix::zeros(frames, k);
    for n in 0..frames {
        let t = alignment.start() + (n as f64 + 0.5) / fps;
        let j = keys.partition_point(|(kt, _)| *kt <= t);
        let row = out.row_mut(n);
        if j == 0 {
            row.copy_from_slice(&keys[0].1);
        } else if j == keys.len() {
            row.copy_from_slice(&keys[keys.len() - 1].1);
        } else {
            let (t0, a) = (&keys[j - 1].0, &keys[j - 1].1);
            let (t1, b) = (&keys[j].0, &keys[j].1);
            let w = (t - t0) / (t1 - t0);
            for ((o, x), y) in row.iter_mut().zip(a).zip(b) {
                *o = (1.0 - w) * x + w * y;
            }
        }
    }
    out
}

/// Evaluates `model` on every utterance of `corpus` (which should be held out of the model's
/// build) under each rule in `rules`, plus the keyframe and mean-face baselines.
pub fn evaluate(
    model: &Model,
    corpus: &Corpus,
    rules: &[RuleKind],
    options: &SynthOptions,
) -> Result<EvalReport, Error> {
    let synthesizers: Vec<(RuleKind, Synthesizer<'_>)> =
        rules.iter().map(|&r| Synthesizer::new(model, r).map(|s| (r, s))).collect::<Result<_, _>>()?;
    let mut methods: Vec<Method<'_>> =
        synthesizers.iter().map(|(r, s)| Method::synth(r.name(), s, options.clone())).collect();
    methods.push(Method::keyframes(model));
    methods.push(Method::mean_face(model));
    evaluate_methods(model, corpus, &methods)
}

/// Evaluates each of `methods` on every utterance of `corpus`.
pub fn evaluate_methods(model: &Model, corpus: &Corpus, methods: &[Method<'_>]) -> Result<EvalReport, Error> {
    let layout = EvalLayout::of(model)?;
    let config = model.config()?;
    let mean_face: Vec<f32> = model.mean_face.iter().map(|&v| v as f32).collect();
    let face = triseme_animation::FaceLayout { mean_face: &mean_face, region: &model.face_region };
    let fps = config.corpus.fps;
    let results: Vec<Result<UtteranceSums, (String, String)>> = corpus
        .utterances
        .par_iter()
        .map(|u| {
            let fail = |e: String| (u.name.clone(), e);
            let truth =
                model.registrar.register_named(&u.name, &u.landmarks).map_err(|e| fail(e.to_string()))?;
            let truth = &truth.frames;
            let frames = triseme_animation::Timeline::covering(u.phones.start(), u.phones.end(), fps)
                .map_err(|e| fail(e.to_string()))?
                .frames();
            // The synthesis timeline starts at the alignment's start; map it onto recorded frames.
            let offset = (u.phones.start() * fps).round() as usize;
            let mut sums = BTreeMap::new();
            for m in methods {
                let coefficients = (m.predict)(&u.phones, fps, frames).map_err(|e| fail(e.to_string()))?;
                let seq = triseme_animation::reconstruct(&coefficients, &model.face_pca, &face)
                    .map_err(|e| fail(e.to_string()))?;
                let seq = if offset == 0 {
                    seq
                } else {
                    let p = seq.points();
                    let mut data = vec![f32::NAN; offset * p * 3];
                    data.extend_from_slice(seq.as_slice());
                    LandmarkSeq::new(seq.frames() + offset, p, data).map_err(|e| fail(e.to_string()))?
                };
                sums.insert(m.name.clone(), compare(&seq, truth, &layout, &u.phones, fps));
            }
            Ok((u.name.clone(), sums))
        })
        .collect();
    let mut report = EvalReport {
        utterances: Vec::new(),
        pooled: BTreeMap::new(),
        skipped: Vec::new(),
        order: methods.iter().map(|m| m.name.clone()).collect(),
    };
    let mut pooled: BTreeMap<String, Sums> = BTreeMap::new();
    for r in results {
        match r {
            Ok((name, sums)) => {
                if sums.values().all(|s| s.frames == 0) {
                    report.skipped.push((name, "no frame could be compared".into()));
                    continue;
                }
                for (m, s) in &sums {
                    pooled.entry(m.clone()).or_default().add(s);
                }
                report.utterances.push(UtteranceReport {
                    name,
                    methods: sums.iter().map(|(m, s)| (m.clone(), s.metrics())).collect(),
                    sums,
                });
            }
            Err((name, why)) => report.skipped.push((name, why)),
        }
    }
    report.pooled = pooled.iter().map(|(m, s)| (m.clone(), s.metrics())).collect();
    Ok(report)
}

/// A 95 % percentile interval.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Interval {
    /// 2.5 % quantile.
    pub low: f64,
    /// 97.5 % quantile.
    pub high: f64,
}

/// Bootstrap intervals of one method's pooled metrics, resampling utterances.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct MetricIntervals {
    /// LVE.
    pub lve: Interval,
    /// Lip-opening r.
    pub opening_correlation: Interval,
    /// Amplitude.
    pub amplitude: Interval,
    /// Speed.
    pub speed: Interval,
    /// Bilabial closure.
    pub bilabial_closure: Interval,
    /// Open-vowel reach.
    pub open_vowel_reach: Interval,
    /// LVE of this method divided by the reference method's LVE (paired resampling), if a
    /// reference was given.
    pub lve_ratio: Option<Interval>,
}

/// Percentile-bootstrap intervals for `method` over `resamples` resamplings of the utterances
/// (seeded, so the same report and seed give the same intervals); `reference` adds the paired
/// LVE ratio.
pub fn bootstrap(
    report: &EvalReport,
    method: &str,
    reference: Option<&str>,
    resamples: usize,
    seed: u64,
) -> Option<MetricIntervals> {
    let utts: Vec<&UtteranceReport> =
        report.utterances.iter().filter(|u| u.sums.contains_key(method)).collect();
    if utts.is_empty() || resamples == 0 {
        return None;
    }
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut draws: Vec<[f64; 7]> = Vec::with_capacity(resamples);
    for _ in 0..resamples {
        let mut s = Sums::default();
        let mut r = Sums::default();
        for _ in 0..utts.len() {
            let u = utts[rng.random_range(0..utts.len())];
            s.add(&u.sums[method]);
            if let Some(m) = reference.and_then(|name| u.sums.get(name)) {
                r.add(m);
            }
        }
        let m = s.metrics();
        let ratio = if r.frames > 0 { m.lve / r.metrics().lve } else { f64::NAN };
        draws.push([
            m.lve,
            m.opening_correlation,
            m.amplitude,
            m.speed,
            m.bilabial_closure,
            m.open_vowel_reach,
            ratio,
        ]);
    }
    let interval = |k: usize| {
        let mut v: Vec<f64> = draws.iter().map(|d| d[k]).filter(|x| x.is_finite()).collect();
        v.sort_by(f64::total_cmp);
        if v.is_empty() {
            return Interval { low: f64::NAN, high: f64::NAN };
        }
        let q = |p: f64| v[((p * (v.len() - 1) as f64).round() as usize).min(v.len() - 1)];
        Interval { low: q(0.025), high: q(0.975) }
    };
    Some(MetricIntervals {
        lve: interval(0),
        opening_correlation: interval(1),
        amplitude: interval(2),
        speed: interval(3),
        bilabial_closure: interval(4),
        open_vowel_reach: interval(5),
        lve_ratio: reference.map(|_| interval(6)),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use triseme_core::PhoneSegment;

    /// A 4-point face whose inner lips (points 0 and 1) open and close over `frames` frames.
    fn face(frames: usize, scale: f32) -> LandmarkSeq {
        let mut data = Vec::with_capacity(frames * 4 * 3);
        for t in 0..frames {
            let open = scale * (1.0 + (t as f32 * 0.7).sin()) * 5.0;
            data.extend_from_slice(&[0.0, 0.0, 0.0, 0.0, open, 0.0, 3.0, 1.0, 0.0, -3.0, 1.0, 0.0]);
        }
        LandmarkSeq::new(frames, 4, data).unwrap()
    }

    fn layout() -> EvalLayout {
        EvalLayout { lips: vec![0, 1, 2, 3], lower_face: vec![0, 1, 2, 3], inner_lips: [0, 1] }
    }

    fn phones() -> Alignment {
        let p = [Phoneme::SIL, Phoneme::B, Phoneme::AA, Phoneme::M, Phoneme::SIL];
        Alignment::new(
            p.iter()
                .enumerate()
                .map(|(i, &phoneme)| PhoneSegment {
                    phoneme,
                    start: 0.2 * i as f64,
                    end: 0.2 * (i + 1) as f64,
                })
                .collect(),
        )
        .unwrap()
    }

    #[test]
    fn the_truth_scores_perfectly_and_a_still_face_has_no_liveliness() {
        let truth = face(25, 1.0);
        let m = compare(&truth, &truth, &layout(), &phones(), 25.0).metrics();
        assert_eq!(m.frames, 25);
        assert_eq!(m.lve, 0.0);
        assert!((m.amplitude - 1.0).abs() < 1e-12 && (m.speed - 1.0).abs() < 1e-12);
        assert!((m.opening_correlation - 1.0).abs() < 1e-12);
        assert_eq!((m.bilabial_closure, m.open_vowel_reach), (1.0, 1.0));
        // Half the motion: half the amplitude and speed, r still 1.
        let half = compare(&face(25, 0.5), &truth, &layout(), &phones(), 25.0).metrics();
        assert!((half.amplitude - 0.5).abs() < 1e-6 && (half.speed - 0.5).abs() < 1e-6, "{half:?}");
        assert!(half.lve > 0.0);
        // A still face: no amplitude, no speed, r undefined.
        let still = LandmarkSeq::new(25, 4, face(1, 1.0).as_slice().repeat(25)).unwrap();
        let s = compare(&still, &truth, &layout(), &phones(), 25.0).metrics();
        assert_eq!((s.amplitude, s.speed), (0.0, 0.0));
        assert!(s.opening_correlation.is_nan());
    }

    #[test]
    fn closure_and_reach_are_judged_at_the_phone_middle() {
        let truth = face(25, 1.0);
        // A prediction whose lips are 3 px more open everywhere: bilabials fail (> 1 px), the
        // open vowel reaches.
        let mut open = truth.clone();
        for t in 0..25 {
            open.frame_mut(t)[4] += 3.0;
        }
        let m = compare(&open, &truth, &layout(), &phones(), 25.0).metrics();
        assert_eq!(m.bilabial_closure, 0.0);
        assert_eq!(m.open_vowel_reach, 1.0);
    }
}
