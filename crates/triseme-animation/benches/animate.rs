//! The animation stage on a GRID-sized utterance: 3 s, 30 phones, 50 coefficients at 25 fps,
//! a 211-point region in a 468-point face. `cargo bench -p triseme-animation --bench animate`.

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use triseme_animation::{
    AnimationParams, Composition, FaceLayout, LowPass, PhoneChoice, Timeline, Track, TriphoneSource, animate,
};
use triseme_core::{Alignment, LinearBasis, Matrix, PhoneSegment, Phoneme};

const K: usize = 50;
const FACE: usize = 468;
const REGION: usize = 211;

struct DenseBasis {
    mean: Vec<f64>,
    /// `K` rows of `3·REGION`.
    axes: Vec<f64>,
}

impl LinearBasis for DenseBasis {
    type Error = std::convert::Infallible;

    fn project(&self, x: &[f64]) -> Result<Vec<f64>, Self::Error> {
        let d = self.mean.len();
        Ok((0..K).map(|j| (0..d).map(|i| self.axes[j * d + i] * (x[i] - self.mean[i])).sum()).collect())
    }

    fn reconstruct(&self, c: &[f64]) -> Result<Vec<f64>, Self::Error> {
        let d = self.mean.len();
        let mut out = self.mean.clone();
        for (j, &cj) in c.iter().enumerate() {
            for (o, a) in out.iter_mut().zip(&self.axes[j * d..(j + 1) * d]) {
                *o += cj * a;
            }
        }
        Ok(out)
    }
}

fn bench(c: &mut Criterion) {
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    // 30 phones over 3 s, 30 ms to 250 ms, silence at both ends.
    let mut durations: Vec<f64> = (0..28).map(|_| rng.random_range(0.03..0.12)).collect();
    let speech: f64 = durations.iter().sum();
    durations.insert(0, 0.5 * (3.0 - speech));
    durations.push(0.5 * (3.0 - speech));
    let mut t = 0.0;
    let segments: Vec<PhoneSegment> = durations
        .iter()
        .map(|&d| {
            let s = PhoneSegment { phoneme: Phoneme::AA, start: t, end: t + d };
            t += d;
            s
        })
        .collect();
    let alignment = Alignment::new(segments).unwrap();
    // 30 different source utterances of 75 frames.
    let tracks: Vec<Matrix> = (0..30)
        .map(|_| Matrix::new(75, K, (0..75 * K).map(|_| rng.random_range(-1.0..1.0)).collect()).unwrap())
        .collect();
    let choices: Vec<PhoneChoice<'_>> = tracks
        .iter()
        .map(|track| {
            let a = rng.random_range(0.2..1.0);
            let b = a + rng.random_range(0.03..0.3);
            let e = b + rng.random_range(0.03..0.3);
            PhoneChoice::Recorded(TriphoneSource {
                track: Track::new(track, 25.0),
                prev_start: a,
                centre_start: b,
                centre_end: e,
            })
        })
        .collect();
    let mean_face: Vec<f32> = (0..3 * FACE).map(|_| rng.random_range(0.0..1.0)).collect();
    let region: Vec<usize> = (0..REGION).map(|i| i * 2).collect();
    let basis = DenseBasis {
        mean: region.iter().flat_map(|&p| mean_face[3 * p..3 * p + 3].iter().map(|&v| v as f64)).collect(),
        axes: (0..K * 3 * REGION).map(|_| rng.random_range(-0.01..0.01)).collect(),
    };
    let face = FaceLayout { mean_face: &mean_face, region: &region };
    let params = AnimationParams::default();
    let composition = Composition::new(&alignment, choices.clone(), K).unwrap();
    let timeline = Timeline::for_alignment(&alignment, 25.0).unwrap();

    c.bench_function("compose 3 s, 30 phones, k = 50, 25 fps", |b| {
        b.iter(|| {
            Composition::new(&alignment, black_box(choices.clone()), K).unwrap().render(&timeline).unwrap()
        })
    });
    let rendered = composition.render(&timeline).unwrap();
    c.bench_function("low-pass 75 × 50", |b| {
        b.iter(|| {
            let mut m = rendered.clone();
            LowPass::default().apply(black_box(&mut m), 25.0).unwrap();
            m
        })
    });
    c.bench_function("animate 3 s (compose, filter, reconstruct 211 of 468 points)", |b| {
        b.iter(|| animate(black_box(&composition), &basis, &face, &params, &[], &[]).unwrap())
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
