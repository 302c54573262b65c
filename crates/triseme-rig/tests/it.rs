//! The rig crate against its fixtures: the Live Link Face layout, the test rig, retargeting
//! and the errors on bad input.

use std::path::PathBuf;

use triseme_rig::arkit::{ARKIT_NAMES, ArkitWeights, live_link_csv, live_link_header, timecode};
use triseme_rig::glb::{Glb, NameMap, add_weight_animation, arkit_targets};
use triseme_rig::{RigError, testrig};

fn fixtures() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../fixtures/rig")
}

#[test]
fn live_link_csv_header_matches_a_real_export() {
    let real = std::fs::read_to_string(fixtures().join("live-link-face-header.csv")).unwrap();
    let real = real.lines().next().unwrap();
    assert_eq!(live_link_header(), real);
    // 2 + 52 + 9 columns; the blendshapes are ARKit's names capitalised.
    assert_eq!(real.split(',').count(), 63);
    let csv =
        live_link_csv(&ArkitWeights { fps: 25.0, first_time: 0.02, frames: vec![[0.25; 52], [1.0; 52]] });
    let mut lines = csv.lines();
    assert_eq!(lines.next(), Some(real));
    let row: Vec<&str> = lines.next().unwrap().split(',').collect();
    assert_eq!(row.len(), 63);
    assert_eq!((row[0], row[1], row[2]), ("00:00:00:00.500", "61", "0.250000"));
    assert_eq!(lines.next().unwrap().split(',').next(), Some("00:00:00:01.500"));
    assert_eq!(lines.next(), None);
}

#[test]
fn timecodes_count_frames_within_the_second() {
    assert_eq!(timecode(0.0, 25.0), "00:00:00:00.000");
    assert_eq!(timecode(1.06, 25.0), "00:00:01:01.500");
    assert_eq!(timecode(3725.5, 60.0), "01:02:05:30.000");
}

#[test]
fn the_committed_test_rig_is_the_generators_output() {
    let committed = std::fs::read(fixtures().join("head.glb")).unwrap();
    assert!(
        committed == testrig::head_glb(),
        "fixtures/rig/head.glb is stale: run cargo xtask build-dataset"
    );
    let glb = Glb::parse(&committed, "head.glb").unwrap();
    let found = arkit_targets(&glb, &NameMap::default());
    assert_eq!(found.len(), 1);
    assert!(found[0].1.len() >= 10, "{:?}", found);
    assert!(found[0].1.contains(&"jawOpen") && found[0].1.contains(&"mouthClose"));
}

fn frames(n: usize) -> (Vec<f32>, Vec<[f32; 52]>) {
    let jaw = ARKIT_NAMES.iter().position(|n| *n == "jawOpen").unwrap();
    let times = (0..n).map(|i| (i as f32 + 0.5) / 25.0).collect();
    let weights = (0..n)
        .map(|i| {
            let mut w = [0.0; 52];
            w[jaw] = i as f32 / (n - 1) as f32;
            w
        })
        .collect();
    (times, weights)
}

#[test]
fn retargeting_appends_one_weight_animation_and_keeps_the_rest() {
    let bytes = testrig::head_glb();
    let before = Glb::parse(&bytes, "head.glb").unwrap();
    let mut glb = before.clone();
    let (times, weights) = frames(10);
    let report =
        add_weight_animation(&mut glb, "head.glb", &NameMap::default(), &times, &weights, "lip sync")
            .unwrap();
    assert_eq!(report.frames, 10);
    assert_eq!(report.nodes, 1);
    assert_eq!(report.meshes[0].1, testrig::TARGETS.len());
    let out = Glb::parse(&glb.to_bytes(), "out.glb").unwrap();
    // Everything of the input is still there, byte for byte in the BIN chunk's prefix.
    let (old_bin, new_bin) = (before.bin.as_ref().unwrap(), out.bin.as_ref().unwrap());
    assert_eq!(&new_bin[..old_bin.len()], &old_bin[..]);
    assert_eq!(out.json["meshes"], before.json["meshes"]);
    assert_eq!(out.json["buffers"][0]["byteLength"].as_u64().unwrap() as usize, new_bin.len());
    let anim = &out.json["animations"][0];
    assert_eq!(anim["name"], "lip sync");
    let sampler = &anim["samplers"][0];
    let output = &out.json["accessors"][sampler["output"].as_u64().unwrap() as usize];
    assert_eq!(output["count"].as_u64().unwrap() as usize, 10 * testrig::TARGETS.len());
    let input = &out.json["accessors"][sampler["input"].as_u64().unwrap() as usize];
    assert_eq!(input["max"][0].as_f64().unwrap() as f32, times[9]);
    assert_eq!(anim["channels"][0]["target"]["path"], "weights");
    // The last frame's jawOpen weight (target 0 of the rig) is 1.
    let view = &out.json["bufferViews"][output["bufferView"].as_u64().unwrap() as usize];
    let at = view["byteOffset"].as_u64().unwrap() as usize + 4 * 9 * testrig::TARGETS.len();
    assert_eq!(f32::from_le_bytes(new_bin[at..at + 4].try_into().unwrap()), 1.0);
}

#[test]
fn a_name_map_drives_targets_with_other_names() {
    let mut glb = Glb::parse(&testrig::head_glb(), "head.glb").unwrap();
    let names: Vec<String> = (0..testrig::TARGETS.len()).map(|i| format!("shape{i}")).collect();
    glb.json["meshes"][0]["extras"]["targetNames"] = serde_json::json!(names);
    let (times, weights) = frames(3);
    let err = add_weight_animation(&mut glb.clone(), "rig.glb", &NameMap::default(), &times, &weights, "a")
        .unwrap_err();
    assert!(err.to_string().contains("rig.glb") && err.to_string().contains("--map"), "{err}");
    let map =
        NameMap::parse_toml("[targets]\n\"shape0\" = \"jawOpen\"\nshape4 = \"MouthClose\"\n", "map.toml")
            .unwrap();
    let report = add_weight_animation(&mut glb, "rig.glb", &map, &times, &weights, "a").unwrap();
    assert_eq!(report.meshes[0].1, 2);
}

#[test]
fn bad_maps_are_refused_with_the_place() {
    for (text, needle) in [
        ("[targets]\nx = \"jawOpn\"\n", "not an ARKit blendshape name"),
        ("[target]\nx = \"jawOpen\"\n", "unknown key \"target\""),
        ("[targets]\nx = 3\n", "expected a string"),
        ("[targets\n", "not TOML"),
    ] {
        let err = NameMap::parse_toml(text, "map.toml").unwrap_err().to_string();
        assert!(err.starts_with("map.toml: ") && err.contains(needle), "{text:?}: {err}");
    }
}

#[test]
fn bad_glb_input_is_refused_with_the_offset() {
    let good = testrig::head_glb();
    let cases: Vec<(Vec<u8>, &str)> = vec![
        (b"glTF".to_vec(), "shorter than the 12-byte header"),
        (b"{\"asset\":{\"version\":\"2.0\"}}".to_vec(), "no \"glTF\" magic"),
        (good[..good.len() / 2].to_vec(), "the header says"),
        (
            {
                let mut b = good.clone();
                b[4] = 1;
                b
            },
            "version 1",
        ),
        (
            {
                let mut b = good.clone();
                b[20] = b'!';
                b
            },
            "not JSON",
        ),
        (
            {
                let mut b = good.clone();
                b[12] = 0xff;
                b[13] = 0xff;
                b[14] = 0xff;
                b
            },
            "runs past the end",
        ),
    ];
    for (bytes, needle) in cases {
        match Glb::parse(&bytes, "rig.glb") {
            Err(e @ RigError::Glb { .. }) => {
                let text = e.to_string();
                assert!(text.starts_with("rig.glb: ") && text.contains(needle), "{needle}: {text}");
            }
            other => panic!("{needle}: {other:?}"),
        }
    }
    // An external buffer cannot take the animation.
    let mut glb = Glb::parse(&good, "rig.glb").unwrap();
    glb.json["buffers"][0]["uri"] = serde_json::json!("head.bin");
    let (times, weights) = frames(2);
    let err =
        add_weight_animation(&mut glb, "rig.glb", &NameMap::default(), &times, &weights, "a").unwrap_err();
    assert!(err.to_string().contains("external file"), "{err}");
    // Times must increase.
    let mut glb = Glb::parse(&good, "rig.glb").unwrap();
    let err = add_weight_animation(&mut glb, "rig.glb", &NameMap::default(), &[0.1, 0.1], &weights, "a")
        .unwrap_err();
    assert!(err.to_string().contains("strictly increasing"), "{err}");
}
