//! Streaming synthesis: timed phones in, one at a time (from a recogniser, a TTS engine's phone
//! events or an alignment), frames out as soon as a bounded look-ahead allows (issue 15).
//!
//! # What is decided when
//!
//! A [`Stream`] holds the phones pushed so far; `H` is the end of the newest. Frame `n` (sampled
//! at `start + (n + ½)/fps`, the offline timeline) is emitted once `time(n) ≤ H − lookahead`,
//! and [`Stream::finish`] emits the rest. Everything a frame needs beyond `H` is taken *as if the
//! utterance ended at `H`* — exactly the end handling of offline synthesis:
//!
//! * **Selection** is fixed-lag decoding of the paper's lattice ([`triseme_selection::FixedLag`]):
//!   slot `i` (phone `i`'s triphone) enters the forward recursion once phone `i + 1` is known;
//!   the newest phone's slot takes part provisionally with `SIL` as its right context. When a
//!   frame is emitted, the units it uses — the ranked lists of its phone and of the next (the
//!   24 averaged units, [`crate::SynthOptions::average`]) — are decided by backtracking from the
//!   best node of the newest slot, and frozen: a later, better-informed backtrack never changes
//!   what was emitted. So the decision for slot `i` is final once the frames of phone `i − 1`
//!   are out, i.e. a look-ahead after phone `i`'s start.
//! * **Time warping** is the offline [`triseme_animation::Composition`] over the phones still
//!   held, evaluated frame by frame with the offline arithmetic; the newest phone, whose
//!   successor is not known yet, has only its own centre part (the offline rule for a last
//!   phone).
//! * **The target trajectory** (hybrid synthesis): the default predictor mixes input windows
//!   of 15, 21 and 31 frames (two MLPs each); a window of `w` frames sees `w / 2` frames of
//!   labels on each side and its 5-frame output windows reach 2 more (±17 frames, 680 ms at
//!   25 fps, for the widest). With a bounded look-ahead the stream predicts with the members
//!   whose right context the look-ahead covers, else the narrowest ones
//!   ([`triseme_window::WindowModel::narrowed`]: at 150–300 ms, the two 15-frame MLPs); without
//!   a bound, with all of them, as offline. That context is
//!   more than the look-ahead. Labels beyond `H` are the predictor's own edge padding, i.e.
//!   the newest phone continued (it is called on the labels up to `H`, as offline synthesis
//!   calls it on a whole utterance); on the left it keeps the used predictor's margin of real labels,
//!   enough to be exact there. `docs/live.md` measures what the missing right context costs.
//! * **The low-pass**: with a bounded look-ahead, the short-lag filter
//!   [`triseme_animation::ShortLagLowPass`] (the offline Butterworth sections forward,
//!   causally, and backward over the frames computed so far, at most [`MAX_FILTER_LAG`]); then
//!   gain, detail (its 5-frame mean reads the two frames after, as computed so far) and the
//!   bilabial closure, as offline.
//!
//! **Offline synthesis is the limit case.** With `lookahead: None` nothing is emitted before
//! [`Stream::finish`], which then runs the same code on the whole utterance, with the offline
//! zero-phase filter: the frames equal [`crate::Synthesizer::synthesize`]'s coefficients
//! (tested, bit for bit, on the GRID fixture). The one condition: the offline average cycles
//! the ranks over the longest list of the utterance, the stream over the longest list of the
//! phones it holds — the same whenever some slot has [`crate::SynthOptions::average`] units,
//! which every real model gives (each slot ranks all its candidates).
//!
//! **Memory** with a bounded look-ahead is bounded by the phones in the look-ahead window plus
//! the predictor's left context and two phones: decided phones, their candidate lists and their
//! lattice state are dropped (tested on a synthetic stream of 20 000 phones). A stream refuses
//! more than [`MAX_HELD_PHONES`] undecided phones (phones far shorter than a frame, or an
//! unbounded look-ahead on an endless input) with an error rather than grow without bound.
//!
//! Not supported in a stream (refused with an error naming the option): expressions, and the
//! target-guided lattice (`GuideOptions::guided = true`, not the default).

use std::collections::VecDeque;

use triseme_animation::{CascadeState, FaceLayout, LowPass, ShortLagLowPass, Timeline};
use triseme_core::{Alignment, LandmarkSeq, Matrix, PhoneSegment, Phoneme, Triphone};
use triseme_selection::{Candidate, FixedLag, Selector, Unit};

use crate::guided::GuideOptions;
use crate::synth::{SynthOptions, Synthesizer};
use crate::{Error, Model};

/// The default look-ahead (seconds): a frame is emitted once the phones reach this far past it.
pub const DEFAULT_LOOKAHEAD: f64 = 0.15;

/// The longest backward pass of the short-lag low-pass (frames).
pub const MAX_FILTER_LAG: usize = 16;

/// The most frames a deadline may emit past the newest phone's end (a guard against a clock
/// far ahead of the phones: 10 s at 25 fps).
pub const MAX_FRAMES_AHEAD: usize = 250;

/// The most phones a stream holds undecided before it refuses more.
pub const MAX_HELD_PHONES: usize = 4096;

/// One emitted frame.
#[derive(Debug, Clone, PartialEq)]
pub struct StreamFrame {
    /// Its index on the offline timeline.
    pub index: usize,
    /// Its sample time (seconds, the phones' clock).
    pub time: f64,
    /// Its face-PCA coefficients (the `.glb` morph-target weights).
    pub coefficients: Vec<f64>,
}

/// One phone the stream holds, with what has been decided for its slot.
#[derive(Clone)]
struct Held {
    seg: PhoneSegment,
    /// The slot's candidate list as the lattice searches it (once the slot is complete).
    list: Option<Vec<Candidate>>,
    /// The frozen ranked units (first = the chosen one).
    ranked: Option<Vec<Unit>>,
    /// The chosen unit, frozen when the lattice forgets the slot before it was ranked.
    chosen: Option<Unit>,
}

/// A streaming synthesis (see the module docs). A clone is an independent copy of its state:
/// [`crate::live::LiveStream::guess`] pushes guessed phones into one and throws it away.
#[derive(Clone)]
pub struct Stream<'s> {
    synth: &'s Synthesizer<'s>,
    model: &'s Model,
    selector: Selector<'s>,
    /// The target predictor: with a bounded look-ahead, the members of a mixed-window ensemble
    /// whose right context the look-ahead covers, else its narrowest ones
    /// ([`triseme_window::WindowModel::narrowed`]); all of it without a bound.
    window: Option<std::borrow::Cow<'s, triseme_window::WindowModel>>,
    closed: &'s [(Phoneme, Vec<f64>)],
    options: SynthOptions,
    guide: Option<GuideOptions>,
    average: usize,
    lookahead: Option<f64>,
    /// The input clock ([`Stream::advance`]) and the deadline behind it.
    clock: Option<f64>,
    deadline: Option<f64>,
    filter: Option<(LowPass, ShortLagLowPass)>,
    lag: FixedLag<'s>,
    held: VecDeque<Held>,
    /// Global index of `held[0]`.
    first: usize,
    start: Option<f64>,
    finished: bool,
    next_frame: usize,
    /// Forward low-pass state per coefficient after the emitted frames (bounded look-ahead).
    forward: Vec<CascadeState>,
    /// The last two emitted frames after low-pass and gain (the detail's left context).
    past: VecDeque<Vec<f64>>,
}

impl std::fmt::Debug for Stream<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Stream")
            .field("lookahead", &self.lookahead)
            .field("held_phones", &self.held.len())
            .field("next_frame", &self.next_frame)
            .finish_non_exhaustive()
    }
}

fn refuse(what: String) -> Error {
    Error::Insufficient(format!("streaming synthesis: {what}"))
}

impl<'s> Stream<'s> {
    /// A stream synthesising like `synth` with `options` (frame rate, cut-off, method), emitting
    /// each frame once the phones reach `lookahead` seconds past it (`None`: only at
    /// [`Stream::finish`], which gives the offline frames).
    pub fn new(
        synth: &'s Synthesizer<'s>,
        options: &SynthOptions,
        lookahead: Option<f64>,
    ) -> Result<Stream<'s>, Error> {
        if let Some(la) = lookahead
            && !(la.is_finite() && la >= 0.0)
        {
            return Err(refuse(format!("look-ahead {la} s must be finite and >= 0")));
        }
        triseme_animation::Timeline::new(0.0, options.fps, 1)?;
        if !options.expressions.is_empty() {
            return Err(refuse(
                "expressions are not applied to a stream; add them offline (`triseme synth --expression`)"
                    .into(),
            ));
        }
        if let Some(g) = &options.guide {
            g.validate()?;
            if g.guided {
                return Err(refuse(
                    "the target-guided lattice (guided = true) needs the whole utterance; use the default hybrid synthesis".into(),
                ));
            }
        }
        let (model, selector, window, closed) = synth.stream_parts()?;
        if options.guide.is_some() && window.is_none() {
            // The offline synthesis's message says what to do.
            let one = Alignment::new(vec![PhoneSegment { phoneme: Phoneme::SIL, start: 0.0, end: 1.0 }])
                .expect("a valid alignment");
            synth.synthesize(&one, options)?;
        }
        let filter = match options.cutoff_hz {
            Some(cutoff_hz) => {
                let lp = LowPass { cutoff_hz, ..LowPass::default() };
                let short = ShortLagLowPass::new(&lp, options.fps)?;
                Some((lp, short))
            }
            None => None,
        };
        let average = options.guide.map_or(options.average, |g| g.average).max(1);
        let search = *selector.options();
        let window = window.map(|w| {
            let narrowed = lookahead.and_then(|la| {
                let model_fps = model.db.utterances().first().map_or(options.fps, |u| u.fps());
                // Right context of an input window `w`: w / 2 + the output window's half.
                let ahead = (la * model_fps).floor() as usize;
                w.narrowed(2 * ahead.saturating_sub(crate::window::OUTPUT_FRAMES / 2) + 1)
            });
            narrowed.map_or(std::borrow::Cow::Borrowed(w), std::borrow::Cow::Owned)
        });
        Ok(Stream {
            synth,
            model,
            selector,
            window,
            closed,
            options: options.clone(),
            guide: options.guide,
            average,
            lookahead,
            clock: None,
            deadline: None,
            filter,
            lag: FixedLag::new(&search.search),
            held: VecDeque::new(),
            first: 0,
            start: None,
            finished: false,
            next_frame: 0,
            forward: Vec::new(),
            past: VecDeque::new(),
        })
    }

    /// Bounds the latency with a deadline: once the input clock ([`Stream::advance`]) is
    /// `deadline` seconds past a frame, the frame is emitted even if the phones do not reach
    /// the look-ahead past it yet (a phone still in progress, a recogniser's delay): it is then
    /// computed from what is known, the time past the newest phone holding that phone's end.
    /// `None` (the default) waits for the phones.
    pub fn with_deadline(mut self, deadline: Option<f64>) -> Result<Stream<'s>, Error> {
        if let Some(d) = deadline
            && !(d.is_finite() && d >= 0.0)
        {
            return Err(refuse(format!("deadline {d} s must be finite and >= 0")));
        }
        self.deadline = deadline;
        Ok(self)
    }

    /// Puts the timeline's start (frame `n` at `start + (n + ½)/fps`) at `start` instead of the
    /// first phone's start: a live input's clock starts with its audio. A first phone that
    /// starts later gets a `SIL` phone before it; with a deadline, frames the clock passes before
    /// any phone is known are the mean face.
    pub fn with_start(mut self, start: f64) -> Result<Stream<'s>, Error> {
        if !(start.is_finite() && start >= 0.0 && self.held.is_empty()) {
            return Err(refuse(format!(
                "start {start} s must be finite, >= 0 and set before the first phone"
            )));
        }
        self.start = Some(start);
        Ok(self)
    }

    /// Tells the stream that the input (the audio) has reached `clock` seconds, and returns the
    /// frames the deadline ([`Stream::with_deadline`]) makes final. A clock going backwards is
    /// ignored.
    pub fn advance(&mut self, clock: f64) -> Result<Vec<StreamFrame>, Error> {
        if !clock.is_finite() {
            return Err(refuse(format!("clock {clock} s must be finite")));
        }
        if self.clock.is_none_or(|c| clock > c) {
            self.clock = Some(clock);
        }
        if self.finished || self.deadline.is_none() {
            return Ok(Vec::new());
        }
        self.emit()
    }

    /// Phones held now (undecided ones and the context kept for them).
    pub fn held_phones(&self) -> usize {
        self.held.len()
    }

    /// Lattice slots whose state is held now.
    pub fn held_slots(&self) -> usize {
        self.lag.held()
    }

    /// Frames emitted so far.
    pub fn emitted(&self) -> usize {
        self.next_frame
    }

    /// The end of the newest phone (the input horizon), if any.
    pub fn horizon(&self) -> Option<f64> {
        self.held.back().map(|h| h.seg.end)
    }

    fn phone(&self, i: usize) -> &Held {
        &self.held[i - self.first]
    }

    fn total_phones(&self) -> usize {
        self.first + self.held.len()
    }

    /// Adds the next phone, `[start, end)` in seconds on the stream's clock, and returns the
    /// frames that became final. Its start must be the previous phone's end (within 1 µs); a
    /// later start inserts a `SIL` phone over the gap (as `Alignment::with_gaps_as_silence`
    /// does), an earlier one is an error, as is an empty or non-finite span.
    pub fn push(&mut self, phoneme: Phoneme, start: f64, end: f64) -> Result<Vec<StreamFrame>, Error> {
        if self.finished {
            return Err(refuse("a phone was pushed after finish()".into()));
        }
        if !(start.is_finite() && end.is_finite() && start >= 0.0) {
            return Err(refuse(format!("phone {phoneme} [{start}, {end}): times must be finite and >= 0")));
        }
        let tol = triseme_core::BOUNDARY_TOLERANCE;
        let mut start = start;
        if self.held.is_empty()
            && let Some(s0) = self.start
        {
            if start < s0 - tol {
                return Err(refuse(format!(
                    "phone {phoneme} starts at {start} s, before the stream's start {s0} s"
                )));
            }
            if start > s0 + tol {
                self.add(PhoneSegment { phoneme: Phoneme::SIL, start: s0, end: start })?;
            } else {
                start = s0;
            }
        }
        if let Some(prev) = self.held.back().map(|h| h.seg) {
            let delta = start - prev.end;
            if delta < -tol {
                return Err(refuse(format!(
                    "phone {phoneme} starts at {start} s, before the previous phone ({}) ends at {} s",
                    prev.phoneme, prev.end
                )));
            }
            if delta > tol {
                self.add(PhoneSegment { phoneme: Phoneme::SIL, start: prev.end, end: start })?;
            } else {
                start = prev.end;
            }
        }
        if end - start <= tol {
            return Err(refuse(format!("phone {phoneme} [{start}, {end}) is empty (end must follow start)")));
        }
        self.add(PhoneSegment { phoneme, start, end })?;
        self.emit()
    }

    fn add(&mut self, seg: PhoneSegment) -> Result<(), Error> {
        if self.held.len() >= MAX_HELD_PHONES {
            return Err(refuse(format!(
                "{MAX_HELD_PHONES} phones are waiting for a decision (phones much shorter than a frame, or an \
                 unbounded look-ahead on an endless input); use a bounded look-ahead or finish the utterance"
            )));
        }
        self.start.get_or_insert(seg.start);
        self.held.push_back(Held { seg, list: None, ranked: None, chosen: None });
        let n = self.total_phones();
        if n >= 2 {
            self.complete_slot(n - 2, Some(seg.phoneme))?;
        }
        Ok(())
    }

    /// The target triphone of slot `i` with right context `next` (`None`: as if it were last).
    fn target(&self, i: usize, next: Option<Phoneme>) -> Triphone {
        let prev = if i == 0 { Phoneme::SIL } else { self.phone(i - 1).seg.phoneme };
        Triphone { prev, centre: self.phone(i).seg.phoneme, next: next.unwrap_or(Phoneme::SIL) }
    }

    fn complete_slot(&mut self, i: usize, next: Option<Phoneme>) -> Result<(), Error> {
        let target = self.target(i, next);
        let list = self.selector.slot_candidates(&target)?;
        self.lag.push(self.selector.nodes(&list))?;
        self.held[i - self.first].list = Some(list);
        Ok(())
    }

    /// Ends the utterance: the newest phone gets `SIL` as its right context and every remaining
    /// frame is emitted. An empty stream is an error.
    pub fn finish(&mut self) -> Result<Vec<StreamFrame>, Error> {
        if self.finished {
            return Ok(Vec::new());
        }
        let n = self.total_phones();
        if n == 0 {
            return Err(refuse("no phones were pushed, so there is nothing to synthesise".into()));
        }
        self.complete_slot(n - 1, None)?;
        self.finished = true;
        self.emit()
    }

    fn timeline_time(&self, n: usize) -> f64 {
        // Timeline::time's expression, so frame times agree with offline synthesis bit for bit.
        self.start.unwrap_or(0.0) + (n as f64 + 0.5) / self.options.fps
    }

    /// The phone (global index) whose frames contain time `t`, by the rule of
    /// `Composition::render`: the first held phone from `from` on that ends after `t`, else the last.
    fn phone_at(&self, from: usize, t: f64) -> usize {
        let last = self.total_phones() - 1;
        let mut i = from.max(self.first);
        while i < last && self.phone(i).seg.end <= t {
            i += 1;
        }
        i
    }

    fn emit(&mut self) -> Result<Vec<StreamFrame>, Error> {
        if let (Some(_), None, Some(clock), Some(d), true) =
            (self.start, self.horizon(), self.clock, self.deadline, self.lookahead.is_some())
        {
            return self.emit_before_phones(clock - d);
        }
        let (Some(start), Some(h)) = (self.start, self.horizon()) else { return Ok(Vec::new()) };
        let fps = self.options.fps;
        let p = Timeline::covering(start, h, fps)?.frames();
        let e0 = self.next_frame;
        let e1 = if self.finished {
            p
        } else {
            let Some(la) = self.lookahead else { return Ok(Vec::new()) };
            let limit = h - la;
            let mut e = e0;
            while e < p && self.timeline_time(e) <= limit {
                e += 1;
            }
            // The deadline: frames the clock has passed by `deadline`, known phones or not.
            if let (Some(clock), Some(d)) = (self.clock, self.deadline) {
                while e < MAX_FRAMES_AHEAD + p && self.timeline_time(e) <= clock - d {
                    e += 1;
                }
            }
            e
        };
        if e1 <= e0 {
            return Ok(Vec::new());
        }
        let bounded = self.lookahead.is_some();
        // The frames computed: the emitted ones and, with a bounded look-ahead, what the
        // short-lag filter and the detail read after them (frames past the newest phone, forced
        // by the deadline, hold its end).
        let xe = if bounded { p.min(e1 + 2 + MAX_FILTER_LAG).max(e1) } else { p };
        let pre = self.pre_filter(e0, xe, h)?;
        let out = if bounded { self.post_bounded(&pre.x, e0, e1, xe)? } else { self.post_offline(pre.x)? };
        // Freeze the units of the emitted frames' phones and of their successors, once their
        // slots are complete (a provisional slot's units were ranked for a guessed context).
        let complete = self.lag.len();
        for &i in &pre.phone_of[..e1 - e0] {
            for j in [i, i + 1] {
                if j < complete && self.phone(j).ranked.is_none() {
                    self.held[j - self.first].ranked = Some(pre.ranked[j - pre.first].clone());
                }
            }
        }
        self.next_frame = e1;
        let frames = self.numbered(e0, out);
        if bounded {
            self.forget()?;
        }
        Ok(frames)
    }

    /// Changes the look-ahead of emission (a speculative copy emits earlier than the stream it
    /// was cloned from; the target predictor's members stay those chosen at construction).
    pub(crate) fn set_lookahead(&mut self, lookahead: f64) {
        if self.lookahead.is_some() {
            self.lookahead = Some(lookahead);
        }
    }

    /// Frames up to `limit` before any phone is known: the mean face (zero coefficients).
    fn emit_before_phones(&mut self, limit: f64) -> Result<Vec<StreamFrame>, Error> {
        let e0 = self.next_frame;
        let mut e1 = e0;
        while e1 < e0 + MAX_FRAMES_AHEAD && self.timeline_time(e1) <= limit {
            e1 += 1;
        }
        if e1 == e0 {
            return Ok(Vec::new());
        }
        let x = Matrix::zeros(e1 - e0, self.model.db.dim());
        let out = self.post_bounded(&x, e0, e1, e1)?;
        self.next_frame = e1;
        Ok(self.numbered(e0, out))
    }

    /// `out`'s rows as the stream's frames `e0`, `e0 + 1`, … with their times.
    fn numbered(&self, e0: usize, out: Vec<Vec<f64>>) -> Vec<StreamFrame> {
        out.into_iter()
            .enumerate()
            .map(|(o, coefficients)| StreamFrame {
                index: e0 + o,
                time: self.timeline_time(e0 + o),
                coefficients,
            })
            .collect()
    }

    /// Drops phones and lattice state no later frame needs.
    fn forget(&mut self) -> Result<(), Error> {
        let t = self.timeline_time(self.next_frame);
        let keep_phone = self.phone_at(self.first, t).saturating_sub(2);
        let margin = self
            .window
            .as_deref()
            .map_or(0, |w| w.spec().input_frames / 2 + crate::window::OUTPUT_FRAMES / 2)
            + 2;
        let label_time = t - (margin as f64) / self.model_fps() - 1.0 / self.options.fps;
        let mut keep = keep_phone;
        while keep > self.first && self.phone(keep - 1).seg.end > label_time {
            keep -= 1;
        }
        // The lattice keeps the slots from the first unfrozen one's predecessor on; a slot it
        // forgets unranked gets its chosen unit frozen (its successor's ranking reads it).
        let mut unfrozen = self.first;
        while unfrozen < self.total_phones() && self.phone(unfrozen).ranked.is_some() {
            unfrozen += 1;
        }
        let lag_keep = unfrozen.saturating_sub(1).min(keep).min(self.lag.len().saturating_sub(1));
        if lag_keep > self.lag.first_held() {
            let chosen = self.decide()?;
            for s in self.lag.first_held()..lag_keep {
                let unit = chosen[s - self.first];
                let h = &mut self.held[s - self.first];
                if h.ranked.is_none() {
                    h.chosen = Some(unit);
                }
            }
            self.lag.forget_before(lag_keep);
        }
        let drop_to = keep.min(self.lag.first_held());
        while self.first < drop_to && self.held.len() > 1 {
            self.held.pop_front();
            self.first += 1;
        }
        Ok(())
    }

    fn model_fps(&self) -> f64 {
        self.model.db.utterances().first().map_or(self.options.fps, |u| u.fps())
    }

    /// The chosen unit of every held phone (from `self.first`): the frozen one, else the
    /// current backtrack's (the newest phone's slot provisional, with `SIL` after it, until its
    /// successor or the end is known).
    fn decide(&mut self) -> Result<Vec<Unit>, Error> {
        let n = self.total_phones();
        let (choice, provisional) = if self.lag.len() < n {
            let list = self.selector.slot_candidates(&self.target(n - 1, None))?;
            let nodes = self.selector.nodes(&list);
            (self.lag.backtrack(Some(&nodes))?, Some(list))
        } else {
            (self.lag.backtrack(None)?, None)
        };
        let fh = self.lag.first_held();
        let mut out = Vec::with_capacity(self.held.len());
        for i in self.first..n {
            let h = self.phone(i);
            let unit = match (&h.ranked, h.chosen) {
                (Some(r), _) => r[0],
                (None, Some(c)) => c,
                (None, None) => {
                    let c = choice[i - fh];
                    let list = h.list.as_ref().or(provisional.as_ref()).expect("a candidate list");
                    list[c].unit
                }
            };
            out.push(unit);
        }
        Ok(out)
    }

    /// Slot `j`'s ranked units given every held phone's chosen one.
    fn rank(&self, j: usize, chosen: &[Unit]) -> Result<Vec<Unit>, Error> {
        let n = self.total_phones();
        let unit = chosen[j - self.first];
        if self.average <= 1 {
            return Ok(vec![unit]);
        }
        let next_phone = (j + 1 < n).then(|| self.phone(j + 1).seg.phoneme);
        let target = self.target(j, next_phone);
        let prev = (j > 0).then(|| chosen[j - 1 - self.first]);
        let next = (j + 1 < n).then(|| chosen[j + 1 - self.first]);
        self.synth.rank_slot(&self.selector, &target, unit, prev, next, self.average)
    }

    /// The composed, averaged and (hybrid) target-blended coefficients of frames `e0..xe`, as
    /// if the utterance ended at `h`.
    fn pre_filter(&mut self, e0: usize, xe: usize, h: f64) -> Result<PreFilter, Error> {
        let db = &self.model.db;
        let dim = db.dim();
        let n = self.total_phones();
        let chosen = self.decide()?;
        let pa = self.phone_at(self.first, self.timeline_time(e0));
        let mut ranked = Vec::with_capacity(n - pa);
        for j in pa..n {
            ranked.push(match &self.phone(j).ranked {
                Some(r) => r.clone(),
                None => self.rank(j, &chosen)?,
            });
        }
        let ranks = ranked.iter().map(Vec::len).max().unwrap_or(1).max(1);
        let segments: Vec<PhoneSegment> = (pa..n).map(|j| self.phone(j).seg).collect();
        let spans: Vec<(f64, f64)> = segments.iter().map(|s| (s.start, s.end)).collect();
        let sub = Alignment::new(segments)
            .map_err(|e| refuse(format!("the phones held do not form an alignment: {e}")))?;
        let rows = xe - e0;
        let mut x = Matrix::zeros(rows, dim);
        let mut phone_of = vec![0usize; rows];
        for rank in 0..ranks {
            let units: Vec<Unit> = ranked.iter().map(|r| r[rank % r.len()]).collect();
            crate::synth::with_composition(db, &sub, &units, |composition| {
                let last = spans.len() - 1;
                let mut i = 0;
                for (f, phone) in phone_of.iter_mut().enumerate() {
                    let t = self.timeline_time(e0 + f);
                    while i < last && spans[i].1 <= t {
                        i += 1;
                    }
                    let value =
                        composition.eval_phone(i, triseme_animation::normalise(t, spans[i].0, spans[i].1));
                    if let Some((column, v)) = value.iter().enumerate().find(|(_, v)| !v.is_finite()) {
                        return Err(triseme_animation::AnimationError::NonFiniteComposed {
                            frame: e0 + f,
                            phone: pa + i,
                            next: pa + (i + 1).min(last),
                            column,
                            value: *v,
                        }
                        .into());
                    }
                    *phone = pa + i;
                    let row = x.row_mut(f);
                    if rank == 0 {
                        row.copy_from_slice(&value);
                    } else {
                        row.iter_mut().zip(&value).for_each(|(a, b)| *a += b);
                    }
                }
                Ok(())
            })?;
        }
        x.as_mut_slice().iter_mut().for_each(|v| *v /= ranks as f64);
        if let (Some(guide), Some(window)) = (&self.guide, self.window.as_deref()) {
            let target = self.target_rows(window, e0, xe, h)?;
            let a = guide.blend;
            x.as_mut_slice().iter_mut().zip(target.as_slice()).for_each(|(o, t)| *o = a * *o + (1.0 - a) * t);
        }
        Ok(PreFilter { x, phone_of, ranked, first: pa })
    }

    /// The window predictor's trajectory at frames `e0..xe` (see `crate::window::predict`),
    /// from the labels of the held phones up to `h`.
    fn target_rows(
        &self,
        window: &triseme_window::WindowModel,
        e0: usize,
        xe: usize,
        h: f64,
    ) -> Result<Matrix, Error> {
        let k = window.spec().dim;
        let (start, fps, model_fps) = (self.start.unwrap_or(0.0), self.options.fps, self.model_fps());
        let native = (((h - start) * model_fps).ceil() as usize).max(1);
        let pos = |n: usize| ((n as f64 + 0.5) / fps * model_fps - 0.5).clamp(0.0, (native - 1) as f64);
        let margin = window.spec().input_frames / 2 + crate::window::OUTPUT_FRAMES / 2;
        let lo = (pos(e0).floor() as usize).saturating_sub(margin);
        let labels: Vec<u16> = {
            let sil = crate::window::label_of(Phoneme::SIL);
            let mut j = self.first;
            let n = self.total_phones();
            (lo..native)
                .map(|m| {
                    let t = start + (m as f64 + 0.5) / model_fps;
                    while j < n && self.phone(j).seg.end <= t {
                        j += 1;
                    }
                    match (j < n).then(|| self.phone(j).seg) {
                        Some(s) if s.start <= t => crate::window::label_of(s.phoneme),
                        _ => sil,
                    }
                })
                .collect()
        };
        let pred = window.predict(&labels)?;
        let mut out = Matrix::zeros(xe - e0, k);
        for n in e0..xe {
            let x = pos(n);
            let (m, w) = (x.floor() as usize, x - x.floor());
            let m1 = (m + 1).min(native - 1);
            let (m, m1) = (m - lo, m1 - lo);
            for (j, o) in out.row_mut(n - e0).iter_mut().enumerate() {
                *o = (1.0 - w) * f64::from(pred[m * k + j]) + w * f64::from(pred[m1 * k + j]);
            }
        }
        Ok(out)
    }

    /// Unbounded look-ahead, at the end: the offline filter, gain, detail and closure over the
    /// whole utterance.
    fn post_offline(&self, mut x: Matrix) -> Result<Vec<Vec<f64>>, Error> {
        if let Some((lp, _)) = &self.filter {
            lp.apply(&mut x, self.options.fps)?;
        }
        if let Some(guide) = &self.guide {
            if guide.gain != 1.0 {
                x.as_mut_slice().iter_mut().for_each(|v| *v *= guide.gain);
            }
            crate::guided::add_detail(&mut x, guide.detail);
            let segments: Vec<PhoneSegment> = self.held.iter().map(|h| h.seg).collect();
            let all = Alignment::new(segments)
                .map_err(|e| refuse(format!("the phones do not form an alignment: {e}")))?;
            crate::guided::apply_closure(
                &mut x,
                &all,
                self.closed,
                self.start.unwrap_or(0.0),
                self.options.fps,
                guide.closure,
            );
        }
        Ok(x.iter_rows().map(<[f64]>::to_vec).collect())
    }

    /// Bounded look-ahead: the short-lag filter, gain, detail and closure of frames `e0..e1`
    /// (`x` holds `e0..xe`).
    fn post_bounded(&mut self, x: &Matrix, e0: usize, e1: usize, xe: usize) -> Result<Vec<Vec<f64>>, Error> {
        let k = x.cols();
        let zend = (e1 + 2).min(xe);
        let mut z: Vec<Vec<f64>> = (e0..zend).map(|n| x.row(n - e0).to_vec()).collect();
        if let Some((_, short)) = &self.filter {
            if self.forward.is_empty() {
                self.forward = (0..k).map(|j| short.start(x.row(0)[j])).collect();
            }
            let mut y = vec![0.0; xe - e0];
            for j in 0..k {
                let mut state = self.forward[j].clone();
                for (m, v) in y.iter_mut().enumerate() {
                    *v = short.step(&mut state, x.row(m)[j]);
                    if m + 1 == e1 - e0 {
                        // The state after the emitted frames carries on to the next call.
                        self.forward[j] = state.clone();
                    }
                }
                for (m, row) in z.iter_mut().enumerate() {
                    let end = (m + MAX_FILTER_LAG + 1).min(y.len());
                    row[j] = short.backward(&y[m..end]);
                }
            }
            if let Some((f, v)) = z.iter().flatten().enumerate().find(|(_, v)| !v.is_finite()) {
                return Err(triseme_animation::AnimationError::NonFinite {
                    what: "low-pass output",
                    frame: e0 + f / k,
                    column: f % k,
                    value: *v,
                }
                .into());
            }
        }
        let Some(guide) = self.guide else {
            z.truncate(e1 - e0);
            return Ok(z);
        };
        if guide.gain != 1.0 {
            z.iter_mut().flatten().for_each(|v| *v *= guide.gain);
        }
        let src = |m: usize| -> &[f64] {
            if m >= e0 {
                &z[m - e0]
            } else {
                let back = e0 - m;
                &self.past[self.past.len() - back]
            }
        };
        let mut out = Vec::with_capacity(e1 - e0);
        let avail = zend - 1;
        for n in e0..e1 {
            let mut row = src(n).to_vec();
            if guide.detail != 0.0 {
                let a = n.saturating_sub(2).max(e0.saturating_sub(self.past.len()));
                let b = (n + 2).min(avail);
                for (j, o) in row.iter_mut().enumerate() {
                    let mean = (a..=b).map(|m| src(m)[j]).sum::<f64>() / (b - a + 1) as f64;
                    *o += guide.detail * (src(n)[j] - mean);
                }
            }
            let t = self.timeline_time(n);
            if guide.closure != 0.0
                && let Some(seg) = self.held.iter().map(|h| h.seg).find(|s| s.start <= t && t < s.end)
                && let Some((_, shape)) = self.closed.iter().find(|(p, _)| *p == seg.phoneme)
            {
                let u = (t - seg.start) / (seg.end - seg.start);
                let w = guide.closure * 0.5 * (1.0 - (2.0 * std::f64::consts::PI * u).cos());
                row.iter_mut().zip(shape).for_each(|(o, s)| *o += w * (s - *o));
            }
            out.push(row);
        }
        for n in e0..e1 {
            self.past.push_back(z[n - e0].clone());
            if self.past.len() > 2 {
                self.past.pop_front();
            }
        }
        Ok(out)
    }
}

struct PreFilter {
    x: Matrix,
    /// The phone (global index) of each computed frame.
    phone_of: Vec<usize>,
    /// The ranked units of phones `first..` used.
    ranked: Vec<Vec<Unit>>,
    first: usize,
}

/// The full-face landmarks (in the model's aligned frame) of streamed coefficients (`T × k`).
pub fn landmarks(model: &Model, coefficients: &Matrix) -> Result<LandmarkSeq, Error> {
    let mean_face: Vec<f32> = model.mean_face.iter().map(|&v| v as f32).collect();
    let face = FaceLayout { mean_face: &mean_face, region: &model.face_region };
    Ok(triseme_animation::reconstruct(coefficients, &model.face_pca, &face)?)
}

/// A WAV file as the 16 kHz mono 16-bit samples a live stream reads (any rate, depth and
/// channel count, resampled and mixed down by the aligner's reader).
pub fn read_wav_pcm16(path: &std::path::Path) -> Result<Vec<i16>, Error> {
    let clip = triseme_align::read_wav(path)?;
    Ok(clip
        .samples
        .iter()
        .map(|&s| (f64::from(s) * 32767.0).round().clamp(-32768.0, 32767.0) as i16)
        .collect())
}

/// Pronunciations from the bundled CMU dictionary, every variant (the recogniser picks one).
#[cfg(feature = "pocketsphinx")]
struct Cmudict;

#[cfg(feature = "pocketsphinx")]
impl triseme_align::Pronouncer for Cmudict {
    fn pronunciations(&self, word: &str) -> Vec<Vec<Phoneme>> {
        match crate::text::dictionary().lookup(word) {
            Some(p) => p.iter().map(|v| v.iter().map(|ph| ph.phoneme).collect()).collect(),
            None => Vec::new(),
        }
    }
}

/// The streaming recogniser's settings and the length of its cepstral mean (feature
/// `pocketsphinx`).
#[cfg(feature = "pocketsphinx")]
pub use triseme_align::{CEPSTRA, StreamOptions as RecognizerOptions};

/// The PocketSphinx streaming recogniser as a phone source for a [`Stream`]: 16 kHz mono
/// 16-bit PCM in, final timed phones out (with a transcript: incremental forced alignment;
/// without: phone decoding).
#[cfg(feature = "pocketsphinx")]
pub struct Recognizer {
    inner: triseme_align::RecognizerStream,
}

#[cfg(feature = "pocketsphinx")]
impl Recognizer {
    /// A recogniser with Debian's US English model, `lag_frames` 10 ms frames of look-ahead.
    pub fn new(transcript: Option<&str>, lag_frames: u32) -> Result<Recognizer, Error> {
        let options = triseme_align::StreamOptions { lag_frames, ..triseme_align::StreamOptions::default() };
        let inner = match transcript {
            Some(t) => triseme_align::RecognizerStream::with_transcript(&Cmudict, t, &options)?,
            None => triseme_align::RecognizerStream::phones(&options)?,
        };
        Ok(Recognizer { inner })
    }

    /// [`Recognizer::new`] with all the recogniser's settings (the model and language model
    /// paths of `options` included).
    pub fn with_options(
        transcript: Option<&str>,
        options: &triseme_align::StreamOptions,
    ) -> Result<Recognizer, Error> {
        let inner = match transcript {
            Some(t) => triseme_align::RecognizerStream::with_transcript(&Cmudict, t, options)?,
            None => triseme_align::RecognizerStream::phones(options)?,
        };
        Ok(Recognizer { inner })
    }

    /// The recogniser's guess after the final phones, up to [`Recognizer::heard`]
    /// ([`triseme_align::RecognizerStream::tail`]), for [`crate::live::LiveStream::guess`].
    pub fn tail(&self) -> Vec<PhoneSegment> {
        self.inner.tail().into_iter().map(|p| p.segment).collect()
    }

    /// The decoder's running cepstral mean after [`Recognizer::finish`]
    /// ([`triseme_align::RecognizerStream::cepstral_mean`]): the start for the next
    /// recogniser on the same microphone ([`triseme_align::StreamOptions::cepstral_mean`]).
    pub fn cepstral_mean(&self) -> Option<Vec<f64>> {
        self.inner.cepstral_mean()
    }

    /// How far the search has got (seconds).
    pub fn heard(&self) -> f64 {
        self.inner.heard_seconds()
    }

    /// The transcript's phones expected after the tail (empty without a transcript).
    pub fn expected(&self) -> Vec<Phoneme> {
        self.inner.expected()
    }

    /// Feeds samples; returns the phones that became final.
    pub fn push(&mut self, pcm: &[i16]) -> Result<Vec<PhoneSegment>, Error> {
        Ok(self.inner.push(pcm)?.into_iter().map(|p| p.segment).collect())
    }

    /// Ends the audio; returns the remaining phones.
    pub fn finish(&mut self) -> Result<Vec<PhoneSegment>, Error> {
        Ok(self.inner.finish()?.into_iter().map(|p| p.segment).collect())
    }
}

/// The coefficients (`frames × k`) of `phones` streamed phone by phone with `lookahead`, on the
/// timeline `phones.start() + (n + ½)/fps`: the last frame held (or the extra ones dropped)
/// when the phones end elsewhere than `frames` says. For evaluation (`triseme::eval::Method`).
pub fn stream_coefficients(
    synth: &Synthesizer<'_>,
    options: &SynthOptions,
    lookahead: Option<f64>,
    phones: &[PhoneSegment],
    frames: usize,
) -> Result<Matrix, Error> {
    let mut s = Stream::new(synth, options, lookahead)?;
    let mut rows: Vec<Vec<f64>> = Vec::new();
    for p in phones {
        rows.extend(s.push(p.phoneme, p.start, p.end)?.into_iter().map(|f| f.coefficients));
    }
    rows.extend(s.finish()?.into_iter().map(|f| f.coefficients));
    let k = rows.first().map_or(0, Vec::len);
    let mut out = Matrix::zeros(frames, k);
    for n in 0..frames {
        if let Some(r) = rows.get(n.min(rows.len().saturating_sub(1))) {
            out.row_mut(n).copy_from_slice(r);
        }
    }
    Ok(out)
}
