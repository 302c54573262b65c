//! Property tests (seeded, no persistence): identity resynthesis, convexity of the blend,
//! linearity and constant-preservation of the filter, ramp bounds.

use proptest::prelude::*;
use proptest::test_runner::{Config, RngAlgorithm, TestRng, TestRunner};
use triseme_animation::{Composition, LowPass, PhoneChoice, Timeline, Track, TriphoneSource, ramp};
use triseme_core::{Matrix, Phoneme};

use crate::support::{alignment, max_abs_diff, own_choices, random_track, reference_sample};

fn runner(cases: u32) -> TestRunner {
    let config = Config { cases, failure_persistence: None, ..Config::default() };
    TestRunner::new_with_rng(config, TestRng::from_seed(RngAlgorithm::ChaCha, &[7; 32]))
}

fn durations() -> impl Strategy<Value = Vec<f64>> {
    // Phones from 30 ms (the aligner's minimum) to 2 s (long silences), 1 to 12 of them.
    prop::collection::vec(prop_oneof![Just(0.03), 0.03f64..0.3, 0.3f64..2.0], 1..12)
}

#[test]
fn own_triphones_resynthesise_the_track_at_any_rate() {
    runner(64)
        .run(
            &(durations(), 0u64..1000, prop_oneof![Just(25.0), Just(30.0), Just(60.0), 5.0f64..120.0]),
            |(d, seed, fps)| {
                let phones: Vec<(Phoneme, f64)> = d.iter().map(|&d| (Phoneme::AA, d)).collect();
                let a = alignment(0.0, &phones);
                let frames = (a.end() * 25.0).ceil() as usize;
                let track = random_track(seed, frames, 3);
                let c = Composition::new(&a, own_choices(&a, Track::new(&track, 25.0)), 3).unwrap();
                let tl = Timeline::for_alignment(&a, fps).unwrap();
                let out = c.render(&tl).unwrap();
                for n in 0..tl.frames() {
                    let want = reference_sample(&track, 25.0, tl.time(n));
                    prop_assert!(max_abs_diff(out.row(n), &want) < 1e-9, "frame {}", n);
                }
                Ok(())
            },
        )
        .unwrap();
}

#[test]
fn any_composition_stays_within_the_range_of_its_sources() {
    // Every output value is a convex combination of recorded values (and 0 for neutral phones).
    let choice = (0usize..3, 0.0f64..1.0, 0.0f64..1.0, 0.0f64..1.0, prop::bool::weighted(0.15));
    runner(64)
        .run(&(durations(), prop::collection::vec(choice, 12), 0u64..1000), |(d, picks, seed)| {
            let phones: Vec<(Phoneme, f64)> = d.iter().map(|&d| (Phoneme::B, d)).collect();
            let a = alignment(0.0, &phones);
            let tracks: Vec<Matrix> = (0..3).map(|k| random_track(seed + k, 30, 2)).collect();
            let mut lo = [0.0f64, 0.0];
            let mut hi = [0.0f64, 0.0];
            for t in &tracks {
                for row in t.iter_rows() {
                    for j in 0..2 {
                        lo[j] = lo[j].min(row[j]);
                        hi[j] = hi[j].max(row[j]);
                    }
                }
            }
            let choices: Vec<PhoneChoice<'_>> = picks[..d.len()]
                .iter()
                .map(|&(k, x, y, z, neutral)| {
                    if neutral {
                        return PhoneChoice::Neutral;
                    }
                    let mut times = [x * 1.2, y * 1.2, z * 1.2];
                    times.sort_by(f64::total_cmp);
                    PhoneChoice::Recorded(TriphoneSource {
                        track: Track::new(&tracks[k], 25.0),
                        prev_start: times[0],
                        centre_start: times[1],
                        centre_end: times[2],
                    })
                })
                .collect();
            let c = Composition::new(&a, choices, 2).unwrap();
            let out = c.render(&Timeline::for_alignment(&a, 60.0).unwrap()).unwrap();
            for row in out.iter_rows() {
                for j in 0..2 {
                    prop_assert!(row[j] >= lo[j] - 1e-9 && row[j] <= hi[j] + 1e-9);
                }
            }
            Ok(())
        })
        .unwrap();
}

#[test]
fn the_filter_is_linear_and_keeps_constants() {
    runner(48)
        .run(
            &(prop::collection::vec(-5.0f64..5.0, 2..200), -3.0f64..3.0, -10.0f64..10.0, 12.0f64..200.0),
            |(x, k, c, fps)| {
                let f = LowPass::default();
                let mut fx = x.clone();
                f.filter_track(&mut fx, fps).unwrap();
                // filter(k·x + c) = k·filter(x) + c, since a constant passes unchanged.
                let mut y: Vec<f64> = x.iter().map(|v| k * v + c).collect();
                f.filter_track(&mut y, fps).unwrap();
                for (yi, fxi) in y.iter().zip(&fx) {
                    prop_assert!((yi - (k * fxi + c)).abs() < 1e-9 * (1.0 + c.abs() + k.abs() * 5.0));
                }
                Ok(())
            },
        )
        .unwrap();
}

#[test]
fn ramp_weights_lie_in_zero_one() {
    runner(256)
        .run(&(-1.0f64..5.0, 0.0f64..2.0, 0.001f64..3.0, 0.0f64..1.0), |(t, s, len, r)| {
            let w = ramp(t, s, s + len, r);
            prop_assert!((0.0..=1.0).contains(&w));
            if t <= s || t >= s + len {
                prop_assert_eq!(w, 0.0);
            }
            if (t - (s + 0.5 * len)).abs() < 1e-12 {
                prop_assert!((w - 1.0).abs() < 1e-9);
            }
            Ok(())
        })
        .unwrap();
}
