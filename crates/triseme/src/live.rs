//! Live synthesis from a recogniser that also reports its guess of the phones not final yet
//! (issue 15, `docs/live.md`).
//!
//! A [`Stream`] emits a frame once the *final* phones reach its look-ahead past it. A streaming
//! recogniser finalises a phone only well after its end (it must stay unchanged in successive
//! partial paths), and a long phone — the pauses around an utterance — only when it ends, so
//! that alone gives latencies of half a second and more. The recogniser's best partial path
//! (its *tail*: the phones after the final ones up to how far the search has got, `heard`, the
//! last still going on) is known much earlier. [`LiveStream`] therefore keeps two things:
//!
//! * the stream fed with the final phones only ([`LiveStream::push`]): its state (lattice,
//!   filter, frozen units) is never touched by a guess;
//! * at each [`LiveStream::guess`], a throw-away copy of that stream fed the tail. A frame not
//!   written yet is written once `heard` is `lookahead` past it. It is computed from phones that
//!   reach `lookahead` past it, as in the stream, but some of them are the recogniser's guess. With
//!   [`LiveStream::with_average_from`] (`triseme live`'s default: the last 40 ms) it is the mean
//!   of the guesses made while `heard` moved from `from` to `lookahead` past it, as a partial
//!   path is revised from chunk to chunk.
//!
//! The open phone, the tail's last one, is taken as ending at `heard` (as a stream does with its
//! newest phone: as if the utterance ended there). A written frame lies a look-ahead before that
//! end; it still depends on it through the unit chosen for the open phone, the low-pass and the
//! target predictor's window, and, inside a long open phone (a pause), through that phone's
//! time warping over the span heard so far.
//! [`Guess::Predict`] instead lets the open phone last at least its phoneme's mean duration in
//! the model's database and appends the phone the transcript expects next. That did not score
//! better on the GRID WAVs (`docs/live.md`), so [`Guess::Tail`] is the default.
//!
//! A frame is written once, by whichever comes first: a guess or the final stream; later
//! frames of the other are dropped, so the frames written are a contiguous sequence `0, 1, …`.
//! Everything depends on the phones and times given only: the same input gives the same frames.

use std::collections::HashMap;

use triseme_core::{PhoneSegment, Phoneme};

use crate::Error;
use crate::stream::{Stream, StreamFrame};
use crate::synth::{SynthOptions, Synthesizer};

/// What a guess does with the tail's open phone (see the module docs).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Guess {
    /// No guessing: frames only from the final phones (the plain [`Stream`]).
    Off,
    /// The tail as the recogniser gives it, the open phone ending at `heard`.
    Tail,
    /// The tail with the open phone lasting at least its mean duration, followed by the phone
    /// the transcript expects next.
    Predict,
}

/// The duration assumed for a phoneme the database has no occurrence of (seconds).
const FALLBACK_DURATION: f64 = 0.08;

/// A stream of final phones plus guessed continuations (see the module docs).
pub struct LiveStream<'s> {
    stream: Stream<'s>,
    lookahead: f64,
    guess: Guess,
    start: f64,
    fps: f64,
    /// Frames written so far (the next one to write).
    written: usize,
    /// Mean duration of each phoneme as a centre phone in the model's database.
    durations: HashMap<Phoneme, f64>,
    /// Guesses are averaged from this look-ahead on ([`LiveStream::with_average_from`]).
    average_from: f64,
    /// Frames not written yet: the sum of their guesses, how many, and their time.
    pending: std::collections::BTreeMap<usize, (Vec<f64>, usize, f64)>,
}

impl std::fmt::Debug for LiveStream<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("LiveStream")
            .field("lookahead", &self.lookahead)
            .field("guess", &self.guess)
            .field("written", &self.written)
            .finish_non_exhaustive()
    }
}

impl<'s> LiveStream<'s> {
    /// A live stream synthesising like `synth` with `options`, `lookahead` seconds of phones
    /// (final or guessed) past a frame before it is written, on the timeline starting at
    /// `start` (the audio's start, [`Stream::with_start`]).
    pub fn new(
        synth: &'s Synthesizer<'s>,
        options: &SynthOptions,
        lookahead: f64,
        start: f64,
        guess: Guess,
    ) -> Result<LiveStream<'s>, Error> {
        let stream = Stream::new(synth, options, Some(lookahead))?.with_start(start)?;
        let (model, ..) = synth.stream_parts()?;
        let mut sums: HashMap<Phoneme, (f64, usize)> = HashMap::new();
        for e in model.db.entries() {
            let d = e.spans.centre_end - e.spans.centre_start;
            if d.is_finite() && d > 0.0 {
                let s = sums.entry(e.triphone.centre).or_insert((0.0, 0));
                s.0 += d;
                s.1 += 1;
            }
        }
        let durations = sums.into_iter().map(|(p, (sum, n))| (p, sum / n as f64)).collect();
        Ok(LiveStream {
            stream,
            lookahead,
            guess,
            start,
            fps: options.fps,
            written: 0,
            durations,
            average_from: lookahead,
            pending: std::collections::BTreeMap::new(),
        })
    }

    /// Writes each guessed frame as the mean of the guesses made while the recogniser's search
    /// was between `from` and the look-ahead past it (one guess per pushed chunk), instead of
    /// the one guess at the look-ahead: a partial path is revised from chunk to chunk, and a
    /// single guess can catch it at a bad moment. `from` is clamped to `[0, lookahead]`.
    pub fn with_average_from(mut self, from: f64) -> LiveStream<'s> {
        self.average_from = from.clamp(0.0, self.lookahead);
        self
    }

    /// With a deadline on the final stream ([`Stream::with_deadline`]).
    pub fn with_deadline(mut self, deadline: Option<f64>) -> Result<LiveStream<'s>, Error> {
        self.stream = self.stream.with_deadline(deadline)?;
        Ok(self)
    }

    /// Frames written so far.
    pub fn written(&self) -> usize {
        self.written
    }

    /// The end of the final phones, if any.
    pub fn horizon(&self) -> Option<f64> {
        self.stream.horizon()
    }

    /// The mean duration assumed for `phoneme` when it is guessed.
    pub fn mean_duration(&self, phoneme: Phoneme) -> f64 {
        self.durations.get(&phoneme).copied().unwrap_or(FALLBACK_DURATION)
    }

    fn time(&self, n: usize) -> f64 {
        self.start + (n as f64 + 0.5) / self.fps
    }

    /// The frames of `frames` not written yet (a contiguous run from the next one to write).
    fn fresh(&mut self, frames: Vec<StreamFrame>) -> Vec<StreamFrame> {
        let out: Vec<StreamFrame> = frames.into_iter().filter(|f| f.index >= self.written).collect();
        if let Some(last) = out.last() {
            self.written = last.index + 1;
        }
        let written = self.written;
        self.pending.retain(|&n, _| n >= written);
        out
    }

    /// Adds the next final phone (as [`Stream::push`]); returns the frames that became final and
    /// were not written by a guess.
    pub fn push(&mut self, phoneme: Phoneme, start: f64, end: f64) -> Result<Vec<StreamFrame>, Error> {
        let frames = self.stream.push(phoneme, start, end)?;
        Ok(self.fresh(frames))
    }

    /// The input clock (as [`Stream::advance`], for a deadline).
    pub fn advance(&mut self, clock: f64) -> Result<Vec<StreamFrame>, Error> {
        let frames = self.stream.advance(clock)?;
        Ok(self.fresh(frames))
    }

    /// Writes the frames up to `heard − lookahead` that the final phones do not reach yet,
    /// computed from the final phones followed by `tail` (the recogniser's current guess after
    /// them, up to `heard`, its last phone still going on) and, with [`Guess::Predict`],
    /// `expected[0]` (the phone expected after the tail). Nothing changes but the frames
    /// written: the next guess starts again from the final phones.
    pub fn guess(
        &mut self,
        tail: &[PhoneSegment],
        heard: f64,
        expected: &[Phoneme],
    ) -> Result<Vec<StreamFrame>, Error> {
        let limit = heard - self.lookahead;
        let early = heard - self.average_from;
        if self.guess == Guess::Off || tail.is_empty() || self.time(self.written) > early + 1e-9 {
            return Ok(Vec::new());
        }
        let mut spec = self.stream.clone();
        spec.set_lookahead(self.average_from);
        let mut cursor = spec.horizon().unwrap_or(self.start);
        let mut frames = Vec::new();
        for (i, p) in tail.iter().enumerate() {
            let open = i + 1 == tail.len();
            let mut end = if open { p.end.max(heard) } else { p.end };
            if open && self.guess == Guess::Predict {
                end = end.max(p.start + self.mean_duration(p.phoneme));
            }
            let start = p.start.max(cursor);
            if end - start <= 1e-6 {
                continue;
            }
            frames.extend(spec.push(p.phoneme, start, end)?);
            cursor = end;
        }
        if self.guess == Guess::Predict
            && let Some(&next) = expected.first()
            && tail.last().is_some_and(|p| p.phoneme != next)
        {
            frames.extend(spec.push(next, cursor, cursor + self.mean_duration(next))?);
        }
        for f in frames {
            if f.index < self.written || f.time > early + 1e-9 {
                continue;
            }
            let slot =
                self.pending.entry(f.index).or_insert_with(|| (vec![0.0; f.coefficients.len()], 0, f.time));
            slot.0.iter_mut().zip(&f.coefficients).for_each(|(a, b)| *a += b);
            slot.1 += 1;
        }
        let mut out = Vec::new();
        while let Some((sum, count, time)) = self.pending.get(&self.written).cloned() {
            if time > limit + 1e-9 {
                break;
            }
            self.pending.remove(&self.written);
            let coefficients = sum.into_iter().map(|v| v / count as f64).collect();
            out.push(StreamFrame { index: self.written, time, coefficients });
            self.written += 1;
        }
        Ok(out)
    }

    /// Ends the utterance: the final stream's remaining frames not written yet.
    pub fn finish(&mut self) -> Result<Vec<StreamFrame>, Error> {
        let frames = self.stream.finish()?;
        Ok(self.fresh(frames))
    }
}

/// The streaming recogniser feeding a [`LiveStream`]: what `triseme live --transcript` runs per
/// 10 ms chunk (final phones into the stream, then a guess from the recogniser's tail).
#[cfg(feature = "pocketsphinx")]
pub struct LiveRecognition<'s> {
    recognizer: crate::stream::Recognizer,
    stream: LiveStream<'s>,
}

#[cfg(feature = "pocketsphinx")]
impl std::fmt::Debug for LiveRecognition<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("LiveRecognition").field("stream", &self.stream).finish_non_exhaustive()
    }
}

#[cfg(feature = "pocketsphinx")]
impl<'s> LiveRecognition<'s> {
    /// `recognizer` into `stream`.
    pub fn new(recognizer: crate::stream::Recognizer, stream: LiveStream<'s>) -> LiveRecognition<'s> {
        LiveRecognition { recognizer, stream }
    }

    /// Feeds the next samples (16 kHz mono), the audio then reaching `clock` seconds; returns the
    /// frames written.
    pub fn push(&mut self, pcm: &[i16], clock: f64) -> Result<Vec<StreamFrame>, Error> {
        let mut out = Vec::new();
        for p in self.recognizer.push(pcm)? {
            out.extend(self.stream.push(p.phoneme, p.start, p.end)?);
        }
        out.extend(self.stream.advance(clock)?);
        let (tail, heard) = (self.recognizer.tail(), self.recognizer.heard());
        let expected =
            if self.stream.guess == Guess::Predict { self.recognizer.expected() } else { Vec::new() };
        out.extend(self.stream.guess(&tail, heard, &expected)?);
        Ok(out)
    }

    /// Ends the audio: the recogniser's last phones, then the stream's last frames. An input
    /// with no phone at all is an error.
    pub fn finish(&mut self) -> Result<Vec<StreamFrame>, Error> {
        let mut out = Vec::new();
        for p in self.recognizer.finish()? {
            out.extend(self.stream.push(p.phoneme, p.start, p.end)?);
        }
        out.extend(self.stream.finish()?);
        Ok(out)
    }

    /// The end of the final phones, if any.
    pub fn horizon(&self) -> Option<f64> {
        self.stream.horizon()
    }
}
