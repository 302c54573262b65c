//! Character output on the fixture corpus: the validation thresholds (docs/characters.md),
//! determinism, retargeting onto the test rig, checked by the Khronos validator when installed.

use std::path::{Path, PathBuf};
use std::process::Command;

use triseme::rig::{CharacterFormat, HeldOut};
use triseme::synth::{SynthOptions, Synthesizer};
use triseme_rig::rhubarb::CueOptions;

use crate::synth::model;

#[test]
fn held_out_fixture_utterances_meet_the_character_thresholds() {
    // The fixture's last 10 manifest rows held out (a 32-utterance model).
    let v = triseme::rig::validate_corpus(&crate::fixture_corpus(), HeldOut::ManifestTail(10)).unwrap();
    println!("{v:#?}");
    assert_eq!(v.utterances, 10);
    assert!(v.bilabials >= 10, "{v:?}");
    // The issue's 90 %, or what the same rules give on the recorded landmarks when that is less
    // (12 of the fixture's 14 held-out bilabials; the GRID test below holds the 90 % itself).
    let bar = v.bilabial_a_recorded.min(0.9);
    assert!(v.bilabial_a >= bar - 1e-12, "P/B/M middles with cue A: {} (bar {bar})", v.bilabial_a);
    assert_eq!(v.out_of_range, 0);
    // The solver on recorded motion follows the recorded opening closely ...
    assert!(v.jaw_open_r_recorded >= 0.9, "{}", v.jaw_open_r_recorded);
    // ... and loses nothing of what the synthesis has (a 32-utterance model synthesises the
    // opening with r ≈ 0.6 here; the 400-utterance GRID model reaches 0.85, see the ignored test).
    assert!(v.jaw_open_r >= v.opening_r - 0.02, "{} vs {}", v.jaw_open_r, v.opening_r);
    for (name, r) in &v.follow_r {
        assert!(*r > 0.3, "{name}: r = {r}");
    }
}

#[test]
#[ignore = "needs ../shared/data/grid-s1 (500 utterances); takes about a minute"]
fn held_out_grid_utterances_meet_the_issue_thresholds() {
    let dir = triseme_testdata::shared_dir().expect("../shared/data/grid-s1 or $TRISEME_GRID_DIR");
    let v = triseme::rig::validate_corpus(&dir, HeldOut::ManifestTail(100)).unwrap();
    println!("{v:#?}");
    assert!(v.bilabial_a >= 0.9, "{}", v.bilabial_a);
    assert!(v.jaw_open_r >= 0.8, "{}", v.jaw_open_r);
    assert_eq!(v.out_of_range, 0);
}

fn sentence() -> triseme_core::Alignment {
    triseme::corpus::read_alignment(&crate::fixture_corpus().join("utterances/bbal7s.TextGrid"), "phones")
        .unwrap()
        .0
}

#[test]
fn every_character_format_is_deterministic_and_well_formed() {
    let m = model();
    let phones = sentence();
    let synthesis = Synthesizer::new(m, triseme::RuleKind::Quartet)
        .unwrap()
        .synthesize(&phones, &SynthOptions::default())
        .unwrap();
    let cal = triseme::rig::calibration(m).unwrap();
    assert_eq!(cal, triseme::rig::calibration(m).unwrap());
    let dir = tempfile::tempdir().unwrap();
    for (format, name) in [
        (CharacterFormat::Rhubarb, "a.tsv"),
        (CharacterFormat::RhubarbJson, "a.json"),
        (CharacterFormat::RhubarbXml, "a.xml"),
        (CharacterFormat::Arkit, "a.csv"),
    ] {
        let (p, q) = (dir.path().join(name), dir.path().join(format!("b-{name}")));
        for path in [&p, &q] {
            triseme::rig::write(
                path,
                format,
                &cal,
                &synthesis.animation,
                &phones,
                CueOptions::default(),
                "x.wav",
            )
            .unwrap();
        }
        let (a, b) = (std::fs::read(&p).unwrap(), std::fs::read(&q).unwrap());
        assert_eq!(a, b, "{name}");
        let text = String::from_utf8(a).unwrap();
        match format {
            CharacterFormat::Rhubarb => {
                let lines: Vec<&str> = text.lines().collect();
                assert!(lines[0].starts_with("0.00\t"), "{text}");
                assert_eq!(*lines.last().unwrap(), "3.00\tX", "{text}");
                let shapes: Vec<&str> = lines.iter().map(|l| l.split('\t').nth(1).unwrap()).collect();
                assert!(shapes.contains(&"A"), "bbal7s has B and L in 'bin blue': {text}");
            }
            CharacterFormat::RhubarbJson => {
                let v: serde_json::Value = serde_json::from_str(&text).unwrap();
                let cues = v["mouthCues"].as_array().unwrap();
                assert!(cues.len() > 3);
                for w in cues.windows(2) {
                    assert_eq!(w[0]["end"], w[1]["start"]);
                }
                assert_eq!(v["metadata"]["duration"], 3.0);
            }
            CharacterFormat::RhubarbXml => assert!(text.contains("<mouthCue start=\"0.00\""), "{text}"),
            CharacterFormat::Arkit => {
                let rows: Vec<&str> = text.lines().collect();
                assert_eq!(rows.len(), 1 + 75);
                for row in &rows[1..] {
                    let cols: Vec<&str> = row.split(',').collect();
                    assert_eq!(cols.len(), 63);
                    for v in &cols[2..] {
                        let v: f64 = v.parse().unwrap();
                        assert!((0.0..=1.0).contains(&v), "{row}");
                    }
                }
            }
        }
    }
}

/// The ARKit weights of the fixture sentence, synthesised with the default options.
fn sentence_weights() -> triseme_rig::ArkitWeights {
    let m = model();
    let phones = sentence();
    let synthesis = Synthesizer::new(m, triseme::RuleKind::Quartet)
        .unwrap()
        .synthesize(&phones, &SynthOptions::default())
        .unwrap();
    let cal = triseme::rig::calibration(m).unwrap();
    triseme::rig::arkit(&cal, &synthesis.animation, &phones).unwrap()
}

/// Where the Khronos validator is installed, if it is (as in triseme-formats' glTF tests).
fn validator_dir() -> Option<PathBuf> {
    let dir = std::env::var_os("TRISEME_GLTF_VALIDATOR_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| crate::root().join("target/ci-tools/node_modules/gltf-validator"));
    dir.join("package.json").is_file().then_some(dir)
}

fn validate(validator: &Path, file: &Path) -> String {
    let out = Command::new("node")
        .arg(crate::root().join("scripts/validate-gltf.mjs"))
        .arg(file)
        .env("TRISEME_GLTF_VALIDATOR_DIR", validator)
        .output()
        .expect("node runs");
    format!("{}{}", String::from_utf8_lossy(&out.stdout), String::from_utf8_lossy(&out.stderr))
}

#[test]
fn retargeting_the_test_rig_writes_a_valid_animated_glb_and_leaves_the_rig_alone() {
    let weights = sentence_weights();
    let dir = tempfile::tempdir().unwrap();
    let rig = dir.path().join("head.glb");
    std::fs::copy(crate::root().join("fixtures/rig/head.glb"), &rig).unwrap();
    let before = std::fs::read(&rig).unwrap();
    let out = dir.path().join("out.glb");
    let report = triseme::rig::retarget(&rig, &Default::default(), &weights, &out).unwrap();
    assert_eq!(report.frames, 75);
    assert_eq!(std::fs::read(&rig).unwrap(), before, "the rig is not touched");
    let glb = triseme_rig::glb::Glb::parse(&std::fs::read(&out).unwrap(), "out.glb").unwrap();
    assert_eq!(glb.json["animations"].as_array().unwrap().len(), 1);
    // Refuses to overwrite its input.
    let err = triseme::rig::retarget(&rig, &Default::default(), &weights, &rig).unwrap_err().to_string();
    assert!(err.contains("overwrite the input rig"), "{err}");
    assert_eq!(std::fs::read(&rig).unwrap(), before);
    // A rig that is not a .glb: a located error, no output.
    let bad = dir.path().join("bad.glb");
    std::fs::write(&bad, b"not a glb at all").unwrap();
    let none = dir.path().join("none.glb");
    let err = triseme::rig::retarget(&bad, &Default::default(), &weights, &none).unwrap_err().to_string();
    assert!(err.contains("bad.glb") && err.contains("magic"), "{err}");
    assert!(!none.exists());
}

#[test]
#[ignore = "needs the Khronos glTF validator (npm install --prefix target/ci-tools gltf-validator@2.0.0-dev.3.10, or TRISEME_GLTF_VALIDATOR_DIR)"]
fn the_retargeted_rig_passes_the_khronos_validator() {
    let validator = validator_dir().expect(
        "the Khronos glTF validator is not installed: npm install --prefix target/ci-tools gltf-validator@2.0.0-dev.3.10",
    );
    let weights = sentence_weights();
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out.glb");
    triseme::rig::retarget(&crate::root().join("fixtures/rig/head.glb"), &Default::default(), &weights, &out)
        .unwrap();
    let text = validate(&validator, &out);
    println!("{text}");
    assert!(text.lines().next().unwrap().contains(": 0 errors,"), "{text}");
}
