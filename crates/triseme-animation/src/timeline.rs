//! The frame-time convention, time normalisation and the blend weight.
//!
//! **Convention** (the corpus's, so a resynthesis compares frame by frame with a recording):
//! frame `n` of a sequence at `fps` frames per second covers `[start + n/fps, start + (n+1)/fps)`
//! and is *sampled at its centre* `start + (n + 0.5)/fps`. An output over `[start, end)` has
//! `ceil((end − start)·fps)` frames (at least 1); a count within 1e-6 of an integer is taken as
//! that integer, so 2.96 s at 25 fps is 74 frames, not 75. The frame-centre rule itself lives in
//! `triseme_util::timing`, shared with the triphone database.

use std::ops::Range;

use crate::AnimationError;

/// The most output frames one call may produce (about 186 hours at 25 fps): a guard against
/// absurd durations or frame rates, not a practical limit.
pub const MAX_FRAMES: usize = 1 << 24;

/// Frame counts within this many frames of an integer are rounded to it before `ceil`.
const COUNT_SLACK: f64 = 1e-6;

/// `frames` frames at `fps` starting at `start`: frame `n` is sampled at
/// `start + (n + 0.5)/fps` (see the module docs).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Timeline {
    start: f64,
    fps: f64,
    frames: usize,
}

impl Timeline {
    /// A timeline of `frames` frames; `start` must be finite and `fps` finite and positive.
    pub fn new(start: f64, fps: f64, frames: usize) -> Result<Timeline, AnimationError> {
        check_fps(fps)?;
        if !start.is_finite() {
            return Err(AnimationError::InvalidParameter {
                name: "start",
                value: start,
                expected: "a finite time in seconds",
            });
        }
        if frames > MAX_FRAMES {
            return Err(AnimationError::TooManyFrames {
                frames: frames as f64,
                duration: frames as f64 / fps,
                fps,
                limit: MAX_FRAMES,
            });
        }
        Ok(Timeline { start, fps, frames })
    }

    /// The frames covering `[start, end)`: `ceil((end − start)·fps)` of them, at least 1.
    pub fn covering(start: f64, end: f64, fps: f64) -> Result<Timeline, AnimationError> {
        check_fps(fps)?;
        let duration = end - start;
        if !start.is_finite() || !duration.is_finite() || duration <= 0.0 {
            return Err(AnimationError::InvalidParameter {
                name: "end",
                value: end,
                expected: "a finite time after start",
            });
        }
        let exact = duration * fps;
        let count = (exact - COUNT_SLACK).ceil().max(1.0);
        if count > MAX_FRAMES as f64 {
            return Err(AnimationError::TooManyFrames { frames: count, duration, fps, limit: MAX_FRAMES });
        }
        Timeline::new(start, fps, count as usize)
    }

    /// The frames covering an alignment, `[alignment.start(), alignment.end())`.
    pub fn for_alignment(alignment: &triseme_core::Alignment, fps: f64) -> Result<Timeline, AnimationError> {
        Timeline::covering(alignment.start(), alignment.end(), fps)
    }

    /// Start of frame 0 in seconds.
    pub fn start(&self) -> f64 {
        self.start
    }

    /// Frames per second.
    pub fn fps(&self) -> f64 {
        self.fps
    }

    /// Number of frames.
    pub fn frames(&self) -> usize {
        self.frames
    }

    /// The time at which frame `n` is sampled: `start + (n + 0.5)/fps`
    /// (`triseme_util::timing::frame_centre`, the convention of the database too).
    pub fn time(&self, n: usize) -> f64 {
        self.start + triseme_util::timing::frame_centre(n, self.fps)
    }

    /// The frames whose sample time lies in `[from, to)` (empty when `to <= from`), clipped to
    /// the timeline. This turns a span a user marks in seconds into frame indices.
    pub fn frames_in(&self, from: f64, to: f64) -> Range<usize> {
        // Smallest n with time(n) >= x, found in floating point then corrected, so the result
        // agrees exactly with `time`.
        let first_at_or_after = |x: f64| -> usize {
            if x.is_nan() {
                return self.frames;
            }
            let guess = ((x - self.start) * self.fps - 0.5).ceil();
            let mut n = if guess <= 0.0 {
                0
            } else if guess >= self.frames as f64 {
                self.frames
            } else {
                guess as usize
            };
            while n > 0 && self.time(n - 1) >= x {
                n -= 1;
            }
            while n < self.frames && self.time(n) < x {
                n += 1;
            }
            n
        };
        let a = first_at_or_after(from);
        let b = first_at_or_after(to);
        a..b.max(a)
    }
}

pub(crate) fn check_fps(fps: f64) -> Result<(), AnimationError> {
    if fps.is_finite() && fps > 0.0 {
        Ok(())
    } else {
        Err(AnimationError::InvalidParameter { name: "fps", value: fps, expected: "a finite number above 0" })
    }
}

/// Time normalisation (paper §6): `u = (t − start)/(end − start)`, so `start ↦ 0` and
/// `end ↦ 1` exactly. `end > start` is the caller's invariant (an [`triseme_core::Alignment`]
/// guarantees it for its segments).
pub fn normalise(t: f64, start: f64, end: f64) -> f64 {
    debug_assert!(end > start, "normalise: empty span [{start}, {end}]");
    (t - start) / (end - start)
}

/// The inverse of [`normalise`] onto another span: `(1 − u)·start + u·end`. This form (not
/// `start + u·(end − start)`) maps `u = 0` to `start` and `u = 1` to `end` *exactly*, needs no
/// division, and so works for a span of zero length (it then returns that single time).
pub fn denormalise(u: f64, start: f64, end: f64) -> f64 {
    (1.0 - u) * start + u * end
}

/// The blend weight `β(u)` of the incoming triphone: the smoothstep `3u² − 2u³` on `[0, 1]`
/// (clamped outside). `β(0) = 0`, `β(1) = 1` and `β′ = 0` at both ends, so the blended curve
/// starts on the outgoing part's value and slope and ends on the incoming part's.
pub fn smoothstep(u: f64) -> f64 {
    let u = u.clamp(0.0, 1.0);
    u * u * (3.0 - 2.0 * u)
}
