//! Evaluation: resynthesise held-out utterances from their own alignments and compare with the
//! recorded landmarks, next to two baselines.
//!
//! Metrics, per utterance and pooled over all frames, in the model's aligned reference frame
//! (pixels for GRID; both the synthesis and the registered recording are rigidly aligned on
//! the stable landmarks), in the image plane (x, y):
//! * **LVE** (lip vertex error, VOCA / FaceFormer / CodeTalker): per frame the maximum over the
//!   lip landmarks of the squared L2 error, averaged over frames (px²);
//! * **lip error** and **lower-face error**: mean L2 error over the lip landmarks and over the
//!   face-PCA region (px);
//! * **lip-opening correlation**: Pearson correlation over frames of the inner-lip opening
//!   (`y(lower) − y(upper)` of the configured inner-lip midline pair, landmarks 13/14 for GRID).
//!
//! Baselines: the **static mean face**, and **phoneme keyframes** (each phone's mean shape over
//! the training corpus placed at the phone's midpoint, linearly interpolated).

use std::collections::BTreeMap;

use rayon::prelude::*;
use serde::Serialize;
use triseme_core::{Alignment, LandmarkSeq, Matrix};

use crate::corpus::Corpus;
use crate::synth::{RuleKind, SynthOptions, Synthesizer};
use crate::{Error, Model};

/// Error statistics of one method on some frames.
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
}

/// Per-frame sums from which [`Metrics`] are computed (so pooling is exact).
#[derive(Debug, Clone, Default)]
struct Sums {
    frames: usize,
    lve: f64,
    lip: f64,
    lower: f64,
    opening_pred: Vec<f64>,
    opening_true: Vec<f64>,
}

impl Sums {
    fn add(&mut self, other: &Sums) {
        self.frames += other.frames;
        self.lve += other.lve;
        self.lip += other.lip;
        self.lower += other.lower;
        self.opening_pred.extend(&other.opening_pred);
        self.opening_true.extend(&other.opening_true);
    }

    fn metrics(&self) -> Metrics {
        let n = self.frames.max(1) as f64;
        Metrics {
            frames: self.frames,
            lve: self.lve / n,
            lip_error: self.lip / n,
            lower_face_error: self.lower / n,
            opening_correlation: pearson(&self.opening_pred, &self.opening_true),
        }
    }
}

fn pearson(a: &[f64], b: &[f64]) -> f64 {
    let n = a.len() as f64;
    if a.len() < 2 {
        return f64::NAN;
    }
    let (ma, mb) = (a.iter().sum::<f64>() / n, b.iter().sum::<f64>() / n);
    let (mut sab, mut saa, mut sbb) = (0.0, 0.0, 0.0);
    for (x, y) in a.iter().zip(b) {
        sab += (x - ma) * (y - mb);
        saa += (x - ma).powi(2);
        sbb += (y - mb).powi(2);
    }
    if saa == 0.0 || sbb == 0.0 { f64::NAN } else { sab / (saa * sbb).sqrt() }
}

/// An utterance's name and per-method sums.
type UtteranceSums = (String, BTreeMap<String, Sums>);

/// One evaluated utterance: metrics per method.
#[derive(Debug, Clone, Serialize)]
pub struct UtteranceReport {
    /// Utterance name.
    pub name: String,
    /// Metrics per method (`quartet`, `pca`, `classes`, `exact`, `mean-face`, `keyframes`).
    pub methods: BTreeMap<String, Metrics>,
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

/// Compares predicted frames with recorded ones (both aligned) frame by frame; NaN recorded
/// frames are skipped.
fn compare(pred: &LandmarkSeq, truth: &LandmarkSeq, layout: &EvalLayout) -> Sums {
    let mut s = Sums::default();
    let frames = pred.frames().min(truth.frames());
    let err = |t: usize, p: usize| {
        let a = pred.point(t, p);
        let b = truth.point(t, p);
        (f64::from(a[0]) - f64::from(b[0])).hypot(f64::from(a[1]) - f64::from(b[1]))
    };
    for t in 0..frames {
        if truth.is_missing(t) || pred.is_missing(t) {
            continue;
        }
        s.frames += 1;
        let lip: Vec<f64> = layout.lips.iter().map(|&p| err(t, p)).collect();
        s.lve += lip.iter().map(|e| e * e).fold(0.0, f64::max);
        s.lip += lip.iter().sum::<f64>() / lip.len() as f64;
        s.lower += layout.lower_face.iter().map(|&p| err(t, p)).sum::<f64>() / layout.lower_face.len() as f64;
        let opening = |seq: &LandmarkSeq| {
            f64::from(seq.point(t, layout.inner_lips[1])[1])
                - f64::from(seq.point(t, layout.inner_lips[0])[1])
        };
        s.opening_pred.push(opening(pred));
        s.opening_true.push(opening(truth));
    }
    s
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
/// build) under each rule in `rules`, plus both baselines.
pub fn evaluate(
    model: &Model,
    corpus: &Corpus,
    rules: &[RuleKind],
    options: &SynthOptions,
) -> Result<EvalReport, Error> {
    let layout = EvalLayout::of(model)?;
    let config = model.config()?;
    let synthesizers: Vec<(RuleKind, Synthesizer<'_>)> =
        rules.iter().map(|&r| Synthesizer::new(model, r).map(|s| (r, s))).collect::<Result<_, _>>()?;
    let mean_face: Vec<f32> = model.mean_face.iter().map(|&v| v as f32).collect();
    let face = triseme_animation::FaceLayout { mean_face: &mean_face, region: &model.face_region };
    let results: Vec<Result<UtteranceSums, (String, String)>> = corpus
        .utterances
        .par_iter()
        .map(|u| {
            let fail = |e: String| (u.name.clone(), e);
            let truth =
                model.registrar.register_named(&u.name, &u.landmarks).map_err(|e| fail(e.to_string()))?;
            let truth = &truth.frames;
            let fps = config.corpus.fps;
            // The synthesis timeline starts at the alignment's start; map it onto recorded frames.
            let offset = (u.phones.start() * fps).round() as usize;
            let shifted = |seq: LandmarkSeq| -> LandmarkSeq {
                if offset == 0 {
                    return seq;
                }
                let p = seq.points();
                let mut data = vec![f32::NAN; offset * p * 3];
                data.extend_from_slice(seq.as_slice());
                LandmarkSeq::new(seq.frames() + offset, p, data).expect("shape")
            };
            let mut methods = BTreeMap::new();
            let mut frames_out = 0;
            for (rule, synth) in &synthesizers {
                let s = synth
                    .synthesize(&u.phones, &SynthOptions { fps, ..options.clone() })
                    .map_err(|e| fail(e.to_string()))?;
                frames_out = s.animation.frames.frames();
                methods.insert(rule.name().to_owned(), compare(&shifted(s.animation.frames), truth, &layout));
            }
            if frames_out == 0 {
                frames_out = triseme_animation::Timeline::covering(u.phones.start(), u.phones.end(), fps)
                    .map_err(|e| fail(e.to_string()))?
                    .frames();
            }
            let still =
                LandmarkSeq::new(frames_out, model.points, mean_face.repeat(frames_out)).expect("shape");
            methods.insert("mean-face".to_owned(), compare(&shifted(still), truth, &layout));
            let key = keyframe_coefficients(model, &u.phones, fps, frames_out);
            let key = triseme_animation::reconstruct(&key, &model.face_pca, &face)
                .map_err(|e| fail(e.to_string()))?;
            methods.insert("keyframes".to_owned(), compare(&shifted(key), truth, &layout));
            Ok((u.name.clone(), methods))
        })
        .collect();
    let mut report = EvalReport { utterances: Vec::new(), pooled: BTreeMap::new(), skipped: Vec::new() };
    let mut pooled: BTreeMap<String, Sums> = BTreeMap::new();
    for r in results {
        match r {
            Ok((name, methods)) => {
                if methods.values().all(|s| s.frames == 0) {
                    report.skipped.push((name, "no frame could be compared".into()));
                    continue;
                }
                for (m, s) in &methods {
                    pooled.entry(m.clone()).or_default().add(s);
                }
                report.utterances.push(UtteranceReport {
                    name,
                    methods: methods.iter().map(|(m, s)| (m.clone(), s.metrics())).collect(),
                });
            }
            Err((name, why)) => report.skipped.push((name, why)),
        }
    }
    report.pooled = pooled.iter().map(|(m, s)| (m.clone(), s.metrics())).collect();
    Ok(report)
}
