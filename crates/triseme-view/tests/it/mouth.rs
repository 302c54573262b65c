//! A test animation: the bundled MediaPipe face topology with three morph targets that open the
//! jaw, spread the lips and push them forward, keyed so that the mouth is closed at frame 0 and
//! wide open half a second later (shared with `examples/mouth_page.rs`).

use std::path::PathBuf;

use triseme_formats::gltf::{GlbScene, glb_bytes};

/// Frames per second of the test animation.
pub const FPS: f64 = 25.0;

/// `fixtures/grid-s1/face_topology.obj` (MediaPipe landmark order, centimetres, +y up, +z out).
pub fn topology_path() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../fixtures/grid-s1/face_topology.obj")
}

/// Jaw, lip-spread and pucker weights at time `t`: the jaw opens and closes once a second
/// (0 at t = 0, 1 at t = 0.5 s), the spread and pucker follow at other rates.
pub fn weights_at(t: f64) -> [f32; 3] {
    let tau = std::f64::consts::TAU;
    let jaw = 0.5 - 0.5 * (tau * t).cos();
    let spread = (0.5 - 0.5 * (tau * t / 2.0).cos()) * 0.6;
    let pucker = (tau * t / 3.0).sin().max(0.0) * 0.5;
    [jaw as f32, spread as f32, pucker as f32]
}

fn smoothstep(edge0: f64, edge1: f64, x: f64) -> f64 {
    let t = ((x - edge0) / (edge1 - edge0)).clamp(0.0, 1.0);
    t * t * (3.0 - 2.0 * t)
}

/// The `.glb` of `frames` frames at [`FPS`] (keyframe `n` at `(n + 0.5) / FPS`).
pub fn mouth_glb(frames: usize) -> Vec<u8> {
    let mesh = triseme_formats::read_obj(&topology_path()).expect("the bundled face topology reads");
    let cm = |v: [f64; 3]| v.map(|x| x * 0.01);
    let positions: Vec<[f32; 3]> = mesh.vertices.iter().map(|&v| cm(v).map(|x| x as f32)).collect();
    let p = |i: usize| cm(mesh.vertices[i]);
    // MediaPipe landmarks: 13/14 inner lip centres, 61/291 mouth corners.
    let (upper, lower, left, right) = (p(13), p(14), p(61), p(291));
    let mouth_y = 0.5 * (upper[1] + lower[1]);
    let centre = [0.0, mouth_y, 0.5 * (upper[2] + lower[2])];
    let gauss = |a: [f64; 3], b: [f64; 3], r: f64| {
        let d2 = (a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2);
        (-d2 / (2.0 * r * r)).exp()
    };
    let mut jaw = Vec::with_capacity(positions.len());
    let mut spread = Vec::with_capacity(positions.len());
    let mut pucker = Vec::with_capacity(positions.len());
    for v in &mesh.vertices {
        let v = cm(*v);
        // Everything below the lip line drops by up to 1.4 cm, fading out towards the cheeks.
        let below = smoothstep(mouth_y, mouth_y - 0.002, v[1]);
        let sideways = 1.0 - smoothstep(0.03, 0.065, v[0].abs());
        let drop = 0.014 * below * sideways;
        jaw.push([0.0, -drop as f32, (-0.3 * drop) as f32]);
        let corner = gauss(v, left, 0.012).max(gauss(v, right, 0.012));
        spread.push([(0.006 * corner * v[0].signum()) as f32, (0.002 * corner) as f32, 0.0]);
        let lips = gauss(v, centre, 0.015);
        pucker.push([(-0.25 * v[0] * lips) as f32, 0.0, (0.008 * lips) as f32]);
    }
    let targets = vec![jaw, spread, pucker];
    let names = vec!["jaw_open".to_owned(), "lips_spread".to_owned(), "lips_pucker".to_owned()];
    let weights: Vec<f32> =
        (0..frames).flat_map(|n| weights_at(triseme_formats::gltf::keyframe_time(n, FPS))).collect();
    glb_bytes(&GlbScene {
        positions: &positions,
        triangles: &mesh.triangles,
        targets: &targets,
        target_names: &names,
        weights: &weights,
        fps: FPS,
        name: Some("mouth test"),
    })
    .expect("the test scene is valid")
}

/// A mono 16-bit PCM WAV of `seconds` at `rate` Hz: a 220 Hz tone whose loudness follows the jaw.
pub fn tone_wav(seconds: f64, rate: u32) -> Vec<u8> {
    let n = (seconds * f64::from(rate)).round() as usize;
    let mut data = Vec::with_capacity(2 * n);
    for i in 0..n {
        let t = i as f64 / f64::from(rate);
        let s = (std::f64::consts::TAU * 220.0 * t).sin() * f64::from(weights_at(t)[0]) * 0.3;
        data.extend_from_slice(&((s * f64::from(i16::MAX)) as i16).to_le_bytes());
    }
    wav_bytes(1, rate, 16, 1, &data)
}

/// A WAV file with one `fmt ` chunk (format `tag`) and one `data` chunk.
pub fn wav_bytes(channels: u16, rate: u32, bits: u16, tag: u16, data: &[u8]) -> Vec<u8> {
    let block = channels * bits / 8;
    let mut out = Vec::with_capacity(44 + data.len());
    out.extend_from_slice(b"RIFF");
    out.extend_from_slice(&(36 + data.len() as u32).to_le_bytes());
    out.extend_from_slice(b"WAVEfmt ");
    out.extend_from_slice(&16u32.to_le_bytes());
    out.extend_from_slice(&tag.to_le_bytes());
    out.extend_from_slice(&channels.to_le_bytes());
    out.extend_from_slice(&rate.to_le_bytes());
    out.extend_from_slice(&(rate * u32::from(block)).to_le_bytes());
    out.extend_from_slice(&block.to_le_bytes());
    out.extend_from_slice(&bits.to_le_bytes());
    out.extend_from_slice(b"data");
    out.extend_from_slice(&(data.len() as u32).to_le_bytes());
    out.extend_from_slice(data);
    out
}
