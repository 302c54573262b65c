//! Character output on the command line: `synth --format rhubarb|rhubarb-json|rhubarb-xml|arkit`
//! and `triseme retarget` (docs/characters.md).

use std::path::{Path, PathBuf};

use anyhow::{Context, Result};
use triseme::rig::CharacterFormat;
use triseme::{Model, Progress};
use triseme_rig::rhubarb::CueOptions;

use crate::commands::about;
use crate::progress::Bars;

/// Where a synthesis's timing comes from (the `--alignment`/`--text`/`--audio` options).
pub(crate) struct TimingSource<'a> {
    pub alignment: Option<&'a Path>,
    pub text: Option<&'a str>,
    pub audio: Option<&'a Path>,
    pub transcript: Option<&'a str>,
    /// How `audio` without `transcript` is recognised.
    pub recognizer: triseme::audio::Recognizer,
    pub rate: f64,
    pub guess_unknown: bool,
    /// How to read the alignment (`--tier`, `--speaker`, `--labels`, `--utterance`); `None`:
    /// the configured phone tier, labels detected.
    pub read: Option<triseme::stages::formats::ReadOptions>,
}

impl TimingSource<'_> {
    /// What Rhubarb's `metadata.soundFile` names: the audio, else the alignment file (absolute,
    /// as Rhubarb writes it), else nothing (text).
    pub fn sound_file(&self) -> String {
        self.audio
            .or(self.alignment)
            .map(|p| std::fs::canonicalize(p).unwrap_or_else(|_| p.to_path_buf()).display().to_string())
            .unwrap_or_default()
    }
}

/// The character-output options of `synth`.
pub(crate) struct SynthFormat<'a> {
    pub format: Option<CharacterFormat>,
    pub extended_shapes: &'a str,
    pub min_cue: f64,
    pub sound_file: &'a str,
}

/// `--format` if given, else Rhubarb TSV for a `.tsv` output, else `None` (the animation
/// exporters by extension).
fn format_for(output: &Path, format: Option<CharacterFormat>) -> Option<CharacterFormat> {
    format.or_else(|| {
        output
            .extension()
            .and_then(|e| e.to_str())
            .filter(|e| e.eq_ignore_ascii_case("tsv"))
            .map(|_| CharacterFormat::Rhubarb)
    })
}

/// Writes a synthesis: character output when asked for, else by extension.
pub(crate) fn write_synth_output(
    model: &Model,
    animation: &triseme_core::Animation,
    phones: &triseme_core::Alignment,
    how: &SynthFormat<'_>,
    output: &Path,
) -> Result<()> {
    let Some(format) = format_for(output, how.format) else {
        return crate::commands::write_animation(model, animation, output);
    };
    let set = how.extended_shapes.parse().with_context(|| "--extended-shapes".to_owned())?;
    let options = CueOptions { set, min_cue: how.min_cue };
    let calibration = triseme::rig::calibration(model)?;
    about(
        triseme::rig::write(output, format, &calibration, animation, phones, options, how.sound_file),
        "writing",
        output,
    )
}

/// `triseme retarget`.
#[derive(clap::Args)]
pub(crate) struct RetargetArgs {
    /// The rig: a .glb whose meshes have morph targets named like ARKit's blendshapes
    /// (`mesh.extras.targetNames`, as Blender exports them), or named through --map.
    rig: PathBuf,
    /// A synthesised animation (.npy from `triseme synth`, T×468×3, the corpus's convention);
    /// or give --alignment, --text or --audio to synthesise one here.
    #[arg(required_unless_present_any = ["alignment", "text", "audio"], conflicts_with_all = ["alignment", "text", "audio"])]
    animation: Option<PathBuf>,
    /// The model bundle (its corpus calibrates the blendshapes; it synthesises with --alignment/--text/--audio).
    #[arg(long)]
    model: PathBuf,
    /// Synthesise the timing of this alignment file (TextGrid, .lab, .phn, JSON).
    #[arg(long, conflicts_with_all = ["text", "audio"])]
    alignment: Option<PathBuf>,
    /// Synthesise this text.
    #[arg(long, conflicts_with = "audio")]
    text: Option<String>,
    /// Synthesise this audio (WAV), force-aligned to --transcript.
    #[arg(long, requires = "transcript")]
    audio: Option<PathBuf>,
    /// The words spoken in --audio.
    #[arg(long)]
    transcript: Option<String>,
    /// A TOML name map for rigs with other target names: a table named targets, of
    /// "rig target" = "arkitName" entries.
    #[arg(long)]
    map: Option<PathBuf>,
    /// Frames per second of the animation (default: the model corpus's).
    #[arg(long)]
    fps: Option<f64>,
    /// The output .glb (never the rig itself).
    #[arg(short, long)]
    output: PathBuf,
}

pub(crate) fn retarget(args: RetargetArgs, bars: &Bars) -> Result<()> {
    let model = Model::load(&args.model)?;
    let config = model.config()?;
    let fps = args.fps.unwrap_or(config.corpus.fps);
    let animation = if let Some(path) = &args.animation {
        let landmarks = triseme::stages::formats::read_npy_landmarks(path)?;
        let name = path.display().to_string();
        let frames = model.registrar.register_named(&name, &landmarks).map_err(triseme::Error::from)?.frames;
        (triseme_core::Animation { fps, frames, coefficients: None }, 0.0)
    } else {
        let source = TimingSource {
            alignment: args.alignment.as_deref(),
            text: args.text.as_deref(),
            audio: args.audio.as_deref(),
            transcript: args.transcript.as_deref(),
            recognizer: triseme::audio::Recognizer::DEFAULT,
            rate: 1.0,
            guess_unknown: true,
            read: None,
        };
        let (phones, _) = crate::commands::target_phones(&model, &config, &source, bars)?;
        let options = triseme::SynthOptions { fps, ..triseme::SynthOptions::default() };
        let result =
            triseme::Synthesizer::new(&model, triseme::RuleKind::Quartet)?.synthesize(&phones, &options)?;
        (result.animation, phones.start())
    };
    let (animation, start) = animation;
    let calibration = triseme::rig::calibration(&model)?;
    let frames = triseme::rig::mouth_frames(&animation)?;
    let weights = triseme_rig::arkit::solve_all(&frames, &calibration, fps, start + 0.5 / fps);
    let map = match &args.map {
        Some(p) => triseme::rig::read_map(p)?,
        None => triseme_rig::glb::NameMap::default(),
    };
    let report = triseme::rig::retarget(&args.rig, &map, &weights, &args.output)?;
    let meshes: Vec<String> = report
        .meshes
        .iter()
        .map(|(name, driven, all)| format!("{name} ({driven} of {all} targets)"))
        .collect();
    bars.note(&format!(
        "{}: {} frames at {fps} fps on {} node(s): {}",
        args.output.display(),
        report.frames,
        report.nodes,
        meshes.join(", ")
    ));
    Ok(())
}

/// The demo's character outputs: Rhubarb cues, the ARKit CSV, and the test rig animated with
/// them (when run from the repository root, where `fixtures/rig/head.glb` is).
pub(crate) fn demo_outputs(
    model: &Model,
    animation: &triseme_core::Animation,
    phones: &triseme_core::Alignment,
    out: &Path,
) -> Result<Vec<(String, PathBuf)>> {
    let calibration = triseme::rig::calibration(model)?;
    let mut written = Vec::new();
    for (format, name, what) in [
        (CharacterFormat::Rhubarb, "sentence.rhubarb.tsv", "Rhubarb mouth cues (A-H, X)"),
        (CharacterFormat::Arkit, "sentence.arkit.csv", "ARKit blendshape weights (Live Link Face CSV)"),
    ] {
        let path = out.join(name);
        triseme::rig::write(&path, format, &calibration, animation, phones, CueOptions::default(), "")?;
        written.push((what.to_owned(), path));
    }
    let rig = Path::new("fixtures/rig/head.glb");
    if rig.is_file() {
        let weights = triseme::rig::arkit(&calibration, animation, phones)?;
        let path = out.join("sentence.rig.glb");
        triseme::rig::retarget(rig, &Default::default(), &weights, &path)?;
        written.push(("the CC0 test rig driven by those weights".to_owned(), path));
    }
    Ok(written)
}
