//! WAV input: any sample rate, 8/16/24/32-bit integer or 32-bit float PCM, any channel count;
//! mixed to mono, checked, and resampled to [`TARGET_SAMPLE_RATE`].

use std::io::Cursor;
use std::path::Path;

use triseme_core::AudioClip;

use crate::AlignError;
use crate::resample::resample;

/// The rate every aligner works at (PocketSphinx's en-us model is trained on 16 kHz audio).
pub const TARGET_SAMPLE_RATE: u32 = 16_000;

/// Audio whose RMS level is below this many dB relative to full scale is rejected as silent.
///
/// The level is `20 · log10(rms)` with samples in `[-1, 1]`, so a full-scale square wave is
/// 0 dBFS and a full-scale sine −3 dBFS. −60 dBFS is an RMS of 0.001, about 33 in 16-bit
/// units: far below any usable speech recording (the GRID clips are around −25 dBFS) and above
/// dithered digital silence.
pub const SILENCE_THRESHOLD_DBFS: f64 = -60.0;

/// Samples are refused beyond this magnitude (2^16, 96 dB above full scale). Integer PCM is
/// always within `[-1, 1)`; a float WAV may exceed its nominal `[-1, 1]` a little (hot masters),
/// but values near `f32::MAX` are not audio, and the resampler's weighted sums of them overflow
/// to infinity (found by fuzzing: a 48 kHz float file with samples of ±3.4e38).
pub const MAX_SAMPLE_MAGNITUDE: f32 = 65_536.0;

/// The origin named in errors about a clip that did not come from a file.
pub const CLIP_ORIGIN: &str = "<audio clip>";

/// Lowest sample rate accepted: 4 kHz (telephone speech is 8 kHz; below 4 kHz the band that
/// carries speech is gone, and a "1 Hz" WAV is a broken header, not audio).
pub const MIN_SAMPLE_RATE: u32 = 4_000;

/// Highest sample rate accepted: 768 kHz (the highest rate audio interfaces offer).
pub const MAX_SAMPLE_RATE: u32 = 768_000;

/// Largest WAV file read: 512 MiB (2.3 hours of 16-bit 16 kHz stereo, 47 minutes of 16-bit
/// 48 kHz stereo). Decoding needs about 4 bytes per sample frame more, resampling as much
/// again at 16 kHz: `docs/bad-input.md` lists the measured peak memory.
pub const MAX_WAV_BYTES: u64 = 512 << 20;

/// Reads a WAV file and returns it as 16 kHz mono (see [`decode_wav`]). The path must be a
/// regular file of at most [`MAX_WAV_BYTES`]; `/dev/zero` or a FIFO is refused before reading.
pub fn read_wav(path: &Path) -> Result<AudioClip, AlignError> {
    use std::io::Read;
    let origin = path.display().to_string();
    let io = |source| AlignError::Io { origin: origin.clone(), source };
    let file = std::fs::File::open(path).map_err(io)?;
    let meta = file.metadata().map_err(io)?;
    if !meta.is_file() {
        return Err(AlignError::NotAFile { origin: origin.clone(), what: file_kind(&meta) });
    }
    let too_large = |bytes| AlignError::TooLarge { origin: origin.clone(), bytes, limit: MAX_WAV_BYTES };
    if meta.len() > MAX_WAV_BYTES {
        return Err(too_large(meta.len()));
    }
    let mut bytes = Vec::with_capacity(meta.len() as usize);
    file.take(MAX_WAV_BYTES + 1).read_to_end(&mut bytes).map_err(io)?;
    if bytes.len() as u64 > MAX_WAV_BYTES {
        return Err(too_large(bytes.len() as u64));
    }
    decode_wav(&bytes, &origin)
}

fn file_kind(meta: &std::fs::Metadata) -> &'static str {
    let t = meta.file_type();
    if t.is_dir() {
        return "a directory";
    }
    #[cfg(unix)]
    {
        use std::os::unix::fs::FileTypeExt;
        if t.is_char_device() {
            return "a character device";
        }
        if t.is_block_device() {
            return "a block device";
        }
        if t.is_fifo() {
            return "a named pipe (FIFO)";
        }
        if t.is_socket() {
            return "a socket";
        }
    }
    "not a file"
}

/// Decodes WAV bytes (`origin` names them in errors) and returns 16 kHz mono.
///
/// Channels are averaged; integer samples are scaled by `2^(bits-1)`, so they lie in
/// `[-1, 1)`; the result is checked (not empty, finite, not silent: see
/// [`SILENCE_THRESHOLD_DBFS`]) and resampled with [`crate::resample()`].
pub fn decode_wav(bytes: &[u8], origin: &str) -> Result<AudioClip, AlignError> {
    let clip = decode_wav_native(bytes, origin)?;
    prepare_clip(&clip, origin)
}

/// Decodes WAV bytes to mono at the file's own sample rate, without the level check or
/// resampling of [`decode_wav`].
pub fn decode_wav_native(bytes: &[u8], origin: &str) -> Result<AudioClip, AlignError> {
    check_signature(bytes, origin)?;
    let fmt = scan_fmt(bytes);
    if let Some(f) = fmt
        && !decodable(f)
    {
        // Valid WAV encodings this crate does not decode (64-bit float, ADPCM, A-law, ...):
        // said as such, before hound calls them malformed.
        return Err(AlignError::Unsupported { origin: origin.to_owned(), detail: describe_format(fmt) });
    }
    // hound does not skip the pad byte after an odd-sized chunk (RIFF pads every chunk to an
    // even length), so a valid file with, say, a 3-byte `LIST` chunk before `data` would read as
    // truncated: hand it the fmt and data chunks alone, in a canonical header.
    let canonical = canonical_header(bytes);
    let source: Box<dyn std::io::Read + '_> = match &canonical {
        Some((header, data_start)) => Box::new(std::io::Read::chain(&header[..], &bytes[*data_start..])),
        None => Box::new(Cursor::new(bytes)),
    };
    let mut reader = hound::WavReader::new(source).map_err(|e| header_error(e, fmt, origin))?;
    let spec = reader.spec();
    let channels = usize::from(spec.channels);
    if !(MIN_SAMPLE_RATE..=MAX_SAMPLE_RATE).contains(&spec.sample_rate) {
        return Err(AlignError::BadSampleRate { origin: origin.to_owned(), sample_rate: spec.sample_rate });
    }
    let frames = reader.duration() as usize;
    // The header's frame count is not trusted for the allocation: a 60-byte file may claim 4 G frames.
    let block = channels * usize::from(spec.bits_per_sample).div_ceil(8);
    let mut mono = Vec::with_capacity(frames.min(bytes.len() / block.max(1)));
    let truncated = |read: usize| AlignError::Truncated {
        origin: origin.to_owned(),
        detail: format!(
            "the data chunk announces {frames} sample frames ({} bytes) but the file ends after {} complete frames",
            reader_len_bytes(frames, channels, spec.bits_per_sample),
            read / channels.max(1)
        ),
    };
    let mut acc = 0.0f64;
    let mut read = 0usize;
    let inv_channels = 1.0 / channels as f64;
    match spec.sample_format {
        hound::SampleFormat::Float => {
            for s in reader.samples::<f32>() {
                let v = s.map_err(|e| sample_error(e, origin, &truncated, read))?;
                acc += f64::from(v);
                read += 1;
                if read.is_multiple_of(channels) {
                    mono.push((acc * inv_channels) as f32);
                    acc = 0.0;
                }
            }
        }
        hound::SampleFormat::Int => {
            let scale = 1.0 / f64::from(1u32 << (spec.bits_per_sample - 1).min(31));
            for s in reader.samples::<i32>() {
                let v = s.map_err(|e| sample_error(e, origin, &truncated, read))?;
                acc += f64::from(v) * scale;
                read += 1;
                if read.is_multiple_of(channels) {
                    mono.push((acc * inv_channels) as f32);
                    acc = 0.0;
                }
            }
        }
    }
    if read < frames * channels {
        return Err(truncated(read));
    }
    Ok(AudioClip { sample_rate: spec.sample_rate, samples: mono })
}

/// Checks a clip (sample rate, not empty, finite samples within [`MAX_SAMPLE_MAGNITUDE`], not silent) and returns it at
/// [`TARGET_SAMPLE_RATE`]. `origin` names the clip in errors.
pub fn prepare_clip(clip: &AudioClip, origin: &str) -> Result<AudioClip, AlignError> {
    if !(MIN_SAMPLE_RATE..=MAX_SAMPLE_RATE).contains(&clip.sample_rate) {
        return Err(AlignError::BadSampleRate { origin: origin.to_owned(), sample_rate: clip.sample_rate });
    }
    if clip.samples.is_empty() {
        return Err(AlignError::Empty { origin: origin.to_owned() });
    }
    if let Some((index, &value)) = clip.samples.iter().enumerate().find(|(_, v)| !v.is_finite()) {
        return Err(AlignError::NonFiniteSample { origin: origin.to_owned(), index, value });
    }
    if let Some((index, &value)) =
        clip.samples.iter().enumerate().find(|(_, v)| v.abs() > MAX_SAMPLE_MAGNITUDE)
    {
        return Err(AlignError::SampleOutOfRange {
            origin: origin.to_owned(),
            index,
            value,
            limit: MAX_SAMPLE_MAGNITUDE,
        });
    }
    let level = rms_dbfs(&clip.samples);
    if level < SILENCE_THRESHOLD_DBFS {
        return Err(AlignError::Silent {
            origin: origin.to_owned(),
            rms_dbfs: level,
            threshold_dbfs: SILENCE_THRESHOLD_DBFS,
        });
    }
    Ok(AudioClip {
        sample_rate: TARGET_SAMPLE_RATE,
        samples: resample(&clip.samples, clip.sample_rate, TARGET_SAMPLE_RATE),
    })
}

/// RMS level of `samples` in dB relative to full scale (`-inf` for all zeros or no samples).
pub fn rms_dbfs(samples: &[f32]) -> f64 {
    if samples.is_empty() {
        return f64::NEG_INFINITY;
    }
    let energy: f64 =
        samples.iter().map(|&s| f64::from(s) * f64::from(s)).sum::<f64>() / samples.len() as f64;
    10.0 * energy.log10()
}

fn reader_len_bytes(frames: usize, channels: usize, bits: u16) -> usize {
    frames * channels * usize::from(bits).div_ceil(8)
}

fn check_signature(bytes: &[u8], origin: &str) -> Result<(), AlignError> {
    let not_wav = |detail: String| Err(AlignError::NotWav { origin: origin.to_owned(), detail });
    if bytes.is_empty() {
        return not_wav("the file is empty (0 bytes)".to_owned());
    }
    let head = &bytes[..bytes.len().min(12)];
    let riff_prefix = b"RIFF";
    if head.len() < 12 {
        if riff_prefix.starts_with(&head[..head.len().min(4)]) {
            return Err(AlignError::Truncated {
                origin: origin.to_owned(),
                detail: format!("the file ends after {} bytes, inside the 12-byte RIFF header", bytes.len()),
            });
        }
        return not_wav(format!("starts with {}", show_bytes(head)));
    }
    if &head[..4] == b"RIFX" || &head[..4] == b"RF64" {
        return Err(AlignError::Unsupported {
            origin: origin.to_owned(),
            detail: format!(
                "{} container (only little-endian RIFF WAV is decoded)",
                String::from_utf8_lossy(&head[..4])
            ),
        });
    }
    if &head[..4] != riff_prefix || &head[8..12] != b"WAVE" {
        return not_wav(format!("starts with {}, expected \"RIFF\" .... \"WAVE\"", show_bytes(head)));
    }
    Ok(())
}

fn show_bytes(bytes: &[u8]) -> String {
    let printable = bytes.iter().all(|b| b.is_ascii_graphic() || *b == b' ');
    if printable {
        format!("{:?}", String::from_utf8_lossy(bytes))
    } else {
        bytes.iter().map(|b| format!("{b:02x}")).collect::<Vec<_>>().join(" ")
    }
}

/// `(format tag, channels, sample rate, bits per sample)` of the first `fmt ` chunk, found by
/// walking the RIFF chunks, so errors can name the format hound refused.
#[derive(Debug, Clone, Copy)]
struct FmtInfo {
    tag: u16,
    bits: u16,
}

fn scan_fmt(bytes: &[u8]) -> Option<FmtInfo> {
    let mut pos = 12usize;
    while pos + 8 <= bytes.len() {
        let id = &bytes[pos..pos + 4];
        let size = u32::from_le_bytes(bytes[pos + 4..pos + 8].try_into().ok()?) as usize;
        let body = pos + 8;
        if id == b"fmt " {
            let b = bytes.get(body..body + 16)?;
            let mut tag = u16::from_le_bytes([b[0], b[1]]);
            let bits = u16::from_le_bytes([b[14], b[15]]);
            if tag == 0xFFFE {
                // WAVE_FORMAT_EXTENSIBLE: the real tag is the first two bytes of the sub-format GUID.
                if let Some(g) = bytes.get(body + 24..body + 26) {
                    tag = u16::from_le_bytes([g[0], g[1]]);
                }
            }
            return Some(FmtInfo { tag, bits });
        }
        pos = body.checked_add(size)?.checked_add(size & 1)?;
    }
    None
}

/// Whether hound decodes this encoding (integer PCM of 8 to 32 bits, 32-bit float); `false`
/// for valid WAV encodings it does not.
fn decodable(f: FmtInfo) -> bool {
    match f.tag {
        0x0001 => (1..=32).contains(&f.bits),
        0x0003 => f.bits == 32,
        // Unknown tags are left to hound, which names what it finds.
        0x0002 | 0x0006 | 0x0007 | 0x0011 | 0x0055 => false,
        _ => true,
    }
}

/// A canonical `RIFF`/`WAVE` header holding the first `fmt ` chunk and the `data` chunk's
/// header, and where the data start in `bytes`: chunks are walked with their pad bytes. `None`
/// when the chunks cannot be walked to a `data` chunk (hound then reads the file as it is and
/// reports what is wrong).
fn canonical_header(bytes: &[u8]) -> Option<(Vec<u8>, usize)> {
    let mut pos = 12usize;
    let mut fmt: Option<&[u8]> = None;
    let mut odd_before_data = false;
    while pos.checked_add(8)? <= bytes.len() {
        let id = &bytes[pos..pos + 4];
        let size = u32::from_le_bytes(bytes[pos + 4..pos + 8].try_into().ok()?) as usize;
        let body = pos + 8;
        if id == b"data" {
            if !odd_before_data {
                return None;
            }
            let fmt = fmt?;
            let mut header = Vec::with_capacity(44 + fmt.len());
            header.extend_from_slice(b"RIFF");
            let riff = 4 + 8 + fmt.len() + 8 + size;
            header.extend_from_slice(&u32::try_from(riff).unwrap_or(u32::MAX).to_le_bytes());
            header.extend_from_slice(b"WAVE");
            header.extend_from_slice(b"fmt ");
            header.extend_from_slice(&(fmt.len() as u32).to_le_bytes());
            header.extend_from_slice(fmt);
            header.extend_from_slice(b"data");
            header.extend_from_slice(&(size as u32).to_le_bytes());
            return Some((header, body));
        }
        if id == b"fmt " {
            // An odd-sized fmt chunk is not canonicalised (every real one is 16, 18 or 40 bytes).
            fmt = Some(bytes.get(body..body.checked_add(size)?)?).filter(|f| f.len() % 2 == 0);
        }
        if size % 2 == 1 {
            odd_before_data = true;
        }
        pos = body.checked_add(size)?.checked_add(size & 1)?;
    }
    None
}

fn describe_format(fmt: Option<FmtInfo>) -> String {
    match fmt {
        None => "format not recognised".to_owned(),
        Some(FmtInfo { tag, bits }) => {
            let name = match tag {
                0x0001 => "integer PCM",
                0x0002 => "Microsoft ADPCM",
                0x0003 => "IEEE float",
                0x0006 => "A-law",
                0x0007 => "mu-law",
                0x0011 => "IMA ADPCM",
                0x0055 => "MPEG layer 3",
                _ => "unknown encoding",
            };
            format!(
                "format tag 0x{tag:04x} ({name}), {bits} bits per sample{}; decoded are 8/16/24/32-bit integer PCM and 32-bit IEEE float",
                if decodable(FmtInfo { tag, bits }) {
                    ""
                } else {
                    " (a valid WAV encoding, not one this build decodes: convert it, e.g. `sox in.wav -b 16 -e signed-integer out.wav`)"
                }
            )
        }
    }
}

fn header_error(e: hound::Error, fmt: Option<FmtInfo>, origin: &str) -> AlignError {
    let origin = origin.to_owned();
    match e {
        hound::Error::IoError(io) if is_short_read(&io) => AlignError::Truncated {
            origin,
            detail: "the file ends inside the header, before the data chunk".to_owned(),
        },
        hound::Error::IoError(source) => AlignError::Io { origin, source },
        hound::Error::Unsupported | hound::Error::TooWide => {
            AlignError::Unsupported { origin, detail: describe_format(fmt) }
        }
        hound::Error::FormatError(msg) if msg.contains("not 32") || msg.contains("not 8 or 16") => {
            AlignError::Unsupported { origin, detail: describe_format(fmt) }
        }
        hound::Error::FormatError(msg) if msg.contains("missing fmt chunk") => {
            AlignError::Malformed { origin, detail: "missing fmt chunk before the data chunk".to_owned() }
        }
        hound::Error::FormatError(msg) => AlignError::Malformed { origin, detail: msg.to_owned() },
        other => AlignError::Malformed { origin, detail: other.to_string() },
    }
}

fn sample_error(
    e: hound::Error,
    origin: &str,
    truncated: &dyn Fn(usize) -> AlignError,
    read: usize,
) -> AlignError {
    match e {
        hound::Error::IoError(io) if is_short_read(&io) => truncated(read),
        hound::Error::IoError(source) => AlignError::Io { origin: origin.to_owned(), source },
        other => {
            AlignError::Malformed { origin: origin.to_owned(), detail: format!("sample {read}: {other}") }
        }
    }
}

/// hound reports a short read as `UnexpectedEof` or as its own "Failed to read enough bytes."
fn is_short_read(e: &std::io::Error) -> bool {
    e.kind() == std::io::ErrorKind::UnexpectedEof || e.to_string().contains("read enough bytes")
}
