//! `cargo xtask bench`: the benchmark report `docs/benchmarks.md`, and `cargo xtask bench lle`
//! (our LLE against scikit-learn, side by side).
//!
//! Design choice: everything heavy runs as a subprocess — `cargo bench` for the criterion
//! suites (each with its own `CRITERION_HOME`, so the results read back are this run's and no
//! other's), the `bench_vs_sklearn` example for LLE, and the release `triseme` binary under
//! `/usr/bin/time -v` for the GRID build's wall time and peak memory. xtask itself links
//! nothing that pulls in faer; it only reads what those processes leave behind (criterion's
//! `estimates.json` and `sample.json`, the example's table, GNU time's report) and writes the
//! Markdown. The report states the machine and its load, because on a shared 2-core machine
//! the numbers move with whatever else runs.

use std::collections::BTreeMap;
use std::ffi::OsString;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::{Command, ExitCode, Stdio};
use std::time::{Instant, SystemTime, UNIX_EPOCH};

use anyhow::{Context, Result, bail, ensure};

use crate::args::Args;
use crate::fsutil::write_output;
use crate::workspace_root;

/// Usage text.
pub const USAGE: &str = "\
cargo xtask bench [lle] [OPTIONS]
cargo xtask bench corpus --frames N [--seed S]   (see src/bench_corpus.rs)

Without `lle`: runs every criterion suite of the workspace (short measurement times), our LLE
against scikit-learn, the GRID model build (release `triseme build`, repeated, under
/usr/bin/time -v for peak memory) and the end-to-end `triseme synth`, then writes
docs/benchmarks.md with the machine, the exact commands, medians and min-max.
With `lle`: only the side-by-side LLE table of the bench_vs_sklearn example, relayed as is.

  --sizes LIST          LLE sizes (default 2k,17k,50k)
  --big                 add 200k and 1m to the LLE sizes
  --runs N              LLE runs per size up to 50k, median reported (default 3)
  --sklearn MODE        auto|never|force, passed to the example (force: scikit-learn above 50k)
  --measurement-time S  criterion measurement time per benchmark, seconds (default 2)
  --warm-up-time S      criterion warm-up per benchmark, seconds (default 1)
  --suites LIST         only these suites: crate names or crate:bench (default all)
  --skip LIST           leave out parts: criterion, lle, build (comma-separated)
  --repeat N            repetitions of the GRID build and of `triseme synth` (default 3)
  --grid DIR            GRID corpus (default $TRISEME_GRID_DIR, else ../shared/data/grid-s1)
  --out PATH            the report (default docs/benchmarks.md)";

/// The report, relative to the workspace root.
pub const DEFAULT_OUT: &str = "docs/benchmarks.md";
/// LLE sizes by default.
pub const DEFAULT_SIZES: &str = "2k,17k,50k";
/// Added by `--big`.
pub const BIG_SIZES: &str = "200k,1m";

// ---------------------------------------------------------------------------------------------
// Tools shared with `experiment`.

/// Cargo's target directory as cargo itself would choose it: `$CARGO_TARGET_DIR` (relative to
/// the workspace root when relative), else `<root>/target`.
pub fn target_dir(root: &Path) -> PathBuf {
    match std::env::var_os("CARGO_TARGET_DIR") {
        Some(dir) if !dir.is_empty() => root.join(dir),
        _ => root.join("target"),
    }
}

/// The cargo that runs us (`$CARGO`), else `cargo` from the path.
pub fn cargo() -> OsString {
    std::env::var_os("CARGO").unwrap_or_else(|| "cargo".into())
}

/// The GRID corpus directory: `explicit`, else `$TRISEME_GRID_DIR`, else
/// `<root>/../shared/data/grid-s1`.
pub fn grid_dir(explicit: Option<PathBuf>, root: &Path) -> PathBuf {
    explicit
        .or_else(|| std::env::var_os("TRISEME_GRID_DIR").filter(|v| !v.is_empty()).map(PathBuf::from))
        .unwrap_or_else(|| root.join("../shared/data/grid-s1"))
}

/// One row of a GRID `manifest.tsv`.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ManifestRow {
    /// Utterance name.
    pub name: String,
    /// Frames.
    pub frames: usize,
}

/// Parses a manifest (`utt<TAB>frames<TAB>…` with a header line).
pub fn parse_manifest(text: &str, origin: &str) -> Result<Vec<ManifestRow>> {
    let mut lines = text.lines().enumerate();
    match lines.next() {
        Some((_, h)) if h.starts_with("utt\tframes") => {}
        Some((_, h)) => bail!("{origin}:1: expected a header starting with utt<TAB>frames, found {h:?}"),
        None => bail!("{origin}: empty manifest"),
    }
    let mut rows = Vec::new();
    for (i, line) in lines {
        if line.trim().is_empty() {
            continue;
        }
        let mut f = line.split('\t');
        let name = f.next().unwrap_or_default().trim();
        let frames = f.next().unwrap_or_default().trim();
        ensure!(!name.is_empty(), "{origin}:{}: empty utterance name", i + 1);
        let frames = frames
            .parse()
            .map_err(|_| anyhow::anyhow!("{origin}:{}: frame count {frames:?} is not a number", i + 1))?;
        rows.push(ManifestRow { name: name.to_owned(), frames });
    }
    ensure!(!rows.is_empty(), "{origin}: no utterances");
    Ok(rows)
}

/// Reads a manifest file.
pub fn read_manifest(path: &Path) -> Result<Vec<ManifestRow>> {
    let text = std::fs::read_to_string(path).with_context(|| format!("cannot read {}", path.display()))?;
    parse_manifest(&text, &path.display().to_string())
}

/// The project-wide split: the last `held_out` rows are held out (returned in manifest order),
/// the others are the training set (returned in name order).
pub fn held_out_split(rows: &[ManifestRow], held_out: usize) -> Result<(Vec<String>, Vec<String>)> {
    ensure!(
        held_out < rows.len(),
        "the manifest has {} rows, too few to hold out {held_out} and train on the rest",
        rows.len()
    );
    let cut = rows.len() - held_out;
    let mut train: Vec<String> = rows[..cut].iter().map(|r| r.name.clone()).collect();
    train.sort();
    Ok((train, rows[cut..].iter().map(|r| r.name.clone()).collect()))
}

/// `cargo build --release -p triseme-cli` (output relayed on failure); returns the binary.
pub fn build_cli(root: &Path) -> Result<PathBuf> {
    let status = Command::new(cargo())
        .args(["build", "--release", "--quiet", "-p", "triseme-cli"])
        .current_dir(root)
        .status()
        .context("cannot run cargo build")?;
    ensure!(status.success(), "cargo build --release -p triseme-cli failed ({status})");
    let bin = target_dir(root).join("release").join(format!("triseme{}", std::env::consts::EXE_SUFFIX));
    ensure!(bin.is_file(), "{}: not built", bin.display());
    Ok(bin)
}

// ---------------------------------------------------------------------------------------------
// Parsers of what the subprocesses leave behind.

/// One criterion benchmark's result.
#[derive(Debug, Clone, PartialEq)]
pub struct CriterionResult {
    /// `group/function/value`.
    pub id: String,
    /// Median time per iteration (ns), criterion's point estimate.
    pub median_ns: f64,
    /// Criterion's 95 % confidence interval of the median (ns).
    pub median_ci: (f64, f64),
    /// Fastest and slowest sample, per iteration (ns).
    pub min_max_ns: (f64, f64),
    /// Samples taken.
    pub samples: usize,
}

fn json_f64(v: &serde_json::Value, path: &[&str], origin: &str) -> Result<f64> {
    let mut cur = v;
    for p in path {
        cur = cur.get(p).with_context(|| format!("{origin}: no {}", path.join(".")))?;
    }
    cur.as_f64().with_context(|| format!("{origin}: {} is {cur}, not a number", path.join(".")))
}

/// Reads one benchmark from criterion's `new/` directory (`benchmark.json`, `estimates.json`,
/// `sample.json`).
pub fn read_criterion_dir(new: &Path) -> Result<CriterionResult> {
    let read = |name: &str| -> Result<(serde_json::Value, String)> {
        let path = new.join(name);
        let text =
            std::fs::read_to_string(&path).with_context(|| format!("cannot read {}", path.display()))?;
        let origin = path.display().to_string();
        Ok((serde_json::from_str(&text).with_context(|| format!("{origin}: not JSON"))?, origin))
    };
    let (bench, origin) = read("benchmark.json")?;
    let id = bench
        .get("full_id")
        .and_then(serde_json::Value::as_str)
        .with_context(|| format!("{origin}: no full_id"))?
        .to_owned();
    let (est, origin) = read("estimates.json")?;
    let median_ns = json_f64(&est, &["median", "point_estimate"], &origin)?;
    let lo = json_f64(&est, &["median", "confidence_interval", "lower_bound"], &origin)?;
    let hi = json_f64(&est, &["median", "confidence_interval", "upper_bound"], &origin)?;
    let (sample, origin) = read("sample.json")?;
    let nums = |key: &str| -> Result<Vec<f64>> {
        sample
            .get(key)
            .and_then(serde_json::Value::as_array)
            .with_context(|| format!("{origin}: no {key} array"))?
            .iter()
            .map(|v| v.as_f64().with_context(|| format!("{origin}: {key} holds {v}")))
            .collect()
    };
    let (iters, times) = (nums("iters")?, nums("times")?);
    ensure!(iters.len() == times.len() && !iters.is_empty(), "{origin}: iters and times differ in length");
    let per: Vec<f64> = times.iter().zip(&iters).map(|(t, n)| t / n.max(1.0)).collect();
    let min = per.iter().copied().fold(f64::INFINITY, f64::min);
    let max = per.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    Ok(CriterionResult { id, median_ns, median_ci: (lo, hi), min_max_ns: (min, max), samples: per.len() })
}

/// Every benchmark under a `CRITERION_HOME`, sorted by id.
pub fn read_criterion_home(home: &Path) -> Result<Vec<CriterionResult>> {
    let mut out = Vec::new();
    let mut stack = vec![home.to_path_buf()];
    while let Some(dir) = stack.pop() {
        let Ok(entries) = std::fs::read_dir(&dir) else { continue };
        for e in entries.flatten() {
            let path = e.path();
            if !path.is_dir() {
                continue;
            }
            if e.file_name() == "new" && path.join("benchmark.json").is_file() {
                out.push(read_criterion_dir(&path)?);
            } else if e.file_name() != "base" && e.file_name() != "change" && e.file_name() != "report" {
                stack.push(path);
            }
        }
    }
    out.sort_by(|a, b| a.id.cmp(&b.id));
    Ok(out)
}

/// A criterion suite: a crate and one of its `[[bench]]` targets.
#[derive(Debug, Clone, PartialEq, Eq, PartialOrd, Ord)]
pub struct Suite {
    /// Package name.
    pub package: String,
    /// Bench target name.
    pub bench: String,
    /// Its `required-features` (passed to `cargo bench --features`).
    pub features: Vec<String>,
}

/// The `[package] name` and the `[[bench]]`s (name, `required-features`) of a Cargo manifest
/// (line-based: the workspace's manifests keep to the plain `key = "value"` layout).
pub fn manifest_benches(toml: &str) -> (Option<String>, Vec<(String, Vec<String>)>) {
    let (mut section, mut package, mut benches) = (String::new(), None, Vec::<(String, Vec<String>)>::new());
    for line in toml.lines().map(str::trim) {
        if line.starts_with('[') {
            section = line.to_owned();
            continue;
        }
        let value_of = |key: &str| {
            line.strip_prefix(key).map(str::trim_start).and_then(|r| r.strip_prefix('=')).map(str::trim)
        };
        if let Some(list) = value_of("required-features")
            && section == "[[bench]]"
            && let Some(last) = benches.last_mut()
        {
            let inner = list.trim_start_matches('[').trim_end_matches(']');
            last.1 = inner
                .split(',')
                .map(|f| f.trim().trim_matches('"').to_owned())
                .filter(|f| !f.is_empty())
                .collect();
            continue;
        }
        let Some(value) = value_of("name") else { continue };
        let value = value.trim_matches('"').to_owned();
        match section.as_str() {
            "[package]" => package = Some(value),
            "[[bench]]" => benches.push((value, Vec::new())),
            _ => {}
        }
    }
    (package, benches)
}

/// Every suite under `<root>/crates/*`, sorted.
pub fn discover_suites(root: &Path) -> Result<Vec<Suite>> {
    let dir = root.join("crates");
    let mut out = Vec::new();
    for e in std::fs::read_dir(&dir).with_context(|| format!("cannot list {}", dir.display()))?.flatten() {
        let manifest = e.path().join("Cargo.toml");
        let Ok(text) = std::fs::read_to_string(&manifest) else { continue };
        let (package, benches) = manifest_benches(&text);
        if let Some(package) = package {
            out.extend(benches.into_iter().map(|(bench, features)| Suite {
                package: package.clone(),
                bench,
                features,
            }));
        }
    }
    out.sort();
    Ok(out)
}

/// What GNU time's `-v` report says about one run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TimeReport {
    /// Wall clock (s).
    pub wall_s: f64,
    /// User + system CPU (s).
    pub cpu_s: f64,
    /// Maximum resident set size (KiB).
    pub max_rss_kib: f64,
}

/// Parses GNU time's `-v` report (anywhere in `text`).
pub fn parse_gnu_time(text: &str) -> Option<TimeReport> {
    let field = |key: &str| text.lines().find_map(|l| l.trim().strip_prefix(key).map(str::trim));
    let wall = field("Elapsed (wall clock) time (h:mm:ss or m:ss):")?;
    let mut wall_s = 0.0;
    for part in wall.split(':') {
        wall_s = wall_s * 60.0 + part.parse::<f64>().ok()?;
    }
    let user: f64 = field("User time (seconds):")?.parse().ok()?;
    let sys: f64 = field("System time (seconds):")?.parse().ok()?;
    let max_rss_kib = field("Maximum resident set size (kbytes):")?.parse().ok()?;
    Some(TimeReport { wall_s, cpu_s: user + sys, max_rss_kib })
}

/// One row of the `bench_vs_sklearn` table.
#[derive(Debug, Clone, PartialEq)]
pub struct LleRow {
    /// Points.
    pub n: usize,
    /// Our median time (s).
    pub ours_s: f64,
    /// Our fastest and slowest run (s), from the example's diagnostics.
    pub ours_min_max: Option<(f64, f64)>,
    /// scikit-learn's time (s), when it ran.
    pub sklearn_s: Option<f64>,
    /// Our peak memory (MiB, `VmHWM` of the child that fitted it).
    pub peak_mib: f64,
    /// Which solver we used.
    pub solver: String,
    /// Cosines of the principal angles between the two embeddings.
    pub cosines: Vec<f64>,
}

/// Parses the example's stdout table and, from its stderr, each size's run times.
pub fn parse_lle(stdout: &str, stderr: &str) -> Vec<LleRow> {
    let times: BTreeMap<usize, Vec<f64>> = stderr
        .lines()
        .filter_map(|l| {
            let rest = l.strip_prefix("N=")?;
            let (n, rest) = rest.split_once(' ')?;
            let list = rest.strip_prefix("times [")?.split(']').next()?;
            let v: Vec<f64> = list.split(',').filter_map(|x| x.trim().parse().ok()).collect();
            Some((n.parse().ok()?, v))
        })
        .collect();
    stdout
        .lines()
        .filter_map(|l| {
            let f: Vec<&str> = l.split_whitespace().collect();
            if f.len() < 6 {
                return None;
            }
            let n: usize = f[0].parse().ok()?;
            let ours_s: f64 = f[1].parse().ok()?;
            let ours_min_max = times.get(&n).filter(|v| !v.is_empty()).map(|v| {
                (v.iter().copied().fold(f64::INFINITY, f64::min), v.iter().copied().fold(0.0, f64::max))
            });
            Some(LleRow {
                n,
                ours_s,
                ours_min_max,
                sklearn_s: f[2].parse().ok(),
                peak_mib: f[4].parse().ok()?,
                solver: f[5].to_owned(),
                cosines: f[6..].iter().filter_map(|c| c.parse().ok()).collect(),
            })
        })
        .collect()
}

/// The duration in seconds at the end of a synthesis bench id (`…/3.00s`).
pub fn speech_seconds(id: &str) -> Option<f64> {
    id.rsplit('/').next()?.strip_suffix('s')?.parse().ok()
}

// ---------------------------------------------------------------------------------------------
// Formatting.

/// A duration in ns with a unit that keeps 3–4 significant digits.
pub fn fmt_ns(ns: f64) -> String {
    if !ns.is_finite() {
        return "n/a".to_owned();
    }
    let (v, unit) = if ns >= 1e9 {
        (ns / 1e9, "s")
    } else if ns >= 1e6 {
        (ns / 1e6, "ms")
    } else if ns >= 1e3 {
        (ns / 1e3, "µs")
    } else {
        (ns, "ns")
    };
    let digits = if v >= 100.0 {
        1
    } else if v >= 10.0 {
        2
    } else {
        3
    };
    format!("{v:.digits$} {unit}")
}

/// The median of the finite values of `v` (NaN when there are none).
fn finite_median(v: &[f64]) -> f64 {
    let mut finite: Vec<f64> = v.iter().copied().filter(|x| x.is_finite()).collect();
    triseme_util::stats::median(&mut finite).unwrap_or(f64::NAN)
}

fn min_max(v: &[f64]) -> (f64, f64) {
    v.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| (a.min(x), b.max(x)))
}

/// UTC `YYYY-MM-DD HH:MM` of a Unix time (civil-from-days, proleptic Gregorian).
pub fn utc_date(unix: u64) -> String {
    let days = (unix / 86_400) as i64;
    let secs = unix % 86_400;
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z.rem_euclid(146_097);
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let d = doy - (153 * mp + 2) / 5 + 1;
    let m = if mp < 10 { mp + 3 } else { mp - 9 };
    let y = yoe + era * 400 + i64::from(m <= 2);
    format!("{y:04}-{m:02}-{d:02} {:02}:{:02} UTC", secs / 3600, secs % 3600 / 60)
}

// ---------------------------------------------------------------------------------------------
// The machine.

/// What the report says about the machine.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Machine {
    /// CPU model.
    pub cpu: String,
    /// Logical CPUs listed by the kernel, and how many this process may use.
    pub cores: (usize, usize),
    /// Total memory (GiB).
    pub memory_gib: f64,
    /// OS name and kernel.
    pub os: String,
    /// `rustc -V`, `cargo -V`.
    pub toolchain: String,
    /// Git commit (and whether the tree had changes).
    pub commit: String,
    /// Date (UTC).
    pub date: String,
}

fn first_line_of(cmd: &mut Command) -> String {
    cmd.output()
        .ok()
        .filter(|o| o.status.success())
        .and_then(|o| String::from_utf8(o.stdout).ok())
        .and_then(|s| s.lines().next().map(str::to_owned))
        .unwrap_or_else(|| "unknown".to_owned())
}

/// Probes the machine.
pub fn machine(root: &Path) -> Machine {
    let cpuinfo = std::fs::read_to_string("/proc/cpuinfo").unwrap_or_default();
    let cpu = cpuinfo
        .lines()
        .find_map(|l| {
            l.strip_prefix("model name").and_then(|r| r.split_once(':')).map(|(_, v)| v.trim().to_owned())
        })
        .unwrap_or_else(|| "unknown".to_owned());
    let listed = cpuinfo.lines().filter(|l| l.starts_with("processor")).count();
    let usable = std::thread::available_parallelism().map_or(1, usize::from);
    let meminfo = std::fs::read_to_string("/proc/meminfo").unwrap_or_default();
    let memory_gib = meminfo
        .lines()
        .find_map(|l| l.strip_prefix("MemTotal:"))
        .and_then(|r| r.split_whitespace().next()?.parse::<f64>().ok())
        .map_or(f64::NAN, |kib| kib / 1024.0 / 1024.0);
    let os_release = std::fs::read_to_string("/etc/os-release").unwrap_or_default();
    let os_name = os_release
        .lines()
        .find_map(|l| l.strip_prefix("PRETTY_NAME="))
        .map_or_else(|| std::env::consts::OS.to_owned(), |v| v.trim_matches('"').to_owned());
    let kernel = std::fs::read_to_string("/proc/sys/kernel/osrelease").unwrap_or_default();
    let os = format!("{os_name}, Linux {}", kernel.trim());
    let rustc = first_line_of(Command::new("rustc").arg("-V"));
    let cargo_v = first_line_of(Command::new(cargo()).arg("-V"));
    let head = first_line_of(Command::new("git").args(["rev-parse", "--short=10", "HEAD"]).current_dir(root));
    let dirty = Command::new("git")
        .args(["status", "--porcelain", "--untracked-files=no"])
        .current_dir(root)
        .output()
        .is_ok_and(|o| !o.stdout.is_empty());
    let commit = if dirty { format!("{head} (with uncommitted changes)") } else { head };
    let now = SystemTime::now().duration_since(UNIX_EPOCH).map_or(0, |d| d.as_secs());
    Machine {
        cpu,
        cores: (listed.max(usable), usable),
        memory_gib,
        os,
        toolchain: format!("{rustc}; {cargo_v}"),
        commit,
        date: utc_date(now),
    }
}

fn load_average() -> String {
    std::fs::read_to_string("/proc/loadavg")
        .map(|s| s.split_whitespace().take(3).collect::<Vec<_>>().join(" "))
        .unwrap_or_else(|_| "unknown".to_owned())
}

// ---------------------------------------------------------------------------------------------
// The run.

/// Options of `bench`.
#[derive(Debug, Clone)]
struct Options {
    lle_only: bool,
    sizes: String,
    runs: usize,
    sklearn: String,
    measurement: f64,
    warm_up: f64,
    suites: Option<Vec<String>>,
    skip: Vec<String>,
    repeat: usize,
    grid: PathBuf,
    out: PathBuf,
    invocation: String,
}

fn parse_number<T: std::str::FromStr>(name: &str, v: &str) -> Result<T> {
    v.parse().map_err(|_| anyhow::anyhow!("option {name}: {v:?} is not a valid number"))
}

impl Options {
    fn parse(mut args: Args, root: &Path) -> Result<Options> {
        let mut invocation = vec!["cargo xtask bench".to_owned()];
        let lle_only = args.flag("lle");
        if lle_only {
            invocation.push("lle".into());
        }
        let big = args.flag("--big");
        let mut take = |name: &str| -> Result<Option<String>> {
            let v = args.value(name)?;
            if let Some(v) = &v {
                invocation.push(format!("{name} {v}"));
            }
            Ok(v)
        };
        let mut sizes = take("--sizes")?.unwrap_or_else(|| DEFAULT_SIZES.to_owned());
        if big {
            sizes = format!("{sizes},{BIG_SIZES}");
        }
        let runs = take("--runs")?.map_or(Ok(3), |v| parse_number("--runs", &v))?;
        let sklearn = take("--sklearn")?.unwrap_or_else(|| "auto".to_owned());
        ensure!(
            ["auto", "never", "force"].contains(&sklearn.as_str()),
            "option --sklearn: {sklearn:?} is not auto, never or force"
        );
        let measurement =
            take("--measurement-time")?.map_or(Ok(2.0), |v| parse_number("--measurement-time", &v))?;
        let warm_up = take("--warm-up-time")?.map_or(Ok(1.0), |v| parse_number("--warm-up-time", &v))?;
        ensure!(measurement > 0.0 && warm_up > 0.0, "criterion times must be positive");
        let suites = take("--suites")?.map(|v| v.split(',').map(|s| s.trim().to_owned()).collect());
        let skip: Vec<String> =
            take("--skip")?.map(|v| v.split(',').map(|s| s.trim().to_owned()).collect()).unwrap_or_default();
        for s in &skip {
            ensure!(["criterion", "lle", "build"].contains(&s.as_str()), "option --skip: unknown part {s:?}");
        }
        let repeat = take("--repeat")?.map_or(Ok(3), |v| parse_number("--repeat", &v))?;
        ensure!(repeat >= 1, "option --repeat: at least 1");
        let cwd = std::env::current_dir().context("cannot determine the current directory")?;
        let grid = grid_dir(take("--grid")?.map(|p| cwd.join(p)), root);
        let out = take("--out")?.map_or_else(|| root.join(DEFAULT_OUT), |p| cwd.join(p));
        if big {
            invocation.push("--big".into());
        }
        args.finish()?;
        Ok(Options {
            lle_only,
            sizes,
            runs,
            sklearn,
            measurement,
            warm_up,
            suites,
            skip,
            repeat,
            grid,
            out,
            invocation: invocation.join(" "),
        })
    }
}

fn lle_command(opts: &Options, out_dir: &Path) -> Command {
    let mut cmd = Command::new(cargo());
    cmd.args(["run", "--release", "--quiet", "-p", "triseme-lle", "--example", "bench_vs_sklearn", "--"])
        .args(["--sizes", &opts.sizes, "--runs", &opts.runs.to_string(), "--sklearn", &opts.sklearn])
        .arg("--out")
        .arg(out_dir);
    cmd
}

fn lle_command_text(opts: &Options) -> String {
    format!(
        "cargo run --release -p triseme-lle --example bench_vs_sklearn -- --sizes {} --runs {} --sklearn {}",
        opts.sizes, opts.runs, opts.sklearn
    )
}

/// What one suite gave.
#[derive(Debug, Clone)]
struct SuiteRun {
    suite: Suite,
    command: String,
    seconds: f64,
    results: Vec<CriterionResult>,
    failure: Option<String>,
}

/// One timed subprocess under GNU time.
#[derive(Debug, Clone)]
struct Timed {
    what: String,
    command: String,
    runs: Vec<TimeReport>,
    note: Option<String>,
}

fn tail(text: &str, lines: usize) -> String {
    let v: Vec<&str> = text.lines().collect();
    v[v.len().saturating_sub(lines)..].join("\n")
}

fn run_suite(root: &Path, suite: &Suite, opts: &Options, home: &Path, logs: &Path) -> Result<SuiteRun> {
    let _ = std::fs::remove_dir_all(home);
    std::fs::create_dir_all(home).with_context(|| format!("cannot create {}", home.display()))?;
    let flags = [
        "--warm-up-time".to_owned(),
        opts.warm_up.to_string(),
        "--measurement-time".to_owned(),
        opts.measurement.to_string(),
        "--noplot".to_owned(),
    ];
    let features: Vec<String> = if suite.features.is_empty() {
        Vec::new()
    } else {
        vec!["--features".to_owned(), suite.features.join(",")]
    };
    let command = format!(
        "cargo bench -p {} --bench {}{} -- {}",
        suite.package,
        suite.bench,
        features.iter().map(|f| format!(" {f}")).collect::<String>(),
        flags.join(" ")
    );
    eprintln!("bench: {command}");
    let t = Instant::now();
    let out = Command::new(cargo())
        .args(["bench", "--quiet", "-p", &suite.package, "--bench", &suite.bench])
        .args(&features)
        .arg("--")
        .args(&flags)
        .env("CRITERION_HOME", home)
        .current_dir(root)
        .stdin(Stdio::null())
        .output()
        .with_context(|| format!("cannot run {command}"))?;
    let seconds = t.elapsed().as_secs_f64();
    let text = format!("{}{}", String::from_utf8_lossy(&out.stdout), String::from_utf8_lossy(&out.stderr));
    write_output(&logs.join(format!("{}-{}.log", suite.package, suite.bench)), text.as_bytes())?;
    let results = read_criterion_home(home)?;
    let failure = (!out.status.success()).then(|| format!("exit {}: {}", out.status, tail(&text, 8)));
    Ok(SuiteRun { suite: suite.clone(), command, seconds, results, failure })
}

fn time_runs(
    what: &str,
    program: &Path,
    args: &[OsString],
    display: String,
    repeat: usize,
    logs: &Path,
) -> Result<Timed> {
    let gnu_time = Path::new("/usr/bin/time");
    let mut runs = Vec::new();
    let mut note = None;
    for i in 0..repeat {
        eprintln!("bench: {what} ({}/{repeat})", i + 1);
        let (out, wall) = if gnu_time.is_file() {
            let t = Instant::now();
            let o = Command::new(gnu_time).arg("-v").arg(program).args(args).stdin(Stdio::null()).output()?;
            (o, t.elapsed().as_secs_f64())
        } else {
            let t = Instant::now();
            let o = Command::new(program).args(args).stdin(Stdio::null()).output()?;
            (o, t.elapsed().as_secs_f64())
        };
        let text =
            format!("{}{}", String::from_utf8_lossy(&out.stdout), String::from_utf8_lossy(&out.stderr));
        write_output(&logs.join(format!("{}-{}.log", what.replace(' ', "-"), i + 1)), text.as_bytes())?;
        ensure!(out.status.success(), "{display} failed ({}):\n{}", out.status, tail(&text, 10));
        match parse_gnu_time(&text) {
            Some(r) => runs.push(r),
            None => {
                note = Some(
                    "/usr/bin/time is missing (`apt-get install time`): wall time only, no peak memory"
                        .to_owned(),
                );
                runs.push(TimeReport { wall_s: wall, cpu_s: f64::NAN, max_rss_kib: f64::NAN });
            }
        }
    }
    Ok(Timed { what: what.to_owned(), command: format!("/usr/bin/time -v {display}"), runs, note })
}

/// Entry point of `cargo xtask bench`.
pub fn run(mut args: Args) -> Result<ExitCode> {
    if args.flag("live") {
        return crate::bench_live::run(args);
    }
    if args.flag("corpus") {
        return crate::bench_corpus::run(args);
    }
    let root = workspace_root();
    let opts = Options::parse(args, &root)?;
    let work = target_dir(&root).join("xtask-bench");
    let logs = work.join("logs");
    std::fs::create_dir_all(&logs).with_context(|| format!("cannot create {}", logs.display()))?;
    if opts.lle_only {
        let status =
            lle_command(&opts, &work.join("lle")).current_dir(&root).status().context("cannot run cargo")?;
        return Ok(if status.success() { ExitCode::SUCCESS } else { ExitCode::FAILURE });
    }
    let started = Instant::now();
    let machine = machine(&root);
    let load_before = load_average();
    let mut commands = Vec::new();

    // Criterion suites.
    let mut suites_run = Vec::new();
    if !opts.skip.iter().any(|s| s == "criterion") {
        let mut suites = discover_suites(&root)?;
        if let Some(only) = &opts.suites {
            suites.retain(|s| {
                only.iter().any(|o| *o == s.package || *o == format!("{}:{}", s.package, s.bench))
            });
            ensure!(!suites.is_empty(), "option --suites: no suite matches {only:?}");
        }
        for suite in &suites {
            let home = work.join("criterion").join(format!("{}-{}", suite.package, suite.bench));
            let r = run_suite(&root, suite, &opts, &home, &logs)?;
            commands.push(r.command.clone());
            suites_run.push(r);
        }
    }

    // LLE side by side.
    let mut lle = None;
    if !opts.skip.iter().any(|s| s == "lle") {
        eprintln!("bench: {}", lle_command_text(&opts));
        let out = lle_command(&opts, &work.join("lle")).current_dir(&root).stdin(Stdio::null()).output()?;
        let (stdout, stderr) = (String::from_utf8_lossy(&out.stdout), String::from_utf8_lossy(&out.stderr));
        write_output(&logs.join("lle.log"), format!("{stdout}{stderr}").as_bytes())?;
        commands.push(lle_command_text(&opts));
        let failure = (!out.status.success()).then(|| format!("exit {}: {}", out.status, tail(&stderr, 8)));
        lle = Some((parse_lle(&stdout, &stderr), stdout.lines().next().map(str::to_owned), failure));
    }

    // GRID build and end-to-end synthesis.
    let mut timed = Vec::new();
    let mut build_note = None;
    if !opts.skip.iter().any(|s| s == "build") {
        let manifest = opts.grid.join("manifest.tsv");
        if manifest.is_file() {
            let rows = read_manifest(&manifest)?;
            let (train, held) = held_out_split(&rows, 100)?;
            let list = work.join("heldout.txt");
            write_output(&list, (held.join("\n") + "\n").as_bytes())?;
            eprintln!("bench: cargo build --release -p triseme-cli");
            let bin = build_cli(&root)?;
            commands.push("cargo build --release -p triseme-cli".to_owned());
            let model = work.join("grid400.tsm");
            let grid_show = crate::experiment::relative_path(&root, &opts.grid);
            let t = time_runs(
                "triseme build",
                &bin,
                &[
                    "build".into(),
                    opts.grid.clone().into(),
                    "-o".into(),
                    model.clone().into(),
                    "--exclude".into(),
                    list.into(),
                    "-q".into(),
                ],
                format!(
                    "target/release/triseme build {grid_show} -o grid400.tsm --exclude heldout.txt -q   # {} utterances",
                    train.len()
                ),
                opts.repeat,
                &logs,
            )?;
            commands.push(t.command.clone());
            timed.push(t);
            let target = opts.grid.join("utterances").join(format!("{}.TextGrid", held[0]));
            let t = time_runs(
                "triseme synth",
                &bin,
                &[
                    "synth".into(),
                    model.clone().into(),
                    "--alignment".into(),
                    target.into(),
                    "-o".into(),
                    work.join("synth.npy").into(),
                    "-q".into(),
                ],
                format!(
                    "target/release/triseme synth grid400.tsm --alignment {grid_show}/utterances/{}.TextGrid -o synth.npy -q",
                    held[0]
                ),
                opts.repeat,
                &logs,
            )?;
            commands.push(t.command.clone());
            timed.push(t);
            if let Ok(meta) = std::fs::metadata(&model) {
                build_note =
                    Some(format!("The model bundle is {:.1} MiB.", meta.len() as f64 / 1024.0 / 1024.0));
            }
        } else {
            build_note =
                Some(format!("skipped: no GRID corpus at {} (pass --grid DIR)", opts.grid.display()));
        }
    }

    let report = Report {
        machine,
        invocation: opts.invocation.clone(),
        load: (load_before, load_average()),
        minutes: started.elapsed().as_secs_f64() / 60.0,
        criterion: (opts.warm_up, opts.measurement),
        commands,
        suites: suites_run,
        lle,
        timed,
        build_note,
    };
    let previous = std::fs::read_to_string(&opts.out).unwrap_or_default();
    let md = keep_hand_section(report.render(), &previous);
    write_output(&opts.out, md.as_bytes())?;
    println!("wrote {}", opts.out.display());
    let failed = report.suites.iter().filter(|s| s.failure.is_some()).count()
        + usize::from(report.lle.as_ref().is_some_and(|l| l.2.is_some()));
    if failed > 0 {
        eprintln!("bench: {failed} part(s) failed; see the report and {}", logs.display());
        return Ok(ExitCode::FAILURE);
    }
    Ok(ExitCode::SUCCESS)
}

/// The line that starts the report's hand-recorded part (measurements whose commands are too
/// long or need too much of the machine to repeat on every regeneration, each with its command
/// and date): everything from it to the end of the previous report is kept.
pub const HAND_MARKER: &str = "<!-- hand-recorded below this line: kept as it is by `cargo xtask bench` -->";

/// `generated`, followed by the hand-recorded part of `previous` (if it has one).
pub fn keep_hand_section(mut generated: String, previous: &str) -> String {
    if let Some(at) = previous.find(HAND_MARKER) {
        if !generated.ends_with('\n') {
            generated.push('\n');
        }
        generated.push('\n');
        generated.push_str(&previous[at..]);
    }
    generated
}

/// Everything the report shows.
struct Report {
    machine: Machine,
    invocation: String,
    load: (String, String),
    minutes: f64,
    criterion: (f64, f64),
    commands: Vec<String>,
    suites: Vec<SuiteRun>,
    lle: Option<(Vec<LleRow>, Option<String>, Option<String>)>,
    timed: Vec<Timed>,
    build_note: Option<String>,
}

impl Report {
    fn find(&self, id: &str) -> Option<&CriterionResult> {
        self.suites.iter().flat_map(|s| &s.results).find(|r| r.id == id)
    }

    fn render(&self) -> String {
        let m = &self.machine;
        let mut s = String::new();
        let _ = writeln!(s, "# Benchmarks\n");
        let _ = writeln!(
            s,
            "Generated by `{}` on {} (took {:.1} min); do not edit by hand. Every number below, up to the \
             hand-recorded part at the end (if any), was measured in that run.\n",
            self.invocation, m.date, self.minutes
        );
        let _ = writeln!(s, "## Machine\n");
        let _ = writeln!(s, "| | |\n|---|---|");
        let _ = writeln!(s, "| CPU | {} |", m.cpu);
        let _ = writeln!(s, "| cores | {} logical, {} usable by this process |", m.cores.0, m.cores.1);
        let _ = writeln!(s, "| memory | {:.1} GiB |", m.memory_gib);
        let _ = writeln!(s, "| OS | {} |", m.os);
        let _ = writeln!(s, "| toolchain | {} |", m.toolchain);
        let _ = writeln!(s, "| commit | {} |", m.commit);
        let _ = writeln!(
            s,
            "| load average (1, 5, 15 min) | {} at the start, {} at the end |\n",
            self.load.0, self.load.1
        );
        let _ = writeln!(
            s,
            "The machine is shared: other processes ran during the measurements (see the load average), so \
             medians are the numbers to read and min–max shows the spread. Criterion ran with \
             `--warm-up-time {} --measurement-time {}` per benchmark (shorter than its defaults, so the whole \
             report takes minutes).\n",
            self.criterion.0, self.criterion.1
        );
        self.render_targets(&mut s);
        self.render_synthesis(&mut s);
        self.render_timed(&mut s);
        self.render_lle(&mut s);
        self.render_suites(&mut s);
        let _ = writeln!(s, "## Commands\n\nRun from the workspace root, in this order:\n\n```sh");
        for c in &self.commands {
            let _ = writeln!(s, "{c}");
        }
        let _ = writeln!(s, "```");
        s
    }

    fn render_targets(&self, s: &mut String) {
        let mut rows: Vec<String> = Vec::new();
        let check = |ok: bool| if ok { "met" } else { "not met" };
        for id_prefix in ["synth/grid400/quartet/hybrid/3.00s", "synth/fixture42/quartet/hybrid/3.00s"] {
            if let Some(r) = self.find(id_prefix) {
                let setup =
                    self.find(&id_prefix.replace("synth/", "synth_setup/").replace("/hybrid/3.00s", ""));
                let total = r.median_ns + setup.map_or(0.0, |x| x.median_ns);
                rows.push(format!(
                    "| synthesis of a 3 s utterance after loading (`{}` + `synth_setup`) | < 5 ms | {} | {} |",
                    r.id,
                    fmt_ns(total),
                    check(total < 5e6)
                ));
            }
        }
        for id in ["model_load/grid400/file", "model_load/fixture42/file"] {
            if let Some(r) = self.find(id) {
                rows.push(format!(
                    "| loading the model (`{}`) | < 50 ms | {} | {} |",
                    r.id,
                    fmt_ns(r.median_ns),
                    check(r.median_ns < 50e6)
                ));
            }
        }
        if let Some((lle, _, _)) = &self.lle {
            for row in lle {
                if let Some(sk) = row.sklearn_s.filter(|_| row.n == 17_000 || row.n == 50_000) {
                    let ratio = sk / row.ours_s;
                    rows.push(format!(
                        "| LLE at N = {}: scikit-learn / ours | ≥ 10× | {ratio:.1}× | {} |",
                        row.n,
                        check(ratio >= 10.0)
                    ));
                }
                if row.n == 1_000_000 {
                    rows.push(format!(
                        "| LLE at N = 1,000,000 | < 2 min, < 8 GiB | {:.1} s, {:.2} GiB | {} |",
                        row.ours_s,
                        row.peak_mib / 1024.0,
                        check(row.ours_s < 120.0 && row.peak_mib < 8192.0)
                    ));
                }
            }
        }
        if rows.is_empty() {
            return;
        }
        let _ = writeln!(s, "## Targets (issues 3 and 5)\n");
        let _ = writeln!(s, "| what | target | median | |\n|---|---|---:|---|");
        for r in rows {
            let _ = writeln!(s, "{r}");
        }
        let _ = writeln!(s);
    }

    fn render_synthesis(&self, s: &mut String) {
        let rows: Vec<&CriterionResult> = self
            .suites
            .iter()
            .flat_map(|x| &x.results)
            .filter(|r| r.id.starts_with("synth/") && speech_seconds(&r.id).is_some())
            .collect();
        if rows.is_empty() {
            return;
        }
        let _ = writeln!(s, "## Synthesis latency per second of speech\n");
        let _ = writeln!(
            s,
            "From the facade's criterion suite (`crates/triseme/benches/synth.rs`): `Synthesizer::synthesize` \
             with a prepared synthesizer (selection, time warping, averaging, filtering, reconstruction of all \
             landmarks) on held-out GRID utterances; the corpus the model came from is in the id. \
             `synth_setup` (the rule's cost table, paid once per `triseme synth`) is listed with the suites.\n"
        );
        let _ = writeln!(
            s,
            "| benchmark | speech | median | min–max | per second of speech |\n|---|---:|---:|---:|---:|"
        );
        for r in rows {
            let secs = speech_seconds(&r.id).unwrap_or(f64::NAN);
            let _ = writeln!(
                s,
                "| `{}` | {secs:.2} s | {} | {} – {} | {} |",
                r.id,
                fmt_ns(r.median_ns),
                fmt_ns(r.min_max_ns.0),
                fmt_ns(r.min_max_ns.1),
                fmt_ns(r.median_ns / secs)
            );
        }
        let _ = writeln!(s);
    }

    fn render_timed(&self, s: &mut String) {
        if self.timed.is_empty() && self.build_note.is_none() {
            return;
        }
        let _ = writeln!(s, "## GRID model build and end-to-end synthesis\n");
        if !self.timed.is_empty() {
            let _ = writeln!(
                s,
                "Release `triseme` under `/usr/bin/time -v`, {} runs each: the build of the 400 training utterances \
                 (the last 100 manifest rows held out), and `triseme synth` of one held-out 3 s utterance as a whole \
                 process (start, model load, synthesis, writing .npy).\n",
                self.timed[0].runs.len()
            );
            let _ = writeln!(
                s,
                "| command | wall median | wall min–max | CPU (user+sys) median | peak RSS median | peak RSS max |"
            );
            let _ = writeln!(s, "|---|---:|---:|---:|---:|---:|");
            for t in &self.timed {
                let wall: Vec<f64> = t.runs.iter().map(|r| r.wall_s).collect();
                let cpu: Vec<f64> = t.runs.iter().map(|r| r.cpu_s).collect();
                let rss: Vec<f64> = t.runs.iter().map(|r| r.max_rss_kib / 1024.0).collect();
                let (lo, hi) = min_max(&wall);
                let _ = writeln!(
                    s,
                    "| `{}` | {} | {} – {} | {} | {:.0} MiB | {:.0} MiB |",
                    t.what,
                    fmt_ns(finite_median(&wall) * 1e9),
                    fmt_ns(lo * 1e9),
                    fmt_ns(hi * 1e9),
                    fmt_ns(finite_median(&cpu) * 1e9),
                    finite_median(&rss),
                    min_max(&rss).1
                );
            }
            for t in &self.timed {
                if let Some(n) = &t.note {
                    let _ = writeln!(s, "\nNote: {n}.");
                }
            }
        }
        if let Some(n) = &self.build_note {
            let _ = writeln!(s, "\n{n}");
        }
        let _ = writeln!(s);
    }

    fn render_lle(&self, s: &mut String) {
        let Some((rows, header, failure)) = &self.lle else { return };
        let _ = writeln!(s, "## LLE: triseme-lle against scikit-learn\n");
        let _ = writeln!(
            s,
            "The `bench_vs_sklearn` example of `triseme-lle`: the deterministic 8-D star set of \
             `triseme-synthetic`, k = 6 neighbours, 6 dimensions; scikit-learn's \
             `LocallyLinearEmbedding(method='standard', eigen_solver='arpack')` on the same file in the same run. \
             Ours is the median of its runs (min–max beside it), scikit-learn one run; peak memory is our \
             child process's `VmHWM`; the cosines of the principal angles between the two centred embeddings \
             show they span the same subspace (1 = identical).\n"
        );
        if let Some(h) = header.as_deref().filter(|h| h.starts_with("scikit-learn not importable")) {
            let _ = writeln!(s, "{h}.\n");
        }
        let _ = writeln!(
            s,
            "| N | ours | ours min–max | scikit-learn | ratio | peak memory (ours) | solver | smallest cosine |"
        );
        let _ = writeln!(s, "|---:|---:|---:|---:|---:|---:|---|---:|");
        for r in rows {
            let mm =
                r.ours_min_max.map_or_else(|| "one run".to_owned(), |(a, b)| format!("{a:.3} – {b:.3} s"));
            let (sk, ratio) = match r.sklearn_s {
                Some(v) => (format!("{v:.3} s"), format!("{:.1}×", v / r.ours_s)),
                None => ("not run".to_owned(), "–".to_owned()),
            };
            let cos = r.cosines.iter().copied().fold(f64::INFINITY, f64::min);
            let cos = if cos.is_finite() { format!("{cos:.5}") } else { "–".to_owned() };
            let _ = writeln!(
                s,
                "| {} | {:.3} s | {mm} | {sk} | {ratio} | {:.0} MiB | {} | {cos} |",
                r.n, r.ours_s, r.peak_mib, r.solver
            );
        }
        if let Some(f) = failure {
            let _ = writeln!(s, "\nThe example failed: {f}");
        }
        let _ = writeln!(s);
    }

    fn render_suites(&self, s: &mut String) {
        if self.suites.is_empty() {
            return;
        }
        let _ = writeln!(s, "## Criterion suites\n");
        let _ = writeln!(
            s,
            "Per benchmark: criterion's median time per iteration with its 95 % confidence interval, and the \
             fastest and slowest sample (time per iteration). Seconds per suite include compiling it.\n"
        );
        for r in &self.suites {
            let _ = writeln!(s, "### `{}` — `{}` ({:.0} s)\n", r.suite.package, r.suite.bench, r.seconds);
            if let Some(f) = &r.failure {
                let _ = writeln!(s, "Failed: {}\n", f.replace('\n', " / "));
            }
            if r.results.is_empty() {
                let _ = writeln!(s, "No results.\n");
                continue;
            }
            let _ = writeln!(
                s,
                "| benchmark | median | 95 % CI of the median | min–max | samples |\n|---|---:|---:|---:|---:|"
            );
            for x in &r.results {
                let _ = writeln!(
                    s,
                    "| `{}` | {} | {} – {} | {} – {} | {} |",
                    x.id,
                    fmt_ns(x.median_ns),
                    fmt_ns(x.median_ci.0),
                    fmt_ns(x.median_ci.1),
                    fmt_ns(x.min_max_ns.0),
                    fmt_ns(x.min_max_ns.1),
                    x.samples
                );
            }
            let _ = writeln!(s);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn manifest_is_parsed_and_split_project_wide() {
        let text = "utt\tframes\tfps\nb\t75\t25\na\t74\t25\nc\t75\t25\n";
        let rows = parse_manifest(text, "m.tsv").unwrap();
        assert_eq!(rows[1], ManifestRow { name: "a".into(), frames: 74 });
        let (train, held) = held_out_split(&rows, 1).unwrap();
        assert_eq!((train, held), (vec!["a".to_owned(), "b".to_owned()], vec!["c".to_owned()]));
        assert!(held_out_split(&rows, 3).is_err());
        let err = parse_manifest("utt\tframes\nx\tmany\n", "m.tsv").unwrap_err().to_string();
        assert_eq!(err, "m.tsv:2: frame count \"many\" is not a number");
        assert!(parse_manifest("name\n", "m.tsv").is_err());
    }

    #[test]
    fn gnu_time_report() {
        let text = "\tCommand being timed: \"x\"\n\tUser time (seconds): 7.41\n\tSystem time (seconds): 0.15\n\
                    \tElapsed (wall clock) time (h:mm:ss or m:ss): 1:02.50\n\tMaximum resident set size (kbytes): 447668\n";
        let r = parse_gnu_time(text).unwrap();
        assert!((r.wall_s - 62.5).abs() < 1e-9 && (r.cpu_s - 7.56).abs() < 1e-9);
        assert_eq!(r.max_rss_kib, 447_668.0);
        assert_eq!(parse_gnu_time("no report"), None);
    }

    #[test]
    fn lle_table_and_run_times() {
        let stdout = "       N     ours s  sklearn s    ratio   peak MiB  solver         cosines (ours vs sklearn)\n\
                      \x20   2000      0.120      1.500    12.5x         40  direct         1.00000 0.99990\n\
                      \x20 200000     30.000          -        -       2000  subset         \n";
        let stderr =
            "N=2000 times [0.11, 0.12, 0.2] report FitReport { .. }\nN=200000 times [30.0] report ..\n";
        let rows = parse_lle(stdout, stderr);
        assert_eq!(rows.len(), 2);
        assert_eq!(rows[0].n, 2000);
        assert_eq!(rows[0].sklearn_s, Some(1.5));
        assert_eq!(rows[0].ours_min_max, Some((0.11, 0.2)));
        assert_eq!(rows[0].cosines, [1.0, 0.9999]);
        assert_eq!(rows[1].sklearn_s, None);
        assert_eq!(rows[1].solver, "subset");
    }

    #[test]
    fn manifest_benches_reads_package_and_bench_names() {
        let toml = "[package]\nname = \"triseme-pca\"\n\n[dependencies]\nname-like = 1\n\n[[bench]]\nname = \"pca\"\n\
                    harness = false\n\n[[bench]]\nname = \"more\"\nrequired-features = [\"a\", \"b\"]\n";
        assert_eq!(
            manifest_benches(toml),
            (
                Some("triseme-pca".into()),
                vec![("pca".into(), vec![]), ("more".into(), vec!["a".into(), "b".into()])]
            )
        );
    }

    #[test]
    fn criterion_results_are_read_back() {
        let tmp = crate::fsutil::TempDir::new("bench-criterion").unwrap();
        let new = tmp.path().join("synth/grid400_quartet_avg24/3.00s/new");
        write_output(&new.join("benchmark.json"), br#"{"full_id": "synth/grid400/quartet/avg24/3.00s"}"#)
            .unwrap();
        write_output(
            &new.join("estimates.json"),
            br#"{"median": {"point_estimate": 4.5e6, "confidence_interval": {"lower_bound": 4.4e6, "upper_bound": 4.6e6}}}"#,
        )
        .unwrap();
        write_output(&new.join("sample.json"), br#"{"iters": [1.0, 2.0], "times": [5e6, 8e6]}"#).unwrap();
        // criterion's copy of the previous run must not be read.
        write_output(&tmp.path().join("synth/grid400_quartet_avg24/3.00s/base/benchmark.json"), b"{}")
            .unwrap();
        let r = read_criterion_home(tmp.path()).unwrap();
        assert_eq!(r.len(), 1);
        assert_eq!(r[0].id, "synth/grid400/quartet/avg24/3.00s");
        assert_eq!(r[0].min_max_ns, (4e6, 5e6));
        assert_eq!(speech_seconds(&r[0].id), Some(3.0));
        assert_eq!(fmt_ns(r[0].median_ns), "4.500 ms");
    }

    #[test]
    fn the_hand_recorded_part_survives_a_regeneration() {
        let previous = format!("# old\nold numbers\n\n{HAND_MARKER}\n## By hand\nbuild 19.4 s\n");
        let out = keep_hand_section("# new\nnew numbers\n".into(), &previous);
        assert_eq!(out, format!("# new\nnew numbers\n\n{HAND_MARKER}\n## By hand\nbuild 19.4 s\n"));
        assert_eq!(keep_hand_section("# new\n".into(), "# old, no marker\n"), "# new\n");
    }

    #[test]
    fn formatting() {
        assert_eq!(fmt_ns(999.0), "999.0 ns");
        assert_eq!(fmt_ns(12_345.0), "12.35 µs");
        assert_eq!(fmt_ns(2.5e9), "2.500 s");
        assert_eq!(utc_date(0), "1970-01-01 00:00 UTC");
        assert_eq!(utc_date(951_782_400 + 3600 * 13 + 60 * 7), "2000-02-29 13:07 UTC");
        assert_eq!(finite_median(&[3.0, 1.0, 2.0, 10.0, f64::NAN]), 2.5);
    }
}
