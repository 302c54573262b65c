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
//! Reading checks, in order: length of the header, magic, version, that the payload length
//! matches the file exactly (truncated or padded files are refused), the checksum, and only
//! then decodes — with a bincode allocation limit ([`MAX_PAYLOAD`]), so a crafted file cannot
//! make the decoder allocate gigabytes. Writing is atomic (temporary file + rename).

use std::path::Path;

use serde::Serialize;
use serde::de::DeserializeOwned;
use sha2::{Digest, Sha256};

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
