//! Output for characters: Rhubarb mouth cues, ARKit blendshape weights (Live Link Face CSV) and
//! retargeting onto a user's glTF rig, composed from `triseme-rig` and a model.
//!
//! The per-speaker calibration is computed from the model itself, not stored in it: every
//! recorded trajectory of the triphone database is reconstructed through the face PCA at the
//! few mouth landmarks the features use ([`calibration`]). That is the recorded corpus as the
//! synthesis knows it, so the bundle format is unchanged and old bundles work.

use std::path::Path;

use triseme_core::{Alignment, Animation, Phoneme};
use triseme_rig::arkit::ArkitWeights;
use triseme_rig::glb::{Glb, NameMap, RetargetReport};
use triseme_rig::mouth::{FACEMESH_POINTS, LANDMARKS, NOSE_TIP};
use triseme_rig::rhubarb::{CueOptions, FrameTiming};
use triseme_rig::{Calibration, CalibrationSample, Cue, MouthFeatures, MouthFrame};

use crate::eval::pearson;
use crate::{Error, Model};

/// The character formats `triseme synth --format` writes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CharacterFormat {
    /// Rhubarb TSV (`time<TAB>shape`).
    Rhubarb,
    /// Rhubarb JSON (`metadata`, `mouthCues`).
    RhubarbJson,
    /// Rhubarb XML (`rhubarbResult`).
    RhubarbXml,
    /// ARKit blendshape weights as a Live Link Face CSV.
    Arkit,
}

impl std::str::FromStr for CharacterFormat {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        Ok(match s {
            "rhubarb" | "rhubarb-tsv" => CharacterFormat::Rhubarb,
            "rhubarb-json" => CharacterFormat::RhubarbJson,
            "rhubarb-xml" => CharacterFormat::RhubarbXml,
            "arkit" => CharacterFormat::Arkit,
            _ => {
                return Err(format!(
                    "unknown format {s:?} (expected rhubarb, rhubarb-json, rhubarb-xml or arkit)"
                ));
            }
        })
    }
}

fn require_facemesh(model: &Model) -> Result<(), Error> {
    if model.points < FACEMESH_POINTS {
        return Err(Error::Insufficient(format!(
            "mouth cues and ARKit weights are measured on MediaPipe FaceMesh landmarks (468); the model has {}",
            model.points
        )));
    }
    Ok(())
}

/// The per-speaker calibration of `model`: every frame of every recorded trajectory in its
/// triphone database, reconstructed through the face PCA at the mouth landmarks.
pub fn calibration(model: &Model) -> Result<Calibration, Error> {
    require_facemesh(model)?;
    let pca = &model.face_pca;
    let k = pca.components();
    // Per needed landmark: its row in the face region, if any.
    let wanted: Vec<usize> = LANDMARKS.iter().copied().chain([NOSE_TIP]).collect();
    let rows: Vec<Option<usize>> =
        wanted.iter().map(|&p| model.face_region.iter().position(|&r| r == p)).collect();
    let mut samples = Vec::new();
    for track in model.db.utterances() {
        let alignment = track.alignment();
        let fps = track.fps();
        let mut middles = Vec::new();
        for s in alignment.segments() {
            if matches!(s.phoneme, Phoneme::P | Phoneme::B | Phoneme::M) {
                let mid = 0.5 * (s.start + s.end);
                middles.push(((mid * fps).floor().max(0.0) as usize).min(track.frames() - 1));
            }
        }
        for t in 0..track.frames() {
            let c = track.frame(t);
            let mut pos = [[0.0f64; 3]; 12];
            for (slot, (&p, row)) in wanted.iter().zip(&rows).enumerate() {
                pos[slot] = match row {
                    Some(r) => {
                        let mut v = [0.0; 3];
                        for (d, out) in v.iter_mut().enumerate() {
                            let i = 3 * r + d;
                            *out = pca.mean()[i]
                                + (0..k).map(|j| f64::from(c[j]) * pca.component(j)[i]).sum::<f64>();
                        }
                        v
                    }
                    None => [model.mean_face[3 * p], model.mean_face[3 * p + 1], model.mean_face[3 * p + 2]],
                };
            }
            let frame =
                MouthFrame::from_lookup(|p| pos[wanted.iter().position(|&w| w == p).expect("wanted")]);
            let time = (t as f64 + 0.5) / fps;
            let phoneme = alignment.index_at(time).map_or(Phoneme::SIL, |i| alignment.segments()[i].phoneme);
            samples.push(CalibrationSample { frame, phoneme, bilabial_middle: middles.contains(&t) });
        }
    }
    Ok(Calibration::fit(&samples)?)
}

/// The mouth landmarks of every frame of an animation in the model's aligned frame.
pub fn mouth_frames(animation: &Animation) -> Result<Vec<MouthFrame>, Error> {
    let frames = &animation.frames;
    (0..frames.frames())
        .map(|t| {
            MouthFrame::from_flat(frames.frame(t)).ok_or_else(|| {
                Error::Insufficient(format!(
                    "the animation has {} landmarks per frame, FaceMesh needs {FACEMESH_POINTS}",
                    frames.points()
                ))
            })
        })
        .collect()
}

/// Mouth cues of an animation synthesised for `alignment` (frame `n` sampled at
/// `alignment.start() + (n + ½)/fps`, as synthesis does).
pub fn cues(
    calibration: &Calibration,
    animation: &Animation,
    alignment: &Alignment,
    options: CueOptions,
) -> Result<Vec<Cue>, Error> {
    let features: Vec<MouthFeatures> = mouth_frames(animation)?.iter().map(MouthFrame::features).collect();
    let timing = FrameTiming { fps: animation.fps, start: alignment.start(), end: alignment.end() };
    Ok(triseme_rig::rhubarb::cues(&features, alignment, calibration, timing, options)?)
}

/// ARKit weights of every frame of an animation synthesised for `alignment`.
pub fn arkit(
    calibration: &Calibration,
    animation: &Animation,
    alignment: &Alignment,
) -> Result<ArkitWeights, Error> {
    let frames = mouth_frames(animation)?;
    let first = alignment.start() + 0.5 / animation.fps;
    Ok(triseme_rig::arkit::solve_all(&frames, calibration, animation.fps, first))
}

fn write_text(path: &Path, text: &str) -> Result<(), Error> {
    triseme_formats::atomic::write_with(path, |w| w.write_all(text.as_bytes()))
        .map_err(|e| triseme_formats::FormatError::io(path, e))?;
    Ok(())
}

/// Writes `animation` (synthesised for `alignment`) in a character format, atomically.
/// `sound_file` is what Rhubarb's `metadata.soundFile` names (the audio or timing source).
pub fn write(
    path: &Path,
    format: CharacterFormat,
    calibration: &Calibration,
    animation: &Animation,
    alignment: &Alignment,
    options: CueOptions,
    sound_file: &str,
) -> Result<(), Error> {
    let text = match format {
        CharacterFormat::Arkit => {
            triseme_rig::arkit::live_link_csv(&arkit(calibration, animation, alignment)?)
        }
        _ => {
            let cues = cues(calibration, animation, alignment, options)?;
            match format {
                CharacterFormat::Rhubarb => triseme_rig::rhubarb::tsv(&cues, options.set),
                CharacterFormat::RhubarbJson => triseme_rig::rhubarb::json(&cues, options.set, sound_file),
                _ => triseme_rig::rhubarb::xml(&cues, options.set, sound_file),
            }
        }
    };
    write_text(path, &text)
}

/// Reads a name map (`--map`): a TOML `[targets]` table of `"rig name" = "arkitName"`.
pub fn read_map(path: &Path) -> Result<NameMap, Error> {
    let text = std::fs::read_to_string(path).map_err(|e| triseme_formats::FormatError::io(path, e))?;
    Ok(NameMap::parse_toml(&text, &path.display().to_string())?)
}

/// Writes `rig` with the weights added as a morph-target animation to `output`, atomically.
/// Refuses to overwrite the rig itself.
pub fn retarget(
    rig: &Path,
    map: &NameMap,
    weights: &ArkitWeights,
    output: &Path,
) -> Result<RetargetReport, Error> {
    let same = match (std::fs::canonicalize(rig), std::fs::canonicalize(output)) {
        (Ok(a), Ok(b)) => a == b,
        _ => false,
    };
    if same {
        return Err(Error::Insufficient(format!(
            "{}: the output would overwrite the input rig; choose another -o",
            output.display()
        )));
    }
    let bytes = std::fs::read(rig).map_err(|e| triseme_formats::FormatError::io(rig, e))?;
    let origin = rig.display().to_string();
    let mut glb = Glb::parse(&bytes, &origin)?;
    let times: Vec<f32> = (0..weights.frames.len()).map(|n| weights.time(n) as f32).collect();
    let report = triseme_rig::glb::add_weight_animation(
        &mut glb,
        &origin,
        map,
        &times,
        &weights.frames,
        "triseme lip sync",
    )?;
    let out = glb.to_bytes();
    triseme_formats::atomic::write_with(output, |w| w.write_all(&out))
        .map_err(|e| triseme_formats::FormatError::io(output, e))?;
    Ok(report)
}

/// What [`validate`] measures on held-out utterances.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct CharacterValidation {
    /// Utterances compared.
    pub utterances: usize,
    /// Frames compared (synthesised and recorded, both finite).
    pub frames: usize,
    /// P, B and M phones whose middle was looked up.
    pub bilabials: usize,
    /// Share of those whose cue at the middle is A.
    pub bilabial_a: f64,
    /// The same share on the cues of the *recorded* landmarks (what the rules make of real motion).
    pub bilabial_a_recorded: f64,
    /// Pooled Pearson r of the synthesised `jawOpen` with the recorded lip opening |p13 − p14|.
    pub jaw_open_r: f64,
    /// Pooled r of the synthesised lip opening |p13 − p14| with the recorded one (the synthesis
    /// alone, before the solver: the ceiling for `jaw_open_r`).
    pub opening_r: f64,
    /// Pooled r of `jawOpen` solved on the recorded landmarks with the recorded |p13 − p14|
    /// (the solver alone, no synthesis).
    pub jaw_open_r_recorded: f64,
    /// Pooled r of synthesised `mouthClose`, `mouthFunnel`, `mouthPucker` with the same
    /// blendshape solved on the recorded landmarks (their geometry).
    pub follow_r: Vec<(String, f64)>,
    /// Weights outside `[0, 1]` or non-finite, over all 52 blendshapes and frames (must be 0).
    pub out_of_range: usize,
    /// Share of frames per cue shape (synthesised), for orientation.
    pub shapes: Vec<(String, f64)>,
}

/// Resynthesises every utterance of `held_out` from its own alignment and compares the character
/// output with the recording (see [`CharacterValidation`]).
pub fn validate(
    model: &Model,
    held_out: &crate::Corpus,
    synth_options: &crate::SynthOptions,
) -> Result<CharacterValidation, Error> {
    let cal = calibration(model)?;
    let synth = crate::Synthesizer::new(model, crate::RuleKind::Quartet)?;
    let names = ["mouthClose", "mouthFunnel", "mouthPucker"];
    let idx: Vec<usize> = names.iter().map(|n| triseme_rig::arkit::index_of(n).expect("ARKit")).collect();
    let jaw = triseme_rig::arkit::index_of("jawOpen").expect("ARKit");
    let (mut jaw_syn, mut jaw_rec, mut gap_rec, mut gap_syn) =
        (Vec::new(), Vec::new(), Vec::new(), Vec::new());
    let mut follow: Vec<(Vec<f64>, Vec<f64>)> = vec![(Vec::new(), Vec::new()); names.len()];
    let (mut bilabials, mut a_syn, mut a_rec, mut out_of_range, mut frames) = (0, 0, 0, 0, 0);
    let mut shape_frames = std::collections::BTreeMap::<char, usize>::new();
    let options = CueOptions::default();
    for u in &held_out.utterances {
        let result = synth.synthesize(&u.phones, synth_options)?;
        let recorded = model.registrar.register_named(&u.name, &u.landmarks)?.frames;
        let recorded = Animation { fps: synth_options.fps, frames: recorded, coefficients: None };
        let syn_w = arkit(&cal, &result.animation, &u.phones)?;
        let syn_cues = cues(&cal, &result.animation, &u.phones, options)?;
        // Recorded frames may be missing (NaN); their cues are taken on the finite ones only.
        let rec_frames = &recorded.frames;
        let n = result.animation.frames.frames().min(rec_frames.frames());
        for t in 0..n {
            let row = &syn_w.frames[t];
            out_of_range += row.iter().filter(|v| !(v.is_finite() && (0.0..=1.0).contains(*v))).count();
            let Some(rec) = MouthFrame::from_flat(rec_frames.frame(t)) else { continue };
            if rec_frames.frame(t).iter().any(|v| !v.is_finite()) {
                continue;
            }
            frames += 1;
            let rec_w = triseme_rig::arkit::solve(&rec, &cal);
            let (p13, p14) = (rec_frames.point(t, 13), rec_frames.point(t, 14));
            let d = (0..3).map(|k| (f64::from(p13[k]) - f64::from(p14[k])).powi(2)).sum::<f64>().sqrt();
            gap_rec.push(d);
            let frame = &result.animation.frames;
            let (s13, s14) = (frame.point(t, 13), frame.point(t, 14));
            gap_syn.push((0..3).map(|k| (f64::from(s13[k]) - f64::from(s14[k])).powi(2)).sum::<f64>().sqrt());
            jaw_syn.push(f64::from(row[jaw]));
            jaw_rec.push(f64::from(rec_w[jaw]));
            for (k, &i) in idx.iter().enumerate() {
                follow[k].0.push(f64::from(row[i]));
                follow[k].1.push(f64::from(rec_w[i]));
            }
        }
        for c in &syn_cues {
            let len = ((c.end - c.start) * synth_options.fps).round() as usize;
            *shape_frames.entry(c.shape.letter()).or_default() += len;
        }
        let rec_cues = if (0..rec_frames.frames()).all(|t| rec_frames.frame(t).iter().all(|v| v.is_finite()))
        {
            Some(cues(&cal, &recorded, &u.phones, options)?)
        } else {
            None
        };
        for s in u.phones.segments() {
            if matches!(s.phoneme, Phoneme::P | Phoneme::B | Phoneme::M) {
                let mid = 0.5 * (s.start + s.end);
                bilabials += 1;
                if triseme_rig::rhubarb::shape_at(&syn_cues, mid) == Some(triseme_rig::Shape::A) {
                    a_syn += 1;
                }
                if let Some(rc) = &rec_cues
                    && triseme_rig::rhubarb::shape_at(rc, mid) == Some(triseme_rig::Shape::A)
                {
                    a_rec += 1;
                }
            }
        }
    }
    let total: usize = shape_frames.values().sum();
    Ok(CharacterValidation {
        utterances: held_out.utterances.len(),
        frames,
        bilabials,
        bilabial_a: a_syn as f64 / bilabials.max(1) as f64,
        bilabial_a_recorded: a_rec as f64 / bilabials.max(1) as f64,
        jaw_open_r: pearson(&jaw_syn, &gap_rec),
        opening_r: pearson(&gap_syn, &gap_rec),
        jaw_open_r_recorded: pearson(&jaw_rec, &gap_rec),
        follow_r: names.iter().zip(&follow).map(|(n, (a, b))| ((*n).to_owned(), pearson(a, b))).collect(),
        out_of_range,
        shapes: shape_frames.iter().map(|(c, n)| (c.to_string(), *n as f64 / total.max(1) as f64)).collect(),
    })
}

/// Which utterances [`validate_corpus`] holds out.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum HeldOut {
    /// The last `n` rows of the corpus's `manifest.tsv` (the README's GRID protocol: 100).
    ManifestTail(usize),
    /// The last `n` utterances in name order (what `triseme demo` holds out: 2).
    NameTail(usize),
}

/// Builds a model of `corpus_dir` without the held-out utterances and runs [`validate`] on them.
pub fn validate_corpus(corpus_dir: &Path, held_out: HeldOut) -> Result<CharacterValidation, Error> {
    let config = crate::BuildConfig::default();
    let corpus = crate::corpus::load(corpus_dir, &config.corpus, &|| {})?;
    let names: Vec<String> = corpus.utterances.iter().map(|u| u.name.clone()).collect();
    let held: Vec<String> = match held_out {
        HeldOut::NameTail(n) => names.iter().rev().take(n).cloned().collect(),
        HeldOut::ManifestTail(n) => {
            let path = corpus_dir.join("manifest.tsv");
            let text =
                std::fs::read_to_string(&path).map_err(|e| triseme_formats::FormatError::io(&path, e))?;
            text.lines()
                .skip(1)
                .filter_map(|l| l.split('\t').next())
                .filter(|n| names.iter().any(|m| m == n))
                .map(str::to_owned)
                .collect::<Vec<_>>()
                .into_iter()
                .rev()
                .take(n)
                .collect()
        }
    };
    let (train, test) = corpus.split(&held)?;
    let (model, _) = crate::build(&train, &config, &crate::Quiet)?;
    let options = crate::SynthOptions { fps: config.corpus.fps, ..crate::SynthOptions::default() };
    validate(&model, &test, &options)
}
