use triseme_core::Matrix;
use triseme_viseme_model::{StarAxes, StarParams, VisemeModelError};

use crate::{cos, directions, star_points};

#[test]
fn finds_the_centre_and_the_four_populated_branches() {
    let centre = [0.3, -0.2, 0.1, 0.0, 0.5, -0.4];
    let dirs = directions(6, 5, 7);
    // The fifth branch is sparse, like the one the paper ignores.
    let points = star_points(&centre, &dirs, &[1.0, 0.9, 0.8, 0.7, 0.08], 6000, 0.02, 1);
    let star = StarAxes::fit(&points, &StarParams::default()).unwrap();
    let err: f64 = star.centre.iter().zip(&centre).map(|(a, b)| (a - b).powi(2)).sum::<f64>().sqrt();
    assert!(err < 0.05, "centre off by {err}: {:?}", star.centre);
    assert_eq!(star.axes.len(), 4);
    assert_eq!(star.dropped.len(), 1);
    for (i, dir) in dirs.iter().take(4).enumerate() {
        let best = star
            .axes
            .iter()
            .map(|b| cos(&b.extremity.iter().zip(&star.centre).map(|(e, c)| e - c).collect::<Vec<_>>(), dir))
            .fold(f64::MIN, f64::max);
        assert!(best > 0.98, "planted branch {i} not found (best cos {best})");
    }
    let dropped: Vec<f64> = star.dropped[0].extremity.iter().zip(&star.centre).map(|(e, c)| e - c).collect();
    assert!(cos(&dropped, &dirs[4]) > 0.95, "the sparse branch is the one dropped");
    // Populations are sorted, most populated first.
    assert!(star.axes.windows(2).all(|w| w[0].population >= w[1].population));
    // Extremities lie at the extremity quantile (0.8) of the outer points' projections: with
    // positions uniform in (0, 1] that is a little below the planted tips (length 1).
    for b in &star.axes {
        let len: f64 = b.extremity.iter().zip(&star.centre).map(|(e, c)| (e - c).powi(2)).sum::<f64>().sqrt();
        assert!((0.75..1.0).contains(&len), "extremity length {len}");
    }
    // The star explains nearly all of the spread of points that lie on it.
    assert!(star.explained(&points, &StarParams::default()) > 0.95);
}

#[test]
fn every_branch_finder_finds_the_planted_arms() {
    use triseme_viseme_model::{BranchStrategy, ShellMetric};
    let centre = [0.1; 6];
    let dirs = directions(6, 5, 21);
    let points = star_points(&centre, &dirs, &[1.0, 0.9, 0.8, 0.7, 0.05], 4000, 0.01, 3);
    for strategy in [
        BranchStrategy::Auto,
        BranchStrategy::Pieces(ShellMetric::Geodesic),
        BranchStrategy::Pieces(ShellMetric::Euclidean),
        BranchStrategy::Directions,
    ] {
        let star = StarAxes::fit(&points, &StarParams { strategy, ..StarParams::default() }).unwrap();
        for (i, dir) in dirs.iter().take(4).enumerate() {
            let best = star
                .axes
                .iter()
                .map(|b| {
                    cos(&b.extremity.iter().zip(&star.centre).map(|(e, c)| e - c).collect::<Vec<_>>(), dir)
                })
                .fold(f64::MIN, f64::max);
            assert!(best > 0.98, "{strategy:?}: planted branch {i} not found (best cos {best})");
        }
    }
}

#[test]
fn fitting_is_deterministic() {
    let dirs = directions(6, 5, 3);
    let points = star_points(&[0.0; 6], &dirs, &[1.0, 1.0, 1.0, 1.0, 0.1], 3000, 0.02, 9);
    let a = StarAxes::fit(&points, &StarParams::default()).unwrap();
    let b = StarAxes::fit(&points, &StarParams::default()).unwrap();
    assert_eq!(a, b);
}

#[test]
fn projection_picks_the_closest_axis() {
    let dirs = directions(6, 5, 11);
    let points = star_points(&[0.0; 6], &dirs, &[1.0, 1.0, 1.0, 1.0, 0.05], 4000, 0.01, 2);
    let star = StarAxes::fit(&points, &StarParams::default()).unwrap();
    for (i, b) in star.axes.iter().enumerate() {
        let half: Vec<f64> = b.extremity.iter().zip(&star.centre).map(|(e, c)| c + 0.5 * (e - c)).collect();
        let p = star.project(&half);
        assert_eq!(p.axis, i);
        assert!((p.position - 0.5).abs() < 1e-9 && p.distance < 1e-9, "{p:?}");
    }
    // Behind the centre: position 0 (clamped), never negative.
    let behind: Vec<f64> =
        star.axes[0].extremity.iter().zip(&star.centre).map(|(e, c)| c - 0.01 * (e - c)).collect();
    assert!(star.project(&behind).position >= 0.0);
}

#[test]
fn reordering_permutes_axes() {
    let dirs = directions(6, 5, 5);
    let points = star_points(&[0.0; 6], &dirs, &[1.0, 0.9, 0.8, 0.7, 0.05], 3000, 0.02, 4);
    let star = StarAxes::fit(&points, &StarParams::default()).unwrap();
    let r = star.reordered(&[3, 2, 1, 0]);
    assert_eq!(r.axes[0], star.axes[3]);
    assert_eq!(r.axes[3], star.axes[0]);
}

#[test]
fn bad_input_is_an_error_not_a_panic() {
    let tiny = Matrix::zeros(5, 6);
    assert!(matches!(
        StarAxes::fit(&tiny, &StarParams::default()),
        Err(VisemeModelError::TooFewPoints { found: 5, .. })
    ));
    let mut nan = star_points(&[0.0; 6], &directions(6, 5, 1), &[1.0; 5], 500, 0.02, 1);
    nan.row_mut(17)[2] = f64::NAN;
    assert!(matches!(
        StarAxes::fit(&nan, &StarParams::default()),
        Err(VisemeModelError::NonFinite { row: 17 })
    ));
    let blob = Matrix::zeros(500, 6);
    assert!(matches!(StarAxes::fit(&blob, &StarParams::default()), Err(VisemeModelError::NoStar { .. })));
    let bad = StarParams { keep: 3, ..StarParams::default() };
    let ok_points = star_points(&[0.0; 6], &directions(6, 5, 1), &[1.0; 5], 500, 0.02, 1);
    let err = StarAxes::fit(&ok_points, &bad).unwrap_err();
    assert!(err.to_string().contains("keep = 3"), "{err}");
    let bad = StarParams { clusters: 3, ..StarParams::default() };
    assert!(matches!(
        StarAxes::fit(&ok_points, &bad),
        Err(VisemeModelError::InvalidParameter { name: "clusters", .. })
    ));
}
