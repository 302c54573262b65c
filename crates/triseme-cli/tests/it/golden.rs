//! Golden outputs: the bytes of `triseme demo` and of `triseme synth` under every substitution
//! rule and every synthesis method, compared with the SHA-256 table `tests/golden/outputs.sha256`.
//!
//! A refactoring must leave every one of these bytes as it was. A change of the outputs on
//! purpose (the synthesis-quality work, a new exporter layout) regenerates the table with
//! `cargo xtask golden --update`, which runs this test with `TRISEME_GOLDEN_UPDATE=1`, and says
//! why in its commit message. The hashes hold for the x86-64 machines this project builds on;
//! faer picks its SIMD kernels at run time, so a CPU without AVX2 may round differently (the
//! failure message says so).

use std::collections::BTreeMap;
use std::path::Path;

use sha2::{Digest, Sha256};

use crate::{root, stderr, triseme};

/// The committed table, relative to the workspace root.
const TABLE: &str = "crates/triseme-cli/tests/golden/outputs.sha256";

/// The environment variable that makes the test write the table instead of checking it.
const UPDATE: &str = "TRISEME_GOLDEN_UPDATE";

/// The utterance every rule and method resynthesises from its TextGrid: one the demo holds out of
/// its model, so the rules have to substitute.
const UTTERANCE: &str = "fixtures/grid-s1/utterances/swao7a.TextGrid";

fn sha256_hex(bytes: &[u8]) -> String {
    Sha256::digest(bytes).iter().map(|b| format!("{b:02x}")).collect()
}

/// Every file below `dir`, `prefix/relative path` → SHA-256.
fn hash_tree(dir: &Path, prefix: &str, out: &mut BTreeMap<String, String>) {
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for entry in std::fs::read_dir(&d).unwrap() {
            let path = entry.unwrap().path();
            if path.is_dir() {
                stack.push(path);
            } else {
                let rel = path.strip_prefix(dir).unwrap().display().to_string();
                out.insert(format!("{prefix}/{rel}"), sha256_hex(&std::fs::read(&path).unwrap()));
            }
        }
    }
}

/// Runs `triseme` and fails with its stderr when it fails.
fn run(args: &[&str]) {
    let o = triseme(args);
    assert!(o.status.success(), "triseme {}: {}", args.join(" "), stderr(&o));
}

/// The current outputs: the demo's files, then synthesis of [`UTTERANCE`] with the demo's model
/// under every rule × method (`.npy`), and the other exporters under the defaults.
fn current_outputs() -> BTreeMap<String, String> {
    let tmp = tempfile::tempdir().unwrap();
    let demo = tmp.path().join("demo");
    run(&["--quiet", "demo", "-o", demo.to_str().unwrap()]);
    let mut hashes = BTreeMap::new();
    hash_tree(&demo, "demo", &mut hashes);

    let model = demo.join("model.tsm");
    let model = model.to_str().unwrap();
    let synth = tmp.path().join("synth");
    std::fs::create_dir_all(&synth).unwrap();
    for rule in ["quartet", "pca", "classes", "exact"] {
        for method in ["hybrid", "averaged", "paper"] {
            let out = synth.join(format!("{rule}-{method}.npy"));
            run(&[
                "--quiet",
                "synth",
                model,
                "--alignment",
                UTTERANCE,
                "--rule",
                rule,
                "--synthesis",
                method,
                "-o",
                out.to_str().unwrap(),
            ]);
        }
    }
    for name in ["default.glb", "default.csv", "default.rhubarb.tsv", "default.arkit.csv", "default-obj"] {
        let out = synth.join(name);
        let mut args = vec!["--quiet", "synth", model, "--alignment", UTTERANCE, "-o", out.to_str().unwrap()];
        if name.ends_with(".arkit.csv") {
            args.extend(["--format", "arkit"]);
        }
        run(&args);
    }
    hash_tree(&synth, "synth", &mut hashes);
    hashes
}

fn parse_table(text: &str) -> BTreeMap<String, String> {
    text.lines()
        .filter(|l| !l.trim().is_empty() && !l.starts_with('#'))
        .map(|l| {
            let (hash, name) = l.split_once("  ").unwrap_or_else(|| panic!("{TABLE}: bad line {l:?}"));
            (name.to_owned(), hash.to_owned())
        })
        .collect()
}

fn format_table(hashes: &BTreeMap<String, String>) -> String {
    let mut out = String::from(
        "# SHA-256 of the outputs of `triseme demo` and of `triseme synth` under every rule and\n\
         # synthesis method (crates/triseme-cli/tests/it/golden.rs). Regenerate on purpose only:\n\
         # `cargo xtask golden --update`.\n",
    );
    for (name, hash) in hashes {
        out.push_str(&format!("{hash}  {name}\n"));
    }
    out
}

#[test]
fn demo_and_synthesis_outputs_match_the_golden_hashes() {
    let got = current_outputs();
    let table = root().join(TABLE);
    if std::env::var_os(UPDATE).is_some_and(|v| v == "1") {
        std::fs::create_dir_all(table.parent().unwrap()).unwrap();
        std::fs::write(&table, format_table(&got)).unwrap();
        eprintln!("wrote {} ({} outputs)", table.display(), got.len());
        return;
    }
    let text = std::fs::read_to_string(&table)
        .unwrap_or_else(|e| panic!("{}: {e}; create it with `cargo xtask golden --update`", table.display()));
    let want = parse_table(&text);
    let mut problems = Vec::new();
    for (name, hash) in &want {
        match got.get(name) {
            None => problems.push(format!("{name}: no longer written")),
            Some(h) if h != hash => problems.push(format!("{name}: bytes changed")),
            Some(_) => {}
        }
    }
    for name in got.keys().filter(|n| !want.contains_key(*n)) {
        problems.push(format!("{name}: new output, not in the table"));
    }
    assert!(
        problems.is_empty(),
        "{} of {} golden outputs differ:\n  {}\nIf the change is on purpose (not a refactoring), run \
         `cargo xtask golden --update` and say why in the commit; on a CPU without AVX2 faer may round \
         differently.",
        problems.len(),
        want.len(),
        problems.join("\n  ")
    );
}
