//! Reconstruction into the full face through a stub linear basis.

use triseme_animation::{AnimationError, FaceLayout, reconstruct};
use triseme_core::{LinearBasis, Matrix};

use crate::support::StubBasis;

/// A 5-point face; the region is points 3 and 1 (in that order), modelled by 2 coefficients.
fn setup() -> (Vec<f32>, Vec<usize>, StubBasis) {
    let mean_face: Vec<f32> = (0..15).map(|i| 100.0 + i as f32).collect();
    let region = vec![3, 1];
    let basis = StubBasis {
        mean: vec![109.0, 110.0, 111.0, 103.0, 104.0, 105.0],
        axes: vec![vec![1.0, 0.0, 0.0, 0.0, 0.0, 0.0], vec![0.0, 0.0, 0.0, 0.0, 1.0, 0.0]],
    };
    (mean_face, region, basis)
}

#[test]
fn region_points_come_from_the_basis_and_the_rest_stays_at_the_mean() {
    let (mean_face, region, basis) = setup();
    let coefficients = Matrix::from_rows(&[[0.0, 0.0], [2.0, -1.0], [0.5, 3.0]]);
    let face = FaceLayout { mean_face: &mean_face, region: &region };
    let seq = reconstruct(&coefficients, &basis, &face).unwrap();
    assert_eq!((seq.frames(), seq.points()), (3, 5));
    for t in 0..3 {
        let region_xyz = basis.reconstruct(coefficients.row(t)).unwrap();
        assert_eq!(seq.point(t, 3), [region_xyz[0] as f32, region_xyz[1] as f32, region_xyz[2] as f32]);
        assert_eq!(seq.point(t, 1), [region_xyz[3] as f32, region_xyz[4] as f32, region_xyz[5] as f32]);
        for p in [0, 2, 4] {
            assert_eq!(
                seq.point(t, p),
                [mean_face[3 * p], mean_face[3 * p + 1], mean_face[3 * p + 2]],
                "point {p}"
            );
        }
    }
    // Zero coefficients give the mean face (the basis mean agrees with it on the region).
    assert_eq!(seq.frame(0), &mean_face[..]);
    assert_eq!(seq.point(1, 3), [111.0, 110.0, 111.0]);
    assert_eq!(seq.point(1, 1), [103.0, 103.0, 105.0]);
}

#[test]
fn bad_layouts_and_basis_outputs_are_errors() {
    let (mean_face, region, basis) = setup();
    let coefficients = Matrix::from_rows(&[[0.0, 0.0]]);
    let msg = |face: FaceLayout<'_>| reconstruct(&coefficients, &basis, &face).unwrap_err().to_string();
    assert_eq!(
        msg(FaceLayout { mean_face: &mean_face, region: &[3, 5] }),
        "region entry 1: point 5 is not below the face's 5 points"
    );
    assert_eq!(
        msg(FaceLayout { mean_face: &mean_face, region: &[3, 1, 3] }),
        "region lists point 3 twice (entries 0 and 2)"
    );
    assert_eq!(
        msg(FaceLayout { mean_face: &mean_face[..14], region: &region }),
        "the mean face has 14 values, expected a positive multiple of 3"
    );
    assert_eq!(
        msg(FaceLayout { mean_face: &mean_face, region: &[3] }),
        "frame 0: the basis reconstructed 6 values, expected 3 (3 per region point)"
    );
    let mut nan_face = mean_face.clone();
    nan_face[4] = f32::NAN;
    assert!(
        msg(FaceLayout { mean_face: &nan_face, region: &region })
            .starts_with("mean face: frame 0, column 4 is NaN")
    );
    let face = FaceLayout { mean_face: &mean_face, region: &region };
    let nan = Matrix::from_rows(&[[0.0, 0.0], [f64::NAN, 0.0]]);
    let err = reconstruct(&nan, &basis, &face).unwrap_err();
    assert!(matches!(err, AnimationError::NonFinite { frame: 1, column: 0, .. }), "{err}");
    let huge = Matrix::from_rows(&[[1e300, 0.0]]);
    let err = reconstruct(&huge, &basis, &face).unwrap_err();
    assert!(
        matches!(err, AnimationError::NonFinite { what: "reconstructed vertices", frame: 0, column: 9, value } if value == 1e300),
        "{err}"
    );
}
