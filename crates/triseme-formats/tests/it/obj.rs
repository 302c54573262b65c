//! OBJ: face reference forms, fan triangulation, ignored statements, errors, round trips.

use triseme_formats::{
    FormatErrorKind, Mesh, parse_obj, read_obj, write_obj, write_obj_to, write_obj_with_vertices,
};

use crate::expect_err;

const QUAD: &str = "# a unit square and a triangle\nmtllib x.mtl\no square\nv 0 0 0\nv 1 0 0 1.0\nv 1 1 0\nv 0 1 0 0.5 0.5 0.5\nvt 0 0\nvn 0 0 1\ng g1\ns off\nusemtl red\nf 1/1/1 2/1/1 3//1 4\nv 2 2 2\nf -3 -2 -1\n";

fn parse(text: &str) -> Result<Mesh, triseme_formats::FormatError> {
    parse_obj(text.as_bytes(), "m.obj")
}

#[test]
fn forms_fans_and_relative_indices() {
    let m = parse(QUAD).unwrap();
    assert_eq!(m.vertices.len(), 5);
    assert_eq!(m.vertices[4], [2.0, 2.0, 2.0]);
    assert_eq!(m.triangles, [[0, 1, 2], [0, 2, 3], [2, 3, 4]]);
}

#[test]
fn round_trip_and_other_positions() {
    let m = parse(QUAD).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("m.obj");
    write_obj(&path, &m).unwrap();
    assert_eq!(read_obj(&path).unwrap(), m);
    let moved: Vec<[f64; 3]> = m.vertices.iter().map(|v| [v[0] + 0.1, v[1], -v[2]]).collect();
    write_obj_with_vertices(&path, &m, &moved).unwrap();
    let back = read_obj(&path).unwrap();
    assert_eq!(back.vertices, moved);
    assert_eq!(back.triangles, m.triangles);
    let mut out = Vec::new();
    write_obj_to(&mut out, &m).unwrap();
    assert!(String::from_utf8(out).unwrap().starts_with("v 0 0 0\nv 1 0 0\n"));
}

#[test]
fn writer_refuses_bad_meshes() {
    let m = Mesh { vertices: vec![[0.0; 3]; 3], triangles: vec![[0, 1, 3]] };
    let e = write_obj_to(&mut Vec::new(), &m).unwrap_err();
    assert!(
        matches!(&e.kind, FormatErrorKind::Unrepresentable { detail } if detail.contains("vertex index 3")),
        "{e}"
    );
    let m = Mesh { vertices: vec![[0.0, f64::NAN, 0.0]], triangles: vec![] };
    assert!(write_obj_to(&mut Vec::new(), &m).is_err());
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("m.obj");
    let ok = Mesh { vertices: vec![[0.0; 3]; 3], triangles: vec![[0, 1, 2]] };
    let e = write_obj_with_vertices(&path, &ok, &[[0.0; 3]; 2]).unwrap_err();
    assert!(
        matches!(&e.kind, FormatErrorKind::Unrepresentable { detail } if detail.contains("2 vertex positions")),
        "{e}"
    );
    assert!(!path.exists());
}

#[test]
fn malformed_faces_and_numbers() {
    let base = "v 0 0 0\nv 1 0 0\nv 1 1 0\n";
    expect_err(
        parse(&format!("{base}f 1 2 5\n")),
        Some(4),
        |k| matches!(k, FormatErrorKind::FaceIndex { index: 5, detail } if detail.contains("3 vertices defined so far")),
    );
    expect_err(parse(&format!("{base}f 0 1 2\n")), Some(4), |k| {
        matches!(k, FormatErrorKind::FaceIndex { index: 0, .. })
    });
    expect_err(parse(&format!("{base}f 1 2 -4\n")), Some(4), |k| {
        matches!(k, FormatErrorKind::FaceIndex { index: -4, .. })
    });
    expect_err(parse(&format!("{base}f 1 2\n")), Some(4), |k| {
        matches!(k, FormatErrorKind::FaceTooSmall { count: 2 })
    });
    expect_err(
        parse(&format!("{base}f 1 2 3/x\n")),
        Some(4),
        |k| matches!(k, FormatErrorKind::Expected { found, .. } if found == "3/x"),
    );
    expect_err(
        parse("v 0 zero 0\n"),
        Some(1),
        |k| matches!(k, FormatErrorKind::Expected { found, .. } if found == "v 0 zero 0"),
    );
    expect_err(parse("v 0 0\n"), Some(1), |k| matches!(k, FormatErrorKind::Expected { .. }));
    expect_err(
        parse("v 0 0 inf\n"),
        Some(1),
        |k| matches!(k, FormatErrorKind::NonFinite { what, .. } if what == "vertex 1 coordinate z"),
    );
    expect_err(
        parse(&format!("{base}curv 0 1 2\n")),
        Some(4),
        |k| matches!(k, FormatErrorKind::Unsupported { detail } if detail.contains("curv")),
    );
}
