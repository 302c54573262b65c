//! `triseme synth MODEL --batch LIST.tsv`: many outputs in one process, on all cores.
//!
//! The list has one output per line, fields separated by tabs:
//!
//! ```text
//! # KIND       INPUT                     OUTPUT         [TRANSCRIPT]
//! alignment    takes/line0001.TextGrid   out/0001.npy
//! text         bin blue at f two now     out/0002.glb
//! audio        takes/line0003.wav        out/0003.glb   bin blue at f two now
//! ```
//!
//! `alignment` reads a phone alignment (.TextGrid, .lab, .phn, .json), `text` types the
//! sentence with the model's duration model, `audio` force-aligns the transcript to the WAV.
//! Blank lines and lines starting with `#` are skipped; relative paths are relative to the
//! list's directory. The model is loaded once; the other `synth` options apply to every line.
//! A bad line (unreadable input, unknown word, unwritable output, a second line with the same
//! output) fails alone: the others are still written, the failures are listed with their line
//! numbers and causes at the end, and the exit status is non-zero when any line failed.

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};

use anyhow::{Context, Result, anyhow, bail};
use rayon::prelude::*;
use triseme::synth::{SynthOptions, Synthesizer};
use triseme::{Model, Progress};

use crate::SynthArgs;
use crate::progress::Bars;

/// Where one line's phones come from.
#[derive(Debug, Clone, PartialEq)]
enum Input {
    Alignment(PathBuf),
    Text(String),
    Audio { wav: PathBuf, transcript: String },
}

/// One line of the list.
#[derive(Debug, Clone, PartialEq)]
struct Line {
    number: usize,
    input: Input,
    output: PathBuf,
}

/// A line that failed, with why.
#[derive(Debug, Clone, PartialEq)]
struct Failure {
    number: usize,
    cause: String,
}

/// Parses the list: the lines to run, and the lines that are already bad.
fn parse(text: &str, base: &Path) -> (Vec<Line>, Vec<Failure>) {
    let resolve = |p: &str| {
        let p = PathBuf::from(p);
        if p.is_absolute() { p } else { base.join(p) }
    };
    let mut lines = Vec::new();
    let mut failures = Vec::new();
    let mut outputs: HashMap<PathBuf, usize> = HashMap::new();
    for (i, raw) in text.lines().enumerate() {
        let number = i + 1;
        let raw = raw.strip_suffix('\r').unwrap_or(raw);
        if raw.trim().is_empty() || raw.trim_start().starts_with('#') {
            continue;
        }
        let fields: Vec<&str> = raw.split('\t').map(str::trim).collect();
        let fail = |cause: String| Failure { number, cause };
        let parsed = match fields.as_slice() {
            ["alignment", input, output] if !input.is_empty() => {
                Ok((Input::Alignment(resolve(input)), *output))
            }
            ["text", sentence, output] if !sentence.is_empty() => {
                Ok((Input::Text((*sentence).to_owned()), *output))
            }
            ["audio", wav, output, transcript] if !wav.is_empty() && !transcript.is_empty() => {
                Ok((Input::Audio { wav: resolve(wav), transcript: (*transcript).to_owned() }, *output))
            }
            [kind @ ("alignment" | "text" | "audio"), ..] => Err(fail(format!(
                "{} tab-separated fields for {kind:?}; expected {} (KIND, INPUT, OUTPUT{})",
                fields.len(),
                if *kind == "audio" { 4 } else { 3 },
                if *kind == "audio" { ", TRANSCRIPT" } else { "" }
            ))),
            [kind, ..] => Err(fail(format!(
                "unknown kind {kind:?}; the first field is alignment, text or audio (fields are separated by tabs)"
            ))),
            [] => Err(fail("empty line".into())),
        };
        match parsed {
            Ok((_, "")) => failures.push(fail("the output path (third field) is empty".into())),
            Ok((input, output)) => {
                let output = resolve(output);
                if let Some(first) = outputs.get(&output) {
                    failures.push(fail(format!(
                        "{} is also the output of line {first}; each line needs its own output",
                        output.display()
                    )));
                } else {
                    outputs.insert(output.clone(), number);
                    lines.push(Line { number, input, output });
                }
            }
            Err(f) => failures.push(f),
        }
    }
    (lines, failures)
}

/// Runs one line: phones, synthesis, atomic write.
fn run_line(
    model: &Model,
    synth: &Synthesizer<'_>,
    args: &SynthArgs,
    options: &SynthOptions,
    phone_tier: &str,
    line: &Line,
) -> Result<()> {
    let phones = match &line.input {
        Input::Alignment(path) => triseme::corpus::read_alignment(path, phone_tier)?.0,
        Input::Text(text) => triseme::text::timing(model, text, args.rate, args.guess_unknown)?.alignment,
        Input::Audio { wav, transcript } => triseme::audio::align_file(wav, transcript)?.alignment,
    };
    let result = synth.synthesize(&phones, options)?;
    crate::commands::write_animation(model, &result.animation, &line.output)
}

/// `triseme synth MODEL --batch LIST`.
pub(crate) fn run(args: &SynthArgs, list: &Path, bars: &Bars) -> Result<()> {
    let started = std::time::Instant::now();
    let model = Model::load(&args.model)?;
    let config = model.config()?;
    let text = std::fs::read_to_string(list)
        .with_context(|| format!("reading the batch list {}", list.display()))?;
    let base = list.parent().map(Path::to_path_buf).unwrap_or_default();
    let (lines, mut failures) = parse(&text, &base);
    if lines.is_empty() && failures.is_empty() {
        bail!("{}: the batch list has no lines (one per output: KIND<TAB>INPUT<TAB>OUTPUT)", list.display());
    }
    // The rule is checked once, before any line (a bad rule is not a per-line failure).
    let first = crate::commands::synthesizer(&model, args.rule, &args.settings)?;
    let mode = crate::commands::resolve_mode(args.synthesis, args.average, &first, bars);
    let base = SynthOptions::mode(mode);
    let mut options = SynthOptions {
        fps: args.fps.unwrap_or(config.corpus.fps),
        cutoff_hz: if args.no_filter { None } else { args.cutoff.or(base.cutoff_hz) },
        expressions: args.expressions.clone(),
        ..base
    };
    if let Some(average) = args.average {
        options = options.with_average(average);
    }
    options = args.settings.apply(options).context("--set")?;
    drop(first);
    if triseme::audio::ALIGNER == "even" && lines.iter().any(|l| matches!(l.input, Input::Audio { .. })) {
        bars.note("this build has no PocketSphinx: the phones of audio lines are spread evenly over the speech (build with --features pocketsphinx for forced alignment)");
    }
    let total = lines.len() + failures.len();
    bars.stage("synthesising", Some(lines.len() as u64));
    let setup_failed = AtomicBool::new(false);
    let results: Vec<Option<Failure>> = lines
        .par_iter()
        .map_init(
            || crate::commands::synthesizer(&model, args.rule, &args.settings),
            |synth, line| {
                let outcome = match synth {
                    Ok(synth) => run_line(&model, synth, args, &options, &config.corpus.phone_tier, line),
                    Err(e) => {
                        setup_failed.store(true, Ordering::Relaxed);
                        Err(anyhow!("preparing the synthesizer: {e}"))
                    }
                };
                bars.advance(1);
                outcome.err().map(|e| Failure { number: line.number, cause: crate::error_chain(&e) })
            },
        )
        .collect();
    bars.finish();
    failures.extend(results.into_iter().flatten());
    failures.sort_by_key(|f| f.number);
    let written = total - failures.len();
    let secs = started.elapsed().as_secs_f64();
    bars.note(&format!(
        "{}: {written} of {total} lines written in {secs:.2} s ({:.0} lines/s, model loading included)",
        list.display(),
        written as f64 / secs.max(1e-9)
    ));
    if failures.is_empty() {
        return Ok(());
    }
    for f in &failures {
        eprintln!("{}:{}: {}", list.display(), f.number, f.cause);
    }
    bail!(
        "{} of {total} lines of {} failed (listed above); the other {written} were written",
        failures.len(),
        list.display()
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lines_are_parsed_and_bad_ones_named() {
        let text = "# comment\n\nalignment\ta.TextGrid\tout/a.npy\ntext\tbin blue\t/abs/b.glb\r\n\
                    audio\tc.wav\tc.glb\tbin blue\nvideo\tx\ty\ntext\tonly two\nalignment\td.lab\tout/a.npy\n\
                    audio\tc.wav\tc2.glb\n";
        let (lines, failures) = parse(text, Path::new("/list"));
        assert_eq!(
            lines,
            vec![
                Line {
                    number: 3,
                    input: Input::Alignment("/list/a.TextGrid".into()),
                    output: "/list/out/a.npy".into()
                },
                Line { number: 4, input: Input::Text("bin blue".into()), output: "/abs/b.glb".into() },
                Line {
                    number: 5,
                    input: Input::Audio { wav: "/list/c.wav".into(), transcript: "bin blue".into() },
                    output: "/list/c.glb".into()
                },
            ]
        );
        let numbers: Vec<usize> = failures.iter().map(|f| f.number).collect();
        assert_eq!(numbers, vec![6, 7, 8, 9]);
        assert!(failures[0].cause.contains("unknown kind \"video\""), "{:?}", failures[0]);
        assert!(failures[1].cause.contains("2 tab-separated fields"), "{:?}", failures[1]);
        assert!(failures[2].cause.contains("also the output of line 3"), "{:?}", failures[2]);
        assert!(failures[3].cause.contains("expected 4"), "{:?}", failures[3]);
    }
}
