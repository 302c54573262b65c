//! Benchmarks on the 42-utterance GRID fixture (3,136 valid frames): fitting the region PCA
//! (lower face, 633-D → 50) on every 10th frame, the lip PCA (27-D → 8) on all frames, and
//! streaming projection of the whole corpus.
//!
//! The frames are not head-aligned here (this crate does not depend on the registration
//! stage); alignment changes the numbers in the model, not the work.

use criterion::{Criterion, criterion_group, criterion_main};
use triseme_pca::{Pca, PcaParams};

#[allow(dead_code)]
#[path = "../tests/it/npy.rs"]
mod npy;

const LIPS9: &[usize] = &[61, 291, 37, 267, 84, 314, 13, 14, 17];

/// Every landmark below the nose tip in the first frame (image y grows downwards), a stand-in
/// for the 211-point lower-face region of the same size.
fn lower_face(frame: &[f32]) -> Vec<usize> {
    let nose_y = frame[3 + 1];
    let mut below: Vec<usize> = (0..frame.len() / 3).filter(|&i| frame[3 * i + 1] > nose_y).collect();
    below.truncate(211);
    below
}

fn rows(indices: &[usize]) -> Vec<Vec<f64>> {
    let dir = npy::fixture_dir();
    let mut out = Vec::new();
    for u in npy::utterances(&dir) {
        let seq = npy::load(&dir, &u);
        for t in (0..seq.frames()).filter(|&t| !seq.is_missing(t)) {
            let f = seq.frame(t);
            out.push(indices.iter().flat_map(|&i| (0..3).map(move |k| f64::from(f[3 * i + k]))).collect());
        }
    }
    out
}

fn benches(c: &mut Criterion) {
    let dir = npy::fixture_dir();
    let first = npy::load(&dir, &npy::utterances(&dir)[0]);
    let region = lower_face(first.frame(0));
    let face = rows(&region);
    let lips = rows(LIPS9);
    let mut group = c.benchmark_group(format!("pca/fixture-{}-frames", face.len()));
    group.sample_size(20);
    let params = PcaParams { components: 50, every: 10 };
    group.bench_function(format!("fit_region_{}d_every10_k50", face[0].len()), |b| {
        b.iter(|| Pca::fit(&params, &face).unwrap())
    });
    group.bench_function("fit_lips_27d_all_k8", |b| {
        b.iter(|| Pca::fit(&PcaParams::PAPER_LIPS, &lips).unwrap())
    });
    let model = Pca::fit(&params, &face).unwrap();
    group.bench_function(format!("project_all_region_{}d_k50", face[0].len()), |b| {
        b.iter(|| model.project_all(&face).unwrap())
    });
    group.finish();
}

criterion_group!(pca, benches);
criterion_main!(pca);
