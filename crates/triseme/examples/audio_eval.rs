//! Synthesis from audio, scored like `triseme eval` (3-D, the model's aligned reference frame):
//! each utterance of CORPUS that has a WAV in `CORPUS/audio` is resynthesised from the timing
//! SOURCE gives and compared with its recording (the numbers of `docs/align.md`).
//!
//! ```text
//! cargo run --release -p triseme --features pocketsphinx --example audio_eval -- MODEL CORPUS --source words
//! ```
//!
//! SOURCE (`--source`, default `words`): `reference` (the corpus alignment, the ceiling),
//! `transcript` (the manifest transcript force-aligned to the WAV), `words` or `phones` (no
//! transcript: `triseme_align::Recognizer`), `stream-transcript` or `stream-phones` (the
//! streaming recogniser fed 10 ms blocks, `--lag N` frames). `--only LIST`: only the utterances
//! named in LIST (one per line); after `--`, extra PocketSphinx options for the recognition. The methods scored are the default synthesis (hybrid, quartet
//! rule, default low-pass) and the phoneme-keyframe baseline, both on the same timing. The
//! example says how many of the scored utterances the model was trained on.

use std::path::PathBuf;

use triseme::eval::{Method, evaluate_methods};
use triseme::{Model, RuleKind, SynthMode, SynthOptions, Synthesizer};
use triseme_align::{PocketSphinxRecognizer, Recognizer, RecognizerStream, StreamOptions};
use triseme_core::{Alignment, PhoneSegment};

fn main() {
    if let Err(e) = run() {
        eprintln!("error: {e}");
        std::process::exit(1);
    }
}

fn run() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let mut positional = Vec::new();
    let mut source = "words".to_owned();
    let mut lag = triseme_align::DEFAULT_LAG_FRAMES;
    let mut only: Option<PathBuf> = None;
    let mut extra: Vec<String> = Vec::new();
    while let Some(a) = args.next() {
        match a.as_str() {
            "--" => extra.extend(args.by_ref()),
            "--source" => source = args.next().ok_or("--source needs a value")?,
            "--lag" => lag = args.next().ok_or("--lag needs a value")?.parse()?,
            "--only" => only = Some(PathBuf::from(args.next().ok_or("--only needs a value")?)),
            _ => positional.push(PathBuf::from(a)),
        }
    }
    let [model_path, corpus_dir] = positional.as_slice() else {
        return Err("usage: audio_eval MODEL CORPUS [--source S] [--lag N] [--only LIST]".into());
    };
    let model = Model::load(model_path)?;
    let config = model.config()?;
    let mut corpus = triseme::corpus::load(corpus_dir, &config.corpus, &|| {})?;
    let texts = manifest_texts(corpus_dir)?;
    let wanted: Option<Vec<String>> = match &only {
        Some(list) => Some(
            std::fs::read_to_string(list)
                .map_err(|e| format!("{}: {e}", list.display()))?
                .lines()
                .map(str::trim)
                .filter(|l| !l.is_empty() && !l.starts_with('#'))
                .map(str::to_owned)
                .collect(),
        ),
        None => None,
    };
    corpus.utterances.retain(|u| {
        corpus_dir.join("audio").join(format!("{}.wav", u.name)).is_file()
            && wanted.as_ref().is_none_or(|w| w.contains(&u.name))
    });
    if corpus.utterances.is_empty() {
        return Err("no utterance with a WAV to score".into());
    }
    let trained = corpus.utterances.iter().filter(|u| model.utterances.contains(&u.name)).count();
    let pronouncer = triseme::audio::pronouncer();
    let recognizer = match source.as_str() {
        "words" | "phones" => Some(
            PocketSphinxRecognizer::new(source.parse::<Recognizer>()?, triseme::audio::pronouncer())?
                .with_extra_args(extra.clone())?,
        ),
        _ => None,
    };
    let options = StreamOptions { lag_frames: lag, extra_args: extra, ..StreamOptions::default() };
    for u in &mut corpus.utterances {
        let wav = corpus_dir.join("audio").join(format!("{}.wav", u.name));
        let text =
            texts.iter().find(|(n, _)| *n == u.name).map(|(_, t)| t.as_str()).ok_or("no transcript")?;
        let phones = match source.as_str() {
            "reference" => continue,
            "transcript" => triseme::audio::align_file(&wav, text)?.alignment,
            "words" | "phones" => {
                recognizer
                    .as_ref()
                    .ok_or("no recogniser")?
                    .recognize(&triseme_align::read_wav(&wav)?)?
                    .alignment
            }
            "stream-transcript" | "stream-phones" => {
                let mut s = if source == "stream-transcript" {
                    RecognizerStream::with_transcript(&pronouncer, text, &options)?
                } else {
                    RecognizerStream::phones(&options)?
                };
                let clip = triseme_align::read_wav(&wav)?;
                let pcm: Vec<i16> = clip
                    .samples
                    .iter()
                    .map(|&v| (f64::from(v) * 32767.0).round().clamp(-32768.0, 32767.0) as i16)
                    .collect();
                let mut segs: Vec<PhoneSegment> = Vec::new();
                for block in pcm.chunks(160) {
                    segs.extend(s.push(block)?.into_iter().map(|p| p.segment));
                }
                segs.extend(s.finish()?.into_iter().map(|p| p.segment));
                Alignment::new(segs)?
            }
            other => return Err(format!("unknown source {other:?}").into()),
        };
        u.phones = phones;
    }
    let synth = Synthesizer::new(&model, RuleKind::Quartet)?;
    let synth_options = SynthOptions::mode(SynthMode::Hybrid);
    let methods = vec![Method::synth("hybrid", &synth, synth_options), Method::keyframes(&model)];
    let report = evaluate_methods(&model, &corpus, &methods)?;
    println!(
        "model {}  corpus {}  source {source}{}: {} utterances scored ({} of them in the model's training set), {} skipped",
        model_path.display(),
        corpus_dir.display(),
        if source.starts_with("stream") { format!(" (lag {lag})") } else { String::new() },
        report.utterances.len(),
        trained,
        report.skipped.len()
    );
    for (name, why) in &report.skipped {
        println!("  skipped {name}: {why}");
    }
    for m in &report.order {
        if let Some(x) = report.pooled.get(m) {
            println!(
                "{m:<10} LVE {:.3} px²  lip {:.3} px  open r {:.3}  amp {:.3}  closure {:.3}",
                x.lve, x.lip_error, x.opening_correlation, x.amplitude, x.bilabial_closure
            );
        }
    }
    Ok(())
}

/// `(utt, text)` of the corpus's manifest.
fn manifest_texts(dir: &std::path::Path) -> Result<Vec<(String, String)>, Box<dyn std::error::Error>> {
    let path = dir.join("manifest.tsv");
    let text = std::fs::read_to_string(&path).map_err(|e| format!("{}: {e}", path.display()))?;
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap_or_default().split('\t').collect();
    let col = |name: &str| {
        header.iter().position(|h| *h == name).ok_or(format!("{}: no column {name}", path.display()))
    };
    let (utt, words) = (col("utt")?, col("text")?);
    Ok(lines
        .map(|l| l.split('\t').collect::<Vec<_>>())
        .map(|f| (f[utt].to_owned(), f[words].to_owned()))
        .collect())
}
