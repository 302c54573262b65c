//! The provided methods of the stage traits, checked against small stubs.

use triseme_core::{Phoneme, Pose, SubstitutionRule, Triphone};

/// A stub rule: exact match costs 0, any other vowel for a vowel costs 2, else invalid.
struct VowelsAlike;

impl SubstitutionRule for VowelsAlike {
    fn viseme_cost(&self, desired: Phoneme, candidate: Phoneme) -> Option<f64> {
        if desired == candidate {
            Some(0.0)
        } else if desired.is_vowel() && candidate.is_vowel() {
            Some(2.0)
        } else {
            None
        }
    }
}

#[test]
fn triphone_cost_squares_the_centre() {
    use Phoneme::*;
    let want = Triphone::new(AA, IY, EH);
    assert_eq!(VowelsAlike.triphone_cost(&want, &want), Some(0.0));
    assert_eq!(VowelsAlike.triphone_cost(&want, &Triphone::new(AE, IY, EH)), Some(2.0));
    assert_eq!(VowelsAlike.triphone_cost(&want, &Triphone::new(AA, IH, EH)), Some(4.0));
    assert_eq!(VowelsAlike.triphone_cost(&want, &Triphone::new(AE, IH, AO)), Some(8.0));
    assert_eq!(VowelsAlike.triphone_cost(&want, &Triphone::new(B, IY, EH)), None);
    // Blanket impls for references and boxes.
    let boxed: Box<dyn SubstitutionRule> = Box::new(VowelsAlike);
    assert_eq!(boxed.triphone_cost(&want, &Triphone::new(AE, IY, EH)), Some(2.0));
    let by_ref: &dyn SubstitutionRule = &&VowelsAlike;
    assert_eq!(by_ref.viseme_cost(AA, AA), Some(0.0));
}

#[test]
fn triphone_sequences_use_silence_at_the_edges() {
    use Phoneme::*;
    let t = Triphone::sequence(&[B, IH, N]);
    assert_eq!(t, vec![Triphone::new(SIL, B, IH), Triphone::new(B, IH, N), Triphone::new(IH, N, SIL)]);
    assert_eq!(t[1].to_string(), "⟨B,IH,N⟩");
    assert!(Triphone::sequence(&[]).is_empty());
}

#[test]
fn pose_applies_scale_rotation_translation() {
    let pose = Pose {
        rotation: [[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]],
        translation: [1.0, 2.0, 3.0],
        scale: 2.0,
    };
    assert_eq!(pose.apply([1.0, 0.0, 0.0]), [1.0, 4.0, 3.0]);
    assert_eq!(Pose::IDENTITY.apply([1.5, -2.0, 0.25]), [1.5, -2.0, 0.25]);
}

#[test]
fn matrices_and_landmarks_check_their_shapes() {
    use triseme_core::{LandmarkSeq, Matrix};
    let m = Matrix::new(2, 3, vec![1.0, 2.0, 3.0, 4.0, 5.0, 6.0]).unwrap();
    assert_eq!(m.row(1), &[4.0, 5.0, 6.0]);
    assert_eq!(m.get(0, 2), 3.0);
    assert_eq!(m.iter_rows().count(), 2);
    let err = Matrix::new(2, 3, vec![1.0]).unwrap_err();
    assert_eq!(err.to_string(), "shape [2, 3] needs 6 values, got 1");
    assert!(Matrix::new(usize::MAX, 2, vec![]).is_err());
    let mut data = vec![0.0f32; 2 * 2 * 3];
    data[6] = f32::NAN;
    let seq = LandmarkSeq::new(2, 2, data).unwrap();
    assert!(!seq.is_missing(0));
    assert!(seq.is_missing(1));
    assert_eq!(seq.point(0, 1), [0.0; 3]);
    assert!(LandmarkSeq::new(2, 2, vec![0.0; 11]).is_err());
    assert!(LandmarkSeq::new(usize::MAX, 3, vec![]).is_err());
}
