//! The bad-input table (`docs/bad-input.md`): every class of bad input reaches the user as an
//! error with this exact message (paths shown as `<dir>`), never a panic; failed writes leave no
//! output file; decoding a bundle bounds its memory.
//!
//! Each `(row, message)` pair of [`EXPECTED`] is asserted by the test named in the doc's table,
//! and `the_doc_table_quotes_every_message` keeps the doc and these messages identical.

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::path::Path;
use std::sync::OnceLock;

use triseme::bundle::{BundleError, FORMAT_VERSION, HEADER_LEN, MAGIC, MAX_PAYLOAD};
use triseme::synth::{SynthOptions, Synthesizer};
use triseme::{BuildConfig, Model, Progress, QuartetSource, Quiet, RuleKind};
use triseme_core::{Alignment, PhoneSegment, Phoneme};

/// `(row, message)`: the message a user sees for each row of the table.
pub const EXPECTED: &[(&str, &str)] = &[
    // File level, through the path `triseme synth --alignment` and the corpus loader read.
    ("textgrid-number", "<dir>/a.TextGrid:13: expected \"xmax = <number>\", found \"xmax = abc\""),
    ("textgrid-eof", "<dir>/a.TextGrid:15: unexpected end of file, expected \"xmin = <number>\""),
    (
        "textgrid-overlap",
        "<dir>/a.TextGrid:20: tier \"phones\" interval 2 starts at 0.2, before the previous one ends at 0.3 (overlapping or unsorted)",
    ),
    (
        "textgrid-phoneme",
        "<dir>/a.TextGrid:22: tier \"phones\" interval 2 (0.300-1.000 s): label \"QQ\" is not a phoneme of the arpabet (detected) label set (closest: Q, AA, AE, AH); no label set maps every label of tier \"phones\" (2 labels; mapped by arpabet 1, ipa 1, sampa 1): relabel the file (the labels read are listed in docs/formats.md), or force a set with --labels arpabet|ipa|sampa",
    ),
    (
        "textgrid-tier",
        "<dir>/a.TextGrid: no phone tier found; tiers: \"words\"; choose the phone tier with --tier NAME or --speaker NAME (in a build config: phone_tier = \"NAME\")",
    ),
    ("textgrid-utf8", "<dir>/a.TextGrid:1: invalid UTF-8 at byte 3: invalid sequence FF"),
    (
        "htk-number",
        "<dir>/a.lab:2: expected an end time (a non-negative integer in 100 ns units), found \"x\"",
    ),
    (
        "htk-overlap",
        "<dir>/a.lab:2: label 2 (0.400-0.900 s) starts at 0.4, before the previous one ends at 0.5 (overlapping or unsorted)",
    ),
    ("timit-number", "<dir>/a.phn:1: expected an integer end sample time, found \"1.5\""),
    ("json-syntax", "<dir>/a.json:1: column 11: expected `:`"),
    ("json-tag", "<dir>/a.json: \"format\" is \"praat\", expected \"triseme-alignment\""),
    ("json-version", "<dir>/a.json: unsupported version 2 (supported: 1)"),
    (
        "json-unknown-key",
        "<dir>/a.json:1: column 82: phones[0]: unknown field `phoneme`, expected `phone`, `start` or `end`",
    ),
    (
        "json-gap",
        "<dir>/a.json:1: column 138: phones[1] starts at 0.6, leaving a gap after the previous phone ends at 0.5 (write the pause as a \"sil\" phone)",
    ),
    (
        "alignment-extension",
        "<dir>/a.txt: cannot tell the alignment format from the content (first line \"hello\"): it is not a Praat TextGrid, an HTK/HTS label file (\"start end label\"), an HTK master label file (#!MLF!#), an xlabel file (header ending in \"#\"), a TIMIT .phn, JSON (triseme, Gentle, MFA, TTS timings) or CSV (MFA, TTS timings); see docs/formats.md",
    ),
    ("npy-magic", "<dir>/a.npy: not an NPY file: bad magic \"PK\\x03\\x04 n\""),
    ("npy-truncated", "<dir>/a.npy: NPY data has 100 bytes, shape [2, 468, 3] needs 5616 (truncated)"),
    (
        "npy-dtype",
        "<dir>/a.npy: unsupported NPY dtype \"<i4\": only float16, float32 and float64 (<f2, <f4, <f8) are read",
    ),
    (
        "npy-fortran",
        "<dir>/a.npy: Fortran-order NPY arrays are not supported (fortran_order is True); save a C-order array",
    ),
    ("npy-rank", "<dir>/a.npy: shape [10, 3]: expected (frames, points, 3) landmarks"),
    (
        "npy-huge-shape",
        "<dir>/a.npy: NPY data has 16 bytes, shape [1099511627776, 468, 3] needs 3087428650795008 (truncated)",
    ),
    (
        "obj-index",
        "<dir>/face_topology.obj:4: face index 9 is invalid: out of range, 3 vertices defined so far",
    ),
    ("obj-small-face", "<dir>/face_topology.obj:4: face has 2 vertices, at least 3 are required"),
    // Corpus level (`triseme build`).
    (
        "corpus-empty",
        "<dir>: no utterances found (expected <utt>.npy files or <utt>/ folders of OBJ frames in <dir>/utterances or <dir>)",
    ),
    ("corpus-missing-dir", "<dir>/nowhere: No such file or directory (os error 2)"),
    (
        "corpus-missing-alignment",
        "<dir>/utterances/bbal7s.npy: no alignment found beside it (looked for .TextGrid, .textgrid, .lab, .phn, .json)",
    ),
    (
        "corpus-point-count",
        "<dir>/utterances/bbbf7s.npy: 400 landmarks per frame, but <dir>/utterances/bbal7s.npy has 468",
    ),
    ("corpus-no-frames", "<dir>/utterances/bbal7s.npy: no frames"),
    (
        "corpus-all-nan",
        "<dir>/utterances/bbal7s.npy: every one of its 75 frames is missing (NaN); remove the utterance or track the face again",
    ),
    (
        "corpus-too-long",
        "<dir>/utterances/bbal7s.TextGrid: the alignment ends at 3.000 s, but <dir>/utterances/bbal7s.npy has 60 frames at 25 fps (2.400 s); is corpus.fps right?",
    ),
    (
        "corpus-fps",
        "<dir>/utterances/bbal7s.TextGrid: the alignment ends at 3.000 s, but <dir>/utterances/bbal7s.npy has 75 frames at 50 fps (1.500 s); is corpus.fps right?",
    ),
    ("corpus-unknown-utterance", "<dir>: no utterance named \"zzzz9z\""),
    (
        "corpus-too-small",
        "viseme model: 49 embedded points are too few to find the star's branches (need at least 80)",
    ),
    ("corpus-topology", "<dir>/face_topology.obj: 3 vertices, but the landmarks have 468 points"),
    (
        "config-unknown-key",
        "triseme.toml: TOML parse error at line 2, column 1 … unknown field `component`, expected one of `components`, `subsample`, `lip_components`",
    ),
    ("config-invalid", "<config>: pca.components = 0: must be at least 1"),
    ("config-expression", "expression \"smile\": the corpus has no utterance \"nobody\""),
    (
        "phoneme-never-seen",
        "no viseme samples of AX, AXR, ER, IX, OY, UH, DX, NG, SH, Y, ZH: using the paper's Table 1 quartets for them",
    ),
    // Model level (`triseme synth`, `eval`, `table1` loading a bundle).
    ("bundle-missing", "<dir>/none.tsm: No such file or directory (os error 2)"),
    ("bundle-short", "<dir>/m.tsm: not a triseme model: 10 bytes is shorter than the 56-byte header"),
    (
        "bundle-foreign",
        "<dir>/m.tsm: not a triseme model (magic number [47, 49, 46, 38, 39, 61, 20, 74], expected [54, 52, 49, 53, 45, 4d, 45, 1a])",
    ),
    (
        "bundle-version",
        "<dir>/m.tsm: model format version 4, this build reads versions 2 and 3; rebuild the model with `triseme build`",
    ),
    (
        "bundle-truncated",
        "<dir>/m.tsm: header says the payload has <n> bytes but the file holds <n − 1000> (truncated or corrupted)",
    ),
    ("bundle-corrupted", "<dir>/m.tsm: checksum mismatch (the file is corrupted)"),
    (
        "bundle-huge-length",
        "<dir>/m.tsm: payload of 18446744073709551615 bytes exceeds the 1073741824-byte limit",
    ),
    (
        "bundle-huge-vec",
        "<dir>/m.tsm: model payload does not decode: the payload ends before the model does (crafted or damaged); a model written by another version of triseme must be rebuilt with `triseme build`",
    ),
    (
        "bundle-huge-string",
        "<dir>/m.tsm: model payload does not decode: a length in the payload claims more than the 16777216-byte decoding limit; a model written by another version of triseme must be rebuilt with `triseme build`",
    ),
    (
        "bundle-trailing",
        "<dir>/m.tsm: model payload does not decode: 3 trailing bytes after the model; a model written by another version of triseme must be rebuilt with `triseme build`",
    ),
    (
        "bundle-inconsistent-region",
        "<dir>/m.tsm: the model is inconsistent: the lip region holds landmark 9999, the model has 468; rebuild it with `triseme build`",
    ),
    (
        "bundle-inconsistent-mean",
        "<dir>/m.tsm: the model is inconsistent: the mean face has 1403 values, 468 landmarks need 1404; rebuild it with `triseme build`",
    ),
    // Synthesis (`triseme synth` options on a valid model).
    ("synth-fps", "animation: fps = 0 is invalid: expected a finite number above 0"),
    ("synth-cutoff", "animation: cutoff_hz = 0 is invalid: expected a finite frequency above 0 Hz"),
    (
        "synth-expression",
        "animation: expression use 0: unknown expression \"smile\" (known: none, the expression library is empty)",
    ),
];

/// The expected message of `row`.
pub fn expected(row: &str) -> &'static str {
    EXPECTED.iter().find(|(r, _)| *r == row).unwrap_or_else(|| panic!("no row {row}")).1
}

/// `message` with `dir` written as `<dir>`.
fn shown(message: impl ToString, dir: &Path) -> String {
    message.to_string().replace(&dir.display().to_string(), "<dir>")
}

#[track_caller]
fn check(row: &str, message: impl ToString, dir: &Path) {
    assert_eq!(shown(message, dir), expected(row), "row {row}");
}

fn fixture_names() -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(crate::fixture_corpus().join("utterances"))
        .unwrap()
        .filter_map(|e| {
            let p = e.unwrap().path();
            (p.extension()? == "npy").then(|| p.file_stem().unwrap().to_string_lossy().into_owned())
        })
        .collect();
    names.sort();
    names
}

/// A temporary corpus holding copies of the first `n` fixture utterances (and the topology).
fn corpus_with(n: usize) -> tempfile::TempDir {
    let dir = tempfile::tempdir().unwrap();
    let src = crate::fixture_corpus();
    std::fs::create_dir(dir.path().join("utterances")).unwrap();
    for name in fixture_names().into_iter().take(n) {
        for ext in ["npy", "TextGrid"] {
            let file = format!("utterances/{name}.{ext}");
            std::fs::copy(src.join(&file), dir.path().join(&file)).unwrap();
        }
    }
    std::fs::copy(src.join("face_topology.obj"), dir.path().join("face_topology.obj")).unwrap();
    dir
}

fn load_err(dir: &Path, config: &BuildConfig) -> String {
    triseme::corpus::load(dir, &config.corpus, &|| {}).unwrap_err().to_string()
}

/// Writes `(T, P, 3)` float16 landmarks.
fn write_landmarks(path: &Path, frames: usize, points: usize, value: f32) {
    let data = vec![half::f16::from_f32(value); frames * points * 3];
    triseme_formats::write_npy_f16(path, &[frames, points, 3], &data).unwrap();
}

const GRID: &str = "File type = \"ooTextFile\"\nObject class = \"TextGrid\"\n\nxmin = 0\nxmax = 1\ntiers? <exists>\nsize = 1\nitem []:\n    item [1]:\n        class = \"IntervalTier\"\n        name = \"phones\"\n        xmin = 0\n        xmax = 1\n        intervals: size = 2\n        intervals [1]:\n            xmin = 0\n            xmax = 0.3\n            text = \"sil\"\n        intervals [2]:\n            xmin = 0.3\n            xmax = 1\n            text = \"AH\"\n";

fn read_alignment_err(dir: &Path, name: &str, bytes: &[u8]) -> String {
    let path = dir.join(name);
    std::fs::write(&path, bytes).unwrap();
    shown(triseme::corpus::read_alignment(&path, "phones").unwrap_err(), dir)
}

#[test]
fn alignment_files() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    let cases: Vec<(&str, &str, Vec<u8>)> = vec![
        ("textgrid-number", "a.TextGrid", GRID.replacen("xmax = 1\n", "xmax = abc\n", 2).replacen("xmax = abc\n", "xmax = 1\n", 1).into()),
        ("textgrid-eof", "a.TextGrid", GRID.split_inclusive('\n').take(15).collect::<String>().into()),
        ("textgrid-overlap", "a.TextGrid", GRID.replace("            xmin = 0.3\n", "            xmin = 0.2\n").into()),
        ("textgrid-phoneme", "a.TextGrid", GRID.replace("\"AH\"", "\"QQ\"").into()),
        ("textgrid-tier", "a.TextGrid", GRID.replace("\"phones\"", "\"words\"").into()),
        ("textgrid-utf8", "a.TextGrid", b"Fil\xffe".to_vec()),
        ("htk-number", "a.lab", b"0 5000000 sil\n5000000 x AH\n".to_vec()),
        ("htk-overlap", "a.lab", b"0 5000000 sil\n4000000 9000000 AH\n".to_vec()),
        ("timit-number", "a.phn", b"0 1.5 h#\n".to_vec()),
        ("json-syntax", "a.json", b"{\"format\" \"triseme-alignment\"}".to_vec()),
        ("json-tag", "a.json", br#"{"format": "praat", "version": 1, "phones": []}"#.to_vec()),
        ("json-version", "a.json", br#"{"format": "triseme-alignment", "version": 2, "phones": []}"#.to_vec()),
        (
            "json-unknown-key",
            "a.json",
            br#"{"format": "triseme-alignment", "version": 1, "phones": [{"phone": "AH", "phoneme": "AH", "start": 0, "end": 1}]}"#
                .to_vec(),
        ),
        (
            "json-gap",
            "a.json",
            br#"{"format": "triseme-alignment", "version": 1, "phones": [{"phone": "sil", "start": 0, "end": 0.5}, {"phone": "AH", "start": 0.6, "end": 1}]}"#
                .to_vec(),
        ),
        ("alignment-extension", "a.txt", b"hello\n".to_vec()),
    ];
    let mut wrong = Vec::new();
    for (row, name, bytes) in cases {
        let got = read_alignment_err(d, name, &bytes);
        if got != expected(row) {
            wrong.push(format!("{row}: {got}"));
        }
    }
    assert!(wrong.is_empty(), "messages differ:\n{}", wrong.join("\n"));
}

fn npy(descr: &str, fortran: bool, shape: &str, data: &[u8]) -> Vec<u8> {
    let mut header = format!(
        "{{'descr': '{descr}', 'fortran_order': {}, 'shape': {shape}, }}",
        if fortran { "True" } else { "False" }
    );
    while (10 + header.len() + 1) % 64 != 0 {
        header.push(' ');
    }
    header.push('\n');
    let mut out = b"\x93NUMPY\x01\x00".to_vec();
    out.extend_from_slice(&(header.len() as u16).to_le_bytes());
    out.extend_from_slice(header.as_bytes());
    out.extend_from_slice(data);
    out
}

#[test]
fn landmark_files() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    let cases: Vec<(&str, Vec<u8>)> = vec![
        ("npy-magic", b"PK\x03\x04 not numpy at all, a zip".to_vec()),
        ("npy-truncated", npy("<f2", false, "(2, 468, 3)", &[0; 100])),
        ("npy-dtype", npy("<i4", false, "(1, 1, 3)", &[0; 12])),
        ("npy-fortran", npy("<f4", true, "(1, 1, 3)", &[0; 12])),
        ("npy-rank", npy("<f4", false, "(10, 3)", &[0; 120])),
        ("npy-huge-shape", npy("<f2", false, "(1099511627776, 468, 3)", &[0; 16])),
    ];
    let mut wrong = Vec::new();
    for (row, bytes) in cases {
        let path = d.join("a.npy");
        std::fs::write(&path, bytes).unwrap();
        let got = shown(triseme_formats::read_npy_landmarks(&path).unwrap_err(), d);
        if got != expected(row) {
            wrong.push(format!("{row}: {got}"));
        }
    }
    assert!(wrong.is_empty(), "messages differ:\n{}", wrong.join("\n"));
}

/// A corpus whose topology file is broken fails the build at the topology's line.
#[test]
fn topology_files() {
    for (row, text) in [
        ("obj-index", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n"),
        ("obj-small-face", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2\n"),
    ] {
        let tmp = tempfile::tempdir().unwrap();
        let path = tmp.path().join("face_topology.obj");
        std::fs::write(&path, text).unwrap();
        check(row, triseme_formats::read_obj(&path).unwrap_err(), tmp.path());
    }
}

#[test]
fn corpus_directories() {
    let config = BuildConfig::default();
    let empty = tempfile::tempdir().unwrap();
    check("corpus-empty", load_err(empty.path(), &config), empty.path());
    check("corpus-missing-dir", load_err(&empty.path().join("nowhere"), &config), empty.path());

    let c = corpus_with(2);
    let d = c.path();
    std::fs::remove_file(d.join("utterances/bbal7s.TextGrid")).unwrap();
    check("corpus-missing-alignment", load_err(d, &config), d);

    let c = corpus_with(2);
    let d = c.path();
    write_landmarks(&d.join("utterances/bbbf7s.npy"), 75, 400, 0.5);
    check("corpus-point-count", load_err(d, &config), d);

    let c = corpus_with(2);
    let d = c.path();
    write_landmarks(&d.join("utterances/bbal7s.npy"), 0, 468, 0.5);
    check("corpus-no-frames", load_err(d, &config), d);

    let c = corpus_with(2);
    let d = c.path();
    write_landmarks(&d.join("utterances/bbal7s.npy"), 75, 468, f32::NAN);
    check("corpus-all-nan", load_err(d, &config), d);

    // Motion shorter than its alignment (60 of the 75 frames kept).
    let c = corpus_with(2);
    let d = c.path();
    let seq = triseme_formats::read_npy_landmarks(&d.join("utterances/bbal7s.npy")).unwrap();
    let cut: Vec<half::f16> =
        seq.as_slice()[..60 * 468 * 3].iter().map(|&v| half::f16::from_f32(v)).collect();
    triseme_formats::write_npy_f16(&d.join("utterances/bbal7s.npy"), &[60, 468, 3], &cut).unwrap();
    check("corpus-too-long", load_err(d, &config), d);

    // The wrong frame rate in the configuration shows as alignments longer than the motion.
    let c = corpus_with(2);
    let d = c.path();
    let mut fast = BuildConfig::default();
    fast.corpus.fps = 50.0;
    check("corpus-fps", load_err(d, &fast), d);

    let c = corpus_with(2);
    let d = c.path();
    let corpus = triseme::corpus::load(d, &config.corpus, &|| {}).unwrap();
    check("corpus-unknown-utterance", corpus.split(&["zzzz9z".to_owned()]).unwrap_err(), d);
}

#[test]
fn corpora_the_build_cannot_use() {
    let config = BuildConfig::default();
    // Too small: one utterance.
    let c = corpus_with(1);
    let d = c.path();
    let corpus = triseme::corpus::load(d, &config.corpus, &|| {}).unwrap();
    check("corpus-too-small", triseme::build(&corpus, &config, &Quiet).unwrap_err(), d);

    // A topology with another vertex count than the landmarks.
    let c = corpus_with(3);
    let d = c.path();
    std::fs::write(d.join("face_topology.obj"), "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n").unwrap();
    let corpus = triseme::corpus::load(d, &config.corpus, &|| {}).unwrap();
    check("corpus-topology", triseme::build(&corpus, &config, &Quiet).unwrap_err(), d);

    // An expression mark naming an utterance the corpus lacks.
    let mut marked = BuildConfig::default();
    marked.expression.push(triseme::config::ExpressionMark {
        name: "smile".into(),
        utterance: "nobody".into(),
        start: 0.0,
        end: 1.0,
    });
    check("config-expression", triseme::build(&corpus, &marked, &Quiet).unwrap_err(), d);

    let mut zero = BuildConfig::default();
    zero.pca.components = 0;
    check("config-invalid", triseme::build(&corpus, &zero, &Quiet).unwrap_err(), d);
    // The TOML parser's message spans lines (it quotes the line with a caret): first and last.
    let err = BuildConfig::parse("[pca]\ncomponent = 50\n", "triseme.toml").unwrap_err().to_string();
    let lines: Vec<&str> = err.lines().collect();
    check("config-unknown-key", format!("{} … {}", lines[0], lines[lines.len() - 1]), d);
}

#[test]
fn the_target_patience_is_written_even_at_its_default() {
    // Its default changed (2 → 1), so a configuration text must say which one a model used.
    let text = BuildConfig::default().to_toml();
    assert!(text.contains("patience = 1"), "{text}");
    let two = BuildConfig::parse("[target]\npatience = 2\n", "p.toml").unwrap();
    assert!(two.to_toml().contains("patience = 2"), "{}", two.to_toml());
    assert_eq!(BuildConfig::parse(&two.to_toml(), "round trip").unwrap().target.patience, 2);
}

#[test]
fn further_target_windows_are_checked_and_kept_in_the_config_text() {
    let mixed = BuildConfig::parse("[target]\nextra_input_frames = [15, 31]\n", "mixed.toml").unwrap();
    assert_eq!(mixed.target.extra_input_frames, vec![15, 31]);
    mixed.validate("mixed.toml").unwrap();
    assert!(mixed.to_toml().contains("extra_input_frames = [15, 31]"), "{}", mixed.to_toml());
    // Empty is left out of the text (a one-window model's bundle keeps the bytes it had).
    let mut one = BuildConfig::default();
    one.target.extra_input_frames.clear();
    assert!(!one.to_toml().contains("extra_input_frames"), "{}", one.to_toml());
    for (text, bad) in [("[14]", "14"), ("[0]", "0"), ("[15, 103]", "103")] {
        let e = BuildConfig::parse(&format!("[target]\nextra_input_frames = {text}\n"), "w.toml")
            .unwrap_err()
            .to_string();
        assert!(e.contains("target.extra_input_frames") && e.contains(bad) && e.contains("odd"), "{e}");
    }
    let e = BuildConfig::parse("[target]\nextra_input_frames = [1, 3, 5, 7, 9]\n", "w.toml")
        .unwrap_err()
        .to_string();
    assert!(e.contains("at most 4"), "{e}");
}

/// Records the build's notes.
#[derive(Default)]
struct Notes(std::sync::Mutex<Vec<String>>);

impl Progress for Notes {
    fn stage(&self, _: &str, _: Option<u64>) {}
    fn advance(&self, _: u64) {}
    fn note(&self, message: &str) {
        self.0.lock().unwrap().push(message.to_owned());
    }
}

struct Fixture {
    model: Model,
    bytes: Vec<u8>,
    notes: Vec<String>,
}

fn fixture() -> &'static Fixture {
    static F: OnceLock<Fixture> = OnceLock::new();
    F.get_or_init(|| {
        let config = BuildConfig::default();
        let corpus = triseme::corpus::load(&crate::fixture_corpus(), &config.corpus, &|| {}).unwrap();
        let notes = Notes::default();
        let (model, _) = triseme::build(&corpus, &config, &notes).unwrap();
        let bytes = model.to_bytes().unwrap();
        Fixture { model, bytes, notes: notes.0.into_inner().unwrap() }
    })
}

/// Phonemes the corpus never has are not an error: the build notes the fallback to the
/// paper's Table 1, and synthesis of a sentence full of them works.
#[test]
fn a_phoneme_never_seen_falls_back_to_the_papers_table() {
    let f = fixture();
    assert!(f.notes.iter().any(|n| n == expected("phoneme-never-seen")), "notes: {:?}", f.notes);
    for p in [Phoneme::ZH, Phoneme::OY, Phoneme::NG] {
        assert_eq!(f.model.sources[&p], QuartetSource::PaperTable1, "{p}");
    }
    let alignment = Alignment::new(
        [Phoneme::SIL, Phoneme::ZH, Phoneme::OY, Phoneme::NG, Phoneme::SH, Phoneme::SIL]
            .iter()
            .enumerate()
            .map(|(i, &phoneme)| PhoneSegment { phoneme, start: 0.1 * i as f64, end: 0.1 * (i + 1) as f64 })
            .collect(),
    )
    .unwrap();
    for rule in RuleKind::ALL {
        let out = Synthesizer::new(&f.model, rule).unwrap().synthesize(&alignment, &SynthOptions::default());
        let out = out.unwrap_or_else(|e| panic!("{rule}: {e}"));
        assert!(out.animation.frames.as_slice().iter().all(|v| v.is_finite()), "{rule}");
    }
}

fn header(declared: u64, payload: &[u8]) -> Vec<u8> {
    use sha2::Digest;
    let mut out = Vec::new();
    out.extend_from_slice(&MAGIC);
    out.extend_from_slice(&FORMAT_VERSION.to_le_bytes());
    out.extend_from_slice(&0u32.to_le_bytes());
    out.extend_from_slice(&declared.to_le_bytes());
    out.extend_from_slice(&sha2::Sha256::digest(payload));
    out.extend_from_slice(payload);
    out
}

fn load_bundle_err(dir: &Path, bytes: &[u8]) -> String {
    let path = dir.join("m.tsm");
    std::fs::write(&path, bytes).unwrap();
    shown(Model::load(&path).unwrap_err(), dir)
}

#[test]
fn model_bundles() {
    let f = fixture();
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    check("bundle-missing", Model::load(&d.join("none.tsm")).unwrap_err(), d);
    let mut cases: Vec<(&str, Vec<u8>)> = vec![
        ("bundle-short", f.bytes[..10].to_vec()),
        ("bundle-foreign", b"GIF89a this is not a model, but it is long enough for a header....".to_vec()),
        ("bundle-truncated", f.bytes[..f.bytes.len() - 1000].to_vec()),
        ("bundle-huge-length", header(u64::MAX, b"")),
    ];
    let mut v = f.bytes.clone();
    v[8..12].copy_from_slice(&(FORMAT_VERSION + 1).to_le_bytes());
    cases.push(("bundle-version", v));
    let mut flipped = f.bytes.clone();
    flipped[HEADER_LEN + 1000] ^= 0x10;
    cases.push(("bundle-corrupted", flipped));
    let mut payload = f.bytes[HEADER_LEN..].to_vec();
    payload.extend_from_slice(b"xyz");
    cases.push(("bundle-trailing", header(payload.len() as u64, &payload)));
    // The payload's length depends on where the fixture corpus lies (the bundle records the
    // corpus path as given), so the truncated row shows it as `<n>`.
    // Valid header and checksum around a model whose parts disagree (as a crafted bundle, or
    // one assembled from two models, would): refused on loading, not at the first `assert!`.
    let mut m = f.model.clone();
    m.lip_region[0] = 9999;
    cases.push(("bundle-inconsistent-region", m.to_bytes().unwrap()));
    let mut m = f.model.clone();
    m.mean_face.pop();
    cases.push(("bundle-inconsistent-mean", m.to_bytes().unwrap()));
    let n = f.bytes.len() - HEADER_LEN;
    // Valid header and checksum around a model whose parts disagree (as a crafted bundle, or
    // one assembled from two models, would): refused on loading, not at the first `assert!`.
    let mut m = f.model.clone();
    m.lip_region[0] = 9999;
    cases.push(("bundle-inconsistent-region", m.to_bytes().unwrap()));
    let mut m = f.model.clone();
    m.mean_face.pop();
    cases.push(("bundle-inconsistent-mean", m.to_bytes().unwrap()));
    let mut wrong = Vec::new();
    for (row, bytes) in cases {
        let got = load_bundle_err(d, &bytes)
            .replace(&format!("has {n} bytes"), "has <n> bytes")
            .replace(&format!("holds {} ", n - 1000), "holds <n − 1000> ");
        if got != expected(row) {
            wrong.push(format!("{row}: {got}"));
        }
    }
    assert!(wrong.is_empty(), "messages differ:\n{}", wrong.join("\n"));
}

// ------------------------------------------------------------------------------------------
// Bounded decoding: a counting allocator measures the largest single request and the peak of
// live bytes on the decoding thread.

struct Counting;

thread_local! {
    static LIVE: Cell<usize> = const { Cell::new(0) };
    static PEAK: Cell<usize> = const { Cell::new(0) };
    static LARGEST: Cell<usize> = const { Cell::new(0) };
}

fn on_alloc(size: usize) {
    let _ = LIVE.try_with(|live| {
        let now = live.get() + size;
        live.set(now);
        let _ = PEAK.try_with(|p| p.set(p.get().max(now)));
        let _ = LARGEST.try_with(|l| l.set(l.get().max(size)));
    });
}

fn on_free(size: usize) {
    let _ = LIVE.try_with(|live| live.set(live.get().saturating_sub(size)));
}

// SAFETY: every method forwards to `System` with the caller's layout and pointer unchanged;
// the bookkeeping only touches const-initialised thread-locals (no allocation, no panic).
#[allow(unsafe_code)]
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        on_alloc(layout.size());
        unsafe { System.alloc(layout) }
    }
    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        on_alloc(layout.size());
        unsafe { System.alloc_zeroed(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        on_free(layout.size());
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        on_free(layout.size());
        on_alloc(new_size);
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static ALLOCATOR: Counting = Counting;

/// Runs `f` and returns its result with (largest single allocation, peak live bytes) on this
/// thread during the call.
fn measured<T>(f: impl FnOnce() -> T) -> (T, usize, usize) {
    let base = LIVE.with(Cell::get);
    PEAK.with(|p| p.set(base));
    LARGEST.with(|l| l.set(0));
    let out = f();
    (out, LARGEST.with(Cell::get), PEAK.with(Cell::get) - base)
}

/// bincode's standard varint of a length: 251 = u16 follows, 252 = u32, 253 = u64.
fn varint(n: u64) -> Vec<u8> {
    match n {
        0..=250 => vec![n as u8],
        251..=0xFFFF => [vec![251], (n as u16).to_le_bytes().to_vec()].concat(),
        0x1_0000..=0xFFFF_FFFF => [vec![252], (n as u32).to_le_bytes().to_vec()].concat(),
        _ => [vec![253], n.to_le_bytes().to_vec()].concat(),
    }
}

#[test]
fn decoding_a_crafted_bundle_is_bounded() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    // A header claiming an exabyte payload: refused before reading anything.
    let origin = d.join("m.tsm").display().to_string();
    let (err, largest, _) = measured(|| Model::from_bytes(&header(u64::MAX, b""), &origin).unwrap_err());
    check("bundle-huge-length", err, d);
    assert!(largest < 4096, "{largest}");

    // A valid header and checksum around a payload whose first Vec<String> (after two short
    // strings) claims 2^40 elements: refused by bincode's limit, nothing allocated for it.
    let mut payload = [varint(1), b"a".to_vec(), varint(1), b"b".to_vec(), varint(1 << 40)].concat();
    payload.extend_from_slice(&[0; 8]);
    let (err, largest, peak) =
        measured(|| Model::from_bytes(&header(payload.len() as u64, &payload), &origin));
    let err = err.unwrap_err();
    assert!(matches!(&err, triseme::Error::Bundle(BundleError::Decode { .. })), "{err}");
    check("bundle-huge-vec", shown(err, d), d);
    assert!(largest < 2 << 20 && peak < 2 << 20, "largest allocation {largest} B, peak {peak} B");

    // A first String claiming just under the 1 GiB maximum: bincode would allocate a String's
    // claimed length before reading it, but a small file decodes under the 16 MiB limit
    // (`bundle::decode_limit`), so the claim is refused before any allocation.
    let claim = MAX_PAYLOAD - 64;
    let payload = [varint(claim), b"abc".to_vec()].concat();
    let (err, largest, _) = measured(|| Model::from_bytes(&header(payload.len() as u64, &payload), &origin));
    check("bundle-huge-string", shown(err.unwrap_err(), d), d);
    assert!(largest < 2 << 20, "largest allocation {largest} B");
    // A claim under the small limit is allocated (bincode's `vec![0; len]`), but at most 16 MiB.
    let payload = [varint((16 << 20) - 64), b"abc".to_vec()].concat();
    let (err, largest, _) = measured(|| Model::from_bytes(&header(payload.len() as u64, &payload), &origin));
    assert!(err.is_err());
    assert!(largest as u64 <= triseme::bundle::decode_limit(payload.len()), "largest allocation {largest} B");
    assert_eq!(triseme::bundle::decode_limit(payload.len()), 16 << 20);
    assert_eq!(triseme::bundle::decode_limit(2 << 20), 256 << 20);
    assert_eq!(triseme::bundle::decode_limit(100 << 20), MAX_PAYLOAD);
    println!(
        "a {}-byte bundle claiming 16 MiB − 64 made the decoder request {largest} bytes at once",
        HEADER_LEN + payload.len()
    );
}

// ------------------------------------------------------------------------------------------
// Synthesis options.

fn short_alignment() -> Alignment {
    Alignment::new(vec![
        PhoneSegment { phoneme: Phoneme::SIL, start: 0.0, end: 0.3 },
        PhoneSegment { phoneme: Phoneme::B, start: 0.3, end: 0.4 },
        PhoneSegment { phoneme: Phoneme::IH, start: 0.4, end: 0.55 },
        PhoneSegment { phoneme: Phoneme::N, start: 0.55, end: 0.7 },
        PhoneSegment { phoneme: Phoneme::SIL, start: 0.7, end: 1.0 },
    ])
    .unwrap()
}

#[test]
fn synthesis_options() {
    let f = fixture();
    let synth = Synthesizer::new(&f.model, RuleKind::Quartet).unwrap();
    let a = short_alignment();
    let run = |options: SynthOptions| synth.synthesize(&a, &options).map(|s| s.animation);
    let d = Path::new("/<no dir>");
    check("synth-fps", run(SynthOptions { fps: 0.0, ..SynthOptions::default() }).unwrap_err(), d);
    for fps in [-25.0, f64::NAN, f64::INFINITY] {
        let err = run(SynthOptions { fps, ..SynthOptions::default() }).unwrap_err().to_string();
        assert_eq!(err, expected("synth-fps").replace("= 0 ", &format!("= {fps} ")));
    }
    check(
        "synth-cutoff",
        run(SynthOptions { cutoff_hz: Some(0.0), ..SynthOptions::default() }).unwrap_err(),
        d,
    );
    for cutoff in [-1.0, f64::NAN, f64::INFINITY] {
        let err =
            run(SynthOptions { cutoff_hz: Some(cutoff), ..SynthOptions::default() }).unwrap_err().to_string();
        assert_eq!(err, expected("synth-cutoff").replace("= 0 ", &format!("= {cutoff} ")));
    }
    let smile =
        triseme_animation::ExpressionUse { name: "smile".into(), intensity: 1.0, start: 0.2, end: 0.8 };
    let err = run(SynthOptions { expressions: vec![smile], ..SynthOptions::default() }).unwrap_err();
    check("synth-expression", err, d);
    // Fuzzing found this one (fuzz/artifacts/synth/oom-67a3…): a valid but absurd cut-off ran
    // out of memory in the low-pass filter's padding; now it is bounded and finite.
    let out =
        run(SynthOptions { cutoff_hz: Some(6.071728731574685e-39), average: 1, ..SynthOptions::default() })
            .unwrap();
    assert!(out.frames.as_slice().iter().all(|v| v.is_finite()));
}

// ------------------------------------------------------------------------------------------
// Failed writes leave no output.

fn entries(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

/// The bundle and every export go through a temporary file and a rename: when the rename fails
/// (the target is a directory) or the directory is missing, nothing is left beside the target,
/// and an existing output is untouched by a failed export.
#[test]
fn failed_writes_leave_no_partial_output() {
    let f = fixture();
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    // The complete temporary bundle is written, then the rename onto a directory fails.
    std::fs::create_dir(d.join("m.tsm")).unwrap();
    assert!(f.model.save(&d.join("m.tsm")).is_err());
    assert_eq!(entries(d), ["m.tsm"], "no temporary file is left");
    assert!(std::fs::read_dir(d.join("m.tsm")).unwrap().next().is_none(), "the directory is untouched");
    // A directory that disappears before the write.
    let gone = d.join("gone");
    std::fs::create_dir(&gone).unwrap();
    std::fs::remove_dir(&gone).unwrap();
    assert!(f.model.save(&gone.join("m.tsm")).is_err());
    assert!(!gone.exists());

    // Exports: a good .npy, then failing writes of .npy / .glb / .csv with the same stem.
    let anim = Synthesizer::new(&f.model, RuleKind::Quartet)
        .unwrap()
        .synthesize(&short_alignment(), &SynthOptions::default())
        .unwrap()
        .animation;
    let out = d.join("out.npy");
    triseme::export::write(&f.model, &anim, &out).unwrap();
    let good = std::fs::read(&out).unwrap();
    let mut bad = anim.clone();
    bad.frames = triseme_core::LandmarkSeq::new(1, 2, vec![0.0; 6]).unwrap();
    assert!(triseme::export::write(&f.model, &bad, &out).is_err(), "wrong point count");
    assert_eq!(std::fs::read(&out).unwrap(), good, "the previous output is untouched");
    for ext in ["npy", "glb", "csv"] {
        assert!(triseme::export::write(&f.model, &anim, &gone.join(format!("x.{ext}"))).is_err());
    }
    let err = triseme::export::write(&f.model, &anim, &d.join("out.xyz")).unwrap_err();
    assert!(err.to_string().contains("unknown output format"), "{err}");
    assert_eq!(entries(d), ["m.tsm", "out.npy"]);
}

/// Keeps `docs/bad-input.md` and [`EXPECTED`] in step: every message is quoted in the doc.
#[test]
fn the_doc_table_quotes_every_message() {
    let doc = std::fs::read_to_string(crate::root().join("docs/bad-input.md")).unwrap().replace("\\|", "|");
    let missing: Vec<&str> = EXPECTED.iter().filter(|(_, m)| !doc.contains(m)).map(|(r, _)| *r).collect();
    assert!(missing.is_empty(), "rows missing from docs/bad-input.md: {missing:?}");
}

#[test]
fn the_documented_configuration_is_the_default_and_the_target_schedule_keys_are_checked() {
    // docs/config.md's example lists every key with its default: parsed (without the repeatable
    // [[expression]] example), it is the default configuration.
    let doc = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../../docs/config.md")).unwrap();
    let block = doc.split("```toml\n").nth(1).and_then(|b| b.split("```").next()).expect("a toml block");
    let block = block.split("[[expression]]").next().unwrap();
    let parsed = BuildConfig::parse(block, "docs/config.md").unwrap();
    assert_eq!(parsed, BuildConfig::default(), "docs/config.md's values differ from the code's defaults");
    for (key, value, expected) in [
        ("learning_rate", "0.0", "(0, 1]"),
        ("patience", "0", "1..=1000"),
        ("batch", "0", "1..=65536"),
        ("decay", "1.5", "(0, 1]"),
    ] {
        let e =
            BuildConfig::parse(&format!("[target]\n{key} = {value}\n"), "t.toml").unwrap_err().to_string();
        assert!(e.contains(&format!("target.{key}")) && e.contains(expected), "{e}");
    }
}
