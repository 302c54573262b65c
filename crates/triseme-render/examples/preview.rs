//! Renders a bundled GRID utterance (against a second one as "truth") to a GIF and a PNG
//! folder, to look at the output: `cargo run -p triseme-render --release --example preview -- OUT_DIR [UTT] [TRUTH_UTT]`.

#[path = "../tests/it/support.rs"]
mod support;

use std::path::PathBuf;
use std::time::Instant;

use triseme_render::{RenderInput, RenderOptions, mediapipe, render_frames, write_gif, write_png_folder};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let out = PathBuf::from(args.next().ok_or("usage: preview OUT_DIR [UTT] [TRUTH_UTT]")?);
    let utt = args.next().unwrap_or_else(|| "bbal7s".into());
    let truth = args.next().map(|u| support::utterance(&u));
    let seq = support::utterance(&utt);
    let (_, tris) = support::canonical_face();
    let options = RenderOptions { drop_within: mediapipe::OPENINGS.to_vec(), ..RenderOptions::default() };
    let t0 = Instant::now();
    let frames =
        render_frames(&RenderInput { triangles: &tris, animation: &seq, truth: truth.as_ref(), options })?;
    let t1 = Instant::now();
    std::fs::create_dir_all(&out)?;
    write_gif(&out.join("preview.gif"), &frames, 25.0)?;
    let t2 = Instant::now();
    write_png_folder(&out.join("frames"), &frames)?;
    let t3 = Instant::now();
    println!(
        "{} frames of {}x{}: render {:.3} s, GIF {:.3} s ({} bytes), PNG folder {:.3} s",
        frames.len(),
        frames[0].width(),
        frames[0].height(),
        (t1 - t0).as_secs_f64(),
        (t2 - t1).as_secs_f64(),
        std::fs::metadata(out.join("preview.gif"))?.len(),
        (t3 - t2).as_secs_f64()
    );
    Ok(())
}
