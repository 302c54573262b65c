//! `triseme live MODEL`: streaming synthesis from live audio (issue 15).
//!
//! Audio comes in 10 ms chunks of 16-bit mono PCM at 16 kHz, from stdin or from `--input WAV`
//! (read whole, any format the aligner reads, fed chunk by chunk as if live; `--realtime` paces
//! it at the audio's rate). It is the clock. The phones come from
//!
//! * `--phones FILE` (an alignment or TTS timing file in any format `synth --alignment` reads):
//!   each phone is released once the audio reaches its end (the earliest a recogniser could
//!   finalise it);
//! * the PocketSphinx streaming recogniser (feature `pocketsphinx`), with `--transcript`
//!   (incremental forced alignment) or without (phone decoding).
//!
//! Frames go to stdout as JSON lines as soon as the stream makes them final, flushed per chunk:
//! `{"t":T,"weights":[…]}` with the glTF morph-target weights (the face-PCA coefficients, the
//! weights of `synth -o X.glb`), or with `--format arkit` the 52 ARKit blendshape weights after
//! a header line `{"names":[…]}`; `--format none` writes no lines. `-o FILE` (.npy, .glb, .csv)
//! writes the whole animation at the end, atomically. On exit, stderr gets
//! `latency p50 N ms p95 N ms`: per frame, from the moment the audio chunk holding its sample
//! time was available to the moment the frame was written (look-ahead included). With a paced
//! source (stdin, `--realtime`) that is wall-clock time; with an unpaced `--input` it is the
//! audio clock (the audio pushed when the frame came out, less the chunk's end) plus the wall
//! time the push took, i.e. the latency a real-time feed would see when the machine keeps up.

use std::collections::VecDeque;
use std::io::{Read, Write};
use std::path::PathBuf;
use std::time::{Duration, Instant};

use anyhow::{Context, Result, bail};
use triseme::live::{Guess, LiveStream};
use triseme::stream::StreamFrame;
use triseme::synth::{SynthOptions, Synthesizer};
use triseme::{Model, Progress};
use triseme_core::{Matrix, PhoneSegment};

use crate::progress::Bars;

/// Samples per 10 ms chunk at 16 kHz.
const CHUNK: usize = 160;
/// The input sample rate.
const RATE: f64 = 16_000.0;

/// What `triseme live` writes per frame.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub(crate) enum LiveFormat {
    /// `{"t":…,"weights":[…]}`, the glTF morph-target weights (face-PCA coefficients).
    Json,
    /// The 52 ARKit blendshape weights in [0, 1] (after a `{"names":[…]}` header line).
    Arkit,
    /// No lines (with -o, or to measure).
    None,
}

#[derive(clap::Args)]
pub(crate) struct LiveArgs {
    /// The model bundle.
    model: PathBuf,
    /// Read this WAV instead of stdin (any rate, depth and channels; resampled to 16 kHz
    /// mono), fed in 10 ms chunks as if live.
    #[arg(long)]
    input: Option<PathBuf>,
    /// Pace --input at the audio's own rate (else as fast as the machine goes).
    #[arg(long, requires = "input")]
    realtime: bool,
    /// The words spoken (forced alignment by the streaming recogniser; needs the pocketsphinx
    /// feature). Without it and without --phones, the recogniser decodes phones.
    #[arg(long, conflicts_with = "phones")]
    transcript: Option<String>,
    /// The phone timing (e.g. a TTS engine's phone events; any format `synth --alignment`
    /// reads): each phone is released when the audio reaches its end.
    #[arg(long)]
    phones: Option<PathBuf>,
    #[command(flatten)]
    read: crate::alignment_args::AlignmentArgs,
    /// What to write on stdout per frame.
    #[arg(long, value_enum, default_value = "json")]
    format: LiveFormat,
    /// Also write the whole animation here at the end (.npy, .glb or .csv), atomically.
    #[arg(short, long)]
    output: Option<PathBuf>,
    /// Seconds of phones the stream waits for past a frame before it emits it.
    #[arg(long, default_value_t = triseme::stream::DEFAULT_LOOKAHEAD, value_parser = crate::values::non_negative)]
    lookahead: f64,
    /// Emit a frame at the latest this many seconds after its audio, known phones or not
    /// (then computed from what is known); "none" waits for the phones.
    #[arg(long, default_value = "none", value_parser = deadline)]
    deadline: Deadline,
    /// The recogniser's look-ahead in 10 ms frames before a phone is final.
    #[arg(long, default_value_t = 10)]
    recognizer_lag: u32,
    /// With the recogniser: write a frame once its search is the look-ahead past it, from the
    /// final phones plus its current guess of the rest (`tail`, the default), the guess with
    /// the open phone lasting its mean duration and the next expected phone (`predict`), or
    /// only once the phones a look-ahead past it are final (`off`: far later).
    #[arg(long, value_enum, default_value = "tail")]
    guess: GuessArg,
    /// With guesses: each frame is the mean of the guesses of the last S seconds before it is
    /// written (0: the last guess alone).
    #[arg(long, default_value_t = DEFAULT_AVERAGE_GUESSES, value_parser = crate::values::non_negative)]
    average_guesses: f64,
    /// With the recogniser: start its cepstral mean (the microphone's calibration) from this
    /// file if it exists, and write the mean the utterance ends with there at the end, so the
    /// next run on the same microphone starts from it (13 numbers; see docs/live.md).
    #[arg(long)]
    cmn_state: Option<PathBuf>,
    /// Output frames per second (default: the corpus's).
    #[arg(long, allow_negative_numbers = true, value_parser = crate::values::positive)]
    fps: Option<f64>,
    /// Substitution rule (as `synth --rule`).
    #[arg(long, default_value = "quartet", value_parser = crate::values::Rule)]
    rule: triseme::RuleKind,
    /// Synthesis method (as `synth --synthesis`).
    #[arg(long, ignore_case = true)]
    synthesis: Option<triseme::SynthMode>,
    /// Also write every frame's latency (ms, one per line) here at the end (for benchmarks).
    #[arg(long)]
    latencies: Option<PathBuf>,
    /// With -o: refuse to keep more than this many frames (-o holds every frame until the end).
    #[arg(long, default_value_t = crate::guard::DEFAULT_MAX_FRAMES)]
    max_frames: usize,
    /// Also serve a live viewer page and its event stream on this loopback address (e.g.
    /// 127.0.0.1:8765; port 0 picks a free one), see docs/viewer.md. With --input, the stream
    /// starts when the first viewer connects.
    #[arg(long, value_parser = crate::serve::loopback_addr)]
    serve: Option<std::net::SocketAddr>,
    /// With --serve and --input: start at once, without waiting for a viewer.
    #[arg(long, requires = "serve")]
    serve_no_wait: bool,
    /// With --serve: seconds to keep serving after the input has ended (late viewers get the end).
    #[arg(long, requires = "serve", default_value_t = 0.0, value_parser = crate::values::non_negative)]
    serve_linger: f64,
}

impl LiveArgs {
    /// `-o` and the inputs it must not overwrite (for `crate::guard`).
    pub(crate) fn output_and_inputs(
        &self,
    ) -> Option<(&std::path::Path, Vec<(&'static str, &std::path::Path)>)> {
        let output = self.output.as_deref()?;
        let mut inputs: Vec<(&'static str, &std::path::Path)> = vec![("model", &self.model)];
        if let Some(i) = &self.input {
            inputs.push(("--input audio", i));
        }
        if let Some(p) = &self.phones {
            inputs.push(("--phones timing", p));
        }
        if let Some(p) = &self.latencies {
            inputs.push(("--latencies output", p));
        }
        Some((output, inputs))
    }
}

/// The default `--average-guesses` (seconds).
const DEFAULT_AVERAGE_GUESSES: f64 = 0.04;

/// `--guess`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub(crate) enum GuessArg {
    Off,
    Tail,
    Predict,
}

impl From<GuessArg> for Guess {
    fn from(g: GuessArg) -> Guess {
        match g {
            GuessArg::Off => Guess::Off,
            GuessArg::Tail => Guess::Tail,
            GuessArg::Predict => Guess::Predict,
        }
    }
}

/// `--deadline`: seconds, or none.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Deadline(Option<f64>);

fn deadline(s: &str) -> Result<Deadline, String> {
    if s.trim().eq_ignore_ascii_case("none") {
        return Ok(Deadline(None));
    }
    crate::values::non_negative(s).map(|v| Deadline(Some(v)))
}

/// Where the phones come from.
enum Phones {
    /// From a timing file, released by the audio clock.
    Timed(VecDeque<PhoneSegment>),
    /// From the streaming recogniser.
    #[cfg(feature = "pocketsphinx")]
    Recognised(Box<triseme::stream::Recognizer>),
}

/// The audio: chunks of 16-bit samples.
enum Audio {
    Stdin(std::io::StdinLock<'static>),
    Clip { samples: Vec<i16>, at: usize },
}

impl Audio {
    /// The next chunk (at most 160 samples; empty at the end).
    fn next(&mut self, buf: &mut Vec<i16>, first: bool) -> Result<()> {
        buf.clear();
        match self {
            Audio::Clip { samples, at } => {
                let end = (*at + CHUNK).min(samples.len());
                buf.extend_from_slice(&samples[*at..end]);
                *at = end;
            }
            Audio::Stdin(input) => {
                let mut bytes = [0u8; 2 * CHUNK];
                let mut got = 0;
                while got < bytes.len() {
                    match input.read(&mut bytes[got..]) {
                        Ok(0) => break,
                        Ok(n) => got += n,
                        Err(e) if e.kind() == std::io::ErrorKind::Interrupted => {}
                        Err(e) => return Err(e).context("reading PCM from stdin"),
                    }
                }
                if first && got >= 4 && &bytes[..4] == b"RIFF" {
                    bail!(
                        "stdin holds a WAV file, but live reads raw 16-bit little-endian mono PCM at 16 kHz from \
                         stdin: pass the file with --input FILE, or convert it (e.g. `sox IN.wav -t raw -r 16000 \
                         -c 1 -b 16 -e signed -`)"
                    );
                }
                if got % 2 == 1 {
                    bail!(
                        "stdin ended within a sample (an odd number of bytes): live reads 16-bit little-endian mono \
                         PCM at 16 kHz"
                    );
                }
                buf.extend(bytes[..got].chunks_exact(2).map(|b| i16::from_le_bytes([b[0], b[1]])));
            }
        }
        Ok(())
    }
}

/// The frame writer: stdout lines, the frames kept for -o, the latencies.
struct Sink<'m> {
    format: LiveFormat,
    out: std::io::BufWriter<std::io::StdoutLock<'static>>,
    model: &'m Model,
    calibration: Option<triseme_rig::Calibration>,
    keep: Option<Vec<f64>>,
    max_frames: usize,
    frames: usize,
    dim: usize,
    /// Latency of each frame, ms.
    latency: Vec<f64>,
    /// Chunks not yet covered by a written frame: (end time of the chunk's audio, when it was available).
    chunks: VecDeque<(f64, Instant)>,
    stdout_open: bool,
    /// `--serve`: the viewer's event stream.
    serve: Option<crate::serve::Server>,
}

impl Sink<'_> {
    fn write(&mut self, frames: Vec<StreamFrame>, clock: &Clock) -> Result<()> {
        for f in frames {
            if let Some(keep) = &mut self.keep {
                if self.frames >= self.max_frames {
                    bail!(
                        "-o keeps every frame until the end and {} frames are reached (--max-frames); raise \
                         --max-frames or leave out -o for an endless stream",
                        self.max_frames
                    );
                }
                keep.extend_from_slice(&f.coefficients);
            }
            self.frames += 1;
            if let Some(serve) = &self.serve {
                serve.frame(f.time, &f.coefficients);
            }
            if self.stdout_open {
                let line = match self.format {
                    LiveFormat::None => None,
                    LiveFormat::Json => {
                        let w: Vec<f32> = f.coefficients.iter().map(|&v| v as f32).collect();
                        Some(serde_json::json!({"t": f.time, "weights": w}))
                    }
                    LiveFormat::Arkit => {
                        let m = Matrix::new(1, f.coefficients.len(), f.coefficients.clone())?;
                        let lm = triseme::stream::landmarks(self.model, &m)?;
                        let mouth = triseme_rig::MouthFrame::from_flat(lm.frame(0)).ok_or_else(|| {
                            anyhow::anyhow!("--format arkit needs a FaceMesh model (468 landmarks)")
                        })?;
                        let cal = self.calibration.as_ref().expect("calibrated for arkit");
                        let w = triseme_rig::arkit::solve(&mouth, cal);
                        Some(serde_json::json!({"t": f.time, "weights": w.to_vec()}))
                    }
                };
                if let Some(line) = line
                    && let Err(e) = writeln!(self.out, "{line}")
                {
                    if e.kind() == std::io::ErrorKind::BrokenPipe {
                        self.stdout_open = false;
                    } else {
                        return Err(e).context("writing frames to stdout");
                    }
                }
            }
            // The chunk holding the frame's sample time.
            while self.chunks.len() > 1 && self.chunks[0].0 < f.time {
                self.chunks.pop_front();
            }
            if let Some(&(end, at)) = self.chunks.front() {
                self.latency.push(clock.latency_ms(end, at));
            }
        }
        if self.stdout_open
            && let Err(e) = self.out.flush()
        {
            if e.kind() == std::io::ErrorKind::BrokenPipe {
                self.stdout_open = false;
            } else {
                return Err(e).context("writing frames to stdout");
            }
        }
        Ok(())
    }
}

/// The latency clock: wall time, or the audio clock for an unpaced file.
struct Clock {
    paced: bool,
    /// Audio pushed so far (s) and when the current push began.
    pushed: f64,
    push_began: Instant,
}

impl Clock {
    fn latency_ms(&self, chunk_end: f64, available: Instant) -> f64 {
        if self.paced {
            available.elapsed().as_secs_f64() * 1e3
        } else {
            ((self.pushed - chunk_end).max(0.0) + self.push_began.elapsed().as_secs_f64()) * 1e3
        }
    }
}

fn percentile(sorted: &[f64], p: f64) -> f64 {
    if sorted.is_empty() {
        return f64::NAN;
    }
    let i = ((p / 100.0) * (sorted.len() - 1) as f64).round() as usize;
    sorted[i.min(sorted.len() - 1)]
}

pub(crate) fn run(args: LiveArgs, bars: &Bars) -> Result<()> {
    let model = Model::load(&args.model)?;
    let config = model.config()?;
    let phones = match &args.phones {
        Some(path) => {
            let read =
                triseme::corpus::read_alignment_with(path, &args.read.options(&config.corpus.phone_tier))?;
            bars.note(&format!("{}: {}", path.display(), read.note()));
            Phones::Timed(read.phones.into_segments().into())
        }
        None => {
            if args.cmn_state.is_none() {
                bars.note(
                    "the recogniser starts from the acoustic model's cepstral mean; give --cmn-state FILE to carry \
                     the microphone's from one run to the next (more accurate after the first, docs/live.md)",
                );
            }
            recogniser(&args)?
        }
    };
    let synth = Synthesizer::new(&model, args.rule)?;
    let mode = crate::commands::resolve_mode(args.synthesis, None, &synth, bars);
    let options = SynthOptions { fps: args.fps.unwrap_or(config.corpus.fps), ..SynthOptions::mode(mode) };
    // A timing file's own start (its first phone) is the timeline's, as for `synth`; the
    // recogniser's is the audio's. Guesses need a recogniser: a timing file's phones are exact.
    let (start, guess) = match &phones {
        Phones::Timed(q) => (q.front().map_or(0.0, |p| p.start), Guess::Off),
        #[cfg(feature = "pocketsphinx")]
        Phones::Recognised(_) => (0.0, args.guess.into()),
    };
    let mut stream = LiveStream::new(&synth, &options, args.lookahead, start, guess)?
        .with_deadline(args.deadline.0)?
        .with_average_from(args.lookahead - args.average_guesses);
    // With a timing file, the clock the deadline reads stops at its end (no frames past it).
    let timing_end = match &phones {
        Phones::Timed(q) => q.back().map_or(0.0, |p| p.end),
        #[cfg(feature = "pocketsphinx")]
        Phones::Recognised(_) => f64::INFINITY,
    };
    let mut audio = match &args.input {
        Some(path) => Audio::Clip { samples: triseme::stream::read_wav_pcm16(path)?, at: 0 },
        None => Audio::Stdin(std::io::stdin().lock()),
    };
    let calibration = match args.format {
        LiveFormat::Arkit => Some(triseme::rig::calibration(&model)?),
        _ => None,
    };
    let mut sink = Sink {
        format: args.format,
        out: std::io::BufWriter::new(std::io::stdout().lock()),
        model: &model,
        calibration,
        keep: args.output.as_ref().map(|_| Vec::new()),
        max_frames: args.max_frames,
        frames: 0,
        dim: model.face_pca.components(),
        latency: Vec::new(),
        chunks: VecDeque::new(),
        stdout_open: true,
        serve: args.serve.map(|a| crate::serve::start_live(a, &model, &args.model)).transpose()?,
    };
    if args.format == LiveFormat::Arkit {
        let names = serde_json::json!({ "names": triseme_rig::arkit::ARKIT_NAMES.to_vec() });
        writeln!(sink.out, "{names}").context("writing to stdout")?;
    }
    if let Some(serve) = &sink.serve
        && args.input.is_some()
        && !args.serve_no_wait
    {
        serve.wait_for_viewer();
    }
    let paced = args.input.is_none() || args.realtime;
    let mut clock = Clock { paced, pushed: 0.0, push_began: Instant::now() };
    let t0 = Instant::now();
    let mut busy = Duration::ZERO;
    let mut buf = Vec::with_capacity(CHUNK);
    let mut phones = phones;
    let mut first = true;
    loop {
        audio.next(&mut buf, first)?;
        first = false;
        if buf.is_empty() {
            break;
        }
        let end = clock.pushed + buf.len() as f64 / RATE;
        if args.realtime {
            let due = t0 + Duration::from_secs_f64(end);
            if let Some(wait) = due.checked_duration_since(Instant::now()) {
                std::thread::sleep(wait);
            }
        }
        let now = Instant::now();
        clock.push_began = now;
        clock.pushed = end;
        sink.chunks.push_back((end, now));
        let mut out = Vec::new();
        match &mut phones {
            Phones::Timed(queue) => {
                while queue.front().is_some_and(|p| p.end <= end + 1e-9) {
                    let p = queue.pop_front().expect("a phone");
                    out.extend(stream.push(p.phoneme, p.start, p.end)?);
                }
            }
            #[cfg(feature = "pocketsphinx")]
            Phones::Recognised(r) => {
                for p in r.push(&buf)? {
                    out.extend(stream.push(p.phoneme, p.start, p.end)?);
                }
            }
        }
        out.extend(stream.advance(end.min(timing_end))?);
        #[cfg(feature = "pocketsphinx")]
        if let Phones::Recognised(r) = &phones {
            // Only a `predict` guess reads the transcript's expected phones.
            let expected = if guess == Guess::Predict { r.expected() } else { Vec::new() };
            out.extend(stream.guess(&r.tail(), r.heard(), &expected)?);
        }
        sink.write(out, &clock)?;
        busy += now.elapsed();
    }
    let now = Instant::now();
    clock.push_began = now;
    let mut out = Vec::new();
    match &mut phones {
        Phones::Timed(queue) => {
            if let Some(p) = queue.front()
                && p.end > clock.pushed + 0.01
            {
                bars.note(&format!(
                    "the audio ({:.2} s) ends before the phones ({:.2} s): the remaining {} phone(s) are synthesised too",
                    clock.pushed,
                    queue.back().map_or(p.end, |q| q.end),
                    queue.len()
                ));
            }
            for p in queue.drain(..) {
                out.extend(stream.push(p.phoneme, p.start, p.end)?);
            }
        }
        #[cfg(feature = "pocketsphinx")]
        Phones::Recognised(r) => {
            for p in r.finish()? {
                out.extend(stream.push(p.phoneme, p.start, p.end)?);
            }
            if let Some(path) = &args.cmn_state {
                save_mean(path, r.cepstral_mean(), bars)?;
            }
        }
    }
    if stream.horizon().is_none() {
        bail!(
            "no phones came out of the input ({:.2} s of audio), so there is nothing to animate",
            clock.pushed
        );
    }
    out.extend(stream.finish()?);
    sink.write(out, &clock)?;
    busy += now.elapsed();
    if let Some(serve) = sink.serve.take() {
        serve.finish(Duration::from_secs_f64(args.serve_linger));
    }
    if let (Some(path), Some(data)) = (&args.output, sink.keep.take()) {
        let rows = data.len() / sink.dim.max(1);
        let coefficients = Matrix::new(rows, sink.dim, data)?;
        let frames = triseme::stream::landmarks(&model, &coefficients)?;
        let animation =
            triseme_core::Animation { fps: options.fps, frames, coefficients: Some(coefficients) };
        crate::commands::about(triseme::export::write(&model, &animation, path), "writing", path)?;
    }
    let mut lat = std::mem::take(&mut sink.latency);
    if let Some(path) = &args.latencies {
        let text: String = lat.iter().map(|v| format!("{v:.3}\n")).collect();
        triseme::stages::formats::atomic::write_with(path, |w| w.write_all(text.as_bytes()))
            .with_context(|| format!("writing {}", path.display()))?;
    }
    lat.sort_by(f64::total_cmp);
    let audio_s = clock.pushed;
    eprintln!(
        "latency p50 {:.0} ms p95 {:.0} ms ({} clock, look-ahead {:.0} ms, guess {}, deadline {}; {} frames, {:.2} s of audio, {:.3} s busy = {:.3}× real time)",
        percentile(&lat, 50.0),
        percentile(&lat, 95.0),
        if paced { "wall" } else { "audio" },
        args.lookahead * 1e3,
        match guess {
            Guess::Off => "off".to_owned(),
            Guess::Tail =>
                format!("tail, averaged over {:.0} ms", args.average_guesses.min(args.lookahead) * 1e3),
            Guess::Predict =>
                format!("predict, averaged over {:.0} ms", args.average_guesses.min(args.lookahead) * 1e3),
        },
        args.deadline.0.map_or_else(|| "none".to_owned(), |d| format!("{:.0} ms", d * 1e3)),
        sink.frames,
        audio_s,
        busy.as_secs_f64(),
        busy.as_secs_f64() / audio_s.max(1e-9)
    );
    Ok(())
}

#[cfg(feature = "pocketsphinx")]
fn recogniser(args: &LiveArgs) -> Result<Phones> {
    let cepstral_mean = match &args.cmn_state {
        Some(path) if path.exists() => Some(load_mean(path)?),
        _ => None,
    };
    let options = triseme::stream::RecognizerOptions {
        lag_frames: args.recognizer_lag,
        cepstral_mean,
        ..Default::default()
    };
    Ok(Phones::Recognised(Box::new(triseme::stream::Recognizer::with_options(
        args.transcript.as_deref(),
        &options,
    )?)))
}

/// Reads a `--cmn-state` file: 13 numbers.
#[cfg(feature = "pocketsphinx")]
fn load_mean(path: &std::path::Path) -> Result<Vec<f64>> {
    let text =
        std::fs::read_to_string(path).with_context(|| format!("reading --cmn-state {}", path.display()))?;
    let values: Vec<f64> = text
        .split(|c: char| c.is_whitespace() || c == ',')
        .filter(|v| !v.is_empty())
        .map(|v| v.parse::<f64>().map_err(|_| v.to_owned()))
        .collect::<std::result::Result<_, _>>()
        .map_err(|bad| {
            anyhow::anyhow!(
                "{}: {bad:?} is not a number; a --cmn-state file holds the {} numbers of a cepstral mean that \
                 `triseme live --cmn-state` wrote (delete it to start from the acoustic model's mean)",
                path.display(),
                triseme::stream::CEPSTRA
            )
        })?;
    if values.len() != triseme::stream::CEPSTRA || values.iter().any(|v| !v.is_finite()) {
        bail!(
            "{}: a --cmn-state file holds {} finite numbers, this one has {}; delete it to start from the acoustic \
             model's mean",
            path.display(),
            triseme::stream::CEPSTRA,
            values.len()
        );
    }
    Ok(values)
}

/// Writes the recogniser's final cepstral mean to `--cmn-state`, atomically.
#[cfg(feature = "pocketsphinx")]
fn save_mean(path: &std::path::Path, mean: Option<Vec<f64>>, bars: &Bars) -> Result<()> {
    let Some(mean) = mean else {
        bars.note(&format!(
            "the recogniser did not report its cepstral mean, so {} was not updated",
            path.display()
        ));
        return Ok(());
    };
    let text: Vec<String> = mean.iter().map(|v| format!("{v:.3}")).collect();
    let text = format!("{}\n", text.join(" "));
    triseme::stages::formats::atomic::write_with(path, |w| w.write_all(text.as_bytes()))
        .with_context(|| format!("writing --cmn-state {}", path.display()))
}

#[cfg(not(feature = "pocketsphinx"))]
fn recogniser(_args: &LiveArgs) -> Result<Phones> {
    bail!(
        "phones from audio need the streaming recogniser, and this build has no PocketSphinx: rebuild with \
         `cargo build --release --features pocketsphinx` (Debian: libpocketsphinx-dev pocketsphinx-en-us), or give \
         the phone timing with --phones FILE"
    )
}
