//! Bad data is an error that names the figure, the field, the position and the value.

use triseme_core::Matrix;
use triseme_plots::{Figure, Format, PlotError};

use crate::data;

#[test]
fn non_finite_values_are_named() {
    let mut fig = data::manifold();
    fig.points.row_mut(7)[2] = f64::NAN;
    let e = fig.render(Format::Svg).unwrap_err();
    assert!(matches!(e, PlotError::NonFinite { .. }), "{e}");
    assert_eq!(e.to_string(), r#"figure "LLE manifold of the lip vectors": points row 7 column 2 is NaN"#);

    let mut lines = data::lines();
    lines.series[1].points[3].1 = f64::INFINITY;
    assert_eq!(
        lines.render(Format::Png).unwrap_err().to_string(),
        r#"figure "Lip opening": series "truth" point 3 y is inf"#
    );
}

#[test]
fn shapes_and_dimensions_are_checked() {
    let mut fig = data::manifold();
    fig.classes.pop();
    assert!(matches!(
        fig.render(Format::Svg).unwrap_err(),
        PlotError::Length { expected: 400, actual: 399, .. }
    ));
    let mut fig = data::manifold();
    fig.pairs = vec![(0, 6)];
    let e = fig.render(Format::Svg).unwrap_err();
    assert_eq!(
        e.to_string(),
        r#"figure "LLE manifold of the lip vectors": pairs[0] asks for dimension 6, but the data have 6 (0-based)"#
    );
    let mut fig = data::manifold();
    fig.points = Matrix::zeros(0, 6);
    fig.classes.clear();
    assert!(matches!(fig.render(Format::Png).unwrap_err(), PlotError::Empty { .. }));
    let mut fig = data::clusters();
    fig.clusters[0].points = Matrix::zeros(3, 2);
    assert!(matches!(fig.render(Format::Png).unwrap_err(), PlotError::Length { expected: 6, actual: 2, .. }));
    let mut fig = data::trajectories();
    fig.trajectories[2].centre_start = 9;
    assert!(matches!(
        fig.render(Format::Svg).unwrap_err(),
        PlotError::Length { expected: 10, actual: 9, .. }
    ));
    let mut fig = data::decay();
    fig.kept.pop();
    assert!(matches!(fig.render(Format::Svg).unwrap_err(), PlotError::Length { .. }));
    let mut fig = data::spreads();
    fig.rows.clear();
    assert!(matches!(fig.render(Format::Svg).unwrap_err(), PlotError::Empty { .. }));
}

#[test]
fn log_axes_need_positive_values() {
    let mut fig = data::decay();
    fig.thresholds[0] = 0.0;
    let e = fig.render(Format::Svg).unwrap_err();
    assert_eq!(
        e.to_string(),
        r#"figure "Decay curve of thinning": threshold 0 is 0, but its axis is logarithmic (needs > 0)"#
    );
    let mut fig = data::decay();
    fig.log_y = true;
    fig.kept[5] = 0;
    assert!(matches!(fig.render(Format::Png).unwrap_err(), PlotError::NotPositive { .. }));
    // A linear axis takes zeros.
    fig.log_y = false;
    fig.render(Format::Png).unwrap();
}

#[test]
fn sizes_and_paths_are_checked() {
    let mut fig = data::lines();
    fig.size = (10, 400);
    assert!(matches!(fig.render(Format::Png).unwrap_err(), PlotError::Size { width: 10, .. }));
    let dir = tempfile::tempdir().unwrap();
    let fig = data::lines();
    let e = fig.save(&dir.path().join("plot.jpg")).unwrap_err();
    assert!(matches!(e, PlotError::UnknownExtension { .. }), "{e}");
    let e = fig.save(&dir.path().join("missing/plot.png")).unwrap_err();
    assert!(matches!(e, PlotError::Io { .. }), "{e}");
}
