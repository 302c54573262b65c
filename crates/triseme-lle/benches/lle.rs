//! Criterion benchmarks of the LLE stages on the star data set: thinning, k-NN + weights +
//! assembly, the direct eigen-solve, and the whole fit at 2k and 17k points.
//!
//! `cargo bench -p triseme-lle --bench lle`

use criterion::{Criterion, criterion_group, criterion_main};
use triseme_core::Embedding;
use triseme_lle::stages::CostMatrix;
use triseme_lle::{LleParams, thin};
use triseme_synthetic::star::{self, StarConfig};

fn bench(c: &mut Criterion) {
    let params = LleParams::default();
    let lle = params.clone().validate().expect("defaults");
    for n in [2_000usize, 17_000] {
        let points = star::points(&StarConfig::new(n, 42)).expect("star");
        let mut g = c.benchmark_group(format!("lle-{n}"));
        g.sample_size(10);
        g.bench_function("thinning k=0.05", |b| b.iter(|| thin(&points, 0.05).expect("thin")));
        g.bench_function("knn+weights+assembly", |b| {
            b.iter(|| CostMatrix::build(&points, &params).expect("build"))
        });
        let cm = CostMatrix::build(&points, &params).expect("build");
        g.bench_function("eigen-solve (direct)", |b| b.iter(|| cm.solve_direct(&params).expect("solve")));
        g.bench_function("end-to-end fit", |b| b.iter(|| lle.fit(&points).expect("fit")));
        g.finish();
    }
}

criterion_group!(benches, bench);
criterion_main!(benches);
