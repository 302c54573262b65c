//! A single triangle lands where the framing says it should.

use triseme_core::LandmarkSeq;
use triseme_render::{Convention, RenderInput, RenderOptions, Shading, View, render_frames};

fn bare(convention: Convention) -> RenderOptions {
    RenderOptions {
        convention,
        views: vec![View::frontal()],
        panel_width: 100,
        panel_height: 100,
        margin: 0.0,
        labels: false,
        supersample: 1,
        light: [0.0, 0.0, 1.0],
        ambient: 0.0,
        colour: [200, 100, 50],
        shading: Shading::Flat,
        ..RenderOptions::default()
    }
}

/// The right triangle (0,0), (1,0), (0,1) fills the lower-left half of a square panel.
fn right_triangle(convention: Convention, y_sign: f32) -> Vec<triseme_render::RgbImage> {
    let seq = LandmarkSeq::new(1, 3, vec![0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, y_sign, 0.0]).unwrap();
    render_frames(&RenderInput {
        triangles: &[[0, 1, 2]],
        animation: &seq,
        truth: None,
        options: bare(convention),
    })
    .unwrap()
}

#[test]
fn right_triangle_fills_the_lower_left_half() {
    let frames = right_triangle(Convention::Y_UP, 1.0);
    assert_eq!(frames.len(), 1);
    let img = &frames[0];
    assert_eq!((img.width(), img.height()), (100, 100));
    // Facing the light head-on with no ambient: the full base colour.
    assert_eq!(img.pixel(5, 94), [200, 100, 50]);
    assert_eq!(img.pixel(40, 60), [200, 100, 50]);
    assert_eq!(img.pixel(94, 5), [255, 255, 255]);
    assert_eq!(img.pixel(60, 38), [255, 255, 255]);
    for y in 0..100 {
        for x in 0..100 {
            // Pixel centres strictly below the diagonal y = x (screen y down) are inside.
            let inside = (x as f32 + 0.5) + (99.5 - y as f32) < 100.0 - 1e-3;
            let outside = (x as f32 + 0.5) + (99.5 - y as f32) > 100.0 + 1e-3;
            let p = img.pixel(x, y);
            if inside {
                assert_eq!(p, [200, 100, 50], "({x}, {y}) should be inside");
            } else if outside {
                assert_eq!(p, [255, 255, 255], "({x}, {y}) should be outside");
            }
        }
    }
}

#[test]
fn grid_convention_flips_y_so_image_down_is_screen_down() {
    // In GRID coordinates y points down the image: the corner at y = 0.25 (72 px lower) must be
    // drawn at the bottom, exactly like the y-up triangle with that corner at y = -72 px.
    let grid = LandmarkSeq::new(1, 3, vec![0.0, 0.0, 0.0, 0.25, 0.0, 0.0, 0.0, 0.25, 0.0]).unwrap();
    let up = LandmarkSeq::new(1, 3, vec![0.0, 0.0, 0.0, 90.0, 0.0, 0.0, 0.0, -72.0, 0.0]).unwrap();
    let render = |seq: &LandmarkSeq, convention| {
        render_frames(&RenderInput {
            triangles: &[[0, 1, 2]],
            animation: seq,
            truth: None,
            options: bare(convention),
        })
        .unwrap()
        .remove(0)
    };
    let g = render(&grid, Convention::GRID);
    // Scale min(100/90, 100/72): the triangle spans the width, rows 10..90.
    assert_eq!(g.pixel(5, 85), [200, 100, 50]);
    assert_eq!(g.pixel(50, 15), [200, 100, 50]);
    assert_eq!(g.pixel(95, 85), [255, 255, 255]);
    assert_eq!(g.pixel(50, 5), [255, 255, 255]);
    assert_eq!(g, render(&up, Convention::Y_UP));
}

#[test]
fn lambert_intensity_follows_the_angle_to_the_light() {
    let seq = LandmarkSeq::new(1, 3, vec![0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0]).unwrap();
    // Light at 60 degrees from the normal: cos = 0.5; ambient 0.2 -> 0.2 + 0.8 * 0.5 = 0.6.
    let light = [0.0, 60f32.to_radians().sin(), 60f32.to_radians().cos()];
    let options = RenderOptions { light, ambient: 0.2, ..bare(Convention::Y_UP) };
    let img = &render_frames(&RenderInput { triangles: &[[0, 1, 2]], animation: &seq, truth: None, options })
        .unwrap()[0];
    let p = img.pixel(10, 90);
    for (got, base) in p.iter().zip([200.0f32, 100.0, 50.0]) {
        assert!((f32::from(*got) - 0.6 * base).abs() <= 1.0, "{p:?}");
    }
}
