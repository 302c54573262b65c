//! The larger subcommands.

use std::path::Path;

use anyhow::{Context, Result};
use triseme::synth::{SynthOptions, Synthesizer};
use triseme::{Model, Progress};

use crate::progress::Bars;
use crate::{EmbedCommand, EvalArgs, SynthArgs, print_stdout, read_list};

pub(crate) fn synth(args: SynthArgs, bars: &Bars) -> Result<()> {
    let t0 = std::time::Instant::now();
    let model = Model::load(&args.model)?;
    let config = model.config()?;
    let load = t0.elapsed();
    let (phones, words) = if let Some(path) = &args.alignment {
        triseme::corpus::read_alignment(path, &config.corpus.phone_tier)?
    } else if let Some(text) = &args.text {
        let timed = triseme::text::timing(&model, text, args.rate, args.guess_unknown)?;
        let guessed: Vec<&str> = timed.transcript.guessed().map(|w| w.written.as_str()).collect();
        if !guessed.is_empty() {
            bars.note(&format!("not in the dictionary, pronounced by rule: {}", guessed.join(", ")));
        }
        (timed.alignment, Some(timed.words))
    } else if let (Some(audio), Some(transcript)) = (&args.audio, &args.transcript) {
        let aligned = triseme::audio::align_file(audio, transcript)?;
        if triseme::audio::ALIGNER == "even" {
            bars.note("this build has no PocketSphinx: the phones are spread evenly over the speech (build with --features pocketsphinx for forced alignment)");
        }
        (aligned.alignment, Some(aligned.words))
    } else {
        unreachable!("clap requires --alignment, --text or --audio");
    };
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
        triseme_formats::write_alignment_textgrid(
            path,
            &phones,
            words.as_deref(),
            triseme_formats::TextGridFormat::Long,
        )?;
    }
    let options = SynthOptions {
        fps: args.fps.unwrap_or(config.corpus.fps),
        cutoff_hz: (!args.no_filter).then_some(args.cutoff),
        expressions: args.expressions,
        extra_expressions: Vec::new(),
        average: args.average,
    };
    let t1 = std::time::Instant::now();
    let synth = Synthesizer::new(&model, args.rule)?;
    let result = synth.synthesize(&phones, &options)?;
    let took = t1.elapsed();
    write_animation(&model, &result.animation, &args.output)?;
    bars.note(&format!(
        "{}: {} frames at {} fps, rule {}, cost {:.3} (model loaded in {:.1} ms, synthesis {:.1} ms)",
        args.output.display(),
        result.animation.frames.frames(),
        options.fps,
        args.rule.name(),
        result.selection.total,
        load.as_secs_f64() * 1e3,
        took.as_secs_f64() * 1e3
    ));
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
    let config = model.config()?;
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
    bars.stage("evaluating", None);
    let options =
        SynthOptions { average: args.average, cutoff_hz: Some(args.cutoff), ..SynthOptions::default() };
    let report = triseme::eval::evaluate(&model, &corpus, &args.rules, &options)?;
    bars.finish();
    let mut out = String::new();
    out.push_str(&format!(
        "{} utterances, {} frames; aligned reference frame, image plane (px)\n",
        report.utterances.len(),
        report.pooled.values().next().map_or(0, |m| m.frames)
    ));
    out.push_str(&format!(
        "{:<12} {:>10} {:>10} {:>12} {:>10}\n",
        "method", "LVE px²", "lip px", "lower px", "open r"
    ));
    let order: Vec<String> = args
        .rules
        .iter()
        .map(|r| r.name().to_owned())
        .chain(["keyframes".into(), "mean-face".into()])
        .collect();
    for m in &order {
        if let Some(x) = report.pooled.get(m) {
            out.push_str(&format!(
                "{:<12} {:>10.3} {:>10.3} {:>12.3} {:>10.3}\n",
                m, x.lve, x.lip_error, x.lower_face_error, x.opening_correlation
            ));
        }
    }
    if args.per_utterance {
        for u in &report.utterances {
            for m in &order {
                if let Some(x) = u.methods.get(m) {
                    out.push_str(&format!(
                        "{:<8} {:<12} {:>10.3} {:>10.3} {:>12.3} {:>10.3}\n",
                        u.name, m, x.lve, x.lip_error, x.lower_face_error, x.opening_correlation
                    ));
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
        about(triseme_formats::atomic::write_with(path, |w| w.write_all(text.as_bytes())), "writing", path)?;
    }
    Ok(())
}

pub(crate) fn embed(cmd: EmbedCommand, bars: &Bars) -> Result<()> {
    use triseme_core::Embedding;
    let (input, output) = match &cmd {
        EmbedCommand::Lle { input, output, .. } | EmbedCommand::Pca { input, output, .. } => (input, output),
    };
    let array = triseme_formats::read_npy(input)?;
    let dtype = array.dtype();
    let points =
        array.into_matrix().with_context(|| format!("{}: expected an N×D array", input.display()))?;
    let t0 = std::time::Instant::now();
    let (result, what) = match cmd {
        EmbedCommand::Lle { neighbors, dim, reg, .. } => {
            bars.stage("LLE", None);
            let lle = triseme_lle::LleParams { neighbors, dim, reg, ..triseme_lle::LleParams::default() }
                .validate()?;
            let fit = lle.fit(&points).with_context(|| format!("LLE of {}", input.display()))?;
            let coordinates = triseme_core::Embedded::coordinates(&fit).clone();
            (coordinates, format!("LLE ({:?})", fit.report().solver))
        }
        EmbedCommand::Pca { dim, .. } => {
            bars.stage("PCA", None);
            let pca =
                triseme_pca::Pca::fit_matrix(&triseme_pca::PcaParams { components: dim, every: 1 }, &points)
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
        triseme_formats::NpyDtype::F64 => triseme_formats::write_npy_f64(output, &shape, result.as_slice())?,
        _ => {
            let data: Vec<f32> = result.as_slice().iter().map(|&v| v as f32).collect();
            triseme_formats::write_npy_f32(output, &shape, &data)?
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
    let page = out.join("sentence.html");
    let glb = std::fs::read(out.join("sentence.glb")).context("reading the demo's .glb")?;
    triseme_view::write_page(&page, &glb, None, text)?;
    written.push(("a page that plays it (open in a browser; works offline)".into(), page));
    let timing = out.join("sentence.TextGrid");
    triseme_formats::write_alignment_textgrid(
        &timing,
        &timed.alignment,
        Some(&timed.words),
        triseme_formats::TextGridFormat::Long,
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
                "  {m:<10} LVE {:.3} px², lip error {:.3} px, lip-opening correlation {:.3}\n",
                x.lve, x.lip_error, x.opening_correlation
            ));
        }
    }
    print_stdout(&text_out)?;
    Ok(())
}
