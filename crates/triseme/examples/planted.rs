//! Builds a model from a synthetic corpus planted with the paper's Table 1 and compares the
//! learned table with it: `cargo run --release -p triseme --example planted -- [UTTERANCES] [SEED]`.

use std::path::PathBuf;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let n: usize = args.get(1).map_or(Ok(200), |s| s.parse())?;
    let seed: u64 = args.get(2).map_or(Ok(1), |s| s.parse())?;
    let mesh = triseme_formats::read_obj(&PathBuf::from("fixtures/grid-s1/face_topology.obj"))?;
    let table = triseme_taxonomy::paper_table1();
    let mut cfg = triseme_synthetic::corpus::CorpusConfig::new(table.clone(), mesh.vertices.clone(), seed);
    cfg.utterances = n;
    if let Ok(v) = std::env::var("PLANTED_NOISE") {
        cfg.noise_px = v.parse()?;
    }
    if let Ok(v) = std::env::var("PLANTED_JITTER") {
        cfg.target_jitter = v.parse()?;
    }
    if let Ok(v) = std::env::var("PLANTED_THICK") {
        cfg.thickness = v.parse()?;
    }
    let t = std::time::Instant::now();
    let utts = triseme_synthetic::corpus::generate(&cfg)?;
    eprintln!("generated {} utterances in {:.2}s", utts.len(), t.elapsed().as_secs_f64());
    if let Ok(dir) = std::env::var("PLANTED_WRITE") {
        let dir = PathBuf::from(dir).join("utterances");
        std::fs::create_dir_all(&dir)?;
        for u in &utts {
            let data: Vec<half::f16> =
                u.landmarks.as_slice().iter().map(|&v| half::f16::from_f32(v)).collect();
            triseme_formats::write_npy_f16(
                &dir.join(format!("{}.npy", u.name)),
                &[u.landmarks.frames(), u.landmarks.points(), 3],
                &data,
            )?;
            triseme_formats::write_alignment_textgrid(
                &dir.join(format!("{}.TextGrid", u.name)),
                &u.phones,
                None,
                triseme_formats::TextGridFormat::Long,
            )?;
        }
    }
    let corpus = triseme::Corpus::synthetic(utts);
    let config = match std::env::var("PLANTED_CONFIG") {
        Ok(p) => triseme::BuildConfig::read(&PathBuf::from(p))?,
        Err(_) => triseme::BuildConfig::default(),
    };
    let (model, report) = triseme::build(&corpus, &config, &triseme::Quiet)?;
    if let Ok(p) = std::env::var("PLANTED_SAVE") {
        model.save(&PathBuf::from(p))?;
    }
    eprintln!("{report:?}");
    eprintln!(
        "thinning k={} kept {}/{}; axis order {:?}; eigenvalues {:?}; branches {:?} dropped {:?}",
        model.thinning.threshold,
        model.thinning.kept,
        model.thinning.samples,
        model.coding.axis_order,
        model.lle.eigenvalues,
        model.star.axes.iter().map(|a| a.population).collect::<Vec<_>>(),
        model.star.dropped.iter().map(|a| a.population).collect::<Vec<_>>()
    );
    let (mut exact, mut off1, mut more, mut total) = (0, 0, 0, 0);
    for (p, q) in model.learned.iter() {
        let Some(r) = table.get(p) else { continue };
        let (a, b) = (q.digits(), r.digits());
        let d: Vec<u8> = a.iter().zip(b).map(|(x, y)| x.abs_diff(y)).collect();
        total += 4;
        exact += d.iter().filter(|&&x| x == 0).count();
        off1 += d.iter().filter(|&&x| x == 1).count();
        more += d.iter().filter(|&&x| x > 1).count();
        println!("{p:>4} learned {q} paper {r} {}", if d.iter().any(|&x| x > 1) { "<<" } else { "" });
    }
    println!(
        "digits: {exact}/{total} exact ({:.1}%), {off1} off by one, {more} off by more",
        100.0 * exact as f64 / total as f64
    );
    Ok(())
}
