//! The whole animation stage in one call, in its fixed order: compose → low-pass →
//! reconstruct → expressions.
//!
//! The filter runs on the coefficients, where the transitions between triphones are; the
//! expressions come last, on the vertices, because a full-face expression also moves points
//! outside the modelled region, and because their raised-cosine envelopes are already smooth
//! (filtering them would only delay nothing and blur their onsets).

use serde::{Deserialize, Serialize};
use triseme_core::{Animation, LinearBasis};

use crate::{
    AnimationError, Composition, DEFAULT_RAMP_SECONDS, Expression, ExpressionUse, FaceLayout, LowPass,
    Timeline, apply_expressions, reconstruct,
};

/// Default output frame rate: the corpus's 25 fps, so a resynthesis compares frame by frame.
pub const DEFAULT_FPS: f64 = 25.0;

/// Parameters of [`animate`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct AnimationParams {
    /// Output frames per second (any finite value above 0).
    pub fps: f64,
    /// The zero-phase low-pass on the coefficients; `None` turns it off.
    pub low_pass: Option<LowPass>,
    /// Onset / offset ramp of the expressions, seconds.
    pub expression_ramp: f64,
}

impl Default for AnimationParams {
    fn default() -> Self {
        AnimationParams {
            fps: DEFAULT_FPS,
            low_pass: Some(LowPass::default()),
            expression_ramp: DEFAULT_RAMP_SECONDS,
        }
    }
}

/// Renders `composition` over its alignment at `params.fps` ([`Timeline::covering`]), filters
/// the coefficients, reconstructs the full face through `basis` and `face`, and adds the
/// expression `uses` from `library`. The result keeps the filtered coefficients.
pub fn animate<B: LinearBasis + ?Sized>(
    composition: &Composition<'_>,
    basis: &B,
    face: &FaceLayout<'_>,
    params: &AnimationParams,
    library: &[Expression],
    uses: &[ExpressionUse],
) -> Result<Animation, AnimationError> {
    let timeline = Timeline::covering(composition.start(), composition.end(), params.fps)?;
    let coefficients = render_coefficients(composition, &timeline, params.low_pass)?;
    let mut frames = reconstruct(&coefficients, basis, face)?;
    apply_expressions(&mut frames, &timeline, library, uses, params.expression_ramp)?;
    Ok(Animation { fps: params.fps, frames, coefficients: Some(coefficients) })
}

/// The first two steps: render at `timeline`'s frames, then low-pass (when `Some`).
pub fn render_coefficients(
    composition: &Composition<'_>,
    timeline: &Timeline,
    low_pass: Option<LowPass>,
) -> Result<triseme_core::Matrix, AnimationError> {
    let mut coefficients = composition.render(timeline)?;
    if let Some(filter) = low_pass {
        filter.apply(&mut coefficients, timeline.fps())?;
    }
    Ok(coefficients)
}
