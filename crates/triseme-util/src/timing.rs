//! The frame timing convention shared by the database (`triseme_selection::timing` re-exports
//! this module), the animation's `Timeline` and the facade.
//!
//! Frame `f` of a trajectory recorded at `fps` frames per second covers the time span
//! `[f / fps, (f + 1) / fps)`; its *sample time* is the frame centre `(f + 0.5) / fps`.
//!
//! Times come from alignment files rounded to milliseconds, so `0.12 * 25` is `3.0000000000000004`
//! and `0.28 * 25` may land a hair below 7. Every conversion therefore treats positions within
//! [`FRAME_EPSILON`] of a frame boundary as lying exactly on it.

/// Tolerance, in frames, for deciding that a time lies on a frame boundary.
pub const FRAME_EPSILON: f64 = 1e-6;

/// The sample time (frame centre) of frame `frame`, in seconds.
pub fn frame_centre(frame: usize, fps: f64) -> f64 {
    (frame as f64 + 0.5) / fps
}

/// The frame whose centre is nearest to time `t`, clamped to `0..frames`.
///
/// Frame `f`'s centre is the nearest centre for every `t` in `[f / fps, (f + 1) / fps)`, so this
/// is the frame that contains `t`; a time on a boundary between two frames (equally near both
/// centres) goes to the later frame, the one that starts there. This is how the paper's "first
/// frame of a phone" is defined here: `nearest_frame(phone.start, ..)`, which also gives phones
/// shorter than a frame (GRID has 30 ms phones at 25 fps) a frame, possibly one they share with
/// a neighbour.
///
/// # Panics
/// If `frames` is 0 (a programming error: every trajectory has a frame).
pub fn nearest_frame(t: f64, fps: f64, frames: usize) -> usize {
    assert!(frames > 0, "nearest_frame: a trajectory has at least one frame");
    let x = (t * fps + FRAME_EPSILON).floor();
    clamp_frame(x, frames - 1)
}

/// The frames whose spans intersect the time span `[start, end)`: `first..last` (exclusive),
/// clamped to `0..frames` and never empty (a span before the first or after the last frame gets
/// the nearest frame).
///
/// # Panics
/// If `frames` is 0.
pub fn frames_covering(start: f64, end: f64, fps: f64, frames: usize) -> (usize, usize) {
    assert!(frames > 0, "frames_covering: a trajectory has at least one frame");
    let first = clamp_frame((start * fps + FRAME_EPSILON).floor(), frames - 1);
    let last = clamp_frame((end * fps - FRAME_EPSILON).ceil(), frames);
    (first, last.max(first + 1))
}

fn clamp_frame(x: f64, max: usize) -> usize {
    if x.is_nan() || x <= 0.0 {
        0
    } else if x >= max as f64 {
        max
    } else {
        x as usize
    }
}
