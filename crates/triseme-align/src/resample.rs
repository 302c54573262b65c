//! Band-limited sample-rate conversion: a Kaiser-windowed sinc evaluated at every output
//! sample's exact input position.
//!
//! The kernel is `K(u) = sinc(u) · kaiser(u / ZERO_CROSSINGS)` in units of the low-pass's zero
//! crossings, tabulated once at [`TABLE_RESOLUTION`] points per zero crossing and read with
//! linear interpolation (relative error below 1e-7). With [`ZERO_CROSSINGS`] = 64 on each side
//! and β = 10.06 (about 100 dB stop-band attenuation), the transition band is 10% of the cut-off
//! wide; the cut-off is placed so that the stop band begins at the lower of the two Nyquist
//! frequencies. At 16 kHz output the pass band is flat (ripple < 1e-4) up to about 7.2 kHz and
//! everything above 8 kHz is attenuated by at least 90 dB, so nothing aliases.
//!
//! Output sample `n` sits at input position `n · from / to`, computed with integers, so the
//! result is the same on every machine. Samples outside the input are zero.

use std::sync::OnceLock;

/// Zero crossings of the windowed sinc on each side of its centre.
pub const ZERO_CROSSINGS: usize = 64;
/// Table points per zero crossing.
pub const TABLE_RESOLUTION: usize = 4096;
/// Kaiser window β (≈ 100 dB stop-band attenuation: `0.1102 · (100 − 8.7)`).
const KAISER_BETA: f64 = 10.06;
/// Half the transition band as a fraction of the cut-off (Kaiser's estimate for the length and
/// attenuation above: `(A − 7.95) / (14.36 · 2 · ZERO_CROSSINGS)` ≈ 0.05).
const HALF_TRANSITION: f64 = 0.05;

fn bessel_i0(x: f64) -> f64 {
    // Power series; converges quickly for the arguments used here (x ≤ 11).
    let mut sum = 1.0;
    let mut term = 1.0;
    let q = x * x / 4.0;
    for k in 1..200 {
        term *= q / ((k * k) as f64);
        sum += term;
        if term < sum * 1e-17 {
            break;
        }
    }
    sum
}

fn kernel_table() -> &'static [f64] {
    static TABLE: OnceLock<Vec<f64>> = OnceLock::new();
    TABLE.get_or_init(|| {
        let n = ZERO_CROSSINGS * TABLE_RESOLUTION;
        let i0_beta = bessel_i0(KAISER_BETA);
        // Two extra zero entries so interpolation at the very end reads in bounds.
        let mut table = vec![0.0; n + 2];
        for (i, t) in table.iter_mut().enumerate().take(n + 1) {
            let u = i as f64 / TABLE_RESOLUTION as f64;
            let v = u / ZERO_CROSSINGS as f64;
            let window = bessel_i0(KAISER_BETA * (1.0 - v * v).max(0.0).sqrt()) / i0_beta;
            let sinc =
                if i == 0 { 1.0 } else { (std::f64::consts::PI * u).sin() / (std::f64::consts::PI * u) };
            *t = sinc * window;
        }
        table
    })
}

fn kernel(table: &[f64], u: f64) -> f64 {
    let pos = u.abs() * TABLE_RESOLUTION as f64;
    let i = pos as usize;
    if i >= ZERO_CROSSINGS * TABLE_RESOLUTION {
        return 0.0;
    }
    let frac = pos - i as f64;
    table[i] + frac * (table[i + 1] - table[i])
}

/// The cut-off (in Hz) used between two rates: the stop band starts at the lower Nyquist
/// frequency.
pub fn cutoff_hz(from: u32, to: u32) -> f64 {
    f64::from(from.min(to)) / 2.0 / (1.0 + HALF_TRANSITION)
}

/// Number of output samples for `len` input samples: every output instant `n / to` that lies
/// before the input's end `len / from`.
pub fn output_len(len: usize, from: u32, to: u32) -> usize {
    let num = len as u128 * u128::from(to);
    num.div_ceil(u128::from(from)) as usize
}

/// Resamples `samples` from `from` Hz to `to` Hz with the band-limited kernel described in
/// the module docs. Equal rates return a copy.
///
/// # Panics
/// If either rate is 0 (the WAV reader and [`crate::prepare_clip`] reject that first).
pub fn resample(samples: &[f32], from: u32, to: u32) -> Vec<f32> {
    assert!(from > 0 && to > 0, "sample rates must be positive (from {from}, to {to})");
    if from == to {
        return samples.to_vec();
    }
    let table = kernel_table();
    let fc = cutoff_hz(from, to);
    // Zero-crossing units per input sample, and the kernel's half-width in input samples.
    let scale = 2.0 * fc / f64::from(from);
    let half_width = ZERO_CROSSINGS as f64 / scale;
    let n_out = output_len(samples.len(), from, to);
    let (from64, to64) = (u64::from(from), u64::from(to));
    let mut out = Vec::with_capacity(n_out);
    for n in 0..n_out as u64 {
        // Exact input position n·from/to as integer part + fraction.
        let num = n * from64;
        let base = (num / to64) as i64;
        let frac = (num % to64) as f64 / to64 as f64;
        let x = base as f64 + frac;
        let lo = ((x - half_width).ceil() as i64).max(0);
        let hi = ((x + half_width).floor() as i64).min(samples.len() as i64 - 1);
        let mut acc = 0.0f64;
        for k in lo..=hi {
            let u = (x - k as f64) * scale;
            acc += f64::from(samples[k as usize]) * kernel(table, u);
        }
        out.push((acc * scale) as f32);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn table_is_a_windowed_sinc() {
        let t = kernel_table();
        assert_eq!(t[0], 1.0);
        // Zero at every integer crossing.
        for z in 1..ZERO_CROSSINGS {
            assert!(t[z * TABLE_RESOLUTION].abs() < 1e-12, "crossing {z}: {}", t[z * TABLE_RESOLUTION]);
        }
        assert!(t[ZERO_CROSSINGS * TABLE_RESOLUTION].abs() < 1e-3);
    }

    #[test]
    fn bessel_matches_reference_values() {
        // I0(1) and I0(10) from Abramowitz & Stegun table 9.8.
        assert!((bessel_i0(1.0) - 1.266_065_877_752_008).abs() < 1e-12);
        assert!((bessel_i0(10.0) / 2_815.716_628_466_254 - 1.0).abs() < 1e-12);
    }

    #[test]
    fn output_length_counts_instants_before_the_end() {
        assert_eq!(output_len(44_100, 44_100, 16_000), 16_000);
        assert_eq!(output_len(1, 44_100, 16_000), 1);
        assert_eq!(output_len(3, 8_000, 16_000), 6);
        assert_eq!(output_len(0, 8_000, 16_000), 0);
    }
}
