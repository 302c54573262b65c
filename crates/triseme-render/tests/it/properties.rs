//! Invariants over random meshes.

use proptest::prelude::*;
use triseme_core::LandmarkSeq;
use triseme_render::{Convention, RenderInput, RenderOptions, Shading, View, render_frames};

fn options(shading: Shading) -> RenderOptions {
    RenderOptions {
        convention: Convention::Y_UP,
        views: vec![View::frontal(), View { name: "SIDE".into(), yaw_degrees: 60.0 }],
        panel_width: 48,
        panel_height: 40,
        supersample: 1,
        labels: false,
        shading,
        ..RenderOptions::default()
    }
}

fn mesh() -> impl Strategy<Value = (Vec<f32>, Vec<[usize; 3]>)> {
    (3usize..12).prop_flat_map(|n| {
        (prop::collection::vec(-5.0f32..5.0, n * 3), prop::collection::vec([0..n, 0..n, 0..n], 1..16))
    })
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, ..ProptestConfig::default() })]

    /// Framing depends on the box, not on where it sits: a translated mesh gives the same image
    /// up to rounding at a few edge pixels.
    #[test]
    fn translation_does_not_change_the_picture(
        (v, tris) in mesh(),
        shift in prop::array::uniform3(-50.0f32..50.0),
        flat in any::<bool>(),
    ) {
        let n = v.len() / 3;
        let a = LandmarkSeq::new(1, n, v.clone()).unwrap();
        let moved: Vec<f32> = v.iter().enumerate().map(|(i, x)| x + shift[i % 3]).collect();
        let b = LandmarkSeq::new(1, n, moved).unwrap();
        let o = options(if flat { Shading::Flat } else { Shading::Gouraud });
        let ra = render_frames(&RenderInput { triangles: &tris, animation: &a, truth: None, options: o.clone() });
        let rb = render_frames(&RenderInput { triangles: &tris, animation: &b, truth: None, options: o });
        match (ra, rb) {
            (Ok(fa), Ok(fb)) => {
                let (ia, ib) = (&fa[0], &fb[0]);
                prop_assert_eq!((ia.width(), ia.height()), (96, 40));
                let differing = ia.pixels().zip(ib.pixels())
                    .filter(|(p, q)| p.iter().zip(q).any(|(x, y)| x.abs_diff(*y) > 2))
                    .count();
                prop_assert!(differing <= 96 * 40 / 50, "{} pixels differ", differing);
            }
            (Err(_), Err(_)) => {}
            (ra, rb) => prop_assert!(false, "one failed: {:?} / {:?}", ra.err(), rb.err()),
        }
    }

    /// Any finite or non-finite input yields frames of the announced size or an error, never a panic.
    #[test]
    fn arbitrary_values_never_panic(
        (mut v, tris) in mesh(),
        holes in prop::collection::vec((any::<prop::sample::Index>(), prop_oneof![Just(f32::NAN), Just(f32::INFINITY), Just(1e30f32)]), 0..4),
    ) {
        for (i, x) in &holes {
            let len = v.len();
            v[i.index(len)] = *x;
        }
        let n = v.len() / 3;
        let a = LandmarkSeq::new(1, n, v).unwrap();
        if let Ok(f) = render_frames(&RenderInput { triangles: &tris, animation: &a, truth: None, options: options(Shading::Gouraud) }) {
            prop_assert_eq!(f.len(), 1);
            prop_assert_eq!((f[0].width(), f[0].height()), (96, 40));
        }
    }
}
