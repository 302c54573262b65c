//! The JSON alignment schema: the documented example, round trips, errors with positions.

use triseme_core::{Alignment, PhoneSegment, Phoneme, WordSegment};
use triseme_formats::{
    FormatErrorKind, TimedTranscript, json_to_string, parse_json_alignment, read_json_alignment,
    write_json_alignment,
};

use crate::{expect_err, workspace_root};

fn transcript(words: Option<Vec<WordSegment>>) -> TimedTranscript {
    let segs = [
        (Phoneme::SIL, 0.0, 0.92),
        (Phoneme::B, 0.92, 1.0),
        (Phoneme::IH, 1.0, 1.1),
        (Phoneme::N, 1.1, 1.18),
    ];
    let phones = Alignment::new(
        segs.iter().map(|&(phoneme, start, end)| PhoneSegment { phoneme, start, end }).collect(),
    )
    .unwrap();
    TimedTranscript { phones, words }
}

fn parse(text: &str) -> Result<TimedTranscript, triseme_formats::FormatError> {
    parse_json_alignment(text.as_bytes(), "a.json")
}

#[test]
fn documented_example_parses_and_is_what_the_writer_writes() {
    let doc = std::fs::read_to_string(workspace_root().join("docs/formats.md")).unwrap();
    let start = doc.find("```json\n").expect("docs/formats.md has a ```json example") + "```json\n".len();
    let example = &doc[start..start + doc[start..].find("```").unwrap()];
    let t = parse(example).unwrap();
    assert_eq!(t.phones.len(), 4);
    assert_eq!(t.words.as_ref().map(Vec::len), Some(1));
    assert_eq!(json_to_string(&t).unwrap(), example, "the example is in the writer's exact layout");
}

#[test]
fn writer_layout_key_order_and_trailing_newline() {
    let t = transcript(Some(vec![WordSegment { word: "bin \"quoted\"".into(), start: 0.92, end: 1.18 }]));
    let text = json_to_string(&t).unwrap();
    assert!(
        text.starts_with("{\n  \"format\": \"triseme-alignment\",\n  \"version\": 1,\n  \"phones\": [\n"),
        "{text}"
    );
    assert!(text.contains("    {\"phone\": \"sil\", \"start\": 0.0, \"end\": 0.92},\n"), "{text}");
    assert!(text.contains("\"word\": \"bin \\\"quoted\\\"\""), "{text}");
    assert!(text.ends_with("]\n}\n"));
    let no_words = json_to_string(&transcript(None)).unwrap();
    assert!(!no_words.contains("words"));
    let empty_words = json_to_string(&transcript(Some(vec![]))).unwrap();
    assert!(empty_words.contains("\"words\": []"));
}

#[test]
fn round_trips_with_and_without_words() {
    let dir = tempfile::tempdir().unwrap();
    for words in [None, Some(vec![]), Some(vec![WordSegment { word: "bin".into(), start: 0.92, end: 1.18 }])]
    {
        let t = transcript(words);
        let path = dir.path().join("a.json");
        write_json_alignment(&path, &t).unwrap();
        assert_eq!(read_json_alignment(&path).unwrap(), t);
    }
}

#[test]
fn json_syntax_error_has_line_and_column() {
    let text = "{\n  \"format\": \"triseme-alignment\",\n  \"version\": 1,\n  \"phones\": [\n    {\"phone\": \"sil\" \"start\": 0}\n  ]\n}\n";
    let e = expect_err(parse(text), Some(5), |k| matches!(k, FormatErrorKind::Json { column: 21, .. }));
    assert!(e.to_string().starts_with("a.json:5: column 21: expected `,` or `}`"), "{e}");
}

fn doc(phones: &str) -> String {
    format!(
        "{{\n  \"format\": \"triseme-alignment\",\n  \"version\": 1,\n  \"phones\": [\n{phones}\n  ]\n}}\n"
    )
}

#[test]
fn unknown_phoneme_names_the_element_and_position() {
    let text = doc(
        "    {\"phone\": \"sil\", \"start\": 0.0, \"end\": 0.5},\n    {\"phone\": \"QQ\", \"start\": 0.5, \"end\": 0.7}",
    );
    let e = expect_err(parse(&text), Some(6), |k| {
        matches!(k, FormatErrorKind::Json { message, .. }
            if message.starts_with("phones[1].phone: unknown phoneme label \"QQ\""))
    });
    assert!(e.to_string().starts_with("a.json:6: column"), "{e}");
}

#[test]
fn gap_overlap_negative_and_empty_spans() {
    let gap = doc(
        "    {\"phone\": \"sil\", \"start\": 0.0, \"end\": 0.5},\n    {\"phone\": \"b\", \"start\": 0.6, \"end\": 0.7}",
    );
    expect_err(
        parse(&gap),
        Some(6),
        |k| matches!(k, FormatErrorKind::Json { message, .. } if message.contains("phones[1] starts at 0.6, leaving a gap")),
    );
    let overlap = doc(
        "    {\"phone\": \"sil\", \"start\": 0.0, \"end\": 0.5},\n    {\"phone\": \"b\", \"start\": 0.4, \"end\": 0.7}",
    );
    expect_err(
        parse(&overlap),
        Some(6),
        |k| matches!(k, FormatErrorKind::Json { message, .. } if message.contains("overlapping")),
    );
    let negative = doc("    {\"phone\": \"sil\", \"start\": -0.5, \"end\": 0.5}");
    expect_err(
        parse(&negative),
        Some(5),
        |k| matches!(k, FormatErrorKind::Json { message, .. } if message == "phones[0].start is negative: -0.5"),
    );
    let reversed = doc("    {\"phone\": \"sil\", \"start\": 0.5, \"end\": 0.5}");
    expect_err(
        parse(&reversed),
        Some(5),
        |k| matches!(k, FormatErrorKind::Json { message, .. } if message.contains("is not after start")),
    );
    expect_err(
        parse(&doc("")),
        Some(6),
        |k| matches!(k, FormatErrorKind::Json { message, .. } if message.contains("is empty")),
    );
}

#[test]
fn schema_errors() {
    let v2 = "{\"format\": \"triseme-alignment\", \"version\": 2, \"segments\": []}";
    expect_err(
        parse(v2),
        None,
        |k| matches!(k, FormatErrorKind::UnsupportedVersion { found, .. } if found == "2"),
    );
    let other = "{\"format\": \"something-else\", \"version\": 1}";
    expect_err(
        parse(other),
        None,
        |k| matches!(k, FormatErrorKind::WrongFormatTag { found } if found == "something-else"),
    );
    let unknown = doc("    {\"phone\": \"sil\", \"start\": 0.0, \"end\": 0.5, \"confidence\": 1}");
    expect_err(
        parse(&unknown),
        Some(5),
        |k| matches!(k, FormatErrorKind::Json { message, .. } if message.starts_with("phones[0]: unknown field `confidence`")),
    );
    let missing =
        "{\"format\": \"triseme-alignment\", \"phones\": [{\"phone\": \"sil\", \"start\": 0, \"end\": 1}]}";
    expect_err(
        parse(missing),
        Some(1),
        |k| matches!(k, FormatErrorKind::Json { message, .. } if message.contains("missing field `version`")),
    );
    let words = doc("    {\"phone\": \"sil\", \"start\": 0.0, \"end\": 0.5}").replace(
        "\n  ]\n}",
        "\n  ],\n  \"words\": [{\"word\": \"a\", \"start\": 0.3, \"end\": 0.4}, {\"word\": \"b\", \"start\": 0.2, \"end\": 0.5}]\n}",
    );
    expect_err(
        parse(&words),
        Some(7),
        |k| matches!(k, FormatErrorKind::Json { message, .. } if message.starts_with("words[1] starts at 0.2")),
    );
}

#[test]
fn writer_refuses_non_finite_words() {
    let t = transcript(Some(vec![WordSegment { word: "x".into(), start: f64::NAN, end: 1.0 }]));
    let e = json_to_string(&t).unwrap_err();
    assert!(
        matches!(&e.kind, FormatErrorKind::Unrepresentable { detail } if detail.contains("words[0].start is not finite")),
        "{e}"
    );
}

/// Fuzzing found this (`fuzz/artifacts/json_alignment/crash-be50…`): serde_json's default
/// float parser is not correctly rounded, so a word start of 1.05444… (80 digits) read as
/// 1.0544444444444443, was written as that, and read back as 1.0544444444444445. The workspace
/// enables serde_json's `float_roundtrip`; every written time now reads back bit for bit.
#[test]
fn times_read_back_bit_for_bit() {
    let long = format!("1.05{}", "4".repeat(80));
    let text = format!(
        r#"{{"format": "triseme-alignment", "version": 1, "phones": [{{"phone": "sil", "start": 0, "end": 2}}], "words": [{{"word": "at", "start": {long}, "end": 1.13}}]}}"#
    );
    let t = parse(&text).unwrap();
    let start = t.words.as_ref().unwrap()[0].start;
    assert_eq!(start, long.parse::<f64>().unwrap(), "correctly rounded, as Rust's parser does");
    let back = parse(&json_to_string(&t).unwrap()).unwrap();
    assert_eq!(back, t);
    for v in [1.0544444444444443f64, 0.1 + 0.2, 2.9699999999999998, 1e3 / 7.0] {
        let text = format!(
            r#"{{"format": "triseme-alignment", "version": 1, "phones": [{{"phone": "sil", "start": 0, "end": {v}}}]}}"#
        );
        assert_eq!(parse(&text).unwrap().phones.end().to_bits(), v.to_bits(), "{v}");
    }
}
