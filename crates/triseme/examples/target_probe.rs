//! Times the target predictor's training on a model's own recordings and prints the validation
//! R² per epoch: `cargo run --release -p triseme --example target_probe -- MODEL [hidden] [seed] [lr] [batch] [patience]`.

use std::path::PathBuf;
use std::time::Instant;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let model = triseme::Model::load(&PathBuf::from(
        args.get(1).ok_or("usage: target_probe MODEL [hidden] [seed] [lr] [batch] [patience]")?,
    ))?;
    let hidden = args.get(2).map_or(Ok(256), |s| s.parse())?;
    let seed = args.get(3).map_or(Ok(0), |s| s.parse())?;
    let d = triseme_window::MlpConfig::default();
    let learning_rate = args.get(4).map_or(Ok(d.learning_rate), |s| s.parse())?;
    let batch = args.get(5).map_or(Ok(d.batch), |s| s.parse())?;
    let patience = args.get(6).map_or(Ok(d.patience), |s| s.parse())?;
    let config = triseme_window::MlpConfig { hidden, seed, learning_rate, batch, patience, ..d };
    let kind = triseme::window::WindowKind::Mlp { input_frames: 15, config };
    let start = Instant::now();
    let trained = triseme::window::train(&model, kind)?;
    let secs = start.elapsed().as_secs_f64();
    if let triseme_window::WindowModel::Mlp(m) = &trained {
        let best = m.validation_r2.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
        println!(
            "hidden {hidden} seed {seed} lr {learning_rate} batch {batch} patience {patience}: {secs:.2} s, {} epochs, best validation R² {best:.4}",
            m.validation_r2.len()
        );
        println!("{:?}", m.validation_r2.iter().map(|r| format!("{r:.4}")).collect::<Vec<_>>());
    }
    Ok(())
}
