//! Time-normalised morphing of the chosen triphones onto the target timing (paper §6,
//! "Morphing the Optimal Triphones", Fig. 9-right).
//!
//! # The composition
//!
//! Target phone `i` spans `[sᵢ, eᵢ]`, normalised to `u = (t − sᵢ)/(eᵢ − sᵢ) ∈ [0, 1]`. The
//! selection stage chose a corpus triphone `⟨v1, v2, v3⟩` whose centre plays phone `i`; its
//! [`TriphoneSource`] gives the recorded coefficient [`Track`] and three source times: the start
//! of its left-context phone (`prev_start`), of its centre phone (`centre_start`) and the end of
//! the centre phone (`centre_end`). Over phone `i` two parts are sampled at the same `u`:
//!
//! * (a) the centre part `⟨v2, v3⟩` of triphone `i`, source span `[centre_startᵢ, centre_endᵢ]`;
//! * (b) the left-context part `⟨w1, w2⟩` of triphone `i + 1`, source span
//!   `[prev_startᵢ₊₁, centre_startᵢ₊₁]` — the corpus's counterpart of target phone `i`, heard
//!   in the right context.
//!
//! and blended as `a(u) = (1 − β(u))·a_a(u) + β(u)·a_b(u)` with `β` the [`smoothstep`]. The curve
//! therefore passes exactly through `v2` (triphone `i`'s trajectory at its centre's start) at
//! `sᵢ` and through `w2` (triphone `i + 1`'s at its centre's start) at `sᵢ₊₁`, where phone
//! `i + 1` begins from that very value: the retained `⟨v2, w2⟩` segment of the paper's
//! quadriphone `⟨v1, v2, w2, w3⟩`. The last phone has only part (a). A [`PhoneChoice::Neutral`]
//! phone (no usable candidate) contributes the mean — zero coefficients — to both parts that
//! would have come from it.
//!
//! Source times come from `u` through [`denormalise`], which never divides by the source span,
//! so a source span shorter than a frame, or of zero length, is fine: the [`Track`] is
//! interpolated piecewise linearly between the frames around it (the paper: "a piecewise
//! linear function to interpolate between the discrete time steps of the original frames").

use triseme_core::{Alignment, Matrix};

use crate::AnimationError;
use crate::timeline::{Timeline, check_fps, denormalise, normalise, smoothstep};

/// How far (seconds) a source time may lie outside its track's recorded span
/// `[origin, origin + frames/fps]` before it is an error: TextGrid times are rounded to 1 ms.
/// Inside the tolerance, times beyond the first or last frame's centre hold that frame.
pub const SOURCE_TIME_TOLERANCE: f64 = 1e-3;

/// A recorded coefficient trajectory: `frames` is `T × k`, frame `f` sampled at
/// `origin + (f + 0.5)/fps` (the corpus convention, see [`Timeline`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Track<'a> {
    /// One row of `k` coefficients per recorded frame.
    pub frames: &'a Matrix,
    /// Frames per second of the recording.
    pub fps: f64,
    /// Time (seconds) at which frame 0 begins; 0 for a whole utterance.
    pub origin: f64,
}

impl<'a> Track<'a> {
    /// A whole utterance's track (origin 0).
    pub fn new(frames: &'a Matrix, fps: f64) -> Track<'a> {
        Track { frames, fps, origin: 0.0 }
    }

    /// Start of the first frame, `origin`.
    pub fn start(&self) -> f64 {
        self.origin
    }

    /// End of the last frame, `origin + frames/fps`.
    pub fn end(&self) -> f64 {
        self.origin + self.frames.rows() as f64 / self.fps
    }

    /// The piecewise-linear interpolation of the frames at time `t`, written to `out`
    /// (`k` values). Before the first frame's centre it holds the first frame, after the last
    /// frame's centre the last one. A frame whose interpolation weight is exactly 0 is not
    /// read, so a missing (NaN) neighbour does not leak into an exact frame time.
    ///
    /// # Panics
    /// If the track has no frames or `out.len()` is not `k` (programmer errors; a
    /// [`Composition`] checks both up front).
    pub fn sample_into(&self, t: f64, out: &mut [f64]) {
        let rows = self.frames.rows();
        assert!(rows > 0, "Track::sample_into: empty track");
        assert_eq!(out.len(), self.frames.cols(), "Track::sample_into: output width");
        let p = (t - self.origin) * self.fps - 0.5;
        let last = rows - 1;
        if p.is_nan() || p <= 0.0 {
            out.copy_from_slice(self.frames.row(0));
        } else if p >= last as f64 {
            out.copy_from_slice(self.frames.row(last));
        } else {
            let f = p.floor();
            let w = p - f;
            let f = f as usize;
            let a = self.frames.row(f);
            if w == 0.0 {
                out.copy_from_slice(a);
            } else {
                let b = self.frames.row(f + 1);
                for ((o, &x), &y) in out.iter_mut().zip(a).zip(b) {
                    *o = (1.0 - w) * x + w * y;
                }
            }
        }
    }
}

/// The corpus triphone chosen for one target phone, as plain data: where its recording is and
/// where its phones lie in it. Convert the selection stage's output into this.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TriphoneSource<'a> {
    /// The recorded trajectory the triphone was cut from.
    pub track: Track<'a>,
    /// Start (seconds, in the track's time) of the left-context phone. When the triphone has
    /// no recorded left context (its centre opens the recording), pass `centre_start`: part
    /// (b) then holds the centre viseme.
    pub prev_start: f64,
    /// Start of the centre phone: the time of the centre viseme `v2`.
    pub centre_start: f64,
    /// End of the centre phone.
    pub centre_end: f64,
}

/// What plays one target phone.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum PhoneChoice<'a> {
    /// A recorded corpus triphone.
    Recorded(TriphoneSource<'a>),
    /// The neutral fallback: the mean face, i.e. zero coefficients.
    Neutral,
}

/// A validated composition: the target alignment, one [`PhoneChoice`] per phone and the
/// coefficient count. Evaluate it anywhere in time ([`Composition::eval`]) or render it at a
/// frame rate ([`Composition::render`]).
#[derive(Debug, Clone)]
pub struct Composition<'a> {
    spans: Vec<(f64, f64)>,
    choices: Vec<PhoneChoice<'a>>,
    dim: usize,
}

impl<'a> Composition<'a> {
    /// Checks `choices` against `alignment` (one per phone) and `dim` (`k ≥ 1` coefficients):
    /// every recorded track has frames of width `k`, a finite positive fps and finite origin;
    /// every source time is finite, ordered (`prev_start ≤ centre_start ≤ centre_end`) and
    /// within [`SOURCE_TIME_TOLERANCE`] of its track.
    pub fn new(
        alignment: &Alignment,
        choices: Vec<PhoneChoice<'a>>,
        dim: usize,
    ) -> Result<Composition<'a>, AnimationError> {
        if choices.len() != alignment.len() {
            return Err(AnimationError::ChoiceCount { phones: alignment.len(), choices: choices.len() });
        }
        if dim == 0 {
            return Err(AnimationError::InvalidParameter {
                name: "dim",
                value: 0.0,
                expected: "at least 1 coefficient per frame",
            });
        }
        for (phone, choice) in choices.iter().enumerate() {
            if let PhoneChoice::Recorded(src) = choice {
                check_source(phone, src, dim)?;
            }
        }
        let spans = alignment.segments().iter().map(|s| (s.start, s.end)).collect();
        Ok(Composition { spans, choices, dim })
    }

    /// Coefficients per frame, `k`.
    pub fn dim(&self) -> usize {
        self.dim
    }

    /// Number of target phones.
    pub fn phones(&self) -> usize {
        self.spans.len()
    }

    /// Start of the first target phone.
    pub fn start(&self) -> f64 {
        self.spans[0].0
    }

    /// End of the last target phone.
    pub fn end(&self) -> f64 {
        self.spans[self.spans.len() - 1].1
    }

    /// The curve over phone `i` at normalised time `u`: parts (a) and (b) blended by `β(u)`
    /// (see the module docs). `u` outside `[0, 1]` extrapolates the time map (the tracks then
    /// hold their end frames); only the last phone is ever evaluated there, by
    /// [`Composition::render`], for an output frame centre past the alignment's end.
    ///
    /// # Panics
    /// If `i` is not a phone index.
    pub fn eval_phone(&self, i: usize, u: f64) -> Vec<f64> {
        let mut out = vec![0.0; self.dim];
        let mut scratch = vec![0.0; self.dim];
        self.eval_phone_with(i, u, &mut out, &mut scratch);
        out
    }

    /// The curve at time `t` (seconds, the alignment's clock): phone `i` is the one with
    /// `sᵢ ≤ t < eᵢ`; before the start it is phone 0, from the end on the last phone.
    pub fn eval(&self, t: f64) -> Vec<f64> {
        let i = self.spans.partition_point(|&(_, e)| e <= t).min(self.spans.len() - 1);
        self.eval_phone(i, normalise(t, self.spans[i].0, self.spans[i].1))
    }

    /// Samples the curve at every frame of `timeline` (frame `n` at its centre time), giving a
    /// `frames × k` matrix. A non-finite value (a source track holding NaN) is an error that
    /// names the output frame and phone.
    pub fn render(&self, timeline: &Timeline) -> Result<Matrix, AnimationError> {
        let mut out = Matrix::zeros(timeline.frames(), self.dim);
        let mut scratch = vec![0.0; self.dim];
        let mut i = 0;
        let last = self.spans.len() - 1;
        for n in 0..timeline.frames() {
            let t = timeline.time(n);
            while i < last && self.spans[i].1 <= t {
                i += 1;
            }
            let (s, e) = self.spans[i];
            let row = out.row_mut(n);
            self.eval_phone_with(i, normalise(t, s, e), row, &mut scratch);
            if let Some((column, &value)) = row.iter().enumerate().find(|(_, v)| !v.is_finite()) {
                return Err(AnimationError::NonFiniteComposed {
                    frame: n,
                    phone: i,
                    next: (i + 1).min(last),
                    column,
                    value,
                });
            }
        }
        Ok(out)
    }

    fn eval_phone_with(&self, i: usize, u: f64, out: &mut [f64], scratch: &mut [f64]) {
        // Part (a): the centre part of triphone i.
        match &self.choices[i] {
            PhoneChoice::Recorded(src) => {
                src.track.sample_into(denormalise(u, src.centre_start, src.centre_end), out)
            }
            PhoneChoice::Neutral => out.fill(0.0),
        }
        if i + 1 == self.spans.len() {
            return;
        }
        let beta = smoothstep(u);
        if beta == 0.0 {
            return;
        }
        // Part (b): the left-context part of triphone i + 1.
        match &self.choices[i + 1] {
            PhoneChoice::Recorded(src) => {
                src.track.sample_into(denormalise(u, src.prev_start, src.centre_start), scratch)
            }
            PhoneChoice::Neutral => scratch.fill(0.0),
        }
        if beta == 1.0 {
            out.copy_from_slice(scratch);
        } else {
            for (o, &b) in out.iter_mut().zip(scratch.iter()) {
                *o = (1.0 - beta) * *o + beta * b;
            }
        }
    }
}

fn check_source(phone: usize, src: &TriphoneSource<'_>, dim: usize) -> Result<(), AnimationError> {
    let track = &src.track;
    if track.frames.rows() == 0 {
        return Err(AnimationError::EmptyTrack { phone });
    }
    if track.frames.cols() != dim {
        return Err(AnimationError::TrackDimension { phone, expected: dim, actual: track.frames.cols() });
    }
    if check_fps(track.fps).is_err() {
        return Err(AnimationError::InvalidTrack {
            phone,
            name: "fps",
            value: track.fps,
            expected: "a finite number above 0",
        });
    }
    if !track.origin.is_finite() {
        return Err(AnimationError::InvalidTrack {
            phone,
            name: "origin",
            value: track.origin,
            expected: "a finite time in seconds",
        });
    }
    let times =
        [("prev_start", src.prev_start), ("centre_start", src.centre_start), ("centre_end", src.centre_end)];
    for (name, value) in times {
        if !value.is_finite() {
            return Err(AnimationError::NonFiniteSourceTime { phone, name, value });
        }
    }
    if !(src.prev_start <= src.centre_start && src.centre_start <= src.centre_end) {
        return Err(AnimationError::SourceOrder {
            phone,
            prev_start: src.prev_start,
            centre_start: src.centre_start,
            centre_end: src.centre_end,
        });
    }
    let (track_start, track_end) = (track.start(), track.end());
    for (name, value) in times {
        if value < track_start - SOURCE_TIME_TOLERANCE || value > track_end + SOURCE_TIME_TOLERANCE {
            return Err(AnimationError::SourceOutOfRange { phone, name, value, track_start, track_end });
        }
    }
    Ok(())
}
