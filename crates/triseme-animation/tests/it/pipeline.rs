//! The whole stage through `animate`: order of steps, the filter switch, the output struct.

use triseme_animation::{
    AnimationParams, Composition, DEFAULT_FPS, Expression, ExpressionUse, FaceLayout, LowPass, Timeline,
    Track, animate, reconstruct, render_coefficients,
};
use triseme_core::Phoneme;

use crate::support::{StubBasis, alignment, max_abs_diff, own_choices, random_track};

use Phoneme::*;

#[test]
fn animate_composes_filters_reconstructs_and_adds_expressions() {
    let a = alignment(0.0, &[(SIL, 0.5), (B, 0.03), (AA, 0.2), (SIL, 0.27)]);
    let track = random_track(21, 25, 2);
    let comp = Composition::new(&a, own_choices(&a, Track::new(&track, 25.0)), 2).unwrap();
    let mean_face = vec![0.0f32; 12];
    let region = [2, 0];
    let basis = StubBasis {
        mean: vec![0.0; 6],
        axes: vec![vec![1.0, 0.0, 0.0, 0.0, 0.0, 0.0], vec![0.0, 0.0, 0.0, 0.0, 1.0, 0.0]],
    };
    let face = FaceLayout { mean_face: &mean_face, region: &region };
    let library =
        [Expression::new("brows", vec![0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0]).unwrap()];
    let uses = [ExpressionUse { name: "brows".into(), intensity: 1.0, start: 0.2, end: 0.8 }];
    let params = AnimationParams::default();
    assert_eq!(params.fps, DEFAULT_FPS);
    let anim = animate(&comp, &basis, &face, &params, &library, &uses).unwrap();
    assert_eq!(anim.fps, 25.0);
    assert_eq!(anim.frames.frames(), 25);
    let coefficients = anim.coefficients.clone().expect("coefficients kept");
    // Same as the steps by hand.
    let tl = Timeline::covering(0.0, 1.0, 25.0).unwrap();
    let by_hand = render_coefficients(&comp, &tl, Some(LowPass::default())).unwrap();
    assert_eq!(coefficients, by_hand);
    let plain = reconstruct(&by_hand, &basis, &face).unwrap();
    for t in 0..25 {
        // Point 2 x ← coefficient 0, point 0 y ← coefficient 1; point 3 y carries the expression.
        assert_eq!(anim.frames.point(t, 2)[0], coefficients.get(t, 0) as f32);
        assert_eq!(anim.frames.point(t, 0)[1], coefficients.get(t, 1) as f32);
        let w = triseme_animation::ramp(tl.time(t), 0.2, 0.8, 0.2) as f32;
        assert!((anim.frames.point(t, 3)[1] - w).abs() < 1e-6, "frame {t}");
        assert_eq!(anim.frames.point(t, 1), plain.point(t, 1));
    }
}

#[test]
fn the_filter_can_be_switched_off_and_then_resynthesis_is_exact() {
    let a = alignment(0.0, &[(SIL, 0.5), (M, 0.03), (IY, 0.2), (SIL, 0.27)]);
    let track = random_track(22, 25, 2);
    let comp = Composition::new(&a, own_choices(&a, Track::new(&track, 25.0)), 2).unwrap();
    let tl = Timeline::for_alignment(&a, 25.0).unwrap();
    let off = render_coefficients(&comp, &tl, None).unwrap();
    assert!(max_abs_diff(off.as_slice(), track.as_slice()) < 1e-9);
    let on = render_coefficients(&comp, &tl, Some(LowPass::default())).unwrap();
    let change = max_abs_diff(on.as_slice(), track.as_slice());
    assert!(change > 1e-3, "the filter did nothing to a random walk ({change})");
}
