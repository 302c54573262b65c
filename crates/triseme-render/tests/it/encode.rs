//! GIF and PNG output: decodable, right frame count and duration, atomic, deterministic.

use std::fs;

use triseme_core::LandmarkSeq;
use triseme_render::{
    RenderError, RenderInput, RenderOptions, RgbImage, encode_gif, encode_png, gif_delays, mediapipe,
    render_frames, write_gif, write_png_folder,
};

use crate::support::{canonical_face, utterance};

/// `n` frames of a fixture utterance rendered small.
fn animation(n: usize) -> Vec<RgbImage> {
    let seq = utterance("bbal7s");
    let v: Vec<f32> = (0..n).flat_map(|t| seq.frame(t).to_vec()).collect();
    let seq = LandmarkSeq::new(n, 468, v).unwrap();
    let (_, tris) = canonical_face();
    let options = RenderOptions {
        panel_width: 96,
        panel_height: 112,
        drop_within: mediapipe::OPENINGS.to_vec(),
        ..RenderOptions::default()
    };
    render_frames(&RenderInput { triangles: &tris, animation: &seq, truth: None, options }).unwrap()
}

struct Decoded {
    frames: Vec<RgbImage>,
    delays: Vec<u16>,
    repeat: gif::Repeat,
}

/// Decodes a GIF and composites its (sub-rectangle) frames onto the canvas, as a player does.
fn decode(bytes: &[u8]) -> Decoded {
    let mut opts = gif::DecodeOptions::new();
    opts.set_color_output(gif::ColorOutput::RGBA);
    let mut dec = opts.read_info(bytes).expect("GIF header");
    let (w, h) = (u32::from(dec.width()), u32::from(dec.height()));
    let mut canvas = vec![0u8; (w * h * 3) as usize];
    let mut out = Decoded { frames: Vec::new(), delays: Vec::new(), repeat: gif::Repeat::Finite(0) };
    while let Some(f) = dec.read_next_frame().expect("GIF frame") {
        assert_eq!(f.dispose, gif::DisposalMethod::Keep);
        // The first frame is opaque; later ones mark unchanged pixels transparent.
        assert_eq!(f.transparent.is_some(), !out.frames.is_empty());
        for y in 0..u32::from(f.height) {
            for x in 0..u32::from(f.width) {
                let s = ((y * u32::from(f.width) + x) * 4) as usize;
                let d = (((y + u32::from(f.top)) * w + x + u32::from(f.left)) * 3) as usize;
                if f.buffer[s + 3] != 0 {
                    canvas[d..d + 3].copy_from_slice(&f.buffer[s..s + 3]);
                }
            }
        }
        out.delays.push(f.delay);
        out.frames.push(RgbImage::from_raw(w, h, canvas.clone()).unwrap());
    }
    out.repeat = dec.repeat();
    out
}

#[test]
fn gif_has_every_frame_the_total_duration_and_the_pictures() {
    let frames = animation(12);
    let bytes = encode_gif(&frames, 25.0).unwrap();
    let d = decode(&bytes);
    assert_eq!(d.frames.len(), 12);
    assert_eq!(d.delays, vec![4; 12]);
    assert_eq!(d.repeat, gif::Repeat::Infinite);
    // Each composited frame is its source up to palette quantisation.
    for (got, want) in d.frames.iter().zip(&frames) {
        let err: f64 = got
            .pixels()
            .zip(want.pixels())
            .map(|(a, b)| a.iter().zip(&b).map(|(p, q)| (f64::from(*p) - f64::from(*q)).abs()).sum::<f64>())
            .sum::<f64>()
            / f64::from(got.width() * got.height() * 3);
        assert!(err < 1.0, "mean absolute channel error {err:.3}");
    }
}

#[test]
fn gif_delays_carry_rounding_so_the_total_duration_is_right() {
    let frames = animation(10);
    // 30 fps: 3.33 hundredths a frame, 33 in all.
    let d = decode(&encode_gif(&frames, 30.0).unwrap());
    assert_eq!(d.delays.len(), 10);
    assert_eq!(d.delays.iter().map(|&x| u32::from(x)).sum::<u32>(), 33);
    assert!(d.delays.iter().all(|&x| x == 3 || x == 4), "{:?}", d.delays);
    // A GRID utterance: 75 frames at 25 fps are 3 s.
    let delays = gif_delays(75, 25.0).unwrap();
    assert_eq!(delays.iter().map(|&x| u32::from(x)).sum::<u32>(), 300);
    // 29.97 fps (NTSC) over 300 frames: 1001 hundredths, never drifting more than half a hundredth.
    let delays = gif_delays(300, 29.97).unwrap();
    let mut acc = 0u32;
    for (i, d) in delays.iter().enumerate() {
        acc += u32::from(*d);
        assert!((f64::from(acc) - 100.0 * (i + 1) as f64 / 29.97).abs() <= 0.5);
    }
    assert_eq!(acc, 1001);
}

#[test]
fn unchanged_frames_are_still_frames() {
    let frames = animation(2);
    let held = vec![frames[0].clone(), frames[0].clone(), frames[1].clone()];
    let d = decode(&encode_gif(&held, 25.0).unwrap());
    assert_eq!(d.frames.len(), 3);
    assert_eq!(d.frames[0], d.frames[1]);
    assert_ne!(d.frames[1], d.frames[2]);
}

#[test]
fn rendering_and_encoding_are_deterministic() {
    let a = animation(4);
    let b = animation(4);
    assert_eq!(a, b);
    assert_eq!(encode_gif(&a, 25.0).unwrap(), encode_gif(&b, 25.0).unwrap());
    assert_eq!(encode_png(&a[0]).unwrap(), encode_png(&b[0]).unwrap());
}

#[test]
fn png_folder_holds_one_decodable_png_per_frame() {
    let frames = animation(3);
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("preview");
    let paths = write_png_folder(&out, &frames).unwrap();
    let names: Vec<String> =
        paths.iter().map(|p| p.file_name().unwrap().to_string_lossy().into_owned()).collect();
    assert_eq!(names, ["frame_0000.png", "frame_0001.png", "frame_0002.png"]);
    let mut listed: Vec<String> =
        fs::read_dir(&out).unwrap().map(|e| e.unwrap().file_name().to_string_lossy().into_owned()).collect();
    listed.sort();
    assert_eq!(listed, names, "no temporary files left behind");
    for (p, f) in paths.iter().zip(&frames) {
        let dec = png::Decoder::new(std::io::BufReader::new(fs::File::open(p).unwrap()));
        let mut reader = dec.read_info().unwrap();
        let mut buf = vec![0; reader.output_buffer_size().unwrap()];
        let info = reader.next_frame(&mut buf).unwrap();
        assert_eq!((info.width, info.height, info.color_type), (f.width(), f.height(), png::ColorType::Rgb));
        assert_eq!(&buf[..info.buffer_size()], f.as_raw());
    }
}

#[test]
fn write_gif_replaces_a_file_atomically_and_reports_bad_paths() {
    let frames = animation(2);
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("preview.gif");
    fs::write(&path, b"old").unwrap();
    write_gif(&path, &frames, 25.0).unwrap();
    assert_eq!(&fs::read(&path).unwrap()[..6], b"GIF89a");
    assert_eq!(fs::read_dir(dir.path()).unwrap().count(), 1);
    let missing = dir.path().join("no/such/dir/preview.gif");
    match write_gif(&missing, &frames, 25.0) {
        Err(RenderError::Io { path, .. }) => assert_eq!(path, missing),
        other => panic!("expected an I/O error, got {other:?}"),
    }
}

#[test]
fn gif_input_errors_are_reported() {
    let frames = animation(1);
    assert!(matches!(encode_gif(&[], 25.0), Err(RenderError::NoImages)));
    assert!(matches!(encode_gif(&frames, 0.0), Err(RenderError::FrameRate { .. })));
    assert!(matches!(encode_gif(&frames, 120.0), Err(RenderError::FrameRate { .. })));
    let other = RgbImage::new(10, 10, [255; 3]);
    let e = encode_gif(&[frames[0].clone(), other], 25.0).unwrap_err();
    assert!(matches!(e, RenderError::FrameSizeMismatch { index: 1, width: 10, height: 10, .. }), "{e}");
    assert_eq!(
        e.to_string(),
        format!("frame 1 is 10x10, frame 0 is {}x{}", frames[0].width(), frames[0].height())
    );
}
