//! NPY: every dtype and rank round trips, numpy's exact header layout, each header error,
//! and the memory bound.

use half::f16;
use triseme_formats::{
    FormatErrorKind, NpyArray, NpyData, NpyDtype, parse_npy, parse_npy_landmarks, read_npy,
    read_npy_landmarks, read_npy_matrix, write_npy, write_npy_f16, write_npy_f16_to, write_npy_f32,
    write_npy_f32_to, write_npy_f64,
};

use crate::{expect_err, fixture_dir};

/// A raw file with the given version, header dict text and data bytes (header padded like numpy's).
fn raw(major: u8, dict: &str, data: &[u8]) -> Vec<u8> {
    let len_bytes = if major == 1 { 2 } else { 4 };
    let mut header = dict.as_bytes().to_vec();
    while !(8 + len_bytes + header.len() + 1).is_multiple_of(64) {
        header.push(b' ');
    }
    header.push(b'\n');
    let mut out = b"\x93NUMPY".to_vec();
    out.extend_from_slice(&[major, 0]);
    if major == 1 {
        out.extend_from_slice(&(header.len() as u16).to_le_bytes());
    } else {
        out.extend_from_slice(&(header.len() as u32).to_le_bytes());
    }
    out.extend_from_slice(&header);
    out.extend_from_slice(data);
    out
}

fn f32_bytes(v: &[f32]) -> Vec<u8> {
    v.iter().flat_map(|x| x.to_le_bytes()).collect()
}

#[test]
fn round_trip_every_dtype_and_rank() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("a.npy");
    let shapes: [&[usize]; 5] = [&[], &[7], &[2, 3], &[2, 0, 4], &[3, 2, 3]];
    for shape in shapes {
        let n: usize = shape.iter().product();
        let f64s: Vec<f64> = (0..n).map(|i| i as f64 * 0.25 - 1.0).collect();
        let f32s: Vec<f32> = f64s.iter().map(|&x| x as f32).collect();
        let f16s: Vec<f16> = f64s.iter().map(|&x| f16::from_f64(x)).collect();
        write_npy_f64(&path, shape, &f64s).unwrap();
        assert_eq!(
            read_npy(&path).unwrap(),
            NpyArray { shape: shape.to_vec(), data: NpyData::F64(f64s.clone()) }
        );
        write_npy_f32(&path, shape, &f32s).unwrap();
        assert_eq!(
            read_npy(&path).unwrap(),
            NpyArray { shape: shape.to_vec(), data: NpyData::F32(f32s.clone()) }
        );
        write_npy_f16(&path, shape, &f16s).unwrap();
        let back = read_npy(&path).unwrap();
        assert_eq!(back.dtype(), NpyDtype::F16);
        assert_eq!(back.to_f64_vec(), f64s, "quarter steps are exact in f16");
        assert_eq!(
            std::fs::metadata(&path).unwrap().len() % 64,
            (n as u64 * 2) % 64,
            "data starts 64-aligned"
        );
    }
    let arr = NpyArray::new(vec![2, 2], NpyData::F32(vec![1.0, f32::NAN, -0.0, f32::INFINITY])).unwrap();
    write_npy(&path, &arr).unwrap();
    let back = read_npy(&path).unwrap();
    let NpyData::F32(v) = &back.data else { panic!("f32 expected") };
    assert!(v[1].is_nan() && v[2].to_bits() == (-0.0f32).to_bits() && v[3] == f32::INFINITY);
}

#[test]
fn fixture_rewrites_byte_identically() {
    let path = fixture_dir().join("utterances/bbal7s.npy");
    let bytes = std::fs::read(&path).unwrap();
    let arr = parse_npy(&bytes, "bbal7s.npy").unwrap();
    assert_eq!(arr.shape, [75, 468, 3]);
    let mut out = Vec::new();
    let NpyData::F16(v) = &arr.data else { panic!("f16 expected") };
    write_npy_f16_to(&mut out, &arr.shape, v).unwrap();
    assert!(out == bytes, "numpy.save layout reproduced");
}

#[test]
fn versions_2_and_3_and_native_order() {
    let data = f32_bytes(&[1.0, 2.0]);
    for major in [2, 3] {
        let a =
            parse_npy(&raw(major, "{'descr': '<f4', 'fortran_order': False, 'shape': (2,), }", &data), "t")
                .unwrap();
        assert_eq!(a.data, NpyData::F32(vec![1.0, 2.0]));
    }
    // Version 3 headers are UTF-8; double quotes and Python 2 long integers are accepted too.
    let a =
        parse_npy(&raw(3, "{\"descr\": \"=f4\", \"shape\": (2L,), \"fortran_order\": False}", &data), "t")
            .unwrap();
    assert_eq!(a.shape, [2]);
}

#[test]
fn conversions_to_landmarks_and_matrices() {
    let mut out = Vec::new();
    write_npy_f32_to(&mut out, &[2, 2, 3], &(0..12).map(|i| i as f32).collect::<Vec<_>>()).unwrap();
    let seq = parse_npy_landmarks(&out, "l.npy").unwrap();
    assert_eq!((seq.frames(), seq.points()), (2, 2));
    assert_eq!(seq.point(1, 1), [9.0, 10.0, 11.0]);
    let e = parse_npy(&out, "l.npy").unwrap().into_matrix().unwrap_err();
    assert!(matches!(&e.kind, FormatErrorKind::Shape { shape, .. } if shape == &[2, 2, 3]), "{e}");

    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("m.npy");
    write_npy_f32(&path, &[2, 3], &[1.0, 2.0, 3.0, 4.0, 5.0, 6.0]).unwrap();
    let m = read_npy_matrix(&path).unwrap();
    assert_eq!((m.rows(), m.cols(), m.get(1, 2)), (2, 3, 6.0));
    let e = read_npy_landmarks(&path).unwrap_err();
    assert!(matches!(&e.kind, FormatErrorKind::Shape { .. }), "{e}");
    assert_eq!(e.origin, path.display().to_string(), "conversion errors name the file");
}

#[test]
fn writer_checks_the_shape_and_leaves_no_file() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("bad.npy");
    let e = write_npy_f32(&path, &[2, 3], &[1.0; 5]).unwrap_err();
    assert!(matches!(&e.kind, FormatErrorKind::Shape { shape, .. } if shape == &[2, 3]), "{e}");
    assert!(!path.exists());
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 0, "no temporary file left behind");
}

#[test]
fn malformed_headers() {
    let ok_data = f32_bytes(&[1.0, 2.0]);
    let check = |bytes: Vec<u8>, pred: &dyn Fn(&FormatErrorKind) -> bool| {
        expect_err(parse_npy(&bytes, "t.npy"), None, pred)
    };
    check(
        b"PK\x03\x04 not numpy".to_vec(),
        &|k| matches!(k, FormatErrorKind::NpyMagic { found } if found == "PK\\x03\\x04 n"),
    );
    // Shown once escaped, not escaped again by `{:?}`.
    let e = parse_npy(b"PK\x03\x04 not numpy", "t.npy").unwrap_err();
    assert_eq!(e.to_string(), "t.npy: not an NPY file: bad magic \"PK\\x03\\x04 n\"");
    check(b"\x93NUM".to_vec(), &|k| matches!(k, FormatErrorKind::UnexpectedEof { .. }));
    let mut v4 = raw(1, "{'descr': '<f4', 'fortran_order': False, 'shape': (2,), }", &ok_data);
    v4[6] = 4;
    check(v4, &|k| matches!(k, FormatErrorKind::UnsupportedVersion { found, .. } if found == "4.0"));
    check(
        raw(1, "{'descr': '>f4', 'fortran_order': False, 'shape': (2,), }", &ok_data),
        &|k| matches!(k, FormatErrorKind::NpyDtype { descr, detail } if descr == ">f4" && detail.contains("big-endian")),
    );
    check(
        raw(1, "{'descr': '<i4', 'fortran_order': False, 'shape': (2,), }", &ok_data),
        &|k| matches!(k, FormatErrorKind::NpyDtype { descr, .. } if descr == "<i4"),
    );
    check(
        raw(1, "{'descr': '|f4', 'fortran_order': False, 'shape': (2,), }", &ok_data),
        &|k| matches!(k, FormatErrorKind::NpyDtype { detail, .. } if detail.contains("ambiguous")),
    );
    check(
        raw(1, "{'descr': [('a', '<f4')], 'fortran_order': False, 'shape': (2,), }", &ok_data),
        &|k| matches!(k, FormatErrorKind::NpyDtype { detail, .. } if detail.contains("structured")),
    );
    check(raw(1, "{'descr': '<f4', 'fortran_order': True, 'shape': (2,), }", &ok_data), &|k| {
        matches!(k, FormatErrorKind::NpyFortranOrder)
    });
    check(
        raw(1, "['descr', '<f4']", &ok_data),
        &|k| matches!(k, FormatErrorKind::NpyHeader { detail } if detail.starts_with("not a dict")),
    );
    check(
        raw(1, "{'descr': '<f4', 'shape': (2,), }", &ok_data),
        &|k| matches!(k, FormatErrorKind::NpyHeader { detail } if detail == "missing key \"fortran_order\""),
    );
    check(
        raw(1, "{'descr': '<f4', 'fortran_order': False, 'shape': (2,), 'extra': 1}", &ok_data),
        &|k| matches!(k, FormatErrorKind::NpyHeader { detail } if detail.contains("unexpected key \"extra\"")),
    );
    check(
        raw(1, "{'descr': '<f4', 'fortran_order': False, 'shape': (2, -1), }", &ok_data),
        &|k| matches!(k, FormatErrorKind::NpyHeader { detail } if detail.contains("negative")),
    );
    check(
        raw(1, "{'descr': '<f4', 'fortran_order': False, 'shape': [2], }", &ok_data),
        &|k| matches!(k, FormatErrorKind::NpyHeader { detail } if detail.contains("not a tuple")),
    );
    check(
        raw(1, "{'descr': '<f4', 'fortran_order': False, 'shape': (2,) } trailing", &ok_data),
        &|k| matches!(k, FormatErrorKind::NpyHeader { detail } if detail.contains("after the dict")),
    );
    check(
        raw(
            1,
            &format!(
                "{{'descr': '<f4', 'fortran_order': False, 'shape': {}2{}, }}",
                "(".repeat(50),
                ")".repeat(50)
            ),
            &ok_data,
        ),
        &|k| matches!(k, FormatErrorKind::NpyHeader { detail } if detail.contains("nested too deeply")),
    );
    let mut long_header = raw(1, "{'descr': '<f4', 'fortran_order': False, 'shape': (2,), }", &ok_data);
    long_header[8..10].copy_from_slice(&60_000u16.to_le_bytes());
    check(
        long_header,
        &|k| matches!(k, FormatErrorKind::UnexpectedEof { expected } if expected.contains("60000 bytes")),
    );
}

#[test]
fn malformed_data_lengths() {
    let check = |bytes: Vec<u8>, pred: &dyn Fn(&FormatErrorKind) -> bool| {
        expect_err(parse_npy(&bytes, "t.npy"), None, pred)
    };
    let header = "{'descr': '<f4', 'fortran_order': False, 'shape': (3,), }";
    check(raw(1, header, &f32_bytes(&[1.0, 2.0])), &|k| {
        matches!(k, FormatErrorKind::NpyDataLength { expected: 12, actual: 8, .. })
    });
    check(raw(1, header, &f32_bytes(&[1.0, 2.0, 3.0, 4.0])), &|k| {
        matches!(k, FormatErrorKind::NpyDataLength { expected: 12, actual: 16, .. })
    });
    // A header claiming 2^40 elements fails on the length check, before any allocation.
    let huge = raw(1, "{'descr': '<f8', 'fortran_order': False, 'shape': (1099511627776,), }", &[0; 16]);
    let e = check(
        huge,
        &|k| matches!(k, FormatErrorKind::NpyDataLength { expected, actual: 16, .. } if *expected == 8 << 40),
    );
    assert!(e.to_string().contains("truncated"), "{e}");
    let overflow =
        raw(1, "{'descr': '<f8', 'fortran_order': False, 'shape': (1099511627776, 1099511627776), }", &[]);
    check(overflow, &|k| matches!(k, FormatErrorKind::ShapeOverflow { shape } if shape.len() == 2));
}
