//! A tiny float16 NPY reader for the tests (the GRID files are `<f2`, C order, `(T, 468, 3)`,
//! format 1.0). Kept here, not in the library, because file formats belong to
//! `triseme-formats`.

use std::path::{Path, PathBuf};

use triseme_core::LandmarkSeq;

fn f16_to_f32(h: u16) -> f32 {
    let sign = u32::from(h >> 15) << 31;
    let exp = u32::from((h >> 10) & 0x1f);
    let mant = u32::from(h & 0x3ff);
    let bits = match (exp, mant) {
        (0, 0) => sign,
        (0, m) => {
            // Subnormal: value = m · 2^-24.
            let v = m as f32 * f32::from_bits(0x3380_0000); // 2^-24
            return if sign != 0 { -v } else { v };
        }
        (0x1f, 0) => sign | 0x7f80_0000,
        (0x1f, m) => sign | 0x7fc0_0000 | (m << 13),
        (e, m) => sign | ((e + 127 - 15) << 23) | (m << 13),
    };
    f32::from_bits(bits)
}

/// Reads a `(T, P, 3)` float16 NPY file.
pub fn read_landmarks(path: &Path) -> LandmarkSeq {
    let bytes = std::fs::read(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    assert_eq!(&bytes[..6], b"\x93NUMPY", "{}: not an NPY file", path.display());
    assert_eq!(bytes[6], 1, "{}: NPY version {}", path.display(), bytes[6]);
    let header_len = usize::from(u16::from_le_bytes([bytes[8], bytes[9]]));
    let header = std::str::from_utf8(&bytes[10..10 + header_len]).expect("ASCII header");
    assert!(header.contains("'descr': '<f2'"), "{}: {header}", path.display());
    assert!(header.contains("'fortran_order': False"), "{}: {header}", path.display());
    let shape_start = header.find("'shape': (").expect("shape") + "'shape': (".len();
    let shape_end = shape_start + header[shape_start..].find(')').expect("shape end");
    let dims: Vec<usize> = header[shape_start..shape_end]
        .split(',')
        .filter(|s| !s.trim().is_empty())
        .map(|s| s.trim().parse().unwrap())
        .collect();
    assert_eq!(dims.len(), 3, "{}: shape {dims:?}", path.display());
    assert_eq!(dims[2], 3, "{}: shape {dims:?}", path.display());
    let body = &bytes[10 + header_len..];
    assert_eq!(body.len(), dims.iter().product::<usize>() * 2, "{}: body length", path.display());
    let data = body.chunks_exact(2).map(|c| f16_to_f32(u16::from_le_bytes([c[0], c[1]]))).collect();
    LandmarkSeq::new(dims[0], dims[1], data).expect("shape checked")
}

/// The bundled 42-utterance fixture folder.
pub fn fixture_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fixtures/grid-s1")
}

/// The full GRID dev set: `$TRISEME_GRID_DIR`, else `<workspace>/../shared/data/grid-s1`.
pub fn shared_dir() -> Option<PathBuf> {
    let dir = match std::env::var_os("TRISEME_GRID_DIR") {
        Some(d) => PathBuf::from(d),
        None => Path::new(env!("CARGO_MANIFEST_DIR")).join("../../../shared/data/grid-s1"),
    };
    dir.join("manifest.tsv").is_file().then_some(dir)
}

/// Utterance ids of a GRID folder, in manifest order.
pub fn utterances(dir: &Path) -> Vec<String> {
    let manifest = std::fs::read_to_string(dir.join("manifest.tsv")).expect("manifest.tsv");
    manifest.lines().skip(1).filter_map(|l| l.split('\t').next()).map(str::to_owned).collect()
}

/// Loads one utterance of a GRID folder.
pub fn load(dir: &Path, utt: &str) -> LandmarkSeq {
    read_landmarks(&dir.join("utterances").join(format!("{utt}.npy")))
}

#[test]
fn f16_conversion_of_special_values() {
    assert_eq!(f16_to_f32(0x3c00), 1.0);
    assert_eq!(f16_to_f32(0xc000), -2.0);
    assert_eq!(f16_to_f32(0x0000), 0.0);
    assert_eq!(f16_to_f32(0x3555), 0.333_251_95);
    assert_eq!(f16_to_f32(0x0001), 5.960_464_5e-8);
    assert!(f16_to_f32(0x7e00).is_nan());
    assert_eq!(f16_to_f32(0x7c00), f32::INFINITY);
}
