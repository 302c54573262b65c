//! Issue 14 (docs/bad-input.md, "Reliability: inputs, outputs and limits"): no command writes
//! over its inputs, outputs are what they claim, nonsense numbers are refused, a synthesis is
//! sized before it allocates, skipped entries are named (and refused under `--strict`), and
//! SIGINT/SIGTERM leave no temporary file. Each row's message is the first stderr line, with
//! the test's folder as `<dir>` and the fixture corpus as `<corpus>`.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::sync::OnceLock;
use std::time::{Duration, Instant};

fn fixture_corpus() -> PathBuf {
    crate::root().join("fixtures/grid-s1")
}

fn fixture_alignment() -> PathBuf {
    fixture_corpus().join("utterances/bbal7s.TextGrid")
}

fn triseme(args: &[&str]) -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_triseme"));
    c.args(args);
    c
}

fn run(args: &[&str]) -> Output {
    triseme(args).output().expect("the binary runs")
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// A model built once by the binary from the fixture corpus.
fn model() -> &'static Path {
    static MODEL: OnceLock<(tempfile::TempDir, PathBuf)> = OnceLock::new();
    &MODEL
        .get_or_init(|| {
            let dir = tempfile::tempdir().unwrap();
            let path = dir.path().join("fixture.tsm");
            let out = run(&["--quiet", "build", s(&fixture_corpus()), "-o", s(&path)]);
            assert!(out.status.success(), "build failed: {}", String::from_utf8_lossy(&out.stderr));
            (dir, path)
        })
        .1
}

/// `(row, first line of stderr)`.
pub const EXPECTED: &[(&str, &str)] = &[
    (
        "cli-output-is-input",
        "error: <dir>/m.tsm: this is the model <dir>/m.tsm (the same file); writing the output there would destroy an input: choose another output path",
    ),
    (
        "cli-output-hard-link",
        "error: <dir>/link.npy: this is the model <dir>/m.tsm (the same file); writing the output there would destroy an input: choose another output path",
    ),
    (
        "cli-output-in-corpus",
        "error: <dir>/c/utterances/bbal7s.npy: this is inside the corpus <dir>/c, and writing it would change that input: write the output outside it",
    ),
    (
        "cli-obj-folder-holds-input",
        "error: <dir>: the model <dir>/m.tsm is inside this folder, which the output replaces: write the output elsewhere",
    ),
    (
        "cli-output-device",
        "error: /dev/full: a character device, not a regular file; write the animation to a file",
    ),
    (
        "cli-output-folder-with-extension",
        "error: <dir>/out.npy: this is a folder, but its .npy extension names a file format; remove the folder or give another name (an OBJ sequence is written to a path without an extension)",
    ),
    (
        "cli-output-bare-extension",
        "error: <dir>/.npy: the name is only an extension; give a file name such as out.npy",
    ),
    (
        "cli-average-0",
        "error: --average 0: expected 1 to 64 candidates per slot (1 = the paper's single optimal sequence)",
    ),
    ("cli-fps-tiny", "error: --fps 1e-300: expected 1 to 1000 frames per second"),
    (
        "cli-rate-huge",
        "error: text: speaking rate 1000000000 is outside 0.1 to 10 (1 = the pace of the corpus, 2 = twice as fast)",
    ),
    (
        "cli-long-word",
        "error: text: word \"aaaaaaaaaaaaaaaaaaaaaaaa\"… has 100000 characters, more than the 64 a word may have (is a space missing?)",
    ),
    (
        "cli-audio-device",
        "error: audio: /dev/zero: a character device, not a regular file; give the path of a WAV file",
    ),
    (
        "cli-long-timing",
        "error: <dir>/long.TextGrid: the timing ends at 50000.000 s, which is 1250000 frames at 25 fps, more than the limit of 90000 frames (about 1533 MB to synthesise); pass --max-frames 1250000 to allow it, or synthesise shorter pieces",
    ),
    (
        "cli-exclude-all",
        "error: <dir>/all.txt: excludes all 42 utterances of <corpus>, so nothing is left to build from; exclude fewer",
    ),
    (
        "cli-duplicate-utterance",
        "error: <dir>/c/utterances/bbal7s and <dir>/c/utterances/bbal7s.npy are both utterance \"bbal7s\"; keep one of them (an utterance is either <utt>.npy or an <utt>/ folder of OBJ frames)",
    ),
    (
        "cli-two-phone-tiers",
        "error: <dir>/two.TextGrid: 2 tiers are named \"phones\" (tiers 1 and 2, names compared ignoring case); rename all but one",
    ),
    (
        "cli-config-index",
        "error: <dir>/c/triseme.toml: regions.inner_lips = [13, 99999]: landmark 99999 does not exist: the corpus has 468 landmarks per frame (indices 0 to 467)",
    ),
    (
        "cli-config-same-point",
        "error: <dir>/c/triseme.toml: regions.inner_lips = [13, 13]: the upper and lower inner-lip landmarks are the same point, so the mouth opening is always 0; give two different landmarks (FaceMesh: [13, 14])",
    ),
    (
        "cli-config-duplicate-index",
        "error: <dir>/c/triseme.toml: regions.lips = [61, 291, 61]: landmark 61 is listed twice; list each landmark once",
    ),
    (
        "cli-config-neighbors",
        "error: <dir>/c/triseme.toml: lle.neighbors = 100000: must be at most 100 (the paper uses 6; local weights over more neighbours than that are no longer local)",
    ),
    (
        "cli-config-fps",
        "error: <dir>/c/triseme.toml: corpus.fps = 1e-300: must be between 1 and 1000 frames per second",
    ),
    (
        "cli-strict-skip",
        "error: <dir>/c/utterances/zz.npy: a broken symbolic link (No such file or directory (os error 2)); --strict refuses to skip it (1 item(s) in all; without --strict each is skipped with a note)",
    ),
];

fn expected(row: &str) -> &'static str {
    EXPECTED.iter().find(|(r, _)| *r == row).unwrap_or_else(|| panic!("no row {row}")).1
}

/// The first stderr line of a failed run, with `dir` as `<dir>` and the fixture as `<corpus>`.
fn first_error_line(out: &Output, dir: &Path) -> String {
    assert!(!out.status.success(), "succeeded: {}", String::from_utf8_lossy(&out.stderr));
    let stderr = String::from_utf8_lossy(&out.stderr);
    let line = stderr.lines().find(|l| l.starts_with("error: ")).unwrap_or("").to_owned();
    line.replace(&fixture_corpus().display().to_string(), "<corpus>")
        .replace(&dir.display().to_string(), "<dir>")
}

/// A copy of the fixture corpus (utterances, topology) in `dir/c`, with `config` as its
/// `triseme.toml` when given.
fn corpus_copy(dir: &Path, config: Option<&str>) -> PathBuf {
    let c = dir.join("c");
    std::fs::create_dir_all(c.join("utterances")).unwrap();
    for e in std::fs::read_dir(fixture_corpus().join("utterances")).unwrap() {
        let p = e.unwrap().path();
        std::fs::copy(&p, c.join("utterances").join(p.file_name().unwrap())).unwrap();
    }
    std::fs::copy(fixture_corpus().join("face_topology.obj"), c.join("face_topology.obj")).unwrap();
    if let Some(text) = config {
        std::fs::write(c.join("triseme.toml"), text).unwrap();
    }
    c
}

/// Hash of every file under `dir` (relative path → SHA-free fingerprint: length and bytes).
fn snapshot(dir: &Path) -> Vec<(String, Vec<u8>)> {
    let mut out = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).unwrap() {
            let p = e.unwrap().path();
            let meta = std::fs::symlink_metadata(&p).unwrap();
            if meta.is_dir() {
                stack.push(p);
            } else if meta.is_file() {
                out.push((p.strip_prefix(dir).unwrap().display().to_string(), std::fs::read(&p).unwrap()));
            }
        }
    }
    out.sort();
    out
}

const TWO_TIERS: &str = "File type = \"ooTextFile\"\nObject class = \"TextGrid\"\n\nxmin = 0\nxmax = 1\ntiers? <exists>\nsize = 2\nitem []:\n    item [1]:\n        class = \"IntervalTier\"\n        name = \"phones\"\n        xmin = 0\n        xmax = 1\n        intervals: size = 1\n        intervals [1]:\n            xmin = 0\n            xmax = 1\n            text = \"sil\"\n    item [2]:\n        class = \"IntervalTier\"\n        name = \"Phones\"\n        xmin = 0\n        xmax = 1\n        intervals: size = 1\n        intervals [1]:\n            xmin = 0\n            xmax = 1\n            text = \"bin\"\n";

const LONG: &str = "File type = \"ooTextFile\"\nObject class = \"TextGrid\"\n\nxmin = 0\nxmax = 50000\ntiers? <exists>\nsize = 1\nitem []:\n    item [1]:\n        class = \"IntervalTier\"\n        name = \"phones\"\n        xmin = 0\n        xmax = 50000\n        intervals: size = 1\n        intervals [1]:\n            xmin = 0\n            xmax = 50000\n            text = \"AH\"\n";

#[test]
fn commands_refuse_to_write_over_inputs_and_outputs_that_are_not_what_they_claim() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    let m = d.join("m.tsm");
    std::fs::copy(model(), &m).unwrap();
    let a = fixture_alignment();
    let link = d.join("link.npy");
    std::fs::hard_link(&m, &link).unwrap();
    std::fs::create_dir(d.join("out.npy")).unwrap();
    let c = corpus_copy(d, None);
    let before = snapshot(d);
    let out = d.join("x.npy");
    let cases: Vec<(&str, Vec<String>)> = vec![
        (
            "cli-output-is-input",
            vec!["synth".into(), s(&m).into(), "--alignment".into(), s(&a).into(), "-o".into(), s(&m).into()],
        ),
        // --timing onto the model: the same refusal.
        (
            "cli-output-is-input",
            vec![
                "synth".into(),
                s(&m).into(),
                "--alignment".into(),
                s(&a).into(),
                "-o".into(),
                s(&out).into(),
                "--timing".into(),
                s(&m).into(),
            ],
        ),
        (
            "cli-output-hard-link",
            vec![
                "synth".into(),
                s(&m).into(),
                "--alignment".into(),
                s(&a).into(),
                "-o".into(),
                s(&link).into(),
            ],
        ),
        (
            "cli-output-in-corpus",
            vec!["build".into(), s(&c).into(), "-o".into(), s(&c.join("utterances/bbal7s.npy")).into()],
        ),
        (
            "cli-obj-folder-holds-input",
            vec!["synth".into(), s(&m).into(), "--alignment".into(), s(&a).into(), "-o".into(), s(d).into()],
        ),
        (
            "cli-output-device",
            vec![
                "synth".into(),
                s(&m).into(),
                "--alignment".into(),
                s(&a).into(),
                "-o".into(),
                "/dev/full".into(),
            ],
        ),
        (
            "cli-output-folder-with-extension",
            vec![
                "synth".into(),
                s(&m).into(),
                "--alignment".into(),
                s(&a).into(),
                "-o".into(),
                s(&d.join("out.npy")).into(),
            ],
        ),
        (
            "cli-output-bare-extension",
            vec![
                "synth".into(),
                s(&m).into(),
                "--alignment".into(),
                s(&a).into(),
                "-o".into(),
                s(&d.join(".npy")).into(),
            ],
        ),
        (
            "cli-average-0",
            vec![
                "synth".into(),
                s(&m).into(),
                "--alignment".into(),
                s(&a).into(),
                "-o".into(),
                s(&out).into(),
                "--average".into(),
                "0".into(),
            ],
        ),
        (
            "cli-average-0",
            vec![
                "eval".into(),
                s(&m).into(),
                "--corpus".into(),
                s(&c).into(),
                "--average".into(),
                "0".into(),
            ],
        ),
        (
            "cli-fps-tiny",
            vec![
                "synth".into(),
                s(&m).into(),
                "--alignment".into(),
                s(&a).into(),
                "-o".into(),
                s(&out).into(),
                "--fps".into(),
                "1e-300".into(),
            ],
        ),
        (
            "cli-rate-huge",
            vec![
                "synth".into(),
                s(&m).into(),
                "--text".into(),
                "bin blue".into(),
                "-o".into(),
                s(&out).into(),
                "--rate".into(),
                "1e9".into(),
            ],
        ),
        (
            "cli-long-word",
            vec![
                "synth".into(),
                s(&m).into(),
                "--text".into(),
                "a".repeat(100_000),
                "--guess-unknown".into(),
                "-o".into(),
                s(&out).into(),
            ],
        ),
        (
            "cli-audio-device",
            vec![
                "synth".into(),
                s(&m).into(),
                "--audio".into(),
                "/dev/zero".into(),
                "--transcript".into(),
                "bin".into(),
                "-o".into(),
                s(&out).into(),
            ],
        ),
    ];
    let mut wrong = Vec::new();
    for (row, args) in &cases {
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        let t0 = Instant::now();
        let got = first_error_line(&run(&args), d);
        if got != expected(row) {
            wrong.push(format!("{row}:\n  got      {got}\n  expected {}", expected(row)));
        }
        assert!(t0.elapsed() < Duration::from_secs(20), "{row} took {:?}", t0.elapsed());
    }
    assert!(wrong.is_empty(), "messages differ:\n{}", wrong.join("\n"));
    assert!(before == snapshot(d), "an input or another file changed, or an output was left");
}

#[test]
fn a_50000_second_timing_is_refused_before_allocating_and_can_be_allowed() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    let long = d.join("long.TextGrid");
    std::fs::write(&long, LONG).unwrap();
    let two = d.join("two.TextGrid");
    std::fs::write(&two, TWO_TIERS).unwrap();
    let out = d.join("x.npy");
    // Under a 1 GB address-space limit: the refusal allocates nothing of the 7 GB.
    let script = format!(
        "ulimit -v 1000000; exec '{}' synth '{}' --alignment '{}' -o '{}'",
        env!("CARGO_BIN_EXE_triseme"),
        s(model()),
        s(&long),
        s(&out)
    );
    let o = Command::new("sh").args(["-c", &script]).output().unwrap();
    assert_eq!(first_error_line(&o, d), expected("cli-long-timing"));
    let o = run(&["synth", s(model()), "--alignment", s(&two), "-o", s(&out)]);
    assert_eq!(first_error_line(&o, d), expected("cli-two-phone-tiers"));
    assert!(!out.exists());
    // Raising the limit for a timing that fits: accepted.
    let o = run(&[
        "--quiet",
        "synth",
        s(model()),
        "--alignment",
        s(&fixture_alignment()),
        "-o",
        s(&out),
        "--max-frames",
        "100",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let o = run(&[
        "--quiet",
        "synth",
        s(model()),
        "--alignment",
        s(&fixture_alignment()),
        "-o",
        s(&out),
        "--max-frames",
        "10",
    ]);
    assert!(first_error_line(&o, d).contains("more than the limit of 10 frames"));
}

#[test]
fn build_names_what_it_skips_and_strict_refuses_it() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    let c = corpus_copy(d, None);
    let u = c.join("utterances");
    // A broken link, a looping link, an .npy that is a device, an upper-case extension.
    std::os::unix::fs::symlink(d.join("nowhere.npy"), u.join("zz.npy")).unwrap();
    std::os::unix::fs::symlink(u.join("zy.npy"), u.join("zy.npy")).unwrap();
    std::os::unix::fs::symlink("/dev/zero", u.join("zx.npy")).unwrap();
    std::fs::rename(u.join("bbal7s.npy"), u.join("bbal7s.NPY")).unwrap();
    let before = snapshot(&c);
    let m = d.join("m.tsm");
    let o = run(&["build", s(&c), "-o", s(&m)]);
    let err = String::from_utf8_lossy(&o.stderr).replace(&d.display().to_string(), "<dir>");
    assert!(o.status.success(), "{err}");
    for note in [
        "note: <dir>/c/utterances/zx.npy: a character device, not a regular file; skipped",
        "note: <dir>/c/utterances/zy.npy: a symbolic link that loops (ELOOP); skipped",
        "note: <dir>/c/utterances/zz.npy: a broken symbolic link (No such file or directory (os error 2)); skipped",
        // The upper-case .NPY is an utterance like the others: 42 of them.
        "from 42 utterances",
    ] {
        assert!(err.contains(note), "missing {note:?} in\n{err}");
    }
    std::fs::remove_file(u.join("zy.npy")).unwrap();
    std::fs::remove_file(u.join("zx.npy")).unwrap();
    std::fs::remove_file(&m).unwrap();
    let o = run(&["build", s(&c), "-o", s(&m), "--strict"]);
    assert_eq!(first_error_line(&o, d), expected("cli-strict-skip"));
    assert!(!m.exists());
    // A missing topology named in the configuration: a note, and an error under --strict.
    std::fs::remove_file(u.join("zz.npy")).unwrap();
    std::fs::write(c.join("triseme.toml"), "[corpus]\ntopology = \"mesh.obj\"\n").unwrap();
    let o = run(&["build", s(&c), "-o", s(&m), "--strict"]);
    let line = first_error_line(&o, d);
    assert!(
        line.starts_with("error: <dir>/c/mesh.obj: corpus.topology = \"mesh.obj\" names no file"),
        "{line}"
    );
    // --exclude of every utterance.
    let all = d.join("all.txt");
    let names: Vec<String> = snapshot(&fixture_corpus().join("utterances"))
        .into_iter()
        .filter(|(n, _)| n.ends_with(".npy"))
        .map(|(n, _)| n.trim_end_matches(".npy").to_owned())
        .collect();
    std::fs::write(&all, names.join("\n")).unwrap();
    let o = run(&["build", s(&fixture_corpus()), "-o", s(&m), "--exclude", s(&all)]);
    assert_eq!(first_error_line(&o, d), expected("cli-exclude-all"));
    // u1.npy beside a u1/ folder of OBJ frames: named at once, before anything is loaded.
    std::fs::remove_file(c.join("triseme.toml")).unwrap();
    std::fs::create_dir(u.join("bbal7s")).unwrap();
    std::fs::copy(c.join("face_topology.obj"), u.join("bbal7s/f0.obj")).unwrap();
    std::fs::rename(u.join("bbal7s.NPY"), u.join("bbal7s.npy")).unwrap();
    let t0 = Instant::now();
    let o = run(&["build", s(&c), "-o", s(&m)]);
    assert_eq!(first_error_line(&o, d), expected("cli-duplicate-utterance"));
    assert!(t0.elapsed() < Duration::from_secs(2), "took {:?}", t0.elapsed());
    assert!(!m.exists());
    std::fs::remove_dir_all(u.join("bbal7s")).unwrap();
    std::fs::rename(u.join("bbal7s.npy"), u.join("bbal7s.NPY")).unwrap();
    let _ = before;
}

#[test]
fn configurations_are_checked_against_the_corpus() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    let m = d.join("m.tsm");
    for (row, toml) in [
        ("cli-config-index", "[regions]\ninner_lips = [13, 99999]\n"),
        ("cli-config-same-point", "[regions]\ninner_lips = [13, 13]\n"),
        ("cli-config-duplicate-index", "[regions]\nlips = [61, 291, 61]\n"),
        ("cli-config-neighbors", "[lle]\nneighbors = 100000\n"),
        ("cli-config-fps", "[corpus]\nfps = 1e-300\n"),
    ] {
        let c = corpus_copy(d, Some(toml));
        let o = run(&["build", s(&c), "-o", s(&m)]);
        assert_eq!(first_error_line(&o, d), expected(row), "{row}");
        assert!(!m.exists());
        std::fs::remove_dir_all(&c).unwrap();
    }
}

/// SIGINT and SIGTERM during a write: the temporary file is removed, the target is not
/// created (or left as it was), and the exit status is 128 + the signal.
#[test]
fn an_interrupted_synth_leaves_no_temporary_file() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    let alignment = d.join("long.json");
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
    std::fs::write(
        &alignment,
        format!(
            "{{\"format\": \"triseme-alignment\", \"version\": 1, \"phones\": [{}]}}\n",
            items.join(", ")
        ),
    )
    .unwrap();
    let mut landed = 0;
    for (signal, code) in [("-INT", 130), ("-TERM", 143), ("-INT", 130)] {
        let out = d.join("out");
        let _ = std::fs::remove_dir_all(&out);
        // An OBJ sequence of 6,000 frames: many files, so the signal lands inside the write.
        let mut child = triseme(&[
            "--quiet",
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
        ])
        .spawn()
        .unwrap();
        let deadline = Instant::now() + Duration::from_secs(120);
        let mut sent = false;
        while Instant::now() < deadline && child.try_wait().unwrap().is_none() {
            let writing = std::fs::read_dir(d)
                .unwrap()
                .any(|e| e.unwrap().file_name().to_string_lossy().starts_with(".out."));
            if writing {
                Command::new("kill").args([signal, &child.id().to_string()]).status().unwrap();
                sent = true;
                break;
            }
            std::thread::sleep(Duration::from_millis(2));
        }
        let status = child.wait().unwrap();
        let left: Vec<String> = std::fs::read_dir(d)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .filter(|n| n.starts_with('.'))
            .collect();
        assert!(left.is_empty(), "temporaries left after {signal}: {left:?}");
        if sent && status.code() == Some(code) {
            landed += 1;
            assert!(!out.exists(), "an interrupted sequence is not in place");
        } else {
            // It finished before the signal: then the sequence is complete.
            assert!(status.success(), "{signal}: exit {status:?} without an interrupted write");
            assert_eq!(std::fs::read_dir(&out).unwrap().count(), 6000);
        }
    }
    println!("{landed} of 3 signals landed during the write");
    assert!(landed > 0, "no signal landed while the sequence was being written");
}

/// Keeps `docs/bad-input.md` and [`EXPECTED`] in step.
#[test]
fn the_doc_quotes_every_reliability_message() {
    let doc = std::fs::read_to_string(crate::root().join("docs/bad-input.md")).unwrap().replace("\\|", "|");
    let missing: Vec<&str> = EXPECTED.iter().filter(|(_, m)| !doc.contains(m)).map(|(r, _)| *r).collect();
    assert!(missing.is_empty(), "rows missing from docs/bad-input.md: {missing:?}");
}
