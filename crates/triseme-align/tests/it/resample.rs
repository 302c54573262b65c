//! The resampler: tones keep their frequency and amplitude, nothing aliases, and the output is
//! deterministic with the documented length.

use proptest::prelude::*;
use triseme_align::{output_len, resample};

use crate::support::{fit_tone, rms, tone};

fn to_f32(v: &[f64]) -> Vec<f32> {
    v.iter().map(|&x| x as f32).collect()
}

#[test]
fn one_khz_stays_one_khz_with_its_amplitude() {
    for from in [8_000, 11_025, 22_050, 32_000, 44_100, 44_117, 48_000, 96_000] {
        let input = to_f32(&tone(1000.0, 0.8, from, 1.0));
        let out = resample(&input, from, 16_000);
        // 44 117 Hz shares no factor with 16 kHz: the per-tap path, not the filter bank.
        assert_eq!(out.len(), 16_000);
        let (amp, residual) = fit_tone(&out, 16_000, 1000.0, 300);
        assert!((amp / 0.8 - 1.0).abs() < 0.01, "{from} Hz: amplitude {amp}");
        assert!(residual < 1e-4, "{from} Hz: residual {residual}");
    }
}

#[test]
fn pass_band_reaches_7_khz() {
    // Within 0.1% at 7 kHz, 16 kHz output (the cut-off's -6 dB point is 7.62 kHz).
    for from in [44_100, 48_000] {
        let out = resample(&to_f32(&tone(7000.0, 0.5, from, 0.5)), from, 16_000);
        let (amp, _) = fit_tone(&out, 16_000, 7000.0, 300);
        assert!((amp / 0.5 - 1.0).abs() < 1e-3, "{from} Hz: amplitude at 7 kHz {amp}");
    }
}

#[test]
fn nothing_above_8_khz_aliases() {
    // 9 kHz and 15 kHz would fold to 7 kHz and 1 kHz; they must be gone (below -80 dB).
    for f in [8_300.0, 9_000.0, 15_000.0] {
        let out = resample(&to_f32(&tone(f, 0.5, 48_000, 0.5)), 48_000, 16_000);
        let level = 20.0 * (rms(&out, 300) / (0.5 / 2f64.sqrt())).log10();
        assert!(level < -80.0, "{f} Hz leaks at {level:.1} dB");
    }
}

#[test]
fn upsampling_adds_no_images() {
    // 8 kHz → 16 kHz: a 3 kHz tone must not get an image at 5 kHz.
    let out = resample(&to_f32(&tone(3000.0, 0.5, 8_000, 0.5)), 8_000, 16_000);
    let (amp, residual) = fit_tone(&out, 16_000, 3000.0, 300);
    assert!((amp / 0.5 - 1.0).abs() < 1e-3, "{amp}");
    assert!(residual < 1e-4, "image or distortion: residual {residual}");
}

#[test]
fn equal_rates_copy() {
    let x = vec![0.1f32, -0.2, 0.3];
    assert_eq!(resample(&x, 16_000, 16_000), x);
}

proptest! {
    #[test]
    fn length_and_determinism(len in 0usize..400, from in 1_000u32..100_000, to in 1_000u32..100_000, seed in any::<u64>()) {
        use rand::{Rng, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
        let x: Vec<f32> = (0..len).map(|_| rng.random_range(-1.0f32..1.0)).collect();
        let a = resample(&x, from, to);
        prop_assert_eq!(a.len(), output_len(len, from, to));
        prop_assert_eq!(a.len(), (len as u128 * to as u128).div_ceil(from as u128) as usize);
        let b = resample(&x, from, to);
        prop_assert_eq!(a.iter().map(|v| v.to_bits()).collect::<Vec<_>>(), b.iter().map(|v| v.to_bits()).collect::<Vec<_>>());
        // Bounded input stays bounded (the kernel's gain is at most ~1.1 including Gibbs overshoot).
        prop_assert!(a.iter().all(|v| v.is_finite() && v.abs() < 2.0));
    }

    #[test]
    fn constant_signal_keeps_its_level(level in -1.0f32..1.0, from in 4_000u32..96_000) {
        let x = vec![level; from as usize / 4];
        let y = resample(&x, from, 16_000);
        // Away from the zero-padded ends (64 zero crossings of the kernel).
        let edge = 1 + (64.0 * 16_000.0 / f64::from(from.min(16_000)) * 1.1) as usize;
        for &v in &y[edge..y.len() - edge] {
            prop_assert!((v - level).abs() < 1e-4, "{} vs {}", v, level);
        }
    }
}
