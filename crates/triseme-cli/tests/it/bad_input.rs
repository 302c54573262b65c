//! Rows `cli-*` of docs/bad-input.md: the first line the binary prints on stderr (paths shown as
//! `<dir>`), a failure exit status, and no output file.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::sync::OnceLock;
use std::time::{Duration, Instant};

/// The bundled GRID subset.
fn fixture_corpus() -> PathBuf {
    crate::root().join("fixtures/grid-s1")
}

/// A fixture alignment.
fn fixture_alignment() -> PathBuf {
    fixture_corpus().join("utterances/bbal7s.TextGrid")
}

/// The `triseme` binary with `args`, quiet.
fn triseme(args: &[&str]) -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_triseme"));
    c.arg("--quiet").args(args);
    c
}

fn run(args: &[&str]) -> Output {
    triseme(args).output().expect("the binary runs")
}

/// A model built once per test run from the fixture corpus (by the binary itself).
fn model() -> &'static Path {
    static MODEL: OnceLock<(tempfile::TempDir, PathBuf)> = OnceLock::new();
    &MODEL
        .get_or_init(|| {
            let dir = tempfile::tempdir().unwrap();
            let path = dir.path().join("fixture.tsm");
            let out = run(&["build", fixture_corpus().to_str().unwrap(), "-o", path.to_str().unwrap()]);
            assert!(out.status.success(), "build failed: {}", String::from_utf8_lossy(&out.stderr));
            (dir, path)
        })
        .1
}

/// `(row, first line of stderr)`.
pub const EXPECTED: &[(&str, &str)] = &[
    (
        "cli-unknown-rule",
        "error: invalid value 'fast' for '--rule <RULE>': unknown rule \"fast\" (expected quartet, pca, classes or exact)",
    ),
    (
        "cli-bad-expression",
        "error: invalid value 'happy0.8' for '--expression <EXPRESSIONS>': expression \"happy0.8\": expected NAME:INTENSITY@START-END, e.g. happy:0.8@0.5-2.0",
    ),
    (
        "cli-unknown-extension",
        "error: <dir>/out.xyz: unknown output format (expected .npy, .csv, .glb, or a directory for an OBJ sequence)",
    ),
    ("cli-missing-model", "error: <dir>/none.tsm: No such file or directory (os error 2)"),
    (
        "cli-missing-alignment",
        "error: <dir>/none.TextGrid: I/O error: No such file or directory (os error 2)",
    ),
    ("cli-missing-corpus", "error: <dir>/nowhere: No such file or directory (os error 2)"),
    ("cli-missing-exclude", "error: reading <dir>/none.txt: No such file or directory (os error 2)"),
    ("cli-missing-output-dir", "error: <dir>/gone/out.npy: I/O error: directory <dir>/gone does not exist"),
    (
        "cli-not-a-model",
        "error: <dir>/model.tsm: not a triseme model: 26 bytes is shorter than the 56-byte header",
    ),
];

fn expected(row: &str) -> &'static str {
    EXPECTED.iter().find(|(r, _)| *r == row).unwrap_or_else(|| panic!("no row {row}")).1
}

/// The first stderr line of a failed run, with `dir` as `<dir>`.
fn first_error_line(args: &[&str], dir: &Path) -> String {
    let out = run(args);
    assert!(!out.status.success(), "{args:?} succeeded");
    let stderr = String::from_utf8_lossy(&out.stderr);
    stderr.lines().next().unwrap_or("").replace(&dir.display().to_string(), "<dir>")
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

#[test]
fn bad_command_lines_and_missing_files() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    let m = s(model());
    let a = fixture_alignment();
    let a = s(&a);
    let out_npy = d.join("out.npy");
    let out = s(&out_npy);
    let not_model = d.join("model.tsm");
    std::fs::write(&not_model, "this is text, not a model\n").unwrap();
    let cases: Vec<(&str, Vec<&str>)> = vec![
        ("cli-unknown-rule", vec!["synth", m, "--alignment", a, "-o", out, "--rule", "fast"]),
        ("cli-bad-expression", vec!["synth", m, "--alignment", a, "-o", out, "--expression", "happy0.8"]),
        ("cli-not-a-model", vec!["synth", s(&not_model), "--alignment", a, "-o", out]),
    ];
    let gone = d.join("gone/out.npy");
    let xyz = d.join("out.xyz");
    let missing_alignment = d.join("none.TextGrid");
    let none_txt = d.join("none.txt");
    let built = d.join("m.tsm");
    let corpus = fixture_corpus();
    let mut cases = cases;
    cases.extend([
        ("cli-unknown-extension", vec!["synth", m, "--alignment", a, "-o", s(&xyz)]),
        ("cli-missing-alignment", vec!["synth", m, "--alignment", s(&missing_alignment), "-o", out]),
        ("cli-missing-output-dir", vec!["synth", m, "--alignment", a, "-o", s(&gone)]),
        ("cli-missing-exclude", vec!["build", s(&corpus), "-o", s(&built), "--exclude", s(&none_txt)]),
    ]);
    let mut wrong = Vec::new();
    for (row, args) in &cases {
        let got = first_error_line(args, d);
        if got != expected(row) {
            wrong.push(format!("{row}: {got}"));
        }
    }
    assert!(wrong.is_empty(), "messages differ:\n{}", wrong.join("\n"));
    let mut left: Vec<String> = std::fs::read_dir(d)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    left.sort();
    assert_eq!(left, ["model.tsm"], "no output, partial or temporary, was left");
}

/// A missing file's cause is printed once. Today the facade's `BundleError::Io` and
/// `CorpusError::Io` name their field `source`, which thiserror makes the error's `source()`, so
/// `anyhow`'s `{:#}` prints the cause again after the message that already holds it:
/// `error: <dir>/none.tsm: No such file or directory (os error 2): No such file or directory
/// (os error 2)`. Fails until the facade renames those fields (e.g. `error`) or drops
/// `{source}` from their messages (docs/bad-input.md, rows cli-missing-model and
/// cli-missing-corpus).
#[test]
fn a_missing_file_names_its_cause_once() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    let a = fixture_alignment();
    let (none, nowhere, out) = (d.join("none.tsm"), d.join("nowhere"), d.join("out.npy"));
    let got = first_error_line(&["synth", s(&none), "--alignment", s(&a), "-o", s(&out)], d);
    assert_eq!(got, expected("cli-missing-model"));
    let got = first_error_line(&["build", s(&nowhere), "-o", s(&out)], d);
    assert_eq!(got, expected("cli-missing-corpus"));
}

/// A long alignment (JSON), so that the output takes a while to write.
fn long_alignment(path: &Path, seconds: usize) {
    let phones = ["sil", "B", "IH", "N", "B", "L", "UW", "AE", "T", "EH", "F", "T", "UW", "N", "AW"];
    let mut items = Vec::new();
    for i in 0..seconds * 10 {
        let (start, end) = (i as f64 / 10.0, (i + 1) as f64 / 10.0);
        items.push(format!(
            "{{\"phone\": \"{}\", \"start\": {start}, \"end\": {end}}}",
            phones[i % phones.len()]
        ));
    }
    let text = format!(
        "{{\"format\": \"triseme-alignment\", \"version\": 1, \"phones\": [{}]}}\n",
        items.join(", ")
    );
    std::fs::write(path, text).unwrap();
}

/// Kills the process as soon as its temporary output (`.NAME.*.tmp` beside `target`) appears,
/// or lets it finish. Returns whether the kill landed while the temporary file existed.
fn kill_during_write(mut cmd: std::process::Command, target: &Path) -> bool {
    let dir = target.parent().unwrap();
    let prefix = format!(".{}.", target.file_name().unwrap().to_string_lossy());
    let mut child = cmd.spawn().unwrap();
    let deadline = Instant::now() + Duration::from_secs(300);
    loop {
        let writing = std::fs::read_dir(dir).unwrap().any(|e| {
            let name = e.unwrap().file_name().to_string_lossy().into_owned();
            name.starts_with(&prefix) && name.ends_with(".tmp")
        });
        if writing {
            child.kill().unwrap();
            child.wait().unwrap();
            return true;
        }
        if child.try_wait().unwrap().is_some() || Instant::now() > deadline {
            let _ = child.kill();
            child.wait().unwrap();
            return false;
        }
        std::thread::yield_now();
    }
}

/// Writes are temporary file + rename: a `build` or `synth` killed (SIGKILL) while it writes
/// leaves either no output or the complete one, never a partial file (a killed process may
/// leave its hidden `.NAME.*.tmp` beside it; nothing can clean up after SIGKILL).
#[test]
fn a_killed_build_or_synth_leaves_no_partial_output() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    let mut landed = 0;
    let mut finished = 0;
    let target = d.join("m.tsm");
    for _ in 0..3 {
        let _ = std::fs::remove_file(&target);
        let cmd = triseme(&["build", s(&fixture_corpus()), "-o", s(&target)]);
        landed += usize::from(kill_during_write(cmd, &target));
        if target.exists() {
            finished += 1;
            let model = triseme::Model::load(&target);
            assert!(model.is_ok(), "a bundle that exists is complete: {:?}", model.err());
        }
    }
    let alignment = d.join("long.json");
    long_alignment(&alignment, 30);
    let out = d.join("out.npy");
    for _ in 0..3 {
        let _ = std::fs::remove_file(&out);
        let cmd = triseme(&[
            "synth",
            s(model()),
            "--alignment",
            s(&alignment),
            "-o",
            s(&out),
            "--fps",
            "100",
            "--average",
            "1",
        ]);
        landed += usize::from(kill_during_write(cmd, &out));
        if out.exists() {
            finished += 1;
            let frames =
                triseme_formats::read_npy_landmarks(&out).expect("an output that exists is complete");
            assert_eq!(frames.frames(), 3000);
        }
    }
    println!("{landed} of 6 kills landed while the temporary file existed; {finished} outputs were complete");
}

/// Keeps `docs/bad-input.md` and [`EXPECTED`] in step: every CLI message is quoted in the doc.
#[test]
fn the_doc_table_quotes_every_cli_message() {
    let doc = std::fs::read_to_string(crate::root().join("docs/bad-input.md")).unwrap().replace("\\|", "|");
    let missing: Vec<&str> = EXPECTED.iter().filter(|(_, m)| !doc.contains(m)).map(|(r, _)| *r).collect();
    assert!(missing.is_empty(), "rows missing from docs/bad-input.md: {missing:?}");
}
