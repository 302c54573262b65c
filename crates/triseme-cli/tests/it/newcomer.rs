//! What a newcomer meets first (issue 18): help that lists the choices, messages that name the
//! fix, and a held-out evaluation of the bundled fixture in two commands.

use std::sync::OnceLock;

use crate::{stderr, triseme};

fn stdout(o: &std::process::Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

/// The fixture built with its shipped held-out list left out (`--holdout 10%`), once.
fn model() -> &'static str {
    static PATH: OnceLock<(tempfile::TempDir, String)> = OnceLock::new();
    &PATH
        .get_or_init(|| {
            let dir = tempfile::tempdir().unwrap();
            let path = dir.path().join("m.tsm").display().to_string();
            let o = triseme(&["build", "fixtures/grid-s1", "--holdout", "10%", "-o", &path]);
            assert!(o.status.success(), "{}", stderr(&o));
            let err = stderr(&o);
            assert!(err.contains("from 38 utterances"), "{err}");
            // 38 utterances are a small corpus: the build says so, with numbers.
            assert!(err.contains("warning: ") && err.contains("fewer than 20 viseme samples"), "{err}");
            assert!(err.contains("not used as axes") || err.contains("no further branch"), "{err}");
            (dir, path)
        })
        .1
}

#[test]
fn help_lists_outputs_rules_and_defaults() {
    let synth = stdout(&triseme(&["synth", "--help"]));
    for want in [".glb", ".npy", ".csv", "directory", "[possible values: quartet, pca, classes, exact]"] {
        assert!(synth.contains(want), "synth --help lacks {want:?}:\n{synth}");
    }
    let eval = stdout(&triseme(&["eval", "--help"]));
    assert!(eval.contains("[default: quartet,pca,classes,exact]"), "{eval}");
    assert!(eval.contains("--holdout"), "{eval}");
}

#[test]
fn messages_name_the_fix() {
    let m = model();
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("x.npy").display().to_string();
    let o = triseme(&["synth", m, "-o", &out]);
    assert!(!o.status.success());
    assert!(stderr(&o).contains("one of --alignment, --text, --audio"), "{}", stderr(&o));
    let o = triseme(&["synth", m, "--text", "bin blue at f 9 now", "--fps", "-1", "-o", &out]);
    let err = stderr(&o);
    assert!(!o.status.success() && err.contains("-1 is not a finite number above 0"), "{err}");
    assert!(!err.contains("-- -1"), "clap's tip for a value that looks like a flag: {err}");
    let o = triseme(&["synth", m, "--text", "bin zqxv now", "-o", &out]);
    assert!(stderr(&o).contains("--guess-unknown"), "{}", stderr(&o));
    // Any case, and digits as words; the note explains the cost it prints.
    let o = triseme(&["synth", m, "--text", "bin blue at f 9 now", "--rule", "PCA", "-o", &out]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stderr(&o).contains("path cost") && stderr(&o).contains("join costs"), "{}", stderr(&o));
}

#[test]
fn the_held_out_fixture_evaluates_without_a_list_file() {
    let o =
        triseme(&["eval", model(), "--corpus", "fixtures/grid-s1", "--holdout", "10%", "--rules", "quartet"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let out = stdout(&o);
    assert!(out.starts_with("4 utterances, "), "{out}");
    assert!(!stderr(&o).contains("not held-out"), "{}", stderr(&o));
    // The mean face's lip opening is constant: its correlation is undefined, shown as n/a.
    let mean = out.lines().find(|l| l.starts_with("mean-face")).unwrap();
    // Columns: method, LVE, lip, lower, open r, amplitude, speed, closure, reach.
    assert_eq!(mean.split_whitespace().nth(4), Some("n/a"), "{mean}");
    // The same set as the shipped list.
    let o2 = triseme(&[
        "eval",
        model(),
        "--corpus",
        "fixtures/grid-s1",
        "--only",
        "fixtures/grid-s1/heldout.txt",
        "--rules",
        "quartet",
    ]);
    assert_eq!(stdout(&o2), out);
}
