//! Synthesis latency and model loading on a GRID model (issue 5's targets: a 3-second
//! utterance in under 5 ms once the model is loaded, a GRID model loaded in under 50 ms).
//!
//! The model is built once per run, untimed: from the 400 training utterances of
//! `$TRISEME_GRID_DIR` or `<workspace>/../shared/data/grid-s1` when that directory exists
//! (the last 100 rows of its `manifest.tsv` are held out, as everywhere in the project), else
//! from the 42 bundled utterances of `fixtures/grid-s1`. The corpus is named in every bench id
//! (`grid400` or `fixture42`) so the numbers never pass for each other.
//!
//! Bench ids (the `xtask bench` report parses the duration suffix):
//! * `synth/<corpus>/<rule>/<mode>/<seconds>s`: [`Synthesizer::synthesize`] with a prepared
//!   synthesizer, for each rule under each `--synthesis` mode (`hybrid`, the default: 16 units
//!   averaged and blended with the model's target MLPs; `averaged`; `paper`, the single path),
//!   on a held-out 3-second utterance and on 30 s made of ten held-out utterances back to back
//!   (the per-second scaling);
//! * `synth_setup/<corpus>/<rule>`: [`Synthesizer::new`] (the rule's cost table), which
//!   `triseme synth` pays once per call;
//! * `model_load/<corpus>/file` and `/bytes`: [`Model::load`] of the saved bundle (file in the
//!   page cache) and [`Model::from_bytes`] of it in memory.
//!
//! Run: `cargo bench -p triseme --bench synth` (add `-- --measurement-time 2` to shorten).

use std::hint::black_box;
use std::path::PathBuf;

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use triseme::{BuildConfig, Corpus, Model, Quiet, RuleKind, SynthMode, SynthOptions, Synthesizer};
use triseme_core::{Alignment, PhoneSegment};
use triseme_testdata::{shared_dir as grid_dir, utterances as manifest_names, workspace_root};

/// Held-out rows at the end of the GRID manifest (project-wide split).
const HELD_OUT: usize = 100;
/// Utterances put back to back for the long target.
const LONG_PARTS: usize = 10;

/// The model, its bundle on disk, the targets and the corpus label.
struct Setup {
    label: &'static str,
    model: Model,
    _dir: tempfile::TempDir,
    bundle: PathBuf,
    short: Alignment,
    long: Alignment,
}

/// `parts` placed one after another, each shifted to start where the previous one ended.
fn back_to_back(parts: &[&Alignment]) -> Alignment {
    let mut segments: Vec<PhoneSegment> = Vec::new();
    let mut offset = 0.0;
    for a in parts {
        let shift = offset - a.start();
        segments.extend(a.segments().iter().map(|s| PhoneSegment {
            phoneme: s.phoneme,
            start: s.start + shift,
            end: s.end + shift,
        }));
        offset = segments.last().map_or(offset, |s| s.end);
    }
    Alignment::new(segments).expect("concatenated alignment").merge_repeated_silence()
}

fn setup() -> Setup {
    let config = BuildConfig::default();
    let (label, dir, held_out) = match grid_dir() {
        Some(dir) => {
            let names = manifest_names(&dir);
            let held = names[names.len().saturating_sub(HELD_OUT)..].to_vec();
            ("grid400", dir, held)
        }
        None => ("fixture42", workspace_root().join("fixtures/grid-s1"), Vec::new()),
    };
    eprintln!("synth bench: building the {label} model from {} (untimed)", dir.display());
    let corpus = triseme::corpus::load(&dir, &config.corpus, &|| {}).expect("load corpus");
    let (train, held): (Corpus, Corpus) = corpus.split(&held_out).expect("split held-out");
    let (model, _) = triseme::build(&train, &config, &Quiet).expect("build model");
    // Targets: held-out utterances in name order; the fixture has none held out, so it uses
    // its own (selection still has to search; only the exact same triphones are available).
    let targets: Vec<&Alignment> = if held.utterances.is_empty() {
        train.utterances.iter().map(|u| &u.phones).collect()
    } else {
        held.utterances.iter().map(|u| &u.phones).collect()
    };
    let short = targets[0].clone();
    let long = back_to_back(&targets.iter().copied().cycle().take(LONG_PARTS).collect::<Vec<_>>());
    let tmp = tempfile::tempdir().expect("temporary directory");
    let bundle = tmp.path().join("model.tsm");
    model.save(&bundle).expect("save model");
    Setup { label, model, _dir: tmp, bundle, short, long }
}

fn benches(c: &mut Criterion) {
    let s = setup();
    let label = s.label;

    let mut group = c.benchmark_group("synth");
    for rule in RuleKind::ALL {
        let synth = Synthesizer::new(&s.model, rule).expect("synthesizer");
        for mode in SynthMode::ALL {
            let options = SynthOptions::mode(mode);
            for (target, long) in [(&s.short, false), (&s.long, true)] {
                // The long target only for the default rule: it shows the scaling per second.
                if long && rule != RuleKind::Quartet {
                    continue;
                }
                let seconds = target.end() - target.start();
                let id = BenchmarkId::new(format!("{label}/{rule}/{mode}"), format!("{seconds:.2}s"));
                group.bench_function(id, |b| {
                    b.iter(|| synth.synthesize(black_box(target), &options).expect("synthesis"))
                });
            }
        }
    }
    group.finish();

    let mut group = c.benchmark_group("synth_setup");
    for rule in RuleKind::ALL {
        group.bench_function(format!("{label}/{rule}"), |b| {
            b.iter(|| Synthesizer::new(black_box(&s.model), rule).expect("synthesizer"))
        });
    }
    group.finish();

    let bytes = std::fs::read(&s.bundle).expect("read bundle");
    let mut group = c.benchmark_group("model_load");
    group.bench_function(format!("{label}/file"), |b| {
        b.iter(|| Model::load(black_box(&s.bundle)).expect("load model"))
    });
    group.bench_function(format!("{label}/bytes"), |b| {
        b.iter(|| Model::from_bytes(black_box(&bytes), "bench").expect("decode model"))
    });
    group.finish();
}

criterion_group!(synth, benches);
criterion_main!(synth);
