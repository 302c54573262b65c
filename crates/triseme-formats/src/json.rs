//! triseme's own JSON alignment schema (`"format": "triseme-alignment"`, `"version": 1`); the
//! schema is documented in `docs/formats.md`.
//!
//! Reading is two-pass: a lenient pass checks `format` and `version` first (so a file of a
//! later version fails with "unsupported version", not with a schema error), then a strict
//! pass (unknown fields rejected) validates each phone and word as it is read, so every error
//! carries serde_json's line and column and names the element (`phones[3].phone`).

use std::fmt;
use std::path::Path;

use serde::Deserialize;
use serde::de::{self, DeserializeOwned, SeqAccess, Visitor};
use triseme_core::{Alignment, BOUNDARY_TOLERANCE, PhoneSegment, Phoneme, WordSegment};

use crate::textgrid::{alignment_error_index, phone_label};
use crate::{FormatError, FormatErrorKind, MEMORY_ORIGIN, TimedTranscript, atomic};

/// The value of the `format` key.
pub const JSON_FORMAT_TAG: &str = "triseme-alignment";
/// The schema version this crate reads and writes.
pub const JSON_VERSION: u64 = 1;

/// Reads a JSON alignment file.
pub fn read_json_alignment(path: &Path) -> Result<TimedTranscript, FormatError> {
    let bytes = std::fs::read(path).map_err(|e| FormatError::io(path, e))?;
    parse_json_alignment(&bytes, &path.display().to_string())
}

/// Parses a JSON alignment. The phones must tile their range (sorted, no gaps or overlaps,
/// each of positive length, times finite and ≥ 0); words, when present, must be sorted,
/// non-overlapping, finite spans of positive length (gaps allowed).
pub fn parse_json_alignment(bytes: &[u8], origin: &str) -> Result<TimedTranscript, FormatError> {
    let bytes = bytes.strip_prefix(b"\xEF\xBB\xBF").unwrap_or(bytes);
    #[derive(Deserialize)]
    struct Header {
        format: Option<serde_json::Value>,
        version: Option<serde_json::Value>,
    }
    let header: Header = from_slice(bytes, origin)?;
    if let Some(format) = &header.format
        && format.as_str() != Some(JSON_FORMAT_TAG)
    {
        let found = format.as_str().map_or_else(|| format.to_string(), str::to_owned);
        return Err(FormatError::new(origin, None, FormatErrorKind::WrongFormatTag { found }));
    }
    if let Some(version) = &header.version
        && version.as_u64() != Some(JSON_VERSION)
    {
        return Err(FormatError::new(
            origin,
            None,
            FormatErrorKind::UnsupportedVersion { found: version.to_string(), supported: "1" },
        ));
    }
    let doc: Doc = from_slice(bytes, origin)?;
    let phones = Alignment::new(doc.phones.0).map_err(|error| {
        let context = match alignment_error_index(&error) {
            Some(i) => format!("phones[{i}]"),
            None => "phones".to_owned(),
        };
        FormatError::new(origin, None, FormatErrorKind::Alignment { context, error })
    })?;
    Ok(TimedTranscript { phones, words: doc.words.map(|w| w.0) })
}

fn from_slice<T: DeserializeOwned>(bytes: &[u8], origin: &str) -> Result<T, FormatError> {
    serde_json::from_slice(bytes).map_err(|e| {
        let message = strip_position(&e.to_string()).to_owned();
        let line = (e.line() > 0).then_some(e.line());
        FormatError::new(origin, line, FormatErrorKind::Json { column: e.column(), message })
    })
}

/// serde_json appends " at line L column C" to its messages; the error carries both already.
fn strip_position(message: &str) -> &str {
    match message.rfind(" at line ") {
        Some(i) if message[i..].contains(" column ") => &message[..i],
        _ => message,
    }
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Doc {
    #[allow(dead_code)] // checked by the header pass
    format: String,
    #[allow(dead_code)] // checked by the header pass
    version: u64,
    phones: Phones,
    #[serde(default)]
    words: Option<Words>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawPhone {
    #[serde(deserialize_with = "phone_label_de")]
    phone: Phoneme,
    start: f64,
    end: f64,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawWord {
    word: String,
    start: f64,
    end: f64,
}

fn phone_label_de<'de, D: de::Deserializer<'de>>(d: D) -> Result<Phoneme, D::Error> {
    let label = String::deserialize(d)?;
    Phoneme::parse_label(&label).map_err(|e| de::Error::custom(format!("field \"phone\": {e}")))
}

/// Checks one span; `previous_end` is `None` for the first. `tiling` also rejects gaps.
fn check_span<E: de::Error>(
    what: &str,
    start: f64,
    end: f64,
    previous_end: Option<f64>,
    tiling: bool,
) -> Result<(), E> {
    for (name, v) in [("start", start), ("end", end)] {
        if !v.is_finite() {
            return Err(E::custom(format!("{what}.{name} is not finite: {v}")));
        }
        if v < 0.0 {
            return Err(E::custom(format!("{what}.{name} is negative: {v}")));
        }
    }
    if end - start <= BOUNDARY_TOLERANCE {
        return Err(E::custom(format!("{what}: end {end} is not after start {start}")));
    }
    if let Some(previous_end) = previous_end {
        if start < previous_end - BOUNDARY_TOLERANCE {
            return Err(E::custom(format!(
                "{what} starts at {start}, before the previous one ends at {previous_end} (overlapping or unsorted)"
            )));
        }
        if tiling && start > previous_end + BOUNDARY_TOLERANCE {
            return Err(E::custom(format!(
                "{what} starts at {start}, leaving a gap after the previous phone ends at {previous_end} \
                 (write the pause as a \"sil\" phone)"
            )));
        }
    }
    Ok(())
}

struct Phones(Vec<PhoneSegment>);
struct Words(Vec<WordSegment>);

impl<'de> Deserialize<'de> for Phones {
    fn deserialize<D: de::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = Phones;
            fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                f.write_str("an array of {\"phone\", \"start\", \"end\"} objects")
            }
            fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<Phones, A::Error> {
                let mut out: Vec<PhoneSegment> = Vec::new();
                loop {
                    let what = format!("phones[{}]", out.len());
                    let next = seq.next_element::<RawPhone>().map_err(|e| {
                        de::Error::custom(format!("{what}: {}", strip_position(&e.to_string())))
                    })?;
                    let Some(p) = next else { break };
                    check_span::<A::Error>(&what, p.start, p.end, out.last().map(|s| s.end), true)?;
                    out.push(PhoneSegment { phoneme: p.phone, start: p.start, end: p.end });
                }
                if out.is_empty() {
                    return Err(de::Error::custom(
                        "\"phones\" is empty; an alignment needs at least one phone",
                    ));
                }
                Ok(Phones(out))
            }
        }
        d.deserialize_seq(V)
    }
}

impl<'de> Deserialize<'de> for Words {
    fn deserialize<D: de::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = Words;
            fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                f.write_str("an array of {\"word\", \"start\", \"end\"} objects")
            }
            fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<Words, A::Error> {
                let mut out: Vec<WordSegment> = Vec::new();
                loop {
                    let what = format!("words[{}]", out.len());
                    let next = seq.next_element::<RawWord>().map_err(|e| {
                        de::Error::custom(format!("{what}: {}", strip_position(&e.to_string())))
                    })?;
                    let Some(w) = next else { break };
                    check_span::<A::Error>(&what, w.start, w.end, out.last().map(|s| s.end), false)?;
                    out.push(WordSegment { word: w.word, start: w.start, end: w.end });
                }
                Ok(Words(out))
            }
        }
        d.deserialize_seq(V)
    }
}

/// Writes `transcript` as JSON, atomically; see [`json_to_string`].
pub fn write_json_alignment(path: &Path, transcript: &TimedTranscript) -> Result<(), FormatError> {
    let origin = path.display().to_string();
    let out = json_to_string(transcript).map_err(|e| e.with_origin(&origin))?;
    atomic::write_with(path, |w| w.write_all(out.as_bytes())).map_err(|e| FormatError::io(path, e))
}

/// The JSON text of `transcript`: keys in the order `format`, `version`, `phones`, `words`
/// (omitted when `None`), one phone or word object per line, a trailing newline. Silence is
/// written `sil`. Words are checked as the reader checks them.
pub fn json_to_string(transcript: &TimedTranscript) -> Result<String, FormatError> {
    if let Some(words) = &transcript.words {
        let mut previous_end = None;
        for (i, w) in words.iter().enumerate() {
            check_span::<serde_json::Error>(&format!("words[{i}]"), w.start, w.end, previous_end, false)
                .map_err(|e| {
                    FormatError::new(
                        MEMORY_ORIGIN,
                        None,
                        FormatErrorKind::Unrepresentable { detail: e.to_string() },
                    )
                })?;
            previous_end = Some(w.end);
        }
    }
    let s = |v: &str| serde_json::Value::from(v).to_string();
    let n = |v: f64| serde_json::Value::from(v).to_string();
    let mut out = String::new();
    out.push_str(&format!(
        "{{\n  \"format\": {},\n  \"version\": {JSON_VERSION},\n  \"phones\": [\n",
        s(JSON_FORMAT_TAG)
    ));
    let phones: Vec<String> = transcript
        .phones
        .segments()
        .iter()
        .map(|p| {
            format!(
                "    {{\"phone\": {}, \"start\": {}, \"end\": {}}}",
                s(phone_label(p.phoneme)),
                n(p.start),
                n(p.end)
            )
        })
        .collect();
    out.push_str(&phones.join(",\n"));
    out.push_str("\n  ]");
    if let Some(words) = &transcript.words {
        if words.is_empty() {
            out.push_str(",\n  \"words\": []");
        } else {
            let words: Vec<String> = words
                .iter()
                .map(|w| {
                    format!(
                        "    {{\"word\": {}, \"start\": {}, \"end\": {}}}",
                        s(&w.word),
                        n(w.start),
                        n(w.end)
                    )
                })
                .collect();
            out.push_str(",\n  \"words\": [\n");
            out.push_str(&words.join(",\n"));
            out.push_str("\n  ]");
        }
    }
    out.push_str("\n}\n");
    Ok(out)
}
