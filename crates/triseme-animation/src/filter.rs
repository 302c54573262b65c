//! The zero-phase low-pass filter applied to the composed curve (paper §6: it "smoothes the
//! transitions where (θ + φ) is most costly, and removes the noise present in the measured
//! data"; §7: the cut-off is kept "above the spectral range of natural mouth movements").
//!
//! # Design
//!
//! A digital Butterworth low-pass of even order `N` (default 4), built as `N/2` second-order
//! sections by the bilinear transform with the cut-off pre-warped, so the analogue prototype's
//! `−3 dB` point lands exactly on `cutoff_hz`. Each coefficient track is run through it forward
//! and then backward (`filtfilt`): the phase shifts cancel (zero lag — a filtered lip closure
//! stays where the audio has it) and the magnitude is squared, so the cut-off is the `−6 dB`
//! point of the whole (amplitude ½) and the amplitude response is [`LowPass::response`]
//! `= 1 / (1 + (tan(πf/fs) / tan(πfc/fs))^{2N})`.
//!
//! **Edges.** The straight line through a track's first and last values is subtracted before
//! filtering and added back after: a line passes a zero-phase low-pass of unit DC gain
//! unchanged, and what is left is 0 at both ends. That residual is extended at both ends by odd
//! reflection (`2·x₀ − x_j`, like SciPy's `filtfilt` default) over six periods of the cut-off
//! (reflected again as often as needed when the track is shorter), and every section starts in
//! its steady state for the first padded value. So a constant or a linear ramp passes exactly,
//! a track of any length (2 samples or more) is handled, and the ends do not droop towards zero
//! as they would with zero padding. Tracks of 0 or 1 samples are returned as they are.
//!
//! **Default cut-off: 10 Hz.** Articulatory movements of lips and jaw are concentrated below
//! about 8–10 Hz (syllable rates are 4–7 Hz; the fastest lip gestures, bilabial releases, have
//! most of their energy below 10 Hz), so 10 Hz sits just above them. With `N = 4`, at the
//! corpus rate of 25 fps the zero-phase amplitude response is 0.9994 at 7 Hz, 0.995 at 8 Hz,
//! 0.5 at 10 Hz and 0.014 at 11 Hz; at a high output rate (the analogue limit) it is 0.996 at
//! 5 Hz, 0.946 at 7 Hz, 0.5 at 10 Hz, 0.19 at 12 Hz and 0.04 at 15 Hz. Above the cut-off, in
//! tracked data, live jitter and the kinks where two triphones meet.
//!
//! **Low frame rates.** A digital low-pass needs `fc` below the Nyquist frequency `fps/2`; the
//! effective cut-off is `min(cutoff_hz, 0.9 · fps/2)` ([`LowPass::effective_cutoff`]). At the
//! corpus rate of 25 fps the default 10 Hz is used as is (the cap is 11.25 Hz); at 20 fps it
//! becomes 9 Hz. Such a low output rate cannot represent faster motion anyway.
//!
//! The filter is hand-written (some 40 lines) rather than taken from the `biquad` crate: the
//! edge handling needs the sections' state set to their steady state, it runs in `f64` on
//! plain slices, and it keeps this crate free of dependencies beyond `triseme-core`.

use serde::{Deserialize, Serialize};
use triseme_core::Matrix;

use crate::AnimationError;
use crate::timeline::check_fps;

/// Default cut-off frequency in Hz (see the module docs for why).
pub const DEFAULT_CUTOFF_HZ: f64 = 10.0;

/// Default Butterworth order of one pass (the forward–backward pair doubles it).
pub const DEFAULT_ORDER: usize = 4;

/// The effective cut-off is at most this fraction of the Nyquist frequency `fps/2`.
pub const NYQUIST_FRACTION: f64 = 0.9;

/// The reflection padding at each end of a track is at most this many samples (six periods of
/// the cut-off reach it only below `fps / 10,923`, e.g. 0.0023 Hz at 25 fps, far below any
/// mouth motion), so the filter's memory is bounded whatever the cut-off.
pub const MAX_PAD_SAMPLES: usize = 1 << 16;

/// A zero-phase Butterworth low-pass: its cut-off (Hz) and the order of one pass (even, 2–8).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct LowPass {
    /// Cut-off frequency in Hz (the zero-phase response's −6 dB point), before the Nyquist cap.
    pub cutoff_hz: f64,
    /// Butterworth order of one pass: 2, 4, 6 or 8.
    pub order: usize,
}

impl Default for LowPass {
    fn default() -> Self {
        LowPass { cutoff_hz: DEFAULT_CUTOFF_HZ, order: DEFAULT_ORDER }
    }
}

/// One second-order section, direct form II transposed.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Section {
    pub(crate) b0: f64,
    pub(crate) b1: f64,
    pub(crate) b2: f64,
    pub(crate) a1: f64,
    pub(crate) a2: f64,
}

impl Section {
    /// Filters `x` in place, starting in the steady state for `x[0]` (DC gain is 1).
    fn run(&self, x: &mut [f64]) {
        let Some(&x0) = x.first() else { return };
        let mut s1 = x0 * (1.0 - self.b0);
        let mut s2 = x0 * (self.b2 - self.a2);
        for v in x.iter_mut() {
            let input = *v;
            let y = self.b0 * input + s1;
            s1 = self.b1 * input - self.a1 * y + s2;
            s2 = self.b2 * input - self.a2 * y;
            *v = y;
        }
    }
}

impl LowPass {
    /// A filter with `cutoff_hz` and the default order, validated.
    pub fn new(cutoff_hz: f64) -> Result<LowPass, AnimationError> {
        let f = LowPass { cutoff_hz, order: DEFAULT_ORDER };
        f.validate()?;
        Ok(f)
    }

    /// Checks the parameters: a finite cut-off above 0, an even order from 2 to 8.
    pub fn validate(&self) -> Result<(), AnimationError> {
        if !(self.cutoff_hz.is_finite() && self.cutoff_hz > 0.0) {
            return Err(AnimationError::InvalidParameter {
                name: "cutoff_hz",
                value: self.cutoff_hz,
                expected: "a finite frequency above 0 Hz",
            });
        }
        if !matches!(self.order, 2 | 4 | 6 | 8) {
            return Err(AnimationError::InvalidParameter {
                name: "order",
                value: self.order as f64,
                expected: "2, 4, 6 or 8",
            });
        }
        Ok(())
    }

    /// The cut-off actually used at `fps`: `min(cutoff_hz, 0.9 · fps/2)`.
    pub fn effective_cutoff(&self, fps: f64) -> f64 {
        self.cutoff_hz.min(NYQUIST_FRACTION * 0.5 * fps)
    }

    /// The zero-phase (forward–backward) amplitude response at `freq` Hz for a track at
    /// `fps`, in `[0, 1]`: `1 / (1 + (tan(π·f/fps) / tan(π·fc/fps))^{2N})` with `fc` the
    /// effective cut-off (a sine of amplitude `A` comes out with amplitude `A·response`, far
    /// from the ends). Frequencies at or above Nyquist give 0.
    pub fn response(&self, freq: f64, fps: f64) -> f64 {
        let fc = self.effective_cutoff(fps);
        if freq.abs() >= 0.5 * fps {
            return 0.0;
        }
        let ratio = (std::f64::consts::PI * freq.abs() / fps).tan() / (std::f64::consts::PI * fc / fps).tan();
        // |H|² of one pass is the amplitude gain of the forward–backward pair.
        1.0 / (1.0 + ratio.powi(2 * self.order as i32))
    }

    pub(crate) fn sections(&self, fps: f64) -> Vec<Section> {
        let k = (std::f64::consts::PI * self.effective_cutoff(fps) / fps).tan();
        let n = self.order;
        (0..n / 2)
            .map(|j| {
                let theta = std::f64::consts::PI * (2 * j + 1) as f64 / (2 * n) as f64;
                let q = 1.0 / (2.0 * theta.cos());
                let norm = 1.0 / (1.0 + k / q + k * k);
                let b0 = k * k * norm;
                Section {
                    b0,
                    b1: 2.0 * b0,
                    b2: b0,
                    a1: 2.0 * (k * k - 1.0) * norm,
                    a2: (1.0 - k / q + k * k) * norm,
                }
            })
            .collect()
    }

    fn pad_len(&self, fps: f64) -> usize {
        // Six periods of the cut-off, and never less than 6·(order + 1) samples: the start-up
        // transient of the sections has decayed long before the data begin. At most
        // MAX_PAD_SAMPLES: a valid but absurd cut-off (1e-38 Hz) would otherwise ask for
        // `usize::MAX` samples of padding (found by fuzzing synthesis).
        let periods = (6.0 * fps / self.effective_cutoff(fps)).ceil() as usize;
        periods.max(6 * (self.order + 1)).min(MAX_PAD_SAMPLES)
    }

    /// Filters one track sampled at `fps` in place (zero phase, reflection-padded). A track
    /// of fewer than 2 samples is left as it is.
    pub fn filter_track(&self, x: &mut [f64], fps: f64) -> Result<(), AnimationError> {
        self.validate()?;
        check_fps(fps)?;
        if let Some((i, &value)) = x.iter().enumerate().find(|(_, v)| !v.is_finite()) {
            return Err(AnimationError::NonFinite { what: "low-pass input", frame: i, column: 0, value });
        }
        let sections = self.sections(fps);
        let mut buf = Vec::new();
        self.filter_with(x, fps, &sections, &mut buf);
        if let Some((i, &value)) = x.iter().enumerate().find(|(_, v)| !v.is_finite()) {
            return Err(AnimationError::NonFinite { what: "low-pass output", frame: i, column: 0, value });
        }
        Ok(())
    }

    /// Filters every column (coefficient track) of `frames`, sampled at `fps`, in place.
    pub fn apply(&self, frames: &mut Matrix, fps: f64) -> Result<(), AnimationError> {
        self.validate()?;
        check_fps(fps)?;
        let (rows, cols) = (frames.rows(), frames.cols());
        if let Some((i, &value)) = frames.as_slice().iter().enumerate().find(|(_, v)| !v.is_finite()) {
            return Err(AnimationError::NonFinite {
                what: "low-pass input",
                frame: i / cols,
                column: i % cols,
                value,
            });
        }
        let sections = self.sections(fps);
        let mut column = vec![0.0; rows];
        let mut buf = Vec::new();
        for j in 0..cols {
            for (c, row) in column.iter_mut().zip(frames.iter_rows()) {
                *c = row[j];
            }
            self.filter_with(&mut column, fps, &sections, &mut buf);
            for (i, &c) in column.iter().enumerate() {
                if !c.is_finite() {
                    return Err(AnimationError::NonFinite {
                        what: "low-pass output",
                        frame: i,
                        column: j,
                        value: c,
                    });
                }
                frames.row_mut(i)[j] = c;
            }
        }
        Ok(())
    }

    fn filter_with(&self, x: &mut [f64], fps: f64, sections: &[Section], buf: &mut Vec<f64>) {
        let n = x.len();
        if n < 2 {
            return;
        }
        let pad = self.pad_len(fps);
        // Remove the straight line through the end values; it passes the filter unchanged.
        let (first, slope) = (x[0], (x[n - 1] - x[0]) / (n - 1) as f64);
        let line = |i: usize| first + slope * i as f64;
        for (i, v) in x.iter_mut().enumerate() {
            *v -= line(i);
        }
        buf.clear();
        buf.extend(odd_extension(x.iter().copied(), pad).into_iter().rev());
        buf.extend_from_slice(x);
        buf.extend(odd_extension(x.iter().rev().copied(), pad));
        for s in sections {
            s.run(buf);
        }
        buf.reverse();
        for s in sections {
            s.run(buf);
        }
        buf.reverse();
        for (i, (v, &r)) in x.iter_mut().zip(&buf[pad..pad + n]).enumerate() {
            *v = line(i) + r;
        }
    }
}

/// The `pad` values before the start of `x` (nearest first) by odd reflection about `x[0]`:
/// `x₋ⱼ = 2·x₀ − xⱼ`. When `x` is shorter than `pad + 1`, the reflected signal is reflected
/// again about its new first value, and so on, so any track of 2 or more samples gets a full
/// pad (a ramp extends as the same ramp however short it is).
fn odd_extension(x: impl Iterator<Item = f64>, pad: usize) -> Vec<f64> {
    // `ext` runs outwards from the edge: ext[0] = x₀, ext[j] = the value j steps inside.
    let mut ext: Vec<f64> = x.collect();
    debug_assert!(ext.len() >= 2);
    let mut added = 0;
    while added < pad {
        let m = (pad - added).min(ext.len() - 1);
        let pivot = ext[0];
        let mut grown: Vec<f64> = (1..=m).rev().map(|j| 2.0 * pivot - ext[j]).collect();
        grown.extend_from_slice(&ext);
        ext = grown;
        added += m;
    }
    // ext[..pad] is outermost first; return nearest first.
    ext[..pad].iter().rev().copied().collect()
}

#[cfg(test)]
mod tests {
    use super::odd_extension;

    #[test]
    fn odd_extension_reflects_about_the_edge_and_again_when_short() {
        // Nearest first: x₋₁ = 2·x₀ − x₁, ...
        assert_eq!(odd_extension([1.0, 2.0, 4.0, 7.0].into_iter(), 3), vec![0.0, -2.0, -5.0]);
        // A line of two samples extends as the same line however far.
        assert_eq!(odd_extension([0.0, 1.0].into_iter(), 5), vec![-1.0, -2.0, -3.0, -4.0, -5.0]);
        // [0, 1, 0]: −1, 0, then reflected about x₋₂ = 0: 1, 0.
        assert_eq!(odd_extension([0.0, 1.0, 0.0].into_iter(), 4), vec![-1.0, 0.0, 1.0, 0.0]);
        assert_eq!(odd_extension([3.0, 1.0].into_iter(), 0), Vec::<f64>::new());
    }
}
