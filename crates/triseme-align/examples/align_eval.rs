//! Aligns the GRID WAVs with their transcripts and prints how far the phone boundaries are
//! from the corpus TextGrids' (the issue-6 acceptance measure).
//!
//! ```text
//! cargo run --release -p triseme-align --features pocketsphinx --example align_eval
//! cargo run --release -p triseme-align --example align_eval -- --aligner even
//! ```
//!
//! Options: `--aligner sphinx|even` (default `sphinx` when the feature is on), `--data DIR`
//! (default: `$TRISEME_GRID_DIR`, else the bundled `fixtures/grid-s1`), `--verbose` (one line
//! per utterance), `--diff` (the phone sequences of utterances whose speech phones differ from
//! the reference's); anything after `--` goes to PocketSphinx as extra options (name/value
//! pairs, replacing the crate's value for a name it sets).

use std::path::{Path, PathBuf};
use std::time::Instant;

use triseme_align::{AlignError, AlignedUtterance, BoundaryComparison, EvenAligner, PronunciationMap};
use triseme_core::AudioClip;

fn main() {
    if let Err(e) = run() {
        eprintln!("error: {e}");
        std::process::exit(1);
    }
}

type Job = dyn Fn(&AudioClip, &str) -> Result<AlignedUtterance, AlignError>;

fn run() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let mut aligner = if cfg!(feature = "pocketsphinx") { "sphinx".to_owned() } else { "even".to_owned() };
    let mut data: Option<PathBuf> = std::env::var_os("TRISEME_GRID_DIR").map(PathBuf::from);
    let mut verbose = false;
    let mut diff = false;
    let mut extra: Vec<String> = Vec::new();
    while let Some(a) = args.next() {
        match a.as_str() {
            "--aligner" => aligner = args.next().ok_or("--aligner needs a value")?,
            "--data" => data = Some(PathBuf::from(args.next().ok_or("--data needs a value")?)),
            "--verbose" => verbose = true,
            "--diff" => diff = true,
            "--" => extra.extend(args.by_ref()),
            other => return Err(format!("unknown argument {other:?}").into()),
        }
    }
    let data = data.unwrap_or_else(|| Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fixtures/grid-s1"));
    let utts = grid_audio_utterances(&data)?;
    let pronouncer = pronouncer(&data, &utts)?;
    let job: Box<Job> = match aligner.as_str() {
        "even" => {
            let a = EvenAligner::new(pronouncer.0);
            Box::new(move |clip, text| a.align_words(clip, text))
        }
        #[cfg(feature = "pocketsphinx")]
        "sphinx" => {
            let a = triseme_align::PocketSphinxAligner::new(pronouncer.0)?.with_extra_args(extra);
            Box::new(move |clip, text| a.align_words(clip, text))
        }
        other => {
            return Err(format!("unknown aligner {other:?} (even, or sphinx with the feature on)").into());
        }
    };
    println!("data: {}  ({} utterances with audio)", data.display(), utts.len());
    println!("aligner: {aligner}  pronunciations: {}", pronouncer.1);
    let mut total = BoundaryComparison::default();
    let mut same_sequence = 0;
    let started = Instant::now();
    for (utt, text) in &utts {
        let clip = triseme_align::read_wav(&data.join("audio").join(format!("{utt}.wav")))?;
        let reference = triseme_formats::read_textgrid_transcript(
            &data.join("utterances").join(format!("{utt}.TextGrid")),
        )?
        .phones;
        let got = job(&clip, text)?;
        let cmp = triseme_align::compare_boundaries(&reference, &got.alignment);
        let speech = |a: &triseme_core::Alignment| -> Vec<_> {
            a.segments().iter().filter(|s| !s.phoneme.is_silence()).map(|s| s.phoneme).collect()
        };
        if speech(&reference) == speech(&got.alignment) {
            same_sequence += 1;
        } else if diff {
            let show =
                |v: Vec<triseme_core::Phoneme>| v.iter().map(|p| p.symbol()).collect::<Vec<_>>().join(" ");
            println!(
                "{utt} \"{text}\"\n  reference: {}\n  aligned:   {}",
                show(speech(&reference)),
                show(speech(&got.alignment))
            );
        }
        if verbose {
            println!(
                "{utt}: {} boundaries, within 40 ms {:.1}%, median {:.0} ms, max {:.0} ms",
                cmp.errors.len() + cmp.unpaired,
                100.0 * cmp.within(0.040).unwrap_or(0.0),
                1000.0 * cmp.quantile(0.5).unwrap_or(f64::NAN),
                1000.0 * cmp.quantile(1.0).unwrap_or(f64::NAN),
            );
        }
        total.extend(cmp);
    }
    let seconds = started.elapsed().as_secs_f64();
    println!("utterances: {}  same speech-phone sequence as the reference: {same_sequence}", utts.len());
    println!(
        "boundaries: {} paired, {} unpaired; reference phones {}, aligned phones {}",
        total.errors.len(),
        total.unpaired,
        total.reference_phones,
        total.hypothesis_phones
    );
    for tol in [0.020, 0.040, 0.080] {
        println!("within {:.0} ms: {:.1}%", tol * 1000.0, 100.0 * total.within(tol).unwrap_or(0.0));
    }
    println!(
        "median {:.1} ms, 95th percentile {:.1} ms, max {:.1} ms",
        1000.0 * total.quantile(0.5).unwrap_or(f64::NAN),
        1000.0 * total.quantile(0.95).unwrap_or(f64::NAN),
        1000.0 * total.quantile(1.0).unwrap_or(f64::NAN)
    );
    println!("time: {seconds:.2} s ({:.3} s per utterance)", seconds / utts.len() as f64);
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

/// The Debian package's CMUdict when installed, else pronunciations read off the reference
/// TextGrids (each word interval's phones).
fn pronouncer(
    data: &Path,
    utts: &[(String, String)],
) -> Result<(PronunciationMap, String), Box<dyn std::error::Error>> {
    let dict = Path::new("/usr/share/pocketsphinx/model/en-us/cmudict-en-us.dict");
    if let Ok(text) = std::fs::read_to_string(dict) {
        return Ok((
            PronunciationMap::from_sphinx_dict(&text, &dict.display().to_string())?,
            dict.display().to_string(),
        ));
    }
    let mut map = PronunciationMap::new();
    for (utt, _) in utts {
        let t = triseme_formats::read_textgrid_transcript(
            &data.join("utterances").join(format!("{utt}.TextGrid")),
        )?;
        for w in t.words.unwrap_or_default().iter().filter(|w| !w.word.is_empty()) {
            let phones = t
                .phones
                .segments()
                .iter()
                .filter(|s| s.start >= w.start - 1e-6 && s.end <= w.end + 1e-6 && !s.phoneme.is_silence())
                .map(|s| s.phoneme)
                .collect();
            map.insert(&w.word, phones);
        }
    }
    Ok((map, "read off the reference TextGrids (no CMUdict installed)".to_owned()))
}
