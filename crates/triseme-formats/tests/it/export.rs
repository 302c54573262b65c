//! Exporters of an `Animation`: NPY frames read back equal, the CSV's exact layout and its
//! values read back to the printed precision, OBJ sequences read back, the `.glb` exporter's
//! weights, every refusal, and same input → same bytes.

use std::path::Path;

use triseme_core::{Animation, Exporter, LandmarkSeq, Matrix};
use triseme_formats::gltf::keyframe_time;
use triseme_formats::{
    CsvExporter, ExportFormat, FormatErrorKind, GlbExporter, GlbScene, NpyData, NpyExporter, glb_bytes,
    obj_sequence_name, read_npy, read_obj, write_animation_npy, write_animation_npy_to,
    write_coefficients_csv, write_coefficients_csv_to, write_obj_sequence,
};

use crate::expect_err;
use crate::gltf::parse_glb;

const T: usize = 12;
const P: usize = 5;
const K: usize = 3;

/// `T` frames of `P` points and `K` coefficients of very different magnitudes.
fn animation() -> Animation {
    let data: Vec<f32> = (0..T * P * 3).map(|i| ((i as f32) * 0.37).sin() * 0.1 + 0.5).collect();
    let frames = LandmarkSeq::new(T, P, data).unwrap();
    let coefficients = Matrix::new(
        T,
        K,
        (0..T * K)
            .map(|i| {
                let (t, j) = ((i / K) as f64, (i % K) as i32);
                (t * 0.9 + f64::from(j)).cos()
                    * 10f64.powi(-2 * j)
                    * if (t as usize).is_multiple_of(3) { -1.0 } else { 1.0 }
            })
            .collect(),
    )
    .unwrap();
    Animation { fps: 25.0, frames, coefficients: Some(coefficients) }
}

/// Triangles over the `P` points (a fan).
const TRIANGLES: [[u32; 3]; 3] = [[0, 1, 2], [0, 2, 3], [0, 3, 4]];

fn no_files(dir: &Path) {
    let names: Vec<_> = std::fs::read_dir(dir).unwrap().map(|e| e.unwrap().file_name()).collect();
    assert!(names.is_empty(), "left behind: {names:?}");
}

#[test]
fn npy_holds_the_frames() {
    let anim = animation();
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("a.npy");
    write_animation_npy(&path, &anim).unwrap();
    let back = read_npy(&path).unwrap();
    assert_eq!(back.shape, [T, P, 3]);
    assert_eq!(back.data, NpyData::F32(anim.frames.as_slice().to_vec()));
    let mut mem = Vec::new();
    write_animation_npy_to(&mut mem, &anim).unwrap();
    assert_eq!(mem, std::fs::read(&path).unwrap());
    let mut via_trait = Vec::new();
    NpyExporter.export(&anim, &mut via_trait).unwrap();
    assert_eq!(via_trait, mem);
}

#[test]
fn npy_refuses_nan_frames() {
    let mut anim = animation();
    let mut data = anim.frames.clone().into_vec();
    data[(7 * P + 3) * 3 + 2] = f32::NAN;
    anim.frames = LandmarkSeq::new(T, P, data).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("a.npy");
    let e = expect_err(write_animation_npy(&path, &anim), None, |k| {
        matches!(k, FormatErrorKind::NonFinite { .. })
    });
    assert!(e.to_string().ends_with("frame 7 point 3 coordinate z (0-based) is not finite: NaN"), "{e}");
    assert!(e.to_string().starts_with(&path.display().to_string()), "{e}");
    no_files(dir.path());
}

#[test]
fn csv_layout_is_fixed() {
    let coefficients = Matrix::from_rows(&[[1.0, -0.00123456789, 0.0], [-0.0, 12345.678, 6.02214076e23]]);
    let anim = Animation {
        fps: 30.0,
        frames: LandmarkSeq::new(2, 0, vec![]).unwrap(),
        coefficients: Some(coefficients),
    };
    let mut out = Vec::new();
    write_coefficients_csv_to(&mut out, &anim).unwrap();
    assert_eq!(
        String::from_utf8(out).unwrap(),
        "frame,time,c1,c2,c3\n\
         0,0.016667,1.00000000e0,-1.23456789e-3,0.00000000e0\n\
         1,0.050000,-0.00000000e0,1.23456780e4,6.02214076e23\n"
    );
    let three = CsvExporter { digits: 3 }.render(&anim).unwrap();
    assert_eq!(three.lines().nth(1), Some("0,0.016667,1.00e0,-1.23e-3,0.00e0"));
}

/// Parses the CSV: (frame, time, coefficients) per line, after checking the header.
fn parse_csv(text: &str, k: usize) -> Vec<(usize, f64, Vec<f64>)> {
    let mut lines = text.lines();
    let header: Vec<String> =
        ["frame".to_owned(), "time".to_owned()].into_iter().chain((1..=k).map(|j| format!("c{j}"))).collect();
    assert_eq!(lines.next(), Some(header.join(",").as_str()));
    lines
        .map(|l| {
            let f: Vec<&str> = l.split(',').collect();
            assert_eq!(f.len(), k + 2, "{l}");
            (
                f[0].parse().unwrap(),
                f[1].parse().unwrap(),
                f[2..].iter().map(|x| x.parse().unwrap()).collect(),
            )
        })
        .collect()
}

#[test]
fn csv_reads_back_to_the_printed_precision() {
    let anim = animation();
    let c = anim.coefficients.as_ref().unwrap();
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("c.csv");
    write_coefficients_csv(&path, &anim).unwrap();
    let text = std::fs::read_to_string(&path).unwrap();
    let rows = parse_csv(&text, K);
    assert_eq!(rows.len(), T);
    for (n, (frame, time, values)) in rows.iter().enumerate() {
        assert_eq!(*frame, n);
        assert!((time - (n as f64 + 0.5) / 25.0).abs() <= 5e-7, "frame {n} time {time}");
        for (j, (&got, &want)) in values.iter().zip(c.row(n)).enumerate() {
            // 9 significant digits: relative error at most half a unit in the 9th digit.
            assert!((got - want).abs() <= 5e-9 * want.abs(), "frame {n} c{}: {got} vs {want}", j + 1);
        }
    }
    // Coefficients that are f32 values come back exactly at the default 9 digits.
    let mut single = anim.clone();
    for x in single.coefficients.as_mut().unwrap().as_mut_slice() {
        *x = f64::from(*x as f32);
    }
    let rows = parse_csv(&CsvExporter::default().render(&single).unwrap(), K);
    for (n, (_, _, values)) in rows.iter().enumerate() {
        let want = single.coefficients.as_ref().unwrap().row(n);
        let got: Vec<f32> = values.iter().map(|&x| x as f32).collect();
        assert_eq!(got, want.iter().map(|&x| x as f32).collect::<Vec<_>>(), "frame {n}");
    }
    // 17 digits recover every f64 exactly.
    let exact = CsvExporter { digits: 17 }.render(&anim).unwrap();
    for (n, (_, _, values)) in parse_csv(&exact, K).iter().enumerate() {
        assert_eq!(values.as_slice(), c.row(n));
    }
    let mut via_trait = Vec::new();
    CsvExporter::default().export(&anim, &mut via_trait).unwrap();
    assert_eq!(via_trait, text.as_bytes());
}

#[test]
fn csv_refusals() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("c.csv");
    let unrep = |k: &FormatErrorKind| matches!(k, FormatErrorKind::Unrepresentable { .. });

    let mut anim = animation();
    anim.coefficients = None;
    let e = expect_err(write_coefficients_csv(&path, &anim), None, unrep);
    assert!(e.to_string().contains("an animation without coefficients"), "{e}");

    let mut anim = animation();
    anim.coefficients.as_mut().unwrap().row_mut(4)[2] = f64::NEG_INFINITY;
    let e = expect_err(write_coefficients_csv(&path, &anim), None, |k| {
        matches!(k, FormatErrorKind::NonFinite { .. })
    });
    assert!(e.to_string().ends_with("coefficient 2 of frame 4 (0-based) is not finite: -inf"), "{e}");

    let mut anim = animation();
    anim.coefficients = Some(Matrix::zeros(T - 1, K));
    let e = expect_err(write_coefficients_csv(&path, &anim), None, |k| {
        matches!(k, FormatErrorKind::Shape { .. })
    });
    assert!(e.to_string().contains("coefficients for 11 frames of an animation of 12"), "{e}");

    let mut anim = animation();
    anim.fps = f64::NAN;
    expect_err(write_coefficients_csv(&path, &anim), None, |k| {
        matches!(k, FormatErrorKind::NonFinite { .. })
    });
    anim.fps = 0.0;
    expect_err(write_coefficients_csv(&path, &anim), None, unrep);

    let e = expect_err(CsvExporter { digits: 0 }.write(&path, &animation()), None, unrep);
    assert!(e.to_string().contains("0 significant digits"), "{e}");
    expect_err(CsvExporter { digits: 18 }.render(&animation()), None, unrep);
    no_files(dir.path());
}

#[test]
fn obj_sequence_reads_back() {
    let anim = animation();
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("nested/seq");
    let paths = write_obj_sequence(&out, &anim, &TRIANGLES, "utt").unwrap();
    assert_eq!(paths.len(), T);
    let mut names: Vec<String> =
        std::fs::read_dir(&out).unwrap().map(|e| e.unwrap().file_name().into_string().unwrap()).collect();
    names.sort();
    let expected: Vec<String> = (0..T).map(|t| format!("utt_{t:04}.obj")).collect();
    assert_eq!(names, expected);
    for (t, path) in paths.iter().enumerate() {
        assert_eq!(path, &out.join(obj_sequence_name("utt", t, T)));
        let text = std::fs::read_to_string(path).unwrap();
        let time = format!("{:.6}", keyframe_time(t, 25.0));
        assert_eq!(
            text.lines().next().unwrap(),
            format!("# triseme OBJ sequence: frame {t} of {T}, t = {time} s")
        );
        let mesh = read_obj(path).unwrap();
        assert_eq!(mesh.triangles, TRIANGLES);
        assert_eq!(mesh.vertices.len(), P);
        for (p, v) in mesh.vertices.iter().enumerate() {
            // Shortest round-trip f32 text: the f32 value comes back exactly.
            assert_eq!(v.map(|x| x as f32), anim.frames.point(t, p), "frame {t} point {p}");
        }
    }
    // Writing again gives the same bytes.
    let first: Vec<Vec<u8>> = paths.iter().map(|p| std::fs::read(p).unwrap()).collect();
    write_obj_sequence(&out, &anim, &TRIANGLES, "utt").unwrap();
    let second: Vec<Vec<u8>> = paths.iter().map(|p| std::fs::read(p).unwrap()).collect();
    assert_eq!(first, second);
}

#[test]
fn obj_sequence_refusals() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("seq");
    let unrep = |k: &FormatErrorKind| matches!(k, FormatErrorKind::Unrepresentable { .. });
    for prefix in ["", "a/b", "..", "a\\b"] {
        let e = expect_err(write_obj_sequence(&out, &animation(), &TRIANGLES, prefix), None, unrep);
        assert!(e.to_string().contains(&format!("prefix {prefix:?}")), "{e}");
    }
    let e = expect_err(write_obj_sequence(&out, &animation(), &[[0, 1, 5]], "f"), None, |k| {
        matches!(k, FormatErrorKind::FaceIndex { index: 5, .. })
    });
    assert!(e.to_string().contains("triangle 0 corner 2 (0-based) is out of range for 5 points"), "{e}");
    let mut anim = animation();
    let mut data = anim.frames.clone().into_vec();
    data[(T - 1) * P * 3] = f32::INFINITY;
    anim.frames = LandmarkSeq::new(T, P, data).unwrap();
    let e = expect_err(write_obj_sequence(&out, &anim, &TRIANGLES, "f"), None, |k| {
        matches!(k, FormatErrorKind::NonFinite { .. })
    });
    assert!(e.to_string().starts_with(&out.display().to_string()), "{e}");
    assert!(e.to_string().contains("frame 11 point 0 coordinate x"), "{e}");
    // Checked before anything is written: not even the folder exists.
    assert!(!out.exists());
    no_files(dir.path());
}

/// A `GlbExporter` for the animation's `K` coefficients over a 5-point fan.
fn glb_exporter() -> GlbExporter {
    let mean: Vec<[f32; 3]> =
        vec![[0.0, 0.0, 0.0], [0.1, 0.0, 0.0], [0.1, 0.1, 0.0], [0.0, 0.1, 0.0], [-0.1, 0.05, 0.0]];
    GlbExporter {
        targets: (0..K).map(|k| (0..P).map(|p| [0.0, 0.001 * (p + k) as f32, 0.0]).collect()).collect(),
        target_names: (1..=K).map(|k| format!("pc{k}")).collect(),
        mean,
        triangles: TRIANGLES.to_vec(),
        name: Some("fan".into()),
    }
}

#[test]
fn glb_exporter_drives_targets_with_the_coefficients() {
    let anim = animation();
    let exporter = glb_exporter();
    let bytes = exporter.glb_bytes(&anim).unwrap();
    let weights: Vec<f32> =
        anim.coefficients.as_ref().unwrap().as_slice().iter().map(|&x| x as f32).collect();
    assert_eq!(exporter.weights(&anim).unwrap(), weights);
    let scene = GlbScene {
        positions: &exporter.mean,
        triangles: &exporter.triangles,
        targets: &exporter.targets,
        target_names: &exporter.target_names,
        weights: &weights,
        fps: 25.0,
        name: Some("fan"),
    };
    assert_eq!(bytes, glb_bytes(&scene).unwrap());
    let glb = parse_glb(&bytes);
    let sampler = &glb.json["animations"][0]["samplers"][0];
    let count = |a: &serde_json::Value| glb.json["accessors"][a.as_u64().unwrap() as usize]["count"].clone();
    assert_eq!(count(&sampler["input"]), T);
    assert_eq!(count(&sampler["output"]), T * K);

    let mut via_trait = Vec::new();
    exporter.export(&anim, &mut via_trait).unwrap();
    assert_eq!(via_trait, bytes);
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("a.glb");
    exporter.write(&path, &anim).unwrap();
    assert_eq!(std::fs::read(&path).unwrap(), bytes);
    assert_eq!(exporter.glb_bytes(&animation()).unwrap(), bytes, "same input, same bytes");
}

#[test]
fn glb_exporter_refusals() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("a.glb");
    let exporter = glb_exporter();
    let mut anim = animation();
    anim.coefficients = Some(Matrix::zeros(T, K + 1));
    let e = expect_err(exporter.write(&path, &anim), None, |k| matches!(k, FormatErrorKind::Shape { .. }));
    assert!(e.to_string().contains("4 coefficients per frame for 3 morph targets"), "{e}");
    let mut anim = animation();
    anim.coefficients.as_mut().unwrap().row_mut(2)[1] = 1e300;
    let e =
        expect_err(exporter.write(&path, &anim), None, |k| matches!(k, FormatErrorKind::NonFinite { .. }));
    assert!(e.to_string().contains("coefficient 1 of frame 2 as f32 is not finite: inf"), "{e}");
    let mut anim = animation();
    anim.coefficients = None;
    expect_err(exporter.write(&path, &anim), None, |k| matches!(k, FormatErrorKind::Unrepresentable { .. }));
    let mut bad = glb_exporter();
    bad.triangles[1][0] = 99;
    expect_err(bad.write(&path, &animation()), None, |k| {
        matches!(k, FormatErrorKind::FaceIndex { index: 99, .. })
    });
    no_files(dir.path());
}

#[test]
fn formats_by_extension() {
    for (name, format) in
        [("x.npy", ExportFormat::Npy), ("x.CSV", ExportFormat::Csv), ("d/x.glb", ExportFormat::Glb)]
    {
        assert_eq!(ExportFormat::from_path(Path::new(name)), Some(format));
        assert!(name.to_ascii_lowercase().ends_with(format.extension()));
    }
    assert_eq!(ExportFormat::from_path(Path::new("x.obj")), None);
    assert_eq!(ExportFormat::from_path(Path::new("x")), None);
}

#[test]
fn an_obj_sequence_replaces_the_whole_folder_or_nothing() {
    let anim = animation();
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("seq");
    // A longer, older sequence: none of its extra frames survives a shorter one.
    std::fs::create_dir(&out).unwrap();
    for t in 0..(T + 5) {
        std::fs::write(out.join(format!("utt_{t:04}.obj")), "# old\n").unwrap();
    }
    write_obj_sequence(&out, &anim, &TRIANGLES, "utt").unwrap();
    let mut names: Vec<String> =
        std::fs::read_dir(&out).unwrap().map(|e| e.unwrap().file_name().into_string().unwrap()).collect();
    names.sort();
    assert_eq!(names, (0..T).map(|t| format!("utt_{t:04}.obj")).collect::<Vec<_>>());
    // Nothing but the folder is left beside it (no temporary or old folder).
    let beside: Vec<String> = std::fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .collect();
    assert_eq!(beside, ["seq"]);
    // A folder that holds anything but OBJ files is not an OBJ sequence: refused, untouched.
    let mine = dir.path().join("mine");
    std::fs::create_dir(&mine).unwrap();
    std::fs::write(mine.join("notes.txt"), "keep me").unwrap();
    let e = write_obj_sequence(&mine, &anim, &TRIANGLES, "utt").unwrap_err().to_string();
    assert_eq!(
        e,
        format!(
            "{}: cannot write an OBJ sequence over this folder: it holds \"notes.txt\", which is not an OBJ frame; give a new or empty folder",
            mine.display()
        )
    );
    assert_eq!(std::fs::read_to_string(mine.join("notes.txt")).unwrap(), "keep me");
    // A failure while writing (here: the temporary folder cannot be made) leaves the old one.
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        let ro = dir.path().join("ro");
        std::fs::create_dir(&ro).unwrap();
        let seq = ro.join("seq");
        write_obj_sequence(&seq, &anim, &TRIANGLES, "utt").unwrap();
        std::fs::set_permissions(&ro, std::fs::Permissions::from_mode(0o555)).unwrap();
        let shorter = triseme_core::Animation {
            fps: anim.fps,
            frames: triseme_core::LandmarkSeq::new(2, P, anim.frames.as_slice()[..2 * 3 * P].to_vec())
                .unwrap(),
            coefficients: None,
        };
        let failed = write_obj_sequence(&seq, &shorter, &TRIANGLES, "utt");
        std::fs::set_permissions(&ro, std::fs::Permissions::from_mode(0o755)).unwrap();
        // As root the permission does not stop the write; then it must have fully succeeded.
        let count = std::fs::read_dir(&seq).unwrap().count();
        if failed.is_err() {
            assert_eq!(count, T, "the old sequence is intact");
        } else {
            assert_eq!(count, 2);
        }
        assert_eq!(std::fs::read_dir(&ro).unwrap().count(), 1, "no temporary folder left");
    }
    assert!(!triseme_formats::atomic::in_flight().iter().any(|p| p.starts_with(dir.path())));
}
