//! Writes the committed version-2 bundle fixture `crates/triseme/tests/data/model-v2.tsm`: a model
//! of the first 8 utterances (name order) of the bundled GRID subset, without a target predictor,
//! in the version-2 layout (`Model::to_bytes_v2`). It was written once, by the code of the commit
//! that added it, before the bundle became its own type; the test `bundle::a_committed_version_2_bundle_loads`
//! loads it. Rerunning this writes today's reading of a version-2 bundle, which is no longer a
//! test of old files: only do it to replace a fixture that was lost.
//!
//! `cargo run --release -p triseme --example write_v2_fixture -- OUT.tsm`, from the workspace root
//! (the bundle records the corpus path as given).

use std::path::{Path, PathBuf};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let [_, out] = args.as_slice() else {
        return Err("usage: write_v2_fixture OUT.tsm".into());
    };
    let mut config = triseme::BuildConfig::default();
    config.target.kind = triseme::config::TargetKind::None;
    let corpus = triseme::corpus::load(Path::new("fixtures/grid-s1"), &config.corpus, &|| {})?;
    let rest: Vec<String> = corpus.utterances.iter().skip(8).map(|u| u.name.clone()).collect();
    let (first, _) = corpus.split(&rest)?;
    let (model, _) = triseme::build(&first, &config, &triseme::Quiet)?;
    let bytes = model.to_bytes_v2()?;
    triseme_formats::atomic::write_with(&PathBuf::from(out), |w| w.write_all(&bytes))?;
    println!("{out}: {} bytes, {} utterances", bytes.len(), first.utterances.len());
    Ok(())
}
