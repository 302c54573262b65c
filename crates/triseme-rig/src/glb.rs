//! Binary glTF (`.glb`) in and out, and adding a morph-target weight animation to a rig.
//!
//! Hand-written on `serde_json::Value` rather than a glTF crate: retargeting must keep every
//! part of a user's file it does not understand (extensions, extras, skins, materials) exactly
//! as it was, and only append buffer views, accessors and one animation; a typed glTF model
//! would drop or rewrite what it does not know. The container is 12 bytes of header and two
//! chunks, checked against the file's length before anything is allocated.

use std::collections::BTreeMap;

use serde_json::{Value, json};

use crate::RigError;
use crate::arkit::{ARKIT_NAMES, index_of};

const MAGIC: u32 = 0x4654_6C67; // "glTF"
const CHUNK_JSON: u32 = 0x4E4F_534A;
const CHUNK_BIN: u32 = 0x004E_4942;
const FLOAT: u32 = 5126;

/// A parsed `.glb`: its JSON and its binary chunk.
#[derive(Debug, Clone, PartialEq)]
pub struct Glb {
    /// The glTF JSON.
    pub json: Value,
    /// The BIN chunk (`buffers[0]` without a `uri`), if any.
    pub bin: Option<Vec<u8>>,
}

fn u32_at(bytes: &[u8], at: usize) -> Option<u32> {
    bytes.get(at..at + 4).map(|b| u32::from_le_bytes([b[0], b[1], b[2], b[3]]))
}

impl Glb {
    /// Parses `.glb` bytes; `origin` names them in errors.
    pub fn parse(bytes: &[u8], origin: &str) -> Result<Glb, RigError> {
        let err = |at: usize, reason: String| RigError::Glb { origin: origin.to_owned(), at, reason };
        if bytes.len() < 12 {
            return Err(err(0, format!("{} bytes is shorter than the 12-byte header", bytes.len())));
        }
        if u32_at(bytes, 0) != Some(MAGIC) {
            return Err(err(0, "no \"glTF\" magic (a .gltf text file? export as binary .glb)".into()));
        }
        let version = u32_at(bytes, 4).unwrap_or(0);
        if version != 2 {
            return Err(err(4, format!("glTF version {version}, only 2 is supported")));
        }
        let length = u32_at(bytes, 8).unwrap_or(0) as usize;
        if length > bytes.len() || length < 12 {
            return Err(err(8, format!("the header says {length} bytes, the file has {}", bytes.len())));
        }
        let bytes = &bytes[..length];
        let mut at = 12;
        let mut json_value = None;
        let mut bin = None;
        while at < bytes.len() {
            let (Some(len), Some(kind)) = (u32_at(bytes, at), u32_at(bytes, at + 4)) else {
                return Err(err(at, "truncated chunk header".into()));
            };
            let len = len as usize;
            let body = at + 8;
            if len > bytes.len() - body.min(bytes.len()) {
                return Err(err(at, format!("chunk of {len} bytes runs past the end of the file")));
            }
            let data = &bytes[body..body + len];
            match kind {
                CHUNK_JSON if json_value.is_none() => {
                    json_value = Some(
                        serde_json::from_slice::<Value>(data)
                            .map_err(|e| err(body, format!("the JSON chunk is not JSON: {e}")))?,
                    );
                }
                CHUNK_BIN if json_value.is_some() && bin.is_none() => bin = Some(data.to_vec()),
                CHUNK_JSON | CHUNK_BIN => return Err(err(at, "a JSON or BIN chunk out of place".into())),
                _ if json_value.is_none() => return Err(err(at, "the first chunk is not JSON".into())),
                _ => {} // Unknown chunks are to be ignored (glTF 2.0 §4.4.3).
            }
            at = body + len.div_ceil(4) * 4;
        }
        let json_value = json_value.ok_or_else(|| err(12, "no JSON chunk".into()))?;
        if !json_value.is_object() {
            return Err(err(20, "the JSON chunk is not an object".into()));
        }
        Ok(Glb { json: json_value, bin })
    }

    /// The `.glb` bytes: JSON padded with spaces, BIN with zeros, to 4 bytes.
    pub fn to_bytes(&self) -> Vec<u8> {
        let mut json_bytes = serde_json::to_vec(&self.json).expect("a JSON value serialises");
        while !json_bytes.len().is_multiple_of(4) {
            json_bytes.push(b' ');
        }
        let mut bin = self.bin.clone();
        if let Some(b) = &mut bin {
            while !b.len().is_multiple_of(4) {
                b.push(0);
            }
        }
        let total = 12 + 8 + json_bytes.len() + bin.as_ref().map_or(0, |b| 8 + b.len());
        let mut out = Vec::with_capacity(total);
        out.extend(MAGIC.to_le_bytes());
        out.extend(2u32.to_le_bytes());
        out.extend((total as u32).to_le_bytes());
        out.extend((json_bytes.len() as u32).to_le_bytes());
        out.extend(CHUNK_JSON.to_le_bytes());
        out.extend(&json_bytes);
        if let Some(b) = bin {
            out.extend((b.len() as u32).to_le_bytes());
            out.extend(CHUNK_BIN.to_le_bytes());
            out.extend(&b);
        }
        out
    }
}

/// A name map for rigs whose morph targets are not named like ARKit's: rig name → ARKit name.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct NameMap {
    /// Rig target name → ARKit blendshape index.
    pub map: BTreeMap<String, usize>,
}

impl NameMap {
    /// Parses a TOML map: a `[targets]` table of `"rig name" = "arkitName"` entries.
    pub fn parse_toml(text: &str, origin: &str) -> Result<NameMap, RigError> {
        let err = |reason: String| RigError::Map { origin: origin.to_owned(), reason };
        let value: toml::Table = text.parse().map_err(|e: toml::de::Error| err(format!("not TOML: {e}")))?;
        let mut map = BTreeMap::new();
        for (key, v) in &value {
            if key != "targets" {
                return Err(err(format!(
                    "unknown key {key:?}; the map is a [targets] table of \"rig name\" = \"arkitName\" entries"
                )));
            }
            let table = v.as_table().ok_or_else(|| err("[targets] must be a table".into()))?;
            for (rig, arkit) in table {
                let name =
                    arkit.as_str().ok_or_else(|| err(format!("targets.{rig:?}: expected a string")))?;
                let i = index_of(name).ok_or_else(|| {
                    err(format!(
                        "targets.{rig:?} = {name:?}: not an ARKit blendshape name (e.g. \"jawOpen\")"
                    ))
                })?;
                map.insert(rig.clone(), i);
            }
        }
        Ok(NameMap { map })
    }

    /// The ARKit index a rig target name drives: the map first, then the name itself.
    pub fn resolve(&self, name: &str) -> Option<usize> {
        self.map.get(name).copied().or_else(|| index_of(name))
    }
}

/// What retargeting animated.
#[derive(Debug, Clone, PartialEq)]
pub struct RetargetReport {
    /// Per animated mesh: its name (or index), targets driven, targets in all.
    pub meshes: Vec<(String, usize, usize)>,
    /// Nodes that got a weight channel.
    pub nodes: usize,
    /// Frames in the animation.
    pub frames: usize,
}

fn target_names(mesh: &Value) -> Option<Vec<String>> {
    let names = mesh.get("extras")?.get("targetNames")?.as_array()?;
    names.iter().map(|n| n.as_str().map(str::to_owned)).collect()
}

fn target_count(mesh: &Value) -> usize {
    mesh.get("primitives")
        .and_then(Value::as_array)
        .and_then(|p| p.first())
        .and_then(|p| p.get("targets"))
        .and_then(Value::as_array)
        .map_or(0, Vec::len)
}

fn push(json: &mut Value, key: &str, item: Value) -> usize {
    let obj = json.as_object_mut().expect("a glTF object");
    let arr = obj.entry(key).or_insert_with(|| Value::Array(Vec::new()));
    if !arr.is_array() {
        *arr = Value::Array(Vec::new());
    }
    let arr = arr.as_array_mut().expect("an array");
    arr.push(item);
    arr.len() - 1
}

fn append_floats(json: &mut Value, bin: &mut Vec<u8>, values: &[f32], min_max: bool) -> usize {
    while !bin.len().is_multiple_of(4) {
        bin.push(0);
    }
    let offset = bin.len();
    for v in values {
        bin.extend(v.to_le_bytes());
    }
    let view =
        push(json, "bufferViews", json!({"buffer": 0, "byteOffset": offset, "byteLength": 4 * values.len()}));
    let mut accessor =
        json!({"bufferView": view, "componentType": FLOAT, "count": values.len(), "type": "SCALAR"});
    if min_max {
        let min = values.iter().copied().fold(f32::INFINITY, f32::min);
        let max = values.iter().copied().fold(f32::NEG_INFINITY, f32::max);
        accessor["min"] = json!([min]);
        accessor["max"] = json!([max]);
    }
    push(json, "accessors", accessor)
}

/// Adds an animation named `name` to `rig`: for every mesh whose morph targets carry ARKit names
/// (`mesh.extras.targetNames`, resolved through `map`), the weights of `frames` (52 ARKit
/// weights per frame, sampled at `times`, strictly increasing) on every node that shows it.
/// Targets without an ARKit name get weight 0. `origin` names the rig in errors.
pub fn add_weight_animation(
    rig: &mut Glb,
    origin: &str,
    map: &NameMap,
    times: &[f32],
    frames: &[[f32; 52]],
    name: &str,
) -> Result<RetargetReport, RigError> {
    let rig_err = |reason: String| RigError::Rig { origin: origin.to_owned(), reason };
    if times.is_empty() || times.len() != frames.len() {
        return Err(RigError::Invalid(format!(
            "the animation has {} times for {} frames (need at least one frame)",
            times.len(),
            frames.len()
        )));
    }
    if times.windows(2).any(|w| w[1] <= w[0] || w[1].is_nan()) || times.iter().any(|t| !t.is_finite()) {
        return Err(RigError::Invalid("animation times must be finite and strictly increasing".into()));
    }
    // Which meshes, with which target → ARKit index.
    let meshes = rig.json.get("meshes").and_then(Value::as_array).cloned().unwrap_or_default();
    let mut animated: Vec<(usize, Vec<Option<usize>>)> = Vec::new();
    let mut unnamed = Vec::new();
    for (m, mesh) in meshes.iter().enumerate() {
        let count = target_count(mesh);
        if count == 0 {
            continue;
        }
        let Some(names) = target_names(mesh) else {
            unnamed.push(m);
            continue;
        };
        if names.len() != count {
            return Err(rig_err(format!(
                "mesh {m} has {count} morph targets but {} names in extras.targetNames",
                names.len()
            )));
        }
        let resolved: Vec<Option<usize>> = names.iter().map(|n| map.resolve(n)).collect();
        if resolved.iter().any(Option::is_some) {
            animated.push((m, resolved));
        }
    }
    if animated.is_empty() {
        let what = if meshes.is_empty() {
            "the rig has no meshes".to_owned()
        } else if !unnamed.is_empty() {
            format!("mesh {} has morph targets without extras.targetNames", unnamed[0])
        } else {
            "no morph target is named like an ARKit blendshape".to_owned()
        };
        return Err(rig_err(format!(
            "{what}; nothing to animate (name the targets like ARKit's, e.g. jawOpen, or give a --map with a [targets] table)"
        )));
    }
    let nodes = rig.json.get("nodes").and_then(Value::as_array).cloned().unwrap_or_default();
    let users = |m: usize| -> Vec<usize> {
        nodes
            .iter()
            .enumerate()
            .filter(|(_, n)| n.get("mesh").and_then(Value::as_u64) == Some(m as u64))
            .map(|(i, _)| i)
            .collect()
    };
    if animated.iter().all(|(m, _)| users(*m).is_empty()) {
        return Err(rig_err(
            "no node shows the meshes with ARKit-named targets, so none can be animated".into(),
        ));
    }
    // The binary buffer: buffers[0] stored in the BIN chunk (created when the rig has none).
    let buffers_len = rig.json.get("buffers").and_then(Value::as_array).map_or(0, Vec::len);
    if buffers_len == 0 {
        push(&mut rig.json, "buffers", json!({"byteLength": 0}));
        rig.bin = Some(Vec::new());
    } else if rig.json["buffers"][0].get("uri").is_some() || rig.bin.is_none() {
        return Err(rig_err(
            "buffers[0] is an external file, not the .glb's BIN chunk; re-export the rig as a self-contained .glb".into(),
        ));
    }
    let mut bin = rig.bin.take().unwrap_or_default();
    let input = append_floats(&mut rig.json, &mut bin, times, true);
    let mut samplers = Vec::new();
    let mut channels = Vec::new();
    let mut report = RetargetReport { meshes: Vec::new(), nodes: 0, frames: frames.len() };
    for (m, resolved) in &animated {
        let node_ids = users(*m);
        if node_ids.is_empty() {
            continue;
        }
        let mut values = Vec::with_capacity(frames.len() * resolved.len());
        for f in frames {
            values.extend(resolved.iter().map(|r| r.map_or(0.0, |i| f[i].clamp(0.0, 1.0))));
        }
        let output = append_floats(&mut rig.json, &mut bin, &values, false);
        samplers.push(json!({"input": input, "output": output, "interpolation": "LINEAR"}));
        let sampler = samplers.len() - 1;
        for n in &node_ids {
            channels.push(json!({"sampler": sampler, "target": {"node": n, "path": "weights"}}));
        }
        report.nodes += node_ids.len();
        let mesh_name =
            meshes[*m].get("name").and_then(Value::as_str).map_or_else(|| format!("mesh {m}"), str::to_owned);
        report.meshes.push((mesh_name, resolved.iter().filter(|r| r.is_some()).count(), resolved.len()));
    }
    while !bin.len().is_multiple_of(4) {
        bin.push(0);
    }
    rig.json["buffers"][0]["byteLength"] = json!(bin.len());
    rig.bin = Some(bin);
    push(&mut rig.json, "animations", json!({"name": name, "samplers": samplers, "channels": channels}));
    Ok(report)
}

/// The ARKit names a rig's morph targets resolve to, per mesh (for reports and tests).
pub fn arkit_targets(rig: &Glb, map: &NameMap) -> Vec<(usize, Vec<&'static str>)> {
    let meshes = rig.json.get("meshes").and_then(Value::as_array).cloned().unwrap_or_default();
    meshes
        .iter()
        .enumerate()
        .filter_map(|(m, mesh)| {
            let names = target_names(mesh)?;
            let found: Vec<&'static str> =
                names.iter().filter_map(|n| map.resolve(n)).map(|i| ARKIT_NAMES[i]).collect();
            (!found.is_empty()).then_some((m, found))
        })
        .collect()
}
