//! The checks a WAV passes before it is inlined: a RIFF/WAVE file with a `fmt ` chunk in a
//! sample format every current browser decodes, and a `data` chunk.

use crate::ViewError;

const ORIGIN: &str = "the WAV bytes";
const PCM: u16 = 1;
const IEEE_FLOAT: u16 = 3;
const EXTENSIBLE: u16 = 0xFFFE;

/// What the page learns from a WAV.
#[derive(Debug, Clone, PartialEq)]
pub struct WavInfo {
    /// Samples per second per channel.
    pub sample_rate: u32,
    /// Interleaved channels.
    pub channels: u16,
    /// Bits per sample.
    pub bits_per_sample: u16,
    /// Whether samples are IEEE floats (else integer PCM).
    pub float: bool,
    /// Length in seconds: the whole frames in the `data` chunk over the sample rate.
    pub duration_s: f64,
}

fn error(detail: String) -> ViewError {
    ViewError::Wav { origin: ORIGIN.to_owned(), detail }
}

fn u16_at(bytes: &[u8], at: usize) -> u16 {
    u16::from_le_bytes([bytes[at], bytes[at + 1]])
}

fn u32_at(bytes: &[u8], at: usize) -> u32 {
    u32::from_le_bytes([bytes[at], bytes[at + 1], bytes[at + 2], bytes[at + 3]])
}

struct Format {
    tag: u16,
    channels: u16,
    sample_rate: u32,
    bits: u16,
}

/// Checks `bytes` as a WAV file the page can play and says what it holds.
///
/// Accepted: integer PCM of 8, 16, 24 or 32 bits and 32-bit float, plain or
/// `WAVE_FORMAT_EXTENSIBLE`, any number of channels and any rate. A `data` chunk whose declared
/// size runs past the end (a stream whose header was never finished) is read up to the end.
/// Refused, with the byte offset and the value: no `RIFF`/`WAVE` header, another chunk that
/// runs past the end, a missing or short `fmt ` chunk, another sample format, zero channels or
/// rate, and no `data` chunk after `fmt `.
pub fn inspect_wav(bytes: &[u8]) -> Result<WavInfo, ViewError> {
    if bytes.len() < 12 || &bytes[..4] != b"RIFF" || &bytes[8..12] != b"WAVE" {
        let head = &bytes[..bytes.len().min(12)];
        return Err(error(format!("bytes 0..{} are {head:02x?}, not a RIFF/WAVE header", head.len())));
    }
    let mut format: Option<Format> = None;
    let mut at = 12usize;
    while at + 8 <= bytes.len() {
        let id = &bytes[at..at + 4];
        let size = u32_at(bytes, at + 4) as usize;
        let start = at + 8;
        let available = bytes.len() - start;
        if id == b"data" {
            let Some(fmt) = format else {
                return Err(error(format!("the data chunk at byte {at} comes before any fmt chunk")));
            };
            let frame = usize::from(fmt.channels) * usize::from(fmt.bits / 8);
            let frames = size.min(available) / frame;
            return Ok(WavInfo {
                sample_rate: fmt.sample_rate,
                channels: fmt.channels,
                bits_per_sample: fmt.bits,
                float: fmt.tag == IEEE_FLOAT,
                duration_s: frames as f64 / f64::from(fmt.sample_rate),
            });
        }
        if size > available {
            let name = String::from_utf8_lossy(id);
            return Err(error(format!(
                "the {name:?} chunk at byte {at} claims {size} bytes but only {available} follow"
            )));
        }
        if id == b"fmt " {
            format = Some(parse_format(&bytes[start..start + size], at)?);
        }
        // Chunks are padded to an even length.
        at = start + size + (size & 1);
    }
    match format {
        None => Err(error("no fmt chunk".to_owned())),
        Some(_) => Err(error("no data chunk".to_owned())),
    }
}

fn parse_format(body: &[u8], at: usize) -> Result<Format, ViewError> {
    if body.len() < 16 {
        return Err(error(format!("the fmt chunk at byte {at} has {} bytes, fewer than 16", body.len())));
    }
    let mut tag = u16_at(body, 0);
    if tag == EXTENSIBLE && body.len() >= 26 {
        // The sub-format GUID starts at byte 24 of the chunk body with the format code.
        tag = u16_at(body, 24);
    }
    let fmt = Format { tag, channels: u16_at(body, 2), sample_rate: u32_at(body, 4), bits: u16_at(body, 14) };
    let playable = match fmt.tag {
        PCM => matches!(fmt.bits, 8 | 16 | 24 | 32),
        IEEE_FLOAT => fmt.bits == 32,
        _ => false,
    };
    if !playable {
        return Err(error(format!(
            "the fmt chunk at byte {at} gives format {} with {} bits per sample (a page plays integer \
             PCM of 8, 16, 24 or 32 bits and 32-bit float)",
            fmt.tag, fmt.bits
        )));
    }
    if fmt.channels == 0 || fmt.sample_rate == 0 {
        return Err(error(format!(
            "the fmt chunk at byte {at} gives {} channels at {} Hz",
            fmt.channels, fmt.sample_rate
        )));
    }
    Ok(fmt)
}
