//! `cargo xtask experiment tune`: chooses the hybrid synthesis's settings on validation folds of
//! the GRID dev data — never on the test split (the last 100 manifest rows) — and regenerates the
//! tuning table in `docs/synthesis.md`.
//!
//! Fold `f` (of `--folds`, default 2) validates on the `--fold-size` (default 50) dev rows that end
//! `f · fold-size` rows before the test split and builds its models on the other dev rows. Stage 0
//! builds one model per fold for each of a few target predictors (`[target]` input window and
//! L2 α); stage 1 scores a grid of blend × gain × detail × closure with `triseme eval --variant`
//! on each one's models, and the target whose best grid setting wins is kept (the trajectory
//! serves the hybrid, so the hybrid under the liveliness bars judges it; the trajectory's own LVE
//! and the default settings' are reported beside it). Stage 2 varies
//! the same-quartet cost, the units averaged and the cut-off one at a time around stage 1's
//! choice. Metrics are pooled over folds weighted by frames. The choice: among the settings that
//! meet the liveliness bars of the synthesis-quality issue (amplitude ≥ 0.92, speed ≥ 0.85,
//! bilabial closure ≥ 0.97) and the MLP baseline's lip-opening r, the lowest LVE; if none does,
//! the smallest total shortfall.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::{Command, ExitCode};

use anyhow::{Context, Result, bail, ensure};

use crate::args::Args;
use crate::bench;
use crate::experiment::{relative_path, run_tool, write_list};
use crate::fsutil::write_output;

/// Usage of `cargo xtask experiment tune`.
pub const USAGE: &str = "\
cargo xtask experiment tune [--grid DIR] [--folds N] [--fold-size N] [--work DIR] [--out FILE] [--reuse] [--quick]
  --grid DIR       the GRID dev set (default $TRISEME_GRID_DIR or ../shared/data/grid-s1)
  --folds N        validation folds (default 2)
  --fold-size N    utterances per validation fold (default 50)
  --work DIR       models, lists and logs (default target/xtask-tune)
  --out FILE       the page whose tuning table is regenerated (default docs/synthesis.md)
  --reuse          reuse models and evaluations already in --work
  --quick          a 2-point grid per setting (for a smoke test; does not write --out)";

const TEST_ROWS: usize = 100;
const BEGIN: &str = "<!-- cargo xtask experiment tune: begin -->";
const END: &str = "<!-- cargo xtask experiment tune: end -->";

/// The liveliness bars (amplitude, speed, closure) of the synthesis-quality issue.
pub const BARS: [(Key, f64); 3] = [(Key::Amplitude, 0.92), (Key::Speed, 0.85), (Key::Closure, 0.97)];

/// A pooled metric.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Key {
    /// LVE px².
    Lve,
    /// Lip-opening correlation.
    R,
    /// Amplitude ratio.
    Amplitude,
    /// Speed ratio.
    Speed,
    /// Bilabial closure rate.
    Closure,
}

impl Key {
    fn json(self) -> &'static str {
        match self {
            Key::Lve => "lve",
            Key::R => "opening_correlation",
            Key::Amplitude => "amplitude",
            Key::Speed => "speed",
            Key::Closure => "bilabial_closure",
        }
    }
}

/// Pooled metrics of one method: frames and the five values.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Scores {
    /// Frames scored.
    pub frames: f64,
    /// LVE, r, amplitude, speed, closure.
    pub values: [f64; 5],
}

impl Scores {
    /// One value.
    pub fn get(&self, key: Key) -> f64 {
        self.values[key as usize]
    }
}

/// The pooled metrics per method of a `triseme eval --json` report.
pub fn parse_report(text: &str, origin: &str) -> Result<BTreeMap<String, Scores>> {
    let v: serde_json::Value =
        serde_json::from_str(text).with_context(|| format!("{origin}: not a triseme eval JSON report"))?;
    let pooled = v
        .get("pooled")
        .and_then(|p| p.as_object())
        .with_context(|| format!("{origin}: no \"pooled\" object"))?;
    let mut out = BTreeMap::new();
    for (name, m) in pooled {
        let num = |k: &str| m.get(k).and_then(serde_json::Value::as_f64).unwrap_or(f64::NAN);
        let frames = num("frames");
        ensure!(frames.is_finite() && frames > 0.0, "{origin}: method {name} scored no frames");
        let keys = [Key::Lve, Key::R, Key::Amplitude, Key::Speed, Key::Closure];
        out.insert(name.clone(), Scores { frames, values: keys.map(|k| num(k.json())) });
    }
    Ok(out)
}

/// Frame-weighted mean of each method's metrics over folds (a method missing from a fold is
/// dropped).
pub fn pool(folds: &[BTreeMap<String, Scores>]) -> BTreeMap<String, Scores> {
    let mut out = BTreeMap::new();
    let Some(first) = folds.first() else { return out };
    for name in first.keys() {
        let all: Vec<&Scores> = folds.iter().filter_map(|f| f.get(name)).collect();
        if all.len() != folds.len() {
            continue;
        }
        let frames: f64 = all.iter().map(|s| s.frames).sum();
        let mut values = [0.0; 5];
        for s in &all {
            for (v, x) in values.iter_mut().zip(s.values) {
                *v += x * s.frames / frames;
            }
        }
        out.insert(name.clone(), Scores { frames, values });
    }
    out
}

/// How far `s` falls short of the bars (0 = meets all), each shortfall relative to its bar; the
/// r bar is the baseline's r.
pub fn shortfall(s: &Scores, baseline_r: f64) -> f64 {
    let mut total = 0.0;
    for (key, bar) in BARS.iter().copied().chain([(Key::R, baseline_r)]) {
        let v = s.get(key);
        if v.is_nan() || v < bar {
            total += if v.is_finite() { (bar - v) / bar } else { 1.0 };
        }
    }
    total
}

/// The chosen method among `candidates`: the lowest LVE with no shortfall, else the smallest
/// shortfall (ties by LVE, then name).
pub fn choose(candidates: &BTreeMap<String, Scores>, baseline_r: f64) -> Option<(&String, &Scores)> {
    candidates.iter().min_by(|a, b| {
        let (sa, sb) = (shortfall(a.1, baseline_r), shortfall(b.1, baseline_r));
        sa.total_cmp(&sb).then(a.1.get(Key::Lve).total_cmp(&b.1.get(Key::Lve))).then(a.0.cmp(b.0))
    })
}

/// The variant that outputs the target trajectory alone (no units, gain, detail or closure).
pub const TARGET_ONLY: &str = "blend=0,gain=1,detail=0,closure=0";

/// Stage 0's target predictors, as `[target]` build settings: single windows of the code's
/// ensemble (three MLPs) and ensembles that mix windows.
pub fn targets(quick: bool) -> Vec<Target> {
    let one = |frames, alpha| Target { frames, alpha, extra: &[], seeds: 3 };
    if quick {
        vec![one(15, 0.01), one(21, 0.03)]
    } else {
        vec![
            one(15, 0.01),
            one(21, 0.01),
            one(21, 0.03),
            one(21, 0.1),
            one(25, 0.03),
            one(31, 0.03),
            one(31, 0.1),
            one(41, 0.03),
            Target { extra: &[31], ..one(21, 0.1) },
            Target { extra: &[15, 31], seeds: 2, ..one(21, 0.1) },
            Target { extra: &[15, 31], ..one(21, 0.1) },
        ]
    }
}

/// A target predictor's `[target]` settings: the input window in frames, the L2 α, further
/// windows (`extra_input_frames`) and MLPs per window (`seeds`; the code's default is 3).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Target {
    /// `input_frames`.
    pub frames: usize,
    /// `alpha`.
    pub alpha: f64,
    /// `extra_input_frames`.
    pub extra: &'static [usize],
    /// `seeds`.
    pub seeds: usize,
}

/// A build configuration that sets the target predictor's keys, every one explicitly (so a
/// later change of the code's defaults cannot change what a setting builds).
pub fn target_toml(t: Target) -> String {
    format!(
        "[target]\ninput_frames = {}\nalpha = {}\nextra_input_frames = {:?}\nseeds = {}\n",
        t.frames, t.alpha, t.extra, t.seeds
    )
}

/// A method's pooled scores by name.
pub type Pooled = BTreeMap<String, Scores>;

/// A target predictor's name in tables.
pub fn target_tag(t: Target) -> String {
    let mut out = format!("input_frames = {}, alpha = {}", t.frames, t.alpha);
    if !t.extra.is_empty() {
        out.push_str(&format!(", extra_input_frames = {:?}", t.extra));
    }
    if t.seeds != 3 {
        out.push_str(&format!(", seeds = {}", t.seeds));
    }
    out
}

/// A target predictor's name in file names.
fn target_file(t: Target) -> String {
    let mut out = format!("w{}-a{}", t.frames, t.alpha);
    for w in t.extra {
        out.push_str(&format!("-x{w}"));
    }
    if t.seeds != 3 {
        out.push_str(&format!("-s{}", t.seeds));
    }
    out
}

/// Stage 0's choice among the target predictors, given each one's best stage-1 setting: the
/// same rule as [`choose`] (no shortfall first, then the lowest LVE; ties to the earlier one).
pub fn choose_target(bests: &[(String, Scores)], baseline_r: f64) -> Option<usize> {
    (0..bests.len()).min_by(|&a, &b| {
        let (sa, sb) = (shortfall(&bests[a].1, baseline_r), shortfall(&bests[b].1, baseline_r));
        sa.total_cmp(&sb).then(bests[a].1.get(Key::Lve).total_cmp(&bests[b].1.get(Key::Lve))).then(a.cmp(&b))
    })
}

/// The markdown of stage 0: each target predictor's own LVE and the default synthesis's with it.
pub fn render_targets(targets: &[(Target, Pooled)], bests: &[(String, Scores)], chosen: usize) -> String {
    let mut out = String::from(
        "Stage 0, the target predictor (`[target]` of the build: 256-unit MLPs, three per input \
         window unless `seeds` says otherwise, averaged; each setting a model of its own per \
         fold). Each is scored alone, with the code's default settings, and \
         with stage 1's grid on its models; the one whose best grid setting wins (the bars first, \
         then LVE) is chosen:\n\n\
         | `[target]` | target alone: LVE | r | default synthesis: LVE | r | best of stage 1: LVE | \
         amplitude | speed | settings |\n|---|---|---|---|---|---|---|---|---|\n",
    );
    for (i, (t, p)) in targets.iter().enumerate() {
        let get = |name: &str, key: Key| p.get(name).map_or(f64::NAN, |s| s.get(key));
        let own = format!("hybrid[{TARGET_ONLY}]");
        let label = if i == chosen {
            format!("**chosen: `{}`**", target_tag(*t))
        } else {
            format!("`{}`", target_tag(*t))
        };
        let (settings, best) = match bests.get(i) {
            Some((name, s)) => {
                (format!("`{name}`"), [s.get(Key::Lve), s.get(Key::Amplitude), s.get(Key::Speed)])
            }
            None => ("n/a".to_owned(), [f64::NAN; 3]),
        };
        out.push_str(&format!(
            "| {label} | {} | {} | {} | {} | {} | {} | {} | {settings} |\n",
            cell(get(&own, Key::Lve)),
            cell(get(&own, Key::R)),
            cell(get("quartet", Key::Lve)),
            cell(get("quartet", Key::R)),
            cell(best[0]),
            cell(best[1]),
            cell(best[2]),
        ));
    }
    out.push_str("\nStages 1 and 2 on the chosen target's models:\n\n");
    out
}

/// Stage 1's grid, as `--variant` settings.
pub fn grid(quick: bool) -> Vec<String> {
    let (blends, gains, details, closures): (&[f64], &[f64], &[f64], &[f64]) = if quick {
        (&[0.35], &[1.06, 1.12], &[0.25], &[0.7])
    } else {
        (&[0.2, 0.3, 0.4, 0.5], &[1.06, 1.12, 1.18, 1.24], &[0.15, 0.25, 0.4], &[0.7, 1.0])
    };
    let mut out = Vec::new();
    for b in blends {
        for g in gains {
            for d in details {
                for c in closures {
                    out.push(format!("blend={b},gain={g},detail={d},closure={c}"));
                }
            }
        }
    }
    out
}

/// Stage 2: one setting at a time around `base` (a stage-1 variant's settings).
pub fn sweep(base: &str, quick: bool) -> Vec<String> {
    let sets: [(&str, &[&str]); 3] = if quick {
        [("same-quartet", &["0.5"]), ("average", &["16"]), ("cutoff", &["10"])]
    } else {
        [
            ("same-quartet", &["0.3", "0.6", "0.8", "0.95"]),
            ("average", &["8", "16", "32", "48"]),
            ("cutoff", &["7", "8", "10", "12"]),
        ]
    };
    sets.iter().flat_map(|(key, values)| values.iter().map(move |v| format!("{base},{key}={v}"))).collect()
}

/// Only the `hybrid[SETTINGS]` methods of `pooled`.
fn variants(pooled: &BTreeMap<String, Scores>) -> BTreeMap<String, Scores> {
    pooled.iter().filter(|(n, _)| settings_of(n).is_some()).map(|(n, s)| (n.clone(), *s)).collect()
}

/// The settings inside a method name `hybrid[SETTINGS]`.
pub fn settings_of(name: &str) -> Option<&str> {
    name.strip_prefix("hybrid[")?.strip_suffix(']')
}

struct Options {
    grid: PathBuf,
    folds: usize,
    fold_size: usize,
    work: PathBuf,
    out: PathBuf,
    reuse: bool,
    quick: bool,
}

fn parse(mut args: Args, root: &Path) -> Result<Options> {
    let cwd = std::env::current_dir().context("cannot determine the current directory")?;
    let reuse = args.flag("--reuse");
    let quick = args.flag("--quick");
    let number = |name: &str, v: Option<String>, default: usize| -> Result<usize> {
        v.map_or(Ok(default), |v| {
            v.parse().map_err(|_| anyhow::anyhow!("option {name}: {v:?} is not a count"))
        })
    };
    let grid = bench::grid_dir(args.value("--grid")?.map(|p| cwd.join(p)), root);
    let folds = number("--folds", args.value("--folds")?, 2)?;
    let fold_size = number("--fold-size", args.value("--fold-size")?, 50)?;
    ensure!(folds >= 1, "option --folds: at least 1");
    ensure!(fold_size >= 5, "option --fold-size: at least 5 utterances per fold");
    let work =
        args.value("--work")?.map_or_else(|| bench::target_dir(root).join("xtask-tune"), |p| cwd.join(p));
    let out = args.value("--out")?.map_or_else(|| root.join("docs/synthesis.md"), |p| cwd.join(p));
    args.finish()?;
    Ok(Options { grid, folds, fold_size, work, out, reuse, quick })
}

fn eval(
    triseme: &Path,
    opts: &Options,
    model: &Path,
    list: &Path,
    variants: &[String],
    baseline: bool,
    tag: &str,
) -> Result<BTreeMap<String, Scores>> {
    let json = opts.work.join(format!("eval-{tag}.json"));
    if !(opts.reuse && json.is_file()) {
        let mut cmd = Command::new(triseme);
        cmd.arg("-q")
            .arg("eval")
            .arg(model)
            .arg("--corpus")
            .arg(&opts.grid)
            .arg("--only")
            .arg(list)
            .args(["--rules", "quartet", "--synthesis", "hybrid", "--bootstrap", "0", "--json"])
            .arg(&json);
        if baseline {
            cmd.args(["--baseline", "window"]);
        }
        for v in variants {
            cmd.arg("--variant").arg(v);
        }
        eprintln!(
            "tune: triseme eval ({tag}, {} variants{})",
            variants.len(),
            if baseline { ", baselines" } else { "" }
        );
        run_tool(&mut cmd, &format!("triseme eval ({tag})"), &opts.work.join(format!("eval-{tag}.log")))?;
    }
    let text = std::fs::read_to_string(&json).with_context(|| format!("cannot read {}", json.display()))?;
    parse_report(&text, &json.display().to_string())
}

fn cell(v: f64) -> String {
    if v.is_finite() { format!("{v:.3}") } else { "n/a".into() }
}

/// The markdown of the tuning table.
pub fn render(
    pooled: &BTreeMap<String, Scores>,
    chosen: &str,
    baseline_r: f64,
    invocation: &str,
    folds: usize,
    fold_size: usize,
) -> String {
    let base = pooled.get("window-mlp").map_or(f64::NAN, |s| s.get(Key::Lve));
    let row = |label: &str, s: &Scores| {
        format!(
            "| {label} | {} | {} | {} | {} | {} | {} |\n",
            cell(s.get(Key::Lve)),
            cell(s.get(Key::Lve) / base),
            cell(s.get(Key::R)),
            cell(s.get(Key::Amplitude)),
            cell(s.get(Key::Speed)),
            cell(s.get(Key::Closure)),
        )
    };
    let mut out = format!(
        "{BEGIN}\n\nGenerated by `{invocation}` ({folds} validation folds of {fold_size} dev utterances, \
         each scored by a model built on the other dev utterances; the test split is never loaded; \
         metrics pooled over the folds, weighted by frames):\n\n\
         | settings | LVE | ÷ MLP | r | amplitude | speed | closure |\n|---|---|---|---|---|---|---|\n"
    );
    for (name, label) in
        [("window-mlp", "window-mlp (learned baseline)"), ("quartet", "the default in the code")]
    {
        if let Some(s) = pooled.get(name) {
            out.push_str(&row(label, s));
        }
    }
    if let Some(s) = pooled.get(chosen) {
        out.push_str(&row(&format!("**chosen: `{}`**", settings_of(chosen).unwrap_or(chosen)), s));
    }
    let mut variants: Vec<(&String, &Scores)> =
        pooled.iter().filter(|(n, _)| settings_of(n).is_some() && n.as_str() != chosen).collect();
    variants.sort_by(|a, b| a.1.get(Key::Lve).total_cmp(&b.1.get(Key::Lve)).then(a.0.cmp(b.0)));
    let feasible: Vec<_> = variants.iter().filter(|(_, s)| shortfall(s, baseline_r) == 0.0).take(6).collect();
    let lowest: Vec<_> = variants.iter().take(3).collect();
    for (title, list) in [("next feasible by LVE", feasible), ("lowest LVE, bars or not", lowest)] {
        for (n, s) in list {
            out.push_str(&row(&format!("{title}: `{}`", settings_of(n).unwrap_or(n)), s));
        }
    }
    if let (Some(d), Some(c)) = (pooled.get("quartet"), pooled.get(chosen)) {
        out.push_str(&format!(
            "\nAt this run the code's default (the binary's `triseme eval` default){}.\n",
            if d.values == c.values {
                " scored exactly as the chosen settings"
            } else {
                " was not the chosen setting"
            }
        ));
    }
    let total = pooled.keys().filter(|n| settings_of(n).is_some()).count();
    let met =
        pooled.iter().filter(|(n, s)| settings_of(n).is_some() && shortfall(s, baseline_r) == 0.0).count();
    out.push_str(&format!(
        "\n{met} of the {total} settings scored meet the bars (amplitude ≥ 0.92, speed ≥ 0.85, closure ≥ 0.97, \
         r ≥ the baseline's {}).\n\n{END}\n",
        cell(baseline_r)
    ));
    out
}

/// Replaces the marked section of `page` (or appends it).
pub fn splice(page: &str, section: &str) -> String {
    match (page.find(BEGIN), page.find(END)) {
        (Some(b), Some(e)) if e > b => {
            format!("{}{}{}", &page[..b], section.trim_end(), &page[e + END.len()..])
        }
        _ => format!("{}\n{}", page.trim_end(), section),
    }
}

/// Entry point.
pub fn run(args: Args) -> Result<ExitCode> {
    let root = crate::workspace_root();
    let opts = parse(args, &root)?;
    let manifest = opts.grid.join("manifest.tsv");
    if !manifest.is_file() {
        bail!("{}: no GRID manifest (pass --grid DIR or set TRISEME_GRID_DIR)", manifest.display());
    }
    let rows = bench::read_manifest(&manifest)?;
    ensure!(
        rows.len() > TEST_ROWS + opts.folds * opts.fold_size + 50,
        "{}: {} rows are too few for a {TEST_ROWS}-row test split, {} folds of {} and a model",
        manifest.display(),
        rows.len(),
        opts.folds,
        opts.fold_size
    );
    let names: Vec<String> = rows.iter().map(|r| r.name.clone()).collect();
    let (dev, test) = names.split_at(names.len() - TEST_ROWS);
    std::fs::create_dir_all(&opts.work).with_context(|| format!("cannot create {}", opts.work.display()))?;
    eprintln!("tune: building the release triseme binary");
    let triseme = bench::build_cli(&root)?;
    let stage0 = targets(opts.quick);
    let stage1 = grid(opts.quick);
    let mut zero: Vec<Vec<(Target, PathBuf, Pooled)>> = Vec::new();
    let mut lists = Vec::new();
    for f in 0..opts.folds {
        let end = dev.len() - f * opts.fold_size;
        let val = &dev[end - opts.fold_size..end];
        let mut exclude: Vec<String> = test.iter().chain(val).cloned().collect();
        exclude.sort();
        let (val_list, exclude_list) =
            (opts.work.join(format!("val-{f}.txt")), opts.work.join(format!("exclude-{f}.txt")));
        write_list(&val_list, val)?;
        write_list(&exclude_list, &exclude)?;
        let mut per_target = Vec::new();
        for &t in &stage0 {
            let model = opts.work.join(format!("model-{f}-{}.tsm", target_file(t)));
            if !(opts.reuse && model.is_file()) {
                let config = opts.work.join(format!("target-{}.toml", target_file(t)));
                write_output(&config, target_toml(t).as_bytes())?;
                eprintln!(
                    "tune: fold {f}: building on {} dev utterances, target {}",
                    dev.len() - val.len(),
                    target_tag(t)
                );
                run_tool(
                    Command::new(&triseme)
                        .arg("-q")
                        .arg("build")
                        .arg(&opts.grid)
                        .arg("-o")
                        .arg(&model)
                        .arg("--config")
                        .arg(&config)
                        .arg("--exclude")
                        .arg(&exclude_list),
                    &format!("triseme build (fold {f}, target {})", target_tag(t)),
                    &opts.work.join(format!("build-{f}-{}.log", target_file(t))),
                )?;
            }
            let tag = format!("{f}-target-{}", target_file(t));
            let report = eval(&triseme, &opts, &model, &val_list, &[TARGET_ONLY.to_owned()], false, &tag)?;
            per_target.push((t, model, report));
        }
        zero.push(per_target);
        lists.push(val_list);
    }
    // Stage 0 pools each target predictor's reports; stage 1 then scores its grid on each one's
    // models, and the target whose best stage-1 setting wins (by the same rule as the settings:
    // the bars first, then LVE) is kept. Reports are named by the target, so `--reuse` never
    // mixes two targets' reports.
    let mut targets = Vec::new();
    for (i, &t) in stage0.iter().enumerate() {
        let reports: Vec<BTreeMap<String, Scores>> = zero.iter().map(|fold| fold[i].2.clone()).collect();
        targets.push((t, pool(&reports)));
    }
    let mut grids: Vec<Pooled> = Vec::new();
    for &t in &stage0 {
        let file = target_file(t);
        let mut first = Vec::new();
        for (f, val_list) in lists.iter().enumerate() {
            let model = &zero[f][grids.len()].1;
            first.push(eval(&triseme, &opts, model, val_list, &stage1, true, &format!("{f}-grid-{file}"))?);
        }
        grids.push(pool(&first));
    }
    let baseline = |p: &Pooled| p.get("window-mlp").map(|s| s.get(Key::R));
    let baseline_r = baseline(&grids[0]).context("no window-mlp in the reports")?;
    if grids.iter().any(|g| baseline(g) != Some(baseline_r)) {
        eprintln!("tune: note: the MLP baseline scored differently on different targets' models");
    }
    let mut bests: Vec<(String, Scores)> = Vec::new();
    for g in &grids {
        let grid_only = variants(g);
        let (name, scores) = choose(&grid_only, baseline_r).context("no variant scored")?;
        bests.push((settings_of(name).unwrap_or_default().to_owned(), *scores));
    }
    let best_target = choose_target(&bests, baseline_r).context("no target predictor scored")?;
    let chosen_file = target_file(stage0[best_target]);
    eprintln!("tune: stage 0 chose target {}", target_tag(stage0[best_target]));
    let models: Vec<(PathBuf, PathBuf)> =
        lists.iter().enumerate().map(|(f, l)| (zero[f][best_target].1.clone(), l.clone())).collect();
    let pooled1 = grids[best_target].clone();
    let base = bests[best_target].0.clone();
    eprintln!("tune: stage 1 chose {base}");
    let stage2 = sweep(&base, opts.quick);
    let mut second = Vec::new();
    for (f, (model, list)) in models.iter().enumerate() {
        second.push(eval(&triseme, &opts, model, list, &stage2, false, &format!("{f}-sweep-{chosen_file}"))?);
    }
    let mut pooled = pooled1.clone();
    pooled.extend(pool(&second).into_iter().filter(|(n, _)| settings_of(n).is_some()));
    let candidates = variants(&pooled);
    let (chosen, scores) = choose(&candidates, baseline_r).context("no variant scored")?;
    let invocation = format!(
        "cargo xtask experiment tune{}{}",
        if opts.folds != 2 { format!(" --folds {}", opts.folds) } else { String::new() },
        if opts.fold_size != 50 { format!(" --fold-size {}", opts.fold_size) } else { String::new() },
    );
    let section = render(&pooled, chosen, baseline_r, &invocation, opts.folds, opts.fold_size).replacen(
        "| settings |",
        &format!("{}| settings |", render_targets(&targets, &bests, best_target)),
        1,
    );
    println!("{section}");
    println!("target: {}", target_tag(targets[best_target].0));
    println!(
        "chosen: {} (LVE {}, {} of the baseline's; shortfall {})",
        settings_of(chosen).unwrap_or(chosen),
        cell(scores.get(Key::Lve)),
        cell(scores.get(Key::Lve) / pooled1["window-mlp"].get(Key::Lve)),
        cell(shortfall(scores, baseline_r))
    );
    if let Some(d) = pooled.get("quartet")
        && d.get(Key::Lve) != scores.get(Key::Lve)
    {
        println!(
            "the code's default scores differently (LVE {}): set TargetConfig::default in \
             crates/triseme/src/config.rs to the chosen target and DEFAULT_GUIDE / SAME_QUARTET_COST / \
             DEFAULT_HYBRID_AVERAGE / DEFAULT_HYBRID_CUTOFF_HZ in crates/triseme/src/synth.rs to the chosen settings",
            cell(d.get(Key::Lve))
        );
    }
    if opts.quick {
        eprintln!("tune: --quick does not write {}", opts.out.display());
    } else {
        let page = std::fs::read_to_string(&opts.out)
            .with_context(|| format!("cannot read {}", opts.out.display()))?;
        write_output(&opts.out, splice(&page, &section).as_bytes())?;
        eprintln!("tune: wrote {}", relative_path(&root, &opts.out));
    }
    Ok(ExitCode::SUCCESS)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn s(lve: f64, r: f64, amp: f64, speed: f64, closure: f64) -> Scores {
        Scores { frames: 100.0, values: [lve, r, amp, speed, closure] }
    }

    #[test]
    fn chooses_the_lowest_lve_that_meets_the_bars_else_the_smallest_shortfall() {
        let mut m = BTreeMap::new();
        m.insert("hybrid[a]".to_owned(), s(2.0, 0.90, 0.80, 0.90, 1.0)); // amplitude short
        m.insert("hybrid[b]".to_owned(), s(2.3, 0.90, 0.95, 0.90, 1.0));
        m.insert("hybrid[c]".to_owned(), s(2.2, 0.90, 0.93, 0.86, 0.98));
        assert_eq!(choose(&m, 0.88).unwrap().0, "hybrid[c]");
        assert_eq!(shortfall(&m["hybrid[a]"], 0.88), (0.92 - 0.80) / 0.92);
        // r below the baseline's is a shortfall too.
        assert!(shortfall(&m["hybrid[c]"], 0.91) > 0.0);
        m.remove("hybrid[b]");
        m.remove("hybrid[c]");
        m.insert("hybrid[d]".to_owned(), s(1.9, 0.90, 0.70, 0.90, 1.0));
        assert_eq!(choose(&m, 0.88).unwrap().0, "hybrid[a]");
    }

    #[test]
    fn pools_by_frames_and_drops_methods_missing_from_a_fold() {
        let mut a = BTreeMap::new();
        a.insert("x".to_owned(), Scores { frames: 100.0, values: [1.0; 5] });
        a.insert("y".to_owned(), Scores { frames: 100.0, values: [1.0; 5] });
        let mut b = BTreeMap::new();
        b.insert("x".to_owned(), Scores { frames: 300.0, values: [3.0; 5] });
        let p = pool(&[a, b]);
        assert_eq!(p.len(), 1);
        assert_eq!(p["x"].frames, 400.0);
        assert!((p["x"].get(Key::Lve) - 2.5).abs() < 1e-12);
    }

    #[test]
    fn grid_sweep_names_and_splice() {
        assert_eq!(grid(false).len(), 96);
        assert!(grid(false).contains(&"blend=0.3,gain=1.06,detail=0.25,closure=0.7".to_owned()));
        let one = |frames, alpha| Target { frames, alpha, extra: &[], seeds: 3 };
        assert_eq!(targets(false)[0], one(15, 0.01));
        assert_eq!(
            target_toml(one(21, 0.03)),
            "[target]\ninput_frames = 21\nalpha = 0.03\nextra_input_frames = []\nseeds = 3\n"
        );
        let mixed = Target { extra: &[15, 31], seeds: 2, ..one(21, 0.1) };
        assert_eq!(
            target_toml(mixed),
            "[target]\ninput_frames = 21\nalpha = 0.1\nextra_input_frames = [15, 31]\nseeds = 2\n"
        );
        assert_eq!(
            target_tag(mixed),
            "input_frames = 21, alpha = 0.1, extra_input_frames = [15, 31], seeds = 2"
        );
        assert_eq!(target_file(mixed), "w21-a0.1-x15-x31-s2");
        assert_eq!(target_file(one(21, 0.1)), "w21-a0.1");
        let mut p = Pooled::new();
        p.insert(format!("hybrid[{TARGET_ONLY}]"), Scores { frames: 1.0, values: [2.5, 0.8, 0.8, 0.7, 1.0] });
        p.insert("quartet".to_owned(), Scores { frames: 1.0, values: [2.4, 0.9, 0.9, 0.9, 1.0] });
        let best = Scores { frames: 1.0, values: [2.3, 0.9, 0.95, 0.9, 1.0] };
        let bests = [("blend=0.3".to_owned(), best), ("blend=0.4".to_owned(), best)];
        let md =
            render_targets(&[(one(15, 0.01), Pooled::new()), (one(21, 0.03), p.clone())], &bests[..1], 1);
        assert!(md.contains("| `input_frames = 15, alpha = 0.01` | n/a |"), "{md}");
        assert!(
            md.contains(
                "| **chosen: `input_frames = 21, alpha = 0.03`** | 2.500 | 0.800 | 2.400 | 0.900 | n/a |"
            ),
            "{md}"
        );
        // The best grid setting decides, the bars before LVE: 1 beats 0 on LVE; 2 is lower
        // still but misses the amplitude bar.
        let worse = Scores { frames: 1.0, values: [2.35, 0.9, 0.95, 0.9, 1.0] };
        let flat = Scores { frames: 1.0, values: [2.2, 0.9, 0.80, 0.9, 1.0] };
        let bests = [("a".to_owned(), worse), ("b".to_owned(), best), ("c".to_owned(), flat)];
        assert_eq!(choose_target(&bests, 0.85), Some(1));
        assert_eq!(choose_target(&bests[2..], 0.85), Some(0));
        assert_eq!(choose_target(&[], 0.85), None);
        assert_eq!(sweep("blend=0.3", false).len(), 12);
        assert_eq!(settings_of("hybrid[gain=1]"), Some("gain=1"));
        assert_eq!(settings_of("quartet"), None);
        let page = format!("intro\n{BEGIN}\nold\n{END}\ntail\n");
        let new = splice(&page, &format!("{BEGIN}\nnew\n{END}\n"));
        assert_eq!(new, format!("intro\n{BEGIN}\nnew\n{END}\ntail\n"));
        assert!(splice("page\n", "S\n").ends_with("page\nS\n"));
    }

    #[test]
    fn parses_eval_reports() {
        let text = r#"{"pooled":{"quartet":{"frames":10,"lve":2.5,"lip_error":1,"lower_face_error":1,
            "opening_correlation":0.8,"amplitude":0.9,"speed":0.8,"bilabial_closure":1.0,"open_vowel_reach":0.9}}}"#;
        let m = parse_report(text, "t").unwrap();
        assert_eq!(m["quartet"].get(Key::Speed), 0.8);
        assert!(parse_report("{}", "t").unwrap_err().to_string().contains("pooled"));
        assert!(parse_report(r#"{"pooled":{"q":{"frames":0}}}"#, "t").is_err());
    }
}
