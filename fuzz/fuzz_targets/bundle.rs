//! Fuzz target: the model bundle decoder (`triseme::Model::from_bytes`).
//!
//! Random bytes never get past a SHA-256 checksum, so the first byte picks what the rest is:
//!
//! * `0`: the bundle itself (magic, version, length, checksum checks);
//! * `1`: edits `(position u32, op, byte)` to the fixture model's *payload*, re-wrapped in a
//!   valid header with the right checksum, so the bincode decoder sees crafted data: lengths,
//!   enum tags, varints (a crafted Vec length must fail, not allocate);
//! * `2`: edits to the fixture bundle's header and a truncation.
//!
//! Decoding must return `Ok` or `Err`: never panic, abort, or exhaust memory (libFuzzer's
//! `-rss_limit_mb`).

#![no_main]

use sha2::{Digest, Sha256};
use triseme::Model;
use triseme::bundle::{FORMAT_VERSION, HEADER_LEN, MAGIC};

/// Applies `(position, op, byte)` edits (6 bytes each) from `script` to `bytes`.
fn edit(bytes: &mut Vec<u8>, script: &[u8]) {
    for e in script.chunks_exact(6).take(32) {
        let pos = u32::from_le_bytes([e[0], e[1], e[2], e[3]]) as usize % (bytes.len() + 1);
        match e[4] % 4 {
            0 if pos < bytes.len() => bytes[pos] = e[5],
            1 => bytes.insert(pos, e[5]),
            2 if pos < bytes.len() => {
                bytes.remove(pos);
            }
            3 => bytes.truncate(pos),
            _ => {}
        }
    }
}

fn wrap(payload: &[u8]) -> Vec<u8> {
    let mut out = Vec::with_capacity(HEADER_LEN + payload.len());
    out.extend_from_slice(&MAGIC);
    out.extend_from_slice(&FORMAT_VERSION.to_le_bytes());
    out.extend_from_slice(&0u32.to_le_bytes());
    out.extend_from_slice(&(payload.len() as u64).to_le_bytes());
    out.extend_from_slice(&Sha256::digest(payload));
    out.extend_from_slice(payload);
    out
}

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    let Some((&mode, rest)) = data.split_first() else { return };
    match mode % 3 {
        0 => {
            let _ = Model::from_bytes(rest, "fuzz");
        }
        1 => {
            let fixture = triseme_fuzz::fixture();
            let mut payload = fixture.bytes[HEADER_LEN..].to_vec();
            edit(&mut payload, rest);
            let _ = Model::from_bytes(&wrap(&payload), "fuzz");
        }
        _ => {
            let fixture = triseme_fuzz::fixture();
            let mut bytes = fixture.bytes.clone();
            for e in rest.chunks_exact(2).take(16) {
                bytes[usize::from(e[0]) % HEADER_LEN] = e[1];
            }
            if rest.len() % 2 == 1 {
                bytes.truncate(usize::from(rest[rest.len() - 1]) * 97);
            }
            let _ = Model::from_bytes(&bytes, "fuzz");
        }
    }
});
