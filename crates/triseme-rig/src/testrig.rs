//! A generated CC0 test rig: a head-like ellipsoid whose front carries lips, jaw and eyelids
//! driven by ARKit-named morph targets (`mesh.extras.targetNames`, as Blender exports them).
//! `fixtures/rig/head.glb` is this function's output (`cargo xtask build-dataset` writes and
//! checks it).
//!
//! glTF convention: metres, `+y` up, the face looks along `+z`; the speaker's left is `+x`.

use serde_json::json;

use crate::glb::Glb;

/// The ARKit blendshapes the test rig has, in its target order.
pub const TARGETS: [&str; 24] = [
    "jawOpen",
    "jawForward",
    "jawLeft",
    "jawRight",
    "mouthClose",
    "mouthFunnel",
    "mouthPucker",
    "mouthSmileLeft",
    "mouthSmileRight",
    "mouthFrownLeft",
    "mouthFrownRight",
    "mouthStretchLeft",
    "mouthStretchRight",
    "mouthLowerDownLeft",
    "mouthLowerDownRight",
    "mouthUpperUpLeft",
    "mouthUpperUpRight",
    "mouthPressLeft",
    "mouthPressRight",
    "mouthRollLower",
    "mouthRollUpper",
    "eyeBlinkLeft",
    "eyeBlinkRight",
    "cheekPuff",
];

const RX: f64 = 0.075;
const RY: f64 = 0.105;
const RZ: f64 = 0.09;
const MOUTH_Y: f64 = -0.045;
const MOUTH_HALF: f64 = 0.024;
const EYE_Y: f64 = 0.02;
const EYE_X: f64 = 0.03;
const LATS: usize = 28;
const LONS: usize = 40;

fn smoothstep(a: f64, b: f64, x: f64) -> f64 {
    let t = ((x - a) / (b - a)).clamp(0.0, 1.0);
    t * t * (3.0 - 2.0 * t)
}

fn gauss(d2: f64) -> f64 {
    (-d2).exp()
}

/// The displacement of target `name` at rest position `p`.
fn displacement(name: &str, p: [f64; 3]) -> [f64; 3] {
    let [x, y, z] = p;
    let front = smoothstep(0.2 * RZ, 0.8 * RZ, z);
    let dy = (y - MOUTH_Y) / 0.012;
    let lip = front * gauss((x / MOUTH_HALF).powi(4) + dy * dy);
    let upper = if y >= MOUTH_Y { lip } else { 0.0 };
    let lower = if y < MOUTH_Y { lip } else { 0.0 };
    let jaw = front * smoothstep(0.0, 0.015, MOUTH_Y - y) * gauss((x / 0.06).powi(2));
    let corner = |side: f64| {
        front * gauss(((x - side * MOUTH_HALF) / 0.012).powi(2) + ((y - MOUTH_Y) / 0.012).powi(2))
    };
    let half = |side: f64| smoothstep(-0.004, 0.004, side * x);
    let eye = |side: f64| {
        front * gauss(((x - side * EYE_X) / 0.014).powi(2) + ((y - EYE_Y - 0.006) / 0.008).powi(2))
    };
    match name {
        "jawOpen" => [0.0, -0.022 * jaw, -0.006 * jaw],
        "jawForward" => [0.0, 0.0, 0.01 * jaw],
        "jawLeft" => [0.01 * jaw, 0.0, 0.0],
        "jawRight" => [-0.01 * jaw, 0.0, 0.0],
        "mouthClose" => [0.0, -0.004 * upper + 0.006 * lower, 0.0],
        "mouthFunnel" => [-0.3 * x * lip, 0.004 * upper - 0.004 * lower, 0.008 * lip],
        "mouthPucker" => [-0.5 * x * lip, 0.0, 0.012 * lip],
        "mouthSmileLeft" => [0.005 * corner(1.0), 0.007 * corner(1.0), -0.002 * corner(1.0)],
        "mouthSmileRight" => [-0.005 * corner(-1.0), 0.007 * corner(-1.0), -0.002 * corner(-1.0)],
        "mouthFrownLeft" => [0.0, -0.006 * corner(1.0), 0.0],
        "mouthFrownRight" => [0.0, -0.006 * corner(-1.0), 0.0],
        "mouthStretchLeft" => [0.007 * corner(1.0), -0.003 * corner(1.0), 0.0],
        "mouthStretchRight" => [-0.007 * corner(-1.0), -0.003 * corner(-1.0), 0.0],
        "mouthLowerDownLeft" => [0.0, -0.006 * lower * half(1.0), 0.0],
        "mouthLowerDownRight" => [0.0, -0.006 * lower * half(-1.0), 0.0],
        "mouthUpperUpLeft" => [0.0, 0.006 * upper * half(1.0), 0.0],
        "mouthUpperUpRight" => [0.0, 0.006 * upper * half(-1.0), 0.0],
        "mouthPressLeft" => {
            [0.0, -0.002 * upper * half(1.0) + 0.002 * lower * half(1.0), -0.002 * lip * half(1.0)]
        }
        "mouthPressRight" => {
            [0.0, -0.002 * upper * half(-1.0) + 0.002 * lower * half(-1.0), -0.002 * lip * half(-1.0)]
        }
        "mouthRollLower" => [0.0, 0.002 * lower, -0.006 * lower],
        "mouthRollUpper" => [0.0, -0.002 * upper, -0.006 * upper],
        "eyeBlinkLeft" => [0.0, -0.008 * eye(1.0), 0.0],
        "eyeBlinkRight" => [0.0, -0.008 * eye(-1.0), 0.0],
        "cheekPuff" => {
            let c = |side: f64| {
                front * gauss(((x - side * 0.04) / 0.02).powi(2) + ((y - MOUTH_Y) / 0.02).powi(2))
            };
            let s = c(1.0) + c(-1.0);
            [0.006 * x.signum() * s, 0.0, 0.004 * s]
        }
        _ => [0.0; 3],
    }
}

/// Rounds to a micrometre, so the bytes do not depend on the last bits of `sin`/`exp`.
fn q(v: f64) -> f32 {
    ((v * 1e6).round() / 1e6) as f32
}

fn min_max(points: &[[f32; 3]]) -> (Vec<f32>, Vec<f32>) {
    let mut lo = vec![f32::INFINITY; 3];
    let mut hi = vec![f32::NEG_INFINITY; 3];
    for p in points {
        for k in 0..3 {
            lo[k] = lo[k].min(p[k]);
            hi[k] = hi[k].max(p[k]);
        }
    }
    (lo, hi)
}

/// The test rig as `.glb` bytes (deterministic).
pub fn head_glb() -> Vec<u8> {
    // A UV ellipsoid: poles on ±y, seams closed by wrapping the longitude index.
    let mut positions = Vec::new();
    let mut normals = Vec::new();
    for i in 0..=LATS {
        let theta = std::f64::consts::PI * i as f64 / LATS as f64;
        for j in 0..LONS {
            let phi = 2.0 * std::f64::consts::PI * j as f64 / LONS as f64;
            let (s, c) = (theta.sin(), theta.cos());
            let p = [RX * s * phi.sin(), RY * c, RZ * s * phi.cos()];
            positions.push(p);
            let n = [p[0] / (RX * RX), p[1] / (RY * RY), p[2] / (RZ * RZ)];
            let len = (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt().max(1e-12);
            normals.push([q(n[0] / len), q(n[1] / len), q(n[2] / len)]);
        }
    }
    let mut indices: Vec<u32> = Vec::new();
    for i in 0..LATS {
        for j in 0..LONS {
            let a = (i * LONS + j) as u32;
            let b = (i * LONS + (j + 1) % LONS) as u32;
            let c = ((i + 1) * LONS + j) as u32;
            let d = ((i + 1) * LONS + (j + 1) % LONS) as u32;
            if i > 0 {
                indices.extend([a, c, b]);
            }
            if i + 1 < LATS {
                indices.extend([b, c, d]);
            }
        }
    }
    let rest: Vec<[f32; 3]> = positions.iter().map(|p| p.map(q)).collect();
    let mut bin: Vec<u8> = Vec::new();
    let mut views = Vec::new();
    let mut accessors = Vec::new();
    let mut add_vec3 = |bin: &mut Vec<u8>, data: &[[f32; 3]], with_bounds: bool| {
        let offset = bin.len();
        for p in data {
            for v in p {
                bin.extend(v.to_le_bytes());
            }
        }
        views
            .push(json!({"buffer": 0, "byteOffset": offset, "byteLength": 12 * data.len(), "target": 34962}));
        let mut a = json!({"bufferView": views.len() - 1, "componentType": 5126, "count": data.len(), "type": "VEC3"});
        if with_bounds {
            let (lo, hi) = min_max(data);
            a["min"] = json!(lo);
            a["max"] = json!(hi);
        }
        accessors.push(a);
        accessors.len() - 1
    };
    let pos = add_vec3(&mut bin, &rest, true);
    let nor = add_vec3(&mut bin, &normals, false);
    let mut targets = Vec::new();
    for name in TARGETS {
        let d: Vec<[f32; 3]> = positions.iter().map(|&p| displacement(name, p).map(q)).collect();
        let acc = add_vec3(&mut bin, &d, true);
        targets.push(json!({"POSITION": acc}));
    }
    let offset = bin.len();
    for i in &indices {
        bin.extend(i.to_le_bytes());
    }
    views.push(json!({"buffer": 0, "byteOffset": offset, "byteLength": 4 * indices.len(), "target": 34963}));
    accessors.push(json!({"bufferView": views.len() - 1, "componentType": 5125, "count": indices.len(), "type": "SCALAR"}));
    let idx = accessors.len() - 1;
    let gltf = json!({
        "asset": {
            "version": "2.0",
            "generator": "triseme-rig testrig (CC0 1.0: no rights reserved)",
            "copyright": "CC0 1.0"
        },
        "scene": 0,
        "scenes": [{"nodes": [0]}],
        "nodes": [{"mesh": 0, "name": "head"}],
        "materials": [{
            "name": "skin",
            "pbrMetallicRoughness": {"baseColorFactor": [0.85, 0.66, 0.55, 1.0], "metallicFactor": 0.0, "roughnessFactor": 0.7}
        }],
        "meshes": [{
            "name": "head",
            "primitives": [{
                "attributes": {"POSITION": pos, "NORMAL": nor},
                "indices": idx,
                "material": 0,
                "targets": targets
            }],
            "weights": vec![0.0; TARGETS.len()],
            "extras": {"targetNames": TARGETS}
        }],
        "accessors": accessors,
        "bufferViews": views,
        "buffers": [{"byteLength": bin.len()}]
    });
    Glb { json: gltf, bin: Some(bin) }.to_bytes()
}
