//! Real-data acceptance on GRID speaker s1: after alignment, the stable landmarks move by a
//! median of at most 0.3 px.
//!
//! "Move" is each stable landmark's distance from its mean aligned position (over the whole
//! corpus), per recorded frame, in the reference's pixel-like frame (x·360, y·288, z·360). The
//! test reports the 3-D distance and its image-plane (x, y) part; the bound is on the 3-D one.

use std::path::Path;

use triseme_core::Registration;
use triseme_registration::{Registrar, RegistrationConfig};

use crate::npy;

struct Movement {
    frames: usize,
    median_3d: f64,
    p95_3d: f64,
    max_3d: f64,
    median_xy: f64,
    worst_landmark_rms: f64,
}

fn quantile(sorted: &[f64], q: f64) -> f64 {
    sorted[((sorted.len() - 1) as f64 * q).round() as usize]
}

fn measure(dir: &Path) -> (Registrar, Movement) {
    let utts = npy::utterances(dir);
    let config = RegistrationConfig::default();
    let registrar =
        Registrar::fit_named(config.clone(), utts.iter().map(|u| (u.as_str(), npy::load(dir, u)))).unwrap();
    assert!(registrar.reference().converged, "GPA did not converge");
    let m = config.stable.len();
    let mut aligned: Vec<Vec<[f64; 3]>> = vec![Vec::new(); m];
    for u in &utts {
        let seq = npy::load(dir, u);
        let out = registrar.register_named(u, &seq).unwrap();
        assert!(out.unfilled.is_empty(), "{u}: unfilled frames {:?}", out.unfilled);
        for t in (0..seq.frames()).filter(|&t| out.poses[t].is_some()) {
            for (j, &i) in config.stable.iter().enumerate() {
                aligned[j].push(out.frames.point(t, i).map(f64::from));
            }
        }
    }
    let mut d3 = Vec::new();
    let mut dxy = Vec::new();
    let mut worst_landmark_rms = 0.0f64;
    for track in &aligned {
        let n = track.len() as f64;
        let mean = [0, 1, 2].map(|k| track.iter().map(|p| p[k]).sum::<f64>() / n);
        let mut ss = 0.0;
        for p in track {
            let d = [0, 1, 2].map(|k| p[k] - mean[k]);
            let sq = d[0] * d[0] + d[1] * d[1];
            d3.push((sq + d[2] * d[2]).sqrt());
            dxy.push(sq.sqrt());
            ss += sq + d[2] * d[2];
        }
        worst_landmark_rms = worst_landmark_rms.max((ss / n).sqrt());
    }
    d3.sort_by(f64::total_cmp);
    dxy.sort_by(f64::total_cmp);
    let movement = Movement {
        frames: aligned[0].len(),
        median_3d: quantile(&d3, 0.5),
        p95_3d: quantile(&d3, 0.95),
        max_3d: *d3.last().unwrap(),
        median_xy: quantile(&dxy, 0.5),
        worst_landmark_rms,
    };
    (registrar, movement)
}

fn report(label: &str, r: &Registrar, m: &Movement) {
    let reference = r.reference();
    println!(
        "{label}: {} frames, GPA {} iterations (residual {:.3} px RMS); stable-landmark movement: median {:.3} px (3-D), \
         {:.3} px (x,y); p95 {:.3} px; max {:.3} px; worst landmark RMS {:.3} px",
        m.frames,
        reference.iterations,
        reference.rms_residual,
        m.median_3d,
        m.median_xy,
        m.p95_3d,
        m.max_3d,
        m.worst_landmark_rms
    );
}

#[test]
fn fixture_stable_landmarks_move_by_at_most_0_3_px() {
    let (registrar, m) = measure(&npy::fixture_dir());
    report("fixture (42 utterances)", &registrar, &m);
    assert!(m.median_3d <= 0.3, "median movement {} px", m.median_3d);
    assert!(m.median_xy <= m.median_3d);
}

#[test]
#[ignore = "needs the GRID dev set (../shared/data/grid-s1 or TRISEME_GRID_DIR)"]
fn shared_dev_set_stable_landmarks_move_by_at_most_0_3_px() {
    let dir = npy::require_shared_dir();
    let (registrar, m) = measure(&dir);
    report("dev set (500 utterances)", &registrar, &m);
    assert_eq!(m.frames, 37_497 - 43);
    assert!(m.median_3d <= 0.3, "median movement {} px", m.median_3d);
}

#[test]
fn leading_nan_frames_of_brwg8p_are_held() {
    let dir = npy::fixture_dir();
    let seq = npy::load(&dir, "brwg8p");
    assert!((0..12).all(|t| seq.is_missing(t)) && !seq.is_missing(12));
    let registrar = Registrar::fit(RegistrationConfig::default(), [&seq]).unwrap();
    let out = registrar.register(&seq).unwrap();
    assert_eq!(out.filled, (0..12).collect::<Vec<_>>());
    assert!(out.unfilled.is_empty());
    assert_eq!(out.frames.frame(0), out.frames.frame(12));
    // With a tighter edge limit they are reported instead.
    let strict = Registrar::new(
        RegistrationConfig { max_edge_gap: 11, ..RegistrationConfig::default() },
        registrar.reference().clone(),
    )
    .unwrap();
    let out = strict.register(&seq).unwrap();
    assert_eq!(out.unfilled, (0..12).collect::<Vec<_>>());
    assert!(out.frames.frame(5).iter().all(|v| v.is_nan()));
}
