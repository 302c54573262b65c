//! The learned sliding-window predictor on a model's own data (after Taylor et al. 2017): frame
//! labels of the triphone database's utterances → windows of face-PCA coefficients.
//!
//! It serves twice: as the learned baseline of `triseme eval --baseline window`, and as the
//! *target trajectory* of trajectory-guided unit selection ([`crate::synth`]). It is trained
//! from the recordings every model already holds (the triphone database keeps every training
//! utterance's alignment and coefficient trajectory), so a bundle needs no extra field for it.

use serde::{Deserialize, Serialize};
use triseme_core::{Alignment, Matrix, Phoneme};
use triseme_selection::TriphoneDb;
use triseme_window::{MlpConfig, Ridge, Sequence, WindowModel, WindowSpec};

use crate::{Error, Model};

/// Which regressor, with its window sizes.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub enum WindowKind {
    /// Ridge regression, penalty by leave-one-out.
    Ridge {
        /// Input window (frames, odd).
        input_frames: usize,
    },
    /// The two-hidden-layer MLP.
    Mlp {
        /// Input window (frames, odd).
        input_frames: usize,
        /// Its training settings.
        config: MlpConfig,
    },
}

impl WindowKind {
    /// The baseline of `QUALITY.md`: MLP 2×1024, 15-frame input, L2 10⁻², seed 0.
    pub fn mlp_baseline() -> WindowKind {
        WindowKind::Mlp { input_frames: 15, config: MlpConfig::default() }
    }

    /// Ridge with an 11-frame input.
    pub fn ridge_baseline() -> WindowKind {
        WindowKind::Ridge { input_frames: 11 }
    }
}

/// Output window of every regressor (frames).
pub const OUTPUT_FRAMES: usize = 5;

/// The label of a phoneme: its position in [`Phoneme::ALL`].
pub fn label_of(p: Phoneme) -> u16 {
    Phoneme::ALL.iter().position(|&q| q == p).unwrap_or(Phoneme::ALL.len()) as u16
}

/// The label of each frame centre `start + (n + ½)/fps`, `n < frames`: the phone whose interval
/// contains it, `SIL` outside the alignment.
pub fn frame_labels(alignment: &Alignment, start: f64, fps: f64, frames: usize) -> Vec<u16> {
    let segs = alignment.segments();
    let sil = label_of(Phoneme::SIL);
    let mut j = 0;
    (0..frames)
        .map(|n| {
            let t = start + (n as f64 + 0.5) / fps;
            while j < segs.len() && segs[j].end <= t {
                j += 1;
            }
            match segs.get(j) {
                Some(s) if s.start <= t => label_of(s.phoneme),
                _ => sil,
            }
        })
        .collect()
}

/// Trains `kind` on every utterance of `model`'s triphone database.
pub fn train(model: &Model, kind: WindowKind) -> Result<WindowModel, Error> {
    train_on(&model.db, kind, usize::MAX)
}

/// Trains `kind` on the utterances of a triphone database, at most about `max_frames` frames of
/// them: all when they hold no more, else every ⌈frames / max_frames⌉-th utterance from the
/// first (`target.max_frames`).
pub fn train_on(db: &TriphoneDb, kind: WindowKind, max_frames: usize) -> Result<WindowModel, Error> {
    let total: usize = db.utterances().iter().map(|u| u.frames()).sum();
    let stride = if total <= max_frames { 1 } else { total.div_ceil(max_frames.max(1)) };
    let utterances: Vec<_> = db.utterances().iter().step_by(stride).collect();
    let labels: Vec<Vec<u16>> =
        utterances.iter().map(|u| frame_labels(u.alignment(), 0.0, u.fps(), u.frames())).collect();
    let seqs: Vec<Sequence<'_>> = utterances
        .iter()
        .zip(&labels)
        .map(|(u, l)| Sequence { labels: l, targets: u.coefficients(), valid: None })
        .collect();
    let spec = |input_frames| WindowSpec {
        labels: Phoneme::ALL.len(),
        input_frames,
        output_frames: OUTPUT_FRAMES,
        dim: db.dim(),
    };
    Ok(match kind {
        WindowKind::Ridge { input_frames } => {
            WindowModel::Ridge(Ridge::fit(spec(input_frames), &seqs, &triseme_window::default_penalties())?)
        }
        WindowKind::Mlp { input_frames, config } => {
            WindowModel::Mlp(triseme_window::Mlp::fit(spec(input_frames), &seqs, &config)?)
        }
    })
}

/// The predicted coefficient trajectory (`frames × k`) of `alignment` on an output timeline
/// (frame `n` at `start + (n + ½)/fps`): predicted on the training frame rate, then linearly
/// interpolated onto the output frames.
pub fn predict(
    window: &WindowModel,
    model_fps: f64,
    alignment: &Alignment,
    start: f64,
    fps: f64,
    frames: usize,
) -> Result<Matrix, Error> {
    let k = window.spec().dim;
    let span = alignment.end() - start;
    let native = ((span * model_fps).ceil() as usize).max(1);
    let labels = frame_labels(alignment, start, model_fps, native);
    let pred = window.predict(&labels)?;
    let mut out = Matrix::zeros(frames, k);
    for n in 0..frames {
        // Position of the output frame centre on the native grid (frame m's centre at m + ½).
        let x = ((n as f64 + 0.5) / fps * model_fps - 0.5).clamp(0.0, (native - 1) as f64);
        let (m, w) = (x.floor() as usize, x - x.floor());
        let m1 = (m + 1).min(native - 1);
        let row = out.row_mut(n);
        for (j, o) in row.iter_mut().enumerate() {
            *o = (1.0 - w) * f64::from(pred[m * k + j]) + w * f64::from(pred[m1 * k + j]);
        }
    }
    Ok(out)
}
