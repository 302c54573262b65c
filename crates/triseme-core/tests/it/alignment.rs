use proptest::prelude::*;
use triseme_core::{Alignment, AlignmentError, PhoneSegment, Phoneme};

fn seg(p: Phoneme, start: f64, end: f64) -> PhoneSegment {
    PhoneSegment { phoneme: p, start, end }
}

#[test]
fn a_valid_alignment() {
    let a = Alignment::new(vec![
        seg(Phoneme::SIL, 0.0, 0.92),
        seg(Phoneme::B, 0.92, 0.99),
        seg(Phoneme::IH, 0.99, 1.05),
    ])
    .unwrap();
    assert_eq!(a.len(), 3);
    assert_eq!(a.start(), 0.0);
    assert_eq!(a.end(), 1.05);
    assert_eq!(a.index_at(0.0), Some(0));
    assert_eq!(a.index_at(0.92), Some(1));
    assert_eq!(a.index_at(1.05), Some(2));
    assert_eq!(a.index_at(1.06), None);
    assert_eq!(a.index_at(f64::NAN), None);
}

#[test]
fn boundaries_within_tolerance_are_snapped() {
    let a = Alignment::new(vec![seg(Phoneme::B, 0.0, 0.1), seg(Phoneme::AA, 0.1 + 1e-9, 0.2)]).unwrap();
    assert_eq!(a.segments()[1].start, 0.1);
}

/// Fuzzing the HTK reader found this (`fuzz/artifacts/htk_lab/crash-26e8…`): a segment that
/// starts 0.8 µs before the previous one ends is snapped to it, which left it 0.9 µs long — below
/// the tolerance, so the alignment's own segments no longer validated (a written copy did not
/// read back). Snapping now re-checks the length.
#[test]
fn snapping_never_leaves_a_segment_shorter_than_the_tolerance() {
    let err =
        Alignment::new(vec![seg(Phoneme::S, 0.0, 1.1e-6), seg(Phoneme::SIL, 0.3e-6, 2e-6)]).unwrap_err();
    assert_eq!(err.to_string(), "segment 2 (SIL): end 0.000002 is not after start 0.0000011");
    // A snapped segment that stays long enough is kept.
    let a = Alignment::new(vec![seg(Phoneme::S, 0.0, 1.1e-6), seg(Phoneme::SIL, 0.3e-6, 3e-6)]).unwrap();
    assert_eq!(a.segments()[1].start, 1.1e-6);
    assert_eq!(Alignment::new(a.segments().to_vec()).unwrap(), a, "its own segments validate");
}

#[test]
fn invalid_alignments_are_rejected_with_the_segment_index() {
    use AlignmentError as E;
    assert!(matches!(Alignment::new(vec![]), Err(E::Empty)));
    let nan = Alignment::new(vec![seg(Phoneme::B, 0.0, f64::NAN)]);
    assert!(matches!(nan, Err(E::NonFinite { index: 0, .. })));
    let inf = Alignment::new(vec![seg(Phoneme::B, 0.0, 0.1), seg(Phoneme::AA, 0.1, f64::INFINITY)]);
    assert!(matches!(inf, Err(E::NonFinite { index: 1, .. })));
    let neg = Alignment::new(vec![seg(Phoneme::B, -0.1, 0.1)]);
    assert!(matches!(neg, Err(E::Negative { index: 0, .. })));
    let empty = Alignment::new(vec![seg(Phoneme::B, 0.0, 0.1), seg(Phoneme::AA, 0.1, 0.1)]);
    assert!(matches!(empty, Err(E::NotIncreasing { index: 1, .. })));
    let overlap = Alignment::new(vec![seg(Phoneme::B, 0.0, 0.2), seg(Phoneme::AA, 0.1, 0.3)]);
    assert!(matches!(overlap, Err(E::Overlap { index: 1, .. })));
    let unsorted = Alignment::new(vec![seg(Phoneme::B, 0.5, 0.6), seg(Phoneme::AA, 0.0, 0.1)]);
    assert!(matches!(unsorted, Err(E::Overlap { index: 1, .. })));
    let gap = Alignment::new(vec![seg(Phoneme::B, 0.0, 0.1), seg(Phoneme::AA, 0.2, 0.3)]);
    let err = gap.unwrap_err();
    assert!(matches!(err, E::Gap { index: 1, .. }));
    assert!(err.to_string().contains("segment 2 (AA)"), "messages count from 1: {err}");
}

#[test]
fn gaps_can_be_filled_with_silence() {
    let a =
        Alignment::with_gaps_as_silence(vec![seg(Phoneme::B, 0.0, 0.1), seg(Phoneme::AA, 0.2, 0.3)]).unwrap();
    let phones: Vec<Phoneme> = a.segments().iter().map(|s| s.phoneme).collect();
    assert_eq!(phones, [Phoneme::B, Phoneme::SIL, Phoneme::AA]);
}

#[test]
fn repeated_silence_is_merged() {
    let a = Alignment::new(vec![
        seg(Phoneme::SIL, 0.0, 0.1),
        seg(Phoneme::SIL, 0.1, 0.2),
        seg(Phoneme::B, 0.2, 0.3),
    ])
    .unwrap()
    .merge_repeated_silence();
    assert_eq!(a.len(), 2);
    assert_eq!(a.segments()[0].end, 0.2);
}

#[test]
fn deserialising_validates() {
    let ok = r#"{"segments":[{"phoneme":"B","start":0.0,"end":0.1},{"phoneme":"AA","start":0.1,"end":0.2}]}"#;
    let a: Alignment = serde_json::from_str(ok).unwrap();
    assert_eq!(serde_json::to_string(&a).unwrap(), ok);
    let overlapping =
        r#"{"segments":[{"phoneme":"B","start":0.0,"end":0.3},{"phoneme":"AA","start":0.1,"end":0.2}]}"#;
    let err = serde_json::from_str::<Alignment>(overlapping).unwrap_err().to_string();
    assert!(err.contains("before the previous segment ends"), "{err}");
}

proptest! {
    #[test]
    fn contiguous_segments_always_validate(durations in prop::collection::vec(0.001f64..2.0, 1..50)) {
        let mut t = 0.0;
        let segs: Vec<PhoneSegment> = durations.iter().map(|d| { let s = seg(Phoneme::AA, t, t + d); t += d; s }).collect();
        let a = Alignment::new(segs).unwrap();
        prop_assert_eq!(a.len(), durations.len());
        for w in a.segments().windows(2) { prop_assert_eq!(w[0].end, w[1].start); }
    }

    #[test]
    fn arbitrary_segments_never_panic(raw in prop::collection::vec((any::<f64>(), any::<f64>()), 0..20)) {
        let segs: Vec<PhoneSegment> = raw.iter().map(|&(s, e)| seg(Phoneme::B, s, e)).collect();
        if let Ok(a) = Alignment::new(segs) {
            for s in a.segments() { prop_assert!(s.start.is_finite() && s.end > s.start && s.start >= 0.0); }
        }
    }
}
