//! `synth --format …` and `triseme retarget` as a user runs them.

use crate::end_to_end::model;
use crate::{stderr, triseme};

#[test]
fn synth_writes_every_character_format() {
    let dir = tempfile::tempdir().unwrap();
    let tg = "fixtures/grid-s1/utterances/bbal7s.TextGrid";
    for (args, name) in [
        (vec![], "a.tsv"),
        (vec!["--format", "rhubarb-json"], "a.json"),
        (vec!["--format", "rhubarb-xml", "--extended-shapes", ""], "a.xml"),
        (vec!["--format", "arkit"], "a.csv"),
    ] {
        let out = dir.path().join(name);
        let mut all = vec!["synth", model(), "--alignment", tg, "-o", out.to_str().unwrap()];
        all.extend(args.iter().copied());
        let o = triseme(&all);
        assert!(o.status.success(), "{name}: {}", stderr(&o));
        let text = std::fs::read_to_string(&out).unwrap();
        match name {
            "a.tsv" => assert!(text.starts_with("0.00\tX\n") && text.ends_with("3.00\tX\n"), "{text}"),
            "a.json" => {
                let v: serde_json::Value = serde_json::from_str(&text).unwrap();
                assert!(v["metadata"]["soundFile"].as_str().unwrap().ends_with("bbal7s.TextGrid"), "{text}");
            }
            // Without X the rest shape is A.
            "a.xml" => assert!(text.contains(">A</mouthCue>") && !text.contains(">X<"), "{text}"),
            _ => assert!(text.starts_with("Timecode,BlendShapeCount,EyeBlinkLeft,"), "{text}"),
        }
    }
    // A bad --extended-shapes value names the option and the fix, and writes nothing.
    let out = dir.path().join("bad.tsv");
    let o = triseme(&[
        "synth",
        model(),
        "--alignment",
        tg,
        "-o",
        out.to_str().unwrap(),
        "--extended-shapes",
        "GQ",
    ]);
    assert!(!o.status.success());
    assert!(stderr(&o).contains("--extended-shapes") && stderr(&o).contains("'Q'"), "{}", stderr(&o));
    assert!(!out.exists());
}

#[test]
fn retarget_drives_the_test_rig_from_a_synth_output_or_directly() {
    let dir = tempfile::tempdir().unwrap();
    let npy = dir.path().join("x.npy");
    let o = triseme(&["synth", model(), "--text", "bin blue at f two now", "-o", npy.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    let a = dir.path().join("a.glb");
    let o = triseme(&[
        "retarget",
        "fixtures/rig/head.glb",
        npy.to_str().unwrap(),
        "--model",
        model(),
        "-o",
        a.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stderr(&o).contains("24 of 24 targets"), "{}", stderr(&o));
    let b = dir.path().join("b.glb");
    let o = triseme(&[
        "retarget",
        "fixtures/rig/head.glb",
        "--text",
        "bin blue at f two now",
        "--model",
        model(),
        "--map",
        "fixtures/rig/map-example.toml",
        "-o",
        b.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    // The .npy went through the corpus convention and back: the same frames either way.
    assert_eq!(std::fs::read(&a).unwrap().len(), std::fs::read(&b).unwrap().len());
    // Bad input: a rig that is not a .glb, the rig as its own output.
    let o = triseme(&[
        "retarget",
        "fixtures/rig/README.md",
        "--text",
        "bin",
        "--model",
        model(),
        "-o",
        a.to_str().unwrap(),
    ]);
    assert!(!o.status.success());
    assert!(stderr(&o).contains("fixtures/rig/README.md") && stderr(&o).contains("magic"), "{}", stderr(&o));
    let o = triseme(&[
        "retarget",
        "fixtures/rig/head.glb",
        "--text",
        "bin",
        "--model",
        model(),
        "-o",
        "fixtures/rig/head.glb",
    ]);
    assert!(!o.status.success());
    assert!(stderr(&o).contains("overwrite the input rig"), "{}", stderr(&o));
}

#[test]
fn view_shows_the_rhubarb_shape_of_a_synthesis_beside_the_face() {
    let dir = tempfile::tempdir().unwrap();
    let path = |name: &str| dir.path().join(name).to_str().unwrap().to_owned();
    let text = "bin blue at f two now";
    for (out, extra) in [("x.glb", vec![]), ("x.tsv", vec!["--format", "rhubarb"])] {
        let mut args = vec!["synth", model(), "--text", text];
        let out = path(out);
        args.extend(["-o", out.as_str()]);
        args.extend(extra);
        let o = triseme(&args);
        assert!(o.status.success(), "{}", stderr(&o));
    }
    let (glb, tsv, page) = (path("x.glb"), path("x.tsv"), path("x.html"));
    let o = triseme(&["view", &glb, "--cues", &tsv, "-o", &page]);
    assert!(o.status.success(), "{}", stderr(&o));
    let html = std::fs::read_to_string(&page).unwrap();
    let cues = triseme_view::parse_rhubarb_tsv(&std::fs::read_to_string(&tsv).unwrap(), "x.tsv").unwrap();
    // The page carries every cue; the speech has a closed mouth (the B of "bin" and "blue").
    let block = html.split("id=\"triseme-cues\">").nth(1).unwrap().split("</script>").next().unwrap();
    assert_eq!(block.matches("],[").count() + 1, cues.len());
    assert!(cues.iter().any(|c| c.shape == 'A'), "{cues:?}");
    assert!(html.contains("<div id=\"mouth\""));
    // Cues that are not Rhubarb's name the file and line, and no page is written.
    std::fs::write(&tsv, "0.00\tX\n0.50\tbanana\n").unwrap();
    let bad = path("bad.html");
    let o = triseme(&["view", &glb, "--cues", &tsv, "-o", &bad]);
    assert!(!o.status.success());
    assert!(stderr(&o).contains(&format!("{tsv}:2: not Rhubarb mouth cues")), "{}", stderr(&o));
    assert!(!std::path::Path::new(&bad).exists());
}
