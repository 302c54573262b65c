//! `cargo xtask bench live`: latency, real-time factor and peak memory of `triseme live` on
//! WAV files (issue 15, `docs/live.md`).
//!
//! Builds the release CLI with the `pocketsphinx` feature (unless `--phones-dir` gives timing
//! files instead of recognition), then runs, per WAV, under GNU time:
//! `triseme -q live MODEL --input WAV (--transcript TEXT | --phones DIR/UTT.TextGrid) --format none
//! --lookahead S [--realtime] --latencies FILE`, and pools every frame's latency. CPU per
//! second of audio is the whole process's (user + sys, model loading included) and, from
//! `live`'s own summary, the time spent on the stream alone.

use std::path::{Path, PathBuf};
use std::process::{Command, ExitCode, Stdio};

use anyhow::{Context, Result, bail, ensure};

use crate::args::Args;
use crate::bench::{cargo, parse_gnu_time, target_dir};
use crate::workspace_root;

/// Usage of `cargo xtask bench live`.
pub const USAGE: &str = "cargo xtask bench live --model MODEL.tsm --corpus DIR [--only LIST] [--phones-dir DIR] \
[--lookahead S] [--deadline S|none] [--recognizer-lag N] [--guess off|tail|predict] [--average-guesses S] \
[--no-carry-mean] [--realtime]\n\n\
Runs `triseme live --input DIR/audio/UTT.wav` on every utterance of DIR/manifest.tsv with audio (or those in \
LIST), with the manifest's transcript (recognition: needs the pocketsphinx feature) or the timing \
DIR2/UTT.TextGrid of --phones-dir, and prints the pooled latency percentiles, CPU per second of audio and \
peak memory. With recognition the files are one session: each run starts the recogniser's cepstral mean \
where the previous one left it (`live --cmn-state`, the first from the acoustic model's), unless \
--no-carry-mean.";

/// `(utt, text)` of every manifest row (`utt frames fps nan_frames has_audio text`).
fn manifest(path: &Path) -> Result<Vec<(String, String)>> {
    let text = std::fs::read_to_string(path).with_context(|| format!("reading {}", path.display()))?;
    let mut out = Vec::new();
    for (i, line) in text.lines().enumerate().skip(1) {
        let f: Vec<&str> = line.split('\t').collect();
        ensure!(f.len() >= 6, "{}:{}: expected 6 tab-separated fields", path.display(), i + 1);
        out.push((f[0].to_owned(), f[5].to_owned()));
    }
    Ok(out)
}

fn percentile(sorted: &[f64], p: f64) -> f64 {
    if sorted.is_empty() {
        return f64::NAN;
    }
    sorted[(((p / 100.0) * (sorted.len() - 1) as f64).round() as usize).min(sorted.len() - 1)]
}

/// Entry point (after `bench live`).
pub fn run(mut args: Args) -> Result<ExitCode> {
    let model = args.value("--model")?.context("--model MODEL.tsm is needed")?;
    let corpus = PathBuf::from(args.value("--corpus")?.context("--corpus DIR is needed")?);
    let only = args.value("--only")?;
    let phones_dir = args.value("--phones-dir")?.map(PathBuf::from);
    let lookahead = args.value("--lookahead")?.unwrap_or_else(|| "0.15".into());
    let lag = args.value("--recognizer-lag")?.unwrap_or_else(|| "10".into());
    let deadline = args.value("--deadline")?.unwrap_or_else(|| "none".into());
    let guess = args.value("--guess")?.unwrap_or_else(|| "tail".into());
    let average = args.value("--average-guesses")?.unwrap_or_else(|| "0.04".into());
    let carry = !args.flag("--no-carry-mean");
    let realtime = args.flag("--realtime");
    args.finish()?;
    let root = workspace_root();
    let mut build = Command::new(cargo());
    build.args(["build", "--release", "--quiet", "-p", "triseme-cli"]).current_dir(&root);
    if phones_dir.is_none() {
        build.args(["--features", "pocketsphinx"]);
    }
    let status = build.status().context("cannot run cargo build")?;
    ensure!(status.success(), "cargo build of triseme-cli failed ({status})");
    let bin = target_dir(&root).join("release").join("triseme");
    let rows = manifest(&corpus.join("manifest.tsv"))?;
    let wanted: Option<Vec<String>> = match &only {
        Some(list) => Some(
            std::fs::read_to_string(list)
                .with_context(|| format!("reading {list}"))?
                .lines()
                .map(|l| l.trim().to_owned())
                .filter(|l| !l.is_empty())
                .collect(),
        ),
        None => None,
    };
    let work = target_dir(&root).join("xtask-bench").join("live");
    std::fs::create_dir_all(&work).with_context(|| format!("creating {}", work.display()))?;
    let session = work.join("session.cmn");
    if session.exists() {
        std::fs::remove_file(&session).with_context(|| format!("removing {}", session.display()))?;
    }
    let (mut latencies, mut audio_s, mut cpu_s, mut busy_s, mut peak_kib, mut files) =
        (Vec::new(), 0.0, 0.0, 0.0, 0.0f64, 0usize);
    let mut example = String::new();
    for (utt, transcript) in &rows {
        let wav = corpus.join("audio").join(format!("{utt}.wav"));
        if !wav.is_file() || wanted.as_ref().is_some_and(|w| !w.contains(utt)) {
            continue;
        }
        let lat_file = work.join(format!("{utt}.latency"));
        let mut cmd = Command::new("/usr/bin/time");
        cmd.arg("-v").arg(&bin).args(["-q", "live", &model, "--input"]).arg(&wav);
        match &phones_dir {
            Some(dir) => {
                cmd.arg("--phones").arg(dir.join(format!("{utt}.TextGrid")));
            }
            None => {
                cmd.args(["--transcript", transcript, "--recognizer-lag", &lag]);
                cmd.args(["--guess", &guess, "--average-guesses", &average]);
                if carry {
                    cmd.arg("--cmn-state").arg(&session);
                }
            }
        }
        cmd.args(["--format", "none", "--lookahead", &lookahead, "--deadline", &deadline, "--latencies"])
            .arg(&lat_file);
        if realtime {
            cmd.arg("--realtime");
        }
        if example.is_empty() {
            example = format!("{cmd:?}");
        }
        let out = cmd.current_dir(&root).stdin(Stdio::null()).output().context("cannot run /usr/bin/time")?;
        let err = String::from_utf8_lossy(&out.stderr);
        if !out.status.success() {
            bail!("{}: triseme live failed:\n{err}", utt);
        }
        let time = parse_gnu_time(&err).with_context(|| format!("{}: no GNU time report", utt))?;
        let summary = err.lines().find(|l| l.starts_with("latency p50")).context("no latency line")?;
        // "... {audio} s of audio, {busy} s busy = ..."
        let num_before = |key: &str| -> Option<f64> {
            let i = summary.find(key)?;
            summary[..i].split_whitespace().last()?.parse().ok()
        };
        let (a, b) =
            (num_before(" s of audio").context("audio seconds")?, num_before(" s busy").context("busy")?);
        audio_s += a;
        busy_s += b;
        cpu_s += time.cpu_s;
        peak_kib = peak_kib.max(time.max_rss_kib);
        files += 1;
        let text = std::fs::read_to_string(&lat_file)?;
        latencies.extend(text.lines().filter_map(|l| l.parse::<f64>().ok()));
    }
    ensure!(files > 0, "no utterance with audio found under {}", corpus.display());
    latencies.sort_by(f64::total_cmp);
    println!("files\t{files}\naudio\t{audio_s:.1} s\nframes\t{}", latencies.len());
    println!(
        "latency\tp50 {:.0} ms\tp95 {:.0} ms\tmax {:.0} ms ({} clock)",
        percentile(&latencies, 50.0),
        percentile(&latencies, 95.0),
        latencies.last().copied().unwrap_or(f64::NAN),
        if realtime { "wall" } else { "audio" }
    );
    println!(
        "cpu per second of audio\t{:.3} (whole process)\t{:.3} (stream only)",
        cpu_s / audio_s,
        busy_s / audio_s
    );
    println!("peak memory\t{:.1} MiB", peak_kib / 1024.0);
    println!("command (first file)\t{example}");
    Ok(ExitCode::SUCCESS)
}
