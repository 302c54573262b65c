//! Builds a generated corpus of N frames end to end, streaming (issue 17), and prints one line:
//! `corpus N frames: build S s, peak M MiB, LLE <exact|approximate> on K kept points`.
//!
//! `cargo run --release -p triseme --example bench_corpus -- --frames N [--seed S]`
//! (`cargo xtask bench corpus` runs it). The corpus is `triseme-synthetic`'s streamed
//! generator on the MediaPipe mesh of `fixtures/grid-s1` (468 landmarks, GRID's coordinate
//! convention, 25 fps) with the paper's Table 1 planted: every utterance is regenerated from
//! (seed, index) whenever the build reads it, so its landmarks are never all in memory. The
//! build is the default one ([`triseme::build_source`], the same code path as `triseme build`).
//! The time is the wall time from planning the corpus to the finished model; the peak is this
//! process's `VmHWM`. Stage times and progress go to stderr.

use std::path::Path;
use std::sync::Mutex;
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::Instant;

use triseme::source::{CorpusSource, SyntheticSource};
use triseme::{BuildConfig, Progress};
use triseme_synthetic::corpus::{CorpusConfig, Streamed};

/// Progress on stderr: each stage with the time since the start, and every tenth of a counted
/// stage.
struct Stderr {
    start: Instant,
    stage: Mutex<(String, u64)>,
    done: AtomicU64,
}

impl Progress for Stderr {
    fn stage(&self, name: &str, total: Option<u64>) {
        eprintln!(
            "[{:7.1} s] {name} (resident {:.0} MiB, peak so far {:.0} MiB)",
            self.start.elapsed().as_secs_f64(),
            status_mib("VmRSS:"),
            status_mib("VmHWM:")
        );
        *self.stage.lock().expect("not poisoned") = (name.to_owned(), total.unwrap_or(0));
        self.done.store(0, Ordering::Relaxed);
    }

    fn advance(&self, n: u64) {
        let done = self.done.fetch_add(n, Ordering::Relaxed) + n;
        let stage = self.stage.lock().expect("not poisoned");
        let step = (stage.1 / 10).max(1);
        if stage.1 > 0 && done.is_multiple_of(step) {
            eprintln!("[{:7.1} s]   {}: {done}/{}", self.start.elapsed().as_secs_f64(), stage.0, stage.1);
        }
    }

    fn note(&self, message: &str) {
        eprintln!("note: {message}");
    }
}

/// A `/proc/self/status` field (`VmHWM:` the peak resident set, `VmRSS:` the current one) in
/// MiB.
fn status_mib(field: &str) -> f64 {
    std::fs::read_to_string("/proc/self/status")
        .ok()
        .and_then(|s| {
            s.lines()
                .find(|l| l.starts_with(field))
                .and_then(|l| l.split_whitespace().nth(1)?.parse::<f64>().ok())
        })
        .map_or(f64::NAN, |kib| kib / 1024.0)
}

fn value(args: &[String], name: &str) -> Option<String> {
    args.iter().position(|a| a == name).and_then(|i| args.get(i + 1)).cloned()
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let frames: usize = value(&args, "--frames")
        .ok_or("--frames N is needed")?
        .parse()
        .map_err(|_| "--frames: not a whole number of frames")?;
    if frames == 0 {
        return Err("--frames: at least 1".into());
    }
    let seed: u64 =
        value(&args, "--seed").map_or(Ok(1), |s| s.parse()).map_err(|_| "--seed: not a whole number")?;
    let mesh_path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fixtures/grid-s1/face_topology.obj");
    let mesh = triseme_formats::read_obj(&mesh_path)?;
    let start = Instant::now();
    let cfg = CorpusConfig::new(triseme_taxonomy::paper_table1(), mesh.vertices, seed);
    let source = SyntheticSource::new(Streamed::new(&cfg)?, frames);
    eprintln!(
        "[{:7.1} s] planned {} utterances, {} frames",
        start.elapsed().as_secs_f64(),
        source.len(),
        source.total_frames()
    );
    let config = BuildConfig::default();
    let progress = Stderr { start, stage: Mutex::new((String::new(), 0)), done: AtomicU64::new(0) };
    let (model, report) = triseme::build_source(&source, &config, &progress)?;
    let seconds = start.elapsed().as_secs_f64();
    let peak = status_mib("VmHWM:");
    let stages: Vec<String> = report.seconds.iter().map(|(n, s)| format!("{n} {s:.2}s")).collect();
    eprintln!("stages: {}", stages.join(", "));
    eprintln!(
        "thinning: k = {:.4}, {} of {} samples kept; LLE solver {}; {} triphones",
        model.thinning.threshold,
        model.thinning.kept,
        model.thinning.samples,
        model.lle.solver,
        report.triphones
    );
    let exact = if model.lle.solver.starts_with("Direct") { "exact" } else { "approximate" };
    println!(
        "corpus {} frames: build {seconds:.1} s, peak {peak:.0} MiB, LLE {exact} on {} kept points",
        report.frames, model.thinning.kept
    );
    Ok(())
}
