//! Shared helpers: alignments, seeded tracks, a stub linear basis, and a minimal reader of
//! the GRID fixtures (float16 NPY + TextGrid phones tier) written here because this crate
//! must not depend on `triseme-formats`.

use std::path::Path;

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use triseme_animation::{PhoneChoice, Track, TriphoneSource};
use triseme_core::{Alignment, LinearBasis, Matrix, PhoneSegment, Phoneme};

/// An alignment from `(phoneme, duration)` pairs starting at `start`.
pub fn alignment(start: f64, phones: &[(Phoneme, f64)]) -> Alignment {
    let mut t = start;
    let segments = phones
        .iter()
        .map(|&(phoneme, d)| {
            let s = PhoneSegment { phoneme, start: t, end: t + d };
            t += d;
            s
        })
        .collect();
    Alignment::new(segments).expect("valid test alignment")
}

/// A seeded random-walk track of `frames × dim` (smooth-ish, like coefficients).
pub fn random_track(seed: u64, frames: usize, dim: usize) -> Matrix {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut data = Vec::with_capacity(frames * dim);
    let mut state = vec![0.0f64; dim];
    for _ in 0..frames {
        for s in state.iter_mut() {
            *s += rng.random_range(-1.0..1.0);
            data.push(*s);
        }
    }
    Matrix::new(frames, dim, data).unwrap()
}

/// The choices that resynthesise `alignment` from its own recording `track`: each phone's
/// triphone is itself, with the same timing (phone 0 has no left context).
pub fn own_choices<'a>(alignment: &Alignment, track: Track<'a>) -> Vec<PhoneChoice<'a>> {
    let segs = alignment.segments();
    (0..segs.len())
        .map(|i| {
            PhoneChoice::Recorded(TriphoneSource {
                track,
                prev_start: if i == 0 { segs[0].start } else { segs[i - 1].start },
                centre_start: segs[i].start,
                centre_end: segs[i].end,
            })
        })
        .collect()
}

/// Piecewise-linear reference interpolation of a track at `t`, written independently of the
/// crate (frame `f` at `(f + 0.5)/fps`, held beyond the end frames).
pub fn reference_sample(track: &Matrix, fps: f64, t: f64) -> Vec<f64> {
    let p = t * fps - 0.5;
    let last = track.rows() - 1;
    if p <= 0.0 {
        return track.row(0).to_vec();
    }
    if p >= last as f64 {
        return track.row(last).to_vec();
    }
    let f = p.floor() as usize;
    let w = p - f as f64;
    track.row(f).iter().zip(track.row(f + 1)).map(|(a, b)| a + w * (b - a)).collect()
}

/// Largest absolute difference between two equally long slices.
pub fn max_abs_diff(a: &[f64], b: &[f64]) -> f64 {
    assert_eq!(a.len(), b.len());
    a.iter().zip(b).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max)
}

/// A linear basis for tests: `reconstruct(c) = mean + Σ c_j · axes_j`, `project` by dot
/// products (the axes are orthonormal in the tests that project).
#[derive(Debug, Clone)]
pub struct StubBasis {
    pub mean: Vec<f64>,
    pub axes: Vec<Vec<f64>>,
}

impl LinearBasis for StubBasis {
    type Error = std::convert::Infallible;

    fn project(&self, x: &[f64]) -> Result<Vec<f64>, Self::Error> {
        Ok(self
            .axes
            .iter()
            .map(|a| a.iter().zip(x).zip(&self.mean).map(|((a, x), m)| a * (x - m)).sum())
            .collect())
    }

    fn reconstruct(&self, coefficients: &[f64]) -> Result<Vec<f64>, Self::Error> {
        let mut out = self.mean.clone();
        for (c, axis) in coefficients.iter().zip(&self.axes) {
            for (o, a) in out.iter_mut().zip(axis) {
                *o += c * a;
            }
        }
        Ok(out)
    }
}

pub use triseme_testdata::{fixture_dir, utterances};

pub use triseme_testdata::require_shared_dir as shared_grid_dir;

/// IEEE half → single precision.
fn f16_to_f32(h: u16) -> f32 {
    let sign = ((h >> 15) as u32) << 31;
    let exp = ((h >> 10) & 0x1f) as u32;
    let frac = (h & 0x3ff) as u32;
    let bits = match exp {
        0 if frac == 0 => sign,
        0 => {
            // Subnormal: normalise.
            let mut e = 127 - 15 + 1;
            let mut f = frac;
            while f & 0x400 == 0 {
                f <<= 1;
                e -= 1;
            }
            sign | (e << 23) | ((f & 0x3ff) << 13)
        }
        0x1f => sign | 0x7f80_0000 | (frac << 13),
        _ => sign | ((exp + 127 - 15) << 23) | (frac << 13),
    };
    f32::from_bits(bits)
}

/// A `(T, P, 3)` little-endian float16 NPY file: `(T, P, values)`.
pub fn read_npy_f16(path: &Path) -> (usize, usize, Vec<f32>) {
    let bytes = std::fs::read(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    assert_eq!(&bytes[..6], b"\x93NUMPY", "{}: not NPY", path.display());
    assert_eq!(bytes[6], 1, "{}: NPY version 1 expected", path.display());
    let hlen = u16::from_le_bytes([bytes[8], bytes[9]]) as usize;
    let header = std::str::from_utf8(&bytes[10..10 + hlen]).unwrap();
    assert!(header.contains("'<f2'") && header.contains("'fortran_order': False"), "{header}");
    let shape = &header[header.find("(").unwrap() + 1..header.find(")").unwrap()];
    let dims: Vec<usize> =
        shape.split(',').filter(|s| !s.trim().is_empty()).map(|s| s.trim().parse().unwrap()).collect();
    assert_eq!(dims.len(), 3, "{header}");
    let data: Vec<f32> =
        bytes[10 + hlen..].chunks_exact(2).map(|c| f16_to_f32(u16::from_le_bytes([c[0], c[1]]))).collect();
    assert_eq!(data.len(), dims[0] * dims[1] * dims[2]);
    (dims[0], dims[1], data)
}

/// The `phones` tier of a Praat long-format TextGrid as an alignment.
pub fn read_phones(path: &Path) -> Alignment {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let tier = &text[text.find("name = \"phones\"").expect("phones tier")..];
    let mut segments = Vec::new();
    let (mut xmin, mut xmax) = (None, None);
    for line in tier.lines().skip(1) {
        let line = line.trim();
        if let Some(v) = line.strip_prefix("xmin = ") {
            xmin = Some(v.trim().parse::<f64>().unwrap());
        } else if let Some(v) = line.strip_prefix("xmax = ") {
            xmax = Some(v.trim().parse::<f64>().unwrap());
        } else if let Some(v) = line.strip_prefix("text = ") {
            let label = v.trim().trim_matches('"');
            segments.push(PhoneSegment {
                phoneme: Phoneme::parse_label(label).unwrap(),
                start: xmin.take().unwrap(),
                end: xmax.take().unwrap(),
            });
        }
    }
    Alignment::new(segments).unwrap()
}

/// The 9 lip points of the data README (corners, upper/lower outer lip, inner-lip midline,
/// lower outer-lip midline).
pub const LIP_POINTS: [usize; 9] = [61, 291, 37, 267, 84, 314, 13, 14, 17];

/// A `T × 27` track of the 9 lip points in pixels (x·360, y·288, z·360), NaN where missing.
pub fn lip_track(points: usize, frames: usize, data: &[f32]) -> Matrix {
    let scale = [360.0, 288.0, 360.0];
    let mut out = Vec::with_capacity(frames * 27);
    for t in 0..frames {
        for &p in &LIP_POINTS {
            for (axis, s) in scale.iter().enumerate() {
                out.push(data[(t * points + p) * 3 + axis] as f64 * s);
            }
        }
    }
    Matrix::new(frames, 27, out).unwrap()
}
