//! Expression vectors (paper §2): deformations such as happiness or fear, stored relative to a
//! neutral reference and added to the speech animation with an intensity and a smooth onset
//! and offset.
//!
//! An [`Expression`] is a deformation vector in the layout of one frame: `3P` interleaved
//! coordinates for a [`LandmarkSeq`] (the usual case: a full-face expression also moves the
//! eyes and brows, outside the mouth region's model), or `k` values for a coefficient matrix.
//! An [`ExpressionUse`] adds it over `[start, end)` with weight
//! `w(t) = intensity · ramp(t)`, where [`ramp`] rises from 0 to 1 by a raised cosine over the
//! first [`DEFAULT_RAMP_SECONDS`] of the span, stays at 1, and falls back symmetrically over
//! the last ones; for a span shorter than two ramps each ramp is half the span, so the weight
//! peaks at `intensity` in the middle. The raised cosine has zero slope at both of its ends,
//! so the weight and its derivative are continuous: an expression never pops in. Uses add up
//! (they may overlap), and a negative intensity subtracts an expression.

use std::collections::BTreeMap;
use std::ops::Range;

use serde::{Deserialize, Serialize};
use triseme_core::{LandmarkSeq, Matrix};

use crate::{AnimationError, Timeline};

/// Default length in seconds of the onset and of the offset ramp.
pub const DEFAULT_RAMP_SECONDS: f64 = 0.2;

/// A named deformation vector, in the layout of one frame.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Expression {
    /// Its name, `[A-Za-z0-9_-]+` (so a command line can refer to it).
    pub name: String,
    /// The deformation: frame values to add at intensity 1.
    pub delta: Vec<f32>,
}

/// Frames `range` of one registered sequence, marked by a user as showing an expression.
#[derive(Debug, Clone, PartialEq)]
pub struct MarkedSegment<'a> {
    /// The registered frames (aligned onto the same reference as the neutral face).
    pub frames: &'a LandmarkSeq,
    /// The marked frames; turn a span in seconds into this with [`Timeline::frames_in`].
    pub range: Range<usize>,
}

/// One application of a library expression: `intensity` over `[start, end)` seconds.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ExpressionUse {
    /// The expression's name in the library.
    pub name: String,
    /// Weight at full onset (1 = as recorded); any finite value.
    pub intensity: f64,
    /// Start of the span in seconds (the animation's clock).
    pub start: f64,
    /// End of the span in seconds; must be after `start`.
    pub end: f64,
}

impl Expression {
    /// A validated expression.
    pub fn new(name: impl Into<String>, delta: Vec<f32>) -> Result<Expression, AnimationError> {
        let e = Expression { name: name.into(), delta };
        e.validate()?;
        Ok(e)
    }

    /// Checks the name (`[A-Za-z0-9_-]+`) and that every value is finite.
    pub fn validate(&self) -> Result<(), AnimationError> {
        let name_ok = !self.name.is_empty()
            && self.name.chars().all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-');
        if !name_ok {
            return Err(AnimationError::ExpressionName { name: self.name.clone() });
        }
        if let Some((index, &v)) = self.delta.iter().enumerate().find(|(_, v)| !v.is_finite()) {
            return Err(AnimationError::NonFiniteExpression {
                name: self.name.clone(),
                index,
                value: v as f64,
            });
        }
        Ok(())
    }

    /// The expression shown in marked corpus segments: the mean of the marked frames minus
    /// `neutral` (a neutral reference frame, e.g. the mean face). Frames holding NaN (missing
    /// faces) are skipped; it is an error if no complete frame is left. The frames must be
    /// registered onto the same reference as `neutral`.
    pub fn from_segments(
        name: impl Into<String>,
        segments: &[MarkedSegment<'_>],
        neutral: &[f32],
    ) -> Result<Expression, AnimationError> {
        let name = name.into();
        Expression { name: name.clone(), delta: Vec::new() }.validate()?;
        if let Some((index, &v)) = neutral.iter().enumerate().find(|(_, v)| !v.is_finite()) {
            return Err(AnimationError::NonFinite {
                what: "neutral reference",
                frame: 0,
                column: index,
                value: v as f64,
            });
        }
        let width = neutral.len();
        let mut sum = vec![0.0f64; width];
        let (mut used, mut skipped) = (0usize, 0usize);
        for (segment, m) in segments.iter().enumerate() {
            let actual = m.frames.points() * 3;
            if actual != width {
                return Err(AnimationError::FrameLength {
                    what: format!("marked segment {segment}"),
                    expected: width,
                    actual,
                });
            }
            let frames = m.frames.frames();
            if m.range.start > m.range.end || m.range.end > frames {
                return Err(AnimationError::SegmentRange {
                    segment,
                    first: m.range.start,
                    end: m.range.end,
                    frames,
                });
            }
            for t in m.range.clone() {
                if m.frames.is_missing(t) {
                    skipped += 1;
                    continue;
                }
                for (s, &v) in sum.iter_mut().zip(m.frames.frame(t)) {
                    *s += v as f64;
                }
                used += 1;
            }
        }
        if used == 0 {
            return Err(AnimationError::NoMarkedFrames { name, skipped });
        }
        let delta = sum.iter().zip(neutral).map(|(&s, &n)| (s / used as f64 - n as f64) as f32).collect();
        Expression::new(name, delta)
    }
}

/// The onset/offset envelope in `[0, 1]` at time `t` for a span `[start, end)` and ramps of
/// `ramp_seconds` (each shortened to half the span when the span is shorter than two ramps):
/// 0 outside the span, a raised cosine `½(1 − cos(π·τ/r))` over each ramp, 1 in between. A
/// ramp length of 0 gives a box.
pub fn ramp(t: f64, start: f64, end: f64, ramp_seconds: f64) -> f64 {
    if !(t > start && t < end) {
        return 0.0;
    }
    let r = ramp_seconds.min(0.5 * (end - start));
    if r.is_nan() || r <= 0.0 {
        return 1.0;
    }
    let edge = (t - start).min(end - t);
    if edge >= r { 1.0 } else { 0.5 * (1.0 - (std::f64::consts::PI * edge / r).cos()) }
}

/// A checked library and list of uses: for each use, its library index.
fn resolve(
    library: &[Expression],
    uses: &[ExpressionUse],
    width: usize,
    ramp_seconds: f64,
) -> Result<Vec<usize>, AnimationError> {
    if !(ramp_seconds.is_finite() && ramp_seconds >= 0.0) {
        return Err(AnimationError::InvalidParameter {
            name: "ramp_seconds",
            value: ramp_seconds,
            expected: "a finite duration of 0 s or more",
        });
    }
    let mut by_name: BTreeMap<&str, usize> = BTreeMap::new();
    for (i, e) in library.iter().enumerate() {
        e.validate()?;
        if e.delta.len() != width {
            return Err(AnimationError::ExpressionLength {
                name: e.name.clone(),
                expected: width,
                actual: e.delta.len(),
            });
        }
        if let Some(&first) = by_name.get(e.name.as_str()) {
            return Err(AnimationError::DuplicateExpression { name: e.name.clone(), first, second: i });
        }
        by_name.insert(&e.name, i);
    }
    uses.iter()
        .enumerate()
        .map(|(index, u)| {
            let Some(&lib) = by_name.get(u.name.as_str()) else {
                return Err(AnimationError::UnknownExpression {
                    index,
                    name: u.name.clone(),
                    known: if by_name.is_empty() {
                        "none, the expression library is empty".to_owned()
                    } else {
                        by_name.keys().copied().collect::<Vec<_>>().join(", ")
                    },
                });
            };
            for (field, value) in [("intensity", u.intensity), ("start", u.start), ("end", u.end)] {
                if !value.is_finite() {
                    return Err(AnimationError::NonFiniteUse { index, name: u.name.clone(), field, value });
                }
            }
            if u.end <= u.start {
                return Err(AnimationError::ExpressionSpan {
                    index,
                    name: u.name.clone(),
                    start: u.start,
                    end: u.end,
                });
            }
            Ok(lib)
        })
        .collect()
}

/// Adds `uses` of `library` expressions to `frames` (`3P` per frame), whose frame `n` lies at
/// `timeline.time(n)`. Ramps are `ramp_seconds` long ([`DEFAULT_RAMP_SECONDS`] is the
/// default). The library and the uses are validated before any frame is touched; a sum that
/// overflows `f32` is an error.
///
/// # Panics
/// If `timeline` has another number of frames than `frames` (a programmer error).
pub fn apply_expressions(
    frames: &mut LandmarkSeq,
    timeline: &Timeline,
    library: &[Expression],
    uses: &[ExpressionUse],
    ramp_seconds: f64,
) -> Result<(), AnimationError> {
    assert_eq!(timeline.frames(), frames.frames(), "apply_expressions: timeline and frames disagree");
    let width = frames.points() * 3;
    let resolved = resolve(library, uses, width, ramp_seconds)?;
    let mut row = vec![0.0f64; width];
    for n in 0..frames.frames() {
        let t = timeline.time(n);
        if !add_weighted(&mut row, t, library, uses, &resolved, ramp_seconds) {
            continue;
        }
        let out = frames.frame_mut(n);
        for (column, (o, &d)) in out.iter_mut().zip(&row).enumerate() {
            let v = (*o as f64 + d) as f32;
            if !v.is_finite() && o.is_finite() {
                return Err(AnimationError::NonFinite {
                    what: "frames with expressions",
                    frame: n,
                    column,
                    value: v as f64,
                });
            }
            *o = v;
        }
    }
    Ok(())
}

/// Like [`apply_expressions`], for a `frames × k` coefficient matrix and expressions of `k`
/// values (deformations expressed in the model's coefficients).
///
/// # Panics
/// If `timeline` has another number of frames than `frames` has rows.
pub fn apply_expressions_to_coefficients(
    frames: &mut Matrix,
    timeline: &Timeline,
    library: &[Expression],
    uses: &[ExpressionUse],
    ramp_seconds: f64,
) -> Result<(), AnimationError> {
    assert_eq!(timeline.frames(), frames.rows(), "apply_expressions_to_coefficients: frame counts disagree");
    let width = frames.cols();
    let resolved = resolve(library, uses, width, ramp_seconds)?;
    let mut row = vec![0.0f64; width];
    for n in 0..frames.rows() {
        let t = timeline.time(n);
        if !add_weighted(&mut row, t, library, uses, &resolved, ramp_seconds) {
            continue;
        }
        for (column, (o, &d)) in frames.row_mut(n).iter_mut().zip(&row).enumerate() {
            let v = *o + d;
            if !v.is_finite() && o.is_finite() {
                return Err(AnimationError::NonFinite {
                    what: "coefficients with expressions",
                    frame: n,
                    column,
                    value: v,
                });
            }
            *o = v;
        }
    }
    Ok(())
}

/// Sets `row` to the weighted sum of the active expressions at `t`; false when none is active.
fn add_weighted(
    row: &mut [f64],
    t: f64,
    library: &[Expression],
    uses: &[ExpressionUse],
    resolved: &[usize],
    ramp_seconds: f64,
) -> bool {
    row.fill(0.0);
    let mut any = false;
    for (u, &lib) in uses.iter().zip(resolved) {
        let w = u.intensity * ramp(t, u.start, u.end, ramp_seconds);
        if w == 0.0 {
            continue;
        }
        any = true;
        for (r, &d) in row.iter_mut().zip(&library[lib].delta) {
            *r += w * d as f64;
        }
    }
    any
}
