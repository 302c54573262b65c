//! The model bundle container: one versioned binary file.
//!
//! Layout (all integers little-endian):
//!
//! | bytes | content |
//! |---|---|
//! | 0..8 | magic `TRISEME\x1a` (`\x1a` stops text tools, as in PNG) |
//! | 8..12 | format version (`u32`), currently [`FORMAT_VERSION`] |
//! | 12..16 | reserved flags (`u32`, 0) |
//! | 16..24 | payload length in bytes (`u64`) |
//! | 24..56 | SHA-256 of the payload |
//! | 56.. | payload: the model, encoded with bincode 2 (serde, standard configuration) |
//!
//! The payload is this module's own private data type per format version (version 2: the model's
//! parts; version 3: those followed by the target predictor), converted to and from
//! [`Model`]; `Model` itself is not serialised, so it can evolve without a format break.
//!
//! Reading checks, in order: length of the header, magic, version, that the payload length
//! matches the file exactly (truncated or padded files are refused), the checksum, and only
//! then decodes — with a bincode allocation limit ([`MAX_PAYLOAD`]), so a crafted file cannot
//! make the decoder allocate gigabytes. Writing is atomic (temporary file + rename).

use std::path::Path;

use std::collections::BTreeMap;

use serde::de::DeserializeOwned;
use serde::{Deserialize, Serialize};
use sha2::{Digest, Sha256};
use triseme_animation::Expression;
use triseme_core::{Matrix, Phoneme, VisemeTable};
use triseme_lexicon::DurationModel;
use triseme_pca::Pca;
use triseme_registration::Registrar;
use triseme_selection::TriphoneDb;
use triseme_viseme_model::{Coding, StarAxes};
use triseme_window::WindowModel;

use crate::model::{LleSummary, Model, QuartetSource, ThinningSummary};

/// The first eight bytes of every bundle.
pub const MAGIC: [u8; 8] = *b"TRISEME\x1a";
/// The bundle format this build writes. Version 3 appends the learned target trajectory
/// predictor after the version-2 model; version 2 is still read ([`READ_VERSIONS`]).
pub const FORMAT_VERSION: u32 = 3;
/// Every bundle format this build reads.
pub const READ_VERSIONS: [u32; 2] = [2, 3];
/// Size of the fixed header.
pub const HEADER_LEN: usize = 56;
/// The largest payload this build decodes (and the decoder's allocation limit): 1 GiB.
pub const MAX_PAYLOAD: u64 = 1 << 30;

/// Why a bundle could not be read or written.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum BundleError {
    /// The file could not be read or written.
    #[error("{path}: {source}")]
    Io {
        /// The bundle's path.
        path: String,
        /// The I/O error.
        source: std::io::Error,
    },
    /// Shorter than the header.
    #[error("{path}: not a triseme model: {len} bytes is shorter than the {HEADER_LEN}-byte header")]
    TooShort {
        /// The bundle's path.
        path: String,
        /// File length.
        len: usize,
    },
    /// Wrong magic number.
    #[error("{path}: not a triseme model (magic number {found:02x?}, expected {MAGIC:02x?})")]
    BadMagic {
        /// The bundle's path.
        path: String,
        /// The first eight bytes.
        found: [u8; 8],
    },
    /// Written by another format version.
    #[error(
        "{path}: model format version {found}, this build reads versions 2 and {FORMAT_VERSION}; rebuild the model with `triseme build`"
    )]
    Version {
        /// The bundle's path.
        path: String,
        /// The version in the file.
        found: u32,
    },
    /// Payload length does not match the file.
    #[error(
        "{path}: header says the payload has {declared} bytes but the file holds {actual} (truncated or corrupted)"
    )]
    Length {
        /// The bundle's path.
        path: String,
        /// Length in the header.
        declared: u64,
        /// Bytes after the header.
        actual: u64,
    },
    /// The reserved header field (bytes 12..16) is not 0.
    #[error(
        "{path}: reserved header bytes 12..16 hold 0x{found:08x}, expected 0 (a damaged file, or one from a newer triseme); rebuild the model with `triseme build`"
    )]
    Reserved {
        /// The file.
        path: String,
        /// The field's value.
        found: u32,
    },
    /// The path is not a regular file.
    #[error("{path}: {what}, not a regular file; give the path of a model file")]
    NotAFile {
        /// The path.
        path: String,
        /// What it is.
        what: &'static str,
    },
    /// Payload larger than this build accepts.
    #[error("{path}: payload of {declared} bytes exceeds the {MAX_PAYLOAD}-byte limit")]
    TooLarge {
        /// The bundle's path.
        path: String,
        /// Length in the header.
        declared: u64,
    },
    /// Checksum mismatch.
    #[error("{path}: checksum mismatch (the file is corrupted)")]
    Checksum {
        /// The bundle's path.
        path: String,
    },
    /// The payload does not decode.
    #[error(
        "{path}: model payload does not decode: {reason}; a model written by another version of triseme must be rebuilt with `triseme build`"
    )]
    Decode {
        /// The bundle's path.
        path: String,
        /// The decoder's message.
        reason: String,
    },
    /// The payload decodes, but its parts disagree (a crafted or mixed-up bundle).
    #[error("{path}: the model is inconsistent: {reason}; rebuild it with `triseme build`")]
    Inconsistent {
        /// The bundle's path.
        path: String,
        /// What disagrees.
        reason: String,
    },
    /// The model does not encode (a bug).
    #[error("model does not encode: {0}")]
    Encode(String),
}

fn config() -> impl bincode::config::Config {
    bincode::config::standard().with_limit::<{ MAX_PAYLOAD as usize }>()
}

/// The decoder's allocation limit for a payload of `len` bytes: the smallest of 16 MiB,
/// 256 MiB and [`MAX_PAYLOAD`] that is at least 16 × `len`. bincode counts the bytes a length
/// prefix claims, and a varint-encoded integer claims up to 8 bytes of memory per byte of
/// payload, so 16× covers every genuine model; a crafted small file can then make the decoder
/// request at most 16 MiB, not 1 GiB.
pub fn decode_limit(len: usize) -> u64 {
    let need = (len as u64).saturating_mul(16);
    if need <= SMALL_LIMIT {
        SMALL_LIMIT
    } else if need <= MEDIUM_LIMIT {
        MEDIUM_LIMIT
    } else {
        MAX_PAYLOAD
    }
}

const SMALL_LIMIT: u64 = 16 << 20;
const MEDIUM_LIMIT: u64 = 256 << 20;

fn decode_payload<T: DeserializeOwned>(payload: &[u8]) -> Result<(T, usize), String> {
    use bincode::config::standard;
    let limit = decode_limit(payload.len());
    let result = if limit == SMALL_LIMIT {
        bincode::serde::decode_from_slice(payload, standard().with_limit::<{ SMALL_LIMIT as usize }>())
    } else if limit == MEDIUM_LIMIT {
        bincode::serde::decode_from_slice(payload, standard().with_limit::<{ MEDIUM_LIMIT as usize }>())
    } else {
        bincode::serde::decode_from_slice(payload, config())
    };
    result.map_err(|e| match e {
        bincode::error::DecodeError::UnexpectedEnd { .. } => {
            "the payload ends before the model does (crafted or damaged)".to_owned()
        }
        bincode::error::DecodeError::LimitExceeded => {
            format!("a length in the payload claims more than the {limit}-byte decoding limit")
        }
        other => other.to_string(),
    })
}

/// Encodes `value` as a complete bundle (header + payload) of the current format version.
pub fn encode<T: Serialize>(value: &T) -> Result<Vec<u8>, BundleError> {
    encode_version(value, FORMAT_VERSION)
}

/// Encodes `value` as a bundle that declares format `version` (for writing the payload layout
/// of an older version, as the compatibility tests do).
pub fn encode_version<T: Serialize>(value: &T, version: u32) -> Result<Vec<u8>, BundleError> {
    let payload =
        bincode::serde::encode_to_vec(value, config()).map_err(|e| BundleError::Encode(e.to_string()))?;
    let mut out = Vec::with_capacity(HEADER_LEN + payload.len());
    out.extend_from_slice(&MAGIC);
    out.extend_from_slice(&version.to_le_bytes());
    out.extend_from_slice(&0u32.to_le_bytes());
    out.extend_from_slice(&(payload.len() as u64).to_le_bytes());
    out.extend_from_slice(&Sha256::digest(&payload));
    out.extend_from_slice(&payload);
    Ok(out)
}

/// Decodes a complete bundle of the current format version; `path` names it in errors.
pub fn decode<T: DeserializeOwned>(bytes: &[u8], path: &str) -> Result<T, BundleError> {
    decode_as(bytes, path, |v| v == FORMAT_VERSION)
}

/// The format version a bundle's header declares (`None` when the bytes are too short or
/// not a bundle).
pub fn version_of(bytes: &[u8]) -> Option<u32> {
    (bytes.len() >= HEADER_LEN && bytes[0..8] == MAGIC)
        .then(|| u32::from_le_bytes(bytes[8..12].try_into().expect("4 bytes")))
}

/// Decodes a complete bundle whose version `accept` allows; `path` names it in errors.
pub fn decode_as<T: DeserializeOwned>(
    bytes: &[u8],
    path: &str,
    accept: impl Fn(u32) -> bool,
) -> Result<T, BundleError> {
    let path = path.to_owned();
    if bytes.len() < HEADER_LEN {
        return Err(BundleError::TooShort { path, len: bytes.len() });
    }
    let found: [u8; 8] = bytes[0..8].try_into().expect("8 bytes");
    if found != MAGIC {
        return Err(BundleError::BadMagic { path, found });
    }
    let version = u32::from_le_bytes(bytes[8..12].try_into().expect("4 bytes"));
    if !accept(version) {
        return Err(BundleError::Version { path, found: version });
    }
    let reserved = u32::from_le_bytes(bytes[12..16].try_into().expect("4 bytes"));
    if reserved != 0 {
        return Err(BundleError::Reserved { path, found: reserved });
    }
    let declared = u64::from_le_bytes(bytes[16..24].try_into().expect("8 bytes"));
    let payload = &bytes[HEADER_LEN..];
    if declared > MAX_PAYLOAD {
        return Err(BundleError::TooLarge { path, declared });
    }
    if declared != payload.len() as u64 {
        return Err(BundleError::Length { path, declared, actual: payload.len() as u64 });
    }
    if Sha256::digest(payload).as_slice() != &bytes[24..56] {
        return Err(BundleError::Checksum { path });
    }
    let (value, used) =
        decode_payload(payload).map_err(|reason| BundleError::Decode { path: path.clone(), reason })?;
    if used != payload.len() {
        return Err(BundleError::Decode {
            path,
            reason: format!("{} trailing bytes after the model", payload.len() - used),
        });
    }
    Ok(value)
}

/// Writes `value` to `path` as a bundle, atomically.
pub fn write<T: Serialize>(path: &Path, value: &T) -> Result<(), BundleError> {
    let bytes = encode(value)?;
    triseme_formats::atomic::write_with(path, |w| w.write_all(&bytes))
        .map_err(|source| BundleError::Io { path: path.display().to_string(), source })
}

/// Reads a bundle from `path`.
pub fn read<T: DeserializeOwned>(path: &Path) -> Result<T, BundleError> {
    decode(&read_bytes(path)?, &path.display().to_string())
}

/// A bundle's bytes, read with the same bounds as [`read`]: a regular file only (a device,
/// FIFO or folder is refused before any byte is read), never more than a header and the largest
/// payload.
pub fn read_bytes(path: &Path) -> Result<Vec<u8>, BundleError> {
    use std::io::Read;
    let shown = path.display().to_string();
    let io = |source| BundleError::Io { path: shown.clone(), source };
    let file = std::fs::File::open(path).map_err(io)?;
    let meta = file.metadata().map_err(io)?;
    if let Some(what) = triseme_formats::limits::not_a_file(&meta) {
        return Err(BundleError::NotAFile { path: shown, what });
    }
    // Never more than a header and the largest payload (a longer file is refused by the
    // length check below, without reading it all).
    let cap = HEADER_LEN as u64 + MAX_PAYLOAD + 1;
    let mut bytes = Vec::with_capacity(meta.len().min(cap) as usize);
    file.take(cap).read_to_end(&mut bytes).map_err(io)?;
    Ok(bytes)
}

// ---------------------------------------------------------------------------------------------
// The payload: the bundle's own, private, versioned data types, converted to and from `Model`.
// `Model` is not serialised itself, so its API can change without a format break; a change of
// what a bundle holds adds a version here (and a conversion), and old versions keep loading.

/// The version-2 payload: the model's parts in their bundle order (borrowed, for writing).
#[derive(Serialize)]
struct PayloadV2Ref<'a> {
    config_toml: &'a String,
    corpus: &'a String,
    utterances: &'a Vec<String>,
    points: &'a usize,
    registrar: &'a Registrar,
    triangles: &'a Option<Vec<[u32; 3]>>,
    mean_face: &'a Vec<f64>,
    face_region: &'a Vec<usize>,
    face_pca: &'a Pca,
    lip_region: &'a Vec<usize>,
    lip_pca: &'a Pca,
    thinning: &'a ThinningSummary,
    lle: &'a LleSummary,
    manifold: &'a Matrix,
    manifold_phonemes: &'a Vec<Phoneme>,
    viseme_samples: &'a BTreeMap<Phoneme, Matrix>,
    star: &'a StarAxes,
    coding: &'a Coding,
    learned: &'a VisemeTable,
    table: &'a VisemeTable,
    sources: &'a BTreeMap<Phoneme, QuartetSource>,
    cluster_means: &'a BTreeMap<Phoneme, Vec<f64>>,
    phone_means: &'a BTreeMap<Phoneme, Vec<f64>>,
    db: &'a TriphoneDb,
    expressions: &'a Vec<Expression>,
    durations: &'a DurationModel,
}

/// The version-2 payload, as read.
#[derive(Deserialize)]
struct PayloadV2 {
    config_toml: String,
    corpus: String,
    utterances: Vec<String>,
    points: usize,
    registrar: Registrar,
    triangles: Option<Vec<[u32; 3]>>,
    mean_face: Vec<f64>,
    face_region: Vec<usize>,
    face_pca: Pca,
    lip_region: Vec<usize>,
    lip_pca: Pca,
    thinning: ThinningSummary,
    lle: LleSummary,
    manifold: Matrix,
    manifold_phonemes: Vec<Phoneme>,
    viseme_samples: BTreeMap<Phoneme, Matrix>,
    star: StarAxes,
    coding: Coding,
    learned: VisemeTable,
    table: VisemeTable,
    sources: BTreeMap<Phoneme, QuartetSource>,
    cluster_means: BTreeMap<Phoneme, Vec<f64>>,
    phone_means: BTreeMap<Phoneme, Vec<f64>>,
    db: TriphoneDb,
    expressions: Vec<Expression>,
    durations: DurationModel,
}

/// The version-3 payload: the version-2 one followed by the target predictor (borrowed).
#[derive(Serialize)]
struct PayloadV3Ref<'a> {
    model: PayloadV2Ref<'a>,
    target: &'a Option<WindowModel>,
}

/// The version-3 payload, as read.
#[derive(Deserialize)]
struct PayloadV3 {
    model: PayloadV2,
    target: Option<WindowModel>,
}

impl<'a> PayloadV2Ref<'a> {
    fn of(m: &'a Model) -> PayloadV2Ref<'a> {
        PayloadV2Ref {
            config_toml: &m.config_toml,
            corpus: &m.corpus,
            utterances: &m.utterances,
            points: &m.points,
            registrar: &m.registrar,
            triangles: &m.triangles,
            mean_face: &m.mean_face,
            face_region: &m.face_region,
            face_pca: &m.face_pca,
            lip_region: &m.lip_region,
            lip_pca: &m.lip_pca,
            thinning: &m.thinning,
            lle: &m.lle,
            manifold: &m.manifold,
            manifold_phonemes: &m.manifold_phonemes,
            viseme_samples: &m.viseme_samples,
            star: &m.star,
            coding: &m.coding,
            learned: &m.learned,
            table: &m.table,
            sources: &m.sources,
            cluster_means: &m.cluster_means,
            phone_means: &m.phone_means,
            db: &m.db,
            expressions: &m.expressions,
            durations: &m.durations,
        }
    }
}

impl PayloadV2 {
    fn into_model(self, target: Option<WindowModel>) -> Model {
        Model {
            config_toml: self.config_toml,
            corpus: self.corpus,
            utterances: self.utterances,
            points: self.points,
            registrar: self.registrar,
            triangles: self.triangles,
            mean_face: self.mean_face,
            face_region: self.face_region,
            face_pca: self.face_pca,
            lip_region: self.lip_region,
            lip_pca: self.lip_pca,
            thinning: self.thinning,
            lle: self.lle,
            manifold: self.manifold,
            manifold_phonemes: self.manifold_phonemes,
            viseme_samples: self.viseme_samples,
            star: self.star,
            coding: self.coding,
            learned: self.learned,
            table: self.table,
            sources: self.sources,
            cluster_means: self.cluster_means,
            phone_means: self.phone_means,
            db: self.db,
            expressions: self.expressions,
            durations: self.durations,
            target,
        }
    }
}

/// `model` as a complete bundle of format `version` (2 or 3; 2 leaves the target predictor out).
pub(crate) fn encode_model(model: &Model, version: u32) -> Result<Vec<u8>, BundleError> {
    match version {
        2 => encode_version(&PayloadV2Ref::of(model), 2),
        3 => encode_version(&PayloadV3Ref { model: PayloadV2Ref::of(model), target: &model.target }, 3),
        other => Err(BundleError::Encode(format!("this build writes format versions 2 and 3, not {other}"))),
    }
}

/// A model from a complete bundle of any readable version ([`READ_VERSIONS`]); `path` names it
/// in errors. Its parts are not cross-checked here (`Model::from_bytes` does that).
pub(crate) fn decode_model(bytes: &[u8], path: &str) -> Result<Model, BundleError> {
    match version_of(bytes) {
        Some(2) => Ok(decode_as::<PayloadV2>(bytes, path, |v| v == 2)?.into_model(None)),
        _ => {
            let p = decode::<PayloadV3>(bytes, path)?;
            Ok(p.model.into_model(p.target))
        }
    }
}
