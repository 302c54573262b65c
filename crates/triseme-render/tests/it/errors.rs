//! Wrong input is an error that names the offending value, never a panic.

use triseme_core::LandmarkSeq;
use triseme_render::{Convention, RenderError, RenderInput, RenderOptions, View, render_frames};

fn seq(frames: usize, points: usize, v: f32) -> LandmarkSeq {
    let mut data = vec![v; frames * points * 3];
    for (i, x) in data.iter_mut().enumerate() {
        *x = if v.is_finite() { ((i * 7919) % 13) as f32 } else { v };
    }
    LandmarkSeq::new(frames, points, data).unwrap()
}

fn run(
    triangles: &[[usize; 3]],
    animation: &LandmarkSeq,
    truth: Option<&LandmarkSeq>,
    options: RenderOptions,
) -> RenderError {
    render_frames(&RenderInput { triangles, animation, truth, options }).unwrap_err()
}

#[test]
fn mesh_and_sequence_errors() {
    let a = seq(2, 4, 1.0);
    let o = RenderOptions { convention: Convention::Y_UP, ..RenderOptions::default() };
    let e = run(&[[0, 1, 4]], &a, None, o.clone());
    assert!(matches!(e, RenderError::TriangleIndex { triangle: 0, index: 4, vertices: 4 }));
    assert_eq!(e.to_string(), "triangle 0 names vertex 4, but the animation has 4 vertices");
    assert!(matches!(run(&[], &a, None, o.clone()), RenderError::EmptyMesh));
    // Dropping every triangle leaves nothing to draw.
    let dropped = RenderOptions { drop_within: vec![0, 1, 2], ..o.clone() };
    assert!(matches!(run(&[[0, 1, 2]], &a, None, dropped), RenderError::EmptyMesh));
    assert!(matches!(
        run(&[[0, 1, 2]], &seq(0, 4, 1.0), None, o.clone()),
        RenderError::NoFrames { which: "main" }
    ));
    assert!(matches!(
        run(&[[0, 1, 2]], &a, Some(&seq(0, 4, 1.0)), o.clone()),
        RenderError::NoFrames { which: "truth" }
    ));
    assert!(matches!(
        run(&[[0, 1, 2]], &a, Some(&seq(2, 5, 1.0)), o.clone()),
        RenderError::VertexCountMismatch { main: 4, truth: 5 }
    ));
    let e = run(&[[0, 1, 2]], &seq(3, 4, f32::NAN), None, o.clone());
    assert!(matches!(e, RenderError::NoFiniteGeometry), "{e}");
    let e = run(&[[0, 1, 2]], &seq(3, 4, f32::INFINITY), None, o);
    assert!(matches!(e, RenderError::NoFiniteGeometry), "{e}");
}

#[test]
fn option_errors_name_the_option_and_value() {
    let a = seq(1, 3, 1.0);
    let base = RenderOptions { convention: Convention::Y_UP, ..RenderOptions::default() };
    let cases: Vec<(RenderOptions, &str)> = vec![
        (RenderOptions { views: vec![], ..base.clone() }, "views"),
        (RenderOptions { panel_width: 4, ..base.clone() }, "panel_width"),
        (RenderOptions { panel_height: 0, ..base.clone() }, "panel_height"),
        (RenderOptions { margin: 0.6, ..base.clone() }, "margin"),
        (RenderOptions { margin: f32::NAN, ..base.clone() }, "margin"),
        (RenderOptions { light: [0.0; 3], ..base.clone() }, "light"),
        (RenderOptions { ambient: 1.5, ..base.clone() }, "ambient"),
        (RenderOptions { supersample: 0, ..base.clone() }, "supersample"),
        (RenderOptions { text_scale: 9, ..base.clone() }, "text_scale"),
        (
            RenderOptions { convention: Convention { scale: [1.0, 0.0, 1.0] }, ..base.clone() },
            "convention.scale",
        ),
        (
            RenderOptions { views: vec![View { name: "X".into(), yaw_degrees: f32::NAN }], ..base.clone() },
            "views.yaw_degrees",
        ),
    ];
    for (o, name) in cases {
        match run(&[[0, 1, 2]], &a, None, o) {
            RenderError::InvalidOption { name: n, .. } => assert_eq!(n, name),
            other => panic!("{name}: expected InvalidOption, got {other}"),
        }
    }
    let e = run(&[[0, 1, 2]], &a, None, RenderOptions { margin: 0.6, ..base });
    assert_eq!(e.to_string(), "render option margin = 0.6 is invalid: a fraction in [0, 0.45]");
}

#[test]
fn degenerate_geometry_renders_without_panicking() {
    // Every vertex at one point: nothing to see, but no division by zero either.
    let a = LandmarkSeq::new(2, 3, vec![0.5; 18]).unwrap();
    let o = RenderOptions { labels: false, ..RenderOptions::default() };
    let frames =
        render_frames(&RenderInput { triangles: &[[0, 1, 2]], animation: &a, truth: None, options: o })
            .unwrap();
    assert_eq!(frames.len(), 2);
    // A partly missing frame: the triangle touching the NaN vertex is skipped, the other drawn.
    let mut v = vec![0.0f32, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 1.0, 1.0, 0.0];
    v[9] = f32::NAN;
    let b = LandmarkSeq::new(1, 4, v).unwrap();
    let o = RenderOptions {
        convention: Convention::Y_UP,
        views: vec![View::frontal()],
        labels: false,
        ..RenderOptions::default()
    };
    let f = render_frames(&RenderInput {
        triangles: &[[0, 1, 2], [1, 3, 2]],
        animation: &b,
        truth: None,
        options: o,
    })
    .unwrap();
    assert!(f[0].pixels().any(|p| p != [255; 3]));
}
