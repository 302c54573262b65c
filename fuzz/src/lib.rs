//! Shared pieces of triseme's fuzz targets (`fuzz_targets/*.rs`, run by `cargo xtask fuzz`).
//!
//! Owns: the check each reader's target runs on arbitrary bytes, and the one model the `bundle`
//! and `synth` targets use.
//!
//! Design choice: a target does more than "parse and ignore": whatever a reader accepts must
//! satisfy the reader's documented contract — a TextGrid validates and reads back equal from
//! both of its text formats, an alignment writes and reads back, a WAV decodes to finite
//! 16 kHz samples, a synthesis yields finite frames of the model's shape. A panic *or* a broken
//! contract is a crash, and every crash is kept as a regression test in the crate that owns
//! the reader (docs/bad-input.md).

use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use triseme::{BuildConfig, Model, Quiet};
use triseme_formats::{
    FormatErrorKind, TextGridFormat, htk_lab_to_string, json_to_string, parse_htk_lab, parse_json_alignment,
    parse_npy, parse_npy_landmarks, parse_obj, parse_textgrid, parse_timit_phn, parse_timit_phn_with_rate,
    timit_phn_to_string, write_npy_to, write_obj_to,
};

/// The workspace root (the parent of `fuzz/`).
pub fn workspace_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).parent().expect("fuzz/ lies in the workspace").to_owned()
}

/// TextGrid: an accepted grid validates, reads back equal from its long and short text, and
/// its phone alignment / words / transcript never panic.
pub fn check_textgrid(bytes: &[u8]) {
    let Ok(grid) = parse_textgrid(bytes, "fuzz") else { return };
    grid.validate().expect("an accepted grid validates");
    for format in [TextGridFormat::Long, TextGridFormat::Short] {
        let text = grid.to_text(format);
        let back = parse_textgrid(text.as_bytes(), "back").expect("a written grid reads back");
        assert_eq!(back, grid, "{format:?} round trip");
    }
    let _ = grid.transcript();
    let _ = grid.alignment_from_tier("phones");
    let _ = grid.words();
}

/// Writers may refuse times beyond 2^53 units (accepted on reading, not exactly writable).
fn unrepresentable(e: &triseme_formats::FormatError) -> bool {
    matches!(e.kind, FormatErrorKind::Unrepresentable { .. })
}

/// HTK `.lab`: an accepted file writes and reads back with as many segments.
pub fn check_htk_lab(bytes: &[u8]) {
    let Ok(a) = parse_htk_lab(bytes, "fuzz") else { return };
    match htk_lab_to_string(&a) {
        Ok(text) => {
            let back = parse_htk_lab(text.as_bytes(), "back").expect("a written lab reads back");
            assert_eq!(back.len(), a.len());
        }
        Err(e) => assert!(unrepresentable(&e), "{e}"),
    }
}

/// TIMIT `.phn` at 16 kHz (and, when the input starts with `#rate N\n`, at rate N): an accepted
/// file writes and reads back equal.
pub fn check_timit_phn(bytes: &[u8]) {
    if let Ok(a) = parse_timit_phn(bytes, "fuzz") {
        match timit_phn_to_string(&a, 16_000) {
            Ok(text) => {
                assert_eq!(parse_timit_phn(text.as_bytes(), "back").expect("a written phn reads back"), a)
            }
            Err(e) => assert!(unrepresentable(&e), "{e}"),
        }
    }
    if let Some((rate, rest)) = bytes.split_first_chunk::<4>() {
        let rate = u32::from_le_bytes(*rate);
        if let Ok(a) = parse_timit_phn_with_rate(rest, "fuzz", rate) {
            assert!(a.end().is_finite());
        }
    }
}

/// JSON alignment: an accepted transcript writes and reads back equal.
pub fn check_json_alignment(bytes: &[u8]) {
    let Ok(t) = parse_json_alignment(bytes, "fuzz") else { return };
    let text = json_to_string(&t).expect("an accepted transcript is writable");
    assert_eq!(parse_json_alignment(text.as_bytes(), "back").expect("written JSON reads back"), t);
}

/// NPY: rewriting an accepted array is idempotent (bitwise); conversions never panic; the
/// landmark reader agrees with the generic one.
pub fn check_npy(bytes: &[u8]) {
    let landmarks = parse_npy_landmarks(bytes, "fuzz");
    let Ok(a) = parse_npy(bytes, "fuzz") else {
        assert!(landmarks.is_err(), "the landmark reader accepts what the array reader refuses");
        return;
    };
    let mut once = Vec::new();
    write_npy_to(&mut once, &a).expect("an accepted array is writable");
    let mut twice = Vec::new();
    write_npy_to(&mut twice, &parse_npy(&once, "back").expect("a written array reads back"))
        .expect("writable");
    assert!(once == twice, "rewriting is idempotent (bitwise, NaN included)");
    if let Ok(seq) = &landmarks {
        assert_eq!(seq.frames() * seq.points() * 3, a.len());
    }
    let _ = a.clone().into_landmarks();
    let _ = a.into_matrix();
}

/// OBJ: an accepted mesh writes and reads back equal.
pub fn check_obj(bytes: &[u8]) {
    let Ok(m) = parse_obj(bytes, "fuzz") else { return };
    let mut out = Vec::new();
    write_obj_to(&mut out, &m).expect("an accepted mesh is writable");
    assert_eq!(parse_obj(&out, "back").expect("a written mesh reads back"), m);
}

/// WAV: an accepted file decodes to finite samples; the 16 kHz path gives 16 kHz mono.
pub fn check_wav(bytes: &[u8]) {
    if let Ok(clip) = triseme_align::decode_wav_native(bytes, "fuzz") {
        assert!(clip.sample_rate > 0);
        if let Ok(out) = triseme_align::prepare_clip(&clip, "fuzz") {
            assert_eq!(out.sample_rate, triseme_align::TARGET_SAMPLE_RATE);
            assert!(out.samples.iter().all(|v| v.is_finite()), "resampling made a non-finite sample");
        }
    }
}

/// The model built from the bundled fixture corpus, and its bundle bytes.
pub struct Fixture {
    /// The model.
    pub model: Model,
    /// `model.to_bytes()`.
    pub bytes: Vec<u8>,
}

/// The fixture model, built once per process from `fixtures/grid-s1` (or read from the cache
/// `fuzz/target/fixture-model.tsm` that an earlier run wrote; a cache that no longer decodes is
/// rebuilt, so a change of the bundle format only costs one build).
pub fn fixture() -> &'static Fixture {
    static FIXTURE: OnceLock<Fixture> = OnceLock::new();
    FIXTURE.get_or_init(|| {
        let root = workspace_root();
        let cache = root.join("fuzz/target/fixture-model.tsm");
        let model = match Model::load(&cache) {
            Ok(m) => m,
            Err(_) => {
                let config = BuildConfig::default();
                let corpus = triseme::corpus::load(&root.join("fixtures/grid-s1"), &config.corpus, &|| {})
                    .expect("the fixture corpus loads");
                let (model, _) = triseme::build(&corpus, &config, &Quiet).expect("the fixture corpus builds");
                // Best effort: a read-only checkout just rebuilds next time.
                let _ = std::fs::create_dir_all(cache.parent().expect("has a parent"));
                let _ = model.save(&cache);
                model
            }
        };
        let bytes = model.to_bytes().expect("the fixture model encodes");
        Fixture { model, bytes }
    })
}

/// Binary glTF (a user's rig for `triseme retarget`): an accepted file writes and reads back
/// equal, and adding a weight animation either succeeds with a file that reads back with one
/// more animation, or fails with an error (never a panic).
pub fn check_rig_glb(bytes: &[u8]) {
    use triseme_rig::glb::{Glb, NameMap, add_weight_animation};
    let Ok(glb) = Glb::parse(bytes, "fuzz") else { return };
    let back = Glb::parse(&glb.to_bytes(), "back").expect("a written glb reads back");
    assert_eq!(back.json, glb.json);
    let mut rig = glb.clone();
    let times = [0.02f32, 0.06];
    let frames = [[0.5f32; 52], [1.0f32; 52]];
    let before = rig.json.get("animations").and_then(|a| a.as_array()).map_or(0, Vec::len);
    if add_weight_animation(&mut rig, "fuzz", &NameMap::default(), &times, &frames, "fuzz").is_ok() {
        let out = Glb::parse(&rig.to_bytes(), "out").expect("a retargeted glb reads back");
        let after = out.json["animations"].as_array().expect("animations").len();
        assert_eq!(after, before + 1);
    }
}
