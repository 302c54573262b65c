//! Dumps a model's manifold, its phoneme labels and the viseme samples as NPY files, for
//! looking at them with other tools: `cargo run --release -p triseme --example dump_model -- MODEL DIR`.

use std::path::PathBuf;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let [_, model, dir] = args.as_slice() else {
        return Err("usage: dump_model MODEL DIR".into());
    };
    let model = triseme::Model::load(&PathBuf::from(model))?;
    let dir = PathBuf::from(dir);
    std::fs::create_dir_all(&dir)?;
    let m = &model.manifold;
    triseme_formats::write_npy_f64(&dir.join("manifold.npy"), &[m.rows(), m.cols()], m.as_slice())?;
    let labels: Vec<String> = model.manifold_phonemes.iter().map(|p| p.to_string()).collect();
    std::fs::write(dir.join("manifold_phonemes.txt"), labels.join("\n"))?;
    for (p, s) in &model.viseme_samples {
        triseme_formats::write_npy_f64(
            &dir.join(format!("visemes_{p}.npy")),
            &[s.rows(), s.cols()],
            s.as_slice(),
        )?;
    }
    let curve: Vec<String> = model
        .thinning
        .curve_thresholds
        .iter()
        .zip(&model.thinning.curve_kept)
        .map(|(t, k)| format!("{t}\t{k}"))
        .collect();
    std::fs::write(dir.join("decay.tsv"), curve.join("\n"))?;
    let c = &model.star.centre;
    let mut axes = c.clone();
    for a in &model.star.axes {
        axes.extend(&a.extremity);
    }
    for a in &model.star.dropped {
        axes.extend(&a.extremity);
    }
    triseme_formats::write_npy_f64(&dir.join("star.npy"), &[axes.len() / c.len(), c.len()], &axes)?;
    Ok(())
}
