//! The boundary measure on hand-made alignments.

use triseme_align::compare_boundaries;
use triseme_core::{Alignment, PhoneSegment, Phoneme};

fn al(spec: &[(Phoneme, f64)]) -> Alignment {
    let mut t = 0.0;
    Alignment::new(
        spec.iter()
            .map(|&(p, d)| {
                let s = PhoneSegment { phoneme: p, start: t, end: t + d };
                t += d;
                s
            })
            .collect(),
    )
    .unwrap()
}

use Phoneme::{AE, B, N, SIL, T};

#[test]
fn identical_alignments_have_zero_error() {
    let a = al(&[(SIL, 0.5), (B, 0.1), (AE, 0.1), (T, 0.1), (SIL, 0.2)]);
    let c = compare_boundaries(&a, &a);
    // B, AE, T starts and T's end before the silence.
    assert_eq!(c.errors, vec![0.0; 4]);
    assert_eq!((c.unpaired, c.reference_phones, c.hypothesis_phones), (0, 3, 3));
    assert_eq!(c.within(0.0), Some(1.0));
}

#[test]
fn shifted_boundaries_are_measured_once_each() {
    let r = al(&[(SIL, 0.5), (B, 0.1), (AE, 0.1), (SIL, 0.1), (T, 0.1)]);
    let h = al(&[(SIL, 0.52), (B, 0.05), (AE, 0.2), (SIL, 0.03), (T, 0.1)]);
    let c = compare_boundaries(&r, &h);
    let want = [0.02, 0.03, 0.07, 0.0, 0.0];
    assert_eq!(c.errors.len(), want.len());
    for (e, w) in c.errors.iter().zip(want) {
        assert!((e - w).abs() < 1e-9, "{:?}", c.errors);
    }
    assert_eq!(c.within(0.04), Some(0.8));
    assert!((c.quantile(0.5).unwrap() - 0.02).abs() < 1e-9);
    assert!((c.quantile(0.95).unwrap() - 0.07).abs() < 1e-9);
    assert!((c.quantile(0.0).unwrap() - 0.0).abs() < 1e-9);
}

#[test]
fn unmatched_phones_count_against_the_share() {
    let r = al(&[(SIL, 0.5), (B, 0.1), (AE, 0.1), (N, 0.1), (SIL, 0.2)]);
    let h = al(&[(SIL, 0.5), (B, 0.1), (AE, 0.2), (SIL, 0.2)]);
    let c = compare_boundaries(&r, &h);
    // B and AE starts paired; N's start and end unpaired.
    assert_eq!(c.errors, vec![0.0, 0.0]);
    assert_eq!(c.unpaired, 2);
    assert_eq!(c.within(0.04), Some(0.5));
}
