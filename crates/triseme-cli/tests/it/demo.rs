//! The README's main command, `triseme demo`: everything it lists is written, readable and
//! what it claims to be, and a second run writes the same bytes.

use std::collections::BTreeMap;
use std::path::Path;

use crate::{stderr, triseme};

/// Every file below `dir`, relative path → bytes.
fn files(dir: &Path) -> BTreeMap<String, Vec<u8>> {
    let mut out = BTreeMap::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for entry in std::fs::read_dir(&d).unwrap() {
            let path = entry.unwrap().path();
            if path.is_dir() {
                stack.push(path);
            } else {
                let rel = path.strip_prefix(dir).unwrap().display().to_string();
                out.insert(rel, std::fs::read(&path).unwrap());
            }
        }
    }
    out
}

#[test]
fn the_demo_writes_what_the_readme_lists_and_the_same_bytes_twice() {
    let tmp = tempfile::tempdir().unwrap();
    let (a, b) = (tmp.path().join("a"), tmp.path().join("b"));
    let o = triseme(&["--quiet", "demo", "-o", a.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    let stdout = String::from_utf8_lossy(&o.stdout).into_owned();
    assert!(stdout.starts_with("triseme demo: done in"), "{stdout}");
    assert!(stdout.contains("LVE") && stdout.contains("keyframes"), "{stdout}");

    let got = files(&a);
    let names: Vec<&str> = got.keys().map(String::as_str).collect();
    for name in
        ["model.tsm", "sentence.glb", "sentence.npy", "sentence.html", "sentence.TextGrid", "sentence.gif"]
            .into_iter()
            .chain(["sentence.rhubarb.tsv", "sentence.arkit.csv", "sentence.rig.glb"])
    {
        assert!(got.contains_key(name), "{name} missing from {names:?}");
        assert!(
            stdout.contains(&a.join(name).display().to_string()),
            "stdout does not name {name}: {stdout}"
        );
    }
    assert_eq!(
        names.iter().filter(|n| n.starts_with("resynthesis-") && n.ends_with(".gif")).count(),
        1,
        "{names:?}"
    );
    let figures: Vec<&&str> = names.iter().filter(|n| n.starts_with("figures/")).collect();
    // Six figures as PNG + SVG (two Fig. 2 centres) and the substitution graph's two DOT files.
    assert_eq!(figures.len(), 16, "{figures:?}");
    for fig in [
        "fig2-trajectories",
        "fig3-manifold",
        "fig4-decay",
        "fig5-clusters",
        "fig6-spreads",
        "fig7-substitution-graph",
    ] {
        let prefix = format!("figures/{fig}");
        let pngs: Vec<&Vec<u8>> = got
            .iter()
            .filter(|(k, _)| k.starts_with(&prefix) && k.ends_with(".png"))
            .map(|(_, v)| v)
            .collect();
        assert!(!pngs.is_empty(), "no {fig} PNG in {names:?}");
        assert!(pngs.iter().all(|png| png.starts_with(b"\x89PNG\r\n\x1a\n")), "{fig}");
    }
    assert!(got.iter().filter(|(k, _)| k.ends_with(".svg")).all(|(_, v)| v.windows(4).any(|w| w == b"<svg")));
    assert!(got["figures/fig7-substitution-graph.dot"].starts_with(b"digraph"));

    // The model loads; the animation has the model's 468 points at 25 fps for the typed text.
    let model = triseme::Model::load(&a.join("model.tsm")).unwrap();
    assert_eq!(model.points, 468);
    let anim = triseme_formats::read_npy_landmarks(&a.join("sentence.npy")).unwrap();
    assert_eq!(anim.points(), 468);
    let grid = triseme_formats::read_textgrid(&a.join("sentence.TextGrid")).unwrap();
    let words: Vec<String> =
        grid.words().unwrap().iter().filter(|w| !w.word.is_empty()).map(|w| w.word.to_lowercase()).collect();
    assert_eq!(words, ["place", "green", "with", "j", "seven", "again"]);
    let seconds = grid.xmax;
    assert!((anim.frames() as f64 - seconds * 25.0).abs() <= 2.0, "{} frames for {seconds} s", anim.frames());
    let glb = &got["sentence.glb"];
    assert_eq!(&glb[..4], b"glTF");
    assert_eq!(u32::from_le_bytes(glb[8..12].try_into().unwrap()) as usize, glb.len());
    for gif in got.iter().filter(|(k, _)| k.ends_with(".gif")).map(|(_, v)| v) {
        assert_eq!(&gif[..6], b"GIF89a");
    }
    let html = String::from_utf8(got["sentence.html"].clone()).unwrap();
    assert!(html.starts_with("<!DOCTYPE html>") || html.starts_with("<!doctype html>"), "{}", &html[..40]);
    // The page shows the Rhubarb mouth shape next to the face: it carries the cues written
    // beside it, in the same order.
    let tsv = String::from_utf8(got["sentence.rhubarb.tsv"].clone()).unwrap();
    let cues = triseme_view::parse_rhubarb_tsv(&tsv, "sentence.rhubarb.tsv").unwrap();
    assert!(html.contains("<div id=\"mouth\""), "no mouth panel");
    let block = &html[html.find("id=\"triseme-cues\">").unwrap()..];
    let first = format!("[[{},\"{}\"]", cues[0].start, cues[0].shape);
    assert!(
        block[block.find('>').unwrap() + 1..].starts_with(&first),
        "cues block does not start with {first}"
    );

    // Determinism: a second run writes the same bytes, file for file.
    let o = triseme(&["--quiet", "demo", "-o", b.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    let again = files(&b);
    assert_eq!(again.keys().collect::<Vec<_>>(), got.keys().collect::<Vec<_>>());
    let differ: Vec<&String> = got.iter().filter(|(k, v)| again[*k] != **v).map(|(k, _)| k).collect();
    assert!(differ.is_empty(), "files that differ between two demo runs: {differ:?}");
}
