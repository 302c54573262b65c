//! Measures the duration model on the GRID dev set: fit on every utterance of `manifest.tsv`
//! except the last 100 rows, evaluate on those 100 (the project's shared held-out split), and
//! compare with a global-mean and a per-phoneme-mean baseline. Also times the dictionary parse.
//!
//! ```sh
//! cargo run --release -p triseme-lexicon --example duration_eval [-- GRID_DIR]
//! ```
//! `GRID_DIR` defaults to `$TRISEME_GRID_DIR`, else `<workspace>/../shared/data/grid-s1`.

use std::collections::HashMap;
use std::path::PathBuf;
use std::time::Instant;

use triseme_core::{Alignment, Phoneme, WordSegment};
use triseme_lexicon::{
    Dictionary, DurationModel, DurationParams, FACTOR_NAMES, FACTORS, PhoneContext, Unit, evaluate_durations,
    training_contexts,
};

type Utterance = (Alignment, Option<Vec<WordSegment>>);
type Predictor<'a> = &'a dyn Fn(&PhoneContext) -> f64;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let dir = std::env::args_os()
        .nth(1)
        .map(PathBuf::from)
        .or_else(|| std::env::var_os("TRISEME_GRID_DIR").map(PathBuf::from))
        .unwrap_or_else(|| PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../../shared/data/grid-s1"));
    let manifest = std::fs::read_to_string(dir.join("manifest.tsv"))?;
    let ids: Vec<&str> = manifest.lines().skip(1).filter_map(|l| l.split('\t').next()).collect();
    let mut utterances: Vec<Utterance> = Vec::new();
    for id in &ids {
        let t = triseme_formats::read_textgrid_transcript(
            &dir.join("utterances").join(format!("{id}.TextGrid")),
        )?;
        utterances.push((t.phones, t.words));
    }
    let held = 100.min(utterances.len());
    let (train, test) = utterances.split_at(utterances.len() - held);
    println!(
        "GRID dir {}: {} utterances, fit on {}, held out the last {}",
        dir.display(),
        ids.len(),
        train.len(),
        test.len()
    );

    // Baselines fitted on the training phones.
    let mut all = Vec::new();
    let mut per: HashMap<Phoneme, (f64, usize)> = HashMap::new();
    for (a, w) in train {
        for (ctx, d) in training_contexts(a, w.as_deref())? {
            all.push(d);
            let e = per.entry(ctx.phoneme).or_default();
            e.0 += d;
            e.1 += 1;
        }
    }
    let global = all.iter().sum::<f64>() / all.len() as f64;
    let per_mean = |c: &PhoneContext| per.get(&c.phoneme).map_or(global, |(s, n)| s / *n as f64);

    let t0 = Instant::now();
    let model = DurationModel::fit(train)?;
    let fit_s = t0.elapsed().as_secs_f64();
    // The same robust per-phoneme intercepts without any context factor (no backfitting sweep).
    let no_context =
        DurationModel::fit_with(train, &DurationParams { iterations: 0, ..DurationParams::default() })?;

    println!("{:<34} {:>6} {:>9} {:>9} {:>7}", "predictor", "phones", "MAE ms", "MedAE ms", "r");
    let rows: [(&str, Predictor<'_>); 4] = [
        ("global mean", &|_| global),
        ("per-phoneme mean", &per_mean),
        ("per-phoneme log-median (no context)", &|c| no_context.predict(c)),
        ("duration model (context)", &|c| model.predict(c)),
    ];
    for (name, f) in rows {
        let m = evaluate_durations(test, f)?.ok_or("no held-out phones")?;
        println!(
            "{name:<34} {:>6} {:>9.2} {:>9.2} {:>7.3}",
            m.phones, m.mae_ms, m.median_ae_ms, m.correlation
        );
    }
    println!("ablation (held-out MAE ms / r):");
    for f in 0..FACTORS {
        let mut only = [false; FACTORS];
        only[f] = true;
        let mut without = [true; FACTORS];
        without[f] = false;
        let fit = |factors| {
            DurationModel::fit_with(train, &DurationParams { factors, ..DurationParams::default() })
        };
        let (m_only, m_without) = (fit(only)?, fit(without)?);
        let a = evaluate_durations(test, |c| m_only.predict(c))?.ok_or("no phones")?;
        let b = evaluate_durations(test, |c| m_without.predict(c))?.ok_or("no phones")?;
        println!(
            "  {:<24} alone {:>6.2} / {:.3}   all but it {:>6.2} / {:.3}",
            FACTOR_NAMES[f], a.mae_ms, a.correlation, b.mae_ms, b.correlation
        );
    }
    let m = evaluate_durations(train, |c| model.predict(c))?.ok_or("no training phones")?;
    println!(
        "(model on its training set: MAE {:.2} ms, r {:.3}; fit took {:.3} s)",
        m.mae_ms, m.correlation, fit_s
    );

    // Final lengthening in context: "two now" before a pause against "two now bin".
    let (n, aw, b, ih, t, uw) = (Phoneme::N, Phoneme::AW, Phoneme::B, Phoneme::IH, Phoneme::T, Phoneme::UW);
    let now_ms = |units: &[Unit<'_>]| {
        let d = model.predict_units(units);
        format!("N {:.0} AW {:.0}", d[2] * 1000.0, d[3] * 1000.0)
    };
    println!(
        "\"two now\": phrase-final {}; \"two now bin\": {}",
        now_ms(&[Unit::Pause, Unit::Word(&[t, uw]), Unit::Word(&[n, aw]), Unit::Pause]),
        now_ms(&[
            Unit::Pause,
            Unit::Word(&[t, uw]),
            Unit::Word(&[n, aw]),
            Unit::Word(&[b, ih, n]),
            Unit::Pause
        ]),
    );
    println!("factors: {}", FACTOR_NAMES.join(", "));
    for p in [Phoneme::ER, Phoneme::NG, Phoneme::OY, Phoneme::SH, Phoneme::UH, Phoneme::ZH] {
        print!("{p}: {:?}  ", model.backoff(p));
    }
    println!();

    let mut times = Vec::new();
    let mut words = 0;
    for _ in 0..7 {
        let t = Instant::now();
        let d = Dictionary::cmudict();
        times.push(t.elapsed().as_secs_f64() * 1000.0);
        words = d.len();
    }
    times.sort_by(f64::total_cmp);
    println!(
        "Dictionary::cmudict(): {words} words, parse {:.1} ms median of 7 (min {:.1})",
        times[3], times[0]
    );
    Ok(())
}
