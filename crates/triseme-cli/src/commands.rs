//! The larger subcommands.

use std::path::Path;

use anyhow::{Context, Result};
use triseme::synth::{SynthOptions, Synthesizer};
use triseme::{Model, Progress};

use crate::progress::Bars;
use crate::{EmbedCommand, EvalArgs, SynthArgs, print_stdout, read_list};

pub(crate) fn synth(args: SynthArgs, bars: &Bars) -> Result<()> {
    if let Some(list) = &args.batch {
        return crate::batch::run(&args, list, bars);
    }
    let Some(output) = args.output.clone() else { anyhow::bail!("--output is required without --batch") };
    let t0 = std::time::Instant::now();
    let model = Model::load(&args.model)?;
    let config = model.config()?;
    let load = t0.elapsed();
    let source = crate::rig::TimingSource {
        alignment: args.alignment.as_deref(),
        text: args.text.as_deref(),
        audio: args.audio.as_deref(),
        transcript: args.transcript.as_deref(),
        recognizer: args.recognizer,
        rate: args.rate,
        guess_unknown: args.guess_unknown,
        read: Some(args.read.options(&config.corpus.phone_tier)),
    };
    let (phones, words) = target_phones(&model, &config, &source, bars)?;
    let origin = match (&args.alignment, &args.audio) {
        (Some(p), _) | (None, Some(p)) => p.display().to_string(),
        _ => "--text".to_owned(),
    };
    crate::guard::check_frames(
        &origin,
        phones.end(),
        args.fps.unwrap_or(config.corpus.fps),
        model.points,
        args.max_frames,
    )?;
    if let Some(path) = &args.timing {
        triseme::stages::formats::write_alignment_textgrid(
            path,
            &phones,
            words.as_deref(),
            triseme::stages::formats::TextGridFormat::Long,
        )?;
    }
    let synth = synthesizer(&model, args.rule, &args.settings)?;
    let mode = resolve_mode(args.synthesis, args.average, &synth, bars);
    let base = SynthOptions::mode(mode);
    let mut options = SynthOptions {
        fps: args.fps.unwrap_or(config.corpus.fps),
        cutoff_hz: if args.no_filter { None } else { args.cutoff.or(base.cutoff_hz) },
        expressions: args.expressions,
        ..base
    };
    if let Some(average) = args.average {
        options = options.with_average(average);
    }
    options = args.settings.apply(options).context("--set")?;
    let t1 = std::time::Instant::now();
    let result = synth.synthesize(&phones, &options)?;
    let took = t1.elapsed();
    crate::rig::write_synth_output(
        &model,
        &result.animation,
        &phones,
        &crate::rig::SynthFormat {
            format: args.format,
            extended_shapes: &args.extended_shapes,
            min_cue: args.min_cue,
            sound_file: &source.sound_file(),
        },
        &output,
    )?;
    bars.note(&format!(
        "{}: {} frames at {} fps, rule {}, path cost {:.3} (the chosen triphones' substitution costs \
         plus their join costs, which are negative cosines, so it can be below 0; lower is a closer \
         match); model loaded in {:.1} ms, synthesis {:.1} ms",
        output.display(),
        result.animation.frames.frames(),
        options.fps,
        args.rule.name(),
        result.selection.total,
        load.as_secs_f64() * 1e3,
        took.as_secs_f64() * 1e3
    ));
    Ok(())
}

/// The synthesizer for `rule`, with the same-quartet cost of `settings` where it sets one.
pub(crate) fn synthesizer<'m>(
    model: &'m Model,
    rule: triseme::RuleKind,
    settings: &triseme::tuning::Overrides,
) -> Result<Synthesizer<'m>, triseme::Error> {
    match settings.same_quartet_cost {
        Some(cost) => Synthesizer::with_same_quartet_cost(model, rule, cost),
        None => Synthesizer::new(model, rule),
    }
}

/// The synthesis method: `--synthesis`, else `paper` for `--average 1` (the paper's setting),
/// else `hybrid`; a model without a target predictor falls back to `averaged`, with a note.
pub(crate) fn resolve_mode(
    asked: Option<triseme::SynthMode>,
    average: Option<usize>,
    synth: &Synthesizer<'_>,
    bars: &Bars,
) -> triseme::SynthMode {
    use triseme::SynthMode;
    let mode = asked.unwrap_or(if average == Some(1) { SynthMode::Paper } else { SynthMode::Hybrid });
    if mode == SynthMode::Hybrid && !synth.has_target() && asked.is_none() {
        bars.note(
            "this model has no target predictor (target.kind = \"none\", or built before format version 3): \
             synthesising with --synthesis averaged; rebuild it for the default hybrid synthesis",
        );
        return SynthMode::Averaged;
    }
    mode
}

/// The target timing of a synthesis: an alignment file, text through the dictionary and the
/// model's durations, or audio force-aligned to its transcript.
pub(crate) fn target_phones(
    model: &Model,
    config: &triseme::BuildConfig,
    source: &crate::rig::TimingSource<'_>,
    bars: &Bars,
) -> Result<(triseme_core::Alignment, Option<Vec<triseme_core::WordSegment>>)> {
    Ok(if let Some(path) = source.alignment {
        match &source.read {
            Some(options) => {
                let read = triseme::corpus::read_alignment_with(path, options)?;
                bars.note(&format!("{}: {}", path.display(), read.note()));
                (read.phones, read.words)
            }
            None => triseme::corpus::read_alignment(path, &config.corpus.phone_tier)?,
        }
    } else if let Some(text) = source.text {
        let timed = triseme::text::timing(model, text, source.rate, source.guess_unknown)?;
        let guessed: Vec<&str> = timed.transcript.guessed().map(|w| w.written.as_str()).collect();
        if !guessed.is_empty() {
            bars.note(&format!("not in the dictionary, pronounced by rule: {}", guessed.join(", ")));
        }
        (timed.alignment, Some(timed.words))
    } else if let (Some(audio), Some(transcript)) = (source.audio, source.transcript) {
        let aligned = triseme::audio::align_file(audio, transcript)?;
        if triseme::audio::ALIGNER == "even" {
            bars.note("this build has no PocketSphinx: the phones are spread evenly over the speech (build with --features pocketsphinx for forced alignment)");
        }
        (aligned.alignment, Some(aligned.words))
    } else if let Some(audio) = source.audio {
        let r = triseme::audio::recognize_file(audio, source.recognizer)?;
        bars.note(&recognized_note(audio, source.recognizer, &r));
        (r.alignment, r.words)
    } else {
        anyhow::bail!("synth needs one of --alignment, --text, --audio: the timing to animate");
    })
}

/// What `--audio` without `--transcript` recognised, for the log.
fn recognized_note(
    audio: &std::path::Path,
    method: triseme::audio::Recognizer,
    r: &triseme::audio::Recognition,
) -> String {
    let speech = r.alignment.segments().iter().filter(|s| !s.phoneme.is_silence()).count();
    match &r.transcript {
        Some(t) => {
            format!("{}: no transcript, recognised ({method}): \"{t}\", {speech} phones", audio.display())
        }
        None => format!("{}: no transcript, recognised ({method}): {speech} phones", audio.display()),
    }
}

/// `triseme align WAV` without a transcript: recognises the phones and writes a TextGrid.
pub(crate) fn recognize(
    audio: &std::path::Path,
    method: triseme::audio::Recognizer,
    output: &std::path::Path,
    bars: &Bars,
) -> Result<()> {
    let r = triseme::audio::recognize_file(audio, method)?;
    triseme::stages::formats::write_alignment_textgrid(
        output,
        &r.alignment,
        r.words.as_deref(),
        triseme::stages::formats::TextGridFormat::Long,
    )?;
    bars.note(&format!("{}; wrote {}", recognized_note(audio, method, &r), output.display()));
    Ok(())
}

/// Writes an animation by the output's extension.
pub(crate) fn write_animation(
    model: &Model,
    animation: &triseme_core::Animation,
    output: &Path,
) -> Result<()> {
    about(triseme::export::write(model, animation, output), "writing", output)
}

/// `r` with "VERB PATH" as context, unless the error's message already names PATH (the
/// library's errors mostly do; naming it twice only makes the line longer).
pub(crate) fn about<T, E>(r: Result<T, E>, verb: &str, path: &Path) -> Result<T>
where
    E: std::error::Error + Send + Sync + 'static,
{
    r.map_err(|e| {
        let shown = path.display().to_string();
        if e.to_string().contains(&shown) {
            anyhow::Error::new(e)
        } else {
            anyhow::Error::new(e).context(format!("{verb} {shown}"))
        }
    })
}

pub(crate) fn eval(args: EvalArgs, bars: &Bars) -> Result<()> {
    let model = Model::load(&args.model)?;
    let mut config = model.config()?;
    config.corpus.phone_tier = args.tiers.phone_tier(&config.corpus.phone_tier);
    bars.stage("loading corpus", None);
    let mut corpus = about(
        triseme::corpus::load(&args.corpus, &config.corpus, &|| {}),
        "loading the corpus",
        &args.corpus,
    )?;
    for item in &corpus.skipped {
        bars.note(&format!("{item}; skipped"));
    }
    if let Some(list) = &args.only {
        corpus = corpus.split(&read_list(list)?)?.1;
        if corpus.utterances.is_empty() {
            anyhow::bail!("{}: lists no utterance, so there is nothing to evaluate", list.display());
        }
    }
    if let Some(h) = args.holdout {
        let names = triseme::holdout::select(&corpus, h)?;
        corpus = corpus.split(&names)?.1;
    }
    let overlap: Vec<&str> = corpus
        .utterances
        .iter()
        .filter(|u| model.utterances.contains(&u.name))
        .map(|u| u.name.as_str())
        .collect();
    if !overlap.is_empty() {
        bars.note(&format!(
            "{} of the {} evaluated utterances were in the model's training corpus (e.g. {}): the numbers are not held-out",
            overlap.len(),
            corpus.utterances.len(),
            overlap[0]
        ));
    }
    let report = run_eval(&model, &corpus, &args, bars)?;
    bars.finish();
    let mut out = String::new();
    out.push_str(&format!(
        "{} utterances, {} frames; aligned reference frame, 3-D (px)\n",
        report.utterances.len(),
        report.pooled.values().next().map_or(0, |m| m.frames)
    ));
    let header = format!(
        "{:<14} {:>8} {:>8} {:>9} {:>7} {:>6} {:>6} {:>7} {:>6}\n",
        "method", "LVE px²", "lip px", "lower px", "open r", "amp", "speed", "closure", "reach"
    );
    out.push_str(&header);
    let fmt = |v: f64, w: usize| if v.is_finite() { format!("{v:>w$.3}") } else { format!("{:>w$}", "n/a") };
    let row = |name: &str, x: &triseme::eval::Metrics| {
        format!(
            "{:<14} {} {} {} {} {} {} {} {}\n",
            name,
            fmt(x.lve, 8),
            fmt(x.lip_error, 8),
            fmt(x.lower_face_error, 9),
            fmt(x.opening_correlation, 7),
            fmt(x.amplitude, 6),
            fmt(x.speed, 6),
            fmt(x.bilabial_closure, 7),
            fmt(x.open_vowel_reach, 6)
        )
    };
    for m in &report.order {
        if let Some(x) = report.pooled.get(m) {
            out.push_str(&row(m, x));
        }
    }
    if args.bootstrap > 0 {
        let reference = report.order.iter().find(|m| *m == "window-mlp").map(String::as_str);
        out.push_str(&format!(
            "95 % bootstrap intervals over utterances ({} resamples, seed 0){}:\n",
            args.bootstrap,
            if reference.is_some() { "; LVE ratio to window-mlp, paired" } else { "" }
        ));
        for m in &report.order {
            if let Some(ci) = triseme::eval::bootstrap(&report, m, reference, args.bootstrap, 0) {
                let iv = |i: triseme::eval::Interval| format!("[{:.3}, {:.3}]", i.low, i.high);
                out.push_str(&format!(
                    "{:<14} LVE {} r {} amp {} speed {} closure {}{}\n",
                    m,
                    iv(ci.lve),
                    iv(ci.opening_correlation),
                    iv(ci.amplitude),
                    iv(ci.speed),
                    iv(ci.bilabial_closure),
                    ci.lve_ratio.map(|r| format!(" ratio {}", iv(r))).unwrap_or_default()
                ));
            }
        }
    }
    if args.per_utterance {
        for u in &report.utterances {
            for m in &report.order {
                if let Some(x) = u.methods.get(m) {
                    out.push_str(&format!("{:<8} {}", u.name, row(m, x)));
                }
            }
        }
    }
    for (name, why) in &report.skipped {
        out.push_str(&format!("skipped {name}: {why}\n"));
    }
    print_stdout(&out)?;
    if let Some(path) = &args.json {
        let text = serde_json::to_string_pretty(&report)? + "\n";
        about(
            triseme::stages::formats::atomic::write_with(path, |w| w.write_all(text.as_bytes())),
            "writing",
            path,
        )?;
    }
    Ok(())
}

/// The methods of `triseme eval` and their report.
fn run_eval(
    model: &Model,
    corpus: &triseme::Corpus,
    args: &EvalArgs,
    bars: &Bars,
) -> Result<triseme::eval::EvalReport> {
    use triseme::eval::Method;
    use triseme::window::{self, WindowKind};
    let mut baselines = Vec::new();
    for b in &args.baseline {
        match b.to_ascii_lowercase().as_str() {
            "window" => {
                bars.stage("training the window baselines (ridge, MLP 2×1024)", None);
                baselines.push(("window-ridge", window::train(model, WindowKind::ridge_baseline())?));
                baselines.push(("window-mlp", window::train(model, WindowKind::mlp_baseline())?));
            }
            other => anyhow::bail!("unknown baseline {other:?} (known: window)"),
        }
    }
    let synthesizers: Vec<(triseme::RuleKind, Synthesizer<'_>)> =
        args.rules.iter().map(|&r| Synthesizer::new(model, r).map(|s| (r, s))).collect::<Result<_, _>>()?;
    let quartet = Synthesizer::new(model, triseme::RuleKind::Quartet)?;
    let options_for = |mode: triseme::SynthMode, synth: &Synthesizer<'_>| {
        let mode = resolve_mode(Some(mode), args.average, synth, bars);
        let base = SynthOptions::mode(mode);
        let o = SynthOptions { cutoff_hz: args.cutoff.or(base.cutoff_hz), ..base };
        match args.average {
            Some(a) => o.with_average(a),
            None => o,
        }
    };
    let modes =
        if args.synthesis.is_empty() { vec![triseme::SynthMode::Hybrid] } else { args.synthesis.clone() };
    if modes.contains(&triseme::SynthMode::Hybrid) && !quartet.has_target() {
        anyhow::bail!(
            "{}: this model has no target predictor, which the hybrid synthesis needs; rebuild it with `triseme build`, or pass --synthesis averaged,paper",
            args.model.display()
        );
    }
    let variant_synths: Vec<Option<Synthesizer<'_>>> = args
        .variants
        .iter()
        .map(|v| {
            v.same_quartet_cost
                .map(|c| Synthesizer::with_same_quartet_cost(model, triseme::RuleKind::Quartet, c))
                .transpose()
        })
        .collect::<Result<_, _>>()?;
    if !args.variants.is_empty() && !quartet.has_target() {
        anyhow::bail!(
            "{}: --variant scores the hybrid synthesis, which needs a target predictor",
            args.model.display()
        );
    }
    let mut methods: Vec<Method<'_>> =
        synthesizers.iter().map(|(r, s)| Method::synth(r.name(), s, options_for(modes[0], s))).collect();
    for &mode in &modes[1..] {
        methods.push(Method::synth(mode.name(), &quartet, options_for(mode, &quartet)));
    }
    for (v, s) in args.variants.iter().zip(&variant_synths) {
        let synth = s.as_ref().unwrap_or(&quartet);
        let options = v
            .apply(options_for(triseme::SynthMode::Hybrid, synth))
            .with_context(|| format!("--variant {v}"))?;
        methods.push(Method::synth(format!("hybrid[{v}]"), synth, options));
    }
    for (name, w) in &baselines {
        methods.push(Method::window(*name, model, w));
    }
    methods.push(Method::keyframes(model));
    methods.push(Method::mean_face(model));
    bars.stage("evaluating", None);
    Ok(triseme::eval::evaluate_methods(model, corpus, &methods)?)
}

pub(crate) fn embed(cmd: EmbedCommand, bars: &Bars) -> Result<()> {
    use triseme_core::Embedding;
    let (input, output) = match &cmd {
        EmbedCommand::Lle { input, output, .. } | EmbedCommand::Pca { input, output, .. } => (input, output),
    };
    let array = triseme::stages::formats::read_npy(input)?;
    let dtype = array.dtype();
    let points =
        array.into_matrix().with_context(|| format!("{}: expected an N×D array", input.display()))?;
    let t0 = std::time::Instant::now();
    let (result, what) = match cmd {
        EmbedCommand::Lle { neighbors, dim, reg, .. } => {
            bars.stage("LLE", None);
            let lle = triseme::stages::lle::LleParams {
                neighbors,
                dim,
                reg,
                ..triseme::stages::lle::LleParams::default()
            }
            .validate()?;
            let fit = lle.fit(&points).with_context(|| format!("LLE of {}", input.display()))?;
            let coordinates = triseme_core::Embedded::coordinates(&fit).clone();
            (coordinates, format!("LLE ({:?})", fit.report().solver))
        }
        EmbedCommand::Pca { dim, .. } => {
            bars.stage("PCA", None);
            let pca = triseme::stages::pca::Pca::fit_matrix(
                &triseme::stages::pca::PcaParams { components: dim, every: 1 },
                &points,
            )
            .with_context(|| format!("PCA of {}", input.display()))?;
            let explained: f64 = pca.explained_variance_ratio().iter().sum();
            (
                pca.project_all(points.iter_rows())?,
                format!("PCA ({} components, {:.2}% of the variance)", pca.components(), 100.0 * explained),
            )
        }
    };
    bars.finish();
    let shape = [result.rows(), result.cols()];
    match dtype {
        triseme::stages::formats::NpyDtype::F64 => {
            triseme::stages::formats::write_npy_f64(output, &shape, result.as_slice())?
        }
        _ => {
            let data: Vec<f32> = result.as_slice().iter().map(|&v| v as f32).collect();
            triseme::stages::formats::write_npy_f32(output, &shape, &data)?
        }
    }
    bars.note(&format!(
        "{}: {} {} points of {} dims → {} dims in {:.2} s",
        output.display(),
        what,
        points.rows(),
        points.cols(),
        result.cols(),
        t0.elapsed().as_secs_f64()
    ));
    Ok(())
}

/// `triseme demo`.
pub(crate) fn demo(out: &Path, corpus_dir: &Path, text: &str, bars: &Bars) -> Result<()> {
    let start = std::time::Instant::now();
    std::fs::create_dir_all(out).with_context(|| format!("creating {}", out.display()))?;
    let config = triseme::BuildConfig::default();
    bars.stage("loading corpus", None);
    let corpus = triseme::corpus::load(corpus_dir, &config.corpus, &|| {}).with_context(|| {
        format!("loading the corpus {} (run the demo from the repository root)", corpus_dir.display())
    })?;
    // Hold out the last two utterances to show a resynthesis next to its recording.
    let held: Vec<String> = corpus.utterances.iter().rev().take(2).map(|u| u.name.clone()).collect();
    let (train, held_out) = corpus.split(&held)?;
    let (model, report) = triseme::build(&train, &config, bars)?;
    bars.finish();
    let mut written: Vec<(String, std::path::PathBuf)> = Vec::new();
    let model_path = out.join("model.tsm");
    model.save(&model_path)?;
    written.push((format!("model built from {} utterances", report.utterances), model_path));

    // A new sentence, typed as text.
    let timed = triseme::text::timing(&model, text, 1.0, true)?;
    let synth = Synthesizer::new(&model, triseme::RuleKind::Quartet)?;
    let result = synth.synthesize(&timed.alignment, &SynthOptions::default())?;
    for ext in ["glb", "npy"] {
        let p = out.join(format!("sentence.{ext}"));
        write_animation(&model, &result.animation, &p)?;
        written.push((format!("\"{text}\" as .{ext}"), p));
    }
    written.extend(crate::rig::demo_outputs(&model, &result.animation, &timed.alignment, out)?);
    let page = out.join("sentence.html");
    triseme_view::write_page_from_files_with(
        &page,
        &out.join("sentence.glb"),
        None,
        Some(&out.join("sentence.rhubarb.tsv")),
        text,
    )?;
    written.push(("a page that plays it, with the Rhubarb mouth shape (works offline)".into(), page));
    let timing = out.join("sentence.TextGrid");
    triseme::stages::formats::write_alignment_textgrid(
        &timing,
        &timed.alignment,
        Some(&timed.words),
        triseme::stages::formats::TextGridFormat::Long,
    )?;
    written.push(("its timing (words, phones)".into(), timing));
    if let Some(triangles) = &model.triangles {
        bars.stage("rendering previews", None);
        let gif = out.join("sentence.gif");
        triseme::preview::write(
            triangles,
            &result.animation.frames,
            None,
            triseme::preview::ALIGNED,
            result.animation.fps,
            &gif,
        )?;
        written.push(("rendered preview of the sentence".into(), gif));

        // A held-out utterance resynthesised from its own alignment, above its recording.
        let u = &held_out.utterances[0];
        let resynth = synth.synthesize(&u.phones, &SynthOptions::default())?;
        let truth = model.registrar.register_named(&u.name, &u.landmarks)?.frames;
        let gif = out.join(format!("resynthesis-{}.gif", u.name));
        triseme::preview::write(
            triangles,
            &resynth.animation.frames,
            Some(&truth),
            triseme::preview::ALIGNED,
            resynth.animation.fps,
            &gif,
        )?;
        written.push((format!("held-out {} resynthesised (top) and recorded (bottom)", u.name), gif));
        bars.finish();
    }
    bars.stage("figures", None);
    let figures = out.join("figures");
    let files = triseme::figures::write_all(&model, &figures)?;
    bars.finish();
    written.push((format!("{} figure files of the model (Fig. 2-7)", files.len()), figures));

    let eval =
        triseme::eval::evaluate(&model, &held_out, &[triseme::RuleKind::Quartet], &SynthOptions::default())?;
    let mut text_out = String::new();
    text_out.push_str(&format!("triseme demo: done in {:.1} s\n", start.elapsed().as_secs_f64()));
    for (what, path) in &written {
        text_out.push_str(&format!("  {:<58} {}\n", what, path.display()));
    }
    text_out.push_str("held-out resynthesis (quartet rule) vs phoneme keyframes:\n");
    for m in ["quartet", "keyframes"] {
        if let Some(x) = eval.pooled.get(m) {
            text_out.push_str(&format!(
                "  {m:<10} LVE {:.3} px², lip error {:.3} px, lip-opening correlation {}\n",
                x.lve,
                x.lip_error,
                crate::values::correlation(x.opening_correlation)
            ));
        }
    }
    print_stdout(&text_out)?;
    Ok(())
}

/// `triseme table1`: the model's viseme table (Table 1 layout, TSV, learned only), unstable
/// quartets marked `?`, or the per-phoneme bootstrap (`--stability`).
pub(crate) fn table1(path: &Path, tsv: bool, learned: bool, stability: bool, resamples: usize) -> Result<()> {
    let m = Model::load(path)?;
    if tsv {
        let table = if learned { &m.learned } else { &m.table };
        let mut out = String::from("phoneme\tquartet\n");
        for (p, q) in table.iter() {
            out.push_str(&format!("{p}\t{q}\n"));
        }
        return print_stdout(&out);
    }
    if stability && resamples == 0 {
        anyhow::bail!("--stability needs --resamples of at least 1");
    }
    let boot = if resamples > 0 {
        triseme::stability::bootstrap(&m, resamples, 0)
            .with_context(|| format!("the stability of {}", path.display()))?
    } else {
        Vec::new()
    };
    let unstable: std::collections::BTreeSet<triseme_core::Phoneme> =
        boot.iter().filter(|s| !s.stable()).map(|s| s.phoneme).collect();
    let footer = if resamples > 0 {
        format!(
            "(? reproduced by fewer than {:.0} % of {resamples} bootstrap resamples of the viseme samples, seed 0: \
             `triseme table1 --stability` gives the numbers; {} of {} learned quartets are unstable)\n",
            100.0 * triseme::stability::STABLE_SHARE,
            unstable.len(),
            boot.len()
        )
    } else {
        String::new()
    };
    let out = if stability {
        let mut out = String::from("phoneme  quartet  samples  same    within 1  95 % interval per digit\n");
        for s in &boot {
            let iv: Vec<String> = s
                .digit_interval
                .iter()
                .map(|(a, b)| if a == b { a.to_string() } else { format!("{a}-{b}") })
                .collect();
            out.push_str(&format!(
                "{:<8} {}{} {:>8} {:>6.1}% {:>8.1}%  {}\n",
                s.phoneme.to_string(),
                s.quartet,
                if s.stable() { "    " } else { "?   " },
                s.samples,
                100.0 * s.same,
                100.0 * s.within_one,
                iv.join(" ")
            ));
        }
        out + &footer
    } else if learned {
        let mut out = String::new();
        for (q, phonemes) in m.learned.by_quartet() {
            let names: Vec<String> = phonemes
                .iter()
                .map(|p| if unstable.contains(p) { format!("{p}?") } else { p.to_string() })
                .collect();
            out.push_str(&format!("{q}  {}\n", names.join(", ")));
        }
        out + &footer
    } else {
        let mut out = m.table1_marked(&unstable);
        out.push_str("(† no samples in the corpus: the paper's Table 1 quartet; ‡ PIT)\n");
        out + &footer
    };
    print_stdout(&out)
}
