//! Wavefront OBJ topology: vertex positions and triangles (polygons are fan-triangulated).
//! Texture coordinates, normals, groups, smoothing and materials are ignored.

use std::fmt::Write as _;
use std::io::Write;
use std::path::Path;

use crate::{FormatError, FormatErrorKind, MEMORY_ORIGIN, atomic, text};

/// A triangle mesh: vertex positions and 0-based vertex-index triples.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Mesh {
    /// Vertex positions.
    pub vertices: Vec<[f64; 3]>,
    /// Triangles as 0-based indices into `vertices`.
    pub triangles: Vec<[u32; 3]>,
}

/// Statements that are read but carry nothing a [`Mesh`] holds.
const IGNORED: &[&str] = &["vt", "vn", "vp", "o", "g", "s", "usemtl", "mtllib", "l", "p"];

/// Reads an OBJ file.
pub fn read_obj(path: &Path) -> Result<Mesh, FormatError> {
    let bytes = crate::limits::read_capped(path, crate::limits::MAX_TEXT_BYTES, "text")?;
    parse_obj(&bytes, &path.display().to_string())
}

/// Parses OBJ text.
///
/// * `v x y z [w]` (or `v x y z r g b [a]` with vertex colours): the first three numbers are
///   the position, which must be finite; the rest are ignored.
/// * `f` with 3 or more vertex references `a`, `a/b`, `a/b/c` or `a//c`: `a` is a 1-based index
///   into the vertices defined so far, or negative to count back from the last one (`-1`);
///   0 and out-of-range indices are errors naming the index. Polygons are fan-triangulated
///   (`a b c d` → `a b c`, `a c d`); `b` and `c` are checked to be integers but not used.
/// * `vt vn vp o g s usemtl mtllib l p`, comments (`#`) and blank lines are ignored; any other
///   statement is an error.
pub fn parse_obj(bytes: &[u8], origin: &str) -> Result<Mesh, FormatError> {
    let text = text::decode(bytes, origin)?;
    let mut mesh = Mesh::default();
    for (line_no, raw_line) in text::lines(&text) {
        let line = raw_line.split('#').next().unwrap_or("").trim();
        let err = |kind| FormatError::new(origin, Some(line_no), kind);
        let mut fields = line.split_whitespace();
        let Some(keyword) = fields.next() else { continue };
        match keyword {
            "v" => {
                let values: Vec<&str> = fields.collect();
                let expected = || {
                    err(FormatErrorKind::Expected {
                        expected: "\"v <x> <y> <z> [w]\"".to_owned(),
                        found: line.to_owned(),
                    })
                };
                if !(3..=7).contains(&values.len()) {
                    return Err(expected());
                }
                let mut position = [0.0; 3];
                for (k, v) in values.iter().enumerate() {
                    let x: f64 = v.parse().map_err(|_| expected())?;
                    if k < 3 {
                        if !x.is_finite() {
                            let what = format!(
                                "vertex {} coordinate {}",
                                mesh.vertices.len() + 1,
                                ["x", "y", "z"][k]
                            );
                            return Err(err(FormatErrorKind::NonFinite { what, value: x }));
                        }
                        position[k] = x;
                    }
                }
                mesh.vertices.push(position);
            }
            "f" => {
                let refs: Vec<&str> = fields.collect();
                if refs.len() < 3 {
                    return Err(err(FormatErrorKind::FaceTooSmall { count: refs.len() }));
                }
                let mut face = Vec::with_capacity(refs.len());
                for r in refs {
                    let index = face_vertex(r).ok_or_else(|| {
                        err(FormatErrorKind::Expected {
                            expected:
                                "a face vertex \"a\", \"a/b\", \"a/b/c\" or \"a//c\" with integer indices"
                                    .to_owned(),
                            found: r.to_owned(),
                        })
                    })?;
                    face.push(resolve(index, mesh.vertices.len()).map_err(err)?);
                }
                for k in 1..face.len() - 1 {
                    mesh.triangles.push([face[0], face[k], face[k + 1]]);
                }
            }
            k if IGNORED.contains(&k) => {}
            other => {
                return Err(err(FormatErrorKind::Unsupported { detail: format!("OBJ statement {other:?}") }));
            }
        }
    }
    Ok(mesh)
}

/// The vertex index of a face reference, checking the syntax of the optional parts.
fn face_vertex(r: &str) -> Option<i64> {
    let parts: Vec<&str> = r.split('/').collect();
    let int = |s: &str| s.parse::<i64>().ok();
    match parts.as_slice() {
        [a] => int(a),
        [a, b] => int(b).and(int(a)),
        [a, b, c] => {
            if !b.is_empty() {
                int(b)?;
            }
            int(c).and(int(a))
        }
        _ => None,
    }
}

/// A 1-based (or negative, relative) OBJ index as a 0-based `u32`.
fn resolve(index: i64, defined: usize) -> Result<u32, FormatErrorKind> {
    let zero_based = if index > 0 {
        usize::try_from(index - 1).ok().filter(|&i| i < defined)
    } else if index < 0 {
        usize::try_from(index.unsigned_abs()).ok().and_then(|back| defined.checked_sub(back))
    } else {
        return Err(FormatErrorKind::FaceIndex { index, detail: "OBJ indices start at 1".to_owned() });
    };
    let i = zero_based.ok_or_else(|| FormatErrorKind::FaceIndex {
        index,
        detail: format!("out of range, {defined} vertices defined so far"),
    })?;
    u32::try_from(i)
        .map_err(|_| FormatErrorKind::FaceIndex { index, detail: "beyond u32 vertex indices".to_owned() })
}

/// Writes `mesh` as OBJ to `path` atomically.
pub fn write_obj(path: &Path, mesh: &Mesh) -> Result<(), FormatError> {
    write_obj_with_vertices(path, mesh, &mesh.vertices)
}

/// Writes `mesh` as OBJ to `w`.
pub fn write_obj_to(w: &mut dyn Write, mesh: &Mesh) -> Result<(), FormatError> {
    write_obj_with_vertices_to(w, mesh, &mesh.vertices)
}

/// Writes the faces of `mesh` with other vertex positions (one frame of an animation, for OBJ
/// sequences) to `path` atomically. `vertices` must have as many entries as `mesh.vertices`.
pub fn write_obj_with_vertices(path: &Path, mesh: &Mesh, vertices: &[[f64; 3]]) -> Result<(), FormatError> {
    let origin = path.display().to_string();
    let text = obj_text(mesh, vertices).map_err(|e| e.with_origin(&origin))?;
    atomic::write_with(path, |w| w.write_all(text.as_bytes())).map_err(|e| FormatError::io(path, e))
}

/// Like [`write_obj_with_vertices`], to a writer.
pub fn write_obj_with_vertices_to(
    w: &mut dyn Write,
    mesh: &Mesh,
    vertices: &[[f64; 3]],
) -> Result<(), FormatError> {
    let text = obj_text(mesh, vertices)?;
    w.write_all(text.as_bytes()).map_err(FormatError::from)
}

fn obj_text(mesh: &Mesh, vertices: &[[f64; 3]]) -> Result<String, FormatError> {
    let fail =
        |detail: String| FormatError::new(MEMORY_ORIGIN, None, FormatErrorKind::Unrepresentable { detail });
    if vertices.len() != mesh.vertices.len() {
        return Err(fail(format!(
            "{} vertex positions for a mesh of {} vertices",
            vertices.len(),
            mesh.vertices.len()
        )));
    }
    let mut out = String::with_capacity(vertices.len() * 40 + mesh.triangles.len() * 20);
    for (i, v) in vertices.iter().enumerate() {
        if v.iter().any(|x| !x.is_finite()) {
            return Err(fail(format!("vertex {} with non-finite position {v:?}", i + 1)));
        }
        let _ = writeln!(out, "v {} {} {}", v[0], v[1], v[2]);
    }
    for (t, tri) in mesh.triangles.iter().enumerate() {
        if let Some(&bad) = tri.iter().find(|&&i| i as usize >= vertices.len()) {
            return Err(fail(format!(
                "triangle {t} with vertex index {bad} (0-based) of {} vertices",
                vertices.len()
            )));
        }
        let _ = writeln!(out, "f {} {} {}", tri[0] + 1, tri[1] + 1, tri[2] + 1);
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn face_reference_forms() {
        assert_eq!(face_vertex("3"), Some(3));
        assert_eq!(face_vertex("3/4"), Some(3));
        assert_eq!(face_vertex("3/4/5"), Some(3));
        assert_eq!(face_vertex("3//5"), Some(3));
        assert_eq!(face_vertex("-2//5"), Some(-2));
        assert_eq!(face_vertex("3/"), None);
        assert_eq!(face_vertex("3/x/5"), None);
        assert_eq!(face_vertex("3/4/5/6"), None);
        assert_eq!(face_vertex("a"), None);
    }

    #[test]
    fn relative_indices() {
        assert_eq!(resolve(-1, 4).ok(), Some(3));
        assert_eq!(resolve(-4, 4).ok(), Some(0));
        assert_eq!(resolve(4, 4).ok(), Some(3));
        assert!(resolve(-5, 4).is_err());
        assert!(resolve(5, 4).is_err());
        assert!(resolve(0, 4).is_err());
        assert!(resolve(i64::MIN, 4).is_err());
    }
}
