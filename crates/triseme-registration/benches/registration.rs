//! Benchmarks on the 42-utterance GRID fixture: fitting the GPA reference, and registering the
//! whole corpus (3,136 valid frames of 468 landmarks).

use criterion::{Criterion, criterion_group, criterion_main};
use triseme_registration::{Registrar, RegistrationConfig};

#[allow(dead_code)]
use triseme_testdata as npy;

fn corpus() -> Vec<(String, triseme_core::LandmarkSeq)> {
    let dir = npy::fixture_dir();
    npy::utterances(&dir).into_iter().map(|u| (u.clone(), npy::load(&dir, &u))).collect()
}

fn benches(c: &mut Criterion) {
    let corpus = corpus();
    let frames: usize = corpus.iter().map(|(_, s)| s.frames()).sum();
    let mut group =
        c.benchmark_group(format!("registration/fixture-{}-utterances-{frames}-frames", corpus.len()));
    group.sample_size(20);
    group.bench_function("gpa_fit", |b| {
        b.iter(|| {
            Registrar::fit_named(RegistrationConfig::default(), corpus.iter().map(|(n, s)| (n.as_str(), s)))
                .unwrap()
        })
    });
    let registrar =
        Registrar::fit_named(RegistrationConfig::default(), corpus.iter().map(|(n, s)| (n.as_str(), s)))
            .unwrap();
    group.bench_function("register_corpus", |b| {
        b.iter(|| {
            for (name, seq) in &corpus {
                std::hint::black_box(registrar.register_named(name, seq).unwrap());
            }
        })
    });
    group.finish();
}

criterion_group!(registration, benches);
criterion_main!(registration);
