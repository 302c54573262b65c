//! Recognition without a transcript, and streaming, on the GRID WAVs: phone error rate and
//! boundary accuracy against the corpus TextGrids (the numbers of `docs/align.md`).
//!
//! ```text
//! cargo run --release -p triseme-align --features pocketsphinx --example recognize_eval -- --mode words
//! cargo run --release -p triseme-align --features pocketsphinx --example recognize_eval -- --mode phones
//! cargo run --release -p triseme-align --features pocketsphinx --example recognize_eval -- --mode stream-transcript --lag 10
//! cargo run --release -p triseme-align --features pocketsphinx --example recognize_eval -- --mode stream-phones --lag 10
//! ```
//!
//! Options: `--mode phones|words|stream-transcript|stream-phones`, `--lag N` (stream modes:
//! frames before a phone is final; `--stable N`: frames it must also stand unchanged), `--data DIR` (default `$TRISEME_GRID_DIR`, else the bundled
//! `fixtures/grid-s1`), `--only LIST` (a file with one utterance name per line), `--verbose`
//! (one line per utterance); after `--`, extra PocketSphinx options for the recognition pass.
//! Stream modes push 10 ms blocks and also print the emission latency (seconds of audio pushed
//! when a phone came out, minus the phone's end) and the revisions.

use std::path::{Path, PathBuf};
use std::time::Instant;

use triseme_align::{
    BoundaryComparison, PhoneErrors, PocketSphinxRecognizer, PronunciationMap, Recognizer, RecognizerStream,
    StreamOptions, StreamPhone, compare_boundaries, phone_errors,
};
use triseme_core::{Alignment, PhoneSegment};

fn main() {
    if let Err(e) = run() {
        eprintln!("error: {e}");
        std::process::exit(1);
    }
}

fn run() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let mut mode = "words".to_owned();
    let mut lag = triseme_align::DEFAULT_LAG_FRAMES;
    let mut quiet_db = Some(triseme_align::DEFAULT_QUIET_DB);
    let mut stable = 0;
    let mut data: Option<PathBuf> = std::env::var_os("TRISEME_GRID_DIR").map(PathBuf::from);
    let mut only: Option<PathBuf> = None;
    let mut verbose = false;
    let mut extra: Vec<String> = Vec::new();
    while let Some(a) = args.next() {
        match a.as_str() {
            "--mode" => mode = args.next().ok_or("--mode needs a value")?,
            "--lag" => lag = args.next().ok_or("--lag needs a value")?.parse()?,
            "--stable" => stable = args.next().ok_or("--stable needs a value")?.parse()?,
            "--quiet-db" => {
                let v = args.next().ok_or("--quiet-db needs a value")?;
                quiet_db = if v == "none" { None } else { Some(v.parse()?) };
            }
            "--data" => data = Some(PathBuf::from(args.next().ok_or("--data needs a value")?)),
            "--only" => only = Some(PathBuf::from(args.next().ok_or("--only needs a value")?)),
            "--verbose" => verbose = true,
            "--" => extra.extend(args.by_ref()),
            other => return Err(format!("unknown argument {other:?}").into()),
        }
    }
    let data = data.unwrap_or_else(|| Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fixtures/grid-s1"));
    let mut utts = grid_audio_utterances(&data)?;
    if let Some(list) = &only {
        let text = std::fs::read_to_string(list).map_err(|e| format!("{}: {e}", list.display()))?;
        let names: Vec<&str> =
            text.lines().map(str::trim).filter(|l| !l.is_empty() && !l.starts_with('#')).collect();
        utts.retain(|(u, _)| names.contains(&u.as_str()));
    }
    let dict_path = triseme_align::DEFAULT_DICT;
    let dict_text = std::fs::read_to_string(dict_path).map_err(|e| format!("{dict_path}: {e}"))?;
    let dict = PronunciationMap::from_sphinx_dict(&dict_text, dict_path)?;
    let options = StreamOptions {
        lag_frames: lag,
        stable_frames: stable,
        quiet_db,
        extra_args: extra.clone(),
        ..StreamOptions::default()
    };
    let recognizer = match mode.as_str() {
        "phones" | "words" => Some(
            PocketSphinxRecognizer::new(mode.parse::<Recognizer>()?, dict.clone())?
                .with_extra_args(extra.clone())?,
        ),
        "stream-transcript" | "stream-phones" => None,
        other => return Err(format!("unknown mode {other:?}").into()),
    };
    println!("data: {}  ({} utterances with audio)  mode: {mode}", data.display(), utts.len());
    let mut boundaries = BoundaryComparison::default();
    let mut errors = PhoneErrors::default();
    let mut latencies: Vec<f64> = Vec::new();
    let mut revisions = 0;
    let mut incomplete = 0;
    let mut audio_seconds = 0.0;
    let started = Instant::now();
    for (utt, text) in &utts {
        let clip = triseme_align::read_wav(&data.join("audio").join(format!("{utt}.wav")))?;
        audio_seconds += clip.samples.len() as f64 / f64::from(clip.sample_rate);
        let reference = triseme_formats::read_textgrid_transcript(
            &data.join("utterances").join(format!("{utt}.TextGrid")),
        )?
        .phones;
        let (got, note) = if let Some(r) = &recognizer {
            let rec = r.recognize(&clip)?;
            (rec.alignment, rec.transcript.unwrap_or_default())
        } else {
            let mut stream = if mode == "stream-transcript" {
                RecognizerStream::with_transcript(&dict, text, &options)?
            } else {
                RecognizerStream::phones(&options)?
            };
            let pcm: Vec<i16> = clip
                .samples
                .iter()
                .map(|&s| (f64::from(s) * 32767.0).round().clamp(-32768.0, 32767.0) as i16)
                .collect();
            let mut phones: Vec<StreamPhone> = Vec::new();
            for block in pcm.chunks(160) {
                let new = stream.push(block)?;
                let now = stream.pushed_seconds();
                latencies.extend(new.iter().map(|p| now - p.segment.end));
                phones.extend(new);
            }
            phones.extend(stream.finish()?);
            revisions += stream.revisions();
            if stream.reached_end_of_transcript() == Some(false) {
                incomplete += 1;
            }
            let segs: Vec<PhoneSegment> = phones.iter().map(|p| p.segment).collect();
            (Alignment::new(segs)?, format!("{} revisions", stream.revisions()))
        };
        let cmp = compare_boundaries(&reference, &got);
        let e = phone_errors(&reference, &got);
        if verbose {
            println!(
                "{utt} \"{text}\": PER {:.1}%, within 40 ms {:.1}%  {note}",
                100.0 * e.rate().unwrap_or(f64::NAN),
                100.0 * cmp.within(0.040).unwrap_or(0.0)
            );
        }
        boundaries.extend(cmp);
        errors.extend(e);
    }
    let seconds = started.elapsed().as_secs_f64();
    println!(
        "phone error rate: {:.1}% ({} substitutions, {} deletions, {} insertions, {} reference phones)",
        100.0 * errors.rate().unwrap_or(f64::NAN),
        errors.substitutions,
        errors.deletions,
        errors.insertions,
        errors.reference_phones
    );
    println!(
        "boundaries: {} paired, {} unpaired; within 20 ms {:.1}%, 40 ms {:.1}%, 80 ms {:.1}%; median of paired {:.1} ms",
        boundaries.errors.len(),
        boundaries.unpaired,
        100.0 * boundaries.within(0.020).unwrap_or(0.0),
        100.0 * boundaries.within(0.040).unwrap_or(0.0),
        100.0 * boundaries.within(0.080).unwrap_or(0.0),
        1000.0 * boundaries.quantile(0.5).unwrap_or(f64::NAN)
    );
    if recognizer.is_none() {
        latencies.sort_by(f64::total_cmp);
        let q = |p: f64| latencies[((p * latencies.len() as f64).ceil() as usize).saturating_sub(1)];
        println!(
            "emission latency (pushed audio - phone end), {} phones out of push: p50 {:.0} ms, p95 {:.0} ms, max {:.0} ms; revisions {revisions}; transcript not completed {incomplete}",
            latencies.len(),
            1000.0 * q(0.5),
            1000.0 * q(0.95),
            1000.0 * q(1.0)
        );
    }
    println!(
        "time: {seconds:.2} s for {audio_seconds:.1} s of audio ({:.3} s per second of audio, wall clock, dictionary loading included)",
        seconds / audio_seconds
    );
    Ok(())
}

/// `(utt, text)` of the manifest rows with audio.
fn grid_audio_utterances(data: &Path) -> Result<Vec<(String, String)>, Box<dyn std::error::Error>> {
    let path = data.join("manifest.tsv");
    let text = std::fs::read_to_string(&path).map_err(|e| format!("{}: {e}", path.display()))?;
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap_or_default().split('\t').collect();
    let col = |name: &str| {
        header.iter().position(|h| *h == name).ok_or(format!("{}: no column {name}", path.display()))
    };
    let (utt, has_audio, words) = (col("utt")?, col("has_audio")?, col("text")?);
    Ok(lines
        .map(|l| l.split('\t').collect::<Vec<_>>())
        .filter(|f| f.get(has_audio) == Some(&"1"))
        .map(|f| (f[utt].to_owned(), f[words].to_owned()))
        .collect())
}
