//! Planted-structure tests of the sliding-window regressors.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use triseme_window::{Mlp, MlpConfig, Ridge, Sequence, WindowError, WindowModel, WindowSpec};

/// Sequences whose targets are a fixed function of the labels around each frame: a per-label
/// vector at the frame plus half of the next frame's, so a window model can learn it exactly.
fn planted(seed: u64, seqs: usize, frames: usize, labels: u16, dim: usize) -> (Vec<Vec<u16>>, Vec<Vec<f32>>) {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let table: Vec<Vec<f32>> =
        (0..labels).map(|_| (0..dim).map(|_| rng.random_range(-1.0..1.0)).collect()).collect();
    let mut ls = Vec::new();
    let mut ts = Vec::new();
    for _ in 0..seqs {
        // Runs of 2–5 frames per label, as phones are.
        let mut l = Vec::with_capacity(frames);
        while l.len() < frames {
            let v = rng.random_range(0..labels);
            let run = rng.random_range(2..6);
            l.extend(std::iter::repeat_n(v, run));
        }
        l.truncate(frames);
        let mut t = vec![0.0f32; frames * dim];
        for f in 0..frames {
            let next = l[(f + 1).min(frames - 1)];
            for j in 0..dim {
                t[f * dim + j] = table[l[f] as usize][j] + 0.5 * table[next as usize][j];
            }
        }
        ls.push(l);
        ts.push(t);
    }
    (ls, ts)
}

fn seqs<'a>(ls: &'a [Vec<u16>], ts: &'a [Vec<f32>]) -> Vec<Sequence<'a>> {
    ls.iter().zip(ts).map(|(l, t)| Sequence { labels: l, targets: t, valid: None }).collect()
}

fn mse(model: &WindowModel, ls: &[Vec<u16>], ts: &[Vec<f32>]) -> f64 {
    let mut e = 0.0;
    let mut n = 0usize;
    for (l, t) in ls.iter().zip(ts) {
        let p = model.predict(l).unwrap();
        e += p.iter().zip(t).map(|(a, b)| f64::from(a - b).powi(2)).sum::<f64>();
        n += t.len();
    }
    e / n as f64
}

fn variance(ts: &[Vec<f32>]) -> f64 {
    let all: Vec<f64> = ts.iter().flatten().map(|&v| f64::from(v)).collect();
    let m = all.iter().sum::<f64>() / all.len() as f64;
    all.iter().map(|v| (v - m).powi(2)).sum::<f64>() / all.len() as f64
}

const SPEC: WindowSpec = WindowSpec { labels: 6, input_frames: 5, output_frames: 3, dim: 4 };

#[test]
fn ridge_learns_a_planted_window_function() {
    let (ls, ts) = planted(1, 40, 60, 6, 4);
    let ridge = Ridge::fit(SPEC, &seqs(&ls, &ts), &triseme_window::default_penalties()).unwrap();
    let (tl, tt) = planted(1, 10, 60, 6, 4); // same table (seed), the first 10 sequences
    let model = WindowModel::Ridge(ridge.clone());
    let err = mse(&model, &tl, &tt);
    // The mapping is linear in the one-hot window: held-in error far below the variance.
    assert!(err < 0.02 * variance(&tt), "ridge mse {err} vs variance {}", variance(&tt));
    // The penalty chosen is the leave-one-out minimum of the grid.
    let best = ridge.loo.iter().min_by(|a, b| a.1.total_cmp(&b.1)).unwrap();
    assert_eq!(best.0, ridge.penalty);
}

#[test]
fn mlp_learns_and_is_deterministic() {
    let (ls, ts) = planted(2, 40, 60, 6, 4);
    let config = MlpConfig {
        hidden: 32,
        max_epochs: 40,
        batch: 64,
        learning_rate: 3e-3,
        alpha: 1e-4,
        ..MlpConfig::default()
    };
    let a = Mlp::fit(SPEC, &seqs(&ls, &ts), &config).unwrap();
    let b = Mlp::fit(SPEC, &seqs(&ls, &ts), &config).unwrap();
    assert_eq!(a, b, "same data and seed give the same weights");
    let c = Mlp::fit(SPEC, &seqs(&ls, &ts), &MlpConfig { seed: 7, ..config }).unwrap();
    assert_ne!(a.w1, c.w1, "another seed gives other weights");
    let err = mse(&WindowModel::Mlp(a), &ls, &ts);
    assert!(err < 0.1 * variance(&ts), "mlp mse {err} vs variance {}", variance(&ts));
}

#[test]
fn ensemble_is_the_mean_of_its_members() {
    let (ls, ts) = planted(3, 20, 40, 6, 4);
    let s = seqs(&ls, &ts);
    let r = WindowModel::Ridge(Ridge::fit(SPEC, &s, &[1.0]).unwrap());
    let q = WindowModel::Ridge(Ridge::fit(SPEC, &s, &[100.0]).unwrap());
    let e = WindowModel::Ensemble(vec![r.clone(), q.clone()]);
    let (pr, pq, pe) = (r.predict(&ls[0]).unwrap(), q.predict(&ls[0]).unwrap(), e.predict(&ls[0]).unwrap());
    for ((a, b), m) in pr.iter().zip(&pq).zip(&pe) {
        assert!((0.5 * (a + b) - m).abs() < 1e-6);
    }
    assert!(matches!(WindowModel::Ensemble(vec![]).predict(&ls[0]), Err(WindowError::Corrupt { .. })));
    // Members of different input windows: each reads its own window, and the ensemble's spec is
    // the widest member's (what a caller must supply around a frame).
    let wide_spec = WindowSpec { input_frames: SPEC.input_frames + 4, ..SPEC };
    let w = WindowModel::Ridge(Ridge::fit(wide_spec, &s, &[1.0]).unwrap());
    let mixed = WindowModel::Ensemble(vec![r.clone(), w.clone()]);
    assert_eq!(mixed.spec().input_frames, wide_spec.input_frames);
    assert_eq!(WindowModel::Ensemble(vec![w.clone(), r.clone()]).spec().input_frames, wide_spec.input_frames);
    // Narrowed to a window: the members within it, else the narrowest; the whole model: None.
    let wide2 = WindowModel::Ridge(Ridge::fit(wide_spec, &s, &[100.0]).unwrap());
    let three = WindowModel::Ensemble(vec![w.clone(), r.clone(), wide2.clone()]);
    assert_eq!(three.narrowed(SPEC.input_frames), Some(WindowModel::Ensemble(vec![r.clone()])));
    assert_eq!(three.narrowed(1), Some(WindowModel::Ensemble(vec![r.clone()])));
    assert_eq!(three.narrowed(wide_spec.input_frames), None);
    assert_eq!(r.narrowed(1), None);
    let (pw, pm) = (w.predict(&ls[0]).unwrap(), mixed.predict(&ls[0]).unwrap());
    for ((a, b), m) in pr.iter().zip(&pw).zip(&pm) {
        assert!((0.5 * (a + b) - m).abs() < 1e-6);
    }
}

#[test]
fn bad_input_is_an_error() {
    let (ls, ts) = planted(4, 3, 30, 6, 4);
    let s = seqs(&ls, &ts);
    let even = WindowSpec { input_frames: 4, ..SPEC };
    assert!(matches!(
        Ridge::fit(even, &s, &[1.0]),
        Err(WindowError::BadWindow { name: "input_frames", value: 4 })
    ));
    let short = [Sequence { labels: &ls[0][..10], targets: &ts[0], valid: None }];
    assert!(matches!(Ridge::fit(SPEC, &short, &[1.0]), Err(WindowError::Shape { index: 0, .. })));
    let mut nan = ts[0].clone();
    nan[13] = f32::NAN;
    let bad = [Sequence { labels: &ls[0], targets: &nan, valid: None }];
    assert!(matches!(Ridge::fit(SPEC, &bad, &[1.0]), Err(WindowError::NonFinite { index: 0, frame: 3, .. })));
    let tiny = [Sequence { labels: &ls[0][..3], targets: &ts[0][..12], valid: None }];
    assert!(matches!(Mlp::fit(SPEC, &tiny, &MlpConfig::default()), Err(WindowError::TooFewPairs { .. })));
    assert!(matches!(Ridge::fit(SPEC, &s, &[-1.0]), Err(WindowError::Parameter { .. })));
    // Invalid frames are never an output: with every frame invalid there is no pair.
    let invalid = vec![false; ls[0].len()];
    let none = [Sequence { labels: &ls[0], targets: &ts[0], valid: Some(&invalid) }];
    assert!(matches!(Ridge::fit(SPEC, &none, &[1.0]), Err(WindowError::TooFewPairs { pairs: 0, .. })));
    // Labels beyond the inventory fire no input unit (no panic).
    let r = Ridge::fit(SPEC, &s, &[1.0]).unwrap();
    assert_eq!(r.predict(&[99, 99, 0]).unwrap().len(), 3 * 4);
}

#[test]
fn mlp_weights_do_not_depend_on_the_thread_count() {
    let (ls, ts) = planted(5, 30, 60, 6, 4);
    // Wide enough that faer splits the products between threads.
    let config = MlpConfig { hidden: 256, max_epochs: 3, batch: 128, ..MlpConfig::default() };
    let fit = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        pool.install(|| Mlp::fit(SPEC, &seqs(&ls, &ts), &config).unwrap())
    };
    let (one, two, four) = (fit(1), fit(2), fit(4));
    assert_eq!(one, two);
    assert_eq!(one, four);
}

#[test]
fn a_decaying_step_trains_other_weights_and_an_out_of_range_decay_is_refused() {
    let (ls, ts) = planted(3, 20, 40, 6, 4);
    let config = MlpConfig { hidden: 16, max_epochs: 3, batch: 32, ..MlpConfig::default() };
    let constant = Mlp::fit(SPEC, &seqs(&ls, &ts), &config).unwrap();
    let decayed = Mlp::fit(SPEC, &seqs(&ls, &ts), &MlpConfig { decay: 0.5, ..config }).unwrap();
    assert_ne!(constant.w1, decayed.w1, "a halved step after each epoch changes the weights");
    for decay in [0.0, 1.5, f64::NAN] {
        let e = Mlp::fit(SPEC, &seqs(&ls, &ts), &MlpConfig { decay, ..config }).unwrap_err();
        assert!(matches!(e, WindowError::Parameter { name: "decay", .. }), "{e:?}");
    }
}
