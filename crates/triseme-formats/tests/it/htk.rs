//! HTK `.lab` and TIMIT `.phn`: parsing, closure merging, gaps, errors, round trips.

use triseme_core::{Alignment, AlignmentError, PhoneSegment, Phoneme};
use triseme_formats::{
    FormatErrorKind, htk_lab_to_string, parse_htk_lab, parse_timit_phn, parse_timit_phn_with_rate,
    read_htk_lab, read_timit_phn, read_timit_phn_with_rate, timit_phn_to_string, write_htk_lab,
    write_timit_phn,
};

use crate::expect_err;

fn phonemes(a: &Alignment) -> Vec<Phoneme> {
    a.segments().iter().map(|s| s.phoneme).collect()
}

fn alignment(segs: &[(Phoneme, f64, f64)]) -> Alignment {
    Alignment::new(segs.iter().map(|&(phoneme, start, end)| PhoneSegment { phoneme, start, end }).collect())
        .unwrap()
}

fn assert_close(a: &Alignment, b: &Alignment, tol: f64) {
    assert_eq!(phonemes(a), phonemes(b));
    for (x, y) in a.segments().iter().zip(b.segments()) {
        assert!((x.start - y.start).abs() <= tol && (x.end - y.end).abs() <= tol, "{x:?} vs {y:?}");
    }
}

#[test]
fn htk_lines_scores_levels_and_gaps() {
    let text = "0 3000000 sil -120.5 bin\n\n3000000 4000000 b -33.0\n4000000 5000000 ih1\n5500000 6200000 n\n///\n0 6200000 junk\n";
    let a = parse_htk_lab(text.as_bytes(), "a.lab").unwrap();
    assert_eq!(phonemes(&a), [Phoneme::SIL, Phoneme::B, Phoneme::IH, Phoneme::SIL, Phoneme::N]);
    let tol = 1e-12;
    assert!((a.segments()[3].start - 0.5).abs() < tol && (a.segments()[3].end - 0.55).abs() < tol);
    assert!((a.end() - 0.62).abs() < tol);
}

#[test]
fn htk_zero_length_silence_is_dropped() {
    let a = parse_htk_lab(b"0 100000 b\n100000 100000 sp\n100000 200000 iy\n", "a.lab").unwrap();
    assert_eq!(phonemes(&a), [Phoneme::B, Phoneme::IY]);
}

#[test]
fn htk_round_trip() {
    let a = alignment(&[
        (Phoneme::SIL, 0.0, 0.59),
        (Phoneme::B, 0.59, 0.65),
        (Phoneme::IH, 0.65, 0.7333333),
        (Phoneme::N, 0.7333333, 0.83),
    ]);
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("x.lab");
    write_htk_lab(&path, &a).unwrap();
    let text = std::fs::read_to_string(&path).unwrap();
    assert_eq!(text.lines().next(), Some("0 5900000 sil"));
    let back = read_htk_lab(&path).unwrap();
    assert_close(&back, &a, 0.5e-7);
    assert_eq!(htk_lab_to_string(&back).unwrap(), text, "a second round trip is byte-identical");
}

#[test]
fn htk_malformed() {
    expect_err(
        parse_htk_lab(b"0 100 sil\nb\n", "a.lab"),
        Some(2),
        |k| matches!(k, FormatErrorKind::Expected { found, .. } if found == "b"),
    );
    expect_err(
        parse_htk_lab(b"0 100 sil\n-100 200 b\n", "a.lab"),
        Some(2),
        |k| matches!(k, FormatErrorKind::Negative { value, .. } if *value == -100.0),
    );
    expect_err(
        parse_htk_lab(b"0 1.5 sil\n", "a.lab"),
        Some(1),
        |k| matches!(k, FormatErrorKind::Expected { expected, found } if expected == "an integer end time" && found == "1.5"),
    );
    expect_err(parse_htk_lab(b"0 100 sil\n100 300 b\n200 400 iy\n", "a.lab"), Some(3), |k| {
        matches!(k, FormatErrorKind::Alignment { context, error: AlignmentError::Overlap { index: 2, .. } }
            if context == "invalid alignment")
    });
    expect_err(
        parse_htk_lab(b"0 100 sil\n100 200 zz\n", "a.lab"),
        Some(2),
        |k| matches!(k, FormatErrorKind::Phoneme { error, .. } if error.label == "zz"),
    );
    expect_err(parse_htk_lab(b"0 100 sil\n300 200 b\n", "a.lab"), Some(2), |k| {
        matches!(k, FormatErrorKind::EmptySpan { .. })
    });
    expect_err(parse_htk_lab(b"#!MLF!#\n\"*/a.lab\"\n0 100 sil\n.\n", "a.mlf"), Some(1), |k| {
        matches!(k, FormatErrorKind::Unsupported { .. })
    });
    expect_err(parse_htk_lab(b"\n\n", "a.lab"), None, |k| {
        matches!(k, FormatErrorKind::Alignment { error: AlignmentError::Empty, .. })
    });
}

#[test]
fn timit_closures_merge_into_their_release() {
    let text = "0 2000 h#\n2000 2400 bcl\n2400 2600 b\n2600 4000 iy\n4000 4800 tcl\n4800 5600 ch\n5600 6000 kcl\n6000 7000 ax-h\n7000 8000 pau\n8000 8800 dcl\n8800 9600 jh\n9600 12000 h#\n";
    let a = parse_timit_phn(text.as_bytes(), "a.phn").unwrap();
    assert_eq!(
        phonemes(&a),
        [
            Phoneme::SIL,
            Phoneme::B,
            Phoneme::IY,
            Phoneme::CH,
            Phoneme::K,
            Phoneme::AX,
            Phoneme::SIL,
            Phoneme::JH,
            Phoneme::SIL
        ]
    );
    let b = a.segments()[1];
    assert_eq!((b.start, b.end), (2000.0 / 16000.0, 2600.0 / 16000.0), "B spans closure and release");
    let k = a.segments()[4];
    assert_eq!((k.start, k.end), (5600.0 / 16000.0, 6000.0 / 16000.0), "a lone closure is the stop");
}

#[test]
fn timit_closure_followed_by_another_stop_and_gaps() {
    // `pcl t`: the release is not p's, so the closure becomes P and the release T.
    let a = parse_timit_phn(b"0 100 pcl\n100 200 t\n300 400 s\n", "a.phn").unwrap();
    assert_eq!(phonemes(&a), [Phoneme::P, Phoneme::T, Phoneme::SIL, Phoneme::S]);
    let a = parse_timit_phn_with_rate(b"0 8000 s\n", "a.phn", 8000).unwrap();
    assert_eq!(a.end(), 1.0);
}

#[test]
fn timit_round_trip_and_silence_labels() {
    let a = alignment(&[
        (Phoneme::SIL, 0.0, 0.125),
        (Phoneme::S, 0.125, 0.25),
        (Phoneme::SIL, 0.25, 0.5),
        (Phoneme::IY, 0.5, 0.75),
        (Phoneme::SIL, 0.75, 1.0),
    ]);
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("x.phn");
    write_timit_phn(&path, &a, 16_000).unwrap();
    let text = std::fs::read_to_string(&path).unwrap();
    assert_eq!(text, "0 2000 h#\n2000 4000 s\n4000 8000 pau\n8000 12000 iy\n12000 16000 h#\n");
    assert_eq!(read_timit_phn(&path).unwrap(), a);
    write_timit_phn(&path, &a, 8_000).unwrap();
    assert_eq!(read_timit_phn_with_rate(&path, 8_000).unwrap(), a);
}

#[test]
fn timit_writer_refuses_segments_shorter_than_a_sample() {
    let a = alignment(&[(Phoneme::S, 0.0, 0.00001), (Phoneme::IY, 0.00001, 0.5)]);
    let e = timit_phn_to_string(&a, 16_000).unwrap_err();
    assert!(
        matches!(&e.kind, FormatErrorKind::Unrepresentable { detail } if detail.starts_with("segment 1 (S")),
        "{e}"
    );
}

#[test]
fn timit_round_trips_up_to_2_pow_50_samples_and_refuses_to_write_beyond() {
    // Found by the fuzz smoke pass: 4444444444444440 samples read as 277777777777.7775 s, which
    // wrote back as one sample more.
    let far = parse_timit_phn(b"0 4444444444444440 ch\n", "far.phn").unwrap();
    let e = timit_phn_to_string(&far, 16_000).unwrap_err();
    assert!(
        matches!(&e.kind, FormatErrorKind::Unrepresentable { detail } if detail.contains("out of range")),
        "{e}"
    );
    for n in [1u64 << 50, (1 << 50) - 1, 4_444_444_444_444, 123_456_789_012_345] {
        let text = format!("0 {n} ch\n");
        let a = parse_timit_phn(text.as_bytes(), "n.phn").unwrap();
        let written = timit_phn_to_string(&a, 16_000).unwrap();
        assert_eq!(written, format!("0 {n} ch\n"), "{n}");
        assert_eq!(parse_timit_phn(written.as_bytes(), "back").unwrap(), a, "{n}");
    }
}

#[test]
fn timit_malformed() {
    expect_err(
        parse_timit_phn(b"0 2000 h#\n2000 x b\n", "a.phn"),
        Some(2),
        |k| matches!(k, FormatErrorKind::Expected { found, .. } if found == "x"),
    );
    expect_err(
        parse_timit_phn(b"0 2000 h#\n2000 2400\n", "a.phn"),
        Some(2),
        |k| matches!(k, FormatErrorKind::Expected { found, .. } if found == "2000 2400"),
    );
    expect_err(parse_timit_phn_with_rate(b"0 1 s\n", "a.phn", 0), None, |k| {
        matches!(k, FormatErrorKind::Expected { .. })
    });
}

/// Fuzzing found this input (`fuzz/artifacts/htk_lab/crash-26e8…`): `spN` starts 0.8 µs before
/// `s` ends, is snapped to it and would be 0.9 µs long, which the written file could not hold.
/// It is refused now (the fix is in `triseme_core::Alignment`).
#[test]
fn a_segment_snapped_below_the_tolerance_is_refused() {
    let crash = b"0 11 s 20 spNpN\n\n3 20 spN";
    let e = parse_htk_lab(crash, "crash.lab").unwrap_err();
    assert_eq!(
        e.to_string(),
        "crash.lab:3: invalid alignment: segment 2 (PIT): end 0.000002 is not after start 0.0000011"
    );
}
