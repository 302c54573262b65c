//! LVE of streaming synthesis against offline synthesis of the same input (issue 15,
//! `docs/live.md`): held-out utterances of a corpus, scored by `triseme::eval` (3-D).
//!
//! `cargo run --release -p triseme --example live_eval -- MODEL CORPUS (--holdout P% | --only LIST)
//! [--lookahead 0.05,0.15,…]` scores offline synthesis from the reference alignment and the
//! stream fed the same phones at each look-ahead. With `--features pocketsphinx` and `--audio`
//! (the corpus's `audio/<utt>.wav` and transcripts), also offline synthesis from audio +
//! transcript (the offline PocketSphinx aligner) and the live route (the streaming recogniser
//! into the stream).

use std::collections::HashMap;
use std::path::PathBuf;

use triseme::eval::{Method, evaluate_methods};
use triseme::{Model, RuleKind, SynthOptions, Synthesizer};

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let usage = "usage: live_eval MODEL CORPUS (--holdout P% | --only LIST) [--lookahead a,b] [--audio] [--recognizer-lag N] [--recognizer-stable N] [--quiet-db DB|none] [--guess off,tail,predict]";
    let model = Model::load(&PathBuf::from(args.first().expect(usage))).expect("model");
    let corpus_dir = PathBuf::from(args.get(1).expect(usage));
    let flag = |name: &str| args.iter().position(|a| a == name).and_then(|i| args.get(i + 1)).cloned();
    let config = model.config().expect("config");
    let mut corpus = triseme::corpus::load(&corpus_dir, &config.corpus, &|| {}).expect("corpus");
    if let Some(h) = flag("--holdout") {
        let names = triseme::holdout::select(&corpus, h.parse().expect("--holdout")).expect("holdout");
        corpus = corpus.split(&names).expect("split").1;
    }
    if let Some(list) = flag("--only") {
        let names: Vec<String> = std::fs::read_to_string(list)
            .expect("--only")
            .lines()
            .map(|l| l.trim().to_owned())
            .filter(|l| !l.is_empty())
            .collect();
        corpus = corpus.split(&names).expect("split").1;
    }
    let overlap = corpus.utterances.iter().filter(|u| model.utterances.contains(&u.name)).count();
    assert_eq!(overlap, 0, "{overlap} evaluated utterances are in the model's training set");
    let lookaheads: Vec<f64> = flag("--lookahead")
        .unwrap_or_else(|| "0.15".into())
        .split(',')
        .map(|s| s.parse().expect("--lookahead"))
        .collect();
    let manifest = std::fs::read_to_string(corpus_dir.join("manifest.tsv")).unwrap_or_default();
    let texts: HashMap<&str, &str> = manifest
        .lines()
        .skip(1)
        .filter_map(|l| {
            let f: Vec<&str> = l.split('\t').collect();
            Some((*f.first()?, *f.get(5)?))
        })
        .collect();
    let by_alignment: HashMap<String, (PathBuf, String)> = corpus
        .utterances
        .iter()
        .map(|u| {
            let text = texts.get(u.name.as_str()).copied().unwrap_or_default().to_owned();
            (format!("{:?}", u.phones.segments()), (corpus_dir.join(format!("audio/{}.wav", u.name)), text))
        })
        .collect();
    let synth = Synthesizer::new(&model, RuleKind::Quartet).expect("synth");
    let mode: triseme::SynthMode =
        flag("--synthesis").map_or(triseme::SynthMode::Hybrid, |s| s.parse().expect("--synthesis"));
    let mut options = SynthOptions::mode(mode);
    if args.iter().any(|a| a == "--no-filter") {
        options.cutoff_hz = None;
    }
    let mut methods = vec![Method::synth("offline", &synth, options.clone())];
    for &la in &lookaheads {
        let (synth, options) = (&synth, options.clone());
        methods.push(Method {
            name: format!("stream-{:03.0}ms", la * 1e3),
            predict: Box::new(move |a, fps, n| {
                let o = SynthOptions { fps, ..options.clone() };
                triseme::stream::stream_coefficients(synth, &o, Some(la), a.segments(), n)
            }),
        });
    }
    let deadline: Option<f64> = flag("--deadline").map(|s| s.parse().expect("--deadline"));
    if let Some(d) = deadline {
        for &la in &lookaheads {
            let (synth, options) = (&synth, options.clone());
            methods.push(Method {
                name: format!("stream-{:03.0}ms-deadline-{:03.0}ms", la * 1e3, d * 1e3),
                predict: Box::new(move |a, fps, n| {
                    // Phones released when a 10 ms clock reaches their end, as by `live --phones`.
                    let o = SynthOptions { fps, ..options.clone() };
                    let mut s = triseme::stream::Stream::new(synth, &o, Some(la))?.with_deadline(Some(d))?;
                    let segs = a.segments();
                    let (mut rows, mut next) = (Vec::new(), 0);
                    let mut tick = 0usize;
                    while next < segs.len() {
                        tick += 1;
                        let clock = (tick as f64 * 0.01).min(a.end());
                        while next < segs.len() && segs[next].end <= clock + 1e-9 {
                            rows.extend(s.push(segs[next].phoneme, segs[next].start, segs[next].end)?);
                            next += 1;
                        }
                        rows.extend(s.advance(clock)?);
                    }
                    rows.extend(s.finish()?);
                    Ok(to_matrix(rows, n))
                }),
            });
        }
    }
    let audio = args.iter().any(|a| a == "--audio");
    #[cfg(feature = "pocketsphinx")]
    let lag: u32 = flag("--recognizer-lag").map_or(10, |s| s.parse().expect("--recognizer-lag"));
    // Which utterance an alignment belongs to (the methods see only the alignment).
    if audio {
        #[cfg(not(feature = "pocketsphinx"))]
        panic!("--audio needs --features pocketsphinx");
        #[cfg(feature = "pocketsphinx")]
        {
            let (s, map) = (&synth, &by_alignment);
            let opts = options.clone();
            methods.push(Method {
                name: "offline-audio".into(),
                predict: Box::new(move |a, fps, n| {
                    let (wav, text) = &map[&format!("{:?}", a.segments())];
                    let aligned = triseme::audio::align_file(wav, text)?;
                    let o = SynthOptions { fps, ..opts.clone() };
                    // Offline synthesis of the audio's alignment, frames on the reference timeline.
                    triseme::stream::stream_coefficients(s, &o, None, aligned.alignment.segments(), n)
                }),
            });
            let guesses: Vec<triseme::live::Guess> = flag("--guess")
                .unwrap_or_else(|| "off".into())
                .split(',')
                .map(|g| match g {
                    "off" => triseme::live::Guess::Off,
                    "tail" => triseme::live::Guess::Tail,
                    "predict" => triseme::live::Guess::Predict,
                    other => panic!("--guess {other}: off, tail or predict"),
                })
                .collect();
            let stable: u32 =
                flag("--recognizer-stable").map_or(0, |s| s.parse().expect("--recognizer-stable"));
            let quiet_db: Option<f64> = match flag("--quiet-db").as_deref() {
                None => triseme_align::StreamOptions::default().quiet_db,
                Some("none") => None,
                Some(v) => Some(v.parse().expect("--quiet-db")),
            };
            let recognizer_options = triseme_align::StreamOptions {
                lag_frames: lag,
                stable_frames: stable,
                quiet_db,
                model_dir: flag("--sphinx-model")
                    .map_or_else(|| triseme_align::StreamOptions::default().model_dir, PathBuf::from),
                ..triseme_align::StreamOptions::default()
            };
            // `--carry-mean`: each utterance's recogniser starts its cepstral mean where the
            // previous utterance's (in corpus order) left it, as one decoder kept open through a
            // session would; the first starts at the model's. Computed in one sequential pass.
            let mut start_means: HashMap<String, Option<Vec<f64>>> = HashMap::new();
            if args.iter().any(|a| a == "--carry-mean") {
                let mut mean: Option<Vec<f64>> = None;
                for u in &corpus.utterances {
                    let key = format!("{:?}", u.phones.segments());
                    let (wav, text) = &by_alignment[&key];
                    start_means.insert(key, mean.clone());
                    let pcm = triseme::stream::read_wav_pcm16(wav).expect("wav");
                    let o = triseme_align::StreamOptions {
                        cepstral_mean: mean.clone(),
                        ..recognizer_options.clone()
                    };
                    let mut r =
                        triseme::stream::Recognizer::with_options(Some(text), &o).expect("recogniser");
                    for c in pcm.chunks(160) {
                        r.push(c).expect("push");
                    }
                    r.finish().expect("finish");
                    mean = Some(r.cepstral_mean().expect("the decoder logged its cepstral mean"));
                }
            }
            let start_means = std::sync::Arc::new(start_means);
            let average: f64 =
                flag("--average-guesses").map_or(0.0, |s| s.parse().expect("--average-guesses"));
            for &la in &lookaheads {
                for &guess in &guesses {
                    let start_means = start_means.clone();
                    let options = options.clone();
                    let ro = recognizer_options.clone();
                    methods.push(Method {
                        name: format!(
                            "live-audio-{:03.0}ms-{guess:?}{}{}",
                            la * 1e3,
                            if average > 0.0 { format!("-avg{:.0}ms", average * 1e3) } else { String::new() },
                            deadline.map_or(String::new(), |d| format!("-deadline-{:03.0}ms", d * 1e3))
                        ),
                        predict: Box::new(move |a, fps, n| {
                            let (wav, text) = &map[&format!("{:?}", a.segments())];
                            let pcm = triseme::stream::read_wav_pcm16(wav)?;
                            let key = format!("{:?}", a.segments());
                            let ro = triseme_align::StreamOptions {
                                cepstral_mean: start_means.get(&key).cloned().flatten(),
                                ..ro.clone()
                            };
                            let r = triseme::stream::Recognizer::with_options(Some(text), &ro)?;
                            let o = SynthOptions { fps, ..options.clone() };
                            let st = triseme::live::LiveStream::new(s, &o, la, 0.0, guess)?
                                .with_deadline(deadline)?
                                .with_average_from(la - average);
                            let mut live = triseme::live::LiveRecognition::new(r, st);
                            let mut rows = Vec::new();
                            for (i, c) in pcm.chunks(160).enumerate() {
                                rows.extend(live.push(c, (i * 160 + c.len()) as f64 / 16_000.0)?);
                            }
                            rows.extend(live.finish()?);
                            Ok(to_matrix(rows, n))
                        }),
                    });
                }
            }
        }
    }
    let _ = &by_alignment;
    let report = evaluate_methods(&model, &corpus, &methods).expect("eval");
    let base = report.pooled["offline"].lve;
    let base_audio = report.pooled.get("offline-audio").map(|m| m.lve);
    if std::env::var_os("LIVE_EVAL_PER_UTTERANCE").is_some() {
        for u in &report.utterances {
            let cells: Vec<String> =
                report.order.iter().map(|m| format!("{:.2}", u.methods[m].lve)).collect();
            println!("{}\t{}", u.name, cells.join("\t"));
        }
    }
    println!("{} utterances, {} skipped", report.utterances.len(), report.skipped.len());
    println!("method\tLVE px²\tr opening\tLVE / offline");
    for name in &report.order {
        let m = &report.pooled[name];
        let reference = if name.contains("audio") { base_audio.unwrap_or(base) } else { base };
        println!("{name}\t{:.3}\t{:.3}\t{:.3}", m.lve, m.opening_correlation, m.lve / reference);
    }
}

/// Streamed frames as `n` rows (the last held, extra ones dropped).
fn to_matrix(rows: Vec<triseme::stream::StreamFrame>, n: usize) -> triseme_core::Matrix {
    let k = rows.first().map_or(0, |f| f.coefficients.len());
    let mut out = triseme_core::Matrix::zeros(n, k);
    for i in 0..n {
        if let Some(r) = rows.get(i.min(rows.len().saturating_sub(1))) {
            out.row_mut(i).copy_from_slice(&r.coefficients);
        }
    }
    out
}
