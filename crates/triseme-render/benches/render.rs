//! Rendering a 75-frame GRID utterance (3 s at 25 fps) with the default options (frontal and
//! profile, 240x280 panels, 2x supersampling, mouth and eyes open), alone and beside a truth
//! animation, and encoding it as a GIF.

#[path = "../tests/it/support.rs"]
mod support;

use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;
use triseme_render::{RenderInput, RenderOptions, encode_gif, mediapipe, render_frames};

fn bench(c: &mut Criterion) {
    let seq = support::utterance("bbal7s");
    let truth = support::utterance("bbbf7s");
    let (_, tris) = support::canonical_face();
    let options = RenderOptions { drop_within: mediapipe::OPENINGS.to_vec(), ..RenderOptions::default() };
    let input = RenderInput { triangles: &tris, animation: &seq, truth: None, options: options.clone() };
    let pair = RenderInput { triangles: &tris, animation: &seq, truth: Some(&truth), options };
    let mut g = c.benchmark_group("grid_75_frames");
    g.sample_size(10);
    g.bench_function("render", |b| b.iter(|| render_frames(black_box(&input)).unwrap()));
    g.bench_function("render_with_truth", |b| b.iter(|| render_frames(black_box(&pair)).unwrap()));
    let frames = render_frames(&input).unwrap();
    g.bench_function("encode_gif", |b| b.iter(|| encode_gif(black_box(&frames), 25.0).unwrap()));
    let frames = render_frames(&pair).unwrap();
    g.bench_function("encode_gif_with_truth", |b| b.iter(|| encode_gif(black_box(&frames), 25.0).unwrap()));
    g.bench_function("render_and_encode_gif", |b| {
        b.iter(|| encode_gif(&render_frames(black_box(&input)).unwrap(), 25.0).unwrap())
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
