//! The triphone database: entries, spans, frames, tangents, validation.

use triseme_core::{Matrix, Phoneme, Triphone};
use triseme_selection::timing::{FRAME_EPSILON, frame_centre, frames_covering, nearest_frame};
use triseme_selection::{EntryId, PhoneSpans, SelectionError, TriphoneDb, UtteranceId, UtteranceTrack};

use crate::support::{FPS, STEP, alignment, assert_close, circle, ph, tiny_db, u1, u2};

fn tri(p: &str, c: &str, n: &str) -> Triphone {
    Triphone::new(ph(p), ph(c), ph(n))
}

#[test]
fn every_phone_is_a_centre_and_edges_use_silence() {
    let db = tiny_db();
    let got: Vec<Triphone> = db.entries().iter().map(|e| e.triphone).collect();
    let expected = vec![
        tri("SIL", "SIL", "B"),
        tri("SIL", "B", "IH"),
        tri("B", "IH", "N"),
        tri("IH", "N", "SIL"),
        tri("N", "SIL", "SIL"),
        tri("SIL", "SIL", "B"),
        tri("SIL", "B", "IH"),
        tri("B", "IH", "T"),
        tri("IH", "T", "SIL"),
    ];
    assert_eq!(got, expected);
    assert_eq!(db.len(), 9);
    let owners: Vec<(u32, u32)> = db.entries().iter().map(|e| (e.utterance.0, e.segment)).collect();
    assert_eq!(owners, vec![(0, 0), (0, 1), (0, 2), (0, 3), (0, 4), (1, 0), (1, 1), (1, 2), (1, 3)]);
    assert_eq!(db.utterance(UtteranceId(1)).map(|u| u.id()), Some("u2"));
    assert!(db.utterance(UtteranceId(2)).is_none());
    assert!(db.entry(EntryId(9)).is_none());
}

#[test]
fn spans_are_contiguous_with_zero_length_virtual_context_at_the_edges() {
    let db = tiny_db();
    let spans: Vec<PhoneSpans> = db.entries().iter().map(|e| e.spans).collect();
    let s = |a, b, c, d| PhoneSpans { prev_start: a, centre_start: b, centre_end: c, next_end: d };
    assert_eq!(spans[0], s(0.0, 0.0, 0.12, 0.15), "first phone: empty virtual SIL before it");
    assert_eq!(spans[1], s(0.0, 0.12, 0.15, 0.28));
    assert_eq!(spans[2], s(0.12, 0.15, 0.28, 0.40));
    assert_eq!(spans[4], s(0.28, 0.40, 0.48, 0.48), "last phone: empty virtual SIL after it");
    assert_eq!(spans[8], s(0.20, 0.30, 0.40, 0.40), "u2 ends on T, not on silence");
}

#[test]
fn frame_ranges_cover_the_spans_and_centre_frames_are_nearest_to_the_phone_start() {
    let db = tiny_db();
    let ranges: Vec<(u32, u32, u32)> =
        db.entries().iter().map(|e| (e.first_frame, e.end_frame, e.centre_frame)).collect();
    assert_eq!(
        ranges,
        vec![
            (0, 4, 0),  // [0, 0.15): frames 0..=3; the phone starts at 0
            (0, 7, 3),  // B starts at 0.12 = frame 3's start (a boundary goes to the later frame)
            (3, 10, 3), // IH (after a 30 ms B) starts at 0.15, inside frame 3: shared with B
            (3, 12, 7), // N starts at 0.28 (0.28 * 25 = 7.000000000000001)
            (7, 12, 10),
            (0, 5, 0), // u2: [0, 0.20)
            (0, 8, 2), // [0, 0.30): 7.5 frames, so frame 7 is partly covered
            (2, 10, 5),
            (5, 10, 7), // T starts at 0.30 = 7.5 frames
        ]
    );
    for (i, e) in db.entries().iter().enumerate() {
        let id = EntryId(i as u32);
        let frames = db.frames_of(id);
        assert_eq!(frames.len(), (e.end_frame - e.first_frame) as usize * 2);
        let (m, origin, fps) = db.entry_frames(id);
        assert_eq!((m.rows(), m.cols(), fps), ((e.end_frame - e.first_frame) as usize, 2, FPS));
        assert_eq!(origin, f64::from(e.first_frame) / FPS);
        assert!(m.as_slice().iter().zip(frames).all(|(&a, &b)| a == f64::from(b)));
    }
}

#[test]
fn positions_are_the_centre_frame_and_tangents_are_unit_central_differences() {
    let db = tiny_db();
    // u1 runs around the unit circle: the central difference at frame f points along
    // (-sin, cos) of the angle f * STEP; at frame 0 the one-sided difference bisects 0 and STEP.
    for (id, frame) in [(1u32, 3usize), (2, 3), (3, 7), (4, 10)] {
        let a = frame as f64 * STEP;
        assert_close(db.tangent(EntryId(id)), &[-a.sin(), a.cos()], 1e-6);
        assert_close(db.position(EntryId(id)), &circle(frame), 1e-6);
    }
    assert_close(db.tangent(EntryId(0)), &[-(STEP / 2.0).sin(), (STEP / 2.0).cos()], 1e-6);
    // u2 is still over its first frames (zero tangent), then moves along +x.
    assert_eq!(db.tangent(EntryId(5)), &[0.0, 0.0]);
    assert_eq!(db.tangent(EntryId(6)), &[0.0, 0.0]);
    assert_close(db.tangent(EntryId(7)), &[1.0, 0.0], 1e-12);
    assert_close(db.tangent(EntryId(8)), &[1.0, 0.0], 1e-12);
    assert_eq!(db.position(EntryId(8)), &[1.0, 0.5]);
    for i in 0..db.len() as u32 {
        let t = db.tangent(EntryId(i));
        let norm: f64 = t.iter().map(|v| v * v).sum::<f64>().sqrt();
        assert!(norm == 0.0 || (norm - 1.0).abs() < 1e-12, "entry {i}: |tangent| = {norm}");
        let jp = db.join_point(triseme_selection::Unit::Entry(EntryId(i)));
        assert_eq!(jp.tangent, t);
    }
    let neutral = db.join_point(triseme_selection::Unit::Neutral);
    assert_eq!((neutral.position, neutral.tangent), (&[0.0, 0.0][..], &[0.0, 0.0][..]));
}

#[test]
fn the_last_frame_uses_a_one_sided_difference_and_a_single_frame_has_no_tangent() {
    let al = alignment(&[("AA", 0.0, 0.04), ("B", 0.04, 0.12)]);
    let track = UtteranceTrack::from_f32("edge", FPS, al, 3, 1, vec![0.0, 1.0, 3.0]).unwrap();
    let single =
        UtteranceTrack::from_f32("one", FPS, alignment(&[("sil", 0.0, 0.04)]), 1, 1, vec![2.0]).unwrap();
    let db = TriphoneDb::new(1, vec![track, single]).unwrap();
    assert_eq!(db.entries()[1].centre_frame, 1);
    assert_eq!(db.tangent(EntryId(1)), &[1.0]);
    assert_eq!(db.entries()[2].triphone, Triphone::new(Phoneme::SIL, Phoneme::SIL, Phoneme::SIL));
    assert_eq!(db.tangent(EntryId(2)), &[0.0]);
    assert_eq!(db.position(EntryId(2)), &[2.0]);
}

#[test]
fn thirty_millisecond_phones_each_get_a_frame() {
    // Ten 30 ms phones in a row at 25 fps: some share a frame, none is lost.
    let rows: Vec<(&str, f64, f64)> = (0..10)
        .map(|i| (if i % 2 == 0 { "P" } else { "AA" }, i as f64 * 0.03, (i + 1) as f64 * 0.03))
        .collect();
    let al = alignment(&rows);
    let frames = 8; // 0.32 s
    let track =
        UtteranceTrack::from_f32("short", FPS, al, frames, 1, (0..frames).map(|f| f as f32).collect())
            .unwrap();
    let db = TriphoneDb::new(1, vec![track]).unwrap();
    let centres: Vec<u32> = db.entries().iter().map(|e| e.centre_frame).collect();
    assert_eq!(centres, vec![0, 0, 1, 2, 3, 3, 4, 5, 6, 6]);
    for e in db.entries() {
        assert!(e.first_frame <= e.centre_frame && e.centre_frame < e.end_frame, "{e:?}");
    }
}

#[test]
fn nearest_frame_is_the_frame_with_the_nearest_centre() {
    for i in 0..2000 {
        let t = i as f64 * 0.000_7;
        let f = nearest_frame(t, FPS, 100);
        let best = (0..100)
            .min_by(|&a, &b| (frame_centre(a, FPS) - t).abs().total_cmp(&(frame_centre(b, FPS) - t).abs()))
            .unwrap();
        let tie = ((frame_centre(best, FPS) - t).abs() - (frame_centre(f, FPS) - t).abs()).abs() < 1e-12;
        assert!(f == best || tie, "t = {t}: got {f}, nearest {best}");
    }
    // On a boundary: the later frame. Within FRAME_EPSILON of it: the same.
    assert_eq!(nearest_frame(0.12, FPS, 100), 3);
    assert_eq!(nearest_frame(0.12 - 0.1 * FRAME_EPSILON / FPS, FPS, 100), 3);
    assert_eq!(nearest_frame(0.119, FPS, 100), 2);
    // Clamped at both ends.
    assert_eq!(nearest_frame(-1.0, FPS, 10), 0);
    assert_eq!(nearest_frame(5.0, FPS, 10), 9);
    assert_eq!(nearest_frame(f64::NAN, FPS, 10), 0);
}

#[test]
fn frames_covering_is_clamped_and_never_empty() {
    assert_eq!(frames_covering(0.0, 0.15, FPS, 100), (0, 4));
    assert_eq!(frames_covering(0.12, 0.16, FPS, 100), (3, 4), "an end on a boundary excludes the next frame");
    assert_eq!(frames_covering(0.12, 0.12, FPS, 100), (3, 4), "an empty span still gets its frame");
    assert_eq!(frames_covering(3.9, 4.5, FPS, 100), (97, 100));
    assert_eq!(frames_covering(5.0, 6.0, FPS, 100), (99, 100));
}

fn err_of(r: Result<UtteranceTrack, SelectionError>) -> SelectionError {
    r.expect_err("invalid track accepted")
}

#[test]
fn invalid_tracks_are_errors_naming_the_utterance_and_the_value() {
    let al = || alignment(&[("AA", 0.0, 0.08)]);
    let e = err_of(UtteranceTrack::from_f32("bad", FPS, al(), 2, 2, vec![0.0, 1.0, f32::NAN, 3.0]));
    assert!(
        matches!(&e, SelectionError::NonFiniteCoefficient { utterance, frame: 1, coefficient: 0, value }
            if utterance == "bad" && value.is_nan()),
        "{e:?}"
    );
    let msg = e.to_string();
    assert!(msg.contains("\"bad\"") && msg.contains("frame 1") && msg.contains("coefficient 0"), "{msg}");
    assert!(!msg.ends_with('.'));

    let m = Matrix::new(2, 1, vec![0.0, f64::INFINITY]).unwrap();
    assert!(matches!(
        err_of(UtteranceTrack::new("inf", FPS, al(), &m)),
        SelectionError::NonFiniteCoefficient { frame: 1, coefficient: 0, .. }
    ));
    let m = Matrix::new(2, 1, vec![0.0, 1e300]).unwrap();
    assert!(matches!(
        err_of(UtteranceTrack::new("big", FPS, al(), &m)),
        SelectionError::CoefficientOverflow { .. }
    ));
    for fps in [0.0, -25.0, f64::NAN, f64::INFINITY] {
        assert!(matches!(
            err_of(UtteranceTrack::from_f32("fps", fps, al(), 2, 1, vec![0.0; 2])),
            SelectionError::InvalidFps { .. }
        ));
    }
    assert!(matches!(
        err_of(UtteranceTrack::from_f32("none", FPS, al(), 0, 1, vec![])),
        SelectionError::NoFrames { .. }
    ));
    assert!(matches!(
        err_of(UtteranceTrack::from_f32("dim0", FPS, al(), 2, 0, vec![])),
        SelectionError::ZeroDimension { dim: 0 }
    ));
    assert!(matches!(
        err_of(UtteranceTrack::from_f32("shape", FPS, al(), 2, 2, vec![0.0; 3])),
        SelectionError::CoefficientShape { expected: 4, actual: 3, .. }
    ));
    // 0.08 s of phones need 2 frames; one frame of slack is allowed (GRID ends at 2.97 s on
    // 2.96 s videos), two are not.
    assert!(UtteranceTrack::from_f32("slack", FPS, al(), 1, 1, vec![0.0]).is_ok());
    let long = alignment(&[("AA", 0.0, 0.12)]);
    let e = err_of(UtteranceTrack::from_f32("short", FPS, long, 1, 1, vec![0.0]));
    assert!(matches!(e, SelectionError::AlignmentBeyondTrajectory { .. }), "{e}");
    assert!(e.to_string().contains("0.12"), "{e}");
}

#[test]
fn invalid_databases_are_errors() {
    assert!(matches!(TriphoneDb::new(0, vec![]), Err(SelectionError::ZeroDimension { dim: 0 })));
    let e = TriphoneDb::new(2, vec![u1(), u2(), u1()]).unwrap_err();
    assert_eq!(e, SelectionError::DuplicateUtterance { utterance: "u1".into(), first: 0, second: 2 });
    let one = UtteranceTrack::from_f32("k1", FPS, alignment(&[("AA", 0.0, 0.04)]), 1, 1, vec![0.0]).unwrap();
    let e = TriphoneDb::new(2, vec![u1(), one]).unwrap_err();
    assert_eq!(e, SelectionError::DimensionMismatch { utterance: "k1".into(), expected: 2, actual: 1 });
    let empty = TriphoneDb::new(3, vec![]).unwrap();
    assert!(empty.is_empty() && empty.index().phonemes().is_empty());
}

#[test]
fn the_index_finds_triphones_and_centres() {
    let db = tiny_db();
    let idx = db.index();
    assert_eq!(idx.entries_of(&tri("SIL", "B", "IH")), &[EntryId(1), EntryId(6)]);
    assert_eq!(idx.entries_of(&tri("SIL", "SIL", "B")), &[EntryId(0), EntryId(5)]);
    assert_eq!(idx.entries_of(&tri("B", "IH", "T")), &[EntryId(7)]);
    assert!(idx.entries_of(&tri("T", "IH", "B")).is_empty());
    assert!(idx.entries_of(&tri("SIL", "ZH", "SIL")).is_empty());
    assert_eq!(idx.entries_with_centre(ph("IH")), &[EntryId(2), EntryId(7)]);
    assert_eq!(
        idx.entries_with_centre(ph("SIL")),
        &[EntryId(4), EntryId(0), EntryId(5)],
        "(prev, next, id) order"
    );
    assert!(idx.entries_with_centre(ph("AA")).is_empty());
    assert_eq!(idx.distinct_triphones(), 7);
    let phonemes: Vec<Phoneme> = idx.phonemes().to_vec();
    let mut sorted = vec![ph("B"), ph("IH"), ph("N"), ph("T"), ph("SIL")];
    sorted.sort();
    assert_eq!(phonemes, sorted);
    assert_eq!(idx.centres().count(), 5);
    let total: usize = idx.triphones().map(|(_, ids)| ids.len()).sum();
    assert_eq!(total, db.len());
    for (t, ids) in idx.triphones() {
        assert!(ids.windows(2).all(|w| w[0] < w[1]));
        assert!(ids.iter().all(|&id| db.entry(id).unwrap().triphone == t));
    }
}
