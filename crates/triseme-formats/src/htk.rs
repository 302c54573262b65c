//! HTK label files (`.lab`: `start end label [score ...]`, times in 100 ns units) and TIMIT
//! phone files (`.phn`: `start_sample end_sample label`).
//!
//! Both become an [`Alignment`] through [`Alignment::with_gaps_as_silence`], so a gap between
//! two segments is filled with `SIL`. A zero-length silence segment (HTK's skipped `sp`) is
//! dropped; any other zero-length or reversed segment is an error.

use std::fmt::Write as _;
use std::path::Path;

use triseme_core::{Alignment, PhoneSegment, Phoneme};

use crate::textgrid::{alignment_error_index, phone_label};
use crate::{FormatError, FormatErrorKind, atomic, text};

/// TIMIT's sample rate, the default for `.phn` files.
pub const TIMIT_SAMPLE_RATE: u32 = 16_000;

/// HTK's time unit: 100 ns, i.e. 10^7 units per second.
const HTK_UNITS_PER_SECOND: f64 = 1e7;

/// Reads an HTK label file.
pub fn read_htk_lab(path: &Path) -> Result<Alignment, FormatError> {
    let bytes = crate::limits::read_capped(path, crate::limits::MAX_TEXT_BYTES, "text")?;
    parse_htk_lab(&bytes, &path.display().to_string())
}

/// One parsed line: label, times in seconds, source line.
struct RawSegment {
    label: String,
    start: f64,
    end: f64,
    line: usize,
}

/// Parses an HTK label file. Each non-blank line is `start end label`, times being
/// non-negative integers in 100 ns units; further columns (scores, auxiliary labels) are
/// ignored. A line `///` ends the first alternative transcription: only that one is read.
/// Master label files (`#!MLF!#`) are not read.
pub fn parse_htk_lab(bytes: &[u8], origin: &str) -> Result<Alignment, FormatError> {
    let text = text::decode(bytes, origin)?;
    let mut raw = Vec::new();
    for (line_no, line) in text::lines(&text) {
        let line = line.trim();
        if line.is_empty() {
            continue;
        }
        if line == "///" {
            break;
        }
        if raw.is_empty() && line.starts_with("#!MLF!#") {
            return Err(FormatError::new(
                origin,
                Some(line_no),
                FormatErrorKind::Unsupported {
                    detail: "HTK master label file (#!MLF!#); split it into one .lab file per utterance"
                        .to_owned(),
                },
            ));
        }
        let fields: Vec<&str> = line.split_whitespace().collect();
        let expected = "\"<start> <end> <label>\" with times in 100 ns units";
        if fields.len() < 3 {
            return Err(FormatError::new(
                origin,
                Some(line_no),
                FormatErrorKind::Expected { expected: expected.to_owned(), found: line.to_owned() },
            ));
        }
        let start = integer_time(fields[0], "start", line_no, origin)?;
        let end = integer_time(fields[1], "end", line_no, origin)?;
        raw.push(RawSegment {
            label: fields[2].to_owned(),
            start: start as f64 / HTK_UNITS_PER_SECOND,
            end: end as f64 / HTK_UNITS_PER_SECOND,
            line: line_no,
        });
    }
    let mut segments = Vec::with_capacity(raw.len());
    for r in &raw {
        segments.push((PhoneSegment { phoneme: parse(r, origin)?, start: r.start, end: r.end }, r.line));
    }
    build_alignment(segments, origin)
}

/// An integer time field; negative and non-integer values get their own messages.
fn integer_time(field: &str, name: &str, line_no: usize, origin: &str) -> Result<u64, FormatError> {
    if let Ok(v) = field.parse::<u64>() {
        return Ok(v);
    }
    let kind = match field.parse::<f64>() {
        Ok(v) if v < 0.0 => FormatErrorKind::Negative { what: format!("{name} time"), value: v },
        _ => {
            FormatErrorKind::Expected { expected: format!("an integer {name} time"), found: field.to_owned() }
        }
    };
    Err(FormatError::new(origin, Some(line_no), kind))
}

/// Drops zero-length silences, rejects other empty spans and builds the alignment, mapping
/// core errors back to their lines.
fn build_alignment(segments: Vec<(PhoneSegment, usize)>, origin: &str) -> Result<Alignment, FormatError> {
    let mut kept = Vec::with_capacity(segments.len());
    let mut lines = Vec::with_capacity(segments.len());
    for (seg, line) in segments {
        if seg.end == seg.start && seg.phoneme.is_silence() {
            continue;
        }
        if seg.end <= seg.start {
            return Err(FormatError::new(
                origin,
                Some(line),
                FormatErrorKind::EmptySpan {
                    what: format!("segment {}", seg.phoneme),
                    start: seg.start,
                    end: seg.end,
                },
            ));
        }
        kept.push(seg);
        lines.push(line);
    }
    Alignment::with_gaps_as_silence(kept).map_err(|error| {
        let index = alignment_error_index(&error);
        let line = index.and_then(|i| lines.get(i).copied());
        // The core error names the 0-based segment; the line locates it in the file.
        FormatError::new(
            origin,
            line,
            FormatErrorKind::Alignment { context: "invalid alignment".to_owned(), error },
        )
    })
}

/// Writes `alignment` as an HTK label file, atomically; see [`htk_lab_to_string`].
pub fn write_htk_lab(path: &Path, alignment: &Alignment) -> Result<(), FormatError> {
    let origin = path.display().to_string();
    let out = htk_lab_to_string(alignment).map_err(|e| e.with_origin(&origin))?;
    atomic::write_with(path, |w| w.write_all(out.as_bytes())).map_err(|e| FormatError::io(path, e))
}

/// Converts seconds to integer `units` per second, failing when the result does not fit.
fn to_units(t: f64, units_per_second: f64, index: usize) -> Result<u64, FormatError> {
    let v = (t * units_per_second).round();
    // 2^50: up to it a count of units read back as `n / rate` seconds and written as
    // `round(t · rate)` is `n` again (the two roundings are off by at most n · 2⁻⁵², under half a
    // unit), so a written file reads back equal; beyond it (2^53 is where integers stop being
    // exact) a boundary could move by a unit. 2^50 samples at 16 kHz are 2,230 years.
    if !(0.0..=1_125_899_906_842_624.0).contains(&v) {
        return Err(FormatError::new(
            crate::MEMORY_ORIGIN,
            None,
            FormatErrorKind::Unrepresentable {
                detail: format!("segment {}: time {t} s is out of range", index + 1),
            },
        ));
    }
    Ok(v as u64)
}

/// Rounds every boundary to `units_per_second` and writes `start end label` lines.
fn timed_lines(
    alignment: &Alignment,
    units_per_second: f64,
    label: impl Fn(usize, Phoneme) -> String,
) -> Result<String, FormatError> {
    let mut out = String::new();
    for (i, seg) in alignment.segments().iter().enumerate() {
        let start = to_units(seg.start, units_per_second, i)?;
        let end = to_units(seg.end, units_per_second, i)?;
        if end <= start {
            return Err(FormatError::new(
                crate::MEMORY_ORIGIN,
                None,
                FormatErrorKind::Unrepresentable {
                    detail: format!(
                        "segment {} ({}, {} s to {} s): shorter than one time unit (1/{units_per_second} s)",
                        i + 1,
                        seg.phoneme,
                        seg.start,
                        seg.end
                    ),
                },
            ));
        }
        let _ = writeln!(out, "{start} {end} {}", label(i, seg.phoneme));
    }
    Ok(out)
}

/// The HTK label text of `alignment`: one `start end label` line per segment, times rounded to
/// 100 ns, silence written `sil`.
pub fn htk_lab_to_string(alignment: &Alignment) -> Result<String, FormatError> {
    timed_lines(alignment, HTK_UNITS_PER_SECOND, |_, p| phone_label(p).to_owned())
}

/// Reads a TIMIT `.phn` file at 16 kHz.
pub fn read_timit_phn(path: &Path) -> Result<Alignment, FormatError> {
    read_timit_phn_with_rate(path, TIMIT_SAMPLE_RATE)
}

/// Reads a TIMIT-style `.phn` file whose sample numbers are at `sample_rate` Hz.
pub fn read_timit_phn_with_rate(path: &Path, sample_rate: u32) -> Result<Alignment, FormatError> {
    let bytes = crate::limits::read_capped(path, crate::limits::MAX_TEXT_BYTES, "text")?;
    parse_timit_phn_with_rate(&bytes, &path.display().to_string(), sample_rate)
}

/// Parses a TIMIT `.phn` file at 16 kHz; see [`parse_timit_phn_with_rate`].
pub fn parse_timit_phn(bytes: &[u8], origin: &str) -> Result<Alignment, FormatError> {
    parse_timit_phn_with_rate(bytes, origin, TIMIT_SAMPLE_RATE)
}

/// TIMIT closure labels and the releases they merge into (`tcl ch` and `dcl jh` are the
/// affricates' closures).
fn closure_stop(label: &str) -> Option<(Phoneme, &'static [&'static str])> {
    Some(match label {
        "bcl" => (Phoneme::B, &["b"]),
        "dcl" => (Phoneme::D, &["d", "jh"]),
        "gcl" => (Phoneme::G, &["g"]),
        "pcl" => (Phoneme::P, &["p"]),
        "tcl" => (Phoneme::T, &["t", "ch"]),
        "kcl" => (Phoneme::K, &["k"]),
        _ => return None,
    })
}

/// Parses a TIMIT-style `.phn` file: lines `start_sample end_sample label`, sample numbers
/// being non-negative integers at `sample_rate` Hz.
///
/// A stop closure (`bcl dcl gcl pcl tcl kcl`) directly followed by its release (`bcl b`) becomes
/// one segment of the stop spanning both; `tcl ch` and `dcl jh` become one affricate segment. A
/// closure without its release becomes the stop alone. `h#`, `pau` and `epi` are silence.
pub fn parse_timit_phn_with_rate(
    bytes: &[u8],
    origin: &str,
    sample_rate: u32,
) -> Result<Alignment, FormatError> {
    if sample_rate == 0 {
        return Err(FormatError::new(
            origin,
            None,
            FormatErrorKind::Expected {
                expected: "a sample rate above 0 Hz".to_owned(),
                found: "0".to_owned(),
            },
        ));
    }
    let rate = f64::from(sample_rate);
    let text = text::decode(bytes, origin)?;
    let mut raw = Vec::new();
    for (line_no, line) in text::lines(&text) {
        let line = line.trim();
        if line.is_empty() {
            continue;
        }
        let fields: Vec<&str> = line.split_whitespace().collect();
        if fields.len() != 3 {
            return Err(FormatError::new(
                origin,
                Some(line_no),
                FormatErrorKind::Expected {
                    expected: "\"<start_sample> <end_sample> <label>\"".to_owned(),
                    found: line.to_owned(),
                },
            ));
        }
        let start = integer_time(fields[0], "start sample", line_no, origin)?;
        let end = integer_time(fields[1], "end sample", line_no, origin)?;
        raw.push(RawSegment {
            label: fields[2].to_ascii_lowercase(),
            start: start as f64 / rate,
            end: end as f64 / rate,
            line: line_no,
        });
    }
    let mut segments = Vec::with_capacity(raw.len());
    let mut i = 0;
    while i < raw.len() {
        let r = &raw[i];
        if let Some((stop, releases)) = closure_stop(&r.label) {
            let next = raw.get(i + 1).filter(|n| releases.contains(&n.label.as_str()) && n.start == r.end);
            if let Some(n) = next {
                let phoneme = if n.label == "ch" || n.label == "jh" { parse(n, origin)? } else { stop };
                segments.push((PhoneSegment { phoneme, start: r.start, end: n.end }, r.line));
                i += 2;
            } else {
                segments.push((PhoneSegment { phoneme: stop, start: r.start, end: r.end }, r.line));
                i += 1;
            }
            continue;
        }
        segments.push((PhoneSegment { phoneme: parse(r, origin)?, start: r.start, end: r.end }, r.line));
        i += 1;
    }
    build_alignment(segments, origin)
}

fn parse(r: &RawSegment, origin: &str) -> Result<Phoneme, FormatError> {
    Phoneme::parse_label(&r.label).map_err(|error| {
        FormatError::new(
            origin,
            Some(r.line),
            FormatErrorKind::Phoneme { context: "label".to_owned(), error },
        )
    })
}

/// Writes `alignment` as a TIMIT-style `.phn` file at `sample_rate` Hz, atomically; see
/// [`timit_phn_to_string`].
pub fn write_timit_phn(path: &Path, alignment: &Alignment, sample_rate: u32) -> Result<(), FormatError> {
    let origin = path.display().to_string();
    let out = timit_phn_to_string(alignment, sample_rate).map_err(|e| e.with_origin(&origin))?;
    atomic::write_with(path, |w| w.write_all(out.as_bytes())).map_err(|e| FormatError::io(path, e))
}

/// The `.phn` text of `alignment`: boundaries rounded to samples, labels in lower case, silence
/// written `h#` at the ends and `pau` inside, stops as single segments (no closure). A segment
/// shorter than one sample is an error.
pub fn timit_phn_to_string(alignment: &Alignment, sample_rate: u32) -> Result<String, FormatError> {
    if sample_rate == 0 {
        return Err(FormatError::new(
            crate::MEMORY_ORIGIN,
            None,
            FormatErrorKind::Unrepresentable { detail: "a .phn file at 0 Hz".to_owned() },
        ));
    }
    let last = alignment.len() - 1;
    timed_lines(alignment, f64::from(sample_rate), |i, p| {
        if p.is_silence() {
            if i == 0 || i == last { "h#".to_owned() } else { "pau".to_owned() }
        } else {
            p.symbol().to_ascii_lowercase()
        }
    })
}
