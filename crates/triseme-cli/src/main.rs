//! `triseme`: build a nonlinear viseme model from a talking-face corpus, inspect it, and
//! synthesise mouth motion with it.

mod progress;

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
    },
    /// Print a model's viseme table in the layout of the paper's Table 1.
    Table1 {
        /// The model bundle.
        model: PathBuf,
    },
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
    match cli.command {
        Command::Build { corpus, output, config, print_config } => {
            let config = load_config(&corpus, config.as_deref())?;
            if print_config {
                print!("{}", config.to_toml());
                return Ok(());
            }
            let start = std::time::Instant::now();
            triseme::Progress::stage(&bars, "loading corpus", None);
            let data = triseme::corpus::load(&corpus, &config.corpus, &|| {})
                .with_context(|| format!("loading the corpus {}", corpus.display()))?;
            let (model, report) = triseme::build(&data, &config, &bars)?;
            bars.finish();
            model.save(&output).with_context(|| format!("writing {}", output.display()))?;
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
                    "  star: axis populations {:?}, {} dropped branch(es); {} phonemes learned, {} triphones",
                    model.star.axes.iter().map(|a| a.population).collect::<Vec<_>>(),
                    model.star.dropped.len(),
                    model.learned.len(),
                    report.triphones
                );
                let secs: Vec<String> = report.seconds.iter().map(|(n, s)| format!("{n} {s:.2}s")).collect();
                eprintln!("  time: {}", secs.join(", "));
            }
        }
        Command::Table1 { model } => {
            let m = Model::load(&model)?;
            print!("{}", m.table1());
            println!("(† no samples in the corpus: the paper's Table 1 quartet; ‡ PIT)");
        }
    }
    Ok(())
}

fn main() -> ExitCode {
    match run(Cli::parse()) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::FAILURE
        }
    }
}
