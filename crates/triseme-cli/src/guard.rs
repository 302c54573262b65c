//! Checks every command makes before it reads or writes anything (issue 14): no output may be
//! one of the command's inputs (compared as canonical paths and as the same inode, so a
//! symbolic or hard link is caught too) or lie where writing it would change an input; an
//! output path must be what it claims (no device, no folder named `out.npy`, no bare `.npy`);
//! numbers that would be accepted but mean nothing (`--average 0`, `--rate 1e9`, `--fps 1e-300`)
//! are refused; a synthesis is sized before anything is allocated for it. And SIGINT/SIGTERM
//! remove the temporary files of the writes in progress before the process exits.

use std::path::{Path, PathBuf};

use anyhow::{Result, bail};

use crate::{Command, EmbedCommand, EvalArgs, SynthArgs};

/// Largest `--average` accepted (each averaged candidate costs one more composition).
pub(crate) const MAX_AVERAGE: usize = triseme::synth::MAX_AVERAGE;

/// Output frame rates accepted by `synth --fps` and `render --fps`.
pub(crate) const FPS_RANGE: (f64, f64) = (1.0, 1000.0);

/// Default `synth --max-frames`: one hour at 25 fps.
pub(crate) const DEFAULT_MAX_FRAMES: usize = 90_000;

/// Bytes a synthesised frame of `points` landmarks needs at the peak, over the copies synthesis
/// and export hold at once: 3 `f32` triples per landmark (measured: a 40,000-frame `.npy`
/// synthesis of the 468-point fixture model peaks at 494 MB RSS, 12.4 KB a frame; this says
/// 17.9 KB, docs/bad-input.md "Resource limits").
pub(crate) fn bytes_per_frame(points: usize) -> u64 {
    3 * 12 * points as u64 + 1024
}

/// On SIGINT or SIGTERM: remove the temporary files and folders of the writes in progress
/// (their targets stay as they were), say so, and exit with 128 + the signal number, as a
/// shell expects. SIGKILL cannot be caught; what it leaves is a hidden `.NAME.*.tmp`, never a
/// partial `NAME` (docs/bad-input.md).
pub(crate) fn install_signal_cleanup() {
    use signal_hook::consts::{SIGINT, SIGTERM};
    let Ok(mut signals) = signal_hook::iterator::Signals::new([SIGINT, SIGTERM]) else {
        return;
    };
    std::thread::spawn(move || {
        if let Some(signal) = signals.forever().next() {
            let removed = triseme::stages::formats::atomic::remove_in_flight();
            let name = if signal == SIGINT { "SIGINT" } else { "SIGTERM" };
            eprintln!(
                "\ninterrupted ({name}): {removed} unfinished output(s) removed, earlier files left as they were"
            );
            std::process::exit(128 + signal);
        }
    });
}

/// `path` made absolute and free of `.`/`..`/links; for a path that does not exist yet, its
/// parent's canonical form joined with its name.
fn canonical(path: &Path) -> Option<PathBuf> {
    if let Ok(p) = std::fs::canonicalize(path) {
        return Some(p);
    }
    let name = path.file_name()?;
    let parent = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    };
    Some(std::fs::canonicalize(parent).ok()?.join(name))
}

#[cfg(unix)]
fn same_inode(a: &Path, b: &Path) -> bool {
    use std::os::unix::fs::MetadataExt;
    match (std::fs::metadata(a), std::fs::metadata(b)) {
        (Ok(a), Ok(b)) => a.dev() == b.dev() && a.ino() == b.ino(),
        _ => false,
    }
}

#[cfg(not(unix))]
fn same_inode(_: &Path, _: &Path) -> bool {
    false
}

/// Extensions of the files a corpus directory is made of.
const CORPUS_FILES: &[&str] = &["npy", "textgrid", "lab", "phn", "json", "obj", "toml", "wav"];

/// Refuses `output` when writing it would change one of `inputs` (`(role, path)`): the same
/// file (by canonical path or inode), a corpus file inside an input folder, or (when `output`
/// is a folder that is replaced as a whole) a folder holding an input.
fn not_an_input(output: &Path, output_is_folder: bool, inputs: &[(&str, &Path)]) -> Result<()> {
    let Some(out) = canonical(output) else { return Ok(()) };
    for (role, input) in inputs {
        let Ok(inp) = std::fs::canonicalize(input) else { continue };
        if out == inp || same_inode(output, input) {
            bail!(
                "{}: this is the {role} {} (the same file); writing the output there would destroy an input: choose another output path",
                output.display(),
                input.display()
            );
        }
    }
    for (role, input) in inputs {
        let Ok(inp) = std::fs::canonicalize(input) else { continue };
        let corpus_file = output.exists()
            && output
                .extension()
                .and_then(|x| x.to_str())
                .is_some_and(|x| CORPUS_FILES.iter().any(|c| c.eq_ignore_ascii_case(x)));
        if inp.is_dir() && out.starts_with(&inp) && (corpus_file || output_is_folder) {
            bail!(
                "{}: this is inside the {role} {}, and writing it would change that input: write the output outside it",
                output.display(),
                input.display()
            );
        }
        if output_is_folder && inp.starts_with(&out) {
            bail!(
                "{}: the {role} {} is inside this folder, which the output replaces: write the output elsewhere",
                output.display(),
                input.display()
            );
        }
    }
    Ok(())
}

/// Refuses an output path that is not what it claims: an existing device, FIFO or socket
/// (`/dev/full`, `/dev/null`: the atomic rename would replace the device node), a folder where
/// a file is written, or a name that is only an extension (`.npy`).
fn plain_output(output: &Path, what: &str) -> Result<()> {
    if let Ok(meta) = std::fs::metadata(output) {
        if meta.is_dir() {
            bail!("{}: this is a folder, but {what} is a file; give a file name", output.display());
        }
        if let Some(kind) = triseme::stages::formats::limits::not_a_file(&meta) {
            bail!("{}: {kind}, not a regular file; write {what} to a file", output.display());
        }
    }
    bare_extension(output)
}

/// `.npy`, `.glb`, ...: a name that is only an extension (Rust, like the shell, sees no
/// extension in it, so it would silently become an OBJ folder named `.npy`).
fn bare_extension(output: &Path) -> Result<()> {
    let name = output.file_name().and_then(|n| n.to_str()).unwrap_or("");
    if let Some(rest) = name.strip_prefix('.')
        && !rest.contains('.')
        && ["npy", "csv", "glb", "tsm", "html", "textgrid", "json", "gif", "png", "obj"]
            .iter()
            .any(|e| e.eq_ignore_ascii_case(rest))
    {
        bail!("{}: the name is only an extension; give a file name such as out{name}", output.display());
    }
    Ok(())
}

/// The animation output of `synth`: a file by its extension, or a folder for an OBJ sequence.
/// A folder whose name has an animation extension (`out.npy/`) is refused rather than filled
/// with OBJ frames.
fn animation_output(output: &Path) -> Result<()> {
    bare_extension(output)?;
    match std::fs::metadata(output) {
        Ok(meta) if meta.is_dir() => {
            if let Some(ext) = output.extension() {
                bail!(
                    "{}: this is a folder, but its .{} extension names a file format; remove the folder or give another name (an OBJ sequence is written to a path without an extension)",
                    output.display(),
                    ext.to_string_lossy()
                );
            }
            Ok(())
        }
        Ok(meta) => match triseme::stages::formats::limits::not_a_file(&meta) {
            Some(kind) => {
                bail!("{}: {kind}, not a regular file; write the animation to a file", output.display())
            }
            None => Ok(()),
        },
        Err(_) => Ok(()),
    }
}

/// A number as a user would write it: `1e-300`, not 300 digits.
fn show(value: f64) -> String {
    if value != 0.0 && value.is_finite() && !(1e-4..1e9).contains(&value.abs()) {
        format!("{value:e}")
    } else {
        value.to_string()
    }
}

fn in_range(name: &str, value: f64, (lo, hi): (f64, f64), unit: &str) -> Result<()> {
    if !(lo..=hi).contains(&value) {
        bail!("{name} {}: expected {lo} to {hi} {unit}", show(value));
    }
    Ok(())
}

fn average(value: usize) -> Result<()> {
    if !(1..=MAX_AVERAGE).contains(&value) {
        bail!(
            "--average {value}: expected 1 to {MAX_AVERAGE} candidates per slot (1 = the paper's single optimal sequence)"
        );
    }
    Ok(())
}

fn cutoff(value: f64) -> Result<()> {
    if !(value.is_finite() && value > 0.0) {
        bail!("--cutoff {}: expected a finite frequency above 0 Hz", show(value));
    }
    Ok(())
}

fn synth(a: &SynthArgs) -> Result<()> {
    if let Some(n) = a.average {
        average(n)?;
    }
    if let Some(c) = a.cutoff {
        cutoff(c)?;
    }
    if let Some(fps) = a.fps {
        in_range("--fps", fps, FPS_RANGE, "frames per second")?;
    }
    if a.max_frames == 0 {
        bail!("--max-frames 0: expected at least 1 frame");
    }
    let mut inputs: Vec<(&str, &Path)> = vec![("model", &a.model)];
    if let Some(p) = &a.alignment {
        inputs.push(("alignment", p));
    }
    if let Some(p) = &a.audio {
        inputs.push(("audio", p));
    }
    if let Some(list) = &a.batch {
        inputs.push(("batch list", list));
    }
    // With --batch there is no -o: each line's output is checked as it is written.
    let Some(output) = &a.output else { return Ok(()) };
    animation_output(output)?;
    let folder = std::fs::metadata(output).is_ok_and(|m| m.is_dir()) || output.extension().is_none();
    not_an_input(output, folder, &inputs)?;
    if let Some(t) = &a.timing {
        plain_output(t, "the timing")?;
        not_an_input(t, false, &inputs)?;
        if canonical(t) == canonical(output) {
            bail!("{}: --timing and -o name the same file; give two different paths", t.display());
        }
    }
    Ok(())
}

fn eval(a: &EvalArgs) -> Result<()> {
    if let Some(n) = a.average {
        average(n)?;
    }
    if let Some(c) = a.cutoff {
        cutoff(c)?;
    }
    if let Some(j) = &a.json {
        plain_output(j, "the report")?;
        let mut inputs: Vec<(&str, &Path)> = vec![("model", &a.model), ("corpus", &a.corpus)];
        if let Some(o) = &a.only {
            inputs.push(("--only list", o));
        }
        not_an_input(j, false, &inputs)?;
    }
    Ok(())
}

/// Every command's checks, before it reads its first input.
pub(crate) fn check(command: &Command) -> Result<()> {
    match command {
        Command::Build { corpus, output, config, exclude, print_config, .. } => {
            if *print_config {
                return Ok(());
            }
            plain_output(output, "the model")?;
            let mut inputs: Vec<(&str, &Path)> = vec![("corpus", corpus)];
            if let Some(c) = config {
                inputs.push(("configuration", c));
            }
            if let Some(e) = exclude {
                inputs.push(("--exclude list", e));
            }
            not_an_input(output, false, &inputs)
        }
        Command::Table1 { .. } => Ok(()),
        // Retargeting checks its own output against the rig, the animation and the model
        // (`crate::rig::retarget`: never over an input, atomic write).
        Command::Retarget(_) => Ok(()),
        Command::Live(a) => match a.output_and_inputs() {
            Some((output, inputs)) => {
                plain_output(output, "the animation")?;
                not_an_input(output, false, &inputs)
            }
            None => Ok(()),
        },
        Command::Synth(a) => synth(a),
        Command::Eval(a) => eval(a),
        Command::Demo { output, corpus, .. } => not_an_input(output, true, &[("corpus", corpus)]),
        Command::Analyze { model, output } => not_an_input(output, true, &[("model", model)]),
        Command::Render { animation, topology, output, side_by_side, fps } => {
            in_range("--fps", *fps, FPS_RANGE, "frames per second")?;
            bare_extension(output)?;
            let mut inputs: Vec<(&str, &Path)> = vec![("animation", animation), ("topology", topology)];
            if let Some(s) = side_by_side {
                inputs.push(("--side-by-side animation", s));
            }
            let folder = output.extension().is_none();
            not_an_input(output, folder, &inputs)
        }
        Command::View { animation, audio, cues, output, .. } => {
            plain_output(output, "the page")?;
            let mut inputs: Vec<(&str, &Path)> = vec![("animation", animation)];
            if let Some(a) = audio {
                inputs.push(("audio", a));
            }
            if let Some(c) = cues {
                inputs.push(("cues", c));
            }
            not_an_input(output, false, &inputs)
        }
        Command::Align { audio, output, .. } => {
            plain_output(output, "the TextGrid")?;
            not_an_input(output, false, &[("audio", audio)])
        }
        Command::Embed(cmd) => {
            let (input, output) = match cmd {
                EmbedCommand::Lle { input, output, .. } | EmbedCommand::Pca { input, output, .. } => {
                    (input, output)
                }
            };
            plain_output(output, "the result")?;
            not_an_input(output, false, &[("input", input)])
        }
    }
}

/// Refuses a synthesis whose frame count (the timing's end × fps) exceeds `max_frames` or the
/// memory the machine has available, before anything is allocated for it. `origin` names where
/// the timing came from.
pub(crate) fn check_frames(origin: &str, end: f64, fps: f64, points: usize, max_frames: usize) -> Result<()> {
    let frames = (end * fps).ceil();
    let per_frame = bytes_per_frame(points);
    if !(frames.is_finite() && frames <= max_frames as f64) {
        bail!(
            "{origin}: the timing ends at {end:.3} s, which is {frames} frames at {fps} fps, more than the limit of {max_frames} frames (about {} MB to synthesise); pass --max-frames {} to allow it, or synthesise shorter pieces",
            (max_frames as u64 * per_frame) >> 20,
            frames as u64
        );
    }
    if let Some(available) = available_memory() {
        let need = frames as u64 * per_frame;
        if need > available {
            bail!(
                "{origin}: the timing ends at {end:.3} s, which is {frames} frames at {fps} fps and needs about {} MB, but only {} MB of memory is available; synthesise shorter pieces",
                need >> 20,
                available >> 20
            );
        }
    }
    Ok(())
}

/// `MemAvailable` of `/proc/meminfo`, in bytes (Linux); `None` elsewhere.
fn available_memory() -> Option<u64> {
    let text = std::fs::read_to_string("/proc/meminfo").ok()?;
    let line = text.lines().find(|l| l.starts_with("MemAvailable:"))?;
    let kb: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb * 1024)
}
