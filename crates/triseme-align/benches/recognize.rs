//! CPU cost of PocketSphinx recognition on one GRID utterance (bbal7s, 2.978 s of audio;
//! feature `pocketsphinx`): the offline aligner, recognition without a transcript by either
//! method, and the streaming recogniser fed 10 ms blocks. Divide by 2.978 for the cost per
//! second of audio.
//!
//! `cargo bench -p triseme-align --features pocketsphinx --bench recognize`

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use triseme_align::{
    DEFAULT_DICT, PocketSphinxAligner, PocketSphinxRecognizer, PronunciationMap, Recognizer,
    RecognizerStream, StreamOptions, read_wav,
};

const TRANSCRIPT: &str = "bin blue at l seven soon";

fn dict() -> PronunciationMap {
    let text = std::fs::read_to_string(DEFAULT_DICT).expect("Debian's pocketsphinx-en-us");
    PronunciationMap::from_sphinx_dict(&text, DEFAULT_DICT).unwrap()
}

fn bench_recognize(c: &mut Criterion) {
    let path =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fixtures/grid-s1/audio/bbal7s.wav");
    let clip = read_wav(&path).unwrap();
    let pcm: Vec<i16> = clip
        .samples
        .iter()
        .map(|&s| (f64::from(s) * 32767.0).round().clamp(-32768.0, 32767.0) as i16)
        .collect();
    let dict = dict();
    let mut group = c.benchmark_group("pocketsphinx_grid_utterance_2.978s");
    group.sample_size(10);
    let aligner = PocketSphinxAligner::new(dict.clone()).unwrap();
    group.bench_function("align_with_transcript", |b| {
        b.iter(|| aligner.align_words(black_box(&clip), TRANSCRIPT).unwrap())
    });
    for method in [Recognizer::Phones, Recognizer::Words] {
        // Models loaded once, outside the measurement.
        let r = PocketSphinxRecognizer::new(method, dict.clone()).unwrap();
        group.bench_function(format!("recognize_{method}"), |b| {
            b.iter(|| r.recognize(black_box(&clip)).unwrap())
        });
    }
    let options = StreamOptions::default();
    group.bench_function("stream_transcript_10ms_blocks", |b| {
        b.iter(|| {
            let mut s = RecognizerStream::with_transcript(&dict, TRANSCRIPT, &options).unwrap();
            let mut n = 0;
            for block in pcm.chunks(160) {
                n += s.push(black_box(block)).unwrap().len();
            }
            n + s.finish().unwrap().len()
        })
    });
    group.bench_function("stream_phones_10ms_blocks", |b| {
        b.iter(|| {
            let mut s = RecognizerStream::phones(&options).unwrap();
            let mut n = 0;
            for block in pcm.chunks(160) {
                n += s.push(black_box(block)).unwrap().len();
            }
            n + s.finish().unwrap().len()
        })
    });
    group.finish();
}

criterion_group!(benches, bench_recognize);
criterion_main!(benches);
