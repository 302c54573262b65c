use std::sync::OnceLock;

use crate::{stderr, triseme};

/// A model of the fixture corpus built once by the binary, in a temporary directory kept for
/// the process's lifetime.
pub(crate) fn model() -> &'static str {
    static PATH: OnceLock<(tempfile::TempDir, String)> = OnceLock::new();
    &PATH
        .get_or_init(|| {
            let dir = tempfile::tempdir().unwrap();
            let path = dir.path().join("fixture.tsm").display().to_string();
            let o = triseme(&["-q", "build", "fixtures/grid-s1", "-o", &path]);
            assert!(o.status.success(), "{}", stderr(&o));
            (dir, path)
        })
        .1
}

fn glb_is_valid(path: &std::path::Path) {
    let bytes = std::fs::read(path).unwrap();
    assert_eq!(&bytes[..4], b"glTF");
    assert_eq!(u32::from_le_bytes(bytes[8..12].try_into().unwrap()) as usize, bytes.len());
}

#[test]
fn text_to_glb_in_one_command() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("text.glb");
    let timing = dir.path().join("text.TextGrid");
    let o = triseme(&[
        "synth",
        model(),
        "--text",
        "set white with p two soon",
        "-o",
        out.to_str().unwrap(),
        "--timing",
        timing.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    glb_is_valid(&out);
    let grid = triseme_formats::read_textgrid(&timing).unwrap();
    assert_eq!(grid.words().unwrap().iter().filter(|w| !w.word.is_empty()).count(), 6);
}

#[test]
fn wav_to_glb_in_one_command() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("audio.glb");
    let o = triseme(&[
        "synth",
        model(),
        "--audio",
        "fixtures/grid-s1/audio/bbal7s.wav",
        "--transcript",
        "bin blue at l seven soon",
        "-o",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    glb_is_valid(&out);
    let aligned = dir.path().join("a.TextGrid");
    let o = triseme(&[
        "align",
        "fixtures/grid-s1/audio/bbal7s.wav",
        "--transcript",
        "bin blue at l seven soon",
        "-o",
        aligned.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let grid = triseme_formats::read_textgrid(&aligned).unwrap();
    assert!(grid.phones().unwrap().len() >= 20);
}

#[test]
fn bad_audio_and_unknown_words_are_clear_errors() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("x.glb");
    let wav = |name: &str, bytes: &[u8]| {
        let p = dir.path().join(name);
        std::fs::write(&p, bytes).unwrap();
        p
    };
    let real = std::fs::read(crate::root().join("fixtures/grid-s1/audio/bbal7s.wav")).unwrap();
    let mut silent = real.clone();
    silent[44..].fill(0);
    let mut empty = real[..44].to_vec();
    empty[40..44].copy_from_slice(&0u32.to_le_bytes());
    empty[4..8].copy_from_slice(&36u32.to_le_bytes());
    let cases = [
        (wav("not.wav", b"this is a text file, not a WAV"), "not a WAV"),
        (wav("truncated.wav", &real[..30]), "truncated"),
        (wav("empty.wav", &empty), "empty (0 samples)"),
        (wav("silent.wav", &silent), "silent"),
    ];
    for (path, expected) in &cases {
        let o = triseme(&[
            "synth",
            model(),
            "--audio",
            path.to_str().unwrap(),
            "--transcript",
            "bin blue",
            "-o",
            out.to_str().unwrap(),
        ]);
        let err = stderr(&o);
        assert!(!o.status.success());
        assert!(err.contains(path.to_str().unwrap()) || err.contains("WAV"), "names the file: {err}");
        assert!(err.to_lowercase().contains(&expected.to_lowercase()), "{expected:?} in: {err}");
        assert!(!out.exists(), "no partial output");
    }
    let o = triseme(&["synth", model(), "--text", "bin blorpt at zzyzx now", "-o", out.to_str().unwrap()]);
    let err = stderr(&o);
    assert!(!o.status.success());
    assert!(err.contains("blorpt") && err.contains("zzyzx"), "lists every unknown word: {err}");
    let o = triseme(&[
        "synth",
        model(),
        "--audio",
        "fixtures/grid-s1/audio/bbal7s.wav",
        "--transcript",
        "bin blorpt",
        "-o",
        out.to_str().unwrap(),
    ]);
    assert!(!o.status.success());
    assert!(stderr(&o).contains("blorpt"), "{}", stderr(&o));
}

#[test]
fn every_output_format_and_eval() {
    let dir = tempfile::tempdir().unwrap();
    for name in ["x.npy", "x.csv", "x.glb", "frames"] {
        let out = dir.path().join(name);
        let o = triseme(&[
            "synth",
            model(),
            "--alignment",
            "fixtures/grid-s1/utterances/pbac3a.TextGrid",
            "-o",
            out.to_str().unwrap(),
            "--rule",
            "pca",
        ]);
        assert!(o.status.success(), "{name}: {}", stderr(&o));
        assert!(out.exists());
    }
    let npy = triseme_formats::read_npy_landmarks(&dir.path().join("x.npy")).unwrap();
    assert_eq!((npy.frames(), npy.points()), (75, 468));
    assert_eq!(std::fs::read_dir(dir.path().join("frames")).unwrap().count(), 75);
    let o = triseme(&[
        "synth",
        model(),
        "--alignment",
        "fixtures/grid-s1/utterances/pbac3a.TextGrid",
        "-o",
        "x.mp4",
    ]);
    assert!(!o.status.success() && stderr(&o).contains("unknown output format"), "{}", stderr(&o));
    let o = triseme(&["synth", model(), "--alignment", "x.TextGrid", "--rule", "fancy", "-o", "x.npy"]);
    assert!(!o.status.success() && stderr(&o).contains("unknown rule"), "{}", stderr(&o));
    let json = dir.path().join("eval.json");
    let o = triseme(&[
        "eval",
        model(),
        "--corpus",
        "fixtures/grid-s1",
        "--rules",
        "quartet,exact",
        "--json",
        json.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(stdout.contains("keyframes") && stdout.contains("mean-face"), "{stdout}");
    assert!(stderr(&o).contains("not held-out"), "warns that the corpus was in the model");
    let report: serde_json::Value = serde_json::from_slice(&std::fs::read(&json).unwrap()).unwrap();
    assert_eq!(report["utterances"].as_array().unwrap().len(), 42);
}

/// Alignments of other tools (issue 13): several speakers need `--speaker`, the note says how
/// the file was read, and a wrong `--labels` names the right one.
#[test]
fn synth_reads_other_tools_alignments_with_tier_and_label_choices() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("o.csv");
    let out_s = out.to_str().unwrap();
    let fave = "fixtures/interop/fave-test.TextGrid";
    let o = triseme(&["synth", model(), "--alignment", fave, "-o", out_s]);
    assert!(!o.status.success());
    assert!(
        stderr(&o).contains("several phone tiers") && stderr(&o).contains("--speaker NAME"),
        "{}",
        stderr(&o)
    );
    assert!(!out.exists());
    let o = triseme(&["synth", model(), "--alignment", fave, "--speaker", "Gary Salvi", "-o", out_s]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stderr(&o).contains("tier \"Gary Salvi - phone\", labels arpabet (detected)"), "{}", stderr(&o));
    assert!(out.is_file());
    let o = triseme(&[
        "synth",
        model(),
        "--alignment",
        "fixtures/interop/sppas-bobby.TextGrid",
        "--labels",
        "ipa",
        "-o",
        dir.path().join("p.csv").to_str().unwrap(),
    ]);
    assert!(!o.status.success());
    assert!(stderr(&o).contains("read the file with --labels sampa"), "{}", stderr(&o));
}

/// `synth --set`, `eval --variant` and `table1`'s stability marks (the synthesis-quality issue:
/// every tuned number is a setting a command can change).
#[test]
fn settings_change_the_output_variants_are_scored_and_table1_marks_unstable_quartets() {
    let dir = tempfile::tempdir().unwrap();
    let run = |name: &str, set: &str| {
        let out = dir.path().join(name);
        let o = triseme(&[
            "synth",
            model(),
            "--alignment",
            "fixtures/grid-s1/utterances/pbac3a.TextGrid",
            "-o",
            out.to_str().unwrap(),
            "--set",
            set,
        ]);
        assert!(o.status.success(), "{set}: {}", stderr(&o));
        std::fs::read(out).unwrap()
    };
    let default = run("default.npy", "");
    assert_eq!(
        run("same.npy", "average=16,blend=0.3,gain=1.12,detail=0.25,closure=0.7,cutoff=10,same-quartet=0.6"),
        default,
        "the defaults spelt out"
    );
    assert_ne!(run("gain.npy", "gain=1.3"), default);
    assert_ne!(run("sq.npy", "same-quartet=0.1"), default);
    let o = triseme(&["synth", model(), "--alignment", "x.TextGrid", "-o", "x.npy", "--set", "gian=1"]);
    assert!(!o.status.success() && stderr(&o).contains("unknown setting \"gian\""), "{}", stderr(&o));
    let o = triseme(&[
        "synth",
        model(),
        "--alignment",
        "fixtures/grid-s1/utterances/pbac3a.TextGrid",
        "-o",
        dir.path().join("p.npy").to_str().unwrap(),
        "--synthesis",
        "paper",
        "--set",
        "blend=0.5",
    ]);
    assert!(!o.status.success() && stderr(&o).contains("hybrid"), "{}", stderr(&o));
    let json = dir.path().join("v.json");
    let o = triseme(&[
        "-q",
        "eval",
        model(),
        "--corpus",
        "fixtures/grid-s1",
        "--rules",
        "quartet",
        "--synthesis",
        "hybrid",
        "--bootstrap",
        "0",
        "--variant",
        "gain=1.2",
        "--variant",
        "average=16,blend=0.3,gain=1.12,detail=0.25,closure=0.7,cutoff=10,same-quartet=0.6",
        "--json",
        json.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let report: serde_json::Value = serde_json::from_slice(&std::fs::read(&json).unwrap()).unwrap();
    let lve = |m: &str| report["pooled"][m]["lve"].as_f64().unwrap_or_else(|| panic!("{m} missing"));
    assert_eq!(
        lve("hybrid[average=16,blend=0.3,gain=1.12,detail=0.25,closure=0.7,cutoff=10,same-quartet=0.6]"),
        lve("quartet")
    );
    assert_ne!(lve("hybrid[gain=1.2]"), lve("quartet"));
    let o = triseme(&["table1", model()]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(text.contains("bootstrap resamples") && text.contains('?'), "{text}");
    let o = triseme(&["table1", model(), "--stability", "--resamples", "50"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(text.starts_with("phoneme  quartet") && text.contains("of 50 bootstrap"), "{text}");
}
