//! Line-based label files of speech tools, read into [`RawTier`]s: HTK label files and HVite
//! `.rec` output (times in 100 ns, or seconds when written with a decimal point), HTS
//! full-context labels (the centre phone, state-level files merged), HTK master label files
//! (`#!MLF!#`, one utterance chosen by name), and xlabel files (Festival, EMU, ESPS: a header
//! ending in `#`, then `end_time colour label` lines, times in seconds).

use triseme_core::WordSegment;

use crate::interop::{RawLabel, RawTier};
use crate::{FormatError, FormatErrorKind, text};

/// HTK's time unit: 10^7 per second.
const HTK_UNITS_PER_SECOND: f64 = 1e7;

/// The phone of an HTS full-context label or an HTK triphone: `x^x-sil+hh=iy@...` → `sil`,
/// `sil-hh+iy` → `hh`, `hh+iy` → `hh`; other labels are returned unchanged. A state suffix
/// `[2]` is removed first.
pub(crate) fn centre_phone(label: &str) -> &str {
    let label = strip_state(label);
    if !(label.contains('+') || label.contains('^')) {
        return label;
    }
    let head = match label.find('+') {
        Some(p) => &label[..p],
        None => label.split(['=', '@', '/']).next().unwrap_or(label),
    };
    match head.rfind('-') {
        Some(p) => &head[p + 1..],
        None => head.rsplit('^').next().unwrap_or(head),
    }
}

/// `label[3]` → `label` (HTS state-level alignments).
fn strip_state(label: &str) -> &str {
    if let Some(open) = label.rfind('[')
        && label.ends_with(']')
        && label[open + 1..label.len() - 1].chars().all(|c| c.is_ascii_digit())
        && open + 2 < label.len()
    {
        return &label[..open];
    }
    label
}

/// A time field: an integer in 100 ns units, or seconds when `seconds` (the file writes
/// decimal points).
fn time(field: &str, seconds: bool, what: &str, line: usize, origin: &str) -> Result<f64, FormatError> {
    let v = if seconds {
        field.parse::<f64>().ok()
    } else {
        field.parse::<u64>().ok().map(|v| v as f64 / HTK_UNITS_PER_SECOND)
    };
    match v {
        Some(v) if v.is_finite() && v >= 0.0 => Ok(v),
        _ => Err(FormatError::new(
            origin,
            Some(line),
            FormatErrorKind::Expected {
                expected: format!(
                    "{} {what} time ({})",
                    if what.starts_with(['a', 'e', 'i', 'o', 'u']) { "an" } else { "a" },
                    if seconds { "seconds, not negative" } else { "a non-negative integer in 100 ns units" }
                ),
                found: field.to_owned(),
            },
        )),
    }
}

/// Timed `start end label ...` lines (HTK `.lab`/`.rec`, an MLF entry) into labels; HTS
/// full-context labels become their centre phone and consecutive states of one phone merge.
/// Returns whether the labels were full-context.
fn timed_lines<'a>(
    lines: impl Iterator<Item = (usize, &'a str)> + Clone,
    origin: &str,
) -> Result<(Vec<RawLabel>, Vec<WordSegment>), FormatError> {
    let seconds = lines.clone().any(|(_, l)| {
        let mut f = l.split_whitespace();
        matches!((f.next(), f.next()), (Some(a), Some(b)) if a.contains('.') || b.contains('.'))
    });
    let mut out: Vec<RawLabel> = Vec::new();
    let mut full: Vec<String> = Vec::new();
    let mut words: Vec<WordSegment> = Vec::new();
    for (line_no, line) in lines {
        let line = line.trim();
        if line.is_empty() {
            continue;
        }
        if line == "///" {
            break;
        }
        let fields: Vec<&str> = line.split_whitespace().collect();
        if fields.len() < 3 || fields[0].parse::<f64>().is_err() {
            let found = line.to_owned();
            let expected = if fields.len() == 1 {
                "\"<start> <end> <label>\": this entry has labels without times (a transcription, not an alignment)"
            } else {
                "\"<start> <end> <label>\" with times in 100 ns units (or seconds)"
            };
            return Err(FormatError::new(
                origin,
                Some(line_no),
                FormatErrorKind::Expected { expected: expected.to_owned(), found },
            ));
        }
        let start = time(fields[0], seconds, "start", line_no, origin)?;
        let end = time(fields[1], seconds, "end", line_no, origin)?;
        let label = fields[2];
        let context = strip_state(label);
        // HVite's -o with words: `start end phone score WORD` (the word on its first phone).
        if fields.len() >= 5 && fields[3].parse::<f64>().is_ok() {
            words.push(WordSegment { word: fields[4].to_owned(), start, end });
        } else if let Some(w) = words.last_mut() {
            w.end = w.end.max(end);
        }
        if context != label
            && let (Some(prev), Some(prev_full)) = (out.last_mut(), full.last())
            && prev_full == context
            && (prev.end - start).abs() < 1e-9
        {
            prev.end = end;
            continue;
        }
        out.push(RawLabel { start, end, label: centre_phone(label).to_owned(), line: Some(line_no) });
        full.push(context.to_owned());
    }
    Ok((out, words))
}

/// An HTK/HTS label file (one utterance).
pub(crate) fn parse_htk(text: &str, origin: &str) -> Result<RawTier, FormatError> {
    let lines: Vec<(usize, &str)> = text::lines(text).collect();
    let (labels, words) = timed_lines(lines.iter().copied(), origin)?;
    Ok(RawTier {
        name: None,
        labels,
        words: (!words.is_empty()).then_some(words),
        utterance: None,
        unit: "label",
    })
}

/// The name of an MLF entry: `"*/bbaf2n.lab"` → `bbaf2n`.
fn entry_name(pattern: &str) -> String {
    let p = pattern.trim().trim_matches('"');
    let base = p.rsplit(['/', '\\']).next().unwrap_or(p);
    match base.rsplit_once('.') {
        Some((stem, _)) if !stem.is_empty() => stem.to_owned(),
        _ => base.to_owned(),
    }
}

/// An HTK master label file: `#!MLF!#`, then entries `"pattern"` … `.`. With one entry it is
/// read; with several, `utterance` picks one by name (the pattern's file stem, or the pattern).
pub(crate) fn parse_mlf(text: &str, origin: &str, utterance: Option<&str>) -> Result<RawTier, FormatError> {
    let lines: Vec<(usize, &str)> = text::lines(text).collect();
    let mut entries: Vec<(String, String, usize, usize)> = Vec::new(); // name, pattern, first, end (exclusive)
    let mut i = 0;
    while i < lines.len() && lines[i].1.trim().is_empty() {
        i += 1;
    }
    i += 1; // #!MLF!#
    while i < lines.len() {
        let (line_no, line) = lines[i];
        let t = line.trim();
        if t.is_empty() {
            i += 1;
            continue;
        }
        if !t.starts_with('"') {
            return Err(FormatError::new(
                origin,
                Some(line_no),
                FormatErrorKind::Expected {
                    expected: "an entry name in quotes, e.g. \"*/utt1.lab\"".to_owned(),
                    found: t.to_owned(),
                },
            ));
        }
        let pattern = t.split_whitespace().next().unwrap_or(t).to_owned();
        let first = i + 1;
        let mut j = first;
        while j < lines.len() && lines[j].1.trim() != "." {
            if lines[j].1.trim().starts_with('"') && j > first {
                break;
            }
            j += 1;
        }
        entries.push((entry_name(&pattern), pattern, first, j));
        i = j + 1;
    }
    let names: Vec<String> = entries.iter().map(|e| e.0.clone()).collect();
    let chosen = match utterance {
        Some(want) => {
            let want_name = entry_name(want);
            entries.iter().position(|e| e.0 == want_name || e.1.trim_matches('"') == want.trim()).ok_or_else(
                || {
                    FormatError::new(
                        origin,
                        None,
                        FormatErrorKind::AmbiguousUtterance {
                            what: format!("no utterance named {want:?}"),
                            count: names.len(),
                            names: names.iter().take(8).cloned().collect(),
                        },
                    )
                },
            )?
        }
        None if entries.len() == 1 => 0,
        None => {
            return Err(FormatError::new(
                origin,
                None,
                FormatErrorKind::AmbiguousUtterance {
                    what: if entries.is_empty() {
                        "no utterance".to_owned()
                    } else {
                        "several utterances".to_owned()
                    },
                    count: names.len(),
                    names: names.iter().take(8).cloned().collect(),
                },
            ));
        }
    };
    let (name, _, first, end) = &entries[chosen];
    let (labels, words) = timed_lines(lines[*first..*end].iter().copied(), origin)?;
    Ok(RawTier {
        name: None,
        labels,
        words: (!words.is_empty()).then_some(words),
        utterance: Some(name.clone()),
        unit: "label",
    })
}

/// Header keys of xlabel files (ESPS/Festival/EMU), including Festival's `seperator` spelling.
const XLABEL_KEYS: &[&str] =
    &["signal", "type", "color", "colour", "comment", "font", "separator", "seperator", "nfields", "file"];

/// Whether `text` starts with an xlabel header: known keys, then a line `#`.
pub(crate) fn looks_like_xlabel(text: &str) -> bool {
    for (_, line) in text::lines(text).take(40) {
        let t = line.trim();
        if t == "#" {
            return true;
        }
        if t.is_empty() {
            continue;
        }
        let key = t.split_whitespace().next().unwrap_or("").to_ascii_lowercase();
        if !XLABEL_KEYS.contains(&key.as_str()) {
            return false;
        }
    }
    false
}

/// The first whitespace-separated field of `s` and the rest (trimmed).
fn split_field(s: &str) -> (&str, &str) {
    let s = s.trim_start();
    match s.find(char::is_whitespace) {
        Some(p) => (&s[..p], s[p..].trim_start()),
        None => (s, ""),
    }
}

/// An xlabel file: each line after `#` is `end_time colour label` (fields after the label's
/// separator are ignored); a label spans from the previous end time (0 for the first).
pub(crate) fn parse_xlabel(text: &str, origin: &str) -> Result<RawTier, FormatError> {
    let mut separator = ';';
    let mut in_body = false;
    let mut labels: Vec<RawLabel> = Vec::new();
    let mut previous = 0.0f64;
    for (line_no, line) in text::lines(text) {
        let t = line.trim();
        if !in_body {
            if t == "#" {
                in_body = true;
            } else if let Some(rest) = t.strip_prefix("separator").or_else(|| t.strip_prefix("seperator")) {
                separator = rest.trim().chars().next().unwrap_or(';');
            }
            continue;
        }
        if t.is_empty() {
            continue;
        }
        let (end_field, after) = split_field(t);
        let (_colour, rest) = split_field(after);
        let end: f64 =
            end_field.parse().ok().filter(|v: &f64| v.is_finite() && *v >= 0.0).ok_or_else(|| {
                FormatError::new(
                    origin,
                    Some(line_no),
                    FormatErrorKind::Expected {
                        expected: "\"<end time in seconds> <colour> <label>\"".to_owned(),
                        found: t.to_owned(),
                    },
                )
            })?;
        let label = rest.split(separator).next().unwrap_or("").trim().to_owned();
        labels.push(RawLabel { start: previous, end, label, line: Some(line_no) });
        previous = previous.max(end);
    }
    if !in_body {
        return Err(FormatError::new(
            origin,
            None,
            FormatErrorKind::UnexpectedEof {
                expected: "the \"#\" line that ends an xlabel header".to_owned(),
            },
        ));
    }
    Ok(RawTier { name: None, labels, words: None, utterance: None, unit: "label" })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn centre_phones() {
        assert_eq!(centre_phone("x^x-sil+hh=iy@x_x/A:0_0_0/B:x-x-x@x-x"), "sil");
        assert_eq!(centre_phone("sil^hh-iy+t=er@2_1/A:0_0_0"), "iy");
        assert_eq!(centre_phone("sil-hh+iy"), "hh");
        assert_eq!(centre_phone("hh+iy"), "hh");
        assert_eq!(centre_phone("ax-h"), "ax-h");
        assert_eq!(centre_phone("x^x-sil+sil=ao@x_x/J:14+8-2[2]"), "sil");
        assert_eq!(centre_phone("aa"), "aa");
    }

    #[test]
    fn mlf_entry_names() {
        assert_eq!(entry_name("\"*/bbaf2n.lab\""), "bbaf2n");
        assert_eq!(entry_name("\"/data/x/utt.rec\""), "utt");
        assert_eq!(entry_name("\"utt\""), "utt");
    }
}
