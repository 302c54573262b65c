//! Synthesis-quality experiment on the GRID dev set (`$TRISEME_GRID_DIR` or
//! `../shared/data/grid-s1`): a model on the first 400 manifest rows, the last 100 held out,
//! every method scored by `triseme::eval` (3-D, liveliness metrics).
//!
//! `cargo run --release -p triseme --example quality [-- --mlp]`; `SPLIT=val` scores the
//! validation split (model on the first 350 rows, rows 351–400 scored), `GUIDE`, `TARGET`,
//! `MIX` and `CUTOFF` add variants (see the code).

use std::time::Instant;

use triseme::eval::{Method, evaluate_methods};
use triseme::window::{self, WindowKind};
use triseme::{BuildConfig, Model, Quiet, RuleKind, SynthOptions, Synthesizer};

fn main() {
    let dir = triseme_testdata::shared_dir().expect("needs the GRID dev set (../shared/data/grid-s1)");
    let names = triseme_testdata::utterances(&dir);
    // SPLIT=val: the validation split (model on the first 350 rows, rows 351–400 scored; the
    // last 100 never touched); default: the test split (first 400 / last 100).
    let val = std::env::var("SPLIT").is_ok_and(|s| s == "val");
    let tag = if val { "val350" } else { "400" };
    let (held, dropped): (Vec<String>, Vec<String>) = if val {
        (names[350..400].to_vec(), names[400..].to_vec())
    } else {
        (names[names.len() - 100..].to_vec(), Vec::new())
    };
    let config = BuildConfig::default();
    let corpus = triseme::corpus::load(&dir, &config.corpus, &|| {}).expect("corpus");
    let (corpus, _) = corpus.split(&dropped).expect("split");
    let (train, test) = corpus.split(&held).expect("split");
    let cache = std::env::temp_dir().join(format!("triseme-quality-{tag}.tsm"));
    let model = match Model::load(&cache) {
        Ok(m) => m,
        Err(_) => {
            let t = Instant::now();
            let (m, _) = triseme::build(&train, &config, &Quiet).expect("build");
            eprintln!("build: {:.1} s", t.elapsed().as_secs_f64());
            m.save(&cache).expect("save");
            m
        }
    };
    let args: Vec<String> = std::env::args().collect();
    let mut methods_extra: Vec<(&str, triseme_window::WindowModel)> = Vec::new();
    let t = Instant::now();
    let ridge = window::train(&model, WindowKind::ridge_baseline()).expect("ridge");
    eprintln!("ridge: {:.1} s", t.elapsed().as_secs_f64());
    let mlp_cache = std::env::temp_dir().join(format!("triseme-quality-{tag}.mlp"));
    let mlp = if args.iter().any(|a| a == "--mlp") {
        let cfg = bincode::config::standard();
        match std::fs::read(&mlp_cache).ok().and_then(|b| bincode::serde::decode_from_slice(&b, cfg).ok()) {
            Some((m, _)) => Some(m),
            None => {
                let t = Instant::now();
                let m = window::train(&model, WindowKind::mlp_baseline()).expect("mlp");
                eprintln!("mlp: {:.1} s", t.elapsed().as_secs_f64());
                std::fs::write(&mlp_cache, bincode::serde::encode_to_vec(&m, cfg).expect("encode"))
                    .expect("write");
                Some(m)
            }
        }
    } else {
        None
    };
    // TARGET="hidden,seeds": the guide target (an ensemble of MLPs), cached; default the baseline MLP.
    let target: Option<triseme_window::WindowModel> = std::env::var("TARGET").ok().map(|spec| {
        if spec == "model" {
            return model.target.clone().expect("the model has a target");
        }
        let v: Vec<usize> = spec.split(',').map(|x| x.parse().expect("TARGET")).collect();
        let (hidden, seeds) = (v[0], v[1]);
        let mut list = Vec::new();
        for seed in 0..seeds as u64 {
            let cache = std::env::temp_dir().join(format!("triseme-quality-{tag}-h{hidden}-s{seed}.mlp"));
            let cfg = bincode::config::standard();
            let m = match std::fs::read(&cache)
                .ok()
                .and_then(|b| bincode::serde::decode_from_slice(&b, cfg).ok())
            {
                Some((m, _)) => m,
                None => {
                    let t = Instant::now();
                    let kind = WindowKind::Mlp {
                        input_frames: 15,
                        config: triseme_window::MlpConfig { seed, hidden, ..Default::default() },
                    };
                    let m = window::train(&model, kind).expect("mlp");
                    eprintln!("target mlp h{hidden} seed {seed}: {:.1} s", t.elapsed().as_secs_f64());
                    std::fs::write(&cache, bincode::serde::encode_to_vec(&m, cfg).expect("encode"))
                        .expect("write");
                    m
                }
            };
            list.push(m);
        }
        if list.len() == 1 { list.pop().unwrap() } else { triseme_window::WindowModel::Ensemble(list) }
    });
    let synth = Synthesizer::new(&model, RuleKind::Quartet).expect("synth");
    let guided_ridge = Synthesizer::new(&model, RuleKind::Quartet).expect("synth").with_window(ridge.clone());
    let guided_mlp = target
        .as_ref()
        .or(mlp.as_ref())
        .map(|m| Synthesizer::new(&model, RuleKind::Quartet).expect("synth").with_window(m.clone()));
    if let Some(t) = &target {
        methods_extra.push(("target", t.clone()));
    }
    // GUIDE="cand,target,theta,join,avg,blend,gain;..." (cutoff via CUTOFF).
    let cutoff: Option<f64> = std::env::var("CUTOFF").ok().map(|c| c.parse().expect("CUTOFF"));
    let guides: Vec<triseme::guided::GuideOptions> = std::env::var("GUIDE")
        .unwrap_or_default()
        .split(';')
        .filter(|g| !g.is_empty())
        .map(|g| {
            let v: Vec<f64> = g.split(',').map(|x| x.parse().expect("number")).collect();
            triseme::guided::GuideOptions {
                candidates: v[0] as usize,
                target: v[1],
                theta: v[2],
                join: v[3],
                average: v[4] as usize,
                blend: v[5],
                gain: v[6],
                guided: v.get(7).is_none_or(|&g| g != 0.0),
                detail: v.get(8).copied().unwrap_or(0.0),
                closure: v.get(9).copied().unwrap_or(0.0),
            }
        })
        .collect();
    let mut methods = vec![
        Method::keyframes(&model),
        Method::synth("hybrid", &synth, SynthOptions::default()),
        Method::synth("averaged", &synth, SynthOptions::mode(triseme::SynthMode::Averaged)),
        Method::synth("paper", &synth, SynthOptions::mode(triseme::SynthMode::Paper)),
        Method::window("ridge", &model, &ridge),
    ];
    if let Some(m) = &mlp {
        methods.push(Method::window("mlp", &model, m));
    }
    for (name, m) in &methods_extra {
        methods.push(Method::window(*name, &model, m));
    }
    for (i, g) in guides.iter().enumerate() {
        let options = SynthOptions {
            guide: Some(*g),
            cutoff_hz: cutoff.or(SynthOptions::default().cutoff_hz),
            ..SynthOptions::default()
        };
        if std::env::var_os("RIDGE").is_some() {
            methods.push(Method::synth(format!("g{i}-ridge"), &guided_ridge, options.clone()));
        }
        if let Some(s) = &guided_mlp {
            methods.push(Method::synth(format!("g{i}-mlp"), s, options));
        }
    }
    // MIX="w,gain;..." : w·avg24 + (1−w)·mlp, times gain.
    let mixes: Vec<(f64, f64)> = std::env::var("MIX")
        .unwrap_or_default()
        .split(';')
        .filter(|g| !g.is_empty())
        .map(|g| {
            let v: Vec<f64> = g.split(',').map(|x| x.parse().expect("number")).collect();
            (v[0], v[1])
        })
        .collect();
    let model_fps = 25.0;
    if let Some(m) = &mlp {
        for &(w, gain) in &mixes {
            let synth = &synth;
            let model = &model;
            methods.push(Method {
                name: format!("mix{w}x{gain}"),
                predict: Box::new(move |a, fps, n| {
                    let sel = synth.select(a)?;
                    let u = synth.coefficients(
                        a,
                        &sel,
                        &SynthOptions { fps, ..SynthOptions::mode(triseme::SynthMode::Averaged) },
                    )?;
                    let t = window::predict(m, model_fps, a, a.start(), fps, n)?;
                    let mut out = u.clone();
                    out.as_mut_slice()
                        .iter_mut()
                        .zip(t.as_slice())
                        .for_each(|(o, t)| *o = gain * (w * *o + (1.0 - w) * t));
                    let _ = model;
                    Ok(out)
                }),
            });
        }
    }
    let t = Instant::now();
    let report = evaluate_methods(&model, &test, &methods).expect("eval");
    eprintln!("eval: {:.1} s", t.elapsed().as_secs_f64());
    println!(
        "{:<10} {:>7} {:>7} {:>7} {:>7} {:>7} {:>7}",
        "method", "LVE", "r", "amp", "speed", "close", "reach"
    );
    for name in &report.order {
        let m = &report.pooled[name];
        println!(
            "{:<10} {:>7.3} {:>7.3} {:>7.3} {:>7.3} {:>7.3} {:>7.3}",
            name, m.lve, m.opening_correlation, m.amplitude, m.speed, m.bilabial_closure, m.open_vowel_reach
        );
    }
}
