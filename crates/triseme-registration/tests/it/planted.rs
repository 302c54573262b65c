//! Planted similarity transforms are recovered; reflections are never returned.

use proptest::prelude::*;
use rand::Rng;
use triseme_core::{Pose, Registration};
use triseme_registration::procrustes::{det3, invert};
use triseme_registration::{Reference, Registrar, RegistrationConfig};

use crate::{CS, base_face, compose, pose_error, random_rotation, rng, seq_of, small_rotation, to_frame};

/// A registrar whose reference is exactly `face`'s stable landmarks.
fn registrar_for(face: &[[f64; 3]]) -> Registrar {
    let config = RegistrationConfig::default();
    let shape = config.stable.iter().map(|&i| face[i]).collect();
    let reference =
        Reference { points: face.len(), shape, frames: 1, iterations: 0, converged: true, rms_residual: 0.0 };
    Registrar::new(config, reference).unwrap()
}

fn random_pose(r: &mut rand_chacha::ChaCha8Rng) -> Pose {
    Pose {
        rotation: random_rotation(r),
        translation: [0; 3].map(|_| r.random_range(-500.0..500.0)),
        scale: r.random_range(0.3..3.0),
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]

    /// Noise-free: the pose is the planted transform's inverse up to the f32 storage of the
    /// frame (~1e-7 relative), and every aligned point lands on the original within 2e-3 px.
    #[test]
    fn noise_free_planted_similarity_is_recovered(seed in any::<u64>()) {
        let face = base_face();
        let registrar = registrar_for(&face);
        let mut r = rng(seed);
        let planted = random_pose(&mut r);
        let moved: Vec<[f64; 3]> = face.iter().map(|p| planted.apply(*p)).collect();
        let out = registrar.register(&seq_of(&[to_frame(&moved, 0.0, &mut r)])).unwrap();
        let pose = out.poses[0].expect("valid frame has a pose");
        let (dr, ds, dt) = pose_error(&pose, &invert(&planted));
        prop_assert!(dr < 1e-5 && ds < 1e-5, "rotation {dr:e}, scale {ds:e}");
        prop_assert!(dt < 1e-5 * (1.0 + invert(&planted).translation.iter().fold(0.0f64, |a, t| a.max(t.abs()))), "translation {dt:e}");
        prop_assert!((det3(&pose.rotation) - 1.0).abs() < 1e-12);
        for (p, q) in face.iter().enumerate() {
            let a = out.frames.point(0, p);
            for k in 0..3 {
                prop_assert!((f64::from(a[k]) - q[k]).abs() < 2e-3, "point {p} axis {k}: {} vs {}", a[k], q[k]);
            }
        }
    }

    /// A mirrored frame is aligned by a proper rotation (det +1), never by the reflection that
    /// would fit it exactly.
    #[test]
    fn reflection_is_never_returned(seed in any::<u64>(), axis in 0usize..3) {
        let face = base_face();
        let registrar = registrar_for(&face);
        let mut r = rng(seed);
        let planted = random_pose(&mut r);
        let mirrored: Vec<[f64; 3]> = face.iter().map(|p| {
            let mut m = *p;
            m[axis] = -m[axis];
            planted.apply(m)
        }).collect();
        let out = registrar.register(&seq_of(&[to_frame(&mirrored, 0.0, &mut r)])).unwrap();
        let pose = out.poses[0].unwrap();
        prop_assert!((det3(&pose.rotation) - 1.0).abs() < 1e-12, "det {}", det3(&pose.rotation));
        prop_assert!(pose.scale > 0.0);
    }
}

/// With σ = 0.1 px Gaussian noise on every coordinate, the pose is recovered within 5e-3 in every
/// rotation entry (0.3°) and 4e-3 in relative scale, and the aligned stable landmarks' RMS error
/// per coordinate stays below 1.5 σ.
///
/// The tolerances follow from the geometry: the stable set's RMS spread is about 15, 15 and 7.5 px
/// along x, y and z, so a rotation about x or y is pinned by n = 19 points with a lever of about
/// √(15² + 7.5²) ≈ 17 px, giving a standard error near σ / (17·√19) ≈ 1.4e-3 rad; 5e-3 is over 3
/// standard errors, the worst of 50 trials.
#[test]
fn noisy_planted_similarity_is_recovered_within_tolerance() {
    let face = base_face();
    let registrar = registrar_for(&face);
    let sigma = 0.1;
    let mut r = rng(7);
    for _ in 0..50 {
        let planted = random_pose(&mut r);
        let moved: Vec<[f64; 3]> = face.iter().map(|p| planted.apply(*p)).collect();
        let out = registrar.register(&seq_of(&[to_frame(&moved, sigma * planted.scale, &mut r)])).unwrap();
        let pose = out.poses[0].unwrap();
        let (dr, ds, _) = pose_error(&pose, &invert(&planted));
        assert!(dr < 5e-3 && ds < 4e-3, "rotation {dr:e}, scale {ds:e}");
        let stable = &registrar.config().stable;
        let ss: f64 = stable
            .iter()
            .map(|&i| {
                (0..3).map(|k| (f64::from(out.frames.point(0, i)[k]) - face[i][k]).powi(2)).sum::<f64>()
            })
            .sum();
        let rms = (ss / (3.0 * stable.len() as f64)).sqrt();
        assert!(rms < 1.5 * sigma, "aligned stable RMS {rms} px per coordinate");
    }
}

/// A corpus of noisy copies of one face under small head motions: GPA recovers the face (up to a
/// similarity) to within 0.02 px RMS, converges, and reports the noise as its residual.
#[test]
fn gpa_reference_recovers_the_planted_shape() {
    let face = base_face();
    let sigma = 0.05;
    let mut r = rng(11);
    let corpus: Vec<_> = (0..5)
        .map(|_| {
            let frames: Vec<Vec<f32>> = (0..40)
                .map(|_| {
                    let pose = Pose {
                        rotation: small_rotation(&mut r, 0.2),
                        translation: [0; 3].map(|_| r.random_range(-20.0..20.0)),
                        scale: r.random_range(0.9..1.1),
                    };
                    let moved: Vec<[f64; 3]> = face.iter().map(|p| pose.apply(*p)).collect();
                    to_frame(&moved, sigma, &mut r)
                })
                .collect();
            seq_of(&frames)
        })
        .collect();
    let registrar = Registrar::fit(RegistrationConfig::default(), &corpus).unwrap();
    let reference = registrar.reference();
    assert!(reference.converged && reference.iterations < 30, "{} iterations", reference.iterations);
    assert_eq!(reference.frames, 200);
    // The expected residual: 3-D noise minus the 7 fitted parameters' share.
    let m = reference.shape.len() as f64;
    let expected = sigma * (3.0 * (1.0 - 7.0 / (3.0 * m))).sqrt();
    assert!(
        (reference.rms_residual / expected - 1.0).abs() < 0.15,
        "residual {} px, expected about {expected}",
        reference.rms_residual
    );
    // Align the noise-free face onto the reference: what is left is the reference's own error.
    let check = registrar.register(&seq_of(&[to_frame(&face, 0.0, &mut r)])).unwrap();
    let stable = &registrar.config().stable;
    let ss: f64 = stable
        .iter()
        .zip(&reference.shape)
        .map(|(&i, q)| (0..3).map(|k| (f64::from(check.frames.point(0, i)[k]) - q[k]).powi(2)).sum::<f64>())
        .sum();
    let rms = (ss / m).sqrt();
    assert!(rms < 0.02, "reference differs from the planted face by {rms} px RMS");
    // Gauge: the reference's centroid is the raw corpus mean's centroid.
    let mut raw = [0.0; 3];
    let mut count = 0.0;
    for seq in &corpus {
        for t in 0..seq.frames() {
            for &i in stable {
                let p = seq.point(t, i);
                for k in 0..3 {
                    raw[k] += f64::from(p[k]) * CS[k];
                }
                count += 1.0;
            }
        }
    }
    for k in 0..3 {
        let c = reference.shape.iter().map(|p| p[k]).sum::<f64>() / m;
        assert!((c - raw[k] / count).abs() < 1e-6, "axis {k}: centroid {c} vs {}", raw[k] / count);
    }
    // Every frame's pose composed with its planted motion is the same similarity: checked
    // implicitly by the residual; here check determinism of the whole fit.
    let again = Registrar::fit(RegistrationConfig::default(), &corpus).unwrap();
    assert_eq!(again, registrar);
}

/// Composing each frame's recovered pose with its planted motion gives one common map
/// (face → reference) for the whole corpus, up to the noise (σ = 0.02 px: about 3e-4 rad
/// standard error per frame, see above, so 2e-3 bounds the difference of two frames).
#[test]
fn recovered_poses_agree_with_planted_motions() {
    let face = base_face();
    let mut r = rng(5);
    let planted: Vec<Pose> = (0..30)
        .map(|_| Pose {
            rotation: small_rotation(&mut r, 0.3),
            translation: [0; 3].map(|_| r.random_range(-30.0..30.0)),
            scale: r.random_range(0.8..1.2),
        })
        .collect();
    let frames: Vec<Vec<f32>> = planted
        .iter()
        .map(|pose| to_frame(&face.iter().map(|p| pose.apply(*p)).collect::<Vec<_>>(), 0.02, &mut r))
        .collect();
    let seq = seq_of(&frames);
    let registrar = Registrar::fit(RegistrationConfig::default(), [&seq]).unwrap();
    let out = registrar.register(&seq).unwrap();
    let common = compose(out.poses[0].as_ref().unwrap(), &planted[0]);
    for (t, p) in planted.iter().enumerate() {
        let g = compose(out.poses[t].as_ref().unwrap(), p);
        let (dr, ds, dt) = pose_error(&g, &common);
        assert!(
            dr < 2e-3 && ds < 1e-3 && dt < 0.5,
            "frame {t}: rotation {dr:e} scale {ds:e} translation {dt}"
        );
    }
}
