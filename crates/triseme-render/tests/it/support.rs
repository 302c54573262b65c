//! Fixture loading for the tests and the benchmark: the canonical face model's OBJ and the
//! float16 landmark NPY files of the bundled GRID subset (tiny readers, so this crate's tests do
//! not depend on triseme-formats).

#![allow(dead_code)]

use std::path::{Path, PathBuf};

use triseme_core::LandmarkSeq;
use triseme_render::RgbImage;

/// `<workspace>/fixtures/grid-s1`.
pub fn fixture_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fixtures/grid-s1")
}

/// Vertices (as a one-frame sequence, y up, cm) and 0-based triangles of `face_topology.obj`.
pub fn canonical_face() -> (LandmarkSeq, Vec<[usize; 3]>) {
    let text = std::fs::read_to_string(fixture_dir().join("face_topology.obj")).expect("face_topology.obj");
    let mut v = Vec::new();
    let mut f = Vec::new();
    for line in text.lines() {
        let mut it = line.split_whitespace();
        match it.next() {
            Some("v") => v.extend(it.take(3).map(|s| s.parse::<f32>().expect("vertex"))),
            Some("f") => {
                let t: Vec<usize> = it.map(|s| s.parse::<usize>().expect("face") - 1).collect();
                f.push([t[0], t[1], t[2]]);
            }
            _ => {}
        }
    }
    (LandmarkSeq::new(1, v.len() / 3, v).expect("shape"), f)
}

/// Reads a `(T, P, 3)` little-endian float16 NPY (format 1.0) as in the GRID subset.
pub fn read_landmarks(path: &Path) -> LandmarkSeq {
    let bytes = std::fs::read(path).expect("npy");
    assert_eq!(&bytes[..6], b"\x93NUMPY");
    let header_len = u16::from_le_bytes([bytes[8], bytes[9]]) as usize;
    let header = std::str::from_utf8(&bytes[10..10 + header_len]).expect("header");
    assert!(header.contains("'<f2'"), "{header}");
    let shape = header.split("'shape': (").nth(1).expect("shape").split(')').next().unwrap();
    let dims: Vec<usize> =
        shape.split(',').filter(|s| !s.trim().is_empty()).map(|s| s.trim().parse().unwrap()).collect();
    let data: Vec<f32> = bytes[10 + header_len..]
        .chunks_exact(2)
        .map(|c| half::f16::from_le_bytes([c[0], c[1]]).to_f32())
        .collect();
    LandmarkSeq::new(dims[0], dims[1], data).expect("landmark shape")
}

/// A fixture utterance's landmarks.
pub fn utterance(utt: &str) -> LandmarkSeq {
    read_landmarks(&fixture_dir().join("utterances").join(format!("{utt}.npy")))
}

/// The sub-image `[x0, x0 + w) × [y0, y0 + h)`.
pub fn crop(img: &RgbImage, x0: u32, y0: u32, w: u32, h: u32) -> RgbImage {
    let mut data = Vec::with_capacity((w * h * 3) as usize);
    for y in y0..y0 + h {
        for x in x0..x0 + w {
            data.extend_from_slice(&img.pixel(x, y));
        }
    }
    RgbImage::from_raw(w, h, data).unwrap()
}

/// Pixels that are not white.
pub fn ink(img: &RgbImage) -> usize {
    img.pixels().filter(|p| *p != [255; 3]).count()
}

/// Pixels that are neither white, black nor the separator grey (surface, not background,
/// text or panel borders).
pub fn surface(img: &RgbImage) -> usize {
    img.pixels().filter(|p| *p != [255; 3] && *p != [0; 3] && *p != [210; 3]).count()
}

/// Columns that hold a non-white pixel: (first, last), if any.
pub fn ink_columns(img: &RgbImage) -> Option<(u32, u32)> {
    let cols: Vec<u32> =
        (0..img.width()).filter(|&x| (0..img.height()).any(|y| img.pixel(x, y) != [255; 3])).collect();
    Some((*cols.first()?, *cols.last()?))
}
