//! `cargo xtask build-dataset`: rebuilds every dataset under `fixtures/` from its recipe and
//! writes `fixtures/MANIFEST.sha256`; `--check` verifies instead of writing.
//!
//! A [`Recipe`] owns some paths under `fixtures/`, says whether its source is available, and
//! writes its files into a directory that stands for `fixtures/`. Later issues add recipes
//! (synthetic corpora from seeds, reference embeddings from external tools) to [`registry`];
//! a recipe whose source is unavailable is skipped with a note, in both modes, and its
//! committed files are then covered by the manifest hashes only.

use std::collections::BTreeMap;
use std::fs;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use anyhow::{Context as _, Result, bail, ensure};

use crate::args::Args;
use crate::fsutil::{TempDir, list_files, write_output};
use crate::{manifest, table2, workspace_root};

/// Usage text.
pub const USAGE: &str = "\
cargo xtask build-dataset [--check] [--only NAME]

Rebuilds every dataset under fixtures/ from its recipe and writes fixtures/MANIFEST.sha256.
A recipe whose source is unavailable is skipped with a note.

  --check       write nothing; verify the manifest (every listed file has its hash, no file
                is unlisted) and that each available recipe rebuilds identical bytes
                (scikit-learn's embeddings: the same up to sign per column and 1e-4 of
                the column's scale, as ARPACK's last bits depend on the machine)
  --only NAME   rebuild (or with --check, re-verify) only recipe NAME; the manifest still
                covers every file

Recipes: readme, paper, interop, golden, grid-s1, lle-input, lle-reference, rig-notes, rig.
The GRID source is $TRISEME_GRID_DIR, else <workspace>/../shared/data/grid-s1.";

/// Where the recipes run.
#[derive(Debug, Clone)]
pub struct Context {
    /// The workspace root (labels in generated headers are relative to it).
    pub root: PathBuf,
    /// The fixtures directory, normally `<root>/fixtures`.
    pub fixtures: PathBuf,
    /// The GRID speaker-s1 source folder.
    pub grid_dir: PathBuf,
}

impl Context {
    /// The real workspace: `$TRISEME_GRID_DIR`, else `<root>/../shared/data/grid-s1`.
    pub fn from_env() -> Context {
        let root = workspace_root();
        let grid_dir = std::env::var_os("TRISEME_GRID_DIR").map(PathBuf::from).unwrap_or_else(|| {
            let default = root.join("../shared/data/grid-s1");
            default.canonicalize().unwrap_or(default)
        });
        Context { fixtures: root.join("fixtures"), root, grid_dir }
    }
}

/// Whether a recipe can run here.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Source {
    /// It can; the text says from what.
    Available(String),
    /// It cannot; the text says why.
    Unavailable(String),
}

/// How one dataset under `fixtures/` is made.
pub trait Recipe {
    /// Name for `--only` and messages.
    fn name(&self) -> &'static str;
    /// One line on what it makes.
    fn summary(&self) -> &'static str;
    /// Whether the file at `rel` (relative to `fixtures/`) belongs to this recipe.
    fn owns(&self, rel: &str) -> bool;
    /// Whether an owned file is written by hand (kept as is, never reported stale).
    fn is_hand_written(&self, _rel: &str) -> bool {
        false
    }
    /// Whether a rebuilt file stands for the committed one: byte equality, unless the recipe
    /// runs a floating-point solver whose last bits depend on the machine (thread count, SIMD
    /// path) and says how close is the same.
    fn same(&self, _rel: &str, committed: &[u8], built: &[u8]) -> bool {
        committed == built
    }
    /// Whether the source is available.
    fn source(&self, ctx: &Context) -> Source;
    /// Writes the generated files into `out` (standing for `fixtures/`); returns their paths
    /// relative to `out`, each one [`Recipe::owns`].
    fn build(&self, ctx: &Context, out: &Path) -> Result<Vec<String>>;
}

/// Every recipe, in build order.
pub fn registry() -> Vec<Box<dyn Recipe>> {
    vec![
        Box::new(HandWritten {
            name: "readme",
            summary: "fixtures/README.md (hand-written)",
            paths: &["README.md"],
        }),
        Box::new(HandWritten {
            name: "paper",
            summary: "fixtures/paper: the paper's Table 1 and Table 2 taxonomies (hand-written)",
            paths: &["paper/"],
        }),
        Box::new(HandWritten {
            name: "interop",
            summary: "fixtures/interop: real alignment files of other tools, copied byte for byte (provenance in its README)",
            paths: &["interop/"],
        }),
        Box::new(GoldenTable2),
        Box::new(GridSubset),
        Box::new(HandWritten {
            name: "lle-input",
            summary: "fixtures/reference: the GRID LLE input of the default build (`cargo run --release -p triseme --example dump_lips`) and scikit-learn's run records (versions, timing) as recorded",
            paths: &[
                "reference/grid-lips-8d.npy",
                "reference/README.md",
                "reference/lle-grid-lips.json",
                "reference/lle-star-17000.json",
            ],
        }),
        Box::new(LleReference),
        Box::new(HandWritten {
            name: "rig-notes",
            summary: "fixtures/rig: README (provenance) and a Live Link Face CSV header from public sources (hand-written)",
            paths: &["rig/README.md", "rig/live-link-face-header.csv", "rig/map-example.toml"],
        }),
        Box::new(TestRig),
    ]
}

/// `fixtures/rig/head.glb`: the generated CC0 test rig of `triseme_rig::testrig`.
struct TestRig;

impl Recipe for TestRig {
    fn name(&self) -> &'static str {
        "rig"
    }
    fn summary(&self) -> &'static str {
        "fixtures/rig/head.glb, the CC0 test rig generated by triseme_rig::testrig::head_glb"
    }
    fn owns(&self, rel: &str) -> bool {
        rel == "rig/head.glb"
    }
    fn source(&self, _ctx: &Context) -> Source {
        Source::Available("triseme_rig::testrig (generated)".to_owned())
    }
    fn build(&self, _ctx: &Context, out: &Path) -> Result<Vec<String>> {
        let rel = "rig/head.glb";
        write_output(&out.join(rel), &triseme_rig::testrig::head_glb())?;
        Ok(vec![rel.to_owned()])
    }
}

/// The scikit-learn reference embeddings in `fixtures/reference`, regenerated by the LLE crate's
/// `make_lle_reference` example when Python has scikit-learn.
struct LleReference;

impl Recipe for LleReference {
    fn name(&self) -> &'static str {
        "lle-reference"
    }
    fn summary(&self) -> &'static str {
        "fixtures/reference/lle-*.npy: scikit-learn's LLE of the agreement cases (needs python3 with scikit-learn)"
    }
    fn owns(&self, rel: &str) -> bool {
        rel.starts_with("reference/lle-") && rel.ends_with(".npy")
    }
    /// ARPACK's eigenvectors come out with an arbitrary sign per column, and their last bits
    /// depend on the BLAS thread count and SIMD path (on the same input, scikit-learn 1.9.1
    /// differs by up to 2.6e-6 in a column of scale 0.05 between two machines). So a rebuilt
    /// embedding is the same when it has the committed shape and every column matches the
    /// committed one, up to sign, within 1e-4 of that column's largest magnitude.
    fn same(&self, rel: &str, committed: &[u8], built: &[u8]) -> bool {
        embeddings_agree(rel, committed, built, 1e-4)
    }
    fn source(&self, ctx: &Context) -> Source {
        if !ctx.root.join("crates/triseme-lle/examples/make_lle_reference.rs").is_file() {
            return Source::Unavailable(format!("{} is not the triseme workspace", ctx.root.display()));
        }
        let ok = std::process::Command::new("python3")
            .args(["-c", "import sklearn"])
            .stdout(std::process::Stdio::null())
            .stderr(std::process::Stdio::null())
            .status()
            .is_ok_and(|s| s.success());
        if ok {
            Source::Available("python3 with scikit-learn".into())
        } else {
            Source::Unavailable("python3 cannot import sklearn (pip install scikit-learn)".into())
        }
    }
    fn build(&self, ctx: &Context, out: &Path) -> Result<Vec<String>> {
        let dir = out.join("reference");
        std::fs::create_dir_all(&dir)?;
        let status = std::process::Command::new(std::env::var_os("CARGO").unwrap_or_else(|| "cargo".into()))
            .current_dir(&ctx.root)
            .args(["run", "--quiet", "--release", "-p", "triseme-lle", "--example", "make_lle_reference"])
            .env("TRISEME_REFERENCE_OUT", &dir)
            .status()?;
        anyhow::ensure!(status.success(), "make_lle_reference failed");
        let mut files: Vec<String> = std::fs::read_dir(&dir)?
            .filter_map(|e| e.ok())
            .map(|e| format!("reference/{}", e.file_name().to_string_lossy()))
            .filter(|r| self.owns(r))
            .collect();
        files.sort();
        Ok(files)
    }
}

/// Whether two NPY embeddings (rows = points) agree column by column up to sign, within
/// `rel_tol` of each committed column's largest magnitude. Unreadable or differently shaped
/// files do not agree.
fn embeddings_agree(rel: &str, committed: &[u8], built: &[u8], rel_tol: f64) -> bool {
    let parse = |bytes: &[u8]| triseme_formats::parse_npy(bytes, rel).and_then(|a| a.into_matrix()).ok();
    let (Some(a), Some(b)) = (parse(committed), parse(built)) else { return false };
    if (a.rows(), a.cols()) != (b.rows(), b.cols()) || a.rows() == 0 {
        return false;
    }
    (0..a.cols()).all(|j| {
        let col = |m: &triseme_core::Matrix| -> Vec<f64> { (0..m.rows()).map(|i| m.get(i, j)).collect() };
        let (x, y) = (col(&a), col(&b));
        if x.iter().chain(&y).any(|v| !v.is_finite()) {
            return false;
        }
        let sign = if x.iter().zip(&y).map(|(p, q)| p * q).sum::<f64>() < 0.0 { -1.0 } else { 1.0 };
        let scale = x.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
        let worst = x.iter().zip(&y).fold(0.0_f64, |m, (p, q)| m.max((p - sign * q).abs()));
        worst <= rel_tol * scale
    })
}

/// Files written by hand: owned (so not "unowned"), never rebuilt.
struct HandWritten {
    name: &'static str,
    summary: &'static str,
    /// Exact paths, or prefixes ending in `/`.
    paths: &'static [&'static str],
}

fn matches(paths: &[&str], rel: &str) -> bool {
    paths.iter().any(|p| if p.ends_with('/') { rel.starts_with(p) } else { rel == *p })
}

impl Recipe for HandWritten {
    fn name(&self) -> &'static str {
        self.name
    }
    fn summary(&self) -> &'static str {
        self.summary
    }
    fn owns(&self, rel: &str) -> bool {
        matches(self.paths, rel)
    }
    fn is_hand_written(&self, _rel: &str) -> bool {
        true
    }
    fn source(&self, _ctx: &Context) -> Source {
        Source::Available("hand-written".to_owned())
    }
    fn build(&self, _ctx: &Context, _out: &Path) -> Result<Vec<String>> {
        Ok(Vec::new())
    }
}

/// `fixtures/golden/table2.txt`, generated as `cargo xtask reproduce-table2` does.
struct GoldenTable2;

impl Recipe for GoldenTable2 {
    fn name(&self) -> &'static str {
        "golden"
    }
    fn summary(&self) -> &'static str {
        "fixtures/golden/table2.txt, as `cargo xtask reproduce-table2` writes it"
    }
    fn owns(&self, rel: &str) -> bool {
        rel.starts_with("golden/")
    }
    fn source(&self, ctx: &Context) -> Source {
        Source::Available(format!("{}/paper", ctx.fixtures.display()))
    }
    fn build(&self, ctx: &Context, out: &Path) -> Result<Vec<String>> {
        let rel = "golden/table2.txt";
        let text = table2::golden_text(
            &ctx.fixtures.join("paper/table1.tsv"),
            &ctx.fixtures.join("paper/taxonomies.tsv"),
            &ctx.root,
        )?;
        write_output(&out.join(rel), text.as_bytes())?;
        Ok(vec![rel.to_owned()])
    }
}

/// The GRID utterances bundled in `fixtures/grid-s1`: the first 40 rows of the source
/// manifest (the utterances with audio), then `brwg8p` (12 leading NaN frames) and `sbbbzp`
/// (74 frames instead of 75).
pub const GRID_IDS: [&str; 42] = [
    "pbac3a", "pgwr5s", "sbbh2n", "bbbf7s", "sgap2p", "pbwp9a", "bgig6n", "sgwp8n", "lrak7s", "bwwa9s",
    "bwam8n", "bbal7s", "lgaf4n", "lgif3a", "prwx9a", "lwar8p", "lbbk5s", "lwws5s", "prwj9s", "pbai6p",
    "srwczp", "sgwd1s", "brbazp", "prwk1a", "sbat6n", "bgbh4n", "lgbs8p", "lgwg5a", "pbbi8n", "pwix3a",
    "bgit4n", "sgwx2n", "lbwk8n", "bwat4p", "lwilzp", "pgij9s", "swao7a", "swao4n", "lwbf5a", "bbwt1a",
    "brwg8p", "sbbbzp",
];

/// `fixtures/grid-s1`, copied from the GRID speaker-s1 folder.
struct GridSubset;

impl Recipe for GridSubset {
    fn name(&self) -> &'static str {
        "grid-s1"
    }
    fn summary(&self) -> &'static str {
        "fixtures/grid-s1: 42 GRID s1 utterances (landmarks, TextGrids, 40 WAVs), topology, manifest rows"
    }
    fn owns(&self, rel: &str) -> bool {
        rel.starts_with("grid-s1/")
    }
    fn is_hand_written(&self, rel: &str) -> bool {
        rel == "grid-s1/README.md"
    }
    fn source(&self, ctx: &Context) -> Source {
        if ctx.grid_dir.join("manifest.tsv").is_file() {
            Source::Available(ctx.grid_dir.display().to_string())
        } else {
            Source::Unavailable(format!(
                "no GRID source at {} (set TRISEME_GRID_DIR to the grid-s1 folder)",
                ctx.grid_dir.display()
            ))
        }
    }
    fn build(&self, ctx: &Context, out: &Path) -> Result<Vec<String>> {
        grid_subset(&ctx.grid_dir, &GRID_IDS, out)
    }
}

/// Copies the utterances `ids` of the GRID folder `src` into `out/grid-s1`: per id
/// `utterances/<id>.npy`, `utterances/<id>.TextGrid` and, where present, `audio/<id>.wav`;
/// `face_topology.obj`; and `manifest.tsv` with the source's header and the ids' rows in `ids`
/// order, byte for byte. Returns the written paths relative to `out`.
pub fn grid_subset(src: &Path, ids: &[&str], out: &Path) -> Result<Vec<String>> {
    let manifest_path = src.join("manifest.tsv");
    let text = fs::read_to_string(&manifest_path)
        .with_context(|| format!("cannot read {}", manifest_path.display()))?;
    let mut lines = text.split_inclusive('\n');
    let header = lines.next().with_context(|| format!("{}: empty manifest", manifest_path.display()))?;
    let columns: Vec<&str> = header.trim_end_matches(['\r', '\n']).split('\t').collect();
    ensure!(
        columns.first() == Some(&"utt"),
        "{}, line 1: header must start with \"utt\"",
        manifest_path.display()
    );
    let has_audio = columns.iter().position(|c| *c == "has_audio");
    let mut rows: BTreeMap<&str, (usize, &str)> = BTreeMap::new();
    for (i, line) in lines.enumerate() {
        let id = line.split('\t').next().unwrap_or_default();
        if rows.insert(id, (i + 2, line)).is_some() {
            bail!("{}, line {}: utterance {id:?} is listed twice", manifest_path.display(), i + 2);
        }
    }

    let mut written = Vec::new();
    let mut copy = |from: PathBuf, rel: String| -> Result<()> {
        let to = out.join(&rel);
        if let Some(dir) = to.parent() {
            fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
        }
        fs::copy(&from, &to)
            .with_context(|| format!("cannot copy {} to {}", from.display(), to.display()))?;
        written.push(rel);
        Ok(())
    };
    let mut subset = header.to_owned();
    for &id in ids {
        let Some(&(line_no, row)) = rows.get(id) else {
            bail!("{}: utterance {id:?} is not listed", manifest_path.display());
        };
        subset.push_str(row);
        if !row.ends_with('\n') {
            subset.push('\n');
        }
        for ext in ["npy", "TextGrid"] {
            let rel = format!("utterances/{id}.{ext}");
            let from = src.join(&rel);
            ensure!(from.is_file(), "{}: missing (utterance {id})", from.display());
            copy(from, format!("grid-s1/{rel}"))?;
        }
        let wav = src.join(format!("audio/{id}.wav"));
        let flag = has_audio.and_then(|c| row.trim_end().split('\t').nth(c));
        if wav.is_file() {
            copy(wav, format!("grid-s1/audio/{id}.wav"))?;
        } else if flag == Some("1") {
            bail!(
                "{}, line {line_no}: {id} has has_audio = 1 but {} is missing",
                manifest_path.display(),
                wav.display()
            );
        }
    }
    copy(src.join("face_topology.obj"), "grid-s1/face_topology.obj".to_owned())?;
    write_output(&out.join("grid-s1/manifest.tsv"), subset.as_bytes())?;
    written.push("grid-s1/manifest.tsv".to_owned());
    write_output(&out.join("grid-s1/heldout.txt"), heldout_list(ids).as_bytes())?;
    written.push("grid-s1/heldout.txt".to_owned());
    written.sort();
    Ok(written)
}

/// Percentage of the bundled subset held out by `grid-s1/heldout.txt`.
pub const HELDOUT_PERCENT: f64 = 10.0;

/// `grid-s1/heldout.txt`: the last [`HELDOUT_PERCENT`] of `ids` (rounded, at least one), the
/// names `triseme build/eval --holdout 10%` selects on the subset (the facade's
/// `triseme::holdout`, checked against this file by its tests), one per line after a comment.
pub fn heldout_list(ids: &[&str]) -> String {
    let n = ((ids.len() as f64 * HELDOUT_PERCENT / 100.0).round() as usize).clamp(1, ids.len());
    let mut text = format!(
        "# The held-out utterances of fixtures/grid-s1: the last {n} of its {} manifest rows ({HELDOUT_PERCENT}%),\n\
         # the ones `triseme build/eval --holdout {HELDOUT_PERCENT}%` select. Written by `cargo xtask build-dataset`.\n",
        ids.len()
    );
    for id in &ids[ids.len() - n..] {
        text.push_str(id);
        text.push('\n');
    }
    text
}

/// What a build or check did and found.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct Report {
    /// Informational lines (rebuilt from, skipped because, ...).
    pub notes: Vec<String>,
    /// Files written because their content changed (build mode).
    pub changed: Vec<String>,
    /// Stale generated files removed (build mode).
    pub removed: Vec<String>,
    /// Everything that makes `--check` fail.
    pub problems: Vec<String>,
}

fn selected<'a>(recipes: &'a [Box<dyn Recipe>], only: Option<&str>) -> Result<Vec<&'a dyn Recipe>> {
    match only {
        None => Ok(recipes.iter().map(|r| r.as_ref()).collect()),
        Some(name) => match recipes.iter().find(|r| r.name() == name) {
            Some(r) => Ok(vec![r.as_ref()]),
            None => {
                let names: Vec<&str> = recipes.iter().map(|r| r.name()).collect();
                bail!("unknown recipe {name:?} (recipes: {})", names.join(", "))
            }
        },
    }
}

fn unowned(recipes: &[Box<dyn Recipe>], fixtures: &Path) -> Result<Vec<String>> {
    Ok(list_files(fixtures)?
        .into_iter()
        .filter(|rel| rel != manifest::MANIFEST_NAME && !recipes.iter().any(|r| r.owns(rel)))
        .collect())
}

fn summary(r: &dyn Recipe, from: &str, files: usize, verb: &str) -> String {
    if files == 0 {
        format!("{}: {from}, nothing to rebuild", r.name())
    } else {
        format!("{}: {verb} {files} file(s) from {from}", r.name())
    }
}

/// Rebuilds the selected recipes into `ctx.fixtures` (writing only files whose bytes change,
/// removing stale generated files), then rewrites the manifest.
pub fn build(ctx: &Context, recipes: &[Box<dyn Recipe>], only: Option<&str>) -> Result<Report> {
    let mut report = Report::default();
    for r in selected(recipes, only)? {
        let from = match r.source(ctx) {
            Source::Available(from) => from,
            Source::Unavailable(why) => {
                report.notes.push(format!("skipped {}: {why}", r.name()));
                continue;
            }
        };
        let staging = TempDir::new(r.name())?;
        let produced = r.build(ctx, staging.path())?;
        for rel in &produced {
            assert!(r.owns(rel), "recipe {} produced {rel}, which it does not own", r.name());
            let bytes =
                fs::read(staging.path().join(rel)).with_context(|| format!("cannot read staged {rel}"))?;
            let dest = ctx.fixtures.join(rel);
            if fs::read(&dest).ok().as_deref() != Some(bytes.as_slice()) {
                write_output(&dest, &bytes)?;
                report.changed.push(rel.clone());
            }
        }
        for rel in list_files(&ctx.fixtures)? {
            if r.owns(&rel) && !r.is_hand_written(&rel) && !produced.contains(&rel) {
                let path = ctx.fixtures.join(&rel);
                fs::remove_file(&path).with_context(|| format!("cannot remove {}", path.display()))?;
                report.removed.push(rel);
            }
        }
        report.notes.push(summary(r, &from, produced.len(), "rebuilt"));
    }
    for rel in unowned(recipes, &ctx.fixtures)? {
        report.notes.push(format!("{rel}: no recipe owns this file (covered by the manifest only)"));
    }
    let n = manifest::write(&ctx.fixtures)?;
    report.notes.push(format!("wrote {} ({n} files)", manifest::MANIFEST_NAME));
    Ok(report)
}

/// Verifies without writing: the manifest against the files, and that each selected recipe
/// whose source is available rebuilds (into a temporary directory) exactly the committed
/// bytes, with no stale generated file left.
pub fn check(ctx: &Context, recipes: &[Box<dyn Recipe>], only: Option<&str>) -> Result<Report> {
    let mut report = Report::default();
    let chosen = selected(recipes, only)?;
    report.problems.extend(manifest::verify(&ctx.fixtures)?.iter().map(|p| p.to_string()));
    for r in chosen {
        let from = match r.source(ctx) {
            Source::Available(from) => from,
            Source::Unavailable(why) => {
                report.notes.push(format!("skipped {}: {why}", r.name()));
                continue;
            }
        };
        let staging = TempDir::new(r.name())?;
        let produced = r.build(ctx, staging.path())?;
        let before = report.problems.len();
        for rel in &produced {
            let bytes =
                fs::read(staging.path().join(rel)).with_context(|| format!("cannot read staged {rel}"))?;
            match fs::read(ctx.fixtures.join(rel)) {
                Ok(committed) if r.same(rel, &committed, &bytes) => {}
                Ok(_) => report.problems.push(format!("{rel}: differs from what recipe {} builds", r.name())),
                Err(_) => {
                    report.problems.push(format!("{rel}: recipe {} builds it but it is missing", r.name()))
                }
            }
        }
        for rel in list_files(&ctx.fixtures)? {
            if r.owns(&rel) && !r.is_hand_written(&rel) && !produced.contains(&rel) {
                report.problems.push(format!("{rel}: stale, recipe {} no longer builds it", r.name()));
            }
        }
        let mut note = summary(r, &from, produced.len(), "rebuilt");
        if !produced.is_empty() {
            note.push_str(if report.problems.len() == before { ": identical" } else { ": DIFFERENT" });
        }
        report.notes.push(note);
    }
    for rel in unowned(recipes, &ctx.fixtures)? {
        report.notes.push(format!("{rel}: no recipe owns this file (covered by the manifest only)"));
    }
    Ok(report)
}

/// Runs the subcommand.
pub fn run(mut args: Args) -> Result<ExitCode> {
    let check_only = args.flag("--check");
    let only = args.value("--only")?;
    args.finish()?;
    let ctx = Context::from_env();
    let recipes = registry();
    if check_only {
        let report = check(&ctx, &recipes, only.as_deref())?;
        for n in &report.notes {
            println!("{n}");
        }
        if report.problems.is_empty() {
            println!("fixtures/ matches {} and its recipes", manifest::MANIFEST_NAME);
            Ok(ExitCode::SUCCESS)
        } else {
            for p in &report.problems {
                eprintln!("error: {p}");
            }
            eprintln!(
                "{} problem(s); run `cargo xtask build-dataset` to rebuild the datasets and rewrite fixtures/{}",
                report.problems.len(),
                manifest::MANIFEST_NAME
            );
            Ok(ExitCode::FAILURE)
        }
    } else {
        let report = build(&ctx, &recipes, only.as_deref())?;
        for rel in &report.changed {
            println!("wrote fixtures/{rel}");
        }
        for rel in &report.removed {
            println!("removed stale fixtures/{rel}");
        }
        for n in &report.notes {
            println!("{n}");
        }
        Ok(ExitCode::SUCCESS)
    }
}

#[cfg(test)]
mod tests {
    use super::embeddings_agree;

    fn npy(rows: usize, cols: usize, data: &[f32]) -> Vec<u8> {
        let mut out = Vec::new();
        triseme_formats::write_npy_f32_to(&mut out, &[rows, cols], data).unwrap();
        out
    }

    #[test]
    fn embeddings_agree_up_to_sign_and_a_relative_tolerance_only() {
        let a = [0.5, -0.1, 0.25, 0.05, -0.5, 0.2];
        let committed = npy(3, 2, &a);
        // Column 0 flipped, column 1 moved by 1e-6 (relative 5e-6): the same embedding.
        let flipped = [-0.5, -0.1 + 1e-6, -0.25, 0.05, 0.5, 0.2];
        assert!(embeddings_agree("x.npy", &committed, &npy(3, 2, &flipped), 1e-4));
        // One entry off by 1e-3 of the column's scale: different.
        let moved = [0.5, -0.1, 0.25 + 5e-4, 0.05, -0.5, 0.2];
        assert!(!embeddings_agree("x.npy", &committed, &npy(3, 2, &moved), 1e-4));
        // A sign flip of only some rows of a column is not a sign flip.
        let half = [-0.5, -0.1, 0.25, 0.05, -0.5, 0.2];
        assert!(!embeddings_agree("x.npy", &committed, &npy(3, 2, &half), 1e-4));
        // Other shape, non-finite values, not an NPY: different.
        assert!(!embeddings_agree("x.npy", &committed, &npy(2, 3, &a), 1e-4));
        let nan = [f32::NAN, -0.1, 0.25, 0.05, -0.5, 0.2];
        assert!(!embeddings_agree("x.npy", &committed, &npy(3, 2, &nan), 1e-4));
        assert!(!embeddings_agree("x.npy", &committed, b"not an npy", 1e-4));
        assert!(embeddings_agree("x.npy", &committed, &committed, 0.0));
    }
}
