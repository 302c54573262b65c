//! Dictionary load (parse of the embedded CMU dictionary), lookup, and text → alignment.
//!
//! `cargo bench -p triseme-lexicon --bench lexicon`

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use triseme_core::{Alignment, PhoneSegment, Phoneme, WordSegment};
use triseme_lexicon::{Dictionary, DurationModel, TimingOptions, synthesize_timing};

/// A small training set: one GRID-like sentence repeated with slightly varied timings.
fn toy_model() -> DurationModel {
    use Phoneme::*;
    let words: [(&str, &[Phoneme]); 6] = [
        ("bin", &[B, IH, N]),
        ("blue", &[B, L, UW]),
        ("at", &[AE, T]),
        ("f", &[EH, F]),
        ("two", &[T, UW]),
        ("now", &[N, AW]),
    ];
    let utterances: Vec<(Alignment, Option<Vec<WordSegment>>)> = (0..20)
        .map(|k| {
            let mut t = 0.5;
            let mut phones = vec![PhoneSegment { phoneme: SIL, start: 0.0, end: t }];
            let mut ws = vec![WordSegment { word: String::new(), start: 0.0, end: t }];
            for (i, (w, ps)) in words.iter().enumerate() {
                let start = t;
                for (j, &p) in ps.iter().enumerate() {
                    let d = 0.05 + 0.01 * ((k + i + j) % 5) as f64;
                    phones.push(PhoneSegment { phoneme: p, start: t, end: t + d });
                    t += d;
                }
                ws.push(WordSegment { word: (*w).into(), start, end: t });
            }
            phones.push(PhoneSegment { phoneme: SIL, start: t, end: t + 0.5 });
            ws.push(WordSegment { word: String::new(), start: t, end: t + 0.5 });
            (Alignment::new(phones).unwrap(), Some(ws))
        })
        .collect();
    DurationModel::fit(&utterances).unwrap()
}

fn bench(c: &mut Criterion) {
    let mut group = c.benchmark_group("dictionary");
    group.sample_size(20);
    group.bench_function("parse embedded cmudict", |b| b.iter(|| black_box(Dictionary::cmudict())));
    group.finish();

    let dict = Dictionary::cmudict();
    c.bench_function("lookup 6 words", |b| {
        b.iter(|| {
            for w in ["Bin", "blue,", "at", "F", "two", "now."] {
                black_box(dict.pronounce(black_box(w)));
            }
        })
    });
    let model = toy_model();
    let options = TimingOptions::default();
    c.bench_function("synthesize_timing GRID sentence", |b| {
        b.iter(|| {
            synthesize_timing(black_box("Bin blue at F two now."), &dict, &model, 1.0, &options).unwrap()
        })
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
