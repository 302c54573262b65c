//! The real FaceMesh topology: frontal symmetry, profile, openings, GRID frames, layout.

use triseme_core::LandmarkSeq;
use triseme_render::{
    Convention, Layout, RenderInput, RenderOptions, View, drop_triangles_within, mediapipe, render_frames,
};

use crate::support::{canonical_face, crop, ink, ink_columns, surface, utterance};

/// Label strip height at the default text scale 2: 7 font pixels and 2 of padding above and below.
const STRIP: u32 = 22;

fn face_options(views: Vec<View>) -> RenderOptions {
    RenderOptions {
        convention: Convention::Y_UP,
        views,
        panel_width: 160,
        panel_height: 180,
        labels: false,
        light: [0.0, 0.3, 1.0],
        ..RenderOptions::default()
    }
}

#[test]
fn the_topology_closes_mouth_and_eyes_with_46_triangles() {
    let (_, tris) = canonical_face();
    assert_eq!(tris.len(), 898);
    assert_eq!(drop_triangles_within(&tris, &mediapipe::OPENINGS).len(), 898 - 46);
    assert_eq!(drop_triangles_within(&tris, &mediapipe::INNER_LIP).len(), 898 - 18);
    assert_eq!(drop_triangles_within(&tris, &mediapipe::RIGHT_EYE).len(), 898 - 14);
    assert_eq!(drop_triangles_within(&tris, &mediapipe::LEFT_EYE).len(), 898 - 14);
}

#[test]
fn frontal_view_of_the_canonical_face_is_filled_and_left_right_symmetric() {
    let (seq, tris) = canonical_face();
    let img = render_frames(&RenderInput {
        triangles: &tris,
        animation: &seq,
        truth: None,
        options: face_options(vec![View::frontal()]),
    })
    .unwrap()
    .remove(0);
    let (w, h) = (img.width(), img.height());
    let filled = ink(&img) as f64 / f64::from(w * h);
    // The face box fills the panel within its margin; a face covers well over half of its box.
    assert!(filled > 0.5 && filled < 0.9, "filled share {filled:.3}");
    let mut mask_diff = 0usize;
    let mut colour_diff = 0f64;
    for y in 0..h {
        for x in 0..w {
            let (a, b) = (img.pixel(x, y), img.pixel(w - 1 - x, y));
            mask_diff += usize::from((a == [255; 3]) != (b == [255; 3]));
            colour_diff +=
                a.iter().zip(&b).map(|(p, q)| (f64::from(*p) - f64::from(*q)).abs()).sum::<f64>() / 3.0;
        }
    }
    let n = f64::from(w * h);
    // The model is symmetric and the light lies in the mid-plane: the mirror image agrees up to
    // rasterisation of mirrored edges.
    assert!((mask_diff as f64) / n < 0.01, "silhouette differs from its mirror in {mask_diff} pixels");
    assert!(colour_diff / n < 1.5, "mean colour difference from the mirror {:.3}", colour_diff / n);
}

#[test]
fn profile_differs_from_frontal_and_looks_to_the_right() {
    let (seq, tris) = canonical_face();
    let img = render_frames(&RenderInput {
        triangles: &tris,
        animation: &seq,
        truth: None,
        options: face_options(vec![View::frontal(), View::profile()]),
    })
    .unwrap()
    .remove(0);
    assert_eq!((img.width(), img.height()), (320, 180));
    let front = crop(&img, 0, 0, 160, 180);
    let side = crop(&img, 160, 0, 160, 180);
    let differing = front.pixels().zip(side.pixels()).filter(|(a, b)| a != b).count();
    assert!(differing > 160 * 180 / 4, "only {differing} pixels differ");
    // The canonical face is 15.5 cm wide and 10 cm deep: the profile is the narrower silhouette.
    let (f0, f1) = ink_columns(&front).unwrap();
    let (s0, s1) = ink_columns(&side).unwrap();
    assert!(s1 - s0 < f1 - f0, "profile {s0}..{s1}, front {f0}..{f1}");
    // The nose tip (landmark 4, the largest z) is the rightmost point of the profile, a little
    // above the middle of the face box (its y is 0.11 cm above the box centre).
    let rightmost_row = (0..180).find(|&y| side.pixel(s1, y) != [255; 3]).unwrap();
    assert!((70..=95).contains(&rightmost_row), "rightmost ink at row {rightmost_row}");
}

#[test]
fn a_recorded_grid_utterance_renders_and_moves() {
    let seq = utterance("bbal7s");
    assert_eq!((seq.frames(), seq.points()), (75, 468));
    let (_, tris) = canonical_face();
    let first: Vec<f32> = (0..3).flat_map(|t| seq.frame(t * 20).to_vec()).collect();
    let three = LandmarkSeq::new(3, 468, first).unwrap();
    let options = RenderOptions {
        panel_width: 120,
        panel_height: 140,
        drop_within: mediapipe::OPENINGS.to_vec(),
        ..RenderOptions::default()
    };
    let frames =
        render_frames(&RenderInput { triangles: &tris, animation: &three, truth: None, options }).unwrap();
    assert_eq!(frames.len(), 3);
    for f in &frames {
        // Two panels, a label strip on each and a footer: 240 wide, 140 + 2 * STRIP high.
        assert_eq!((f.width(), f.height()), (240, 140 + 2 * STRIP));
        assert!(surface(f) > 240 * 140 / 5, "too little surface: {}", surface(f));
    }
    assert_ne!(frames[0], frames[1]);
    assert_ne!(frames[1], frames[2]);
}

#[test]
fn missing_frames_render_as_no_data_and_do_not_move_the_framing() {
    // brwg8p: frames 0-11 are NaN (no face found).
    let seq = utterance("brwg8p");
    assert!(seq.is_missing(0) && !seq.is_missing(12));
    let (_, tris) = canonical_face();
    let pick: Vec<f32> = [0usize, 12].iter().flat_map(|&t| seq.frame(t).to_vec()).collect();
    let two = LandmarkSeq::new(2, 468, pick).unwrap();
    let only: Vec<f32> = seq.frame(12).to_vec();
    let one = LandmarkSeq::new(1, 468, only).unwrap();
    let options = RenderOptions { panel_width: 100, panel_height: 120, ..RenderOptions::default() };
    let render = |s: &LandmarkSeq| {
        render_frames(&RenderInput { triangles: &tris, animation: s, truth: None, options: options.clone() })
            .unwrap()
    };
    let frames = render(&two);
    assert_eq!(surface(&frames[0]), 0, "a missing frame draws no surface");
    assert!(ink(&frames[0]) > 0, "but says NO DATA");
    // The missing frame adds nothing to the framing: frame 12 looks the same on its own
    // (apart from the frame counter in the footer).
    let body = |f: &triseme_render::RgbImage| crop(f, 0, 0, f.width(), 120 + STRIP);
    assert_eq!(body(&frames[1]), body(&render(&one)[0]));
}

#[test]
fn truth_goes_below_or_to_the_right_and_the_shorter_sequence_holds_its_last_frame() {
    let seq = utterance("bbal7s");
    let (_, tris) = canonical_face();
    let take = |from: usize, n: usize| {
        let v: Vec<f32> = (from..from + n).flat_map(|t| seq.frame(t).to_vec()).collect();
        LandmarkSeq::new(n, 468, v).unwrap()
    };
    let main = take(30, 3);
    let truth = take(30, 2);
    let base = RenderOptions { panel_width: 100, panel_height: 120, ..RenderOptions::default() };
    let below = render_frames(&RenderInput {
        triangles: &tris,
        animation: &main,
        truth: Some(&truth),
        options: base.clone(),
    })
    .unwrap();
    assert_eq!(below.len(), 3);
    assert_eq!((below[0].width(), below[0].height()), (200, 2 * (120 + STRIP) + STRIP));
    let truth_row = |f: &triseme_render::RgbImage| crop(f, 0, 120 + 2 * STRIP, 200, 120);
    // Frame 3 holds the truth's last frame (its second).
    assert_eq!(truth_row(&below[1]), truth_row(&below[2]));
    assert_ne!(truth_row(&below[0]), truth_row(&below[1]));
    let main_row = |f: &triseme_render::RgbImage| crop(f, 0, STRIP, 200, 120);
    assert_ne!(main_row(&below[1]), main_row(&below[2]));
    // The truth row is drawn in its own colour.
    assert_ne!(main_row(&below[0]), truth_row(&below[0]));
    let right = render_frames(&RenderInput {
        triangles: &tris,
        animation: &main,
        truth: Some(&truth),
        options: RenderOptions { layout: Layout::TruthRight, ..base },
    })
    .unwrap();
    assert_eq!((right[0].width(), right[0].height()), (400, 120 + 2 * STRIP));
}

#[test]
fn the_streaming_renderer_draws_the_same_frames() {
    let seq = utterance("bbbf7s");
    let (_, tris) = canonical_face();
    let v: Vec<f32> = (0..4).flat_map(|t| seq.frame(t * 10).to_vec()).collect();
    let four = LandmarkSeq::new(4, 468, v).unwrap();
    let options = RenderOptions { panel_width: 90, panel_height: 100, ..RenderOptions::default() };
    let input = RenderInput { triangles: &tris, animation: &four, truth: Some(&four), options };
    let all = render_frames(&input).unwrap();
    let r = triseme_render::Renderer::new(&input).unwrap();
    assert_eq!(r.frames(), 4);
    assert_eq!(r.size(), (all[0].width(), all[0].height()));
    for (t, f) in all.iter().enumerate().rev() {
        assert_eq!(&r.render(t), f);
    }
}
