//! Rendering times of the figures at model scale: a manifold of 10,000 points (about a thinned
//! GRID corpus), the other figures from the tests' synthetic data.

#[path = "../tests/it/data.rs"]
#[allow(dead_code)]
mod data;

use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;
use triseme_plots::{Figure, Format, ManifoldFigure, PointClass};

fn bench(c: &mut Criterion) {
    let (points, phones, star) = data::star_points(10_000, 7);
    let classes = phones.iter().map(|&p| PointClass::of(p)).collect();
    let mut manifold = ManifoldFigure::new("LLE manifold", points, classes);
    manifold.star = Some(star);
    let mut g = c.benchmark_group("figures");
    g.sample_size(10);
    for format in Format::ALL {
        let ext = format.extension();
        g.bench_function(format!("manifold_10k_{ext}"), |b| {
            b.iter(|| manifold.render(black_box(format)).unwrap())
        });
        let small = [
            data::clusters().render(format).map(|_| ()),
            data::decay().render(format).map(|_| ()),
            data::spreads().render(format).map(|_| ()),
            data::trajectories().render(format).map(|_| ()),
            data::lines().render(format).map(|_| ()),
        ];
        assert!(small.iter().all(Result::is_ok));
        g.bench_function(format!("five_small_figures_{ext}"), |b| {
            b.iter(|| {
                data::clusters().render(format).unwrap();
                data::decay().render(format).unwrap();
                data::spreads().render(format).unwrap();
                data::trajectories().render(format).unwrap();
                data::lines().render(format).unwrap();
            })
        });
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
