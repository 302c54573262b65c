//! The model bundle: round trip, and refusal of corrupted, truncated and foreign files.

use triseme::bundle::{self, BundleError, FORMAT_VERSION, HEADER_LEN};
use triseme::{BuildConfig, Model, Quiet};

fn fixture_model() -> Model {
    let config = BuildConfig::default();
    let corpus = triseme::corpus::load(&crate::fixture_corpus(), &config.corpus, &|| {}).unwrap();
    triseme::build(&corpus, &config, &Quiet).unwrap().0
}

#[test]
fn a_model_reloads_bit_identically_and_damage_is_refused() {
    let model = fixture_model();
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("m.tsm");
    model.save(&path).unwrap();
    let bytes = std::fs::read(&path).unwrap();
    let back = Model::load(&path).unwrap();
    assert_eq!(back, model);
    assert_eq!(back.to_bytes().unwrap(), bytes, "re-encoding gives the same bytes");
    // A bundle is a function of its inputs: a second build of the same corpus gives the same
    // bytes (no wall-clock times, no hash-map order, no thread-count dependence inside).
    assert!(fixture_model().to_bytes().unwrap() == bytes, "a second build gives different bytes");

    // Truncated.
    let err = Model::from_bytes(&bytes[..bytes.len() - 1], "cut.tsm").unwrap_err().to_string();
    assert!(err.contains("cut.tsm") && err.contains("truncated"), "{err}");
    let err = Model::from_bytes(&bytes[..10], "short.tsm").unwrap_err().to_string();
    assert!(err.contains("shorter than the 56-byte header"), "{err}");
    // One flipped payload bit.
    let mut flipped = bytes.clone();
    flipped[HEADER_LEN + 100] ^= 1;
    let err = Model::from_bytes(&flipped, "flip.tsm").unwrap_err().to_string();
    assert!(err.contains("checksum mismatch"), "{err}");
    // Another format version.
    let mut v = bytes.clone();
    v[8..12].copy_from_slice(&(FORMAT_VERSION + 1).to_le_bytes());
    let err = Model::from_bytes(&v, "v.tsm").unwrap_err().to_string();
    assert!(
        err.contains(&format!("format version {}", FORMAT_VERSION + 1)) && err.contains("rebuild"),
        "{err}"
    );
    // Not a model at all.
    let err =
        Model::from_bytes(b"GIF89a this is not a model, but it is long enough for a header....", "x.gif")
            .unwrap_err()
            .to_string();
    assert!(err.contains("not a triseme model"), "{err}");
    // The file on disk is untouched by failed writes into a missing directory.
    assert!(model.save(&dir.path().join("missing/dir/m.tsm")).is_err());
    assert_eq!(std::fs::read(&path).unwrap(), bytes);
}

#[test]
fn a_crafted_header_cannot_make_the_decoder_allocate() {
    // A valid header and checksum around a payload that claims a 2^40-element vector.
    let mut payload = vec![0xFFu8; 1];
    payload.extend_from_slice(&[0xFF, 0, 0, 0, 0, 0, 0, 1]);
    let mut bytes = Vec::new();
    bytes.extend_from_slice(&bundle::MAGIC);
    bytes.extend_from_slice(&FORMAT_VERSION.to_le_bytes());
    bytes.extend_from_slice(&0u32.to_le_bytes());
    bytes.extend_from_slice(&(payload.len() as u64).to_le_bytes());
    use sha2::Digest;
    bytes.extend_from_slice(&sha2::Sha256::digest(&payload));
    bytes.extend_from_slice(&payload);
    let err = Model::from_bytes(&bytes, "crafted.tsm").unwrap_err();
    assert!(matches!(err, triseme::Error::Bundle(BundleError::Decode { .. })), "{err}");
}

/// The committed version-2 bundle (`tests/data/model-v2.tsm`, written by
/// `examples/write_v2_fixture.rs` before the bundle became its own type): it still loads, holds
/// what a model of those 8 utterances holds, re-encodes to the same bytes, and synthesises
/// under every rule with the methods that need no target predictor.
#[test]
fn a_committed_version_2_bundle_loads() {
    use triseme::synth::{SynthMode, SynthOptions, Synthesizer};
    let path = crate::root().join("crates/triseme/tests/data/model-v2.tsm");
    let bytes = std::fs::read(&path).unwrap();
    assert_eq!(bundle::version_of(&bytes), Some(2));
    let model = Model::load(&path).unwrap();
    assert!(model.target.is_none());
    assert_eq!(model.utterances.len(), 8);
    assert_eq!(model.points, 468);
    assert_eq!(model.corpus, "fixtures/grid-s1");
    assert_eq!(model.db.dim(), model.face_pca.components());
    // Nothing is lost or changed by reading: the same bytes come back out.
    assert!(model.to_bytes_v2().unwrap() == bytes, "a re-encoded version-2 bundle differs from the file");
    let utt = triseme::corpus::read_alignment(
        &crate::fixture_corpus().join("utterances/bbal7s.TextGrid"),
        "phones",
    )
    .unwrap()
    .0;
    for rule in triseme::RuleKind::ALL {
        let synth = Synthesizer::new(&model, rule).unwrap();
        for mode in [SynthMode::Averaged, SynthMode::Paper] {
            let out = synth.synthesize(&utt, &SynthOptions::mode(mode)).unwrap();
            assert_eq!(out.animation.frames.frames(), 75, "{rule} {mode}");
            assert!(out.animation.frames.as_slice().iter().all(|v| v.is_finite()), "{rule} {mode}");
        }
        let err = synth.synthesize(&utt, &SynthOptions::default()).unwrap_err().to_string();
        assert!(err.contains("no target predictor"), "{err}");
    }
}

/// A model whose star is fitted in the lip space (`viseme.space = "lips"`) keeps 8-D viseme
/// samples next to a 6-D manifold: it must load (the permutation experiment builds one).
#[test]
fn a_lip_space_model_reloads() {
    let mut config = BuildConfig::default();
    config.viseme.space = triseme::config::StarSpace::Lips;
    config.target.kind = triseme::config::TargetKind::None;
    let corpus = triseme::corpus::load(&crate::fixture_corpus(), &config.corpus, &|| {}).unwrap();
    let model = triseme::build(&corpus, &config, &Quiet).unwrap().0;
    assert_ne!(model.viseme_samples.values().next().unwrap().cols(), model.manifold.cols());
    let back = Model::from_bytes(&model.to_bytes().unwrap(), "lips.tsm").unwrap();
    assert_eq!(back, model);
    assert!(triseme::stability::bootstrap(&back, 20, 0).is_ok());
}
