//! The checks a `.glb` passes before it is inlined: the binary container (header, JSON chunk,
//! BIN chunk) and the few JSON facts the page relies on. This is no glTF validator (the Khronos
//! validator is, see `docs/formats.md`); it refuses what would give a blank or broken page.

use serde_json::Value;

use crate::ViewError;

const MAGIC: &[u8; 4] = b"glTF";
const CHUNK_JSON: u32 = 0x4E4F_534A;
const CHUNK_BIN: u32 = 0x004E_4942;
const ORIGIN: &str = "the .glb bytes";

/// What the page learns from a `.glb`.
#[derive(Debug, Clone, PartialEq)]
pub struct GlbInfo {
    /// Vertices of the first mesh's first primitive (its `POSITION` accessor's `count`).
    pub vertices: u64,
    /// Morph targets of that primitive.
    pub morph_targets: usize,
    /// Keyframes of the first animation's first sampler (0 without an animation).
    pub keyframes: u64,
    /// The animation's length in seconds, `frames / fps`: the last keyframe time plus half the
    /// key spacing (triseme keys frame `n` at `(n + 0.5) / fps`); one key counts as 1/50 s more.
    /// `None` without an animation or when its time accessor lacks `min`/`max`.
    pub duration_s: Option<f64>,
}

fn error(detail: String) -> ViewError {
    ViewError::Glb { origin: ORIGIN.to_owned(), detail }
}

fn u32_at(bytes: &[u8], at: usize) -> Option<u32> {
    let word = bytes.get(at..at.checked_add(4)?)?;
    Some(u32::from_le_bytes([word[0], word[1], word[2], word[3]]))
}

/// Checks `bytes` as a `.glb` the viewer page can play and says what it holds.
///
/// Refused, with the byte offset or JSON path and the value: a header that is not `glTF`
/// version 2 or whose length is not the data's, a first chunk that is not JSON or runs past the
/// end, JSON that does not parse, an `asset.version` other than 2.x, no mesh with a `POSITION`
/// accessor, a buffer or image that refers to an external file (the page fetches nothing), and
/// a buffer without a `uri` when there is no BIN chunk.
pub fn inspect_glb(bytes: &[u8]) -> Result<GlbInfo, ViewError> {
    if bytes.len() < 12 {
        return Err(error(format!("{} bytes, fewer than the 12-byte header", bytes.len())));
    }
    if &bytes[..4] != MAGIC {
        return Err(error(format!("bytes 0..4 are {:02x?}, not the magic \"glTF\"", &bytes[..4])));
    }
    let version = u32_at(bytes, 4).unwrap_or(0);
    if version != 2 {
        return Err(error(format!("container version {version} at byte 4 (only 2 is supported)")));
    }
    let declared = u32_at(bytes, 8).unwrap_or(0);
    if u64::from(declared) != bytes.len() as u64 {
        return Err(error(format!(
            "the header at byte 8 says {declared} bytes but there are {}",
            bytes.len()
        )));
    }
    let (json, next) = chunk(bytes, 12)?;
    if json.kind != CHUNK_JSON {
        return Err(error(format!(
            "the chunk at byte 12 has type 0x{:08x}, not JSON (0x{CHUNK_JSON:08x})",
            json.kind
        )));
    }
    let has_bin = if next < bytes.len() { chunk(bytes, next)?.0.kind == CHUNK_BIN } else { false };
    let root: Value = serde_json::from_slice(json.data)
        .map_err(|e| error(format!("the JSON chunk at byte 20 does not parse: {e}")))?;
    inspect_json(&root, has_bin)
}

struct Chunk<'a> {
    kind: u32,
    data: &'a [u8],
}

/// The chunk whose header starts at `at`, and the offset after it.
fn chunk(bytes: &[u8], at: usize) -> Result<(Chunk<'_>, usize), ViewError> {
    let (Some(len), Some(kind)) = (u32_at(bytes, at), u32_at(bytes, at + 4)) else {
        return Err(error(format!(
            "the chunk header at byte {at} runs past the end ({} bytes)",
            bytes.len()
        )));
    };
    let start = at + 8;
    let end = start.checked_add(len as usize).filter(|&end| end <= bytes.len()).ok_or_else(|| {
        error(format!("the chunk at byte {at} claims {len} bytes but only {} follow", bytes.len() - start))
    })?;
    Ok((Chunk { kind, data: &bytes[start..end] }, end))
}

fn inspect_json(root: &Value, has_bin: bool) -> Result<GlbInfo, ViewError> {
    let asset_version = root.pointer("/asset/version").and_then(Value::as_str);
    match asset_version {
        Some(v) if v.starts_with("2.") => {}
        other => return Err(error(format!("asset.version is {other:?}, not 2.x"))),
    }
    for key in ["buffers", "images"] {
        for (i, item) in array(root, key).iter().enumerate() {
            match item.get("uri").and_then(Value::as_str) {
                Some(uri) if !uri.starts_with("data:") => {
                    return Err(error(format!(
                        "{key}[{i}] refers to the external file {uri:?}, which an offline page cannot load"
                    )));
                }
                None if key == "buffers" && !has_bin => {
                    return Err(error(format!("buffers[{i}] has no uri and the file has no BIN chunk")));
                }
                _ => {}
            }
        }
    }
    let primitive =
        root.pointer("/meshes/0/primitives/0").ok_or_else(|| error("it has no mesh".to_owned()))?;
    let position = primitive
        .pointer("/attributes/POSITION")
        .and_then(Value::as_u64)
        .ok_or_else(|| error("meshes[0].primitives[0] has no POSITION attribute".to_owned()))?;
    let vertices = accessor(root, position)?.get("count").and_then(Value::as_u64).ok_or_else(|| {
        error(format!("accessors[{position}] (meshes[0].primitives[0] POSITION) has no count"))
    })?;
    let morph_targets = primitive.get("targets").and_then(Value::as_array).map_or(0, Vec::len);

    let (mut keyframes, mut duration_s) = (0, None);
    if let Some(input) = root.pointer("/animations/0/samplers/0/input").and_then(Value::as_u64) {
        let times = accessor(root, input)?;
        keyframes = times.get("count").and_then(Value::as_u64).unwrap_or(0);
        let first = times.pointer("/min/0").and_then(Value::as_f64);
        let last = times.pointer("/max/0").and_then(Value::as_f64);
        if let (Some(first), Some(last)) = (first, last)
            && keyframes > 0
            && first.is_finite()
            && last.is_finite()
        {
            let half = if keyframes > 1 { (last - first) / (keyframes - 1) as f64 / 2.0 } else { 0.02 };
            duration_s = Some(last + half);
        }
    }
    Ok(GlbInfo { vertices, morph_targets, keyframes, duration_s })
}

fn array<'a>(root: &'a Value, key: &str) -> &'a [Value] {
    root.get(key).and_then(Value::as_array).map_or(&[], Vec::as_slice)
}

fn accessor(root: &Value, index: u64) -> Result<&Value, ViewError> {
    let all = array(root, "accessors");
    usize::try_from(index)
        .ok()
        .and_then(|i| all.get(i))
        .ok_or_else(|| error(format!("accessor {index} is referenced but there are {} accessors", all.len())))
}
