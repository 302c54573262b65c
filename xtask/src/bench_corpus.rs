//! `cargo xtask bench corpus --frames N [--seed S]`: a generated corpus of N frames built end
//! to end, streaming (issue 17).
//!
//! Design choice: like the other benchmarks, the build runs in a subprocess — the
//! `bench_corpus` example of `triseme`, in release — so xtask links nothing heavy and the peak
//! memory the example reads from its own `/proc/self/status` (`VmHWM`) is the build's alone.
//! xtask checks the options first (so a typo fails in a second, not after a release build),
//! relays the example's progress on stderr and prints its one summary line.

use std::process::{Command, ExitCode, Stdio};

use anyhow::{Context, Result, bail};

use crate::args::Args;
use crate::bench::cargo;
use crate::workspace_root;

/// Usage of `cargo xtask bench corpus`.
pub const USAGE: &str = "cargo xtask bench corpus --frames N [--seed S]\n\n\
Generates a synthetic corpus of N frames (468 MediaPipe landmarks, phone alignments, the paper's \
Table 1 planted; triseme-synthetic's streamed generator) and builds it end to end with the default \
build, reading it utterance by utterance (the landmarks are regenerated on every pass, never held). \
Prints one line: `corpus N frames: build S s, peak M MiB, LLE <exact|approximate> on K kept points`. \
N may use k and m (100k, 1m); 1 ≤ N ≤ 20m. S is the generator's seed (default 1).";

/// The largest `--frames`: 20 million frames (~9 days of 25 fps video) is beyond what one
/// machine builds in hours; larger values are typos.
pub const MAX_FRAMES: u64 = 20_000_000;

/// The options of one run.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Options {
    /// Frames to generate.
    pub frames: u64,
    /// The generator's seed.
    pub seed: u64,
}

/// Parses `100000`, `100_000`, `100k` or `1m` as a frame count.
fn parse_frames(v: &str) -> Result<u64> {
    let s = v.trim().to_ascii_lowercase().replace('_', "");
    let (digits, scale) = match s.strip_suffix('k') {
        Some(d) => (d, 1_000),
        None => match s.strip_suffix('m') {
            Some(d) => (d, 1_000_000),
            None => (s.as_str(), 1),
        },
    };
    let n: u64 = match digits.parse::<u64>() {
        Ok(n) if !digits.is_empty() => n,
        Err(_) if !digits.is_empty() && digits.bytes().all(|b| b.is_ascii_digit()) => {
            bail!("option --frames: {v} is too large; at most {MAX_FRAMES} (20m)")
        }
        _ => bail!(
            "option --frames: {v:?} is not a frame count; give a whole number such as 100000, 100k or 1m"
        ),
    };
    let Some(n) = n.checked_mul(scale) else {
        bail!("option --frames: {v} is too large; at most {MAX_FRAMES} (20m)");
    };
    if n == 0 {
        bail!("option --frames: 0 frames is no corpus; give at least 1 (e.g. --frames 100000)");
    }
    if n > MAX_FRAMES {
        bail!(
            "option --frames: {v} is too large; at most {MAX_FRAMES} (20m: ~9 days of 25 fps video, hours of build)"
        );
    }
    Ok(n)
}

impl Options {
    /// Parses the arguments after `bench corpus`.
    pub fn parse(mut args: Args) -> Result<Options> {
        let frames = args.value("--frames")?.context(
            "option --frames is needed: cargo xtask bench corpus --frames N (e.g. --frames 100000)",
        )?;
        let frames = parse_frames(&frames)?;
        let seed = match args.value("--seed")? {
            None => 1,
            Some(v) => v.trim().parse().map_err(|_| {
                anyhow::anyhow!(
                    "option --seed: {v:?} is not a seed; give a whole number 0..=18446744073709551615"
                )
            })?,
        };
        args.finish()?;
        Ok(Options { frames, seed })
    }
}

/// Entry point (after `bench corpus`).
pub fn run(args: Args) -> Result<ExitCode> {
    let opts = Options::parse(args)?;
    let root = workspace_root();
    let (frames, seed) = (opts.frames.to_string(), opts.seed.to_string());
    eprintln!(
        "bench: cargo run --release -p triseme --example bench_corpus -- --frames {frames} --seed {seed}"
    );
    let out = Command::new(cargo())
        .args(["run", "--release", "--quiet", "-p", "triseme", "--example", "bench_corpus", "--"])
        .args(["--frames", &frames, "--seed", &seed])
        .current_dir(&root)
        .stdin(Stdio::null())
        .stderr(Stdio::inherit())
        .output()
        .context("cannot run cargo")?;
    let stdout = String::from_utf8_lossy(&out.stdout);
    if !out.status.success() {
        bail!("the bench_corpus example failed ({}){}", out.status, stdout);
    }
    match stdout.lines().rev().find(|l| l.starts_with("corpus ")) {
        Some(line) => println!("{line}"),
        None => bail!("the bench_corpus example printed no summary line:\n{stdout}"),
    }
    Ok(ExitCode::SUCCESS)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(a: &[&str]) -> Result<Options> {
        Options::parse(Args::new(a.iter().map(|s| s.to_string())))
    }

    fn error(a: &[&str]) -> String {
        parse(a).unwrap_err().to_string()
    }

    #[test]
    fn frames_and_seed_are_parsed() {
        assert_eq!(parse(&["--frames", "100000"]).unwrap(), Options { frames: 100_000, seed: 1 });
        assert_eq!(parse(&["--frames=1m", "--seed", "7"]).unwrap(), Options { frames: 1_000_000, seed: 7 });
        assert_eq!(parse(&["--frames", "100_000"]).unwrap().frames, 100_000);
        assert_eq!(parse(&["--frames", "250K"]).unwrap().frames, 250_000);
        assert_eq!(parse(&["--frames", "20m"]).unwrap().frames, MAX_FRAMES);
    }

    #[test]
    fn bad_frames_and_seeds_name_the_flag_and_the_fix() {
        let e = error(&[]);
        assert!(e.contains("option --frames is needed") && e.contains("--frames 100000"), "{e}");
        let e = error(&["--frames", "0"]);
        assert!(e.contains("option --frames: 0 frames") && e.contains("at least 1"), "{e}");
        for bad in ["abc", "-5", "1.5", "k", "", "1e6"] {
            let e = error(&["--frames", bad]);
            assert!(e.starts_with("option --frames:") && e.contains("whole number"), "{bad:?}: {e}");
        }
        for absurd in ["20000001", "21m", "99999999999999999999", "18446744073709551615m"] {
            let e = error(&["--frames", absurd]);
            assert!(
                e.starts_with("option --frames:") && e.contains("too large") && e.contains("at most"),
                "{e}"
            );
        }
        let e = error(&["--frames", "10", "--seed", "x"]);
        assert!(e.starts_with("option --seed:") && e.contains("whole number"), "{e}");
        let e = error(&["--frames"]);
        assert_eq!(e, "option --frames needs a value");
        let e = error(&["--frames", "10", "--frame", "3"]);
        assert!(e.contains("unexpected argument \"--frame\""), "{e}");
    }
}
