//! Benchmarks on the 42-utterance GRID fixture (3,136 valid frames): fitting the region PCA
//! (211-point lower face, 633-D → 50) on every 10th frame, the lip PCA (27-D → 8) on all frames, and
//! streaming projection of the whole corpus.
//!
//! The frames are not head-aligned here (this crate does not depend on the registration
//! stage); alignment changes the numbers in the model, not the work.

use criterion::{Criterion, criterion_group, criterion_main};
use triseme_pca::{Pca, PcaParams};

#[allow(dead_code)]
use triseme_testdata as npy;

use triseme_registration::regions::{LIPS9_INDICES as LIPS9, LOWER_FACE_INDICES as LOWER_FACE};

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
    let face = rows(LOWER_FACE);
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
