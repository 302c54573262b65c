//! WAV reading: every supported layout comes back as 16 kHz mono with the tone intact, and
//! every kind of bad file gets its own error naming the file.

use triseme_align::{
    AlignError, CLIP_ORIGIN, SILENCE_THRESHOLD_DBFS, decode_wav, decode_wav_native, prepare_clip,
};
use triseme_core::AudioClip;

use crate::support::{fit_tone, fixture_dir, tone, wav_bytes};

/// Decodes a 1 kHz tone of amplitude 0.5 written with the given layout and checks the 16 kHz
/// mono result: length, frequency (the fit at exactly 1 kHz leaves almost nothing) and
/// amplitude within 1%.
fn check_tone(rate: u32, channels: usize, bits: u16, float: bool) {
    let one = tone(1000.0, 0.5, rate, 0.5);
    let bytes = wav_bytes(&vec![one; channels], rate, bits, float);
    let clip = decode_wav(&bytes, "tone.wav").unwrap();
    assert_eq!(clip.sample_rate, 16_000);
    assert_eq!(clip.samples.len(), 8_000, "{rate} Hz, {channels} ch, {bits} bit");
    let (amp, residual) = fit_tone(&clip.samples, 16_000, 1000.0, 200);
    // 8-bit quantisation noise alone is ~0.5/128/sqrt(3) ≈ 2e-3 RMS.
    let noise = if bits == 8 { 5e-3 } else { 1e-3 };
    assert!((amp / 0.5 - 1.0).abs() < 0.01, "{rate} Hz, {bits} bit: amplitude {amp}");
    assert!(residual < noise, "{rate} Hz, {bits} bit: residual {residual} (not a clean 1 kHz tone)");
}

#[test]
fn reads_16_bit_mono_at_common_rates() {
    for rate in [8_000, 16_000, 22_050, 44_100, 48_000] {
        check_tone(rate, 1, 16, false);
    }
}

#[test]
fn reads_every_sample_format() {
    check_tone(44_100, 1, 8, false);
    check_tone(44_100, 1, 24, false);
    check_tone(48_000, 1, 32, false);
    check_tone(48_000, 1, 32, true);
    check_tone(8_000, 1, 24, false);
}

#[test]
fn reads_stereo_and_more_channels() {
    check_tone(44_100, 2, 16, false);
    check_tone(48_000, 6, 24, false);
}

#[test]
fn stereo_is_the_mean_of_the_channels() {
    let left: Vec<f64> = (0..100).map(|i| if i % 2 == 0 { 0.5 } else { -0.25 }).collect();
    let right: Vec<f64> = left.iter().map(|v| -v / 2.0).collect();
    let bytes = wav_bytes(&[left.clone(), right.clone()], 16_000, 16, false);
    let clip = decode_wav_native(&bytes, "lr.wav").unwrap();
    assert_eq!(clip.samples.len(), 100);
    for (i, &s) in clip.samples.iter().enumerate() {
        let want = (left[i] + right[i]) / 2.0;
        assert!((f64::from(s) - want).abs() < 1.0 / 32768.0, "sample {i}: {s} vs {want}");
    }
}

#[test]
fn integer_scaling_is_exact_at_16_khz() {
    // A 16 kHz 16-bit file passes through untouched: sample / 32768.
    let path = fixture_dir().join("audio/bbal7s.wav");
    let clip = triseme_align::read_wav(&path).unwrap();
    let mut reader = hound::WavReader::open(&path).unwrap();
    let raw: Vec<i16> = reader.samples::<i16>().map(Result::unwrap).collect();
    assert_eq!(clip.samples.len(), raw.len());
    assert_eq!(clip.samples.len(), 47_648);
    for (i, (&s, &r)) in clip.samples.iter().zip(&raw).enumerate() {
        assert_eq!(s, f32::from(r) / 32768.0, "sample {i}");
    }
}

#[test]
fn full_scale_extremes_stay_in_range() {
    let bytes = wav_bytes(&[vec![-1.0, 1.0, 0.0, -1.0]], 16_000, 24, false);
    let clip = decode_wav_native(&bytes, "x.wav").unwrap();
    assert_eq!(clip.samples[0], -1.0);
    assert!(clip.samples[1] < 1.0 && clip.samples[1] > 0.9999);
}

fn err(bytes: &[u8]) -> AlignError {
    decode_wav(bytes, "bad.wav").unwrap_err()
}

#[test]
fn not_a_wav() {
    let e = err(b"this is a text file, not audio\n");
    assert!(matches!(e, AlignError::NotWav { .. }), "{e:?}");
    assert_eq!(
        e.to_string(),
        "bad.wav: not a WAV file (starts with \"this is a te\", expected \"RIFF\" .... \"WAVE\")"
    );
    let e = err(b"RIFF\x10\0\0\0AVI LIST");
    assert!(matches!(e, AlignError::NotWav { .. }), "{e:?}");
    let e = err(b"");
    assert_eq!(e.to_string(), "bad.wav: not a WAV file (the file is empty (0 bytes))");
    let e = err(&[0xff, 0xfb, 0x90, 0x44, 0, 0, 0, 0, 0, 0, 0, 0, 0]);
    assert_eq!(
        e.to_string(),
        "bad.wav: not a WAV file (starts with ff fb 90 44 00 00 00 00 00 00 00 00, expected \"RIFF\" .... \"WAVE\")"
    );
}

#[test]
fn truncated_in_the_data() {
    let full = wav_bytes(&[tone(440.0, 0.5, 16_000, 0.1)], 16_000, 16, false);
    let cut = &full[..full.len() - 1001];
    let e = err(cut);
    assert!(matches!(e, AlignError::Truncated { .. }), "{e:?}");
    assert_eq!(
        e.to_string(),
        "bad.wav: truncated WAV: the data chunk announces 1600 sample frames (3200 bytes) but the file ends after 1099 complete frames"
    );
}

#[test]
fn truncated_in_the_header() {
    let full = wav_bytes(&[tone(440.0, 0.5, 16_000, 0.1)], 16_000, 16, false);
    for len in [6, 20, 40] {
        let e = err(&full[..len]);
        assert!(matches!(e, AlignError::Truncated { .. }), "{len} bytes: {e:?}");
        assert!(e.to_string().starts_with("bad.wav: truncated WAV: "), "{e}");
    }
}

#[test]
fn empty_data_chunk() {
    let bytes = wav_bytes(&[vec![]], 16_000, 16, false);
    let e = err(&bytes);
    assert!(matches!(e, AlignError::Empty { .. }), "{e:?}");
    assert_eq!(e.to_string(), "bad.wav: audio is empty (0 samples)");
}

#[test]
fn digital_silence_and_near_silence() {
    let e = err(&wav_bytes(&[vec![0.0; 16_000]], 16_000, 16, false));
    assert!(matches!(e, AlignError::Silent { .. }), "{e:?}");
    assert_eq!(e.to_string(), "bad.wav: audio is silent (RMS -inf dBFS, below the -60 dBFS threshold)");
    // A tone at -70 dBFS RMS is still silent; at -50 dBFS it is not.
    let quiet = 10f64.powf(-70.0 / 20.0) * 2f64.sqrt();
    let e = err(&wav_bytes(&[tone(300.0, quiet, 16_000, 0.5)], 16_000, 32, true));
    match e {
        AlignError::Silent { rms_dbfs, threshold_dbfs, .. } => {
            assert!((rms_dbfs + 70.0).abs() < 0.1, "{rms_dbfs}");
            assert_eq!(threshold_dbfs, SILENCE_THRESHOLD_DBFS);
        }
        other => panic!("{other:?}"),
    }
    let audible = 10f64.powf(-50.0 / 20.0) * 2f64.sqrt();
    assert!(decode_wav(&wav_bytes(&[tone(300.0, audible, 16_000, 0.5)], 16_000, 32, true), "ok.wav").is_ok());
}

/// A hand-made header with any format tag and bit depth.
fn header(tag: u16, bits: u16, data: &[u8]) -> Vec<u8> {
    let mut v = Vec::new();
    v.extend_from_slice(b"RIFF");
    v.extend_from_slice(&(36 + data.len() as u32).to_le_bytes());
    v.extend_from_slice(b"WAVEfmt ");
    v.extend_from_slice(&16u32.to_le_bytes());
    v.extend_from_slice(&tag.to_le_bytes());
    v.extend_from_slice(&1u16.to_le_bytes());
    v.extend_from_slice(&16_000u32.to_le_bytes());
    let block = bits / 8;
    v.extend_from_slice(&(16_000 * u32::from(block)).to_le_bytes());
    v.extend_from_slice(&block.to_le_bytes());
    v.extend_from_slice(&bits.to_le_bytes());
    v.extend_from_slice(b"data");
    v.extend_from_slice(&(data.len() as u32).to_le_bytes());
    v.extend_from_slice(data);
    v
}

#[test]
fn unsupported_encodings() {
    let e = err(&header(0x0007, 8, &[0x55; 64]));
    assert!(matches!(e, AlignError::Unsupported { .. }), "{e:?}");
    assert_eq!(
        e.to_string(),
        "bad.wav: unsupported WAV format: format tag 0x0007 (mu-law), 8 bits per sample (a valid WAV encoding, not one this build decodes: convert it, e.g. `sox in.wav -b 16 -e signed-integer out.wav`); decoded are 8/16/24/32-bit integer PCM and 32-bit IEEE float"
    );
    let e = err(&header(0x0003, 64, &[0; 64]));
    assert!(matches!(e, AlignError::Unsupported { .. }), "{e:?}");
    assert!(e.to_string().contains("format tag 0x0003 (IEEE float), 64 bits per sample"), "{e}");
    let mut rifx = header(0x0001, 16, &[0; 8]);
    rifx[..4].copy_from_slice(b"RIFX");
    assert!(matches!(err(&rifx), AlignError::Unsupported { .. }));
}

#[test]
fn malformed_header() {
    // Data length not a multiple of the 2-byte sample.
    let e = err(&header(0x0001, 16, &[0; 7]));
    assert!(matches!(e, AlignError::Malformed { .. }), "{e:?}");
    assert_eq!(
        e.to_string(),
        "bad.wav: malformed WAV header: data chunk length is not a multiple of sample size"
    );
}

#[test]
fn read_wav_names_the_path() {
    let dir = tempfile::tempdir().unwrap();
    let missing = dir.path().join("missing.wav");
    let e = triseme_align::read_wav(&missing).unwrap_err();
    assert!(matches!(e, AlignError::Io { .. }));
    assert!(e.to_string().starts_with(&format!("{}: cannot read: ", missing.display())), "{e}");
    let text = dir.path().join("notes.wav");
    std::fs::write(&text, "hello").unwrap();
    let e = triseme_align::read_wav(&text).unwrap_err();
    assert!(e.to_string().starts_with(&format!("{}: not a WAV file", text.display())), "{e}");
}

#[test]
fn clips_are_checked_like_files() {
    let e = prepare_clip(&AudioClip { sample_rate: 0, samples: vec![0.1; 10] }, CLIP_ORIGIN).unwrap_err();
    assert_eq!(
        e.to_string(),
        "<audio clip>: sample rate 0 Hz is not usable (expected 4000 to 768000 Hz; speech needs at least 4 kHz)"
    );
    let e = prepare_clip(&AudioClip { sample_rate: 16_000, samples: vec![] }, CLIP_ORIGIN).unwrap_err();
    assert!(matches!(e, AlignError::Empty { .. }));
    let mut samples = vec![0.1f32; 10];
    samples[3] = f32::NAN;
    let e = prepare_clip(&AudioClip { sample_rate: 16_000, samples }, CLIP_ORIGIN).unwrap_err();
    assert_eq!(e.to_string(), "<audio clip>: sample 3 is NaN, not a finite number");
}

/// Fuzzing found this (`fuzz/artifacts/wav/crash-d0dbfad2…`): a 48 kHz float WAV with finite
/// samples of ±3.4e38 passed every check and came out of the resampler as ±inf.
#[test]
fn absurdly_loud_float_samples_are_refused_not_resampled_to_infinity() {
    let mut loud = tone(440.0, 0.5, 48_000, 0.05);
    loud[120] = -3.396_151_364_922_071_3e38;
    loud[121] = 3.396_151_364_922_071_3e38;
    let e = err(&wav_bytes(&[loud], 48_000, 32, true));
    assert!(matches!(e, AlignError::SampleOutOfRange { index: 120, .. }), "{e:?}");
    assert_eq!(
        e.to_string(),
        "bad.wav: sample 120 is -339615140000000000000000000000000000000, far outside the [-1, 1] full scale (more than 65536 is not audio)"
    );
    // Hot but plausible float audio (peaks at 4x full scale) is still read.
    let hot: Vec<f64> = tone(440.0, 4.0, 48_000, 0.05);
    let clip = decode_wav(&wav_bytes(&[hot], 48_000, 32, true), "hot.wav").unwrap();
    assert!(clip.samples.iter().all(|v| v.is_finite()));
}

mod no_panic {
    use proptest::prelude::*;

    use super::header;
    use crate::support::{tone, wav_bytes};

    proptest! {
        #[test]
        fn arbitrary_bytes(bytes in proptest::collection::vec(any::<u8>(), 0..200)) {
            let _ = triseme_align::decode_wav(&bytes, "fuzz.wav");
        }

        #[test]
        fn damaged_valid_files(
            cut in 0usize..400,
            flips in proptest::collection::vec((0usize..120, any::<u8>()), 0..6),
            bits in prop_oneof![Just(8u16), Just(16), Just(24), Just(32)],
        ) {
            let mut bytes = wav_bytes(&[tone(500.0, 0.4, 8_000, 0.02)], 8_000, bits, false);
            for (at, value) in flips {
                if at < bytes.len() {
                    bytes[at] = value;
                }
            }
            bytes.truncate(bytes.len().saturating_sub(cut));
            let _ = triseme_align::decode_wav(&bytes, "fuzz.wav");
        }

        #[test]
        fn lying_headers(tag in any::<u16>(), bits in any::<u16>(), data in proptest::collection::vec(any::<u8>(), 0..64)) {
            let _ = triseme_align::decode_wav(&header(tag, bits.max(8), &data), "fuzz.wav");
        }
    }

    #[test]
    fn a_header_claiming_billions_of_frames_is_truncated_not_an_allocation() {
        let mut bytes = header(0x0001, 16, &[1, 2, 3, 4]);
        let n = bytes.len();
        bytes[n - 8..n - 4].copy_from_slice(&0xFFFF_FFF0u32.to_le_bytes());
        let e = triseme_align::decode_wav(&bytes, "big.wav").unwrap_err();
        assert!(matches!(e, triseme_align::AlignError::Truncated { .. }), "{e:?}");
    }
}

/// A WAV with `extra` chunks (id, body) between `fmt ` and `data`, each padded to an even length
/// as RIFF requires.
fn with_chunks(base: &[u8], extra: &[(&[u8; 4], &[u8])]) -> Vec<u8> {
    // `base` is a canonical 44-byte-header file: RIFF(12) fmt(24) data(8 + n).
    let mut v = base[..36].to_vec();
    for (id, body) in extra {
        v.extend_from_slice(*id);
        v.extend_from_slice(&(body.len() as u32).to_le_bytes());
        v.extend_from_slice(body);
        if body.len() % 2 == 1 {
            v.push(0);
        }
    }
    v.extend_from_slice(&base[36..]);
    let riff = (v.len() - 8) as u32;
    v[4..8].copy_from_slice(&riff.to_le_bytes());
    v
}

#[test]
fn odd_sized_padded_chunks_before_data_are_read() {
    let one = tone(1000.0, 0.5, 16_000, 0.25);
    let base = wav_bytes(&[one], 16_000, 16, false);
    let plain = decode_wav_native(&base, "plain.wav").unwrap();
    for extra in [
        vec![(b"LIST", &b"abc"[..])],
        vec![(b"junk", &b"x"[..]), (b"LIST", &b"abcd"[..]), (b"bext", &b"12345"[..])],
    ] {
        let bytes = with_chunks(&base, &extra);
        let clip = decode_wav_native(&bytes, "padded.wav").unwrap();
        assert_eq!(clip.sample_rate, plain.sample_rate);
        assert_eq!(clip.samples, plain.samples, "chunks {extra:?}");
    }
    // Truncation is still truncation with a padded chunk before the data.
    let bytes = with_chunks(&base, &[(b"LIST", &b"abc"[..])]);
    let e = decode_wav_native(&bytes[..bytes.len() - 100], "cut.wav").unwrap_err();
    assert!(matches!(e, AlignError::Truncated { .. }), "{e:?}");
}

#[test]
fn valid_but_undecoded_encodings_are_called_unsupported_not_malformed() {
    // 64-bit float (with the 18-byte fmt of real files: cbSize = 0), IMA and Microsoft ADPCM.
    for (tag, bits, name) in
        [(0x0003u16, 64u16, "IEEE float"), (0x0011, 4, "IMA ADPCM"), (0x0002, 4, "Microsoft ADPCM")]
    {
        let mut v = header(tag, bits.max(8), &[0; 64]);
        v[34..36].copy_from_slice(&bits.to_le_bytes());
        let e = err(&v);
        assert!(matches!(e, AlignError::Unsupported { .. }), "{name}: {e:?}");
        let text = e.to_string();
        assert!(
            text.contains(&format!(
                "({name}), {bits} bits per sample (a valid WAV encoding, not one this build decodes"
            )),
            "{text}"
        );
    }
}

#[test]
fn implausible_sample_rates_are_refused() {
    for rate in [1u32, 3_999, 1_000_000] {
        let mut v = header(0x0001, 16, &[0x10; 64]);
        v[24..28].copy_from_slice(&rate.to_le_bytes());
        v[28..32].copy_from_slice(&(2 * rate).to_le_bytes());
        let e = err(&v);
        assert_eq!(
            e.to_string(),
            format!(
                "bad.wav: sample rate {rate} Hz is not usable (expected 4000 to 768000 Hz; speech needs at least 4 kHz)"
            )
        );
    }
}

#[test]
fn devices_and_directories_are_not_read() {
    let dir = tempfile::tempdir().unwrap();
    let e = triseme_align::read_wav(dir.path()).unwrap_err();
    assert_eq!(
        e.to_string(),
        format!("{}: a directory, not a regular file; give the path of a WAV file", dir.path().display())
    );
    #[cfg(unix)]
    {
        let e = triseme_align::read_wav(std::path::Path::new("/dev/zero")).unwrap_err();
        assert_eq!(
            e.to_string(),
            "/dev/zero: a character device, not a regular file; give the path of a WAV file"
        );
    }
}
