//! glTF `.glb`: the container and JSON parsed back (chunks, alignment, accessor counts and
//! bounds, the animation's keys), the binary data read back, every input check, determinism,
//! and the Khronos validator on a small mesh and on the 468-vertex face topology.

use std::path::{Path, PathBuf};
use std::process::Command;

use proptest::prelude::*;
use serde_json::Value;
use triseme_formats::gltf::{FALLBACK_NORMAL, GLTF_GENERATOR, keyframe_time, vertex_normals};
use triseme_formats::{FormatErrorKind, GlbScene, glb_bytes, read_obj, write_glb, write_glb_to};

use crate::{expect_err, fixture_dir, workspace_root};

/// A parsed `.glb`: its JSON and its binary chunk, after checking the container.
pub struct Glb {
    pub json: Value,
    pub bin: Vec<u8>,
}

fn u32_at(bytes: &[u8], at: usize) -> u32 {
    u32::from_le_bytes(bytes[at..at + 4].try_into().unwrap())
}

/// Parses and checks the GLB container: header, two 4-byte aligned chunks (JSON padded with
/// spaces, BIN with zeros), lengths that add up, buffer views inside the BIN chunk.
pub fn parse_glb(bytes: &[u8]) -> Glb {
    assert!(bytes.len() >= 28, "too short: {}", bytes.len());
    assert_eq!(&bytes[0..4], b"glTF");
    assert_eq!(u32_at(bytes, 4), 2, "version");
    assert_eq!(u32_at(bytes, 8) as usize, bytes.len(), "header length");
    let json_len = u32_at(bytes, 12) as usize;
    assert_eq!(&bytes[16..20], b"JSON");
    assert_eq!(json_len % 4, 0, "JSON chunk length {json_len} is not 4-byte aligned");
    let json_bytes = &bytes[20..20 + json_len];
    let json: Value = serde_json::from_slice(json_bytes).unwrap();
    let trimmed = json_bytes.iter().rposition(|&b| b != b' ').unwrap() + 1;
    assert!(json_len - trimmed < 4, "at most 3 padding spaces");
    let at = 20 + json_len;
    let bin_len = u32_at(bytes, at) as usize;
    assert_eq!(&bytes[at + 4..at + 8], b"BIN\0");
    assert_eq!(bin_len % 4, 0);
    assert_eq!(at + 8 + bin_len, bytes.len(), "nothing after the BIN chunk");
    let bin = bytes[at + 8..].to_vec();
    assert_eq!(json["buffers"][0]["byteLength"].as_u64().unwrap() as usize, bin.len());
    for view in json["bufferViews"].as_array().unwrap() {
        let offset = view["byteOffset"].as_u64().unwrap() as usize;
        let length = view["byteLength"].as_u64().unwrap() as usize;
        assert_eq!(offset % 4, 0, "view offset {offset}");
        assert!(offset + length <= bin.len());
    }
    Glb { json, bin }
}

impl Glb {
    fn accessor(&self, i: usize) -> &Value {
        &self.json["accessors"][i]
    }

    /// The bytes of accessor `i` (one view per accessor, tightly packed).
    fn accessor_bytes(&self, i: usize) -> &[u8] {
        let a = self.accessor(i);
        let view = &self.json["bufferViews"][a["bufferView"].as_u64().unwrap() as usize];
        let offset = view["byteOffset"].as_u64().unwrap() as usize;
        let length = view["byteLength"].as_u64().unwrap() as usize;
        &self.bin[offset..offset + length]
    }

    fn floats(&self, i: usize) -> Vec<f32> {
        assert_eq!(self.accessor(i)["componentType"], 5126);
        self.accessor_bytes(i).chunks_exact(4).map(|c| f32::from_le_bytes(c.try_into().unwrap())).collect()
    }

    fn indices(&self, i: usize) -> Vec<u32> {
        let bytes = self.accessor_bytes(i);
        match self.accessor(i)["componentType"].as_u64().unwrap() {
            5123 => bytes.chunks_exact(2).map(|c| u32::from(u16::from_le_bytes([c[0], c[1]]))).collect(),
            5125 => bytes.chunks_exact(4).map(|c| u32::from_le_bytes(c.try_into().unwrap())).collect(),
            other => panic!("index component type {other}"),
        }
    }

    fn count(&self, i: usize) -> usize {
        self.accessor(i)["count"].as_u64().unwrap() as usize
    }

    fn primitive(&self) -> &Value {
        &self.json["meshes"][0]["primitives"][0]
    }
}

fn f32s(v: &Value) -> Vec<f32> {
    v.as_array().unwrap().iter().map(|x| x.as_f64().unwrap() as f32).collect()
}

/// Owned data behind a [`GlbScene`].
#[derive(Clone)]
pub struct SceneData {
    pub positions: Vec<[f32; 3]>,
    pub triangles: Vec<[u32; 3]>,
    pub targets: Vec<Vec<[f32; 3]>>,
    pub names: Vec<String>,
    pub weights: Vec<f32>,
    pub fps: f64,
}

impl SceneData {
    pub fn scene(&self) -> GlbScene<'_> {
        GlbScene {
            positions: &self.positions,
            triangles: &self.triangles,
            targets: &self.targets,
            target_names: &self.names,
            weights: &self.weights,
            fps: self.fps,
            name: Some("face"),
        }
    }
}

/// Deterministic smooth weights, `frames × k`.
fn weights(frames: usize, k: usize) -> Vec<f32> {
    (0..frames * k)
        .map(|i| {
            let (t, j) = ((i / k) as f32, (i % k) as f32);
            0.5 + 0.5 * (0.3 * t + 1.7 * j).sin()
        })
        .collect()
}

/// A 4 × 4 grid (0.1 m spacing, in the z = 0 plane) with 18 counter-clockwise triangles, three
/// targets moving different rows, and 20 frames at 25 fps.
pub fn small_scene() -> SceneData {
    let mut positions = Vec::new();
    for r in 0..4 {
        for c in 0..4 {
            positions.push([c as f32 * 0.1, r as f32 * 0.1, 0.0]);
        }
    }
    let mut triangles = Vec::new();
    for r in 0..3u32 {
        for c in 0..3u32 {
            let i = r * 4 + c;
            triangles.push([i, i + 1, i + 5]);
            triangles.push([i, i + 5, i + 4]);
        }
    }
    let targets = (0..3)
        .map(|k| {
            (0..16)
                .map(|v| if v / 4 == k { [0.0, -0.01 * (k as f32 + 1.0), 0.005] } else { [0.0; 3] })
                .collect()
        })
        .collect();
    SceneData {
        positions,
        triangles,
        targets,
        names: vec!["pc1".into(), "pc2".into(), "pc3".into()],
        weights: weights(20, 3),
        fps: 25.0,
    }
}

/// The MediaPipe canonical face (468 vertices, 898 triangles; centimetres → metres) with three
/// targets on the vertices below the nose tip (vertex 1), zero elsewhere, and 20 frames.
pub fn face_scene() -> SceneData {
    face_scene_sized(3, 20)
}

/// [`face_scene`] with `k` targets and `frames` frames.
fn face_scene_sized(k: usize, frames: usize) -> SceneData {
    let mesh = read_obj(&fixture_dir().join("face_topology.obj")).unwrap();
    let positions: Vec<[f32; 3]> = mesh.vertices.iter().map(|v| v.map(|x| (x / 100.0) as f32)).collect();
    let nose_y = positions[1][1];
    let targets = (0..k)
        .map(|k| {
            positions
                .iter()
                .map(|p| {
                    if p[1] < nose_y {
                        let s = (p[0] * 40.0 + k as f32).sin() * 0.002;
                        [s * 0.2, -s, s * 0.5]
                    } else {
                        [0.0; 3]
                    }
                })
                .collect()
        })
        .collect();
    SceneData {
        positions,
        triangles: mesh.triangles,
        targets,
        names: (1..=k).map(|j| format!("pc{j}")).collect(),
        weights: weights(frames, k),
        fps: 25.0,
    }
}

#[test]
fn structure_counts_and_bounds() {
    let data = small_scene();
    let glb = parse_glb(&glb_bytes(&data.scene()).unwrap());
    let j = &glb.json;
    assert_eq!(j["asset"]["generator"], GLTF_GENERATOR);
    assert_eq!(j["asset"]["version"], "2.0");
    assert_eq!(j["scene"], 0);
    assert_eq!(j["scenes"][0]["nodes"], serde_json::json!([0]));
    assert_eq!(j["nodes"][0]["mesh"], 0);
    assert_eq!(j["nodes"][0]["name"], "face");
    let mesh = &j["meshes"][0];
    assert_eq!(mesh["name"], "face");
    assert_eq!(mesh["extras"]["targetNames"], serde_json::json!(["pc1", "pc2", "pc3"]));
    assert_eq!(mesh["weights"], serde_json::json!([0.0, 0.0, 0.0]));
    let prim = glb.primitive();
    assert_eq!(prim["mode"], 4);

    let position = prim["attributes"]["POSITION"].as_u64().unwrap() as usize;
    assert_eq!(glb.count(position), 16);
    assert_eq!(glb.accessor(position)["type"], "VEC3");
    assert_eq!(f32s(&glb.accessor(position)["min"]), [0.0, 0.0, 0.0]);
    assert_eq!(f32s(&glb.accessor(position)["max"]), [0.3, 0.3, 0.0]);
    assert_eq!(glb.floats(position), data.positions.iter().flatten().copied().collect::<Vec<_>>());
    assert_eq!(
        j["bufferViews"][glb.accessor(position)["bufferView"].as_u64().unwrap() as usize]["target"],
        34962
    );

    let normal = prim["attributes"]["NORMAL"].as_u64().unwrap() as usize;
    assert_eq!(glb.count(normal), 16);
    for n in glb.floats(normal).chunks_exact(3) {
        assert_eq!(n, [0.0, 0.0, 1.0], "a flat counter-clockwise grid faces +z");
    }

    let indices = prim["indices"].as_u64().unwrap() as usize;
    assert_eq!(glb.count(indices), 54);
    assert_eq!(glb.accessor(indices)["componentType"], 5123, "u16 for a small mesh");
    assert_eq!(glb.indices(indices), data.triangles.iter().flatten().copied().collect::<Vec<_>>());
    assert_eq!(
        j["bufferViews"][glb.accessor(indices)["bufferView"].as_u64().unwrap() as usize]["target"],
        34963
    );

    let targets = prim["targets"].as_array().unwrap();
    assert_eq!(targets.len(), 3);
    for (k, t) in targets.iter().enumerate() {
        let a = t["POSITION"].as_u64().unwrap() as usize;
        assert_eq!(glb.count(a), 16);
        let d = -0.01 * (k as f32 + 1.0);
        assert_eq!(f32s(&glb.accessor(a)["min"]), [0.0, d, 0.0]);
        assert_eq!(f32s(&glb.accessor(a)["max"]), [0.0, 0.0, 0.005]);
        assert_eq!(glb.floats(a), data.targets[k].iter().flatten().copied().collect::<Vec<_>>());
    }

    let anims = j["animations"].as_array().unwrap();
    assert_eq!(anims.len(), 1);
    let anim = &anims[0];
    assert_eq!(anim["channels"][0]["target"], serde_json::json!({"node": 0, "path": "weights"}));
    let sampler = &anim["samplers"][anim["channels"][0]["sampler"].as_u64().unwrap() as usize];
    assert_eq!(sampler["interpolation"], "LINEAR");
    let input = sampler["input"].as_u64().unwrap() as usize;
    let output = sampler["output"].as_u64().unwrap() as usize;
    assert_eq!(glb.count(input), 20, "one key per frame");
    let times = glb.floats(input);
    let expected: Vec<f32> = (0..20).map(|n| keyframe_time(n, 25.0) as f32).collect();
    assert_eq!(times, expected);
    assert_eq!(times[0], 0.02);
    assert_eq!(f32s(&glb.accessor(input)["min"]), [0.02]);
    assert_eq!(f32s(&glb.accessor(input)["max"]), [0.78]);
    assert_eq!(glb.count(output), 60, "T × K weights");
    assert_eq!(glb.floats(output), data.weights);
}

#[test]
fn face_topology_round_trips() {
    let data = face_scene();
    assert_eq!((data.positions.len(), data.triangles.len()), (468, 898));
    let glb = parse_glb(&glb_bytes(&data.scene()).unwrap());
    let prim = glb.primitive();
    let position = prim["attributes"]["POSITION"].as_u64().unwrap() as usize;
    assert_eq!(glb.count(position), 468);
    assert_eq!(glb.count(prim["indices"].as_u64().unwrap() as usize), 898 * 3);
    let normal = prim["attributes"]["NORMAL"].as_u64().unwrap() as usize;
    let normals = glb.floats(normal);
    for n in normals.chunks_exact(3) {
        let len = (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt();
        assert!((len - 1.0).abs() < 1e-6, "normal {n:?} has length {len}");
    }
    // The face looks at the viewer: the nose tip's normal points towards +z.
    assert!(normals[3 + 2] > 0.5, "nose tip normal {:?}", &normals[3..6]);
    let min = f32s(&glb.accessor(position)["min"]);
    let max = f32s(&glb.accessor(position)["max"]);
    for a in 0..3 {
        let lo = data.positions.iter().map(|p| p[a]).fold(f32::INFINITY, f32::min);
        let hi = data.positions.iter().map(|p| p[a]).fold(f32::NEG_INFINITY, f32::max);
        assert_eq!((min[a], max[a]), (lo, hi), "axis {a}");
    }
}

#[test]
fn large_meshes_use_u32_indices() {
    let n = 70_000u32;
    let positions: Vec<[f32; 3]> = (0..n).map(|i| [i as f32 * 1e-3, (i % 2) as f32, 0.0]).collect();
    let data = SceneData {
        positions,
        triangles: vec![[0, 1, 2], [n - 3, n - 2, n - 1]],
        targets: vec![],
        names: vec![],
        weights: vec![],
        fps: 25.0,
    };
    let glb = parse_glb(&glb_bytes(&data.scene()).unwrap());
    let indices = glb.primitive()["indices"].as_u64().unwrap() as usize;
    assert_eq!(glb.accessor(indices)["componentType"], 5125);
    assert_eq!(glb.indices(indices), [0, 1, 2, n - 3, n - 2, n - 1]);
    // No targets: no morph data, no weights, no animation.
    assert!(glb.primitive().get("targets").is_none());
    assert!(glb.json["meshes"][0].get("weights").is_none());
    assert!(glb.json["meshes"][0].get("extras").is_none());
    assert!(glb.json.get("animations").is_none());
}

#[test]
fn empty_weights_write_a_still_mesh() {
    let mut data = small_scene();
    data.weights.clear();
    data.fps = f64::NAN; // not used without frames
    let glb = parse_glb(&glb_bytes(&data.scene()).unwrap());
    assert!(glb.json.get("animations").is_none());
    assert_eq!(glb.primitive()["targets"].as_array().unwrap().len(), 3);
}

#[test]
fn normals_are_area_weighted() {
    // Two triangles sharing vertex 0: a large one in z = 0 and a small one in x = 0.
    let positions = [[0.0, 0.0, 0.0], [2.0, 0.0, 0.0], [0.0, 2.0, 0.0], [0.0, 0.0, -0.1], [0.0, 0.1, 0.0]];
    let n = vertex_normals(&positions, &[[0, 1, 2], [0, 3, 4]]);
    // Face normals: (0, 0, 4) and (0.01, 0, 0); vertex 0 gets their normalised sum.
    let len = (4.0f64 * 4.0 + 0.01 * 0.01).sqrt();
    assert!((f64::from(n[0][0]) - 0.01 / len).abs() < 1e-7, "{:?}", n[0]);
    assert!((f64::from(n[0][2]) - 4.0 / len).abs() < 1e-7, "{:?}", n[0]);
    assert_eq!(n[3], [1.0, 0.0, 0.0]);
    assert_eq!(n[1], [0.0, 0.0, 1.0]);
    assert_eq!(vertex_normals(&positions, &[])[0], FALLBACK_NORMAL);
}

#[test]
fn same_input_same_bytes() {
    let data = face_scene();
    let a = glb_bytes(&data.scene()).unwrap();
    let b = glb_bytes(&data.clone().scene()).unwrap();
    assert_eq!(a, b);
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("face.glb");
    write_glb(&path, &data.scene()).unwrap();
    assert_eq!(std::fs::read(&path).unwrap(), a);
    let mut out = Vec::new();
    write_glb_to(&mut out, &data.scene()).unwrap();
    assert_eq!(out, a);
}

#[test]
fn invalid_scenes_are_refused() {
    let good = small_scene();
    let check = |edit: &dyn Fn(&mut SceneData), pred: &dyn Fn(&FormatErrorKind) -> bool, text: &str| {
        let mut data = good.clone();
        edit(&mut data);
        let e = expect_err(glb_bytes(&data.scene()), None, pred);
        assert!(e.to_string().contains(text), "{e:?} does not say {text:?}: {e}");
        // Through a path: the error names it, and no file (nor temporary file) is left.
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("bad.glb");
        let e = write_glb(&path, &data.scene()).unwrap_err();
        assert!(e.to_string().starts_with(&path.display().to_string()), "{e}");
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 0);
    };
    let non_finite = |k: &FormatErrorKind| matches!(k, FormatErrorKind::NonFinite { .. });
    let shape = |k: &FormatErrorKind| matches!(k, FormatErrorKind::Shape { .. });
    let unrep = |k: &FormatErrorKind| matches!(k, FormatErrorKind::Unrepresentable { .. });
    check(
        &|d| d.positions[5][1] = f32::NAN,
        &non_finite,
        "vertex 5 (0-based) coordinate y is not finite: NaN",
    );
    check(
        &|d| d.targets[2][7][0] = f32::INFINITY,
        &non_finite,
        "morph target 2 vertex 7 (0-based) coordinate x is not finite: inf",
    );
    check(&|d| d.weights[31] = f32::NAN, &non_finite, "weight of frame 10 target 1 is not finite: NaN");
    check(
        &|d| d.triangles[4][2] = 16,
        &|k| matches!(k, FormatErrorKind::FaceIndex { index: 16, .. }),
        "face index 16 is invalid: triangle 4 corner 2 (0-based) is out of range for 16 vertices",
    );
    check(
        &|d| {
            d.targets[1].pop();
        },
        &shape,
        "morph target 1 has 15 displacements",
    );
    check(&|d| d.names.truncate(2), &shape, "2 target names for 3 morph targets");
    check(&|d| d.weights.push(0.0), &shape, "61 weights are not a whole number of frames of 3 morph targets");
    check(&|d| d.fps = 0.0, &unrep, "an animation at 0 fps");
    check(&|d| d.fps = -25.0, &unrep, "an animation at -25 fps");
    check(&|d| d.fps = f64::INFINITY, &non_finite, "fps is not finite: inf");
    check(&|d| d.positions.clear(), &shape, "the mesh has no vertices");
    check(&|d| d.triangles.clear(), &shape, "the mesh has no triangles");
    check(
        &|d| {
            d.targets.clear();
            d.names.clear();
        },
        &shape,
        "weights given for a mesh without morph targets",
    );
    check(&|d| d.fps = 1e-40, &unrep, "do not have distinct f32 times");
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, ..ProptestConfig::default() })]

    /// Any scene, valid or not, gives an error or a well-formed file, never a panic; a valid
    /// one always gives a file.
    #[test]
    fn never_panics(
        positions in prop::collection::vec(prop::array::uniform3(prop_oneof![
            8 => -10.0f32..10.0,
            1 => Just(f32::NAN),
        ]), 0..12),
        triangles in prop::collection::vec(prop::array::uniform3(0u32..14), 0..8),
        k in 0usize..3,
        frames in 0usize..5,
        extra in 0usize..2,
    ) {
        let n = positions.len();
        let targets: Vec<Vec<[f32; 3]>> = (0..k).map(|j| vec![[j as f32 * 0.1; 3]; n]).collect();
        let names: Vec<String> = (0..k).map(|j| format!("t{j}")).collect();
        let weights = vec![0.25; frames * k + extra];
        let data = SceneData { positions, triangles, targets, names, weights, fps: 30.0 };
        let valid = n > 0
            && !data.triangles.is_empty()
            && data.positions.iter().flatten().all(|x| x.is_finite())
            && data.triangles.iter().flatten().all(|&i| (i as usize) < n)
            && (frames * k + extra).is_multiple_of(k);
        match glb_bytes(&data.scene()) {
            Ok(bytes) => {
                prop_assert!(valid);
                let glb = parse_glb(&bytes);
                let keys = glb.json.get("animations").map_or(0, |a| {
                    glb.count(a[0]["samplers"][0]["input"].as_u64().unwrap() as usize)
                });
                prop_assert_eq!(keys, (frames * k + extra).checked_div(k).unwrap_or(0));
            }
            Err(_) => prop_assert!(!valid),
        }
    }
}

/// Where the Khronos validator is installed, if it is: `$TRISEME_GLTF_VALIDATOR_DIR`, else
/// `<workspace>/target/ci-tools/node_modules/gltf-validator`.
fn validator_dir() -> Option<PathBuf> {
    let dir = std::env::var_os("TRISEME_GLTF_VALIDATOR_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| workspace_root().join("target/ci-tools/node_modules/gltf-validator"));
    dir.join("package.json").is_file().then_some(dir)
}

/// Runs `scripts/validate-gltf.mjs` on `file`; returns (errors, warnings, full output).
fn validate(validator: &Path, file: &Path) -> (u64, u64, String) {
    let script = workspace_root().join("scripts/validate-gltf.mjs");
    let out = Command::new("node")
        .arg(&script)
        .arg(file)
        .env("TRISEME_GLTF_VALIDATOR_DIR", validator)
        .output()
        .unwrap_or_else(|e| {
            panic!("the validator is installed at {} but node did not run: {e}", validator.display())
        });
    let text = format!("{}{}", String::from_utf8_lossy(&out.stdout), String::from_utf8_lossy(&out.stderr));
    // "FILE: E errors, W warnings, I infos, H hints (gltf-validator VERSION)"
    let summary = text.lines().next().unwrap_or("");
    let count = |word: &str| -> u64 {
        let before = summary.split(&format!(" {word},")).next().unwrap();
        before.rsplit(' ').next().unwrap().parse().unwrap_or_else(|_| panic!("no {word} count in: {text}"))
    };
    let (errors, warnings) = (count("errors"), count("warnings"));
    assert_eq!(
        out.status.success(),
        errors == 0,
        "exit status {:?} with {errors} errors: {text}",
        out.status
    );
    (errors, warnings, text)
}

#[test]
#[ignore = "needs the Khronos glTF validator (npm install --prefix target/ci-tools gltf-validator@2.0.0-dev.3.10, or TRISEME_GLTF_VALIDATOR_DIR)"]
fn khronos_validator_reports_no_errors_or_warnings() {
    let validator = validator_dir().unwrap_or_else(|| {
        panic!(
            "this test needs the Khronos glTF validator: set TRISEME_GLTF_VALIDATOR_DIR or run \
             `npm install --prefix target/ci-tools gltf-validator@2.0.0-dev.3.10`"
        )
    });
    let dir = tempfile::tempdir().unwrap();
    // A GRID-sized export too: 50 components, 75 frames, weights of either sign beyond [0, 1]
    // (PCA coefficients are not blend fractions).
    let mut grid = face_scene_sized(50, 75);
    for w in &mut grid.weights {
        *w = (*w - 0.5) * 40.0;
    }
    for (name, data) in [("small.glb", small_scene()), ("face.glb", face_scene()), ("grid.glb", grid)] {
        let path = dir.path().join(name);
        write_glb(&path, &data.scene()).unwrap();
        let (errors, warnings, text) = validate(&validator, &path);
        println!("{text}");
        assert_eq!((errors, warnings), (0, 0), "{text}");
    }
    // The check can fail: a file with a wrong accessor bound is reported.
    let data = small_scene();
    let mut bytes = glb_bytes(&data.scene()).unwrap();
    let (needle, wrong) = (br#""max":[0.3,0.3,0.0]"#, br#""max":[0.5,0.3,0.0]"#);
    let at = bytes.windows(needle.len()).position(|w| w == needle).expect("POSITION max in the JSON");
    bytes[at..at + needle.len()].copy_from_slice(wrong);
    let path = dir.path().join("broken.glb");
    std::fs::write(&path, &bytes).unwrap();
    let (errors, _, text) = validate(&validator, &path);
    println!("{text}");
    assert!(errors > 0, "{text}");
    assert!(text.contains("ACCESSOR_MAX_MISMATCH"), "{text}");
}
