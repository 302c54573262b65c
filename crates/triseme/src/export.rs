//! Writing synthesised animations, chosen by the output's extension:
//! `.npy` (`(T, P, 3)` float32 landmarks in the corpus's coordinate convention), `.csv` (face
//! coefficients), `.glb` (glTF 2.0: the mean mesh with the face basis as morph targets and the
//! coefficients as a weight animation), or a directory (an OBJ per frame).
//!
//! glTF convention: metres, `+y` up, `+z` towards the viewer. The model's aligned frame is in
//! pixel-like units with `y` down and smaller `z` nearer the camera, so a point maps to
//! `METRES_PER_PIXEL · (x − cx, −(y − cy), −(z − cz))` about the mean face's centroid `c`;
//! the scale makes GRID's ~103 px wide face about 15 cm wide, like MediaPipe's canonical model.

use std::path::Path;

use triseme_core::Animation;
use triseme_formats::{ExportFormat, GlbExporter};

use crate::{Error, Model};

/// Metres per pixel of the aligned frame in `.glb` output.
pub const METRES_PER_PIXEL: f64 = 0.00145;

/// How an output path will be written.
pub fn format_of(path: &Path) -> Option<ExportFormat> {
    ExportFormat::from_path(path)
}

/// The `.glb` exporter for `model`: its mean face and face basis in glTF's convention.
pub fn glb_exporter(model: &Model) -> Result<GlbExporter, Error> {
    let mut triangles = model.triangles.clone().ok_or_else(|| {
        Error::Insufficient(
            "the model has no mesh topology (build it from a corpus with face_topology.obj) so it cannot write .glb".into(),
        )
    })?;
    if model.points == 468 {
        // MediaPipe FaceMesh: drop the triangles that close the mouth and eyes, so they open.
        let t: Vec<[usize; 3]> = triangles.iter().map(|t| t.map(|i| i as usize)).collect();
        triangles = triseme_core::mesh::drop_triangles_within(&t, &triseme_core::mesh::mediapipe::OPENINGS)
            .into_iter()
            .map(|t| t.map(|i| i as u32))
            .collect();
    }
    let p = model.points;
    let mut centroid = [0.0f64; 3];
    for v in model.mean_face.chunks_exact(3) {
        for k in 0..3 {
            centroid[k] += v[k] / p as f64;
        }
    }
    let sign = [1.0, -1.0, -1.0];
    let mean: Vec<[f32; 3]> = model
        .mean_face
        .chunks_exact(3)
        .map(|v| std::array::from_fn(|k| (sign[k] * METRES_PER_PIXEL * (v[k] - centroid[k])) as f32))
        .collect();
    let k = model.face_pca.components();
    let mut targets = Vec::with_capacity(k);
    for j in 0..k {
        let component = model.face_pca.component(j);
        let mut target = vec![[0.0f32; 3]; p];
        for (r, &point) in model.face_region.iter().enumerate() {
            for c in 0..3 {
                target[point][c] = (sign[c] * METRES_PER_PIXEL * component[3 * r + c]) as f32;
            }
        }
        targets.push(target);
    }
    Ok(GlbExporter {
        mean,
        triangles,
        targets,
        target_names: (1..=k).map(|j| format!("pc{j}")).collect(),
        name: Some("triseme face".into()),
    })
}

/// The animation's frames in the corpus's coordinate convention (what `.npy` output holds).
pub fn to_corpus_convention(model: &Model, animation: &Animation) -> Result<Animation, Error> {
    let frames = &animation.frames;
    let mut data = Vec::with_capacity(frames.as_slice().len());
    for t in 0..frames.frames() {
        data.extend(model.registrar.to_corpus_frame(frames.frame(t), None)?);
    }
    let frames = triseme_core::LandmarkSeq::new(frames.frames(), frames.points(), data).expect("same shape");
    Ok(Animation { fps: animation.fps, frames, coefficients: animation.coefficients.clone() })
}

/// Writes `animation` (in the model's aligned frame) to `path`, by extension; a path without an
/// extension, or an existing directory, receives an OBJ sequence.
pub fn write(model: &Model, animation: &Animation, path: &Path) -> Result<(), Error> {
    if path.is_dir() || path.extension().is_none() {
        let triangles = model.triangles.as_deref().unwrap_or(&[]);
        let corpus = to_corpus_convention(model, animation)?;
        triseme_formats::write_obj_sequence(path, &corpus, triangles, "frame")?;
        return Ok(());
    }
    match format_of(path) {
        Some(ExportFormat::Npy) => {
            triseme_formats::write_animation_npy(path, &to_corpus_convention(model, animation)?)?
        }
        Some(ExportFormat::Csv) => triseme_formats::write_coefficients_csv(path, animation)?,
        Some(ExportFormat::Glb) => glb_exporter(model)?.write(path, animation)?,
        _ => {
            return Err(Error::Insufficient(format!(
                "{}: unknown output format (expected .npy, .csv, .glb, or a directory for an OBJ sequence)",
                path.display()
            )));
        }
    }
    Ok(())
}

/// Writes `animation` to `path` through any [`triseme_core::Exporter`], atomically (a temporary
/// file beside `path`, renamed into place only when the exporter succeeds). The animation is
/// handed over as synthesised, in the model's aligned frame ([`to_corpus_convention`] maps it
/// to the corpus's convention first where an exporter wants that).
pub fn write_with<E: triseme_core::Exporter>(
    exporter: &E,
    animation: &Animation,
    path: &Path,
) -> Result<(), Error> {
    let mut failure: Option<String> = None;
    let written = triseme_formats::atomic::write_with(path, |w| {
        exporter.export(animation, w).map_err(|e| {
            let message = e.to_string();
            failure = Some(message.clone());
            std::io::Error::other(message)
        })
    });
    match (written, failure) {
        (Ok(()), _) => Ok(()),
        (Err(_), Some(message)) => {
            Err(Error::Stage { stage: "exporter", name: path.display().to_string(), message })
        }
        (Err(source), None) => Err(Error::Insufficient(format!("writing {}: {source}", path.display()))),
    }
}
