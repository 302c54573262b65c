//! Learned sliding-window predictors of face motion from frame-level phone labels, after
//! Taylor et al. 2017 (*A deep learning approach for generalized speech animation*).
//!
//! # The model
//!
//! Every frame `t` of an utterance carries a label (the phone whose interval contains the frame
//! centre). The input at `t` is the one-hot code of the labels of frames `t − h … t + h`
//! (`input_frames = 2h + 1`, the ends padded with the first and last label); the output is the
//! window of `output_frames = 2g + 1` target rows `t − g … t + g` (e.g. face-PCA coefficients),
//! standardised per column. A prediction for an utterance averages, for each frame, the (up to)
//! `output_frames` windows that cover it.
//!
//! Two regressors share that framing:
//! * [`Ridge`]: closed form, the penalty chosen among a grid by exact leave-one-out error (the
//!   hat-matrix identity, so no refit per left-out pair);
//! * [`Mlp`]: two hidden ReLU layers trained with Adam on mini-batches, L2 penalty and early
//!   stopping on a held-out tenth of the pairs — the recipe of scikit-learn's `MLPRegressor`
//!   (Glorot-uniform initialisation, gradient `(Xᵀδ + αW)/batch`), re-implemented on faer's
//!   matrix products. The first layer is a gather (the inputs are one-hot), the others are dense.
//!
//! Everything is deterministic: the only randomness (initialisation, validation split,
//! shuffling) draws from a seeded `ChaCha8Rng`, and the matrix products' summation order does
//! not depend on the thread count (tested: 1 and 2 threads give the same weights).
//!
//! This crate knows nothing about phonemes or faces: labels are `u16` indices below
//! [`WindowSpec::labels`] (a label at or above it is "unknown": no input unit fires), targets are
//! rows of `f32`.

use faer::linalg::matmul::matmul;
use faer::linalg::solvers::Solve;
use faer::{Accum, MatMut, MatRef, Par, Side};
use rand::seq::SliceRandom;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

/// Errors of this crate.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum WindowError {
    /// A window length is even or zero.
    #[error("window: {name} must be odd and at least 1 frame, got {value}")]
    BadWindow {
        /// Which window.
        name: &'static str,
        /// Its value.
        value: usize,
    },
    /// A sequence's arrays disagree in length.
    #[error("window: sequence {index} has {labels} labels but {rows} target rows of {dim} values")]
    Shape {
        /// Which sequence.
        index: usize,
        /// Labels given.
        labels: usize,
        /// Target rows given.
        rows: usize,
        /// Values per row expected.
        dim: usize,
    },
    /// Too few training pairs.
    #[error(
        "window: {pairs} training pairs (frames whose whole output window is valid); need at least {needed}"
    )]
    TooFewPairs {
        /// Pairs found.
        pairs: usize,
        /// Pairs needed.
        needed: usize,
    },
    /// A target value is not finite.
    #[error("window: sequence {index}, frame {frame}: target value {value} is not finite")]
    NonFinite {
        /// Which sequence.
        index: usize,
        /// Which frame.
        frame: usize,
        /// The value.
        value: f32,
    },
    /// A hyper-parameter is out of range.
    #[error("window: {name} = {value} is out of range ({expected})")]
    Parameter {
        /// Its name.
        name: &'static str,
        /// Its value.
        value: f64,
        /// What is expected.
        expected: &'static str,
    },
    /// The ridge system could not be factorised.
    #[error("window: the ridge normal equations are not positive definite (penalty {penalty})")]
    Singular {
        /// The penalty tried.
        penalty: f64,
    },
    /// A model's arrays disagree with its spec (a corrupted bundle).
    #[error("window: the model's weights do not match its shape ({what})")]
    Corrupt {
        /// What disagrees.
        what: &'static str,
    },
}

/// Shape of a window model.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct WindowSpec {
    /// Number of distinct labels (one-hot width per frame).
    pub labels: usize,
    /// Frames of labels in the input window (odd).
    pub input_frames: usize,
    /// Frames of targets in the output window (odd).
    pub output_frames: usize,
    /// Values per target row.
    pub dim: usize,
}

impl WindowSpec {
    fn validate(&self) -> Result<(), WindowError> {
        for (name, value) in [("input_frames", self.input_frames), ("output_frames", self.output_frames)] {
            if value == 0 || value % 2 == 0 {
                return Err(WindowError::BadWindow { name, value });
            }
        }
        if self.labels == 0 || self.labels > usize::from(u16::MAX) {
            return Err(WindowError::Parameter {
                name: "labels",
                value: self.labels as f64,
                expected: "1 to 65535",
            });
        }
        if self.dim == 0 {
            return Err(WindowError::Parameter { name: "dim", value: 0.0, expected: "at least 1" });
        }
        Ok(())
    }

    /// Input features: one-hot labels per input frame.
    pub fn features(&self) -> usize {
        self.labels * self.input_frames
    }

    /// Output columns: target rows per output frame.
    pub fn outputs(&self) -> usize {
        self.dim * self.output_frames
    }

    /// The active input units at frame `t` of `labels` (edge-padded), in input-frame order.
    fn active(&self, labels: &[u16], t: usize, out: &mut Vec<usize>) {
        out.clear();
        let h = (self.input_frames / 2) as isize;
        let last = labels.len() as isize - 1;
        for o in 0..self.input_frames {
            let f = (t as isize + o as isize - h).clamp(0, last) as usize;
            let l = usize::from(labels[f]);
            if l < self.labels {
                out.push(o * self.labels + l);
            }
        }
    }
}

/// One training utterance.
#[derive(Debug, Clone, Copy)]
pub struct Sequence<'a> {
    /// A label per frame.
    pub labels: &'a [u16],
    /// `frames × dim` target rows, row-major.
    pub targets: &'a [f32],
    /// Whether each frame's target is valid (missing frames are never an output).
    pub valid: Option<&'a [bool]>,
}

/// The training pairs of `seqs`: `(sequence, centre frame)` for every frame whose whole output
/// window lies inside the sequence and is valid.
fn pairs(spec: &WindowSpec, seqs: &[Sequence<'_>]) -> Result<Vec<(usize, usize)>, WindowError> {
    spec.validate()?;
    let g = spec.output_frames / 2;
    let mut out = Vec::new();
    for (i, s) in seqs.iter().enumerate() {
        let frames = s.labels.len();
        if s.targets.len() != frames * spec.dim || s.valid.is_some_and(|v| v.len() != frames) {
            return Err(WindowError::Shape {
                index: i,
                labels: frames,
                rows: s.targets.len() / spec.dim,
                dim: spec.dim,
            });
        }
        if let Some((k, &value)) = s.targets.iter().enumerate().find(|(_, v)| !v.is_finite()) {
            return Err(WindowError::NonFinite { index: i, frame: k / spec.dim, value });
        }
        let ok = |f: usize| s.valid.is_none_or(|v| v[f]);
        for t in g..frames.saturating_sub(g) {
            if (t - g..=t + g).all(ok) {
                out.push((i, t));
            }
        }
    }
    Ok(out)
}

/// Per-column mean and standard deviation of the output windows (for standardising).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Standardiser {
    /// Mean per output column.
    pub mean: Vec<f32>,
    /// Standard deviation per output column (1 where a column is constant).
    pub scale: Vec<f32>,
}

fn output_window(spec: &WindowSpec, s: &Sequence<'_>, t: usize, out: &mut [f32]) {
    let g = spec.output_frames / 2;
    let d = spec.dim;
    out.copy_from_slice(&s.targets[(t - g) * d..(t + g + 1) * d]);
}

fn standardiser(spec: &WindowSpec, seqs: &[Sequence<'_>], pairs: &[(usize, usize)]) -> Standardiser {
    let q = spec.outputs();
    let mut sum = vec![0.0f64; q];
    let mut sq = vec![0.0f64; q];
    let mut row = vec![0.0f32; q];
    for &(i, t) in pairs {
        output_window(spec, &seqs[i], t, &mut row);
        for ((s, s2), &v) in sum.iter_mut().zip(sq.iter_mut()).zip(&row) {
            *s += f64::from(v);
            *s2 += f64::from(v) * f64::from(v);
        }
    }
    let n = pairs.len().max(1) as f64;
    let mean: Vec<f64> = sum.iter().map(|s| s / n).collect();
    let scale = sq
        .iter()
        .zip(&mean)
        .map(|(s2, m)| {
            let var = (s2 / n - m * m).max(0.0);
            if var > 1e-24 { var.sqrt() as f32 } else { 1.0 }
        })
        .collect();
    Standardiser { mean: mean.iter().map(|&m| m as f32).collect(), scale }
}

/// Averages overlapping output windows into per-frame rows: `windows` holds one standardised
/// window per frame (`frames × outputs`).
fn overlap_average(spec: &WindowSpec, std: &Standardiser, windows: &[f32], frames: usize) -> Vec<f32> {
    let (d, g) = (spec.dim, spec.output_frames / 2);
    let q = spec.outputs();
    let mut sum = vec![0.0f64; frames * d];
    let mut count = vec![0u32; frames];
    for t in 0..frames {
        let w = &windows[t * q..(t + 1) * q];
        for o in 0..spec.output_frames {
            let f = t as isize + o as isize - g as isize;
            if f < 0 || f >= frames as isize {
                continue;
            }
            let f = f as usize;
            count[f] += 1;
            for j in 0..d {
                let c = o * d + j;
                sum[f * d + j] += f64::from(w[c] * std.scale[c] + std.mean[c]);
            }
        }
    }
    sum.iter().enumerate().map(|(k, s)| (s / f64::from(count[k / d].max(1))) as f32).collect()
}

/// Ridge regression from the one-hot window to the standardised output window.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Ridge {
    /// The shape.
    pub spec: WindowSpec,
    /// The penalty chosen.
    pub penalty: f64,
    /// Leave-one-out mean squared error (standardised units, per output column) per penalty tried.
    pub loo: Vec<(f64, f64)>,
    /// `(features + 1) × outputs` weights, row-major; the last row is the intercept.
    pub weights: Vec<f32>,
    /// Output standardisation.
    pub standardiser: Standardiser,
}

/// The ridge penalties tried by default: 12 values, log-spaced over 10⁻² … 10³.
pub fn default_penalties() -> Vec<f64> {
    (0..12).map(|i| 10f64.powf(-2.0 + 5.0 * i as f64 / 11.0)).collect()
}

impl Ridge {
    /// Fits on every valid window of `seqs`, choosing the penalty among `penalties` by exact
    /// leave-one-out error. The intercept is not penalised.
    pub fn fit(spec: WindowSpec, seqs: &[Sequence<'_>], penalties: &[f64]) -> Result<Ridge, WindowError> {
        let pairs = pairs(&spec, seqs)?;
        if pairs.len() < 2 {
            return Err(WindowError::TooFewPairs { pairs: pairs.len(), needed: 2 });
        }
        if penalties.is_empty() || penalties.iter().any(|p| !(p.is_finite() && *p > 0.0)) {
            return Err(WindowError::Parameter {
                name: "penalty",
                value: f64::NAN,
                expected: "finite, > 0, at least one",
            });
        }
        let std = standardiser(&spec, seqs, &pairs);
        let (p, q) = (spec.features() + 1, spec.outputs());
        // Normal equations from the one-hot structure: A = XᵀX counts co-occurrences, B = XᵀY.
        let mut a = faer::Mat::<f64>::zeros(p, p);
        let mut b = faer::Mat::<f64>::zeros(p, q);
        let mut active = Vec::new();
        let mut ys = vec![0.0f32; pairs.len() * q];
        let mut actives: Vec<Vec<usize>> = Vec::with_capacity(pairs.len());
        for (n, &(i, t)) in pairs.iter().enumerate() {
            let s = &seqs[i];
            spec.active(s.labels, t, &mut active);
            active.push(p - 1);
            let y = &mut ys[n * q..(n + 1) * q];
            output_window(&spec, s, t, y);
            for (c, v) in y.iter_mut().enumerate() {
                *v = (*v - std.mean[c]) / std.scale[c];
            }
            for &x in &active {
                for &z in &active {
                    a[(x, z)] += 1.0;
                }
                for (c, &v) in y.iter().enumerate() {
                    b[(x, c)] += f64::from(v);
                }
            }
            actives.push(active.clone());
        }
        let mut best: Option<(f64, f64, faer::Mat<f64>)> = None;
        let mut loo = Vec::new();
        let eye = faer::Mat::<f64>::identity(p, p);
        for &penalty in penalties {
            let mut reg = a.clone();
            for j in 0..p - 1 {
                reg[(j, j)] += penalty;
            }
            // The intercept row is kept solvable with a tiny ridge of its own.
            reg[(p - 1, p - 1)] += 1e-9;
            let llt = reg.llt(Side::Lower).map_err(|_| WindowError::Singular { penalty })?;
            let w = llt.solve(&b);
            let inv = llt.solve(&eye);
            let mut err = 0.0;
            for (n, act) in actives.iter().enumerate() {
                let h: f64 = act.iter().map(|&x| act.iter().map(|&z| inv[(x, z)]).sum::<f64>()).sum();
                let y = &ys[n * q..(n + 1) * q];
                let mut e = 0.0;
                for (c, &v) in y.iter().enumerate() {
                    let pred: f64 = act.iter().map(|&x| w[(x, c)]).sum();
                    e += (f64::from(v) - pred).powi(2);
                }
                err += e / (1.0f64 - h).max(1e-9).powi(2);
            }
            let mse = err / (pairs.len() * q) as f64;
            loo.push((penalty, mse));
            if best.as_ref().is_none_or(|(m, _, _)| mse < *m) {
                best = Some((mse, penalty, w));
            }
        }
        let (_, penalty, w) = best.expect("at least one penalty");
        let mut weights = vec![0.0f32; p * q];
        for r in 0..p {
            for c in 0..q {
                weights[r * q + c] = w[(r, c)] as f32;
            }
        }
        Ok(Ridge { spec, penalty, loo, weights, standardiser: std })
    }

    /// Predicted target rows (`frames × dim`) for a label sequence.
    pub fn predict(&self, labels: &[u16]) -> Result<Vec<f32>, WindowError> {
        let (p, q) = (self.spec.features() + 1, self.spec.outputs());
        if self.weights.len() != p * q
            || self.standardiser.mean.len() != q
            || self.standardiser.scale.len() != q
        {
            return Err(WindowError::Corrupt { what: "ridge weights" });
        }
        if labels.is_empty() {
            return Ok(Vec::new());
        }
        let mut windows = vec![0.0f32; labels.len() * q];
        let mut active = Vec::new();
        for t in 0..labels.len() {
            self.spec.active(labels, t, &mut active);
            active.push(p - 1);
            let out = &mut windows[t * q..(t + 1) * q];
            for &x in &active {
                out.iter_mut().zip(&self.weights[x * q..(x + 1) * q]).for_each(|(o, w)| *o += w);
            }
        }
        Ok(overlap_average(&self.spec, &self.standardiser, &windows, labels.len()))
    }
}

/// Hyper-parameters of [`Mlp::fit`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct MlpConfig {
    /// Units in each of the two hidden layers.
    pub hidden: usize,
    /// L2 penalty α (scikit-learn's `alpha`).
    pub alpha: f64,
    /// Adam's learning rate.
    pub learning_rate: f64,
    /// Mini-batch size.
    pub batch: usize,
    /// At most this many epochs.
    pub max_epochs: usize,
    /// Stop after this many epochs without a validation improvement of at least `tol`.
    pub patience: usize,
    /// Minimum improvement of the validation R².
    pub tol: f64,
    /// Share of the pairs held out for early stopping.
    pub validation: f64,
    /// The step is multiplied by this after each epoch (1: a constant step).
    #[serde(default = "one")]
    pub decay: f64,
    /// Seed of every random choice.
    pub seed: u64,
}

impl Default for MlpConfig {
    fn default() -> Self {
        MlpConfig {
            hidden: 1024,
            alpha: 1e-2,
            learning_rate: 1e-3,
            batch: 256,
            max_epochs: 60,
            patience: 6,
            tol: 1e-4,
            validation: 0.1,
            decay: 1.0,
            seed: 0,
        }
    }
}

fn one() -> f64 {
    1.0
}

/// A two-hidden-layer ReLU network from the one-hot window to the standardised output window.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Mlp {
    /// The shape.
    pub spec: WindowSpec,
    /// Hidden units per layer.
    pub hidden: usize,
    /// `features × hidden`, row-major.
    pub w1: Vec<f32>,
    /// `hidden`.
    pub b1: Vec<f32>,
    /// `hidden × hidden`.
    pub w2: Vec<f32>,
    /// `hidden`.
    pub b2: Vec<f32>,
    /// `hidden × outputs`.
    pub w3: Vec<f32>,
    /// `outputs`.
    pub b3: Vec<f32>,
    /// Output standardisation.
    pub standardiser: Standardiser,
    /// Validation R² after each epoch (the weights kept are those of the best).
    pub validation_r2: Vec<f64>,
}

/// The matrix products' parallelism: rayon's current pool. faer splits the *output* of a
/// product between threads and never a sum, so every entry is computed in the same order
/// whatever the thread count (the tests compare 1 and 2 threads bit for bit).
fn par() -> Par {
    Par::rayon(0)
}

fn rm(x: &[f32], r: usize, c: usize) -> MatRef<'_, f32> {
    MatRef::from_row_major_slice(x, r, c)
}

fn rm_mut(x: &mut [f32], r: usize, c: usize) -> MatMut<'_, f32> {
    MatMut::from_row_major_slice_mut(x, r, c)
}

/// Glorot-uniform initial weights and biases (scikit-learn's, factor 6 for ReLU).
fn glorot(rng: &mut ChaCha8Rng, fan_in: usize, fan_out: usize) -> (Vec<f32>, Vec<f32>) {
    let bound = (6.0 / (fan_in + fan_out) as f64).sqrt();
    let w = (0..fan_in * fan_out).map(|_| rng.random_range(-bound..bound) as f32).collect();
    let b = (0..fan_out).map(|_| rng.random_range(-bound..bound) as f32).collect();
    (w, b)
}

struct Adam {
    m: Vec<f32>,
    v: Vec<f32>,
}

impl Adam {
    fn new(n: usize) -> Adam {
        Adam { m: vec![0.0; n], v: vec![0.0; n] }
    }

    /// The bias-corrected step size of step `t`.
    fn rate(lr: f64, t: i32) -> f32 {
        let (b1, b2) = (0.9f64, 0.999f64);
        (lr * (1.0 - b2.powi(t)).sqrt() / (1.0 - b1.powi(t))) as f32
    }

    #[inline(always)]
    fn step(&mut self, w: &mut [f32], g: &[f32], lr: f64, t: i32) {
        Adam::update(w, g, &mut self.m, &mut self.v, Adam::rate(lr, t));
    }

    /// One Adam update of `w` with gradient `g` and moments `m`, `v` (equal lengths).
    #[inline(always)]
    fn update(w: &mut [f32], g: &[f32], m: &mut [f32], v: &mut [f32], lr_t: f32) {
        let eps = 1e-8f64;
        for (((w, &g), m), v) in w.iter_mut().zip(g).zip(m.iter_mut()).zip(v.iter_mut()) {
            *m = 0.9 * *m + 0.1 * g;
            *v = 0.999 * *v + 0.001 * g * g;
            *w -= lr_t * *m / (v.sqrt() + eps as f32);
        }
    }
}

/// For each input unit, the batch rows whose input has it on, in batch order (compressed rows).
struct Inverted {
    start: Vec<u32>,
    rows: Vec<u32>,
}

impl Inverted {
    /// From the batch's active inputs, row after row (`flat`), and each row's end (`ends`).
    fn new(features: usize, flat: &[usize], ends: &[usize]) -> Inverted {
        let mut start = vec![0u32; features + 1];
        for &x in flat {
            start[x + 1] += 1;
        }
        for x in 0..features {
            start[x + 1] += start[x];
        }
        let mut next = start.clone();
        let mut rows = vec![0u32; flat.len()];
        let mut begin = 0;
        for (r, &end) in ends.iter().enumerate() {
            for &x in &flat[begin..end] {
                rows[next[x] as usize] = r as u32;
                next[x] += 1;
            }
            begin = end;
        }
        Inverted { start, rows }
    }

    fn of(&self, x: usize) -> &[u32] {
        &self.rows[self.start[x] as usize..self.start[x + 1] as usize]
    }
}

/// One Adam step's settings: the step size of this epoch, the L2 penalty and the step count.
#[derive(Clone, Copy)]
struct Step {
    learning_rate: f64,
    alpha: f64,
    count: i32,
}

/// Activations of one batch.
struct Forward {
    h1: Vec<f32>,
    h2: Vec<f32>,
    out: Vec<f32>,
    /// The batch's active inputs, row after row, and where each row's end.
    flat: Vec<usize>,
    ends: Vec<usize>,
}

impl Mlp {
    fn check(&self) -> Result<(), WindowError> {
        let (f, h, q) = (self.spec.features(), self.hidden, self.spec.outputs());
        let ok = self.w1.len() == f * h
            && self.b1.len() == h
            && self.w2.len() == h * h
            && self.b2.len() == h
            && self.w3.len() == h * q
            && self.b3.len() == q
            && self.standardiser.mean.len() == q
            && self.standardiser.scale.len() == q;
        if ok { Ok(()) } else { Err(WindowError::Corrupt { what: "MLP layer sizes" }) }
    }

    fn forward(&self, actives: &[&[usize]]) -> Forward {
        self.forward_with(actives, par())
    }

    /// [`Mlp::forward`] with the products' parallelism given: a prediction for one utterance
    /// (tens of rows) is faster on the calling thread than split over a pool, above all on a busy
    /// machine; the bytes are the same either way.
    fn forward_with(&self, actives: &[&[usize]], par: Par) -> Forward {
        struct Op<'a> {
            net: &'a Mlp,
            actives: &'a [&'a [usize]],
            par: Par,
        }
        impl pulp::WithSimd for Op<'_> {
            type Output = Forward;
            #[inline(always)]
            fn with_simd<S: pulp::Simd>(self, _simd: S) -> Forward {
                self.net.forward_inline(self.actives, self.par)
            }
        }
        pulp::Arch::new().dispatch(Op { net: self, actives, par })
    }

    /// [`Mlp::forward_with`]'s body, run with the widest SIMD the CPU has (`pulp`, detected at
    /// run time; the same operations in the same order, so the same bits on every CPU).
    #[inline(always)]
    fn forward_inline(&self, actives: &[&[usize]], par: Par) -> Forward {
        let (h, q, n) = (self.hidden, self.spec.outputs(), actives.len());
        // The batch's active inputs gathered into one array first: its rows lie scattered over
        // the training set, and independent loads overlap where the sums below would wait on
        // each.
        let mut flat = Vec::with_capacity(n * self.spec.input_frames);
        let mut ends = Vec::with_capacity(n);
        for act in actives {
            flat.extend_from_slice(act);
            ends.push(flat.len());
        }
        let mut h1 = vec![0.0f32; n * h];
        let mut begin = 0;
        for (row, &end) in h1.chunks_exact_mut(h).zip(&ends) {
            row.copy_from_slice(&self.b1);
            let act = &flat[begin..end];
            begin = end;
            for &x in act {
                row.iter_mut().zip(&self.w1[x * h..(x + 1) * h]).for_each(|(o, w)| *o += w);
            }
            row.iter_mut().for_each(|v| *v = v.max(0.0));
        }
        let mut h2 = vec![0.0f32; n * h];
        for row in h2.chunks_exact_mut(h) {
            row.copy_from_slice(&self.b2);
        }
        matmul(rm_mut(&mut h2, n, h), Accum::Add, rm(&h1, n, h), rm(&self.w2, h, h), 1.0, par);
        h2.iter_mut().for_each(|v| *v = v.max(0.0));
        let mut out = vec![0.0f32; n * q];
        for row in out.chunks_exact_mut(q) {
            row.copy_from_slice(&self.b3);
        }
        matmul(rm_mut(&mut out, n, q), Accum::Add, rm(&h2, n, h), rm(&self.w3, h, q), 1.0, par);
        Forward { h1, h2, out, flat, ends }
    }

    /// Trains on every valid window of `seqs`.
    pub fn fit(spec: WindowSpec, seqs: &[Sequence<'_>], config: &MlpConfig) -> Result<Mlp, WindowError> {
        let all = pairs(&spec, seqs)?;
        let checks: [(&'static str, f64, bool, &'static str); 6] = [
            ("hidden", config.hidden as f64, config.hidden >= 1, "at least 1"),
            ("batch", config.batch as f64, config.batch >= 1, "at least 1"),
            ("alpha", config.alpha, config.alpha.is_finite() && config.alpha >= 0.0, "finite, >= 0"),
            (
                "learning_rate",
                config.learning_rate,
                config.learning_rate.is_finite() && config.learning_rate > 0.0,
                "finite, > 0",
            ),
            ("validation", config.validation, (0.0..0.5).contains(&config.validation), "in [0, 0.5)"),
            ("decay", config.decay, config.decay > 0.0 && config.decay <= 1.0, "in (0, 1]"),
        ];
        if let Some((name, value, _, expected)) = checks.into_iter().find(|c| !c.2) {
            return Err(WindowError::Parameter { name, value, expected });
        }
        if all.len() < 20 {
            return Err(WindowError::TooFewPairs { pairs: all.len(), needed: 20 });
        }
        let std = standardiser(&spec, seqs, &all);
        let mut rng = ChaCha8Rng::seed_from_u64(config.seed);
        let (f, h, q) = (spec.features(), config.hidden, spec.outputs());
        let (w1, b1) = glorot(&mut rng, f, h);
        let (w2, b2) = glorot(&mut rng, h, h);
        let (w3, b3) = glorot(&mut rng, h, q);
        let mut net =
            Mlp { spec, hidden: h, w1, b1, w2, b2, w3, b3, standardiser: std, validation_r2: Vec::new() };
        // Inputs and standardised outputs of every pair.
        let mut actives = Vec::with_capacity(all.len());
        let mut ys = vec![0.0f32; all.len() * q];
        for (n, &(i, t)) in all.iter().enumerate() {
            let mut act = Vec::new();
            spec.active(seqs[i].labels, t, &mut act);
            actives.push(act);
            let y = &mut ys[n * q..(n + 1) * q];
            output_window(&spec, &seqs[i], t, y);
            for (c, v) in y.iter_mut().enumerate() {
                *v = (*v - net.standardiser.mean[c]) / net.standardiser.scale[c];
            }
        }
        let mut order: Vec<usize> = (0..all.len()).collect();
        order.shuffle(&mut rng);
        let n_val = ((all.len() as f64) * config.validation).round() as usize;
        let (val, train) = order.split_at(n_val);
        let (val, mut train) = (val.to_vec(), train.to_vec());
        let mut adam: Vec<Adam> = [f * h, h, h * h, h, h * q, q].into_iter().map(Adam::new).collect();
        let mut best: Option<(f64, Mlp)> = None;
        let mut stale = 0;
        let mut step = 0;
        let mut learning_rate = config.learning_rate;
        for _epoch in 0..config.max_epochs {
            train.shuffle(&mut rng);
            for batch in train.chunks(config.batch) {
                step += 1;
                let at = Step { learning_rate, alpha: config.alpha, count: step };
                net.train_batch(batch, &actives, &ys, at, &mut adam);
            }
            learning_rate *= config.decay;
            let r2 = if val.is_empty() { 0.0 } else { net.r2(&val, &actives, &ys) };
            net.validation_r2.push(r2);
            let improved = best.as_ref().is_none_or(|(b, _)| r2 > b + config.tol);
            if best.as_ref().is_none_or(|(b, _)| r2 > *b) {
                best = Some((r2, net.clone()));
            }
            if improved {
                stale = 0;
            } else {
                stale += 1;
                if stale >= config.patience {
                    break;
                }
            }
        }
        let history = net.validation_r2.clone();
        let mut out = best.map(|(_, m)| m).unwrap_or(net);
        out.validation_r2 = history;
        Ok(out)
    }

    fn train_batch(
        &mut self,
        batch: &[usize],
        actives: &[Vec<usize>],
        ys: &[f32],
        step: Step,
        adam: &mut [Adam],
    ) {
        struct Op<'a> {
            net: &'a mut Mlp,
            batch: &'a [usize],
            actives: &'a [Vec<usize>],
            ys: &'a [f32],
            step: Step,
            adam: &'a mut [Adam],
        }
        impl pulp::WithSimd for Op<'_> {
            type Output = ();
            #[inline(always)]
            fn with_simd<S: pulp::Simd>(self, _simd: S) {
                self.net.train_batch_inline(self.batch, self.actives, self.ys, self.step, self.adam);
            }
        }
        pulp::Arch::new().dispatch(Op { net: self, batch, actives, ys, step, adam });
    }

    /// [`Mlp::train_batch`]'s body, run with the widest SIMD the CPU has (as
    /// [`Mlp::forward_inline`]).
    #[inline(always)]
    fn train_batch_inline(
        &mut self,
        batch: &[usize],
        actives: &[Vec<usize>],
        ys: &[f32],
        step: Step,
        adam: &mut [Adam],
    ) {
        let (h, q, n) = (self.hidden, self.spec.outputs(), batch.len());
        let acts: Vec<&[usize]> = batch.iter().map(|&i| actives[i].as_slice()).collect();
        let fw = self.forward_inline(&acts, par());
        // δ3 = prediction − target.
        let mut d3 = fw.out;
        for (row, &i) in d3.chunks_exact_mut(q).zip(batch) {
            row.iter_mut().zip(&ys[i * q..(i + 1) * q]).for_each(|(p, y)| *p -= y);
        }
        let inv = 1.0 / n as f32;
        let alpha = step.alpha as f32;
        // Gradients of layer 3.
        let mut g3 = self.w3.iter().map(|w| alpha * w * inv).collect::<Vec<f32>>();
        matmul(rm_mut(&mut g3, h, q), Accum::Add, rm(&fw.h2, n, h).transpose(), rm(&d3, n, q), inv, par());
        let mut gb3 = vec![0.0f32; q];
        for row in d3.chunks_exact(q) {
            gb3.iter_mut().zip(row).for_each(|(g, d)| *g += d * inv);
        }
        // δ2 = δ3 W3ᵀ ⊙ [h2 > 0].
        let mut d2 = vec![0.0f32; n * h];
        matmul(
            rm_mut(&mut d2, n, h),
            Accum::Replace,
            rm(&d3, n, q),
            rm(&self.w3, h, q).transpose(),
            1.0,
            par(),
        );
        d2.iter_mut().zip(&fw.h2).for_each(|(d, a)| {
            if *a <= 0.0 {
                *d = 0.0
            }
        });
        let mut g2 = self.w2.iter().map(|w| alpha * w * inv).collect::<Vec<f32>>();
        matmul(rm_mut(&mut g2, h, h), Accum::Add, rm(&fw.h1, n, h).transpose(), rm(&d2, n, h), inv, par());
        let mut gb2 = vec![0.0f32; h];
        for row in d2.chunks_exact(h) {
            gb2.iter_mut().zip(row).for_each(|(g, d)| *g += d * inv);
        }
        // δ1 = δ2 W2ᵀ ⊙ [h1 > 0]; layer 1's gradient is a scatter (one-hot inputs).
        let mut d1 = vec![0.0f32; n * h];
        matmul(
            rm_mut(&mut d1, n, h),
            Accum::Replace,
            rm(&d2, n, h),
            rm(&self.w2, h, h).transpose(),
            1.0,
            par(),
        );
        d1.iter_mut().zip(&fw.h1).for_each(|(d, a)| {
            if *a <= 0.0 {
                *d = 0.0
            }
        });
        let mut gb1 = vec![0.0f32; h];
        for row in d1.chunks_exact(h) {
            gb1.iter_mut().zip(row).for_each(|(g, d)| *g += d * inv);
        }
        let (lr, t) = (step.learning_rate, step.count);
        // Layer 1's weights: row `x`'s gradient is its L2 term plus δ1 of each batch row whose
        // input `x` is on, added in batch order, and its Adam step follows at once — one pass
        // over the weights and moments instead of a full gradient array written, scattered into
        // and read again (the same operations in the same order, so the same bits).
        let rows = Inverted::new(self.spec.features(), &fw.flat, &fw.ends);
        let mut g = vec![0.0f32; h];
        let lr_t = Adam::rate(lr, t);
        let (m1, v1) = (&mut adam[0].m, &mut adam[0].v);
        for (x, ((w, m), v)) in
            self.w1.chunks_exact_mut(h).zip(m1.chunks_exact_mut(h)).zip(v1.chunks_exact_mut(h)).enumerate()
        {
            g.iter_mut().zip(&*w).for_each(|(g, w)| *g = alpha * w * inv);
            for &r in rows.of(x) {
                g.iter_mut().zip(&d1[r as usize * h..(r as usize + 1) * h]).for_each(|(g, d)| *g += d * inv);
            }
            Adam::update(w, &g, m, v, lr_t);
        }
        adam[1].step(&mut self.b1, &gb1, lr, t);
        adam[2].step(&mut self.w2, &g2, lr, t);
        adam[3].step(&mut self.b2, &gb2, lr, t);
        adam[4].step(&mut self.w3, &g3, lr, t);
        adam[5].step(&mut self.b3, &gb3, lr, t);
    }

    /// Mean over output columns of R² on the pairs `idx` (scikit-learn's `uniform_average`).
    fn r2(&self, idx: &[usize], actives: &[Vec<usize>], ys: &[f32]) -> f64 {
        let q = self.spec.outputs();
        let mut ss_res = vec![0.0f64; q];
        let mut sum = vec![0.0f64; q];
        let mut sq = vec![0.0f64; q];
        for chunk in idx.chunks(1024) {
            let acts: Vec<&[usize]> = chunk.iter().map(|&i| actives[i].as_slice()).collect();
            let fw = self.forward(&acts);
            for (row, &i) in fw.out.chunks_exact(q).zip(chunk) {
                for (c, (&p, &y)) in row.iter().zip(&ys[i * q..(i + 1) * q]).enumerate() {
                    ss_res[c] += f64::from(p - y).powi(2);
                    sum[c] += f64::from(y);
                    sq[c] += f64::from(y) * f64::from(y);
                }
            }
        }
        let n = idx.len() as f64;
        let mut total = 0.0;
        for c in 0..q {
            let ss_tot = sq[c] - sum[c] * sum[c] / n;
            total += if ss_tot > 0.0 { 1.0 - ss_res[c] / ss_tot } else { 0.0 };
        }
        total / q as f64
    }

    /// Predicted target rows (`frames × dim`) for a label sequence.
    pub fn predict(&self, labels: &[u16]) -> Result<Vec<f32>, WindowError> {
        self.check()?;
        if labels.is_empty() {
            return Ok(Vec::new());
        }
        let mut actives = Vec::with_capacity(labels.len());
        for t in 0..labels.len() {
            let mut act = Vec::new();
            self.spec.active(labels, t, &mut act);
            actives.push(act);
        }
        // One utterance's rows: on the calling thread (see `forward_with`).
        let rows: Vec<&[usize]> = actives.iter().map(Vec::as_slice).collect();
        let fw = self.forward_with(&rows, if actives.len() < 2048 { Par::Seq } else { par() });
        Ok(overlap_average(&self.spec, &self.standardiser, &fw.out, labels.len()))
    }
}

const EMPTY_SPEC: WindowSpec = WindowSpec { labels: 1, input_frames: 1, output_frames: 1, dim: 1 };

/// Either regressor, or a mean of several.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum WindowModel {
    /// Ridge regression.
    Ridge(Ridge),
    /// The two-layer MLP.
    Mlp(Mlp),
    /// The mean prediction of several models (e.g. MLPs from different seeds or input windows).
    Ensemble(Vec<WindowModel>),
}

impl WindowModel {
    /// Predicted target rows (`frames × dim`) for a label sequence.
    pub fn predict(&self, labels: &[u16]) -> Result<Vec<f32>, WindowError> {
        match self {
            WindowModel::Ridge(r) => r.predict(labels),
            WindowModel::Mlp(m) => m.predict(labels),
            WindowModel::Ensemble(list) => {
                let Some((first, rest)) = list.split_first() else {
                    return Err(WindowError::Corrupt { what: "an empty ensemble" });
                };
                let mut sum = first.predict(labels)?;
                for m in rest {
                    if m.spec().dim != first.spec().dim {
                        return Err(WindowError::Corrupt { what: "ensemble members of different widths" });
                    }
                    sum.iter_mut().zip(m.predict(labels)?).for_each(|(s, v)| *s += v);
                }
                let n = list.len() as f32;
                sum.iter_mut().for_each(|s| *s /= n);
                Ok(sum)
            }
        }
    }

    /// The ensemble of its members whose input window is at most `max_input_frames` frames, or,
    /// if none is, of its narrowest members; `None` when that is the whole model (not an
    /// ensemble, or every member fits). A stream with a short look-ahead predicts with these:
    /// a member's right context beyond the known phones is only its edge padding.
    pub fn narrowed(&self, max_input_frames: usize) -> Option<WindowModel> {
        let WindowModel::Ensemble(list) = self else { return None };
        let narrowest = list.iter().map(|m| m.spec().input_frames).min()?;
        let limit = max_input_frames.max(narrowest);
        let kept: Vec<WindowModel> =
            list.iter().filter(|m| m.spec().input_frames <= limit).cloned().collect();
        (kept.len() < list.len()).then_some(WindowModel::Ensemble(kept))
    }

    /// The shape.
    pub fn spec(&self) -> &WindowSpec {
        match self {
            WindowModel::Ridge(r) => &r.spec,
            WindowModel::Mlp(m) => &m.spec,
            // The widest member's: what a caller needs of the labels around a frame (members
            // share the labels, outputs and width; the predictor checks the width).
            WindowModel::Ensemble(list) => list
                .iter()
                .map(|m| m.spec())
                .reduce(|a, b| if b.input_frames > a.input_frames { b } else { a })
                .unwrap_or(&EMPTY_SPEC),
        }
    }
}
