//! TextGrid: both layouts, encodings, escaping, validation errors, conversions, round trips.

use triseme_core::{Alignment, AlignmentError, PhoneSegment, Phoneme, WordSegment};
use triseme_formats::{
    FormatErrorKind, Interval, IntervalTier, Point, PointTier, TextGrid, TextGridFormat, Tier,
    parse_textgrid, read_textgrid, read_textgrid_transcript, write_alignment_textgrid, write_textgrid,
};

use crate::{expect_err, utf16};

/// A long-format grid with an interval tier and a point tier (line numbers matter below).
pub const SAMPLE: &str = r#"File type = "ooTextFile"
Object class = "TextGrid"

xmin = 0
xmax = 1.5
tiers? <exists>
size = 2
item []:
    item [1]:
        class = "IntervalTier"
        name = "phones"
        xmin = 0
        xmax = 1.5
        intervals: size = 3
        intervals [1]:
            xmin = 0
            xmax = 0.5
            text = "sil"
        intervals [2]:
            xmin = 0.5
            xmax = 1
            text = "B"
        intervals [3]:
            xmin = 1
            xmax = 1.5
            text = "IY1"
    item [2]:
        class = "TextTier"
        name = "events"
        xmin = 0
        xmax = 1.5
        points: size = 1
        points [1]:
            number = 0.75
            mark = "click ""x"""
"#;

/// The same grid in Praat's short layout.
const SAMPLE_SHORT: &str = r#"File type = "ooTextFile"
Object class = "TextGrid"

0
1.5
<exists>
2
"IntervalTier"
"phones"
0
1.5
3
0
0.5
"sil"
0.5
1
"B"
1
1.5
"IY1"
"TextTier"
"events"
0
1.5
1
0.75
"click ""x"""
"#;

fn sample_grid() -> TextGrid {
    TextGrid::new(
        0.0,
        1.5,
        vec![
            Tier::Interval(IntervalTier {
                name: "phones".into(),
                xmin: 0.0,
                xmax: 1.5,
                intervals: vec![
                    Interval::new(0.0, 0.5, "sil"),
                    Interval::new(0.5, 1.0, "B"),
                    Interval::new(1.0, 1.5, "IY1"),
                ],
            }),
            Tier::Point(PointTier {
                name: "events".into(),
                xmin: 0.0,
                xmax: 1.5,
                points: vec![Point::new(0.75, "click \"x\"")],
            }),
        ],
    )
}

fn parse(text: &str) -> Result<TextGrid, triseme_formats::FormatError> {
    parse_textgrid(text.as_bytes(), "t.TextGrid")
}

#[test]
fn long_and_short_layouts_parse_to_the_same_grid() {
    let long = parse(SAMPLE).unwrap();
    let short = parse(SAMPLE_SHORT).unwrap();
    assert_eq!(long, sample_grid());
    assert_eq!(short, sample_grid());
    let Tier::Interval(phones) = &long.tiers[0] else { panic!("interval tier expected") };
    assert_eq!(phones.intervals[1].line, Some(22), "line of the text value");
    assert_eq!(long.origin(), "t.TextGrid");
}

#[test]
fn encodings_bom_crlf_and_comments() {
    let expected = sample_grid();
    let bom: Vec<u8> = b"\xEF\xBB\xBF".iter().copied().chain(SAMPLE.bytes()).collect();
    assert_eq!(parse_textgrid(&bom, "t").unwrap(), expected);
    assert_eq!(parse_textgrid(&utf16(SAMPLE, false), "t").unwrap(), expected);
    assert_eq!(parse_textgrid(&utf16(SAMPLE, true), "t").unwrap(), expected);
    assert_eq!(parse(&SAMPLE.replace('\n', "\r\n")).unwrap(), expected);
    assert_eq!(parse(&SAMPLE.replace(" = ", "=")).unwrap(), expected, "labels glued to their values");
    let commented = SAMPLE.replace("size = 2\n", "size = 2 ! two tiers\n! a whole-line comment\n");
    assert_eq!(parse(&commented).unwrap(), expected);
}

#[test]
fn utf16_text_with_non_ascii_and_multiline_labels() {
    let mut grid = sample_grid();
    let Tier::Interval(t) = &mut grid.tiers[0] else { unreachable!() };
    t.intervals[0].text = "ça «va» 日本\nsecond line".into();
    let text = grid.to_text(TextGridFormat::Long);
    for be in [false, true] {
        let back = parse_textgrid(&utf16(&text, be), "u16").unwrap();
        assert_eq!(back, grid);
    }
}

#[test]
fn round_trip_both_layouts_through_files() {
    let dir = tempfile::tempdir().unwrap();
    let grid = sample_grid();
    for format in [TextGridFormat::Long, TextGridFormat::Short] {
        let path = dir.path().join(format!("{format:?}.TextGrid"));
        write_textgrid(&path, &grid, format).unwrap();
        let back = read_textgrid(&path).unwrap();
        assert_eq!(back, grid, "{format:?}");
        assert_eq!(back.origin(), path.display().to_string());
    }
    // The long writer produces the fixture's layout exactly, except for number formatting.
    let text = grid.to_text(TextGridFormat::Long);
    assert!(
        text.contains("\n        intervals: size = 3 \n        intervals [1]:\n            xmin = 0 \n"),
        "{text}"
    );
    assert!(text.contains("            mark = \"click \"\"x\"\"\" \n"), "{text}");
}

#[test]
fn empty_grid_round_trips() {
    let grid = TextGrid::new(0.0, 2.0, vec![]);
    for format in [TextGridFormat::Long, TextGridFormat::Short] {
        assert_eq!(parse(&grid.to_text(format)).unwrap(), grid);
    }
}

#[test]
fn tier_lookup_is_case_insensitive() {
    let grid = parse(SAMPLE).unwrap();
    assert_eq!(grid.tier("PHONES").map(Tier::name), Some("phones"));
    assert_eq!(grid.tier("Events").map(Tier::class), Some("TextTier"));
    assert!(grid.tier("words").is_none());
}

#[test]
fn phones_become_an_alignment() {
    let grid = parse(SAMPLE).unwrap();
    let a = grid.phones().unwrap();
    let phones: Vec<Phoneme> = a.segments().iter().map(|s| s.phoneme).collect();
    assert_eq!(phones, [Phoneme::SIL, Phoneme::B, Phoneme::IY]);
    assert_eq!((a.start(), a.end()), (0.0, 1.5));
    let t = grid.transcript().unwrap();
    assert_eq!(t.words, None, "no words tier");
}

#[test]
fn gaps_in_a_non_praat_phone_tier_become_silence() {
    let text = SAMPLE.replace(
        "            xmin = 0.5\n            xmax = 1\n",
        "            xmin = 0.6\n            xmax = 1\n",
    );
    let a = parse(&text).unwrap().phones().unwrap();
    assert_eq!(a.len(), 4);
    assert_eq!(a.segments()[1], PhoneSegment { phoneme: Phoneme::SIL, start: 0.5, end: 0.6 });
}

#[test]
fn alignment_helper_writes_words_and_phones() {
    let segs =
        [(Phoneme::SIL, 0.0, 0.3), (Phoneme::B, 0.3, 0.4), (Phoneme::IH, 0.4, 0.5), (Phoneme::N, 0.5, 0.62)];
    let a = Alignment::new(
        segs.iter().map(|&(phoneme, start, end)| PhoneSegment { phoneme, start, end }).collect(),
    )
    .unwrap();
    let words = vec![WordSegment { word: "bin".into(), start: 0.3, end: 0.62 }];
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("a.TextGrid");
    write_alignment_textgrid(&path, &a, Some(&words), TextGridFormat::Long).unwrap();
    let grid = read_textgrid(&path).unwrap();
    assert_eq!(grid.tiers.iter().map(Tier::name).collect::<Vec<_>>(), ["words", "phones"]);
    let t = read_textgrid_transcript(&path).unwrap();
    assert_eq!(t.phones, a);
    // The words tier is padded with an empty (pause) interval so that it tiles the grid.
    let expected_words = vec![WordSegment { word: String::new(), start: 0.0, end: 0.3 }, words[0].clone()];
    assert_eq!(t.words, Some(expected_words));
    let Tier::Interval(phones) = &grid.tiers[1] else { unreachable!() };
    assert_eq!(phones.intervals[0].text, "sil");

    // Words outside the phones extend both tiers; the phones tier is padded with sil.
    let late = vec![WordSegment { word: "now".into(), start: 0.62, end: 0.9 }];
    let grid = TextGrid::from_alignment(&a, Some(&late)).unwrap();
    assert_eq!((grid.xmin, grid.xmax), (0.0, 0.9));
    let phones = grid.phones().unwrap();
    assert_eq!(
        phones.segments().last(),
        Some(&PhoneSegment { phoneme: Phoneme::SIL, start: 0.62, end: 0.9 })
    );

    // Overlapping words are refused.
    let bad = vec![
        WordSegment { word: "a".into(), start: 0.1, end: 0.4 },
        WordSegment { word: "b".into(), start: 0.3, end: 0.5 },
    ];
    let e = TextGrid::from_alignment(&a, Some(&bad)).unwrap_err();
    assert!(matches!(&e.kind, FormatErrorKind::Unsorted { what, .. } if what.contains("word 2")), "{e}");
}

#[test]
fn writer_refuses_invalid_grids_and_leaves_no_file() {
    let mut grid = sample_grid();
    let Tier::Interval(t) = &mut grid.tiers[0] else { unreachable!() };
    t.intervals[2].xmax = f64::NAN;
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("bad.TextGrid");
    let e = write_textgrid(&path, &grid, TextGridFormat::Long).unwrap_err();
    assert!(
        matches!(&e.kind, FormatErrorKind::NonFinite { what, .. } if what == "tier \"phones\" interval 3 xmax"),
        "{e}"
    );
    assert_eq!(e.origin, path.display().to_string());
    assert!(!path.exists());
}

// ------------------------------------------------------------------------------------------
// Malformed inputs: each names the exact kind and line.

#[test]
fn malformed_number_names_the_line_and_text() {
    let text = SAMPLE.replace("            xmax = 1\n", "            xmax = abc\n");
    let e = expect_err(
        parse(&text),
        Some(21),
        |k| matches!(k, FormatErrorKind::Expected { expected, found } if expected == "\"xmax = <number>\"" && found == "xmax = abc"),
    );
    assert_eq!(e.to_string(), "t.TextGrid:21: expected \"xmax = <number>\", found \"xmax = abc\"");
    let text = SAMPLE.replace("            xmax = 1\n", "            xmax = 1.0.0\n");
    expect_err(
        parse(&text),
        Some(21),
        |k| matches!(k, FormatErrorKind::Expected { found, .. } if found == "xmax = 1.0.0"),
    );
}

#[test]
fn missing_line_is_reported_where_the_label_differs() {
    let text = SAMPLE.replace("            xmax = 1\n", "");
    expect_err(
        parse(&text),
        Some(21),
        |k| matches!(k, FormatErrorKind::Expected { expected, found } if expected == "\"xmax = <number>\"" && found == "text = \"B\""),
    );
}

#[test]
fn short_layout_string_where_a_number_belongs() {
    let text = SAMPLE_SHORT.replacen("0.5\n1\n", "0.5\n\"one\"\n", 1);
    expect_err(
        parse(&text),
        Some(17),
        |k| matches!(k, FormatErrorKind::Expected { found, .. } if found == "\"one\""),
    );
}

#[test]
fn truncated_file_is_unexpected_eof_at_the_last_line() {
    let cut = SAMPLE.find("            text = \"B\"").unwrap();
    expect_err(
        parse(&SAMPLE[..cut]),
        Some(21),
        |k| matches!(k, FormatErrorKind::UnexpectedEof { expected } if expected == "\"text = <string>\""),
    );
    expect_err(parse(""), Some(1), |k| matches!(k, FormatErrorKind::UnexpectedEof { .. }));
}

#[test]
fn overlapping_intervals() {
    let text = SAMPLE.replace("            xmin = 0.5\n", "            xmin = 0.4\n");
    expect_err(parse(&text), Some(20), |k| {
        matches!(k, FormatErrorKind::Unsorted { what, start, previous_end }
            if what == "tier \"phones\" interval 2" && *start == 0.4 && *previous_end == 0.5)
    });
}

#[test]
fn unsorted_intervals() {
    let text = SAMPLE.replace(
        "            xmin = 1\n            xmax = 1.5\n",
        "            xmin = 0.1\n            xmax = 0.2\n",
    );
    expect_err(
        parse(&text),
        Some(24),
        |k| matches!(k, FormatErrorKind::Unsorted { what, .. } if what.ends_with("interval 3")),
    );
}

#[test]
fn nan_and_undefined_times() {
    let text = SAMPLE.replace("            xmax = 0.5\n", "            xmax = nan\n");
    expect_err(
        parse(&text),
        Some(17),
        |k| matches!(k, FormatErrorKind::NonFinite { what, value } if what == "tier \"phones\" interval 1 xmax" && value.is_nan()),
    );
    let text = SAMPLE.replace("            xmin = 0.5\n", "            xmin = --undefined--\n");
    expect_err(parse(&text), Some(20), |k| matches!(k, FormatErrorKind::NonFinite { .. }));
}

#[test]
fn zero_length_interval() {
    let text = SAMPLE.replace("            xmax = 1\n", "            xmax = 0.5\n");
    expect_err(parse(&text), Some(21), |k| {
        matches!(k, FormatErrorKind::EmptySpan { start: 0.5, end: 0.5, .. })
    });
}

#[test]
fn interval_outside_its_tier() {
    let text = SAMPLE.replace("            xmax = 1.5\n", "            xmax = 1.7\n");
    expect_err(
        parse(&text),
        Some(25),
        |k| matches!(k, FormatErrorKind::OutOfBounds { end, max, .. } if *end == 1.7 && *max == 1.5),
    );
}

#[test]
fn declared_size_larger_than_the_intervals() {
    let text = SAMPLE.replace("intervals: size = 3", "intervals: size = 4");
    expect_err(
        parse(&text),
        Some(27),
        |k| matches!(k, FormatErrorKind::CountMismatch { what, declared: 4, found: 3 } if what == "tier \"phones\" intervals"),
    );
    let text = SAMPLE.replace("size = 2\n", "size = 3\n");
    expect_err(parse(&text), Some(35), |k| {
        matches!(k, FormatErrorKind::CountMismatch { declared: 3, found: 2, .. })
    });
}

#[test]
fn declared_size_smaller_than_the_intervals() {
    let text = SAMPLE.replace("intervals: size = 3", "intervals: size = 2");
    expect_err(parse(&text), Some(23), |k| {
        matches!(k, FormatErrorKind::CountMismatch { declared: 2, found: 3, .. })
    });
    let text = SAMPLE.replace("size = 2\n", "size = 1\n");
    expect_err(
        parse(&text),
        Some(27),
        |k| matches!(k, FormatErrorKind::CountMismatch { what, declared: 1, found: 2 } if what == "tiers"),
    );
}

#[test]
fn misnumbered_interval_marker() {
    let text = SAMPLE.replace("intervals [2]:", "intervals [5]:");
    expect_err(
        parse(&text),
        Some(19),
        |k| matches!(k, FormatErrorKind::Expected { expected, found } if expected == "\"intervals [2]:\"" && found == "intervals [5]:"),
    );
}

#[test]
fn unterminated_string() {
    // A string may span lines, so an unclosed quote runs to the end of the file.
    let text = SAMPLE.replace("mark = \"click \"\"x\"\"\"", "mark = \"click");
    expect_err(
        parse(&text),
        Some(35),
        |k| matches!(k, FormatErrorKind::UnexpectedEof { expected } if expected.contains("line 35")),
    );
}

#[test]
fn trailing_values_after_the_last_tier() {
    let text = format!("{SAMPLE}1.5\n");
    expect_err(
        parse(&text),
        Some(36),
        |k| matches!(k, FormatErrorKind::TrailingContent { found } if found == "1.5"),
    );
}

#[test]
fn binary_and_wrong_class_files_are_unsupported() {
    expect_err(parse_textgrid(b"ooBinaryFile\x08TextGrid\0\0", "b"), Some(1), |k| {
        matches!(k, FormatErrorKind::Unsupported { .. })
    });
    let text = SAMPLE.replace("Object class = \"TextGrid\"", "Object class = \"Pitch 1\"");
    expect_err(parse(&text), Some(2), |k| matches!(k, FormatErrorKind::Unsupported { .. }));
    let text = SAMPLE.replace("class = \"TextTier\"", "class = \"FancyTier\"");
    expect_err(
        parse(&text),
        Some(28),
        |k| matches!(k, FormatErrorKind::Expected { found, .. } if found == "class = \"FancyTier\""),
    );
}

#[test]
fn bad_utf8_and_bad_utf16() {
    let mut bytes = SAMPLE.as_bytes().to_vec();
    let at = SAMPLE.find("\"B\"").unwrap() + 1;
    bytes[at] = 0xFF;
    expect_err(
        parse_textgrid(&bytes, "t"),
        Some(22),
        |k| matches!(k, FormatErrorKind::Encoding { encoding: "UTF-8", byte_offset, .. } if *byte_offset == at),
    );
    let mut bytes = utf16(SAMPLE, false);
    let unit = SAMPLE[..at].encode_utf16().count();
    bytes[2 + 2 * unit..2 + 2 * unit + 2].copy_from_slice(&0xD800u16.to_le_bytes());
    expect_err(
        parse_textgrid(&bytes, "t"),
        Some(22),
        |k| matches!(k, FormatErrorKind::Encoding { encoding: "UTF-16LE", byte_offset, .. } if *byte_offset == 2 + 2 * unit),
    );
    let mut odd = utf16(SAMPLE, true);
    odd.push(b'x');
    expect_err(parse_textgrid(&odd, "t"), Some(36), |k| {
        matches!(k, FormatErrorKind::Encoding { encoding: "UTF-16BE", .. })
    });
    let no_bom: Vec<u8> = utf16(SAMPLE, false)[2..].to_vec();
    expect_err(
        parse_textgrid(&no_bom, "t"),
        Some(1),
        |k| matches!(k, FormatErrorKind::Encoding { detail, .. } if detail.contains("UTF-16LE without a byte-order mark")),
    );
}

#[test]
fn unknown_phoneme_names_tier_interval_and_line() {
    let text = SAMPLE.replace("text = \"B\"", "text = \"XQ\"");
    let grid = parse(&text).unwrap();
    let e = expect_err(
        grid.phones(),
        Some(22),
        |k| matches!(k, FormatErrorKind::Phoneme { context, error } if context == "tier \"phones\" interval 2" && error.label == "XQ"),
    );
    assert!(
        e.to_string().starts_with("t.TextGrid:22: tier \"phones\" interval 2: unknown phoneme label \"XQ\""),
        "{e}"
    );
}

#[test]
fn negative_times_are_valid_praat_but_not_an_alignment() {
    let text = SAMPLE.replace("xmin = 0\n", "xmin = -1\n");
    let grid = parse(&text).unwrap();
    expect_err(grid.phones(), Some(18), |k| {
        matches!(k, FormatErrorKind::Alignment { context, error: AlignmentError::Negative { index: 0, .. } }
            if context == "tier \"phones\" interval 1")
    });
}

#[test]
fn missing_and_wrong_class_tiers() {
    let grid = parse(SAMPLE).unwrap();
    expect_err(
        grid.words(),
        None,
        |k| matches!(k, FormatErrorKind::MissingTier { name, available } if name == "words" && available == &["phones", "events"]),
    );
    expect_err(grid.alignment_from_tier("EVENTS"), None, |k| {
        matches!(k, FormatErrorKind::WrongTierClass { found: "TextTier", .. })
    });
}

#[test]
fn io_errors_name_the_path() {
    let e = read_textgrid(std::path::Path::new("/nonexistent/x.TextGrid")).unwrap_err();
    assert!(matches!(e.kind, FormatErrorKind::Io(_)));
    assert!(e.to_string().starts_with("/nonexistent/x.TextGrid: I/O error"), "{e}");
}

#[test]
fn long_writer_reproduces_the_fixture_layout_up_to_number_formatting() {
    let path = crate::fixture_dir().join("utterances/bbal7s.TextGrid");
    let original = std::fs::read_to_string(&path).unwrap();
    let written = read_textgrid(&path).unwrap().to_text(TextGridFormat::Long);
    assert_eq!(original.lines().count(), written.lines().count());
    for (a, b) in original.lines().zip(written.lines()) {
        if a == b {
            continue;
        }
        // Only `label = <number> ` lines may differ, and only in how the number is written.
        let split = |l: &str| l.rsplit_once(" = ").map(|(k, v)| (k.to_owned(), v.trim().parse::<f64>().ok()));
        let (ka, va) = split(a).unwrap_or_else(|| panic!("{a:?} vs {b:?}"));
        let (kb, vb) = split(b).unwrap_or_else(|| panic!("{a:?} vs {b:?}"));
        assert_eq!(ka, kb);
        assert!(va.is_some() && va == vb, "{a:?} vs {b:?}");
        assert!(a.ends_with(' ') && b.ends_with(' '), "Praat's trailing space");
    }
}
