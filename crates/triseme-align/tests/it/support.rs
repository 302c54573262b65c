//! Shared helpers: WAV bytes made with hound, tones, the GRID data and pronunciations.

use std::f64::consts::PI;
use std::io::Cursor;
use std::path::{Path, PathBuf};

use triseme_align::PronunciationMap;
use triseme_core::Phoneme;

/// One channel's samples in `[-1, 1]`.
pub fn tone(freq: f64, amplitude: f64, rate: u32, seconds: f64) -> Vec<f64> {
    let n = (seconds * f64::from(rate)).round() as usize;
    (0..n).map(|i| amplitude * (2.0 * PI * freq * i as f64 / f64::from(rate)).sin()).collect()
}

/// A WAV file's bytes: `channels` interleaved, integer PCM of `bits` or 32-bit float.
pub fn wav_bytes(channels: &[Vec<f64>], rate: u32, bits: u16, float: bool) -> Vec<u8> {
    let spec = hound::WavSpec {
        channels: channels.len() as u16,
        sample_rate: rate,
        bits_per_sample: bits,
        sample_format: if float { hound::SampleFormat::Float } else { hound::SampleFormat::Int },
    };
    let mut cursor = Cursor::new(Vec::new());
    {
        let mut w = hound::WavWriter::new(&mut cursor, spec).unwrap();
        let full = f64::from(1u32 << (bits - 1).min(31));
        for i in 0..channels[0].len() {
            for ch in channels {
                let v = ch[i];
                if float {
                    w.write_sample(v as f32).unwrap();
                } else if bits == 8 {
                    w.write_sample((v * full).round().clamp(-128.0, 127.0) as i8).unwrap();
                } else if bits == 16 {
                    w.write_sample((v * full).round().clamp(-full, full - 1.0) as i16).unwrap();
                } else {
                    w.write_sample((v * full).round().clamp(-full, full - 1.0) as i32).unwrap();
                }
            }
        }
        w.finalize().unwrap();
    }
    cursor.into_inner()
}

/// Least-squares fit of `a·sin + b·cos` at `freq` over `samples[skip..len-skip]`:
/// `(amplitude, residual RMS)`.
pub fn fit_tone(samples: &[f32], rate: u32, freq: f64, skip: usize) -> (f64, f64) {
    let range = skip..samples.len() - skip;
    let (mut ss, mut cc, mut sc, mut ys, mut yc) = (0.0, 0.0, 0.0, 0.0, 0.0);
    for i in range.clone() {
        let w = 2.0 * PI * freq * i as f64 / f64::from(rate);
        let (s, c, y) = (w.sin(), w.cos(), f64::from(samples[i]));
        ss += s * s;
        cc += c * c;
        sc += s * c;
        ys += y * s;
        yc += y * c;
    }
    let det = ss * cc - sc * sc;
    let a = (ys * cc - yc * sc) / det;
    let b = (yc * ss - ys * sc) / det;
    let mut res = 0.0;
    for i in range.clone() {
        let w = 2.0 * PI * freq * i as f64 / f64::from(rate);
        let e = f64::from(samples[i]) - a * w.sin() - b * w.cos();
        res += e * e;
    }
    ((a * a + b * b).sqrt(), (res / range.len() as f64).sqrt())
}

/// RMS of `samples[skip..len-skip]`.
pub fn rms(samples: &[f32], skip: usize) -> f64 {
    let s = &samples[skip..samples.len() - skip];
    (s.iter().map(|&v| f64::from(v) * f64::from(v)).sum::<f64>() / s.len() as f64).sqrt()
}

/// The bundled GRID subset (always present).
pub fn fixture_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fixtures/grid-s1")
}

/// The GRID data with WAVs: `$TRISEME_GRID_DIR`, else `../shared/data/grid-s1` beside the
/// workspace, else the bundled fixture (which holds the same 40 WAVs).
pub fn grid_dir() -> PathBuf {
    if let Some(dir) = std::env::var_os("TRISEME_GRID_DIR") {
        return PathBuf::from(dir);
    }
    let shared = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../../shared/data/grid-s1");
    if shared.join("audio").is_dir() {
        return shared;
    }
    println!("../shared/data/grid-s1 not found: using the bundled fixtures/grid-s1 (the same 40 WAVs)");
    fixture_dir()
}

/// `(utt, transcript)` of the manifest rows with audio.
pub fn utterances_with_audio(dir: &Path) -> Vec<(String, String)> {
    let text = std::fs::read_to_string(dir.join("manifest.tsv")).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split('\t').collect();
    let col = |name: &str| header.iter().position(|h| *h == name).unwrap();
    let (utt, has_audio, words) = (col("utt"), col("has_audio"), col("text"));
    lines
        .map(|l| l.split('\t').collect::<Vec<_>>())
        .filter(|f| f[has_audio] == "1")
        .map(|f| (f[utt].to_owned(), f[words].to_owned()))
        .collect()
}

/// The reference TextGrid of `utt`.
pub fn reference(dir: &Path, utt: &str) -> triseme_formats::TimedTranscript {
    triseme_formats::read_textgrid_transcript(&dir.join("utterances").join(format!("{utt}.TextGrid")))
        .unwrap()
}

/// Pronunciations read off the reference TextGrids (each word interval's phones): the
/// pronouncer for the recogniser-free tests.
pub fn reference_pronunciations(dir: &Path, utts: &[(String, String)]) -> PronunciationMap {
    let mut map = PronunciationMap::new();
    for (utt, _) in utts {
        let t = reference(dir, utt);
        for w in t.words.unwrap().iter().filter(|w| !w.word.is_empty()) {
            let phones: Vec<Phoneme> = t
                .phones
                .segments()
                .iter()
                .filter(|s| s.start >= w.start - 1e-6 && s.end <= w.end + 1e-6 && !s.phoneme.is_silence())
                .map(|s| s.phoneme)
                .collect();
            map.insert(&w.word, phones);
        }
    }
    map
}
