//! Issue 14 rows of docs/bad-input.md at the library level: a corpus directory names every
//! entry it does not load, Inf landmarks are called Inf, implausible frames are dropped and
//! reported at registration, configurations are checked against the corpus and the model,
//! a bundle's reserved header bytes are checked, devices are not read.

use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use triseme::{BuildConfig, Model, Progress};

/// `(row, message)`, paths shown as `<dir>`.
pub const EXPECTED: &[(&str, &str)] = &[
    (
        "corpus-inf",
        "<dir>/utterances/bbal7s.npy: every one of its 75 frames has a missing or non-finite coordinate (75 with ±Inf, 0 with NaN only); remove the utterance or track the face again",
    ),
    (
        "corpus-broken-link",
        "<dir>/utterances/zz.npy: a broken symbolic link (No such file or directory (os error 2))",
    ),
    ("corpus-looping-link", "<dir>/utterances/zy.npy: a symbolic link that loops (ELOOP)"),
    ("corpus-device", "<dir>/utterances/zx.npy: a character device, not a regular file"),
    ("corpus-empty-folder", "<dir>/utterances/notes: a folder without .obj frames, so not an utterance"),
    (
        "corpus-orphan-alignment",
        "<dir>/utterances/zw.TextGrid: an alignment with no landmarks beside it (no zw.npy or zw/ folder)",
    ),
    (
        "corpus-second-alignment",
        "<dir>/utterances/bbbf7s.lab: ignored: <dir>/utterances/bbbf7s.TextGrid is the alignment used for bbbf7s",
    ),
    (
        "corpus-outlier-frames",
        "<dir>/utterances/bbwt1a.npy: 2 implausible frame(s) dropped as missing (a landmark far outside the face, or a head pose that does not fit): frames 10, 40",
    ),
    ("npy-device", "/dev/zero: a character device, not a regular file; give the path of a file"),
    (
        "bundle-reserved",
        "<dir>/m.tsm: reserved header bytes 12..16 hold 0x00000001, expected 0 (a damaged file, or one from a newer triseme); rebuild the model with `triseme build`",
    ),
    (
        "bundle-config-region",
        "<dir>/m.tsm: the model is inconsistent: the model's configuration: regions.inner_lips = [13, 99999]: landmark 99999 does not exist: the corpus has 468 landmarks per frame (indices 0 to 467); rebuild it with `triseme build`",
    ),
    ("bundle-device", "/dev/zero: a character device, not a regular file; give the path of a model file"),
];

fn expected(row: &str) -> &'static str {
    EXPECTED.iter().find(|(r, _)| *r == row).unwrap_or_else(|| panic!("no row {row}")).1
}

fn shown(message: impl ToString, dir: &Path) -> String {
    message.to_string().replace(&dir.display().to_string(), "<dir>")
}

/// A corpus of the first `n` fixture utterances (npy + TextGrid) in a new folder.
fn corpus_with(n: usize) -> tempfile::TempDir {
    let dir = tempfile::tempdir().unwrap();
    let src = crate::fixture_corpus().join("utterances");
    std::fs::create_dir(dir.path().join("utterances")).unwrap();
    let mut names: Vec<PathBuf> = std::fs::read_dir(&src)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "npy"))
        .collect();
    names.sort();
    for p in names.into_iter().take(n) {
        for ext in ["npy", "TextGrid"] {
            let f = p.with_extension(ext);
            std::fs::copy(&f, dir.path().join("utterances").join(f.file_name().unwrap())).unwrap();
        }
    }
    dir
}

#[derive(Default)]
struct Notes(std::sync::Mutex<Vec<String>>);

impl Progress for Notes {
    fn stage(&self, _: &str, _: Option<u64>) {}
    fn advance(&self, _: u64) {}
    fn note(&self, message: &str) {
        self.0.lock().unwrap().push(message.to_owned());
    }
}

#[test]
fn every_entry_not_loaded_is_named_with_its_reason() {
    let tmp = corpus_with(3);
    let d = tmp.path();
    let u = d.join("utterances");
    std::os::unix::fs::symlink(d.join("nowhere.npy"), u.join("zz.npy")).unwrap();
    std::os::unix::fs::symlink(u.join("zy.npy"), u.join("zy.npy")).unwrap();
    std::os::unix::fs::symlink("/dev/zero", u.join("zx.npy")).unwrap();
    std::fs::create_dir(u.join("notes")).unwrap();
    std::fs::write(u.join("zw.TextGrid"), "x").unwrap();
    std::fs::write(u.join("bbbf7s.lab"), "0 1000000 sil\n").unwrap();
    // An upper-case extension is an utterance like any other.
    std::fs::rename(u.join("bbal7s.npy"), u.join("bbal7s.NPY")).unwrap();
    let corpus = triseme::corpus::load(d, &BuildConfig::default().corpus, &|| {}).unwrap();
    assert_eq!(corpus.utterances.len(), 3);
    assert!(corpus.utterances.iter().any(|x| x.name == "bbal7s"));
    let got: Vec<String> = corpus.skipped.iter().map(|s| shown(s, d)).collect();
    let want: Vec<&str> = [
        "corpus-second-alignment",
        "corpus-empty-folder",
        "corpus-orphan-alignment",
        "corpus-device",
        "corpus-looping-link",
        "corpus-broken-link",
    ]
    .iter()
    .map(|r| expected(r))
    .collect();
    assert_eq!(got, want);
}

#[test]
fn inf_landmarks_are_called_inf_and_devices_are_not_read() {
    let tmp = corpus_with(1);
    let d = tmp.path();
    let npy = d.join("utterances/bbal7s.npy");
    let data = vec![f32::INFINITY; 75 * 468 * 3];
    triseme_formats::write_npy_f32(&npy, &[75, 468, 3], &data).unwrap();
    let e = triseme::corpus::load(d, &BuildConfig::default().corpus, &|| {}).unwrap_err();
    assert_eq!(shown(e, d), expected("corpus-inf"));
    let e = triseme_formats::read_npy(Path::new("/dev/zero")).unwrap_err();
    assert_eq!(e.to_string(), expected("npy-device"));
    let e = Model::load(Path::new("/dev/zero")).unwrap_err();
    assert_eq!(e.to_string(), expected("bundle-device"));
}

/// A 1e30 landmark in one frame and a stable landmark at -1e30 in another: both frames are
/// dropped as missing, filled, reported by the build, and synthesis stays within the face.
#[test]
fn outlier_frames_are_dropped_reported_and_kept_out_of_the_model() {
    let tmp = corpus_with(42);
    let d = tmp.path();
    let npy = d.join("utterances/bbwt1a.npy");
    let mut seq = triseme_formats::read_npy_landmarks(&npy).unwrap();
    seq.frame_mut(10)[3 * 13 + 1] = 1e30;
    seq.frame_mut(40)[3 * 151] = -1e30;
    let data: Vec<f32> = seq.as_slice().to_vec();
    triseme_formats::write_npy_f32(&npy, &[seq.frames(), seq.points(), 3], &data).unwrap();
    let config = BuildConfig::default();
    let corpus = triseme::corpus::load(d, &config.corpus, &|| {}).unwrap();
    let notes = Notes::default();
    let (model, report) = triseme::build(&corpus, &config, &notes).unwrap();
    let notes = notes.0.into_inner().unwrap();
    let shown_notes: Vec<String> = notes.iter().map(|n| shown(n, d)).collect();
    assert!(shown_notes.iter().any(|n| n == expected("corpus-outlier-frames")), "{shown_notes:?}");
    assert_eq!(report.outlier_frames, [("bbwt1a".to_owned(), vec![10, 40])]);
    let largest = model.mean_face.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    assert!(largest < 1e4, "mean face coordinate {largest}");
    let synth = triseme::synth::Synthesizer::new(&model, triseme::RuleKind::Quartet).unwrap();
    let (phones, _) =
        triseme::corpus::read_alignment(&d.join("utterances/bbwt1a.TextGrid"), "phones").unwrap();
    let out = synth.synthesize(&phones, &triseme::synth::SynthOptions::default()).unwrap();
    let largest = out.animation.frames.as_slice().iter().fold(0.0f32, |m, v| m.max(v.abs()));
    assert!(largest < 1e4, "synthesised coordinate {largest}");
}

fn fixture_model() -> &'static Model {
    static M: OnceLock<Model> = OnceLock::new();
    M.get_or_init(|| {
        let config = BuildConfig::default();
        let corpus = triseme::corpus::load(&crate::fixture_corpus(), &config.corpus, &|| {}).unwrap();
        triseme::build(&corpus, &config, &triseme::Quiet).unwrap().0
    })
}

#[test]
fn bundles_check_reserved_bytes_and_the_stored_configuration() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    let path = d.join("m.tsm");
    let mut bytes = fixture_model().to_bytes().unwrap();
    bytes[12] = 1;
    std::fs::write(&path, &bytes).unwrap();
    assert_eq!(shown(Model::load(&path).unwrap_err(), d), expected("bundle-reserved"));
    let mut m = fixture_model().clone();
    let before = m.config_toml.clone();
    m.config_toml = m.config_toml.replace("inner_lips = [13, 14]", "inner_lips = [13, 99999]");
    assert_ne!(m.config_toml, before, "the stored configuration has inner_lips = [13, 14]");
    std::fs::write(&path, m.to_bytes().unwrap()).unwrap();
    assert_eq!(shown(Model::load(&path).unwrap_err(), d), expected("bundle-config-region"));
}

/// Keeps `docs/bad-input.md` and [`EXPECTED`] in step.
#[test]
fn the_doc_quotes_every_reliability_message() {
    let doc = std::fs::read_to_string(crate::root().join("docs/bad-input.md")).unwrap().replace("\\|", "|");
    let missing: Vec<&str> = EXPECTED.iter().filter(|(_, m)| !doc.contains(m)).map(|(r, _)| *r).collect();
    assert!(missing.is_empty(), "rows missing from docs/bad-input.md: {missing:?}");
}
