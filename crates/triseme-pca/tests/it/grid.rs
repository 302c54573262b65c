//! Real data: the lip PCA (paper §3) and the region PCA (§2) on GRID speaker s1.
//!
//! The frames are aligned by a small stub of the registration stage (a per-frame similarity of
//! the 19 stable landmarks onto the first frame's, Umeyama's method via faer's SVD), so this
//! crate's tests do not depend on `triseme-registration`.

use std::path::Path;

use faer::Mat;
use triseme_core::LandmarkSeq;
use triseme_pca::{Pca, PcaParams};

use crate::npy;

const CS: [f64; 3] = [360.0, 288.0, 360.0];

use triseme_registration::regions::{
    LIPS_INDICES as LIPS, LIPS9_INDICES as LIPS9, LOWER_FACE_INDICES as LOWER_FACE, STABLE_INDICES as STABLE,
};

fn pixel(seq: &LandmarkSeq, t: usize, p: usize) -> [f64; 3] {
    let q = seq.point(t, p);
    [0, 1, 2].map(|k| f64::from(q[k]) * CS[k])
}

/// Stub registration: aligns every valid frame's stable landmarks onto `template` by a
/// similarity and returns all frames' aligned points (pixels), valid frames only.
fn align(seq: &LandmarkSeq, template: &[[f64; 3]]) -> Vec<Vec<[f64; 3]>> {
    let n = STABLE.len() as f64;
    let my = [0, 1, 2].map(|k| template.iter().map(|p| p[k]).sum::<f64>() / n);
    let mut out = Vec::new();
    for t in (0..seq.frames()).filter(|&t| !seq.is_missing(t)) {
        let src: Vec<[f64; 3]> = STABLE.iter().map(|&i| pixel(seq, t, i)).collect();
        let mx = [0, 1, 2].map(|k| src.iter().map(|p| p[k]).sum::<f64>() / n);
        let cov = Mat::<f64>::from_fn(3, 3, |i, j| {
            src.iter().zip(template).map(|(x, y)| (y[i] - my[i]) * (x[j] - mx[j])).sum::<f64>() / n
        });
        let var_x: f64 =
            src.iter().map(|x| (0..3).map(|k| (x[k] - mx[k]).powi(2)).sum::<f64>()).sum::<f64>() / n;
        let svd = cov.svd().unwrap();
        let (u, s, v) = (svd.U(), svd.S().column_vector(), svd.V());
        let det = |m: faer::MatRef<'_, f64>| m.determinant();
        let d = if det(u) * det(v) < 0.0 { -1.0 } else { 1.0 };
        let diag = [1.0, 1.0, d];
        let r = Mat::<f64>::from_fn(3, 3, |i, j| (0..3).map(|k| u[(i, k)] * diag[k] * v[(j, k)]).sum());
        let scale = (s[0] + s[1] + d * s[2]) / var_x;
        let apply = |p: [f64; 3]| {
            [0, 1, 2].map(|i| my[i] + scale * (0..3).map(|j| r[(i, j)] * (p[j] - mx[j])).sum::<f64>())
        };
        out.push((0..seq.points()).map(|p| apply(pixel(seq, t, p))).collect());
    }
    out
}

fn aligned_corpus(dir: &Path) -> Vec<Vec<[f64; 3]>> {
    let utts = npy::utterances(dir);
    let first = npy::load(dir, &utts[0]);
    let template: Vec<[f64; 3]> = STABLE.iter().map(|&i| pixel(&first, 0, i)).collect();
    utts.iter().flat_map(|u| align(&npy::load(dir, u), &template)).collect()
}

fn region(frame: &[[f64; 3]], indices: &[usize]) -> Vec<f64> {
    indices.iter().flat_map(|&i| frame[i]).collect()
}

fn cumulative(pca: &Pca, k: usize) -> f64 {
    pca.explained_variance_ratio()[..k].iter().sum()
}

fn check(label: &str, frames: &[Vec<[f64; 3]>]) {
    // Lip PCA, paper §3: nine lip points (27-D) → 8.
    let lips9: Vec<Vec<f64>> = frames.iter().map(|f| region(f, LIPS9)).collect();
    let lip = Pca::fit(&PcaParams::PAPER_LIPS, &lips9).unwrap();
    let ratios: Vec<String> = lip.explained_variance_ratio().iter().map(|r| format!("{r:.4}")).collect();
    println!(
        "{label}: lip PCA (27-D → 8) on {} frames: ratios [{}], cumulative {:.4}",
        lip.samples(),
        ratios.join(", "),
        cumulative(&lip, 8)
    );
    assert_eq!(lip.components(), 8);
    assert!(cumulative(&lip, 8) >= 0.99, "8 lip components hold {:.4}", cumulative(&lip, 8));
    let coeffs = lip.project_all(&lips9).unwrap();
    let mut ss = 0.0;
    for (x, c) in lips9.iter().zip(coeffs.iter_rows()) {
        ss += x.iter().zip(lip.try_reconstruct(c).unwrap()).map(|(a, b)| (a - b).powi(2)).sum::<f64>();
    }
    let lip_rms = (ss / (lips9.len() * 27) as f64).sqrt();
    println!("{label}: lip PCA reconstruction RMS {lip_rms:.4} px per coordinate");
    assert!(lip_rms < 0.2, "lip reconstruction RMS {lip_rms} px");

    // FACEMESH_LIPS: the data README reports 5 components holding 99.1% of its variance.
    let lips: Vec<Vec<f64>> = frames.iter().map(|f| region(f, LIPS)).collect();
    let contour = Pca::fit(&PcaParams { components: 10, every: 1 }, &lips).unwrap();
    println!("{label}: FACEMESH_LIPS PCA: 5 components hold {:.4}", cumulative(&contour, 5));
    assert!(cumulative(&contour, 5) > 0.97);

    // Region PCA, paper §2: lower face (3·211-D) → 50, fitted on every 10th frame.
    let lower: Vec<Vec<f64>> = frames.iter().map(|f| region(f, LOWER_FACE)).collect();
    let face = Pca::fit(&PcaParams { components: 50, every: 10 }, &lower).unwrap();
    let coeffs = face.project_all(&lower).unwrap();
    let mut ss = 0.0;
    for (x, c) in lower.iter().zip(coeffs.iter_rows()) {
        ss += x.iter().zip(face.try_reconstruct(c).unwrap()).map(|(a, b)| (a - b).powi(2)).sum::<f64>();
    }
    let face_rms = (ss / (lower.len() * 3 * LOWER_FACE.len()) as f64).sqrt();
    println!(
        "{label}: region PCA (633-D → {}) on {} of {} frames: 8 components hold {:.4}, 50 hold {:.4}; \
         reconstruction RMS over all frames {face_rms:.4} px per coordinate",
        face.components(),
        face.samples(),
        lower.len(),
        cumulative(&face, 8),
        cumulative(&face, face.components())
    );
    assert!(cumulative(&face, face.components()) > 0.95);
    assert!(face_rms < 0.5, "region reconstruction RMS {face_rms} px");
}

#[test]
fn fixture_lip_and_region_pca() {
    check("fixture (42 utterances)", &aligned_corpus(&npy::fixture_dir()));
}

#[test]
#[ignore = "needs the GRID dev set (../shared/data/grid-s1 or TRISEME_GRID_DIR)"]
fn shared_dev_set_lip_and_region_pca() {
    let dir = npy::require_shared_dir();
    check("dev set (500 utterances)", &aligned_corpus(&dir));
}
