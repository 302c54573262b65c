//! Rendered previews (`triseme render`, `triseme demo`): a software-rendered shaded face mesh,
//! frontal and profile, optionally beside the ground truth, as an animated GIF or a folder of
//! PNGs.

use std::path::Path;

use triseme_core::LandmarkSeq;
use triseme_render::{Convention, Layout, RenderInput, RenderOptions};

use crate::Error;

fn render_error(e: triseme_render::RenderError) -> Error {
    Error::Insufficient(format!("preview: {e}"))
}

/// The coordinate convention of a model's aligned frame (pixel-like, y down, smaller z nearer).
pub const ALIGNED: Convention = Convention { scale: [1.0, -1.0, -1.0] };

/// Renders `animation` (with `truth` beside it, if given) with the mesh `triangles` and writes a
/// GIF (`.gif`) or a folder of PNGs (any other path) at `fps`.
pub fn write(
    triangles: &[[u32; 3]],
    animation: &LandmarkSeq,
    truth: Option<&LandmarkSeq>,
    convention: Convention,
    fps: f64,
    path: &Path,
) -> Result<(), Error> {
    let triangles: Vec<[usize; 3]> = triangles.iter().map(|t| t.map(|i| i as usize)).collect();
    let options = RenderOptions {
        convention,
        drop_within: triseme_render::mediapipe::OPENINGS.to_vec(),
        layout: Layout::TruthBelow,
        ..RenderOptions::default()
    };
    let frames =
        triseme_render::render_frames(&RenderInput { triangles: &triangles, animation, truth, options })
            .map_err(render_error)?;
    if path.extension().is_some_and(|e| e.eq_ignore_ascii_case("gif")) {
        triseme_render::write_gif(path, &frames, fps.min(50.0)).map_err(render_error)?;
    } else {
        triseme_render::write_png_folder(path, &frames).map_err(render_error)?;
    }
    Ok(())
}
