//! Per-speaker ranges of the mouth features, learned from a recorded corpus.
//!
//! Each feature of [`MouthFeatures`] gets its 2nd, 50th and 98th percentile over every corpus
//! frame ([`Range`]); the blendshape solver maps a feature onto `[0, 1]` between two of them
//! (e.g. `jawOpen` from the 2nd to the 98th percentile of the lip gap, `mouthSmileLeft` from the
//! median corner height to its 98th percentile). The mouth-cue rules use three lip-gap levels:
//! `closed_gap` (90th percentile of the gap at the middle of recorded P, B and M phones: the
//! lips count as closed up to there), and the median and 85th percentile of the gap over speech
//! frames (the B/C and C/D boundaries). All plain data: it serialises, and it can be recomputed
//! from a model at synthesis time, so the model bundle needs no new field.

use serde::{Deserialize, Serialize};
use triseme_core::Phoneme;

use crate::RigError;
use crate::mouth::{MouthFeatures, MouthFrame};

/// Percentiles of one feature over the corpus.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Range {
    /// 2nd percentile.
    pub low: f64,
    /// Median.
    pub median: f64,
    /// 98th percentile.
    pub high: f64,
}

/// `(x − from) / (to − from)` clamped to `[0, 1]`; `to` may lie below `from` (a feature whose
/// decrease drives the weight). A degenerate span (the feature never moved in the corpus) gives
/// 0, never NaN.
pub fn ramp(x: f64, from: f64, to: f64) -> f64 {
    let span = to - from;
    if span.abs() <= 1e-9 || span.is_nan() || !x.is_finite() {
        return 0.0;
    }
    ((x - from) / span).clamp(0.0, 1.0)
}

/// One corpus frame for the calibration.
#[derive(Debug, Clone, Copy)]
pub struct CalibrationSample {
    /// Its mouth landmarks.
    pub frame: MouthFrame,
    /// The phoneme heard at it.
    pub phoneme: Phoneme,
    /// Whether it is the middle frame of a recorded P, B or M.
    pub bilabial_middle: bool,
}

/// The per-speaker calibration.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Calibration {
    /// Frames it was computed from.
    pub frames: usize,
    /// Percentiles per feature, in [`MouthFeatures::NAMES`] order.
    pub ranges: Vec<Range>,
    /// Lip gap up to which the lips count as closed (see the module docs).
    pub closed_gap: f64,
    /// Median lip gap over speech frames (B below, C above).
    pub speech_gap_median: f64,
    /// 85th percentile of the lip gap over speech frames (D above).
    pub speech_gap_wide: f64,
    /// Recorded P/B/M phone middles behind `closed_gap`.
    pub bilabial_samples: usize,
}

/// Frames below which a calibration is refused.
pub const MIN_FRAMES: usize = 50;
/// P/B/M middles below which a calibration is refused.
pub const MIN_BILABIALS: usize = 5;

fn percentile(sorted: &[f64], q: f64) -> f64 {
    // Linear interpolation between closest ranks (numpy's default).
    let n = sorted.len();
    let pos = q * (n - 1) as f64;
    let i = pos.floor() as usize;
    let f = pos - i as f64;
    if i + 1 < n { sorted[i] * (1.0 - f) + sorted[i + 1] * f } else { sorted[n - 1] }
}

fn sorted(mut v: Vec<f64>) -> Vec<f64> {
    v.sort_by(f64::total_cmp);
    v
}

impl Calibration {
    /// Learns the ranges from corpus frames. Non-finite frames are skipped.
    pub fn fit(samples: &[CalibrationSample]) -> Result<Calibration, RigError> {
        let mut columns: Vec<Vec<f64>> = vec![Vec::with_capacity(samples.len()); MouthFeatures::NAMES.len()];
        let mut speech_gaps = Vec::new();
        let mut bilabial_gaps = Vec::new();
        for s in samples {
            let f = s.frame.features();
            let values = f.values();
            if values.iter().any(|v| !v.is_finite()) {
                continue;
            }
            for (c, v) in columns.iter_mut().zip(values) {
                c.push(v);
            }
            if s.phoneme != Phoneme::SIL {
                speech_gaps.push(f.gap);
            }
            if s.bilabial_middle {
                bilabial_gaps.push(f.gap);
            }
        }
        let frames = columns[0].len();
        if frames < MIN_FRAMES || speech_gaps.len() < MIN_FRAMES {
            return Err(RigError::Insufficient(format!(
                "calibrating the mouth needs at least {MIN_FRAMES} finite corpus frames of speech, the model has {}",
                speech_gaps.len()
            )));
        }
        if bilabial_gaps.len() < MIN_BILABIALS {
            return Err(RigError::Insufficient(format!(
                "calibrating the closed mouth needs at least {MIN_BILABIALS} recorded P, B or M phones, the model has {}",
                bilabial_gaps.len()
            )));
        }
        let ranges = columns
            .into_iter()
            .map(|c| {
                let c = sorted(c);
                Range { low: percentile(&c, 0.02), median: percentile(&c, 0.5), high: percentile(&c, 0.98) }
            })
            .collect();
        let speech = sorted(speech_gaps);
        let bilabial = sorted(bilabial_gaps);
        Ok(Calibration {
            frames,
            ranges,
            closed_gap: percentile(&bilabial, 0.9),
            speech_gap_median: percentile(&speech, 0.5),
            speech_gap_wide: percentile(&speech, 0.85),
            bilabial_samples: bilabial.len(),
        })
    }

    /// The range of a feature by its name in [`MouthFeatures::NAMES`].
    pub fn range(&self, feature: &str) -> Range {
        let i = MouthFeatures::NAMES.iter().position(|&n| n == feature).expect("a feature name");
        self.ranges[i]
    }

    /// Checks that the calibration is complete and finite (e.g. after deserialising).
    pub fn validate(&self) -> Result<(), RigError> {
        if self.ranges.len() != MouthFeatures::NAMES.len() {
            return Err(RigError::Invalid(format!(
                "a calibration has {} feature ranges, expected {}",
                self.ranges.len(),
                MouthFeatures::NAMES.len()
            )));
        }
        let all = self.ranges.iter().flat_map(|r| [r.low, r.median, r.high]).chain([
            self.closed_gap,
            self.speech_gap_median,
            self.speech_gap_wide,
        ]);
        if all.into_iter().any(|v| !v.is_finite()) {
            return Err(RigError::Invalid("a calibration holds a non-finite value".into()));
        }
        Ok(())
    }
}
