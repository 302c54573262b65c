//! Throughput of the audio front end: resampling a GRID-length clip (2.978 s) from the common
//! rates to 16 kHz, and the even aligner on a GRID utterance.

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use triseme_align::{EvenAligner, PronunciationMap, read_wav, resample};
use triseme_core::Phoneme;

fn bench_resample(c: &mut Criterion) {
    let mut group = c.benchmark_group("resample_2.978s_to_16k");
    for from in [8_000u32, 44_100, 48_000] {
        let n = (2.978 * f64::from(from)) as usize;
        let x: Vec<f32> = (0..n).map(|i| (0.3 * (i as f64 * 0.07).sin()) as f32).collect();
        group.bench_function(format!("{from}"), |b| b.iter(|| resample(black_box(&x), from, 16_000)));
    }
    group.finish();
}

fn bench_even(c: &mut Criterion) {
    let path =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fixtures/grid-s1/audio/bbal7s.wav");
    let clip = read_wav(&path).unwrap();
    let mut m = PronunciationMap::new();
    use Phoneme::*;
    for (w, p) in [
        ("bin", vec![B, IH, N]),
        ("blue", vec![B, L, UW]),
        ("at", vec![AE, T]),
        ("l", vec![EH, L]),
        ("seven", vec![S, EH, V, AH, N]),
        ("soon", vec![S, UW, N]),
    ] {
        m.insert(w, p);
    }
    let aligner = EvenAligner::new(m);
    c.bench_function("even_align_grid_utterance", |b| {
        b.iter(|| aligner.align_words(black_box(&clip), "bin blue at l seven soon").unwrap())
    });
}

criterion_group!(benches, bench_resample, bench_even);
criterion_main!(benches);
