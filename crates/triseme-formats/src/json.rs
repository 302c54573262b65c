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
use serde::de::{self, DeserializeOwned, Error as _, MapAccess, SeqAccess, Visitor};
use triseme_core::{Alignment, BOUNDARY_TOLERANCE, PhoneSegment, Phoneme, WordSegment};

use crate::textgrid::{alignment_error_index, phone_label};
use crate::{FormatError, FormatErrorKind, MEMORY_ORIGIN, TimedTranscript, atomic};

/// The value of the `format` key.
pub const JSON_FORMAT_TAG: &str = "triseme-alignment";
/// The schema version this crate reads and writes.
pub const JSON_VERSION: u64 = 1;

/// Reads a JSON alignment file.
pub fn read_json_alignment(path: &Path) -> Result<TimedTranscript, FormatError> {
    let bytes = crate::limits::read_capped(path, crate::limits::MAX_TEXT_BYTES, "text")?;
    parse_json_alignment(&bytes, &path.display().to_string())
}

/// Parses a JSON alignment. The phones must tile their range (sorted, no gaps or overlaps,
/// each of positive length, times finite and ≥ 0); words, when present, must be sorted,
/// non-overlapping, finite spans of positive length (gaps allowed).
pub fn parse_json_alignment(bytes: &[u8], origin: &str) -> Result<TimedTranscript, FormatError> {
    let bytes = bytes.strip_prefix(b"\xEF\xBB\xBF").unwrap_or(bytes);
    #[derive(Deserialize)]
    #[serde(rename = "TrisemeAlignment")]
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
    let segments = doc
        .phones
        .0
        .into_iter()
        .map(|s| PhoneSegment {
            phoneme: s.phoneme.expect("phone spans carry a phoneme"),
            start: s.start,
            end: s.end,
        })
        .collect();
    let phones = Alignment::new(segments).map_err(|error| {
        let context = match alignment_error_index(&error) {
            Some(i) => format!("phones[{i}]"),
            None => "phones".to_owned(),
        };
        FormatError::new(origin, None, FormatErrorKind::Alignment { context, error })
    })?;
    let words = doc.words.map(|w| {
        w.0.into_iter().map(|s| WordSegment { word: s.label, start: s.start, end: s.end }).collect()
    });
    Ok(TimedTranscript { phones, words })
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
#[serde(deny_unknown_fields, rename = "TrisemeAlignment")]
struct Doc {
    #[allow(dead_code)] // checked by the header pass
    format: String,
    #[allow(dead_code)] // checked by the header pass
    version: u64,
    phones: Phones,
    #[serde(default)]
    words: Option<Words>,
}

#[derive(Clone, Copy, PartialEq)]
enum SpanKind {
    Phone,
    Word,
}

impl SpanKind {
    fn array(self) -> &'static str {
        match self {
            SpanKind::Phone => "phones",
            SpanKind::Word => "words",
        }
    }

    fn label_key(self) -> &'static str {
        match self {
            SpanKind::Phone => "phone",
            SpanKind::Word => "word",
        }
    }
}

/// One `{"phone"|"word", "start", "end"}` object, validated against its predecessor while
/// serde_json is still inside the object, so the error's position is the object's.
#[derive(Clone, Copy)]
struct SpanSeed {
    kind: SpanKind,
    index: usize,
    previous_end: Option<f64>,
}

struct RawSpan {
    label: String,
    phoneme: Option<Phoneme>,
    start: f64,
    end: f64,
}

/// Prefixes a nested error with the element path, dropping its (re-added) position.
fn prefixed<E: de::Error>(what: &str, e: impl fmt::Display) -> E {
    E::custom(format!("{what}: {}", strip_position(&e.to_string())))
}

impl<'de> de::DeserializeSeed<'de> for SpanSeed {
    type Value = RawSpan;
    fn deserialize<D: de::Deserializer<'de>>(self, d: D) -> Result<RawSpan, D::Error> {
        d.deserialize_map(self)
    }
}

impl<'de> Visitor<'de> for SpanSeed {
    type Value = RawSpan;

    fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "a {{\"{}\", \"start\", \"end\"}} object", self.kind.label_key())
    }

    fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<RawSpan, A::Error> {
        let what = format!("{}[{}]", self.kind.array(), self.index);
        let label_key = self.kind.label_key();
        let (mut label, mut start, mut end): (Option<String>, Option<f64>, Option<f64>) = (None, None, None);
        while let Some(key) = map.next_key::<String>().map_err(|e| prefixed::<A::Error>(&what, e))? {
            let field = format!("{what}.{key}");
            let duplicate = || A::Error::custom(format!("{what}: duplicate field `{key}`"));
            if key == label_key {
                if label.is_some() {
                    return Err(duplicate());
                }
                label = Some(map.next_value().map_err(|e| prefixed::<A::Error>(&field, e))?);
            } else if key == "start" || key == "end" {
                let slot = if key == "start" { &mut start } else { &mut end };
                if slot.is_some() {
                    return Err(duplicate());
                }
                *slot = Some(map.next_value().map_err(|e| prefixed::<A::Error>(&field, e))?);
            } else {
                return Err(A::Error::custom(format!(
                    "{what}: unknown field `{key}`, expected `{label_key}`, `start` or `end`"
                )));
            }
        }
        let missing = |k: &str| A::Error::custom(format!("{what}: missing field `{k}`"));
        let label = label.ok_or_else(|| missing(label_key))?;
        let start = start.ok_or_else(|| missing("start"))?;
        let end = end.ok_or_else(|| missing("end"))?;
        let phoneme = match self.kind {
            SpanKind::Phone => Some(
                Phoneme::parse_label(&label)
                    .map_err(|e| prefixed::<A::Error>(&format!("{what}.phone"), e))?,
            ),
            SpanKind::Word => None,
        };
        check_span::<A::Error>(&what, start, end, self.previous_end, self.kind == SpanKind::Phone)?;
        Ok(RawSpan { label, phoneme, start, end })
    }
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

/// An array of spans of one kind.
struct Spans<const PHONES: bool>(Vec<RawSpan>);
type Phones = Spans<true>;
type Words = Spans<false>;

impl<'de, const PHONES: bool> Deserialize<'de> for Spans<PHONES> {
    fn deserialize<D: de::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V<const P: bool>;
        impl<'de, const P: bool> Visitor<'de> for V<P> {
            type Value = Spans<P>;
            fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                f.write_str(if P { "an array of phone objects" } else { "an array of word objects" })
            }
            fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<Spans<P>, A::Error> {
                let kind = if P { SpanKind::Phone } else { SpanKind::Word };
                let mut out: Vec<RawSpan> = Vec::new();
                while let Some(span) = seq.next_element_seed(SpanSeed {
                    kind,
                    index: out.len(),
                    previous_end: out.last().map(|s| s.end),
                })? {
                    out.push(span);
                }
                if P && out.is_empty() {
                    return Err(de::Error::custom(
                        "\"phones\" is empty; an alignment needs at least one phone",
                    ));
                }
                Ok(Spans(out))
            }
        }
        d.deserialize_seq(V::<PHONES>)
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
