//! JSON and CSV alignments written by other tools, read into [`RawTier`]s:
//!
//! * **Gentle** — `{"transcript", "words": [...]}` or the bare `words` array; each aligned word
//!   (`"case": "success"`) has `start` and `phones: [{"phone": "dh_B", "duration": 0.17}]`, the
//!   phones following each other from the word's start; the position suffixes `_B _I _E _S` are
//!   dropped, words without times (`not-found-in-audio`) are skipped (silence).
//! * **MFA JSON** — `{"start", "end", "tiers": {"phones": {"type": "interval", "entries":
//!   [[start, end, label], ...]}, ...}}`, tier names as in TextGrids (`<speaker> - phones`).
//! * **MFA CSV** — `Begin,End,Label,Type,Speaker`.
//! * **TTS phone timings** — objects `{"phoneme": "h", "start": 0.0, "duration": 0.05}` (or
//!   `phone`/`symbol`; `end` instead of `duration`; `start_ms`, `duration_ms`, `end_ms` in
//!   milliseconds), as a bare array or under `"phonemes"`/`"phones"`; or a CSV with such a header.

use serde_json::Value;
use triseme_core::WordSegment;

use crate::interop::{RawLabel, RawTier, SourceFormat};
use crate::{FormatError, FormatErrorKind};

fn err(origin: &str, line: Option<usize>, detail: String) -> FormatError {
    FormatError::new(origin, line, FormatErrorKind::UnknownFormat { detail })
}

fn is_gentle_word(v: &Value) -> bool {
    v.get("alignedWord").is_some()
        || v.get("case").is_some()
        || v.get("k_word").is_some()
        || v.get("fail").is_some()
}

fn tts_key(v: &Value) -> bool {
    ["phoneme", "phone", "symbol"].iter().any(|k| v.get(*k).is_some_and(Value::is_string))
        && ["start", "start_ms"].iter().any(|k| v.get(*k).is_some_and(Value::is_number))
}

/// Which JSON schema `value` follows, if any.
pub(crate) fn json_kind(value: &Value) -> Option<SourceFormat> {
    match value {
        Value::Object(m) => {
            if m.contains_key("format") {
                return Some(SourceFormat::TrisemeJson);
            }
            if m.get("tiers").is_some_and(Value::is_object) {
                return Some(SourceFormat::MfaJson);
            }
            if let Some(Value::Array(words)) = m.get("words")
                && (words.is_empty() || words.iter().any(is_gentle_word) || m.contains_key("transcript"))
            {
                return Some(SourceFormat::GentleJson);
            }
            for key in ["phonemes", "phones"] {
                if let Some(Value::Array(items)) = m.get(key)
                    && items.first().is_some_and(tts_key)
                {
                    return Some(SourceFormat::TtsJson);
                }
            }
            None
        }
        Value::Array(items) => {
            let first = items.first()?;
            if tts_key(first) {
                Some(SourceFormat::TtsJson)
            } else if items.iter().any(is_gentle_word) || first.get("word").is_some() {
                Some(SourceFormat::GentleJson)
            } else {
                None
            }
        }
        _ => None,
    }
}

fn number(v: &Value, key: &str) -> Option<f64> {
    v.get(key).and_then(Value::as_f64)
}

/// Gentle's JSON (both layouts: the object with `words`, and the bare `words` array).
pub(crate) fn gentle(value: &Value, origin: &str) -> Result<RawTier, FormatError> {
    let words = match value {
        Value::Object(m) => m.get("words").and_then(Value::as_array),
        Value::Array(a) => Some(a),
        _ => None,
    }
    .ok_or_else(|| err(origin, None, "Gentle JSON without a \"words\" array".to_owned()))?;
    let mut labels = Vec::new();
    let mut word_spans = Vec::new();
    for (wi, w) in words.iter().enumerate() {
        let success = w.get("case").and_then(Value::as_str).is_none_or(|c| c == "success");
        let (Some(start), Some(phones)) = (number(w, "start"), w.get("phones").and_then(Value::as_array))
        else {
            continue;
        };
        if !success {
            continue;
        }
        let mut t = start;
        for (pi, p) in phones.iter().enumerate() {
            let label = p.get("phone").and_then(Value::as_str).ok_or_else(|| {
                err(origin, None, format!("words[{wi}].phones[{pi}] has no \"phone\" string"))
            })?;
            let duration = number(p, "duration").ok_or_else(|| {
                err(origin, None, format!("words[{wi}].phones[{pi}] ({label:?}) has no numeric \"duration\""))
            })?;
            let base = match label.rsplit_once('_') {
                Some((b, "B" | "I" | "E" | "S")) => b,
                _ => label,
            };
            labels.push(RawLabel { start: t, end: t + duration, label: base.to_owned(), line: None });
            t += duration;
        }
        let word = w.get("word").or_else(|| w.get("alignedWord")).and_then(Value::as_str).unwrap_or("");
        let end = number(w, "end").unwrap_or(t);
        if end > start {
            word_spans.push(WordSegment { word: word.to_owned(), start, end });
        }
    }
    if labels.is_empty() {
        return Err(err(
            origin,
            None,
            format!(
                "Gentle JSON with no phone timings: none of its {} words has \"case\": \"success\" with \"start\" and \
                 \"phones\" (the older word-only output has no phones); re-run Gentle (0.10 or later writes \
                 words[].phones[]) or align with MFA",
                words.len()
            ),
        ));
    }
    Ok(RawTier { name: None, labels, words: Some(word_spans), utterance: None, unit: "phone" })
}

/// MFA's JSON: every tier of `tiers`, in the file's key order (sorted by serde_json).
pub(crate) fn mfa_json_tiers(value: &Value, origin: &str) -> Result<Vec<RawTier>, FormatError> {
    let tiers = value
        .get("tiers")
        .and_then(Value::as_object)
        .ok_or_else(|| err(origin, None, "MFA JSON without a \"tiers\" object".to_owned()))?;
    let mut out = Vec::with_capacity(tiers.len());
    for (name, tier) in tiers {
        let entries = tier
            .get("entries")
            .and_then(Value::as_array)
            .ok_or_else(|| err(origin, None, format!("MFA JSON tier {name:?} has no \"entries\" array")))?;
        let mut labels = Vec::with_capacity(entries.len());
        for (i, e) in entries.iter().enumerate() {
            let parsed = e.as_array().and_then(|a| match a.as_slice() {
                [s, e, l, ..] => Some((s.as_f64()?, e.as_f64()?, l.as_str()?.to_owned())),
                _ => None,
            });
            let (start, end, label) = parsed.ok_or_else(|| {
                err(origin, None, format!("tiers.{name:?}.entries[{i}] is not [start, end, \"label\"]: {e}"))
            })?;
            labels.push(RawLabel { start, end, label, line: None });
        }
        out.push(RawTier { name: Some(name.clone()), labels, words: None, utterance: None, unit: "entry" });
    }
    Ok(out)
}

/// The TTS timing objects of `value`.
pub(crate) fn tts_json(value: &Value, origin: &str) -> Result<RawTier, FormatError> {
    let items = match value {
        Value::Array(a) => Some(a),
        Value::Object(m) => m.get("phonemes").or_else(|| m.get("phones")).and_then(Value::as_array),
        _ => None,
    }
    .ok_or_else(|| err(origin, None, "phone timings: expected an array of phoneme objects".to_owned()))?;
    let mut labels = Vec::with_capacity(items.len());
    for (i, item) in items.iter().enumerate() {
        let label = ["phoneme", "phone", "symbol"]
            .iter()
            .find_map(|k| item.get(*k).and_then(Value::as_str))
            .ok_or_else(|| err(origin, None, format!("phone timing [{i}] has no \"phoneme\" string")))?;
        let (start, end) =
            timing(|k| number(item, k), &format!("phone timing [{i}] ({label:?})"), origin, None)?;
        labels.push(RawLabel { start, end, label: label.to_owned(), line: None });
    }
    Ok(RawTier { name: None, labels, words: None, utterance: None, unit: "phone" })
}

/// Start and end from `start`+`duration` or `start`+`end`, in seconds or (`_ms`) milliseconds.
fn timing(
    get: impl Fn(&str) -> Option<f64>,
    what: &str,
    origin: &str,
    line: Option<usize>,
) -> Result<(f64, f64), FormatError> {
    for (suffix, scale) in [("", 1.0), ("_ms", 1e-3)] {
        if let Some(start) = get(&format!("start{suffix}")) {
            if let Some(d) = get(&format!("duration{suffix}")) {
                return Ok((start * scale, (start + d) * scale));
            }
            if let Some(e) = get(&format!("end{suffix}")) {
                return Ok((start * scale, e * scale));
            }
        }
    }
    Err(err(
        origin,
        line,
        format!(
            "{what}: needs \"start\" with \"duration\" or \"end\" (seconds; or the same with _ms in milliseconds)"
        ),
    ))
}

fn split_csv(line: &str) -> Vec<String> {
    let sep = if line.contains('\t') && !line.contains(',') { '\t' } else { ',' };
    let mut out = Vec::new();
    let mut cur = String::new();
    let mut quoted = false;
    let mut chars = line.chars().peekable();
    while let Some(c) = chars.next() {
        match c {
            '"' if quoted && chars.peek() == Some(&'"') => {
                cur.push('"');
                chars.next();
            }
            '"' => quoted = !quoted,
            c if c == sep && !quoted => out.push(std::mem::take(&mut cur)),
            c => cur.push(c),
        }
    }
    out.push(cur);
    out.into_iter().map(|s| s.trim().to_owned()).collect()
}

/// Which CSV layout a header line is, if any.
pub(crate) fn csv_kind(first_line: &str) -> Option<SourceFormat> {
    if !(first_line.contains(',') || first_line.contains('\t')) {
        return None;
    }
    let header: Vec<String> = split_csv(first_line).into_iter().map(|h| h.to_ascii_lowercase()).collect();
    let has = |k: &str| header.iter().any(|h| h == k);
    if has("begin") && has("end") && has("label") && has("type") {
        return Some(SourceFormat::MfaCsv);
    }
    if (has("phoneme") || has("phone") || has("symbol")) && (has("start") || has("start_ms")) {
        return Some(SourceFormat::TtsCsv);
    }
    None
}

/// Rows of a CSV as (line number, header-keyed cells).
fn csv_rows(text: &str) -> (Vec<String>, Vec<(usize, Vec<String>)>) {
    let mut lines = crate::text::lines(text).filter(|(_, l)| !l.trim().is_empty());
    let header = lines.next().map(|(_, l)| split_csv(l)).unwrap_or_default();
    let header = header.into_iter().map(|h| h.to_ascii_lowercase()).collect();
    (header, lines.map(|(n, l)| (n, split_csv(l))).collect())
}

/// MFA's CSV output: one tier per (speaker, type), named like MFA's TextGrid tiers.
pub(crate) fn mfa_csv_tiers(text: &str, origin: &str) -> Result<Vec<RawTier>, FormatError> {
    let (header, rows) = csv_rows(text);
    let col = |k: &str| header.iter().position(|h| h == k);
    let (Some(b), Some(e), Some(l), Some(t)) = (col("begin"), col("end"), col("label"), col("type")) else {
        return Err(err(origin, Some(1), "MFA CSV needs the columns Begin, End, Label, Type".to_owned()));
    };
    let s = col("speaker");
    let mut rows_by: Vec<(String, String, Vec<RawLabel>)> = Vec::new();
    for (line, cells) in rows {
        let get = |i: usize| cells.get(i).map(String::as_str).unwrap_or("");
        let parse = |i: usize, what: &str| {
            get(i).parse::<f64>().map_err(|_| {
                FormatError::new(
                    origin,
                    Some(line),
                    FormatErrorKind::Expected {
                        expected: format!("a {what} time in seconds"),
                        found: get(i).to_owned(),
                    },
                )
            })
        };
        let (start, end) = (parse(b, "Begin")?, parse(e, "End")?);
        let speaker = s.map(|i| get(i).to_owned()).unwrap_or_default();
        let kind = get(t).to_owned();
        let label = RawLabel { start, end, label: get(l).to_owned(), line: Some(line) };
        match rows_by.iter_mut().find(|(sp, k, _)| *sp == speaker && *k == kind) {
            Some((_, _, v)) => v.push(label),
            None => rows_by.push((speaker, kind, vec![label])),
        }
    }
    let speakers: std::collections::BTreeSet<&str> = rows_by.iter().map(|(s, _, _)| s.as_str()).collect();
    let several = speakers.len() > 1;
    Ok(rows_by
        .iter()
        .map(|(speaker, kind, labels)| RawTier {
            name: Some(if several { format!("{speaker} - {kind}") } else { kind.clone() }),
            labels: labels.clone(),
            words: None,
            utterance: None,
            unit: "row",
        })
        .collect())
}

/// A CSV of TTS phone timings.
pub(crate) fn tts_csv(text: &str, origin: &str) -> Result<RawTier, FormatError> {
    let (header, rows) = csv_rows(text);
    let col = |k: &str| header.iter().position(|h| h == k);
    let label_col = col("phoneme").or_else(|| col("phone")).or_else(|| col("symbol"));
    let Some(lc) = label_col else {
        return Err(err(origin, Some(1), "phone timings CSV needs a phoneme column".to_owned()));
    };
    let mut labels = Vec::with_capacity(rows.len());
    for (line, cells) in rows {
        let label = cells.get(lc).cloned().unwrap_or_default();
        let (start, end) = timing(
            |k| col(k).and_then(|i| cells.get(i)).and_then(|v| v.parse::<f64>().ok()),
            &format!("row for {label:?}"),
            origin,
            Some(line),
        )?;
        labels.push(RawLabel { start, end, label, line: Some(line) });
    }
    Ok(RawTier { name: None, labels, words: None, utterance: None, unit: "row" })
}
