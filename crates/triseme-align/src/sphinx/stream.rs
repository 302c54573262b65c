//! Streaming recognition: 16 kHz 16-bit mono PCM pushed in blocks (10 ms is the natural size),
//! timed phones out as soon as they are final, and a flush at the end of the input.
//!
//! Two sources of phones, one decoder each:
//!
//! * **with a transcript** ([`RecognizerStream::with_transcript`]): incremental forced
//!   alignment, the grammar of [`crate::PocketSphinxAligner`] searched frame by frame;
//! * **without** ([`RecognizerStream::phones`]): phone decoding, PocketSphinx's `allphone`
//!   search with the phone language model (`en-us-phone.lm.bin`).
//!
//! **When a phone is final.** After every block the decoder's best path so far is traced back
//! from the best unit that has ended by the latest searched frame. A phone of that path is
//! emitted once its end lies at least [`StreamOptions::lag_frames`] frames before the latest
//! searched frame (and, with [`StreamOptions::stable_frames`], has stood unchanged in the
//! successive partial paths that long); from then on it is never changed. PocketSphinx 0.8 does not say when a
//! prefix of the best path can no longer change (all surviving hypotheses sharing it), so the
//! lag is a fixed look-ahead, not a proof: a later frame can still prefer a path that disagrees
//! with what was emitted. The stream then keeps what it emitted and continues with the new
//! path from the end of the emitted phones (the first new phone starts there), and counts the
//! event ([`RecognizerStream::revisions`]). `docs/align.md` gives how often that happens and
//! how far the streamed boundaries are from the offline ones at each lag.
//!
//! **Latency.** A phone ending at time `e` is emitted by the first [`RecognizerStream::push`]
//! whose audio reaches about `e + lag + 50 ms`: the decoder searches a frame only once the
//! features around it are known (the 25.6 ms analysis window and the ±3-frame delta window of
//! `1s_c_d_dd`). The phone still in progress at the end of the input comes out of
//! [`RecognizerStream::finish`].
//!
//! **Output.** The emitted phones tile `[0, t]` without gaps or overlaps: each starts where the
//! previous one ended, at 10 ms frame boundaries, silence as `SIL` (two silences may follow
//! each other when they were emitted by different pushes). `finish` ends the last one at the
//! end of the audio pushed.
//!
//! **Normalisation.** A stream cannot normalise the cepstra over the whole utterance as the
//! offline aligner does (`-cmn batch`); sphinxbase then uses a running estimate started from
//! the model's `-cmninit`, so the first second or so is decoded with a less exact
//! normalisation than offline.
//!
//! **Bounded memory.** The decoder keeps the history of the utterance in progress. Phone
//! decoding ends the utterance and starts a new one (the emitted phones are unaffected) once it
//! is [`SOFT_UTTERANCE_SECONDS`] long and the last emitted phone is a silence, and at
//! [`HARD_UTTERANCE_SECONDS`] in any case. A transcript is one utterance: the stream refuses
//! audio beyond [`MAX_TRANSCRIPT_SECONDS`].

use std::path::{Path, PathBuf};

use triseme_core::{PhoneSegment, Phoneme};

use super::{
    DEFAULT_MODEL_DIR, FRAME_RATE, Plan, alignment_options, check_model_dir, ffi, log_tail, open_decoder,
    temp_dir,
};
use crate::transcript::lookup_transcript;
use crate::{AlignError, Pronouncer, TARGET_SAMPLE_RATE};

/// Where Debian's `pocketsphinx-en-us` installs the phone language model.
pub const DEFAULT_PHONE_LM: &str = "/usr/share/pocketsphinx/model/en-us/en-us-phone.lm.bin";
/// The default look-ahead before a phone is final: 10 frames, 100 ms (see `docs/align.md`
/// for what other lags give).
pub const DEFAULT_LAG_FRAMES: u32 = 10;
/// The default [`StreamOptions::stable_frames`].
pub const DEFAULT_STABLE_FRAMES: u32 = 0;
/// Phone decoding starts a new utterance at the next emitted silence after this long.
pub const SOFT_UTTERANCE_SECONDS: u32 = 30;
/// Phone decoding starts a new utterance after this long, silence or not.
pub const HARD_UTTERANCE_SECONDS: u32 = 120;
/// The longest audio a transcript stream accepts (one utterance, its history in memory).
pub const MAX_TRANSCRIPT_SECONDS: u32 = 600;
/// Samples per decoder frame (16 kHz / 100 frames per second).
const FRAME_SAMPLES: u64 = (TARGET_SAMPLE_RATE / FRAME_RATE) as u64;
/// A suggested [`StreamOptions::quiet_db`] (off by default: on the 40 GRID WAVs it made the
/// live animation worse, `docs/live.md`).
pub const DEFAULT_QUIET_DB: f64 = 15.0;
/// Cepstra per frame of the acoustic model (`-ncep`, the length of `-cmninit`).
pub const CEPSTRA: usize = 13;
/// Width (dB) of a bin of the frame-energy histogram the noise floor is read from.
const ENERGY_BIN_DB: f64 = 0.5;
/// Bins of that histogram: -120 dBFS (and below) to 0 dBFS.
const ENERGY_BINS: usize = 240;

/// Settings of a [`RecognizerStream`].
#[derive(Debug, Clone, PartialEq)]
pub struct StreamOptions {
    /// Frames (10 ms each) between a phone's end and the latest searched frame before the phone
    /// is emitted. 0 emits every phone of the best path as soon as it has ended.
    pub lag_frames: u32,
    /// Frames a phone must also have stood unchanged (same unit, same start and end) in the
    /// successive partial paths before it is emitted. 0: age alone.
    pub stable_frames: u32,
    /// The acoustic model directory.
    pub model_dir: PathBuf,
    /// The phone language model of phone decoding.
    pub phone_lm: PathBuf,
    /// Extra decoder options as name/value pairs, as in
    /// [`crate::PocketSphinxAligner::with_extra_args`].
    pub extra_args: Vec<String>,
    /// With a transcript: a word of a partial path whose loudest 30 ms stay below the noise
    /// floor (the 20th percentile of the 10 ms frame energies so far) plus this many dB is read
    /// as silence (see [`RecognizerStream::tail`]); `None` keeps every word.
    pub quiet_db: Option<f64>,
    /// Where the decoder's running cepstral mean starts (13 values, e.g.
    /// [`RecognizerStream::cepstral_mean`] of an earlier stream from the same microphone), as
    /// a decoder kept open between utterances carries it; `None`: the acoustic model's
    /// `-cmninit`. PocketSphinx 0.8 updates the running mean only when an utterance ends, so
    /// within one it stays where it started, and the model's start is far from a given
    /// channel's mean (`docs/align.md` measures what carrying it gives).
    pub cepstral_mean: Option<Vec<f64>>,
}

impl Default for StreamOptions {
    fn default() -> StreamOptions {
        StreamOptions {
            lag_frames: DEFAULT_LAG_FRAMES,
            stable_frames: DEFAULT_STABLE_FRAMES,
            model_dir: PathBuf::from(DEFAULT_MODEL_DIR),
            phone_lm: PathBuf::from(DEFAULT_PHONE_LM),
            extra_args: Vec::new(),
            quiet_db: None,
            cepstral_mean: None,
        }
    }
}

/// One emitted phone.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StreamPhone {
    /// The phone and its span in seconds from the first sample pushed.
    pub segment: PhoneSegment,
    /// With a transcript: the 0-based index of the transcript word it belongs to (`None` for
    /// silence). Without: always `None`.
    pub word: Option<usize>,
}

/// The decoder options of phone decoding, less `-logfn`: the `allphone` search with the phone
/// language model, context-independent phones, no voice-activity filter (times must not
/// shift), the same frame rate as alignment, the language weight and beams of `docs/align.md`.
pub(super) fn phone_options<'a>(model: &'a str, phone_lm: &'a str) -> Vec<(&'static str, &'a str)> {
    vec![
        ("-hmm", model),
        ("-allphone", phone_lm),
        ("-allphone_ci", "yes"),
        ("-remove_silence", "no"),
        ("-samprate", "16000"),
        ("-frate", "100"),
        ("-lw", "3.0"),
        ("-beam", "1e-20"),
        ("-pbeam", "1e-20"),
        ("-bestpath", "no"),
    ]
}

/// The phoneme of a phone decoder's unit: `SIL` for silence and the model's noise units
/// (`+NSN+`, `+SPN+`) and anything else that is not an ARPAbet phone.
pub(super) fn decoded_phone(unit: &str) -> Phoneme {
    match Phoneme::parse_label(unit) {
        Ok(p) if !unit.starts_with('+') => p,
        _ => Phoneme::SIL,
    }
}

/// A unit's place in the utterance, ordered (see [`RecognizerStream::order`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
struct Order(i64, i64, u8);

impl Order {
    const START: Order = Order(-1, 0, 0);
}

enum Labels {
    Transcript(Plan),
    Phones,
}

/// A streaming recogniser (see the module docs). Feed it with [`RecognizerStream::push`], end
/// it with [`RecognizerStream::finish`].
pub struct RecognizerStream {
    decoder: ffi::Decoder,
    labels: Labels,
    lag: i64,
    /// Samples pushed in all.
    samples: u64,
    /// The absolute frame at which the utterance in progress started.
    utterance_start: i64,
    /// The absolute frame up to which phones have been emitted.
    frontier: i64,
    /// The last emitted phone's label and word.
    last: Option<(Phoneme, Option<usize>)>,
    /// The latest partial path (absolute frames), for a transcript stream whose audio ends
    /// before the grammar does.
    last_path: Vec<(String, i64, i64)>,
    /// For each unit of `last_path`, the frame from which it has stood unchanged.
    seen: Vec<i64>,
    stable: i64,
    /// The place of the last emitted unit (see [`RecognizerStream::order`]).
    last_order: Order,
    /// Units emitted.
    emitted: usize,
    revisions: usize,
    /// The frontier of the last revision counted (each emitted boundary counts once).
    revised_at: i64,
    complete: Option<bool>,
    finished: bool,
    /// The latest searched frame (absolute).
    searched: i64,
    /// Quiet words: the threshold above the noise floor, the samples of the 10 ms frame being
    /// filled, every complete frame's energy (dBFS; a transcript stream is bounded by
    /// [`MAX_TRANSCRIPT_SECONDS`]) and their histogram.
    quiet_db: Option<f64>,
    pending: Vec<i16>,
    energy: Vec<f64>,
    histogram: Vec<u32>,
    log: PathBuf,
    // Holds the dictionary, grammar and log for the decoder's lifetime (dropped after it).
    _dir: tempfile::TempDir,
}

impl std::fmt::Debug for RecognizerStream {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("RecognizerStream")
            .field("transcript", &matches!(self.labels, Labels::Transcript(_)))
            .field("lag_frames", &self.lag)
            .field("samples", &self.samples)
            .field("emitted_until", &self.emitted_until())
            .finish_non_exhaustive()
    }
}

impl RecognizerStream {
    /// Incremental forced alignment of `transcript` (looked up in `pronouncer`; every unknown
    /// word is listed in one error, as in [`crate::lookup_transcript`]).
    pub fn with_transcript(
        pronouncer: &dyn Pronouncer,
        transcript: &str,
        options: &StreamOptions,
    ) -> Result<RecognizerStream, AlignError> {
        check_model_dir(&options.model_dir)?;
        let words = lookup_transcript(transcript, pronouncer)?;
        let plan = Plan::new(&words)?;
        let dir = temp_dir()?;
        let dict = dir.path().join("phones.dict");
        let jsgf = dir.path().join("utterance.jsgf");
        for (path, text) in [(&dict, &plan.dictionary), (&jsgf, &plan.grammar)] {
            std::fs::write(path, text)
                .map_err(|source| AlignError::Io { origin: path.display().to_string(), source })?;
        }
        let model = model_with_mean(&options.model_dir, options.cepstral_mean.as_deref(), dir.path())?;
        let model = model.display().to_string();
        let (dict_s, jsgf_s) = (dict.display().to_string(), jsgf.display().to_string());
        let opts = alignment_options(&model, &dict_s, &jsgf_s);
        RecognizerStream::open(opts, options, dir, Labels::Transcript(plan))
    }

    /// Phone decoding with the phone language model `options.phone_lm` (no transcript).
    pub fn phones(options: &StreamOptions) -> Result<RecognizerStream, AlignError> {
        check_model_dir(&options.model_dir)?;
        check_phone_lm(&options.phone_lm)?;
        let dir = temp_dir()?;
        let model = model_with_mean(&options.model_dir, options.cepstral_mean.as_deref(), dir.path())?;
        let model = model.display().to_string();
        let lm = options.phone_lm.display().to_string();
        let opts = phone_options(&model, &lm);
        RecognizerStream::open(opts, options, dir, Labels::Phones)
    }

    fn open(
        opts: Vec<(&str, &str)>,
        options: &StreamOptions,
        dir: tempfile::TempDir,
        labels: Labels,
    ) -> Result<RecognizerStream, AlignError> {
        if let Some(q) = options.quiet_db
            && !q.is_finite()
        {
            return Err(AlignError::Decoder { detail: format!("quiet_db {q} must be finite") });
        }
        let log = dir.path().join("pocketsphinx.log");
        let mut decoder = open_decoder(opts, &options.extra_args, &log)?;
        decoder.start().map_err(|f| failure(&log, f))?;
        let quiet_db = match labels {
            Labels::Transcript(_) => options.quiet_db,
            Labels::Phones => None,
        };
        Ok(RecognizerStream {
            decoder,
            labels,
            lag: i64::from(options.lag_frames),
            samples: 0,
            utterance_start: 0,
            frontier: 0,
            last: None,
            last_path: Vec::new(),
            seen: Vec::new(),
            stable: i64::from(options.stable_frames),
            last_order: Order::START,
            emitted: 0,
            revisions: 0,
            revised_at: -1,
            complete: None,
            finished: false,
            searched: 0,
            quiet_db,
            pending: Vec::with_capacity(FRAME_SAMPLES as usize),
            energy: Vec::new(),
            histogram: vec![0; ENERGY_BINS],
            log,
            _dir: dir,
        })
    }

    /// Feeds `pcm` (16 kHz, 16-bit, mono; any length, 160 samples = 10 ms is the natural block)
    /// and returns the phones that became final, in time order (often none).
    pub fn push(&mut self, pcm: &[i16]) -> Result<Vec<StreamPhone>, AlignError> {
        if self.finished {
            return Err(AlignError::Decoder { detail: "push after finish: start a new stream".into() });
        }
        let mut out = Vec::new();
        if let Labels::Transcript(_) = self.labels {
            let limit = u64::from(MAX_TRANSCRIPT_SECONDS) * u64::from(TARGET_SAMPLE_RATE);
            if self.samples + pcm.len() as u64 > limit {
                return Err(AlignError::Decoder {
                    detail: format!(
                        "a transcript stream takes at most {MAX_TRANSCRIPT_SECONDS} s of audio (one utterance); start a new stream for each utterance"
                    ),
                });
            }
        }
        if pcm.is_empty() {
            return Ok(out);
        }
        self.decoder.process(pcm, false).map_err(|f| failure(&self.log, f))?;
        self.samples += pcm.len() as u64;
        if self.quiet_db.is_some() {
            self.measure(pcm);
        }
        let searched = self.utterance_start + i64::from(self.decoder.frames());
        self.searched = searched;
        if let Some(path) = self.decoder.best_path() {
            let mut path = self.absolute(path);
            self.silence_quiet_words(&mut path);
            let mut seen = Vec::with_capacity(path.len());
            let mut same = true;
            for (i, unit) in path.iter().enumerate() {
                same = same && self.last_path.get(i) == Some(unit);
                seen.push(if same { self.seen[i] } else { searched });
            }
            self.seen = seen;
            self.commit(&path, searched - self.lag, Some(searched), &mut out);
            self.last_path = path;
        }
        if let Labels::Phones = self.labels {
            let length = searched - self.utterance_start;
            let soft = i64::from(SOFT_UTTERANCE_SECONDS * FRAME_RATE);
            let hard = i64::from(HARD_UTTERANCE_SECONDS * FRAME_RATE);
            let in_silence = self.last.is_some_and(|(p, _)| p.is_silence());
            if length >= hard || (length >= soft && in_silence) {
                self.end_utterance(&mut out)?;
                self.decoder.start().map_err(|f| failure(&self.log, f))?;
                self.utterance_start = (self.samples / FRAME_SAMPLES) as i64;
                self.last_path.clear();
                self.seen.clear();
            }
        }
        Ok(out)
    }

    /// Ends the input: finalises the search and returns the remaining phones, the last ending at
    /// the end of the audio pushed. Later pushes are refused.
    pub fn finish(&mut self) -> Result<Vec<StreamPhone>, AlignError> {
        if self.finished {
            return Ok(Vec::new());
        }
        self.finished = true;
        let mut out = Vec::new();
        self.end_utterance(&mut out)?;
        let end = self.samples as f64 / f64::from(TARGET_SAMPLE_RATE);
        // The flush pads the last analysis frame, so the final path can end up to a frame past
        // the audio: nothing is emitted beyond the samples pushed.
        out.retain(|p| p.segment.start < end);
        if let Some(last) = out.last_mut() {
            last.segment.end = last.segment.end.min(end);
        }
        if let Some(last) = out.last_mut()
            && last.segment.phoneme.is_silence()
        {
            last.segment.end = end;
        } else if end > self.emitted_until() {
            out.push(StreamPhone {
                segment: PhoneSegment { phoneme: Phoneme::SIL, start: self.emitted_until(), end },
                word: None,
            });
        }
        Ok(out)
    }

    /// How far the search has got (seconds): the decoder lags the audio pushed by its feature
    /// window (about 50 ms), and the tail ends here.
    pub fn heard_seconds(&self) -> f64 {
        self.searched.max(self.frontier) as f64 / f64::from(FRAME_RATE)
    }

    /// The best guess of what follows the emitted phones, up to [`RecognizerStream::heard_seconds`]:
    /// the latest partial path after the frontier (its first phone starts at
    /// [`RecognizerStream::emitted_until`], silences merged, quiet words as silence). Unlike
    /// emitted phones it may change with every push, and its last phone is still going on.
    /// Empty after [`RecognizerStream::finish`].
    pub fn tail(&self) -> Vec<StreamPhone> {
        let mut out: Vec<StreamPhone> = Vec::new();
        if self.finished {
            return out;
        }
        let seconds = |f: i64| f as f64 / f64::from(FRAME_RATE);
        let mut cursor = self.frontier;
        let mut order_before = Order::START;
        for (unit, first, end) in &self.last_path {
            let order = self.order(unit, order_before);
            order_before = order;
            if *end <= cursor || (out.is_empty() && *first < self.frontier && order <= self.last_order) {
                // Emitted already, or the last emitted phone going on (see `commit`).
                continue;
            }
            let (phoneme, word) = self.label(unit);
            if let Some(prev) = out.last_mut()
                && prev.segment.phoneme.is_silence()
                && phoneme.is_silence()
            {
                prev.segment.end = seconds(*end);
            } else {
                out.push(StreamPhone {
                    segment: PhoneSegment { phoneme, start: seconds(cursor), end: seconds(*end) },
                    word,
                });
            }
            cursor = *end;
        }
        out
    }

    /// With a transcript: the phones expected after the tail's last one (the rest of its word's
    /// pronunciation, then the first pronunciation of every later word; optional pauses left
    /// out), for a synthesis that guesses what comes next. Without a transcript: empty.
    pub fn expected(&self) -> Vec<Phoneme> {
        let Labels::Transcript(plan) = &self.labels else { return Vec::new() };
        match self.last_path.iter().rev().find_map(|(unit, _, _)| plan.position(unit)) {
            Some(position) => plan.after(position),
            None => plan.after_start(),
        }
    }

    /// The decoder's running cepstral mean after the last utterance it ended (after
    /// [`RecognizerStream::finish`], or a restart of phone decoding), as its log reports it:
    /// give it to the next stream from the same microphone
    /// ([`StreamOptions::cepstral_mean`]). `None` before any utterance ended, or when the log
    /// does not say.
    pub fn cepstral_mean(&self) -> Option<Vec<f64>> {
        let text = std::fs::read_to_string(&self.log).ok()?;
        let line = text.lines().rev().find(|l| l.contains("cmn_live") && l.contains("Update to"))?;
        parse_mean(line.split_once('<')?.1.split_once('>')?.0)
    }

    /// Seconds of audio pushed.
    pub fn pushed_seconds(&self) -> f64 {
        self.samples as f64 / f64::from(TARGET_SAMPLE_RATE)
    }

    /// The end of the emitted phones, in seconds.
    pub fn emitted_until(&self) -> f64 {
        self.frontier as f64 / f64::from(FRAME_RATE)
    }

    /// How many emitted phone ends a later best path disagreed with (each counted once; the
    /// stream kept what it had emitted, see the module docs).
    pub fn revisions(&self) -> usize {
        self.revisions
    }

    /// With a transcript, after [`RecognizerStream::finish`]: whether the search reached the
    /// end of the transcript. When it did not (the audio stopped early, or does not say the
    /// transcript), the last phones come from the best partial path. `None` before `finish`
    /// and for phone decoding.
    pub fn reached_end_of_transcript(&self) -> Option<bool> {
        self.complete
    }

    /// Adds the energy of the complete 10 ms frames in `pcm` (with the samples left over from
    /// the last push).
    fn measure(&mut self, pcm: &[i16]) {
        for &x in pcm {
            self.pending.push(x);
            if self.pending.len() == FRAME_SAMPLES as usize {
                let power = self.pending.iter().map(|&v| (f64::from(v) / 32768.0).powi(2)).sum::<f64>()
                    / FRAME_SAMPLES as f64;
                let db = 10.0 * (power + 1e-12).log10();
                let bin = ((db + 120.0) / ENERGY_BIN_DB).floor().clamp(0.0, (ENERGY_BINS - 1) as f64);
                self.histogram[bin as usize] += 1;
                self.energy.push(db);
                self.pending.clear();
            }
        }
    }

    /// Relabels as silence every transcript word of a partial `path` that lies in audio no
    /// louder than the noise ([`StreamOptions::quiet_db`]). A partial path must end at the
    /// latest searched frame, and before the speaker starts the best such path often squeezes
    /// the first word or two into the noise (and keeps them long enough to be emitted).
    fn silence_quiet_words(&self, path: &mut [(String, i64, i64)]) {
        let (Some(margin), Labels::Transcript(plan)) = (self.quiet_db, &self.labels) else { return };
        let n = self.energy.len();
        if n < 10 {
            return;
        }
        // The 20th percentile of the frame energies so far, to the histogram's resolution.
        let rank = (n / 5) as u32;
        let (mut seen, mut bin) = (0u32, 0usize);
        while bin + 1 < ENERGY_BINS && seen + self.histogram[bin] <= rank {
            seen += self.histogram[bin];
            bin += 1;
        }
        let threshold = bin as f64 * ENERGY_BIN_DB - 120.0 + ENERGY_BIN_DB / 2.0 + margin;
        let smoothed = |k: usize| {
            let (a, b) = (k.saturating_sub(1), (k + 1).min(n - 1));
            self.energy[a..=b].iter().sum::<f64>() / (b - a + 1) as f64
        };
        let word = |unit: &str| plan.place(unit).map(|(w, _)| w);
        let mut i = 0;
        while i < path.len() {
            let Some(w) = word(&path[i].0) else {
                i += 1;
                continue;
            };
            let mut j = i;
            while j < path.len() && word(&path[j].0) == Some(w) {
                j += 1;
            }
            let first = usize::try_from(path[i].1).unwrap_or(0);
            let last = usize::try_from(path[j - 1].2).unwrap_or(0).min(n);
            if !(first..last).any(|k| smoothed(k) >= threshold) {
                for unit in &mut path[i..j] {
                    unit.0 = "sil".to_owned();
                }
            }
            i = j;
        }
    }

    /// Ends the utterance in progress and emits the rest of its final path.
    fn end_utterance(&mut self, out: &mut Vec<StreamPhone>) -> Result<(), AlignError> {
        self.decoder.end_logged(&self.log).map_err(|f| failure(&self.log, f))?;
        let path = match (self.decoder.hypothesis(), self.decoder.best_path()) {
            (Some(_), Some(path)) => {
                if let Labels::Transcript(_) = self.labels {
                    self.complete = Some(true);
                }
                self.absolute(path)
            }
            _ => {
                if let Labels::Transcript(_) = self.labels {
                    self.complete = Some(false);
                }
                self.seen.clear();
                std::mem::take(&mut self.last_path)
            }
        };
        self.commit(&path, i64::MAX, None, out);
        Ok(())
    }

    /// `path` in absolute frames, `(unit, first frame, end frame exclusive)`, empty units
    /// dropped.
    fn absolute(&self, path: Vec<ffi::Segment>) -> Vec<(String, i64, i64)> {
        path.into_iter()
            .filter(|(_, first, last)| last >= first)
            .map(|(unit, first, last)| {
                (unit, self.utterance_start + i64::from(first), self.utterance_start + i64::from(last) + 1)
            })
            .collect()
    }

    /// Emits the phones of `path` that end by `horizon` and after the frontier. The last unit
    /// of a partial path is never emitted: it is the unit whose exit scored best at the latest
    /// frame, which may still go on.
    fn commit(
        &mut self,
        path: &[(String, i64, i64)],
        horizon: i64,
        searched: Option<i64>,
        out: &mut Vec<StreamPhone>,
    ) {
        let usable = if searched.is_some() { path.len().saturating_sub(1) } else { path.len() };
        let mut order_before = Order::START;
        for (i, (unit, first, end)) in path[..usable].iter().enumerate() {
            let (first, end) = (*first, *end);
            let (phoneme, word) = self.label(unit);
            let order = self.order(unit, order_before);
            order_before = order;
            if end > horizon || searched.is_some_and(|now| now - self.seen[i] < self.stable) {
                break;
            }
            if end <= self.frontier {
                continue;
            }
            if i == 0 && first > self.frontier {
                // A new utterance starts after the previous one's last frame.
                self.emit(Phoneme::SIL, None, first, self.last_order, out);
            } else if first < self.frontier {
                // The new path does not have the emitted boundary at the frontier.
                if self.revised_at != self.frontier {
                    self.revised_at = self.frontier;
                    self.revisions += 1;
                }
                // The unit emitted last goes on, or the path went back in the transcript: the
                // emitted phones stay, and the next unit of the path starts at the frontier.
                if order <= self.last_order {
                    continue;
                }
            }
            self.emit(phoneme, word, end, order, out);
        }
    }

    /// Where `unit` lies in the utterance, for telling a repeat from progress: with a
    /// transcript, its (word, phone) place (a silence just after the unit before it); without,
    /// the emitted phone's count (a repeat of the same phone is no progress).
    fn order(&self, unit: &str, before: Order) -> Order {
        match &self.labels {
            Labels::Transcript(plan) => match plan.place(unit) {
                Some((w, k)) => Order(w as i64, k as i64, 0),
                None => Order(before.0, before.1, 1),
            },
            Labels::Phones => {
                let same = self.last.is_some_and(|(p, _)| p == decoded_phone(unit));
                Order(self.emitted as i64 - i64::from(same), 0, 0)
            }
        }
    }

    /// Emits `phoneme` from the frontier to `end` (a silence after a silence of the same
    /// batch lengthens it).
    fn emit(
        &mut self,
        phoneme: Phoneme,
        word: Option<usize>,
        end: i64,
        order: Order,
        out: &mut Vec<StreamPhone>,
    ) {
        let seconds = |f: i64| f as f64 / f64::from(FRAME_RATE);
        let start = self.frontier;
        self.frontier = end;
        self.last = Some((phoneme, word));
        self.last_order = order;
        self.emitted += 1;
        if phoneme.is_silence()
            && let Some(prev) = out.last_mut()
            && prev.segment.phoneme.is_silence()
        {
            prev.segment.end = seconds(end);
            return;
        }
        out.push(StreamPhone {
            segment: PhoneSegment { phoneme, start: seconds(start), end: seconds(end) },
            word,
        });
    }

    fn label(&self, unit: &str) -> (Phoneme, Option<usize>) {
        match &self.labels {
            Labels::Transcript(plan) => match plan.lookup(unit) {
                Some((w, p)) => (p, Some(w)),
                None => (Phoneme::SIL, None),
            },
            Labels::Phones => (decoded_phone(unit), None),
        }
    }
}

/// `CEPSTRA` finite numbers separated by white space or commas, else `None`.
pub(super) fn parse_mean(text: &str) -> Option<Vec<f64>> {
    let values: Vec<f64> = text
        .split(|c: char| c.is_whitespace() || c == ',')
        .filter(|v| !v.is_empty())
        .map(str::parse)
        .collect::<Result<_, _>>()
        .ok()?;
    (values.len() == CEPSTRA && values.iter().all(|v| v.is_finite())).then_some(values)
}

/// The acoustic model to decode with: `model_dir` itself, or with a cepstral mean a copy of
/// it in `scratch` (links to its files) whose `feat.params` starts the mean there (the model's
/// `feat.params` overrides a `-cmninit` given on the command line).
fn model_with_mean(model_dir: &Path, mean: Option<&[f64]>, scratch: &Path) -> Result<PathBuf, AlignError> {
    let Some(mean) = mean else { return Ok(model_dir.to_path_buf()) };
    if mean.len() != CEPSTRA || mean.iter().any(|v| !v.is_finite()) {
        return Err(AlignError::Decoder {
            detail: format!("a cepstral mean needs {CEPSTRA} finite values, got {} ({mean:?})", mean.len()),
        });
    }
    let io = |origin: &Path, source| AlignError::Io { origin: origin.display().to_string(), source };
    let dir = scratch.join("model");
    std::fs::create_dir(&dir).map_err(|e| io(&dir, e))?;
    for entry in std::fs::read_dir(model_dir).map_err(|e| io(model_dir, e))? {
        let entry = entry.map_err(|e| io(model_dir, e))?;
        if entry.file_name() != "feat.params" {
            let to = dir.join(entry.file_name());
            #[cfg(unix)]
            std::os::unix::fs::symlink(entry.path(), &to).map_err(|e| io(&entry.path(), e))?;
            #[cfg(not(unix))]
            std::fs::copy(entry.path(), &to).map_err(|e| io(&entry.path(), e))?;
        }
    }
    let params = model_dir.join("feat.params");
    let text = std::fs::read_to_string(&params).map_err(|e| io(&params, e))?;
    let values: Vec<String> = mean.iter().map(|v| format!("{v:.3}")).collect();
    let mut out: String =
        text.lines().filter(|l| !l.trim_start().starts_with("-cmninit")).map(|l| format!("{l}\n")).collect();
    out.push_str(&format!("-cmninit {}\n", values.join(",")));
    let written = dir.join("feat.params");
    std::fs::write(&written, out).map_err(|e| io(&written, e))?;
    Ok(dir)
}

/// Checks that the phone language model is a file.
pub(super) fn check_phone_lm(path: &Path) -> Result<(), AlignError> {
    if path.is_file() {
        return Ok(());
    }
    Err(AlignError::Model {
        path: path.display().to_string(),
        detail: "no phone language model there (install Debian's pocketsphinx-en-us, which ships en-us-phone.lm.bin, or give the path of one)".into(),
    })
}

fn failure(log: &Path, f: ffi::Failure) -> AlignError {
    let what = match f {
        ffi::Failure::Utterance(what) => what,
        ffi::Failure::Options => "the options were refused",
        ffi::Failure::Init => "the decoder could not be initialised",
    };
    AlignError::Decoder { detail: format!("{what}{}", log_tail(log)) }
}
