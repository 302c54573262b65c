//! Writes a corpus's 8-D lip vectors (all valid frames, and the kept ones after thinning at the
//! model's threshold) as NPY, for comparing embeddings with other tools:
//! `cargo run --release -p triseme --example dump_lips -- MODEL CORPUS DIR`.

use std::path::PathBuf;

use triseme_core::Matrix;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let [_, model, corpus, dir] = args.as_slice() else {
        return Err("usage: dump_lips MODEL CORPUS DIR".into());
    };
    let model = triseme::Model::load(&PathBuf::from(model))?;
    let config = model.config()?;
    let corpus = triseme::corpus::load(&PathBuf::from(corpus), &config.corpus, &|| {})?;
    let dir = PathBuf::from(dir);
    std::fs::create_dir_all(&dir)?;
    let mut rows = Vec::new();
    let mut visemes = Vec::new();
    for u in &corpus.utterances {
        let frames = u.landmarks.frames();
        for seg in u.phones.segments() {
            let f = triseme_selection::timing::nearest_frame(seg.start, config.corpus.fps, frames);
            visemes.push(format!("{}\t{}", rows.len() + f, seg.phoneme));
        }
        let r = model.registrar.register_named(&u.name, &u.landmarks)?;
        for t in 0..r.frames.frames() {
            let f = r.frames.frame(t);
            let v: Vec<f64> =
                model.lip_region.iter().flat_map(|&i| (0..3).map(move |k| f64::from(f[3 * i + k]))).collect();
            rows.push(model.lip_pca.try_project(&v)?);
        }
    }
    std::fs::write(dir.join("visemes.tsv"), visemes.join("\n"))?;
    let all = Matrix::from_rows(&rows);
    triseme_formats::write_npy_f64(&dir.join("lips_all.npy"), &[all.rows(), all.cols()], all.as_slice())?;
    let thin = triseme_lle::thin(&all, model.thinning.threshold)?;
    let kept = thin.kept_points(&all);
    triseme_formats::write_npy_f64(&dir.join("lips_kept.npy"), &[kept.rows(), kept.cols()], kept.as_slice())?;
    println!("{} frames, {} kept", all.rows(), kept.rows());
    Ok(())
}
