//! The zero-phase Butterworth low-pass: frequency response, zero lag, edges, parameters.

use std::f64::consts::PI;

use triseme_animation::{AnimationError, DEFAULT_CUTOFF_HZ, LowPass};
use triseme_core::Matrix;

fn sine(freq: f64, fps: f64, n: usize, phase: f64) -> Vec<f64> {
    (0..n).map(|i| (2.0 * PI * freq * (i as f64 + 0.5) / fps + phase).sin()).collect()
}

/// Least-squares amplitude and phase of a `freq` sinusoid in `x[range]`.
fn fit_sine(x: &[f64], freq: f64, fps: f64, range: std::ops::Range<usize>) -> (f64, f64) {
    let (mut ss, mut sc, mut cc, mut ys, mut yc) = (0.0, 0.0, 0.0, 0.0, 0.0);
    for i in range {
        let w = 2.0 * PI * freq * (i as f64 + 0.5) / fps;
        let (s, c) = w.sin_cos();
        ss += s * s;
        sc += s * c;
        cc += c * c;
        ys += x[i] * s;
        yc += x[i] * c;
    }
    let det = ss * cc - sc * sc;
    let a = (ys * cc - yc * sc) / det; // coefficient of sin
    let b = (yc * ss - ys * sc) / det; // coefficient of cos
    ((a * a + b * b).sqrt(), b.atan2(a))
}

#[test]
fn measured_gain_matches_the_butterworth_response() {
    let f = LowPass::default();
    for fps in [25.0, 60.0, 100.0] {
        let n = (20.0 * fps) as usize;
        for freq in [1.0, 3.0, 5.0, 7.0, 8.0, 9.0, 10.0, 11.0, 12.0] {
            if freq >= 0.5 * fps {
                continue;
            }
            let mut x = sine(freq, fps, n, 0.3);
            f.filter_track(&mut x, fps).unwrap();
            let (amp, phase) = fit_sine(&x, freq, fps, n / 4..3 * n / 4);
            let want = f.response(freq, fps);
            assert!((amp - want).abs() < 0.01, "{fps} fps, {freq} Hz: gain {amp}, Butterworth {want}");
            if want > 0.1 {
                assert!(
                    (phase - 0.3).abs() < 1e-3,
                    "{fps} fps, {freq} Hz: phase {phase}, expected 0.3 (no lag)"
                );
            }
        }
    }
}

#[test]
fn a_sine_below_the_cutoff_passes_and_one_well_above_is_removed() {
    let f = LowPass::default();
    assert_eq!(f.cutoff_hz, DEFAULT_CUTOFF_HZ);
    let fps = 100.0;
    let n = 2000;
    let mut low = sine(3.0, fps, n, 0.0);
    let original = low.clone();
    f.filter_track(&mut low, fps).unwrap();
    let diff: Vec<f64> = low.iter().zip(&original).map(|(a, b)| (a - b).abs()).collect();
    let interior = diff[100..n - 100].iter().fold(0.0f64, |m, &v| m.max(v));
    let edges = diff.iter().fold(0.0f64, |m, &v| m.max(v));
    assert!(interior < 2e-4, "a 3 Hz sine changed by {interior} in the interior");
    // At the ends the reflection bends the sine's curvature; still well under 1%.
    assert!(edges < 5e-3, "a 3 Hz sine changed by {edges} at the ends");
    let mut high = sine(30.0, fps, n, 0.0);
    f.filter_track(&mut high, fps).unwrap();
    let peak = high[n / 4..3 * n / 4].iter().fold(0.0f64, |m, v| m.max(v.abs()));
    assert!(peak < 0.005, "a 30 Hz sine keeps amplitude {peak}");
    // At the corpus rate: 3 Hz passes, 11.5 Hz (near Nyquist) is removed.
    let fps = 25.0;
    let mut low = sine(3.0, fps, 500, 0.0);
    let original = low.clone();
    f.filter_track(&mut low, fps).unwrap();
    let err = low.iter().zip(&original).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
    assert!(err < 5e-3, "25 fps: a 3 Hz sine changed by {err}");
    let mut high = sine(11.5, fps, 500, 0.0);
    f.filter_track(&mut high, fps).unwrap();
    let peak = high[100..400].iter().fold(0.0f64, |m, v| m.max(v.abs()));
    assert!(peak < 0.01, "25 fps: an 11.5 Hz sine keeps amplitude {peak}");
}

#[test]
fn zero_phase_keeps_a_bump_where_it_is() {
    // A Gaussian lip closure at 2.0 s with 30 Hz jitter on top: the filtered peak is not late.
    let fps = 100.0;
    let x: Vec<f64> = (0..400)
        .map(|i| {
            let t = (i as f64 + 0.5) / fps;
            (-((t - 2.005) / 0.08).powi(2)).exp() + 0.1 * (2.0 * PI * 30.0 * t).sin()
        })
        .collect();
    let mut y = x.clone();
    LowPass::default().filter_track(&mut y, fps).unwrap();
    let argmax =
        |v: &[f64]| v.iter().enumerate().fold((0, f64::MIN), |b, (i, &x)| if x > b.1 { (i, x) } else { b }).0;
    assert_eq!(argmax(&y), 200, "peak moved");
    // Symmetric about the peak (a causal filter would skew it).
    for k in 1..30 {
        assert!(
            (y[200 - k] - y[200 + k]).abs() < 0.02,
            "asymmetry at ±{k}: {} vs {}",
            y[200 - k],
            y[200 + k]
        );
    }
    // Cross-correlation of input and output peaks at lag 0.
    let xc = |lag: isize| -> f64 { (50..350).map(|i| x[i] * y[(i as isize + lag) as usize]).sum() };
    let best = (-5..=5).max_by(|&a, &b| xc(a).total_cmp(&xc(b))).unwrap();
    assert_eq!(best, 0);
}

#[test]
fn constants_and_ramps_pass_without_drooping_at_the_ends() {
    let f = LowPass::default();
    for fps in [25.0, 100.0] {
        let mut c = vec![5.0; 80];
        f.filter_track(&mut c, fps).unwrap();
        assert!(c.iter().all(|v| (v - 5.0).abs() < 1e-12), "{fps} fps: a constant changed");
        let ramp: Vec<f64> = (0..80).map(|i| 5.0 + 0.03 * i as f64).collect();
        let mut r = ramp.clone();
        f.filter_track(&mut r, fps).unwrap();
        let err = r.iter().zip(&ramp).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
        // A droop towards zero at the ends would be of order 5.
        assert!(err < 1e-12, "{fps} fps: a ramp changed by up to {err}");
        // A parabola is no line: the filter shifts it by about its curvature times the
        // filter's second moment (~1e-3 at 100 fps), the same at the ends as inside: no droop.
        let parabola: Vec<f64> = (0..80).map(|i| 5.0 + 1e-3 * ((i as f64) - 40.0).powi(2)).collect();
        let mut p = parabola.clone();
        f.filter_track(&mut p, fps).unwrap();
        let err = p.iter().zip(&parabola).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
        assert!(err < 5e-3, "{fps} fps: a parabola changed by up to {err}");
    }
}

#[test]
fn low_frame_rates_cap_the_cutoff_below_nyquist() {
    let f = LowPass::default();
    assert_eq!(f.effective_cutoff(25.0), 10.0);
    assert_eq!(f.effective_cutoff(20.0), 9.0);
    assert!((f.effective_cutoff(12.0) - 5.4).abs() < 1e-12);
    assert_eq!(f.response(6.0, 12.0), 0.0, "Nyquist");
    let mut x = sine(1.0, 12.0, 60, 0.0);
    f.filter_track(&mut x, 12.0).unwrap();
    assert!(x.iter().all(|v| v.is_finite() && v.abs() < 1.01));
    assert!((f.response(5.4, 12.0) - 0.5).abs() < 1e-12, "−6 dB at the effective cut-off");
}

#[test]
fn short_tracks_are_fine() {
    let f = LowPass::default();
    for n in 0..6 {
        let mut x: Vec<f64> = (0..n).map(|i| 1.0 + i as f64).collect();
        f.filter_track(&mut x, 25.0).unwrap();
        for (i, v) in x.iter().enumerate() {
            assert!((v - (1.0 + i as f64)).abs() < 1e-12, "n = {n}: {x:?}");
        }
    }
}

#[test]
fn apply_filters_every_column_like_filter_track() {
    let f = LowPass { cutoff_hz: 6.0, order: 2 };
    let rows = 60;
    let cols: Vec<Vec<f64>> = (0..3).map(|j| sine(2.0 + 4.0 * j as f64, 25.0, rows, j as f64)).collect();
    let mut m =
        Matrix::new(rows, 3, (0..rows).flat_map(|i| cols.iter().map(move |c| c[i])).collect()).unwrap();
    f.apply(&mut m, 25.0).unwrap();
    for (j, c) in cols.iter().enumerate() {
        let mut c = c.clone();
        f.filter_track(&mut c, 25.0).unwrap();
        for (i, v) in c.iter().enumerate() {
            assert_eq!(m.get(i, j), *v, "row {i}, column {j}");
        }
    }
}

#[test]
fn higher_orders_are_steeper() {
    let fps = 100.0;
    let gains: Vec<f64> =
        [2, 4, 6, 8].iter().map(|&order| LowPass { cutoff_hz: 10.0, order }.response(15.0, fps)).collect();
    assert!(gains.windows(2).all(|w| w[1] < w[0]), "{gains:?}");
    for order in [2, 6, 8] {
        let f = LowPass { cutoff_hz: 10.0, order };
        let mut x = sine(15.0, fps, 1000, 0.0);
        f.filter_track(&mut x, fps).unwrap();
        let (amp, _) = fit_sine(&x, 15.0, fps, 250..750);
        assert!((amp - f.response(15.0, fps)).abs() < 0.01, "order {order}: {amp}");
    }
}

#[test]
fn invalid_parameters_and_nan_are_errors() {
    for cutoff in [0.0, -1.0, f64::NAN, f64::INFINITY] {
        let err = LowPass::new(cutoff).unwrap_err();
        assert!(matches!(err, AnimationError::InvalidParameter { name: "cutoff_hz", .. }), "{err}");
    }
    for order in [0, 1, 3, 10] {
        let err = LowPass { cutoff_hz: 10.0, order }.validate().unwrap_err();
        assert!(err.to_string().contains(&format!("order = {order}")), "{err}");
    }
    let f = LowPass::default();
    assert!(f.filter_track(&mut [1.0, 2.0], 0.0).is_err());
    let mut m = Matrix::new(3, 2, vec![0.0, 1.0, 2.0, f64::NAN, 4.0, 5.0]).unwrap();
    let err = f.apply(&mut m, 25.0).unwrap_err();
    assert_eq!(err.to_string(), "low-pass input: frame 1, column 1 is NaN, expected a finite number");
}

/// Fuzzing `synth` found this: a valid but absurd cut-off (6.07e-39 Hz, from the crash input
/// `fuzz/artifacts/synth/oom-67a3…`) asked for `usize::MAX` samples of reflection padding and
/// the process ran out of memory. The padding is now capped at `MAX_PAD_SAMPLES` per end.
#[test]
fn an_absurdly_low_cutoff_is_bounded_and_finite() {
    for cutoff_hz in [6.071728731574685e-39, f64::MIN_POSITIVE, 1e-9] {
        let f = LowPass::new(cutoff_hz).unwrap();
        let mut ramp: Vec<f64> = (0..25).map(|i| 0.5 - 0.1 * i as f64).collect();
        f.filter_track(&mut ramp, 25.0).unwrap();
        for (i, v) in ramp.iter().enumerate() {
            assert!(
                (v - (0.5 - 0.1 * i as f64)).abs() < 1e-9,
                "cut-off {cutoff_hz}: a ramp passes: {ramp:?}"
            );
        }
        let input = sine(3.0, 25.0, 25, 0.3);
        let mut m = Matrix::new(25, 1, input.clone()).unwrap();
        f.apply(&mut m, 25.0).unwrap();
        let peak = input.iter().fold(0.0f64, |a, v| a.max(v.abs()));
        assert!(m.as_slice().iter().all(|v| v.is_finite() && v.abs() <= 4.0 * peak), "{:?}", m.as_slice());
    }
    assert_eq!(triseme_animation::MAX_PAD_SAMPLES, 65_536);
}
