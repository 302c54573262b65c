//! `triseme`: build a nonlinear viseme model from a talking-face corpus, inspect it, and
//! synthesise mouth motion with it.

mod alignment_args;
mod batch;
mod commands;
mod guard;
mod live;
mod progress;
mod rig;
mod serve;
mod values;

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use anyhow::{Context, Result};
use clap::{Parser, Subcommand};
use triseme::{BuildConfig, Model};

use crate::progress::Bars;

/// Data-driven 3D visual speech synthesis (Bargmann, Blanz & Seidel: a nonlinear viseme model
/// for triphone-based speech synthesis).
#[derive(Parser)]
#[command(name = "triseme", version, about, long_about = None)]
struct Cli {
    /// No progress bars and no notes.
    #[arg(long, short, global = true)]
    quiet: bool,
    #[command(subcommand)]
    command: Command,
}

// Parsed once per process; boxing the larger argument structs would only add indirection.
#[allow(clippy::large_enum_variant)]
#[derive(Subcommand)]
enum Command {
    /// Build a model from a corpus directory (NPY landmarks + TextGrid/HTK/JSON alignments).
    Build {
        /// The corpus directory (e.g. fixtures/grid-s1).
        corpus: PathBuf,
        /// Where to write the model bundle.
        #[arg(short, long, default_value = "model.tsm")]
        output: PathBuf,
        /// A TOML build configuration (default: CORPUS/triseme.toml if present, else built-in defaults).
        #[arg(long)]
        config: Option<PathBuf>,
        /// Print the effective configuration and exit.
        #[arg(long)]
        print_config: bool,
        /// Leave these utterances out (a file with one name per line), e.g. a held-out set.
        #[arg(long)]
        exclude: Option<PathBuf>,
        /// Leave out the last N utterances, or P% of them (e.g. 10%), of the corpus's
        /// manifest.tsv (else in name order): the set `eval --holdout` evaluates.
        #[arg(long, conflicts_with = "exclude", value_parser = values::holdout)]
        holdout: Option<triseme::holdout::Holdout>,
        /// Refuse to build when anything would be skipped or ignored (an entry of the corpus that
        /// is not an utterance, a missing topology file, an utterance left out of the model).
        #[arg(long)]
        strict: bool,
    },
    /// Print a model's viseme table in the layout of the paper's Table 1.
    Table1 {
        /// The model bundle.
        model: PathBuf,
        /// Print `phoneme<TAB>quartet` rows (the format of fixtures/paper/table1.tsv) instead.
        #[arg(long)]
        tsv: bool,
        /// Only the phonemes learned from the corpus (no fallbacks).
        #[arg(long)]
        learned: bool,
        /// Print how sure each learned quartet is instead: a bootstrap of the viseme samples on
        /// the model's own star (share of resamples giving the same quartet, within one digit,
        /// 95 % interval per digit).
        #[arg(long, conflicts_with = "tsv")]
        stability: bool,
        /// Bootstrap resamples behind the `?` marks and --stability (0: no marks).
        #[arg(long, default_value_t = triseme::stability::DEFAULT_RESAMPLES)]
        resamples: usize,
    },
    /// Synthesise mouth motion for a new utterance.
    Synth(SynthArgs),
    /// Resynthesise every utterance of a held-out corpus and compare with the recording.
    Eval(EvalArgs),
    /// The newcomer's tour: build a model from the bundled GRID subset, synthesise a new sentence,
    /// and write the animation, previews and figures into a folder.
    Demo {
        /// Output folder.
        #[arg(short, long, default_value = "out")]
        output: PathBuf,
        /// The corpus to build from.
        #[arg(long, default_value = "fixtures/grid-s1")]
        corpus: PathBuf,
        /// The sentence to synthesise.
        #[arg(long, default_value = "place green with j seven again")]
        text: String,
    },
    /// Figures of a model (the paper's Fig. 2-7), PNG and SVG.
    Analyze {
        /// The model bundle.
        model: PathBuf,
        /// Output folder.
        #[arg(short, long, default_value = "figures")]
        output: PathBuf,
    },
    /// Software-render an animation (.npy, T×P×3, the corpus's convention): a GIF or a PNG folder.
    Render {
        /// The animation.
        animation: PathBuf,
        /// The mesh topology (OBJ; vertex i = landmark i).
        #[arg(long)]
        topology: PathBuf,
        /// Output: preview.gif, or a folder for PNGs.
        #[arg(short, long)]
        output: PathBuf,
        /// Ground truth to show below (same layout as the animation).
        #[arg(long)]
        side_by_side: Option<PathBuf>,
        /// Frames per second.
        #[arg(long, default_value_t = 25.0, allow_negative_numbers = true, value_parser = values::positive)]
        fps: f64,
    },
    /// Write a self-contained HTML page that plays a .glb animation (in sync with audio if given).
    View {
        /// The animation (.glb).
        animation: PathBuf,
        /// Audio to play with it (WAV).
        #[arg(long)]
        audio: Option<PathBuf>,
        /// Rhubarb mouth cues of the same animation (TSV, as `synth --format rhubarb` writes):
        /// the page shows the current mouth shape next to the face.
        #[arg(long)]
        cues: Option<PathBuf>,
        /// Output page.
        #[arg(short, long, default_value = "view.html")]
        output: PathBuf,
        /// Page title.
        #[arg(long, default_value = "triseme")]
        title: String,
    },
    /// Force-align a transcript to a WAV file and write a TextGrid (tiers words, phones); without
    /// --transcript, recognise the phones (needs the pocketsphinx feature).
    Align {
        /// The audio (any sample rate and channel count).
        audio: PathBuf,
        /// The words spoken (without it, the phones are recognised from the audio alone).
        #[arg(long)]
        transcript: Option<String>,
        /// Without --transcript: words (word recognition, then forced alignment of the words) or
        /// phones (phone decoding with the phone language model); see docs/align.md.
        #[arg(long, default_value_t = triseme::audio::Recognizer::DEFAULT, conflicts_with = "transcript")]
        recognizer: triseme::audio::Recognizer,
        /// Output TextGrid.
        #[arg(short, long)]
        output: PathBuf,
    },
    /// Run one analysis stage alone on an N×D point set (NPY, f32 or f64).
    #[command(subcommand)]
    Embed(EmbedCommand),
    /// Animate a glTF rig (.glb) whose morph targets have ARKit names with synthesised lip sync.
    Retarget(rig::RetargetArgs),
    /// Stream lip sync from live audio (stdin PCM or --input WAV): frames as JSON lines as soon as they are final.
    Live(live::LiveArgs),
}

#[derive(Subcommand)]
enum EmbedCommand {
    /// Standard LLE (Roweis & Saul) with a sparse eigen-solver: N×D in, N×d out.
    Lle {
        /// Neighbours per point.
        #[arg(long, default_value_t = 6)]
        neighbors: usize,
        /// Output dimension.
        #[arg(long, default_value_t = 6)]
        dim: usize,
        /// Regularisation of the local weights (scikit-learn's convention).
        #[arg(long, default_value_t = 1e-3)]
        reg: f64,
        /// Input points.
        input: PathBuf,
        /// Output coordinates (written with the input's float type).
        output: PathBuf,
    },
    /// PCA: N×D in, N×K coefficients out.
    Pca {
        /// Number of components.
        #[arg(long)]
        dim: usize,
        /// Input points.
        input: PathBuf,
        /// Output coefficients (written with the input's float type).
        output: PathBuf,
    },
}

#[derive(clap::Args)]
struct SynthArgs {
    /// The model bundle.
    model: PathBuf,
    /// The target timing: an alignment file of MFA, P2FA/FAVE, (Web)MAUS, SPPAS, Gentle, HTK/HTS,
    /// Festival, TIMIT, TTS phone timings or triseme (format detected; docs/formats.md).
    /// One of --alignment, --text, --audio is needed.
    #[arg(long, conflicts_with_all = ["text", "audio"])]
    alignment: Option<PathBuf>,
    #[command(flatten)]
    read: alignment_args::AlignmentArgs,
    /// Many outputs in one process, on all cores: a tab-separated list, one line per output
    /// (`alignment|text|audio<TAB>INPUT<TAB>OUTPUT[<TAB>TRANSCRIPT]`, see the README).
    #[arg(long, conflicts_with_all = ["alignment", "text", "audio", "timing", "output"])]
    batch: Option<PathBuf>,
    /// Synthesise this text: words through the CMU dictionary, durations from the model.
    #[arg(long, conflicts_with = "audio")]
    text: Option<String>,
    /// Synthesise this audio (WAV): the transcript is force-aligned to it, or without
    /// --transcript the phones are recognised from it (needs the pocketsphinx feature).
    #[arg(long)]
    audio: Option<PathBuf>,
    /// The words spoken in --audio.
    #[arg(long, requires = "audio")]
    transcript: Option<String>,
    /// For --audio without --transcript: words (word recognition, then forced alignment) or
    /// phones (phone decoding); see docs/align.md.
    #[arg(long, default_value_t = triseme::audio::Recognizer::DEFAULT, conflicts_with = "transcript")]
    recognizer: triseme::audio::Recognizer,
    /// Speaking rate for --text (2 = twice as fast).
    #[arg(long, default_value_t = 1.0, allow_negative_numbers = true)]
    rate: f64,
    /// For --text: pronounce words missing from the dictionary by letter-to-sound rules.
    #[arg(long)]
    guess_unknown: bool,
    /// Also write the timing used (TextGrid with words and phones tiers).
    #[arg(long)]
    timing: Option<PathBuf>,
    /// Output, by extension: .glb (glTF mesh with morph-target animation), .npy (T×P×3
    /// landmarks, the corpus's convention), .csv (face-PCA coefficients), a directory (or a
    /// path without extension) for one OBJ per frame, or .tsv (Rhubarb mouth cues); see --format.
    #[arg(short, long, required_unless_present = "batch")]
    output: Option<PathBuf>,
    /// Write character output instead: rhubarb (TSV), rhubarb-json, rhubarb-xml, arkit (Live
    /// Link Face CSV of the 52 ARKit blendshapes). Default: by extension.
    #[arg(long)]
    format: Option<triseme::rig::CharacterFormat>,
    /// Rhubarb's extended mouth shapes to use (any of G, H, X; "" for the basic six).
    #[arg(long, default_value = "GHX")]
    extended_shapes: String,
    /// Shortest mouth cue in seconds (shorter ones merge into a neighbour; closures are kept).
    #[arg(long, default_value_t = triseme_rig::rhubarb::DEFAULT_MIN_CUE)]
    min_cue: f64,
    /// Output frames per second (default: the corpus's).
    #[arg(long, allow_negative_numbers = true, value_parser = values::positive)]
    fps: Option<f64>,
    /// Substitution rule (any case): quartet = the learned viseme quartets, pca = distance in
    /// lip-PCA space, classes = MPEG-4 viseme classes, exact = the same phonemes only. Where a
    /// rule accepts no recorded triphone, any rule falls back to the same centre phoneme in other
    /// contexts, then to the neutral face (docs/selection.md).
    #[arg(long, default_value = "quartet", value_parser = values::Rule)]
    rule: triseme::RuleKind,
    /// Low-pass cut-off in Hz (default: the synthesis method's, 10 hybrid, 8 averaged and paper).
    #[arg(long, allow_negative_numbers = true)]
    cutoff: Option<f64>,
    /// Turn the low-pass filter off.
    #[arg(long)]
    no_filter: bool,
    /// Synthesis method: hybrid (default: recorded units blended with the model's learned target
    /// trajectory), averaged (the 24 best units averaged, the previous default) or paper (one
    /// optimal triphone sequence).
    #[arg(long, ignore_case = true)]
    synthesis: Option<triseme::SynthMode>,
    /// Average this many recorded units per slot (default 16 in the hybrid synthesis, 24 in the
    /// averaged one; 1 without --synthesis = paper).
    #[arg(long)]
    average: Option<usize>,
    /// Override synthesis settings, `key=value,…`: average, cutoff, same-quartet, and for the
    /// hybrid synthesis blend, gain, detail, closure (docs/synthesis.md), e.g. `gain=1.1,detail=0.3`.
    #[arg(long = "set", value_name = "SETTINGS", default_value = "")]
    settings: triseme::tuning::Overrides,
    /// Apply an expression: NAME:INTENSITY@START-END (seconds); repeatable.
    #[arg(long = "expression", value_parser = triseme::synth::parse_expression_use)]
    expressions: Vec<triseme::stages::animation::ExpressionUse>,
    /// Refuse timings longer than this many output frames (memory is sized before synthesis).
    #[arg(long, default_value_t = guard::DEFAULT_MAX_FRAMES)]
    max_frames: usize,
}

#[derive(clap::Args)]
struct EvalArgs {
    /// The model bundle.
    model: PathBuf,
    /// The held-out corpus directory.
    #[arg(long)]
    corpus: PathBuf,
    /// Only these utterances (a file with one name per line).
    #[arg(long)]
    only: Option<PathBuf>,
    #[command(flatten)]
    tiers: alignment_args::TierArgs,
    /// Only the last N utterances, or P% of them (e.g. 10%), of the corpus's manifest.tsv (else
    /// in name order): the set `build --holdout` leaves out.
    #[arg(long, conflicts_with = "only", value_parser = values::holdout)]
    holdout: Option<triseme::holdout::Holdout>,
    /// Rules to evaluate, comma-separated (any case).
    #[arg(long, value_delimiter = ',', default_value = values::ALL_RULES, value_parser = values::Rule)]
    rules: Vec<triseme::RuleKind>,
    /// Also print every utterance.
    #[arg(long)]
    per_utterance: bool,
    /// Synthesis methods (comma-separated): every rule runs under the first; the others run
    /// with the quartet rule and are named after the method.
    #[arg(long, value_delimiter = ',', ignore_case = true, default_values_t = triseme::SynthMode::ALL.to_vec())]
    synthesis: Vec<triseme::SynthMode>,
    /// Also train and score learned baselines on the model's own recordings: `window` = the
    /// sliding-window regressors (ridge, 11-frame input; MLP 2×1024, 15-frame input), after
    /// Taylor et al. 2017.
    #[arg(long, value_delimiter = ',')]
    baseline: Vec<String>,
    /// Bootstrap resamples of the utterances for the 95 % intervals (0 = none).
    #[arg(long, default_value_t = 1000)]
    bootstrap: usize,
    /// Average this many recorded units per slot (default 16 hybrid, 24 averaged).
    #[arg(long)]
    average: Option<usize>,
    /// Low-pass cut-off in Hz (default: each synthesis method's, 10 hybrid, 8 averaged and paper).
    #[arg(long, allow_negative_numbers = true)]
    cutoff: Option<f64>,
    /// Also score the hybrid synthesis (quartet rule) with these settings, `key=value,…` as in
    /// `synth --set`; repeatable, each named `hybrid[SETTINGS]` in the report.
    #[arg(long = "variant", value_name = "SETTINGS")]
    variants: Vec<triseme::tuning::Overrides>,
    /// Write the full report as JSON.
    #[arg(long)]
    json: Option<PathBuf>,
}

fn load_config(corpus: &Path, explicit: Option<&Path>) -> Result<BuildConfig> {
    let default = corpus.join("triseme.toml");
    match explicit {
        Some(p) => Ok(BuildConfig::read(p)?),
        None if default.is_file() => Ok(BuildConfig::read(&default)?),
        None => Ok(BuildConfig::default()),
    }
}

fn run(cli: Cli) -> Result<()> {
    let bars = Bars::new(cli.quiet);
    guard::check(&cli.command)?;
    match cli.command {
        Command::Build { corpus, output, config, print_config, exclude, holdout, strict } => {
            let config_origin = config.as_ref().map_or_else(
                || corpus.join("triseme.toml").display().to_string(),
                |c| c.display().to_string(),
            );
            let config = load_config(&corpus, config.as_deref())?;
            if print_config {
                print!("{}", config.to_toml());
                return Ok(());
            }
            let start = std::time::Instant::now();
            triseme::Progress::stage(&bars, "loading corpus", None);
            let mut data = commands::about(
                triseme::corpus::load(&corpus, &config.corpus, &|| {}),
                "loading the corpus",
                &corpus,
            )?;
            if let Some(list) = exclude {
                let names = read_list(&list)?;
                let total = data.utterances.len();
                data = data.split(&names)?.0;
                if data.utterances.is_empty() {
                    anyhow::bail!(
                        "{}: excludes all {total} utterances of {}, so nothing is left to build from; exclude fewer",
                        list.display(),
                        corpus.display()
                    );
                }
            }
            let mut ignored: Vec<String> = data.skipped.iter().map(|s| format!("{s}; skipped")).collect();
            ignored.extend(config.validate_for_corpus(&config_origin, &data)?);
            if strict && let Some(first) = ignored.first() {
                anyhow::bail!(
                    "{}; --strict refuses to skip it ({} item(s) in all; without --strict each is skipped with a note)",
                    first.trim_end_matches("; skipped"),
                    ignored.len()
                );
            }
            for item in &ignored {
                triseme::Progress::note(&bars, item);
            }
            if let Some(h) = holdout {
                let names = triseme::holdout::select(&data, h)?;
                data = data.split(&names)?.0;
            }
            let (model, report) = triseme::build(&data, &config, &bars)?;
            bars.finish();
            if strict && !report.skipped_utterances.is_empty() {
                anyhow::bail!(
                    "{} utterance(s) would be left out of the model (frames that could not be filled): {} (--strict)",
                    report.skipped_utterances.len(),
                    report.skipped_utterances.join(", ")
                );
            }
            commands::about(model.save(&output), "writing", &output)?;
            if !cli.quiet {
                eprintln!(
                    "built {} from {} utterances ({} frames) in {:.2} s",
                    output.display(),
                    report.utterances,
                    report.frames,
                    start.elapsed().as_secs_f64()
                );
                eprintln!(
                    "  registration: stable landmarks move by a median of {:.3} px; {} frames filled, {} unfilled",
                    report.stable_median_px, report.filled_frames, report.unfilled_frames
                );
                eprintln!(
                    "  face PCA: {} components explain {:.1}% (fitted on every {}th frame, {} samples); lip PCA: {:.1}%",
                    report.face_components,
                    100.0 * report.face_explained,
                    report.face_subsample.0,
                    report.face_subsample.1,
                    100.0 * report.lip_explained
                );
                eprintln!(
                    "  thinning: k = {:.4} ({}), {} of {} samples kept",
                    model.thinning.threshold,
                    if model.thinning.automatic { "knee of the decay curve" } else { "fixed" },
                    model.thinning.kept,
                    model.thinning.samples
                );
                eprintln!(
                    "  star: axis populations {:?}; {}; {} phonemes learned, {} triphones",
                    model.star.axes.iter().map(|a| a.population).collect::<Vec<_>>(),
                    values::dropped_branches(
                        &model.star.dropped.iter().map(|b| b.population).collect::<Vec<_>>()
                    ),
                    model.learned.len(),
                    report.triphones
                );
                for w in triseme::stability::warnings(&model, &report) {
                    eprintln!("warning: {w}");
                }
                let secs: Vec<String> = report.seconds.iter().map(|(n, s)| format!("{n} {s:.2}s")).collect();
                eprintln!("  time: {}", secs.join(", "));
                if let Some(t) = report.target_seconds {
                    eprintln!(
                        "  the target predictor trained for {t:.2}s, beside the stages from the lip PCA on (\"the rest\" is its time after them)"
                    );
                }
            }
        }
        Command::Table1 { model, tsv, learned, stability, resamples } => {
            commands::table1(&model, tsv, learned, stability, resamples)?
        }
        Command::Synth(args) => commands::synth(args, &bars)?,
        Command::Eval(args) => commands::eval(args, &bars)?,
        Command::Embed(cmd) => commands::embed(cmd, &bars)?,
        Command::Retarget(args) => rig::retarget(args, &bars)?,
        Command::Live(args) => live::run(args, &bars)?,
        Command::View { animation, audio, cues, output, title } => {
            let info = triseme_view::write_page_from_files_with(
                &output,
                &animation,
                audio.as_deref(),
                cues.as_deref(),
                &title,
            )?;
            triseme::Progress::note(
                &bars,
                &format!("{}: {} bytes, works offline; open it in a browser", output.display(), info.bytes),
            );
        }
        Command::Demo { output, corpus, text } => commands::demo(&output, &corpus, &text, &bars)?,
        Command::Analyze { model, output } => {
            let m = Model::load(&model)?;
            let files = triseme::figures::write_all(&m, &output)?;
            let mut out = String::new();
            for f in files {
                out.push_str(&format!("{}\n", f.display()));
            }
            print_stdout(&out)?;
        }
        Command::Render { animation, topology, output, side_by_side, fps } => {
            let mesh = triseme::stages::formats::read_obj(&topology)?;
            let anim = triseme::stages::formats::read_npy_landmarks(&animation)?;
            let truth =
                side_by_side.as_deref().map(triseme::stages::formats::read_npy_landmarks).transpose()?;
            triseme::preview::write(
                &mesh.triangles,
                &anim,
                truth.as_ref(),
                triseme::stages::render::Convention::GRID,
                fps,
                &output,
            )?;
            triseme::Progress::note(&bars, &format!("{}: {} frames", output.display(), anim.frames()));
        }
        Command::Align { audio, transcript, recognizer, output } => {
            let Some(transcript) = transcript else {
                return commands::recognize(&audio, recognizer, &output, &bars);
            };
            let aligned = triseme::audio::align_file(&audio, &transcript)?;
            triseme::stages::formats::write_alignment_textgrid(
                &output,
                &aligned.alignment,
                Some(&aligned.words),
                triseme::stages::formats::TextGridFormat::Long,
            )?;
            triseme::Progress::note(
                &bars,
                &format!(
                    "{}: {} phones, {} words ({} aligner)",
                    output.display(),
                    aligned.alignment.len(),
                    aligned.words.iter().filter(|w| !w.word.is_empty()).count(),
                    triseme::audio::ALIGNER
                ),
            );
        }
    }
    Ok(())
}

/// Names, one per line (blank lines and `#` comments ignored).
fn read_list(path: &Path) -> Result<Vec<String>> {
    let text = std::fs::read_to_string(path).with_context(|| format!("reading {}", path.display()))?;
    Ok(text
        .lines()
        .map(str::trim)
        .filter(|l| !l.is_empty() && !l.starts_with('#'))
        .map(str::to_owned)
        .collect())
}

/// Writes to stdout, treating a closed pipe (`| head`) as success.
fn print_stdout(text: &str) -> Result<()> {
    use std::io::Write;
    match std::io::stdout().lock().write_all(text.as_bytes()) {
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => Ok(()),
        r => Ok(r?),
    }
}

fn main() -> ExitCode {
    guard::install_signal_cleanup();
    match run(Cli::parse()) {
        Ok(()) => ExitCode::SUCCESS,
        Err(_) if triseme::stages::formats::atomic::interrupted() => {
            // The SIGINT/SIGTERM handler removed this write's temporary and is about to exit
            // with 128 + the signal; the write's own error is a consequence, not news.
            std::thread::sleep(std::time::Duration::from_secs(5));
            ExitCode::from(130)
        }
        Err(e) => {
            eprintln!("error: {}", error_chain(&e));
            ExitCode::FAILURE
        }
    }
}

/// The error and its causes joined by `: `, leaving out a cause whose text the message before
/// it already contains (the library errors show their I/O cause in their own message and also
/// expose it as `source()`, which `{:#}` would print a second time).
fn error_chain(e: &anyhow::Error) -> String {
    let mut text = String::new();
    for cause in e.chain() {
        let part = cause.to_string();
        if text.is_empty() {
            text = part;
        } else if !text.contains(&part) {
            text.push_str(": ");
            text.push_str(&part);
        }
    }
    text
}
