//! glTF 2.0 binary (`.glb`) output: one mesh whose morph targets are a linear model's basis and
//! one animation whose keyframes are the model's coefficients.
//!
//! The JSON is written from private `serde` structs through `serde_json` rather than with the
//! `gltf-json` crate: the subset of glTF we write is small (one buffer, one mesh, one node, one
//! animation), plain structs fix the key order and so the bytes, and `extras.targetNames` needs
//! no `raw_value` feature. What the file holds is specified in `docs/formats.md`.

use std::io::Write;
use std::path::Path;

use serde::Serialize;

use crate::{FormatError, FormatErrorKind, MEMORY_ORIGIN, atomic};

/// `asset.generator` of every file written here.
pub const GLTF_GENERATOR: &str = "triseme";

const GLB_MAGIC: u32 = 0x4654_6C67; // "glTF"
const GLB_VERSION: u32 = 2;
const CHUNK_JSON: u32 = 0x4E4F_534A; // "JSON"
const CHUNK_BIN: u32 = 0x004E_4942; // "BIN\0"
const GLB_HEADER_LEN: usize = 12;
const CHUNK_HEADER_LEN: usize = 8;

const FLOAT: u32 = 5126;
const UNSIGNED_SHORT: u32 = 5123;
const UNSIGNED_INT: u32 = 5125;
const ARRAY_BUFFER: u32 = 34962;
const ELEMENT_ARRAY_BUFFER: u32 = 34963;

/// The normal given to a vertex that no triangle with a non-zero area touches: `+z`, towards
/// the viewer in glTF's convention.
pub const FALLBACK_NORMAL: [f32; 3] = [0.0, 0.0, 1.0];

/// What a `.glb` holds, as plain borrowed data. Coordinates are in glTF's convention: metres,
/// `+y` up, `+z` towards the viewer, counter-clockwise front faces.
///
/// Vertex `i` of frame `t` is shown at
/// `positions[i] + Σₖ weights[t·K + k] · targets[k][i]` with `K = targets.len()`.
#[derive(Debug, Clone, Copy)]
pub struct GlbScene<'a> {
    /// The rest (mean) mesh, one position per vertex.
    pub positions: &'a [[f32; 3]],
    /// Triangles as 0-based vertex indices.
    pub triangles: &'a [[u32; 3]],
    /// Morph targets: one displacement per vertex each (zero outside the animated region), one
    /// target per model component.
    pub targets: &'a [Vec<[f32; 3]>],
    /// One name per target (written to `mesh.extras.targetNames`).
    pub target_names: &'a [String],
    /// Per-frame target weights, `T × K` row-major. Empty (with any `K`) writes no animation.
    pub weights: &'a [f32],
    /// Frames per second of `weights` (finite, above 0).
    pub fps: f64,
    /// The name of the node and of the mesh, if any.
    pub name: Option<&'a str>,
}

impl GlbScene<'_> {
    /// The number of animation frames `T` (0 when there are no targets).
    pub fn frames(&self) -> usize {
        self.weights.len().checked_div(self.targets.len()).unwrap_or(0)
    }
}

/// The time of keyframe `n`: the centre of frame `n`, `(n + 0.5) / fps` seconds, the same
/// convention as the animation stage's frames (frame `n` covers `[n/fps, (n+1)/fps)`).
pub fn keyframe_time(n: usize, fps: f64) -> f64 {
    (n as f64 + 0.5) / fps
}

/// Writes `scene` as a `.glb` to `path` atomically. The scene is checked first, so an invalid
/// one never touches the disk.
pub fn write_glb(path: &Path, scene: &GlbScene<'_>) -> Result<(), FormatError> {
    let origin = path.display().to_string();
    let bytes = glb_bytes(scene).map_err(|e| e.with_origin(&origin))?;
    atomic::write_with(path, |w| w.write_all(&bytes)).map_err(|e| FormatError::io(path, e))
}

/// Writes `scene` as a `.glb` to `w`.
pub fn write_glb_to(w: &mut dyn Write, scene: &GlbScene<'_>) -> Result<(), FormatError> {
    let bytes = glb_bytes(scene)?;
    w.write_all(&bytes).map_err(FormatError::from)
}

/// The `.glb` bytes of `scene`, after checking it: every value finite, at least one vertex and
/// one triangle, every index in range, one name and one displacement per vertex for each
/// target, `weights` a whole number of `K`-wide rows, `fps` above 0, and keyframe times that
/// stay strictly increasing in `f32`.
pub fn glb_bytes(scene: &GlbScene<'_>) -> Result<Vec<u8>, FormatError> {
    validate(scene)?;
    let n = scene.positions.len();
    let k = scene.targets.len();
    let frames = scene.frames();

    let mut bin = Bin::default();
    let mut accessors = Vec::new();

    let (pmin, pmax) = bounds(scene.positions);
    let position = bin.push_vec3(&mut accessors, scene.positions, Some(ARRAY_BUFFER), Some((pmin, pmax)));
    let normals = vertex_normals(scene.positions, scene.triangles);
    let normal = bin.push_vec3(&mut accessors, &normals, Some(ARRAY_BUFFER), None);
    let indices = bin.push_indices(&mut accessors, scene.triangles, n);
    let mut targets = Vec::with_capacity(k);
    for target in scene.targets {
        let (tmin, tmax) = bounds(target);
        let acc = bin.push_vec3(&mut accessors, target, Some(ARRAY_BUFFER), Some((tmin, tmax)));
        targets.push(TargetJson { position: acc });
    }

    let mut animations = Vec::new();
    if frames > 0 {
        let times: Vec<f32> = (0..frames).map(|t| keyframe_time(t, scene.fps) as f32).collect();
        let (first, last) = (times[0], times[frames - 1]);
        let input = bin.push_scalars(&mut accessors, &times, Some((first, last)));
        let output = bin.push_scalars(&mut accessors, scene.weights, None);
        animations.push(AnimationJson {
            name: scene.name,
            channels: [ChannelJson { sampler: 0, target: ChannelTarget { node: 0, path: "weights" } }],
            samplers: [SamplerJson { input, interpolation: "LINEAR", output }],
        });
    }

    let root = Root {
        asset: Asset { generator: GLTF_GENERATOR, version: "2.0" },
        scene: 0,
        scenes: [SceneJson { nodes: [0] }],
        nodes: [NodeJson { name: scene.name, mesh: 0 }],
        meshes: [MeshJson {
            name: scene.name,
            primitives: [PrimitiveJson {
                attributes: Attributes { position, normal },
                indices,
                mode: 4,
                targets,
            }],
            weights: vec![0.0; k],
            extras: (k > 0).then_some(MeshExtras { target_names: scene.target_names }),
        }],
        animations,
        accessors,
        buffer_views: bin.views,
        buffers: [BufferJson { byte_length: bin.data.len() }],
    };
    let mut json = serde_json::to_vec(&root).map_err(|e| unrepresentable(format!("the glTF JSON: {e}")))?;
    while !json.len().is_multiple_of(4) {
        json.push(b' ');
    }
    let total = GLB_HEADER_LEN + 2 * CHUNK_HEADER_LEN + json.len() + bin.data.len();
    let total32 = u32::try_from(total)
        .map_err(|_| unrepresentable(format!("a .glb of {total} bytes (the format's limit is 4 GiB)")))?;
    let mut out = Vec::with_capacity(total);
    for word in [GLB_MAGIC, GLB_VERSION, total32] {
        out.extend_from_slice(&word.to_le_bytes());
    }
    // Both chunk lengths are below `total`, which fits in u32.
    out.extend_from_slice(&(json.len() as u32).to_le_bytes());
    out.extend_from_slice(&CHUNK_JSON.to_le_bytes());
    out.extend_from_slice(&json);
    out.extend_from_slice(&(bin.data.len() as u32).to_le_bytes());
    out.extend_from_slice(&CHUNK_BIN.to_le_bytes());
    out.extend_from_slice(&bin.data);
    debug_assert_eq!(out.len(), total);
    Ok(out)
}

fn unrepresentable(detail: String) -> FormatError {
    FormatError::new(MEMORY_ORIGIN, None, FormatErrorKind::Unrepresentable { detail })
}

fn shape(shape: Vec<usize>, detail: String) -> FormatError {
    FormatError::new(MEMORY_ORIGIN, None, FormatErrorKind::Shape { shape, detail })
}

fn non_finite(what: String, value: f32) -> FormatError {
    FormatError::new(MEMORY_ORIGIN, None, FormatErrorKind::NonFinite { what, value: f64::from(value) })
}

const AXES: [&str; 3] = ["x", "y", "z"];

fn check_vec3s(values: &[[f32; 3]], what: impl Fn(usize) -> String) -> Result<(), FormatError> {
    for (i, v) in values.iter().enumerate() {
        if let Some(axis) = v.iter().position(|x| !x.is_finite()) {
            return Err(non_finite(format!("{} coordinate {}", what(i), AXES[axis]), v[axis]));
        }
    }
    Ok(())
}

fn validate(scene: &GlbScene<'_>) -> Result<(), FormatError> {
    let n = scene.positions.len();
    let k = scene.targets.len();
    if n == 0 {
        return Err(shape(vec![0, 3], "the mesh has no vertices".to_owned()));
    }
    // Indices must stay below the index type's maximum, which glTF reserves.
    if u32::try_from(n).is_err() {
        return Err(unrepresentable(format!("a mesh of {n} vertices (glTF indices are u32)")));
    }
    if scene.triangles.is_empty() {
        return Err(shape(vec![0, 3], "the mesh has no triangles".to_owned()));
    }
    check_vec3s(scene.positions, |i| format!("vertex {i} (0-based)"))?;
    for (t, tri) in scene.triangles.iter().enumerate() {
        if let Some(corner) = tri.iter().position(|&i| i as usize >= n) {
            return Err(FormatError::new(
                MEMORY_ORIGIN,
                None,
                FormatErrorKind::FaceIndex {
                    index: i64::from(tri[corner]),
                    detail: format!(
                        "triangle {t} corner {corner} (0-based) is out of range for {n} vertices"
                    ),
                },
            ));
        }
    }
    for (j, target) in scene.targets.iter().enumerate() {
        if target.len() != n {
            return Err(shape(
                vec![target.len(), 3],
                format!("morph target {j} has {} displacements for a mesh of {n} vertices", target.len()),
            ));
        }
        check_vec3s(target, |i| format!("morph target {j} vertex {i} (0-based)"))?;
    }
    if scene.target_names.len() != k {
        return Err(shape(
            vec![scene.target_names.len()],
            format!("{} target names for {k} morph targets", scene.target_names.len()),
        ));
    }
    if k == 0 {
        if !scene.weights.is_empty() {
            return Err(shape(
                vec![scene.weights.len()],
                "weights given for a mesh without morph targets".to_owned(),
            ));
        }
        return Ok(());
    }
    if !scene.weights.len().is_multiple_of(k) {
        return Err(shape(
            vec![scene.weights.len()],
            format!("{} weights are not a whole number of frames of {k} morph targets", scene.weights.len()),
        ));
    }
    for (i, w) in scene.weights.iter().enumerate() {
        if !w.is_finite() {
            return Err(non_finite(format!("weight of frame {} target {}", i / k, i % k), *w));
        }
    }
    let frames = scene.frames();
    if frames == 0 {
        return Ok(());
    }
    if !scene.fps.is_finite() {
        return Err(FormatError::new(
            MEMORY_ORIGIN,
            None,
            FormatErrorKind::NonFinite { what: "fps".to_owned(), value: scene.fps },
        ));
    }
    if scene.fps <= 0.0 {
        return Err(unrepresentable(format!("an animation at {} fps (it must be above 0)", scene.fps)));
    }
    let mut previous = f32::NEG_INFINITY;
    for t in 0..frames {
        let time = keyframe_time(t, scene.fps) as f32;
        if !time.is_finite() || time <= previous {
            return Err(unrepresentable(format!(
                "keyframe {t} at {time} s after {previous} s: {frames} frames at {} fps do not have \
                 distinct f32 times",
                scene.fps
            )));
        }
        previous = time;
    }
    Ok(())
}

/// Component-wise minimum and maximum (the input is non-empty and finite).
fn bounds(values: &[[f32; 3]]) -> ([f32; 3], [f32; 3]) {
    let mut lo = [f32::INFINITY; 3];
    let mut hi = [f32::NEG_INFINITY; 3];
    for v in values {
        for a in 0..3 {
            lo[a] = lo[a].min(v[a]);
            hi[a] = hi[a].max(v[a]);
        }
    }
    (lo, hi)
}

/// Area-weighted vertex normals (the sum of the unnormalised face normals around each vertex),
/// unit length; [`FALLBACK_NORMAL`] where that sum vanishes.
pub fn vertex_normals(positions: &[[f32; 3]], triangles: &[[u32; 3]]) -> Vec<[f32; 3]> {
    let mut sums = vec![[0.0f64; 3]; positions.len()];
    let p = |i: u32| positions[i as usize].map(f64::from);
    for tri in triangles {
        let [a, b, c] = tri.map(p);
        let u = [b[0] - a[0], b[1] - a[1], b[2] - a[2]];
        let v = [c[0] - a[0], c[1] - a[1], c[2] - a[2]];
        let n = [u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]];
        for &i in tri {
            for a in 0..3 {
                sums[i as usize][a] += n[a];
            }
        }
    }
    sums.iter()
        .map(|s| {
            let len = (s[0] * s[0] + s[1] * s[1] + s[2] * s[2]).sqrt();
            // Below this, the f32 direction of the normalised sum is noise.
            if len > 1e-30 && len.is_finite() { s.map(|x| (x / len) as f32) } else { FALLBACK_NORMAL }
        })
        .collect()
}

/// The binary chunk under construction, with its buffer views.
#[derive(Default)]
struct Bin {
    data: Vec<u8>,
    views: Vec<BufferViewJson>,
}

impl Bin {
    /// Appends `bytes` as a new 4-byte aligned buffer view; returns its index.
    fn push_view(&mut self, bytes: impl IntoIterator<Item = u8>, target: Option<u32>) -> usize {
        let offset = self.data.len();
        self.data.extend(bytes);
        let length = self.data.len() - offset;
        while !self.data.len().is_multiple_of(4) {
            self.data.push(0);
        }
        self.views.push(BufferViewJson { buffer: 0, byte_offset: offset, byte_length: length, target });
        self.views.len() - 1
    }

    fn push_vec3(
        &mut self,
        accessors: &mut Vec<AccessorJson>,
        values: &[[f32; 3]],
        target: Option<u32>,
        minmax: Option<([f32; 3], [f32; 3])>,
    ) -> usize {
        let view = self.push_view(values.iter().flatten().flat_map(|x| x.to_le_bytes()), target);
        accessors.push(AccessorJson {
            buffer_view: view,
            component_type: FLOAT,
            count: values.len(),
            kind: "VEC3",
            min: minmax.map(|(lo, _)| lo.to_vec()),
            max: minmax.map(|(_, hi)| hi.to_vec()),
        });
        accessors.len() - 1
    }

    fn push_scalars(
        &mut self,
        accessors: &mut Vec<AccessorJson>,
        values: &[f32],
        minmax: Option<(f32, f32)>,
    ) -> usize {
        let view = self.push_view(values.iter().flat_map(|x| x.to_le_bytes()), None);
        accessors.push(AccessorJson {
            buffer_view: view,
            component_type: FLOAT,
            count: values.len(),
            kind: "SCALAR",
            min: minmax.map(|(lo, _)| vec![lo]),
            max: minmax.map(|(_, hi)| vec![hi]),
        });
        accessors.len() - 1
    }

    /// Indices as u16 when every index fits below u16's reserved maximum, else u32.
    fn push_indices(&mut self, accessors: &mut Vec<AccessorJson>, triangles: &[[u32; 3]], n: usize) -> usize {
        let flat = triangles.iter().flatten();
        let (view, component_type) = if n <= usize::from(u16::MAX) {
            let bytes = flat.flat_map(|&i| (i as u16).to_le_bytes());
            (self.push_view(bytes, Some(ELEMENT_ARRAY_BUFFER)), UNSIGNED_SHORT)
        } else {
            let bytes = flat.flat_map(|&i| i.to_le_bytes());
            (self.push_view(bytes, Some(ELEMENT_ARRAY_BUFFER)), UNSIGNED_INT)
        };
        accessors.push(AccessorJson {
            buffer_view: view,
            component_type,
            count: triangles.len() * 3,
            kind: "SCALAR",
            min: None,
            max: None,
        });
        accessors.len() - 1
    }
}

// The glTF JSON, in the key order it is written.

#[derive(Serialize)]
struct Root<'a> {
    asset: Asset,
    scene: usize,
    scenes: [SceneJson; 1],
    nodes: [NodeJson<'a>; 1],
    meshes: [MeshJson<'a>; 1],
    #[serde(skip_serializing_if = "Vec::is_empty")]
    animations: Vec<AnimationJson<'a>>,
    accessors: Vec<AccessorJson>,
    #[serde(rename = "bufferViews")]
    buffer_views: Vec<BufferViewJson>,
    buffers: [BufferJson; 1],
}

#[derive(Serialize)]
struct Asset {
    generator: &'static str,
    version: &'static str,
}

#[derive(Serialize)]
struct SceneJson {
    nodes: [usize; 1],
}

#[derive(Serialize)]
struct NodeJson<'a> {
    #[serde(skip_serializing_if = "Option::is_none")]
    name: Option<&'a str>,
    mesh: usize,
}

#[derive(Serialize)]
struct MeshJson<'a> {
    #[serde(skip_serializing_if = "Option::is_none")]
    name: Option<&'a str>,
    primitives: [PrimitiveJson; 1],
    #[serde(skip_serializing_if = "Vec::is_empty")]
    weights: Vec<f32>,
    #[serde(skip_serializing_if = "Option::is_none")]
    extras: Option<MeshExtras<'a>>,
}

#[derive(Serialize)]
struct MeshExtras<'a> {
    #[serde(rename = "targetNames")]
    target_names: &'a [String],
}

#[derive(Serialize)]
struct PrimitiveJson {
    attributes: Attributes,
    indices: usize,
    mode: u32,
    #[serde(skip_serializing_if = "Vec::is_empty")]
    targets: Vec<TargetJson>,
}

#[derive(Serialize)]
struct Attributes {
    #[serde(rename = "POSITION")]
    position: usize,
    #[serde(rename = "NORMAL")]
    normal: usize,
}

#[derive(Serialize)]
struct TargetJson {
    #[serde(rename = "POSITION")]
    position: usize,
}

#[derive(Serialize)]
struct AnimationJson<'a> {
    #[serde(skip_serializing_if = "Option::is_none")]
    name: Option<&'a str>,
    channels: [ChannelJson; 1],
    samplers: [SamplerJson; 1],
}

#[derive(Serialize)]
struct ChannelJson {
    sampler: usize,
    target: ChannelTarget,
}

#[derive(Serialize)]
struct ChannelTarget {
    node: usize,
    path: &'static str,
}

#[derive(Serialize)]
struct SamplerJson {
    input: usize,
    interpolation: &'static str,
    output: usize,
}

#[derive(Serialize)]
struct AccessorJson {
    #[serde(rename = "bufferView")]
    buffer_view: usize,
    #[serde(rename = "componentType")]
    component_type: u32,
    count: usize,
    #[serde(rename = "type")]
    kind: &'static str,
    #[serde(skip_serializing_if = "Option::is_none")]
    min: Option<Vec<f32>>,
    #[serde(skip_serializing_if = "Option::is_none")]
    max: Option<Vec<f32>>,
}

#[derive(Serialize)]
struct BufferViewJson {
    buffer: usize,
    #[serde(rename = "byteOffset")]
    byte_offset: usize,
    #[serde(rename = "byteLength")]
    byte_length: usize,
    #[serde(skip_serializing_if = "Option::is_none")]
    target: Option<u32>,
}

#[derive(Serialize)]
struct BufferJson {
    #[serde(rename = "byteLength")]
    byte_length: usize,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn normals_of_a_square_face_the_viewer() {
        let positions = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [1.0, 1.0, 0.0], [0.0, 1.0, 0.0], [5.0, 5.0, 5.0]];
        let normals = vertex_normals(&positions, &[[0, 1, 2], [0, 2, 3]]);
        for n in &normals[..4] {
            assert_eq!(*n, [0.0, 0.0, 1.0]);
        }
        // An unused vertex gets the fallback.
        assert_eq!(normals[4], FALLBACK_NORMAL);
        // A degenerate triangle contributes nothing.
        let normals = vertex_normals(&positions, &[[0, 1, 1]]);
        assert_eq!(normals[0], FALLBACK_NORMAL);
    }

    #[test]
    fn keyframes_are_frame_centres() {
        assert_eq!(keyframe_time(0, 25.0), 0.02);
        assert_eq!(keyframe_time(3, 2.0), 1.75);
    }
}
