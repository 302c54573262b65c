//! The animation stage of triseme (Bargmann, Blanz & Seidel, §6 "Morphing the Optimal
//! Triphones", §2 "Expression Vectors", §7 "Animation"): from the triphones the selection
//! stage chose to a full-face landmark animation.
//!
//! Owns, in pipeline order:
//!
//! * [`Composition`] — time normalisation of each target phone to `u ∈ [0, 1]`, piecewise
//!   linear interpolation of the chosen triphones' recorded [`Track`]s at the warped times,
//!   and the smoothstep blend of triphone `i`'s centre part with triphone `i + 1`'s left
//!   context, so the curve passes through `v2` and `w2` at phone starts (the paper's
//!   `⟨v2, w2⟩` transition);
//! * [`Timeline`] — output at any frame rate, frame `n` sampled at `start + (n + 0.5)/fps`,
//!   `ceil(duration·fps)` frames: the corpus's convention;
//! * [`LowPass`] — a zero-phase (forward–backward) Butterworth, reflection-padded, default
//!   cut-off [`DEFAULT_CUTOFF_HZ`] = 10 Hz above natural mouth movement;
//! * [`Expression`] — deformation vectors added with an intensity and raised-cosine onset and
//!   offset ([`apply_expressions`]), built from marked corpus segments if wanted;
//! * [`reconstruct`] — coefficients → region vertices through a
//!   [`triseme_core::LinearBasis`], placed into the mean full face.
//!
//! [`animate`] runs them in that order and returns the core [`triseme_core::Animation`].
//!
//! Design choice: the stage's inputs are plain data of its own ([`TriphoneSource`]: a borrowed
//! coefficient matrix, its frame rate, and three source times), not the selection stage's
//! types, so this crate depends on `triseme-core` alone and the facade converts. Every source
//! time is computed as `(1 − u)·start + u·end` — never dividing by a source span — so phones
//! shorter than a frame and zero-length contexts need no special case. The filter is
//! hand-written second-order sections in `f64` (no DSP or linear-algebra crate): it is a few
//! lines, and its edge handling needs control of the sections' initial state. Nothing here
//! knows about file formats.

mod compose;
mod error;
mod expression;
mod filter;
mod pipeline;
mod reconstruct;
mod stream_filter;
mod timeline;

pub use compose::{Composition, PhoneChoice, SOURCE_TIME_TOLERANCE, Track, TriphoneSource};
pub use error::AnimationError;
pub use expression::{
    DEFAULT_RAMP_SECONDS, Expression, ExpressionUse, MarkedSegment, apply_expressions,
    apply_expressions_to_coefficients, ramp,
};
pub use filter::{DEFAULT_CUTOFF_HZ, DEFAULT_ORDER, LowPass, MAX_PAD_SAMPLES, NYQUIST_FRACTION};
pub use pipeline::{AnimationParams, DEFAULT_FPS, animate, render_coefficients};
pub use reconstruct::{FaceLayout, reconstruct};
pub use stream_filter::{CascadeState, ShortLagLowPass};
pub use timeline::{MAX_FRAMES, Timeline, denormalise, normalise, smoothstep};
