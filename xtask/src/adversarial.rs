//! `cargo xtask adversarial`: bad inputs of every class of issue 14, run against the release
//! `triseme` binary the way an adversary would, each case under `ulimit -v 4000000` (about
//! 3.8 GiB of address space) and a time limit. For every case it asserts:
//!
//! * no panic, no abort, no kill (by the memory limit, a signal or the time limit);
//! * the outcome the case expects (an error whose first line contains the given words, which
//!   name the file or option and what to do; or success);
//! * no input changed: every file under the case's folder and the shared model and corpus is
//!   hashed (SHA-256) before and after;
//! * no partial or stale output: no hidden temporary left anywhere, no output after a failure,
//!   an OBJ sequence holds exactly the new frames;
//! * every skipped item named: the notes name each entry the case planted.
//!
//! The classes are the issue's: 1 config vs corpus, 2 bounded memory, 3 inputs never
//! overwritten, 4 output formats and stale files, 5 silent skips, 6 outliers, 8 signals,
//! 9 WAV and bundle headers, 10 misleading messages, 11 accepted nonsense (7, the audio offset,
//! belongs to the interop suite).

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::{Command, ExitCode, Stdio};
use std::time::{Duration, Instant};

use anyhow::{Context, Result, ensure};
use sha2::{Digest, Sha256};

use crate::args::Args;

/// Usage text.
pub const USAGE: &str = "cargo xtask adversarial [--only SUBSTRING] [--keep]

Builds the release CLI and runs the adversarial cases of issue 14 against it, each under
`ulimit -v 4000000` and a time limit, in target/adversarial/. --only runs the cases whose name
contains SUBSTRING; --keep leaves the case folders for inspection.";

/// Address-space limit per case, KiB (`ulimit -v`).
pub const MEMORY_LIMIT_KB: u64 = 4_000_000;

/// Wall-clock limit per case.
pub const TIME_LIMIT: Duration = Duration::from_secs(60);

/// What a case expects.
#[derive(Debug, Clone)]
enum Expect {
    /// Failure; the first `error:` line contains every one of these.
    Fail(Vec<String>),
    /// Success; stderr contains every one of these (notes naming skipped items).
    Ok(Vec<String>),
}

struct Case {
    class: u8,
    name: &'static str,
    args: Vec<String>,
    expect: Expect,
    /// Outputs that must exist after success (files or OBJ folders with this many frames).
    outputs: Vec<(PathBuf, Option<usize>)>,
    /// Send this signal once a hidden temporary appears in the folder.
    signal: Option<&'static str>,
}

fn fail(words: &[&str]) -> Expect {
    Expect::Fail(words.iter().map(|w| w.to_string()).collect())
}

fn ok(words: &[&str]) -> Expect {
    Expect::Ok(words.iter().map(|w| w.to_string()).collect())
}

fn p(path: &Path) -> String {
    path.display().to_string()
}

fn sv(args: &[&str]) -> Vec<String> {
    args.iter().map(|a| a.to_string()).collect()
}

/// SHA-256 of every regular file under `dir` (links not followed), by path.
fn hash_tree(dir: &Path, out: &mut BTreeMap<PathBuf, [u8; 32]>) -> Result<()> {
    let Ok(entries) = std::fs::read_dir(dir) else { return Ok(()) };
    for e in entries {
        let path = e?.path();
        let meta = std::fs::symlink_metadata(&path)?;
        if meta.is_dir() {
            hash_tree(&path, out)?;
        } else if meta.is_file() {
            let bytes = std::fs::read(&path).with_context(|| format!("reading {}", path.display()))?;
            out.insert(path, Sha256::digest(&bytes).into());
        }
    }
    Ok(())
}

/// Hidden temporaries (`.NAME.XXXXXX.tmp`, `.NAME.*.old`) under `dir`.
fn temporaries(dir: &Path, out: &mut Vec<PathBuf>) {
    let Ok(entries) = std::fs::read_dir(dir) else { return };
    for e in entries.flatten() {
        let path = e.path();
        let name = e.file_name().to_string_lossy().into_owned();
        if name.starts_with('.') && (name.ends_with(".tmp") || name.ends_with(".old")) {
            out.push(path.clone());
        }
        if std::fs::symlink_metadata(&path).is_ok_and(|m| m.is_dir()) {
            temporaries(&path, out);
        }
    }
}

fn copy_dir(from: &Path, to: &Path) -> Result<()> {
    std::fs::create_dir_all(to)?;
    for e in std::fs::read_dir(from)? {
        let e = e?;
        let target = to.join(e.file_name());
        if e.file_type()?.is_dir() {
            copy_dir(&e.path(), &target)?;
        } else {
            std::fs::copy(e.path(), &target)?;
        }
    }
    Ok(())
}

/// A little-endian NPY's shape and its f32 data (the CLI writes `<f4`).
fn read_npy_f32(path: &Path) -> Result<(Vec<usize>, Vec<f32>)> {
    let bytes = std::fs::read(path)?;
    ensure!(bytes.len() > 10 && &bytes[..6] == b"\x93NUMPY", "{}: not an NPY", path.display());
    let header_len = u16::from_le_bytes([bytes[8], bytes[9]]) as usize;
    let header = String::from_utf8_lossy(&bytes[10..10 + header_len]).into_owned();
    ensure!(header.contains("'<f4'"), "{}: not float32: {header}", path.display());
    let shape_text = header.split("'shape': (").nth(1).and_then(|s| s.split(')').next()).unwrap_or("");
    let shape: Vec<usize> = shape_text.split(',').filter_map(|s| s.trim().parse().ok()).collect();
    let data: Vec<f32> = bytes[10 + header_len..]
        .chunks_exact(4)
        .map(|c| f32::from_le_bytes([c[0], c[1], c[2], c[3]]))
        .collect();
    ensure!(data.len() == shape.iter().product::<usize>(), "{}: truncated NPY", path.display());
    Ok((shape, data))
}

/// A 16-bit mono WAV at `rate` Hz: `seconds` of a 220 Hz tone with some noise, with `extra`
/// chunks (padded as RIFF requires) before `data`. `tag`/`bits` override the fmt chunk.
fn wav(rate: u32, seconds: f64, extra: &[(&[u8; 4], &[u8])], tag: u16, bits: u16) -> Vec<u8> {
    let n = (rate as f64 * seconds) as usize;
    let mut data = Vec::with_capacity(2 * n);
    for i in 0..n {
        let t = i as f64 / rate.max(1) as f64;
        let v = (0.3 * (2.0 * std::f64::consts::PI * 220.0 * t).sin() * 32767.0) as i16 ^ ((i % 7) as i16);
        data.extend_from_slice(&v.to_le_bytes());
    }
    let mut chunks = Vec::new();
    for (id, body) in extra {
        chunks.extend_from_slice(*id);
        chunks.extend_from_slice(&(body.len() as u32).to_le_bytes());
        chunks.extend_from_slice(body);
        if body.len() % 2 == 1 {
            chunks.push(0);
        }
    }
    let mut v = Vec::new();
    v.extend_from_slice(b"RIFF");
    v.extend_from_slice(&((4 + 24 + chunks.len() + 8 + data.len()) as u32).to_le_bytes());
    v.extend_from_slice(b"WAVEfmt ");
    v.extend_from_slice(&16u32.to_le_bytes());
    v.extend_from_slice(&tag.to_le_bytes());
    v.extend_from_slice(&1u16.to_le_bytes());
    v.extend_from_slice(&rate.to_le_bytes());
    let block = bits.div_ceil(8).max(1);
    v.extend_from_slice(&(rate * u32::from(block)).to_le_bytes());
    v.extend_from_slice(&block.to_le_bytes());
    v.extend_from_slice(&bits.to_le_bytes());
    v.extend_from_slice(&chunks);
    v.extend_from_slice(b"data");
    v.extend_from_slice(&(data.len() as u32).to_le_bytes());
    v.extend_from_slice(&data);
    v
}

/// `(name, intervals)` of one tier; an interval is `(start, end, label)`.
type Tier<'a> = (&'a str, &'a [(f64, f64, &'a str)]);

fn textgrid(tiers: &[Tier<'_>]) -> String {
    let end = tiers.iter().flat_map(|(_, iv)| iv.iter().map(|x| x.1)).fold(0.0, f64::max);
    let mut s = format!(
        "File type = \"ooTextFile\"\nObject class = \"TextGrid\"\n\nxmin = 0\nxmax = {end}\ntiers? <exists>\nsize = {}\nitem []:\n",
        tiers.len()
    );
    for (k, (name, intervals)) in tiers.iter().enumerate() {
        s.push_str(&format!(
            "    item [{}]:\n        class = \"IntervalTier\"\n        name = \"{name}\"\n        xmin = 0\n        xmax = {end}\n        intervals: size = {}\n",
            k + 1,
            intervals.len()
        ));
        for (i, (a, b, t)) in intervals.iter().enumerate() {
            s.push_str(&format!(
                "        intervals [{}]:\n            xmin = {a}\n            xmax = {b}\n            text = \"{t}\"\n",
                i + 1
            ));
        }
    }
    s
}

/// Runs the suite; exits 1 when a case breaks a rule.
pub fn run(mut args: Args) -> Result<ExitCode> {
    let only = args.value("--only")?;
    let keep = args.flag("--keep");
    args.finish()?;
    let root = crate::workspace_root();
    let bin = crate::bench::build_cli(&root)?;
    let work = crate::bench::target_dir(&root).join("adversarial");
    if work.exists() {
        std::fs::remove_dir_all(&work).with_context(|| format!("clearing {}", work.display()))?;
    }
    std::fs::create_dir_all(&work)?;
    let work = std::fs::canonicalize(&work)?;
    let t0 = Instant::now();

    // Shared inputs: a copy of the fixture corpus and a model built from it.
    let corpus = work.join("corpus");
    copy_dir(&root.join("fixtures/grid-s1"), &corpus)?;
    let model = work.join("model.tsm");
    let status = Command::new(&bin).args(["--quiet", "build", &p(&corpus), "-o", &p(&model)]).status()?;
    ensure!(status.success(), "building the shared model failed");
    let alignment = corpus.join("utterances/bbal7s.TextGrid");
    let (m, a) = (p(&model), p(&alignment));
    let cases = make_cases(&work, &corpus, &m, &a, &bin)?;
    let mut shared = BTreeMap::new();
    hash_tree(&corpus, &mut shared)?;
    shared.insert(model.clone(), Sha256::digest(std::fs::read(&model)?).into());

    let mut failures = Vec::new();
    let mut ran = 0;
    let mut per_class: BTreeMap<u8, usize> = BTreeMap::new();
    for case in cases.iter().filter(|c| only.as_deref().is_none_or(|o| c.name.contains(o))) {
        ran += 1;
        *per_class.entry(case.class).or_default() += 1;
        let dir = work.join("cases").join(case.name);
        let mut before = BTreeMap::new();
        hash_tree(&dir, &mut before)?;
        let started = Instant::now();
        let (code, signalled, stderr) = run_case(&bin, case, &dir)?;
        let took = started.elapsed();
        let mut problems = Vec::new();
        if stderr.contains("panicked at") || code == Some(101) {
            problems.push("panicked".to_owned());
        }
        if signalled || matches!(code, Some(124 | 134 | 137 | 139)) && case.signal.is_none() {
            problems.push(format!("killed or aborted (exit {code:?}, by a signal: {signalled})"));
        }
        if took > TIME_LIMIT {
            problems.push(format!("took {:.1} s", took.as_secs_f64()));
        }
        let first_error = stderr.lines().find(|l| l.starts_with("error: ")).unwrap_or("").to_owned();
        match &case.expect {
            Expect::Fail(words) => {
                if code == Some(0) {
                    problems.push("succeeded, expected an error".into());
                }
                for w in words {
                    if !first_error.contains(w.as_str()) {
                        problems.push(format!("error line lacks {w:?}: {first_error:?}"));
                    }
                }
                for (out, _) in &case.outputs {
                    if out.exists() && !before.contains_key(out) && !out.is_dir() {
                        problems.push(format!("a failed run left {}", out.display()));
                    }
                }
            }
            Expect::Ok(words) => {
                if code != Some(0) && case.signal.is_none() {
                    problems.push(format!("failed: {first_error}"));
                }
                for w in words {
                    if !stderr.contains(w.as_str()) {
                        problems.push(format!("stderr lacks {w:?}"));
                    }
                }
                if case.signal.is_none() {
                    for (out, frames) in &case.outputs {
                        check_output(out, *frames, &mut problems);
                    }
                } else {
                    for (out, _) in &case.outputs {
                        if out.exists() {
                            problems.push(format!("an interrupted run left {}", out.display()));
                        }
                    }
                }
            }
        }
        let mut after = BTreeMap::new();
        hash_tree(&dir, &mut after)?;
        for (path, hash) in &before {
            if after.get(path) != Some(hash) && !case.outputs.iter().any(|(o, _)| path.starts_with(o)) {
                problems.push(format!("input {} changed or vanished", path.display()));
            }
        }
        let mut temps = Vec::new();
        temporaries(&work, &mut temps);
        for t in temps {
            problems.push(format!("temporary left: {}", t.display()));
            let _ = if t.is_dir() { std::fs::remove_dir_all(&t) } else { std::fs::remove_file(&t) };
        }
        let mut now = BTreeMap::new();
        hash_tree(&corpus, &mut now)?;
        now.insert(model.clone(), Sha256::digest(std::fs::read(&model)?).into());
        if now != shared {
            problems.push("the shared corpus or model changed".into());
            shared = now;
        }
        let verdict = if problems.is_empty() { "ok" } else { "FAILED" };
        println!(
            "{verdict:>6}  class {:>2}  {:<34} {:>6.2} s  {}",
            case.class,
            case.name,
            took.as_secs_f64(),
            first_line(&stderr, case)
        );
        for pr in &problems {
            println!("          - {pr}");
        }
        if !problems.is_empty() {
            failures.push(case.name);
        }
    }
    if !keep {
        let _ = std::fs::remove_dir_all(work.join("cases"));
    }
    let classes: Vec<String> = per_class.iter().map(|(c, n)| format!("{c}: {n}")).collect();
    println!(
        "{} of {ran} adversarial cases behaved ({} s; cases per class: {}), each under ulimit -v {MEMORY_LIMIT_KB} and {} s",
        ran - failures.len(),
        t0.elapsed().as_secs(),
        classes.join(", "),
        TIME_LIMIT.as_secs()
    );
    if !failures.is_empty() {
        println!("failed: {}", failures.join(", "));
        return Ok(ExitCode::FAILURE);
    }
    Ok(ExitCode::SUCCESS)
}

fn first_line(stderr: &str, case: &Case) -> String {
    let line = match case.expect {
        Expect::Fail(_) => stderr.lines().find(|l| l.starts_with("error: ")).unwrap_or(""),
        Expect::Ok(_) => stderr.lines().find(|l| l.starts_with("note: ")).unwrap_or(""),
    };
    line.chars().take(110).collect()
}

/// A successful output is complete: an NPY with finite, plausible coordinates; an OBJ folder
/// with exactly `frames` frames.
fn check_output(out: &Path, frames: Option<usize>, problems: &mut Vec<String>) {
    if out.is_dir() {
        let n = std::fs::read_dir(out).map(|d| d.count()).unwrap_or(0);
        if let Some(f) = frames
            && n != f
        {
            problems.push(format!("{} holds {n} files, expected exactly {f} frames", out.display()));
        }
        return;
    }
    if out.extension().is_some_and(|x| x == "npy") {
        match read_npy_f32(out) {
            Ok((shape, data)) => {
                if let Some(f) = frames
                    && shape.first() != Some(&f)
                {
                    problems.push(format!("{}: shape {shape:?}, expected {f} frames", out.display()));
                }
                let largest = data
                    .iter()
                    .fold(0.0f32, |m, v| if v.is_finite() { m.max(v.abs()) } else { f32::INFINITY });
                if largest > 1e4 {
                    problems.push(format!(
                        "{}: a coordinate of {largest}: an outlier reached the output",
                        out.display()
                    ));
                }
            }
            Err(e) => problems.push(format!("output unreadable: {e}")),
        }
    } else if !out.is_file() {
        problems.push(format!("{} was not written", out.display()));
    }
}

/// Runs one case under the memory and time limits; returns the exit code (None when a signal
/// ended it), whether the shell reports a signal, and stderr.
fn run_case(bin: &Path, case: &Case, dir: &Path) -> Result<(Option<i32>, bool, String)> {
    let quoted: Vec<String> = case.args.iter().map(|a| format!("'{}'", a.replace('\'', "'\\''"))).collect();
    let script = format!(
        "ulimit -v {MEMORY_LIMIT_KB}; exec timeout -k 5 {} '{}' {}",
        TIME_LIMIT.as_secs(),
        bin.display(),
        quoted.join(" ")
    );
    let mut child = Command::new("sh")
        .args(["-c", &script])
        .current_dir(dir)
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .context("running a case")?;
    let mut stderr_pipe = child.stderr.take().context("stderr")?;
    let reader = std::thread::spawn(move || {
        let mut s = String::new();
        let _ = std::io::Read::read_to_string(&mut stderr_pipe, &mut s);
        s
    });
    if let Some(signal) = case.signal {
        let deadline = Instant::now() + TIME_LIMIT;
        while Instant::now() < deadline && child.try_wait()?.is_none() {
            let mut temps = Vec::new();
            temporaries(dir, &mut temps);
            if !temps.is_empty() {
                // `sh` exec'd `timeout`, which forwards SIGINT/SIGTERM to triseme.
                let _ = Command::new("kill").args([signal, &child.id().to_string()]).status();
                break;
            }
            std::thread::sleep(Duration::from_millis(2));
        }
    }
    let status = child.wait()?;
    let stderr = reader.join().unwrap_or_default();
    #[cfg(unix)]
    let signalled = {
        use std::os::unix::process::ExitStatusExt;
        status.signal().is_some()
    };
    #[cfg(not(unix))]
    let signalled = false;
    Ok((status.code(), signalled, stderr))
}

/// What a case's setup returns: the arguments and the outputs to check.
type Setup = (Vec<String>, Vec<(PathBuf, Option<usize>)>);

/// Every case, with its inputs made under `work/cases/NAME`.
fn make_cases(work: &Path, corpus: &Path, m: &str, a: &str, bin: &Path) -> Result<Vec<Case>> {
    let cases_dir = work.join("cases");
    let mut cases = Vec::new();
    let mut add = |class: u8,
                   name: &'static str,
                   setup: &dyn Fn(&Path) -> Result<Setup>,
                   expect: Expect,
                   signal: Option<&'static str>|
     -> Result<()> {
        let dir = cases_dir.join(name);
        std::fs::create_dir_all(&dir)?;
        let (args, outputs) = setup(&dir).with_context(|| format!("setting up {name}"))?;
        cases.push(Case { class, name, args, expect, outputs, signal });
        Ok(())
    };
    let corpus_copy = |dir: &Path, toml: Option<&str>| -> Result<PathBuf> {
        let c = dir.join("c");
        copy_dir(corpus, &c)?;
        if let Some(t) = toml {
            std::fs::write(c.join("triseme.toml"), t)?;
        }
        Ok(c)
    };
    // The frame count of the fixture alignment's synthesis (for OBJ sequence checks).
    let probe = work.join("probe.npy");
    let status =
        Command::new(bin).args(["--quiet", "synth", m, "--alignment", a, "-o", &p(&probe)]).status()?;
    ensure!(status.success(), "the probe synthesis failed");
    let frames = read_npy_f32(&probe)?.0[0];

    // 1. Configuration indices, counts and regions against the corpus.
    for (name, toml, words) in [
        (
            "config-inner-lips-range",
            "[regions]\ninner_lips = [13, 99999]\n",
            &["triseme.toml", "regions.inner_lips", "99999", "468 landmarks"][..],
        ),
        (
            "config-inner-lips-same",
            "[regions]\ninner_lips = [13, 13]\n",
            &["regions.inner_lips", "same point"][..],
        ),
        ("config-lips-duplicate", "[regions]\nlips = [61, 291, 61]\n", &["regions.lips", "listed twice"][..]),
        ("config-stable-two", "[regions]\nstable = [1, 2]\n", &["regions.stable", "at least 3"][..]),
        ("config-eval-lips-range", "[regions]\neval_lips = [0, 468]\n", &["regions.eval_lips", "468"][..]),
        (
            "config-unknown-region",
            "[regions]\nface = \"chin\"\n",
            &["regions.face", "no region has this name"][..],
        ),
    ] {
        add(
            1,
            name,
            &|d| {
                let c = corpus_copy(d, Some(toml))?;
                let out = d.join("m.tsm");
                Ok((sv(&["build", &p(&c), "-o", &p(&out)]), vec![(out, None)]))
            },
            fail(words),
            None,
        )?;
    }
    // 2. Bounded memory.
    add(
        2,
        "audio-dev-zero",
        &|d| {
            let out = d.join("x.npy");
            Ok((
                sv(&["synth", m, "--audio", "/dev/zero", "--transcript", "bin blue", "-o", &p(&out)]),
                vec![(out, None)],
            ))
        },
        fail(&["/dev/zero", "character device"]),
        None,
    )?;
    add(
        2,
        "textgrid-50000-s",
        &|d| {
            let tg = d.join("long.TextGrid");
            std::fs::write(&tg, textgrid(&[("phones", &[(0.0, 50000.0, "AH")])]))?;
            let out = d.join("x.npy");
            Ok((sv(&["synth", m, "--alignment", &p(&tg), "-o", &p(&out)]), vec![(out, None)]))
        },
        fail(&["long.TextGrid", "1250000 frames", "--max-frames"]),
        None,
    )?;
    add(
        2,
        "textgrid-claims-1e9-intervals",
        &|d| {
            let tg = d.join("claim.TextGrid");
            let text = textgrid(&[("phones", &[(0.0, 1.0, "AH")])])
                .replace("intervals: size = 1", "intervals: size = 1000000000");
            std::fs::write(&tg, text)?;
            let out = d.join("x.npy");
            Ok((sv(&["synth", m, "--alignment", &p(&tg), "-o", &p(&out)]), vec![(out, None)]))
        },
        fail(&["claim.TextGrid"]),
        None,
    )?;
    add(
        2,
        "wav-claims-4g-frames",
        &|d| {
            let mut w = wav(16_000, 0.1, &[], 1, 16);
            let n = w.len();
            w[n - 3200 - 4..n - 3200].copy_from_slice(&u32::MAX.to_le_bytes());
            let f = d.join("claim.wav");
            std::fs::write(&f, w)?;
            let out = d.join("x.npy");
            Ok((
                sv(&["synth", m, "--audio", &p(&f), "--transcript", "bin", "-o", &p(&out)]),
                vec![(out, None)],
            ))
        },
        fail(&["claim.wav"]),
        None,
    )?;
    add(
        2,
        "npy-claims-2e40-frames",
        &|d| {
            let c = corpus_copy(d, None)?;
            let mut header = b"\x93NUMPY\x01\x00".to_vec();
            let dict = "{'descr': '<f2', 'fortran_order': False, 'shape': (1099511627776, 468, 3), }";
            let mut text = dict.to_owned();
            while !(10 + text.len() + 1).is_multiple_of(64) {
                text.push(' ');
            }
            text.push('\n');
            header.extend_from_slice(&(text.len() as u16).to_le_bytes());
            header.extend_from_slice(text.as_bytes());
            std::fs::write(c.join("utterances/bbal7s.npy"), header)?;
            let out = d.join("m.tsm");
            Ok((sv(&["build", &p(&c), "-o", &p(&out)]), vec![(out, None)]))
        },
        fail(&["bbal7s.npy", "truncated"]),
        None,
    )?;
    add(
        2,
        "text-15000-words-over-max-frames",
        &|d| {
            let out = d.join("x.npy");
            // 57 KB: one argument stays under Linux's 128 KiB limit.
            let text = "bin blue at f two now ".repeat(2_500);
            Ok((
                vec![
                    "synth".into(),
                    m.into(),
                    "--text".into(),
                    text,
                    "--max-frames".into(),
                    "20000".into(),
                    "-o".into(),
                    p(&out),
                ],
                vec![(out, None)],
            ))
        },
        fail(&["--text", "more than the limit of 20000 frames", "--max-frames"]),
        None,
    )?;
    // 3. No command writes over its inputs.
    add(
        3,
        "synth-o-model",
        &|_| Ok((sv(&["synth", m, "--alignment", a, "-o", m]), vec![])),
        fail(&["model.tsm", "the same file"]),
        None,
    )?;
    add(
        3,
        "synth-timing-model",
        &|d| {
            let out = d.join("x.npy");
            Ok((sv(&["synth", m, "--alignment", a, "-o", &p(&out), "--timing", m]), vec![(out, None)]))
        },
        fail(&["model.tsm", "the same file"]),
        None,
    )?;
    add(
        3,
        "synth-o-alignment",
        &|d| {
            let tg = d.join("a.TextGrid");
            std::fs::copy(a, &tg)?;
            Ok((sv(&["synth", m, "--alignment", &p(&tg), "-o", &p(&tg)]), vec![]))
        },
        fail(&["a.TextGrid"]),
        None,
    )?;
    add(
        3,
        "synth-o-hard-link-to-model",
        &|d| {
            let mm = d.join("m.tsm");
            std::fs::copy(m, &mm)?;
            let link = d.join("m.npy");
            std::fs::hard_link(&mm, &link)?;
            Ok((sv(&["synth", &p(&mm), "--alignment", a, "-o", &p(&link)]), vec![]))
        },
        fail(&["m.npy", "the same file"]),
        None,
    )?;
    add(
        3,
        "synth-o-symlink-to-model",
        &|d| {
            let mm = d.join("m.tsm");
            std::fs::copy(m, &mm)?;
            let link = d.join("link.npy");
            std::os::unix::fs::symlink(&mm, &link)?;
            Ok((sv(&["synth", &p(&mm), "--alignment", a, "-o", &p(&link)]), vec![]))
        },
        fail(&["link.npy", "the same file"]),
        None,
    )?;
    add(
        3,
        "build-o-corpus-file",
        &|d| {
            let c = corpus_copy(d, None)?;
            Ok((sv(&["build", &p(&c), "-o", &p(&c.join("utterances/bbal7s.npy"))]), vec![]))
        },
        fail(&["bbal7s.npy", "inside the corpus"]),
        None,
    )?;
    add(
        3,
        "build-o-config",
        &|d| {
            let c = corpus_copy(d, Some("[pca]\ncomponents = 50\n"))?;
            let t = c.join("triseme.toml");
            Ok((sv(&["build", &p(&c), "--config", &p(&t), "-o", &p(&t)]), vec![]))
        },
        fail(&["triseme.toml", "the same file"]),
        None,
    )?;
    add(
        3,
        "eval-json-model",
        &|d| {
            let mm = d.join("m.tsm");
            std::fs::copy(m, &mm)?;
            Ok((sv(&["eval", &p(&mm), "--corpus", &p(corpus), "--json", &p(&mm)]), vec![]))
        },
        fail(&["m.tsm", "the same file"]),
        None,
    )?;
    add(
        3,
        "obj-folder-holding-the-model",
        &|d| {
            let mm = d.join("m.tsm");
            std::fs::copy(m, &mm)?;
            Ok((sv(&["synth", &p(&mm), "--alignment", a, "-o", &p(d)]), vec![]))
        },
        fail(&["m.tsm", "inside this folder"]),
        None,
    )?;
    add(
        3,
        "embed-o-input",
        &|d| {
            let x = d.join("x.npy");
            std::fs::copy(corpus.join("utterances/bbal7s.npy"), &x)?;
            Ok((sv(&["embed", "pca", "--dim", "2", &p(&x), &p(&x)]), vec![]))
        },
        fail(&["x.npy", "the same file"]),
        None,
    )?;
    // 4. Output formats and stale files.
    add(
        4,
        "folder-named-out-npy",
        &|d| {
            std::fs::create_dir(d.join("out.npy"))?;
            Ok((sv(&["synth", m, "--alignment", a, "-o", &p(&d.join("out.npy"))]), vec![]))
        },
        fail(&["out.npy", "is a folder"]),
        None,
    )?;
    add(
        4,
        "bare-extension",
        &|d| {
            Ok((sv(&["synth", m, "--alignment", a, "-o", &p(&d.join(".npy"))]), vec![(d.join(".npy"), None)]))
        },
        fail(&[".npy", "only an extension"]),
        None,
    )?;
    add(
        4,
        "obj-shorter-replaces-longer",
        &|d| {
            let out = d.join("seq");
            std::fs::create_dir(&out)?;
            for t in 0..(frames + 40) {
                std::fs::write(out.join(format!("frame_{t:04}.obj")), "# old frame\n")?;
            }
            Ok((sv(&["synth", m, "--alignment", a, "-o", &p(&out)]), vec![(out, Some(frames))]))
        },
        ok(&[]),
        None,
    )?;
    add(
        4,
        "obj-over-a-foreign-folder",
        &|d| {
            let out = d.join("mine");
            std::fs::create_dir(&out)?;
            std::fs::write(out.join("thesis.txt"), "not an OBJ frame")?;
            Ok((sv(&["synth", m, "--alignment", a, "-o", &p(&out)]), vec![]))
        },
        fail(&["mine", "thesis.txt", "not an OBJ frame"]),
        None,
    )?;
    add(
        4,
        "output-dev-null",
        &|_| Ok((sv(&["synth", m, "--alignment", a, "-o", "/dev/null"]), vec![])),
        fail(&["/dev/null", "not a regular file"]),
        None,
    )?;
    // 5. Silent skips are named; --strict refuses them.
    let planted = |d: &Path| -> Result<PathBuf> {
        let c = corpus_copy(d, None)?;
        let u = c.join("utterances");
        std::os::unix::fs::symlink(d.join("gone.npy"), u.join("zz.npy"))?;
        std::os::unix::fs::symlink(u.join("zy.npy"), u.join("zy.npy"))?;
        std::os::unix::fs::symlink("/dev/zero", u.join("zx.npy"))?;
        std::fs::rename(u.join("bbal7s.npy"), u.join("bbal7s.NPY"))?;
        std::fs::write(u.join("orphan.TextGrid"), "x")?;
        Ok(c)
    };
    add(
        5,
        "skips-named",
        &|d| {
            let c = planted(d)?;
            let out = d.join("m.tsm");
            Ok((sv(&["build", &p(&c), "-o", &p(&out)]), vec![(out, None)]))
        },
        ok(&[
            "zz.npy: a broken symbolic link",
            "zy.npy: a symbolic link that loops",
            "zx.npy: a character device",
            "orphan.TextGrid: an alignment with no landmarks",
            "from 42 utterances",
        ]),
        None,
    )?;
    add(
        5,
        "skips-strict",
        &|d| {
            let c = planted(d)?;
            let out = d.join("m.tsm");
            Ok((sv(&["build", &p(&c), "-o", &p(&out), "--strict"]), vec![(out, None)]))
        },
        fail(&["--strict refuses to skip it", "4 item(s)"]),
        None,
    )?;
    add(
        5,
        "missing-topology-named",
        &|d| {
            let c = corpus_copy(d, Some("[corpus]\ntopology = \"mesh.obj\"\n"))?;
            let out = d.join("m.tsm");
            Ok((sv(&["build", &p(&c), "-o", &p(&out)]), vec![(out, None)]))
        },
        ok(&["mesh.obj: corpus.topology = \"mesh.obj\" names no file"]),
        None,
    )?;
    add(
        5,
        "missing-topology-strict",
        &|d| {
            let c = corpus_copy(d, Some("[corpus]\ntopology = \"mesh.obj\"\n"))?;
            let out = d.join("m.tsm");
            Ok((sv(&["build", &p(&c), "-o", &p(&out), "--strict"]), vec![(out, None)]))
        },
        fail(&["mesh.obj", "--strict"]),
        None,
    )?;
    add(
        5,
        "eval-names-skips",
        &|d| {
            let c = planted(d)?;
            Ok((sv(&["eval", m, "--corpus", &p(&c), "--rules", "quartet"]), vec![]))
        },
        ok(&["zz.npy: a broken symbolic link", "zx.npy: a character device"]),
        None,
    )?;
    // 6. Outliers: dropped at registration, named, kept out of the output.
    let outlier_corpus = |d: &Path, value: f32, frames_hit: &[usize]| -> Result<PathBuf> {
        let c = corpus_copy(d, None)?;
        let f = c.join("utterances/bbwt1a.npy");
        // Rewrite the float16 landmarks as float32 with the planted values.
        let bytes = std::fs::read(&f)?;
        let header_len = u16::from_le_bytes([bytes[8], bytes[9]]) as usize;
        let header = String::from_utf8_lossy(&bytes[10..10 + header_len]).into_owned();
        ensure!(header.contains("'<f2'"), "fixture landmarks are float16");
        let mut data: Vec<f32> = bytes[10 + header_len..]
            .chunks_exact(2)
            .map(|c| f16_to_f32(u16::from_le_bytes([c[0], c[1]])))
            .collect();
        for &t in frames_hit {
            data[t * 468 * 3 + 3 * 13 + 1] = value;
        }
        let frames = data.len() / (468 * 3);
        let dict = format!("{{'descr': '<f4', 'fortran_order': False, 'shape': ({frames}, 468, 3), }}");
        let mut text = dict;
        while !(10 + text.len() + 1).is_multiple_of(64) {
            text.push(' ');
        }
        text.push('\n');
        let mut out = b"\x93NUMPY\x01\x00".to_vec();
        out.extend_from_slice(&(text.len() as u16).to_le_bytes());
        out.extend_from_slice(text.as_bytes());
        for v in data {
            out.extend_from_slice(&v.to_le_bytes());
        }
        std::fs::write(&f, out)?;
        Ok(c)
    };
    for (name, value, hit, words) in [
        ("outlier-1e30", 1e30f32, &[10usize][..], &["bbwt1a.npy: 1 implausible frame(s)", "frames 10"][..]),
        (
            "outlier-minus-1e20-three-frames",
            -1e20,
            &[3, 30, 60][..],
            &["bbwt1a.npy: 3 implausible frame(s)", "frames 3, 30, 60"][..],
        ),
        ("outlier-1e6", 1e6, &[20][..], &["bbwt1a.npy: 1 implausible frame(s)"][..]),
    ] {
        add(
            6,
            name,
            &|d| {
                let c = outlier_corpus(d, value, hit)?;
                let out = d.join("m.tsm");
                Ok((sv(&["build", &p(&c), "-o", &p(&out)]), vec![(out, None)]))
            },
            ok(words),
            None,
        )?;
    }
    add(
        6,
        "all-inf-utterance",
        &|d| {
            let c = outlier_corpus(d, f32::INFINITY, &(0..75).collect::<Vec<_>>())?;
            let out = d.join("m.tsm");
            Ok((sv(&["build", &p(&c), "-o", &p(&out)]), vec![(out, None)]))
        },
        fail(&["bbwt1a.npy", "±Inf"]),
        None,
    )?;
    // 8. SIGINT / SIGTERM during a long write.
    let long_json = |d: &Path| -> Result<PathBuf> {
        let phones = ["sil", "B", "IH", "N", "B", "L", "UW", "AE", "T", "EH", "F", "T", "UW", "N", "AW"];
        let items: Vec<String> = (0..600)
            .map(|i| {
                format!(
                    "{{\"phone\": \"{}\", \"start\": {}, \"end\": {}}}",
                    phones[i % 15],
                    i as f64 / 10.0,
                    (i + 1) as f64 / 10.0
                )
            })
            .collect();
        let f = d.join("long.json");
        std::fs::write(
            &f,
            format!(
                "{{\"format\": \"triseme-alignment\", \"version\": 1, \"phones\": [{}]}}\n",
                items.join(", ")
            ),
        )?;
        Ok(f)
    };
    for (name, signal, target) in [
        ("sigint-obj-sequence", "-INT", "seq"),
        ("sigterm-obj-sequence", "-TERM", "seq"),
        ("sigint-npy", "-INT", "x.npy"),
    ] {
        let word = if signal == "-INT" { "interrupted (SIGINT)" } else { "interrupted (SIGTERM)" };
        add(
            8,
            name,
            &|d| {
                let f = long_json(d)?;
                let out = d.join(target);
                Ok((
                    sv(&[
                        "--quiet",
                        "synth",
                        m,
                        "--alignment",
                        &p(&f),
                        "-o",
                        &p(&out),
                        "--fps",
                        "100",
                        "--average",
                        "1",
                    ]),
                    vec![(out, None)],
                ))
            },
            ok(&[word]),
            Some(signal),
        )?;
    }
    // 9. WAV and bundle headers.
    add(
        9,
        "wav-odd-chunk-before-data",
        &|d| {
            let f = d.join("padded.wav");
            std::fs::write(&f, wav(16_000, 1.5, &[(b"LIST", b"abc"), (b"junk", b"x")], 1, 16))?;
            let out = d.join("x.npy");
            Ok((
                sv(&["synth", m, "--audio", &p(&f), "--transcript", "bin blue", "-o", &p(&out)]),
                vec![(out, None)],
            ))
        },
        ok(&[]),
        None,
    )?;
    for (name, tag, bits, word) in [
        ("wav-f64", 3u16, 64u16, "IEEE float"),
        ("wav-ima-adpcm", 0x11, 4, "IMA ADPCM"),
        ("wav-alaw", 6, 8, "A-law"),
    ] {
        add(
            9,
            name,
            &|d| {
                let f = d.join("enc.wav");
                std::fs::write(&f, wav(16_000, 0.5, &[], tag, bits))?;
                let out = d.join("x.npy");
                Ok((
                    sv(&["synth", m, "--audio", &p(&f), "--transcript", "bin", "-o", &p(&out)]),
                    vec![(out, None)],
                ))
            },
            fail(&["enc.wav", word, "a valid WAV encoding"]),
            None,
        )?;
    }
    add(
        9,
        "bundle-reserved-bytes",
        &|d| {
            let mut bytes = std::fs::read(m)?;
            bytes[13] = 7;
            let mm = d.join("m.tsm");
            std::fs::write(&mm, bytes)?;
            let out = d.join("x.npy");
            Ok((sv(&["synth", &p(&mm), "--alignment", a, "-o", &p(&out)]), vec![(out, None)]))
        },
        fail(&["m.tsm", "reserved header bytes"]),
        None,
    )?;
    // 10. Messages name the file, the place and the fix.
    add(
        10,
        "output-dev-full",
        &|_| Ok((sv(&["synth", m, "--alignment", a, "-o", "/dev/full"]), vec![])),
        fail(&["/dev/full", "character device"]),
        None,
    )?;
    add(
        10,
        "rate-1e9",
        &|d| {
            Ok((sv(&["synth", m, "--text", "bin blue", "--rate", "1e9", "-o", &p(&d.join("x.npy"))]), vec![]))
        },
        fail(&["speaking rate", "0.1 to 10"]),
        None,
    )?;
    add(
        10,
        "lle-neighbors-100000",
        &|d| {
            let c = corpus_copy(d, Some("[lle]\nneighbors = 100000\n"))?;
            Ok((sv(&["build", &p(&c), "-o", &p(&d.join("m.tsm"))]), vec![]))
        },
        fail(&["triseme.toml", "lle.neighbors = 100000", "at most 100"]),
        None,
    )?;
    add(
        10,
        "exclude-everything",
        &|d| {
            let list = d.join("all.txt");
            let mut names: Vec<String> = std::fs::read_dir(corpus.join("utterances"))?
                .filter_map(|e| e.ok()?.path().file_stem().map(|s| s.to_string_lossy().into_owned()))
                .collect();
            names.sort();
            names.dedup();
            std::fs::write(&list, names.join("\n"))?;
            Ok((sv(&["build", &p(corpus), "-o", &p(&d.join("m.tsm")), "--exclude", &p(&list)]), vec![]))
        },
        fail(&["all.txt", "excludes all 42 utterances"]),
        None,
    )?;
    add(
        10,
        "npy-beside-obj-folder",
        &|d| {
            let c = corpus_copy(d, None)?;
            std::fs::create_dir(c.join("utterances/bbal7s"))?;
            std::fs::copy(c.join("face_topology.obj"), c.join("utterances/bbal7s/f0.obj"))?;
            Ok((sv(&["build", &p(&c), "-o", &p(&d.join("m.tsm"))]), vec![]))
        },
        fail(&["utterances/bbal7s and", "bbal7s.npy", "both utterance"]),
        None,
    )?;
    add(
        10,
        "two-phones-tiers",
        &|d| {
            let tg = d.join("two.TextGrid");
            std::fs::write(
                &tg,
                textgrid(&[("phones", &[(0.0, 1.0, "sil")]), ("PHONES", &[(0.0, 1.0, "bin")])]),
            )?;
            Ok((sv(&["synth", m, "--alignment", &p(&tg), "-o", &p(&d.join("x.npy"))]), vec![]))
        },
        fail(&["two.TextGrid", "2 tiers are named \"phones\"", "rename all but one"]),
        None,
    )?;
    add(
        10,
        "inf-landmarks-message",
        &|d| {
            let c = outlier_corpus(d, f32::NEG_INFINITY, &(0..75).collect::<Vec<_>>())?;
            Ok((sv(&["build", &p(&c), "-o", &p(&d.join("m.tsm"))]), vec![]))
        },
        fail(&["bbwt1a.npy", "±Inf", "track the face again"]),
        None,
    )?;
    // 11. Accepted nonsense.
    add(
        11,
        "average-0",
        &|d| Ok((sv(&["synth", m, "--alignment", a, "--average", "0", "-o", &p(&d.join("x.npy"))]), vec![])),
        fail(&["--average 0", "1 to 64"]),
        None,
    )?;
    add(
        11,
        "synth-fps-1e-300",
        &|d| Ok((sv(&["synth", m, "--alignment", a, "--fps", "1e-300", "-o", &p(&d.join("x.npy"))]), vec![])),
        fail(&["--fps 1e-300"]),
        None,
    )?;
    add(
        11,
        "config-fps-1e-300",
        &|d| {
            let c = corpus_copy(d, Some("[corpus]\nfps = 1e-300\n"))?;
            Ok((sv(&["build", &p(&c), "-o", &p(&d.join("m.tsm"))]), vec![]))
        },
        fail(&["triseme.toml", "corpus.fps = 1e-300"]),
        None,
    )?;
    add(
        11,
        "wav-1-hz",
        &|d| {
            let f = d.join("slow.wav");
            std::fs::write(&f, wav(1, 100.0, &[], 1, 16))?;
            Ok((
                sv(&["synth", m, "--audio", &p(&f), "--transcript", "bin", "-o", &p(&d.join("x.npy"))]),
                vec![],
            ))
        },
        fail(&["slow.wav", "sample rate 1 Hz"]),
        None,
    )?;
    add(
        11,
        "word-100000-letters",
        &|d| {
            let word = "a".repeat(100_000);
            Ok((
                vec![
                    "synth".into(),
                    m.into(),
                    "--text".into(),
                    word,
                    "--guess-unknown".into(),
                    "-o".into(),
                    p(&d.join("x.npy")),
                ],
                vec![],
            ))
        },
        fail(&["100000 characters", "more than the 64"]),
        None,
    )?;
    add(
        11,
        "cutoff-nan",
        &|d| Ok((sv(&["synth", m, "--alignment", a, "--cutoff", "NaN", "-o", &p(&d.join("x.npy"))]), vec![])),
        fail(&["--cutoff NaN"]),
        None,
    )?;
    Ok(cases)
}

/// IEEE half to single precision.
fn f16_to_f32(h: u16) -> f32 {
    let sign = u32::from(h >> 15) << 31;
    let exp = u32::from((h >> 10) & 0x1f);
    let frac = u32::from(h & 0x3ff);
    let bits = match exp {
        0 if frac == 0 => sign,
        0 => {
            // Subnormal: normalise.
            let mut e = 127 - 15 + 1;
            let mut f = frac;
            while f & 0x400 == 0 {
                f <<= 1;
                e -= 1;
            }
            sign | ((e as u32) << 23) | ((f & 0x3ff) << 13)
        }
        0x1f => sign | 0x7f80_0000 | (frac << 13),
        _ => sign | ((exp + 127 - 15) << 23) | (frac << 13),
    };
    f32::from_bits(bits)
}
