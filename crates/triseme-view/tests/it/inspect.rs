//! The input checks: what `inspect_glb` and `inspect_wav` read from good files, what they refuse
//! (each message names the offset or field and the value), and that no input makes them panic.

use std::sync::LazyLock;

use proptest::prelude::*;
use triseme_view::{GlbInfo, ViewError, WavInfo, inspect_glb, inspect_wav};

use crate::mouth;

/// A `.glb` around `json` (padded with spaces) and an optional BIN chunk.
fn glb_with(json: &str, bin: Option<&[u8]>) -> Vec<u8> {
    let mut json = json.as_bytes().to_vec();
    while !json.len().is_multiple_of(4) {
        json.push(b' ');
    }
    let bin_len = bin.map_or(0, |b| 8 + b.len().next_multiple_of(4));
    let total = 12 + 8 + json.len() + bin_len;
    let mut out = Vec::with_capacity(total);
    out.extend_from_slice(b"glTF");
    out.extend_from_slice(&2u32.to_le_bytes());
    out.extend_from_slice(&(total as u32).to_le_bytes());
    out.extend_from_slice(&(json.len() as u32).to_le_bytes());
    out.extend_from_slice(b"JSON");
    out.extend_from_slice(&json);
    if let Some(bin) = bin {
        let padded = bin.len().next_multiple_of(4);
        out.extend_from_slice(&(padded as u32).to_le_bytes());
        out.extend_from_slice(b"BIN\0");
        out.extend_from_slice(bin);
        out.resize(total, 0);
    }
    out
}

/// A 4-frame test animation, made once for the property tests.
static SMALL_GLB: LazyLock<Vec<u8>> = LazyLock::new(|| mouth::mouth_glb(4));

const MINIMAL: &str = r#"{"asset":{"version":"2.0"},"buffers":[{"byteLength":4}],
"accessors":[{"count":3}],"meshes":[{"primitives":[{"attributes":{"POSITION":0}}]}]}"#;

fn glb_detail(bytes: &[u8]) -> String {
    match inspect_glb(bytes) {
        Err(ViewError::Glb { origin, detail }) => {
            assert_eq!(origin, "the .glb bytes");
            detail
        }
        other => panic!("expected a .glb error, got {other:?}"),
    }
}

fn wav_detail(bytes: &[u8]) -> String {
    match inspect_wav(bytes) {
        Err(ViewError::Wav { origin, detail }) => {
            assert_eq!(origin, "the WAV bytes");
            detail
        }
        other => panic!("expected a WAV error, got {other:?}"),
    }
}

#[test]
fn a_triseme_glb_reports_its_mesh_targets_and_length() {
    let info = inspect_glb(&mouth::mouth_glb(75)).unwrap();
    let GlbInfo { vertices, morph_targets, keyframes, duration_s } = info;
    assert_eq!((vertices, morph_targets, keyframes), (468, 3, 75));
    // 75 frames at 25 fps: keys at 0.02 .. 2.98 s, so 3 s long.
    assert!((duration_s.unwrap() - 3.0).abs() < 1e-6, "{duration_s:?}");
    let one = inspect_glb(&mouth::mouth_glb(1)).unwrap();
    assert_eq!(one.keyframes, 1);
    assert!((one.duration_s.unwrap() - 0.04).abs() < 1e-6, "{one:?}");
}

#[test]
fn a_glb_without_animation_has_no_length() {
    let info = inspect_glb(&glb_with(MINIMAL, Some(&[0; 4]))).unwrap();
    assert_eq!(info, GlbInfo { vertices: 3, morph_targets: 0, keyframes: 0, duration_s: None });
}

#[test]
fn broken_containers_are_refused_with_offsets_and_values() {
    let good = glb_with(MINIMAL, Some(&[0; 4]));
    assert!(glb_detail(&good[..7]).contains("7 bytes, fewer than the 12-byte header"));

    let mut magic = good.clone();
    magic[..4].copy_from_slice(b"GLTF");
    assert!(glb_detail(&magic).contains("bytes 0..4 are [47, 4c, 54, 46]"), "{}", glb_detail(&magic));

    let mut version = good.clone();
    version[4] = 1;
    assert!(glb_detail(&version).contains("container version 1 at byte 4"));

    let mut short = good.clone();
    short.truncate(good.len() - 4);
    let detail = glb_detail(&short);
    assert!(
        detail.contains(&format!("says {} bytes but there are {}", good.len(), good.len() - 4)),
        "{detail}"
    );

    let mut kind = good.clone();
    kind[16..20].copy_from_slice(b"BIN\0");
    assert!(glb_detail(&kind).contains("type 0x004e4942, not JSON"), "{}", glb_detail(&kind));

    let mut overrun = good.clone();
    overrun[12..16].copy_from_slice(&10_000u32.to_le_bytes());
    let detail = glb_detail(&overrun);
    assert!(detail.contains("the chunk at byte 12 claims 10000 bytes"), "{detail}");

    let detail = glb_detail(&glb_with("{\"asset\": [", None));
    assert!(detail.contains("the JSON chunk at byte 20 does not parse"), "{detail}");
}

#[test]
fn json_the_page_cannot_use_is_refused() {
    let cases = [
        (MINIMAL.replace("\"2.0\"", "\"1.0\""), "asset.version is Some(\"1.0\"), not 2.x"),
        (
            MINIMAL.replace("{\"byteLength\":4}", "{\"byteLength\":4,\"uri\":\"face.bin\"}"),
            "buffers[0] refers to the external file \"face.bin\"",
        ),
        (
            MINIMAL.replace(
                "\"accessors\"",
                "\"images\":[{\"uri\":\"https://example.invalid/skin.png\"}],\"accessors\"",
            ),
            "images[0] refers to the external file \"https://example.invalid/skin.png\"",
        ),
        (MINIMAL.replace("\"meshes\"", "\"nodes\""), "it has no mesh"),
        (MINIMAL.replace("\"POSITION\"", "\"NORMAL\""), "meshes[0].primitives[0] has no POSITION attribute"),
        (
            MINIMAL.replace("\"POSITION\":0", "\"POSITION\":5"),
            "accessor 5 is referenced but there are 1 accessors",
        ),
    ];
    for (json, expected) in cases {
        let detail = glb_detail(&glb_with(&json, Some(&[0; 4])));
        assert!(detail.contains(expected), "{json}\n-> {detail}\nexpected {expected}");
    }
    // A buffer without a uri needs the BIN chunk.
    let detail = glb_detail(&glb_with(MINIMAL, None));
    assert!(detail.contains("buffers[0] has no uri and the file has no BIN chunk"), "{detail}");
    // An embedded data: URI is fine without one.
    let data_uri = MINIMAL.replace(
        "{\"byteLength\":4}",
        "{\"byteLength\":4,\"uri\":\"data:application/octet-stream;base64,AAAAAA==\"}",
    );
    assert!(inspect_glb(&glb_with(&data_uri, None)).is_ok());
}

#[test]
fn wav_formats_a_browser_plays_are_read() {
    let info = inspect_wav(&mouth::tone_wav(3.2, 16_000)).unwrap();
    assert_eq!(
        info,
        WavInfo { sample_rate: 16_000, channels: 1, bits_per_sample: 16, float: false, duration_s: 3.2 }
    );
    // Stereo 24-bit: 6 bytes a frame, 4410 frames = 0.1 s at 44.1 kHz.
    let stereo = inspect_wav(&mouth::wav_bytes(2, 44_100, 24, 1, &vec![0; 6 * 4410])).unwrap();
    assert_eq!((stereo.channels, stereo.bits_per_sample), (2, 24));
    assert!((stereo.duration_s - 0.1).abs() < 1e-12, "{stereo:?}");
    let float = inspect_wav(&mouth::wav_bytes(1, 8000, 32, 3, &[0; 4 * 800])).unwrap();
    assert!(float.float && (float.duration_s - 0.1).abs() < 1e-12, "{float:?}");
}

#[test]
fn wav_extensible_padding_and_unfinished_streams_are_read() {
    // WAVE_FORMAT_EXTENSIBLE (40-byte fmt) whose sub-format is PCM, after an odd-sized LIST chunk.
    let mut wav = b"RIFF\0\0\0\0WAVE".to_vec();
    wav.extend_from_slice(b"LIST");
    wav.extend_from_slice(&3u32.to_le_bytes());
    wav.extend_from_slice(b"abc\0");
    wav.extend_from_slice(b"fmt ");
    wav.extend_from_slice(&40u32.to_le_bytes());
    let mut fmt = Vec::new();
    fmt.extend_from_slice(&0xFFFEu16.to_le_bytes());
    fmt.extend_from_slice(&1u16.to_le_bytes());
    fmt.extend_from_slice(&16_000u32.to_le_bytes());
    fmt.extend_from_slice(&32_000u32.to_le_bytes());
    fmt.extend_from_slice(&2u16.to_le_bytes());
    fmt.extend_from_slice(&16u16.to_le_bytes());
    fmt.extend_from_slice(&22u16.to_le_bytes());
    fmt.extend_from_slice(&16u16.to_le_bytes());
    fmt.extend_from_slice(&0u32.to_le_bytes());
    fmt.extend_from_slice(&1u16.to_le_bytes()); // sub-format GUID starts with 0x0001: PCM
    fmt.resize(40, 0);
    wav.extend_from_slice(&fmt);
    wav.extend_from_slice(b"data");
    // A streaming writer that never came back to fix the size.
    wav.extend_from_slice(&u32::MAX.to_le_bytes());
    wav.extend_from_slice(&vec![0; 2 * 1600]);
    let info = inspect_wav(&wav).unwrap();
    assert_eq!((info.sample_rate, info.channels, info.bits_per_sample, info.float), (16_000, 1, 16, false));
    assert!((info.duration_s - 0.1).abs() < 1e-12, "{info:?}");
}

#[test]
fn wavs_a_page_cannot_play_are_refused_with_offsets_and_values() {
    let detail = wav_detail(b"OggS\0\0\0\0\0\0\0\0\0\0");
    assert!(detail.contains("bytes 0..12 are [4f, 67, 67, 53"), "{detail}");
    let adpcm = mouth::wav_bytes(1, 8000, 4, 2, &[0; 100]);
    let detail = wav_detail(&adpcm);
    assert!(detail.contains("the fmt chunk at byte 12 gives format 2 with 4 bits per sample"), "{detail}");
    let detail = wav_detail(&mouth::wav_bytes(1, 8000, 12, 1, &[0; 100]));
    assert!(detail.contains("format 1 with 12 bits per sample"), "{detail}");
    let detail = wav_detail(&mouth::wav_bytes(1, 8000, 64, 3, &[0; 80]));
    assert!(detail.contains("format 3 with 64 bits per sample"), "{detail}");
    let detail = wav_detail(&mouth::wav_bytes(0, 8000, 16, 1, &[0; 100]));
    assert!(detail.contains("gives 0 channels at 8000 Hz"), "{detail}");
    let detail = wav_detail(&mouth::wav_bytes(1, 0, 16, 1, &[0; 100]));
    assert!(detail.contains("gives 1 channels at 0 Hz"), "{detail}");

    let good = mouth::wav_bytes(1, 8000, 16, 1, &[0; 100]);
    let no_data = &good[..36];
    assert_eq!(wav_detail(no_data), "no data chunk");
    assert_eq!(wav_detail(b"RIFF\0\0\0\0WAVE"), "no fmt chunk");
    let mut data_first = b"RIFF\0\0\0\0WAVE".to_vec();
    data_first.extend_from_slice(&good[36..]);
    data_first.extend_from_slice(&good[12..36]);
    assert!(wav_detail(&data_first).contains("the data chunk at byte 12 comes before any fmt chunk"));
    let mut short_fmt = good.clone();
    short_fmt[16..20].copy_from_slice(&12u32.to_le_bytes());
    assert!(wav_detail(&short_fmt).contains("the fmt chunk at byte 12 has 12 bytes, fewer than 16"));
    let mut overrun = good.clone();
    overrun[16..20].copy_from_slice(&1000u32.to_le_bytes());
    let detail = wav_detail(&overrun);
    assert!(
        detail.contains("the \"fmt \" chunk at byte 12 claims 1000 bytes but only 124 follow"),
        "{detail}"
    );
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, rng_seed: proptest::test_runner::RngSeed::Fixed(7), ..ProptestConfig::default() })]

    #[test]
    fn arbitrary_bytes_never_panic(bytes in proptest::collection::vec(any::<u8>(), 0..200)) {
        let _ = inspect_glb(&bytes);
        let _ = inspect_wav(&bytes);
        let mut glb = b"glTF\x02\0\0\0".to_vec();
        glb.extend_from_slice(&((bytes.len() + 12) as u32).to_le_bytes());
        glb.extend_from_slice(&bytes);
        let _ = inspect_glb(&glb);
        let mut wav = b"RIFF\0\0\0\0WAVE".to_vec();
        wav.extend_from_slice(&bytes);
        let _ = inspect_wav(&wav);
    }

    #[test]
    fn damaged_real_files_never_panic(at in 0usize..4000, value in any::<u8>(), cut in 0usize..4000) {
        let mut glb = SMALL_GLB.clone();
        let i = at % glb.len();
        glb[i] = value;
        let _ = inspect_glb(&glb);
        glb.truncate(cut % glb.len());
        let _ = inspect_glb(&glb);
        let mut wav = mouth::wav_bytes(2, 8000, 16, 1, &[1; 400]);
        let i = at % wav.len();
        wav[i] = value;
        let _ = inspect_wav(&wav);
        wav.truncate(cut % wav.len());
        let _ = inspect_wav(&wav);
    }
}
