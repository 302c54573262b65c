//! Minimal NPY v1.0 reading and writing for 2-D C-order `<f8` / `<f4` arrays (test and
//! example helper; the project's file formats live in triseme-formats).
#![allow(dead_code)]

use triseme_core::Matrix;

/// The bytes of an NPY v1.0 file holding `m` as C-order `<f8`.
pub fn f64_bytes(m: &Matrix) -> Vec<u8> {
    let mut header =
        format!("{{'descr': '<f8', 'fortran_order': False, 'shape': ({}, {}), }}", m.rows(), m.cols());
    while (10 + header.len() + 1) % 64 != 0 {
        header.push(' ');
    }
    header.push('\n');
    let mut bytes = Vec::with_capacity(10 + header.len() + m.as_slice().len() * 8);
    bytes.extend_from_slice(b"\x93NUMPY\x01\x00");
    bytes.extend_from_slice(&(header.len() as u16).to_le_bytes());
    bytes.extend_from_slice(header.as_bytes());
    for v in m.as_slice() {
        bytes.extend_from_slice(&v.to_le_bytes());
    }
    bytes
}

/// Parses a 2-D C-order `<f8` or `<f4` NPY file.
pub fn parse(bytes: &[u8]) -> Result<Matrix, String> {
    if bytes.len() < 12 || &bytes[..6] != b"\x93NUMPY" {
        return Err("not an NPY file".into());
    }
    let (hlen, start) = match bytes[6] {
        1 => (u16::from_le_bytes([bytes[8], bytes[9]]) as usize, 10),
        2 | 3 => (u32::from_le_bytes([bytes[8], bytes[9], bytes[10], bytes[11]]) as usize, 12),
        v => return Err(format!("NPY version {v}")),
    };
    let header = std::str::from_utf8(bytes.get(start..start + hlen).ok_or("short header")?)
        .map_err(|e| e.to_string())?;
    if !header.contains("'fortran_order': False") {
        return Err("Fortran order is not supported".into());
    }
    let s = &header[header.find("'shape': (").ok_or("no shape")? + 10..];
    let dims: Vec<usize> =
        s[..s.find(')').ok_or("bad shape")?].split(',').filter_map(|t| t.trim().parse().ok()).collect();
    if dims.len() != 2 {
        return Err(format!("expected 2-D, got shape {dims:?}"));
    }
    let data = &bytes[start + hlen..];
    let values: Vec<f64> = if header.contains("'<f8'") {
        data.chunks_exact(8).map(|c| f64::from_le_bytes(c.try_into().expect("8 bytes"))).collect()
    } else if header.contains("'<f4'") {
        data.chunks_exact(4).map(|c| f32::from_le_bytes(c.try_into().expect("4 bytes")) as f64).collect()
    } else {
        return Err(format!("unsupported dtype in {header}"));
    };
    Matrix::new(dims[0], dims[1], values).map_err(|e| e.to_string())
}

/// Lower-case hex SHA-256.
pub fn sha256_hex(bytes: &[u8]) -> String {
    use sha2::Digest;
    sha2::Sha256::digest(bytes).iter().map(|b| format!("{b:02x}")).collect()
}
