//! Writes every figure, from small synthetic data, as PNG and SVG into a folder, to look at:
//! `cargo run -p triseme-plots --example gallery -- OUT_DIR`.

#[path = "../tests/it/data.rs"]
#[allow(dead_code)]
mod data;

use std::path::PathBuf;

use triseme_plots::Figure;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let out = PathBuf::from(std::env::args().nth(1).ok_or("usage: gallery OUT_DIR")?);
    let t0 = std::time::Instant::now();
    data::manifold().save_both(&out, "fig3_manifold")?;
    data::clusters().save_both(&out, "fig5_clusters")?;
    data::decay().save_both(&out, "fig4_decay")?;
    data::spreads().save_both(&out, "fig6_spreads")?;
    data::trajectories().save_both(&out, "fig2_trajectories")?;
    data::lines().save_both(&out, "lip_opening")?;
    println!("12 files in {:.3} s", t0.elapsed().as_secs_f64());
    Ok(())
}
