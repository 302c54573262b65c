//! Building a model from a corpus: the paper's setup phase (§2–§5), composed from the stage
//! crates.
//!
//! registration → face PCA (every m-th frame, all frames projected) → lip PCA (9 points →
//! 8-D) → thinning (knee of the decay curve) → LLE (6 neighbours → 6-D) → viseme samples
//! (first frame of each phone, at its kept representative's LLE coordinates) → star axes and
//! quartets → table completed by fallbacks → cluster means → triphone database.

use std::collections::BTreeMap;
use std::time::Instant;

use rayon::prelude::*;
use triseme_core::{Embedded, Embedding, Matrix, Phoneme, Registered, VisemeTable};
use triseme_lle::LleParams;
use triseme_pca::{Pca, PcaParams};
use triseme_registration::{RegionSpec, Registrar, RegistrationConfig};
use triseme_selection::{TriphoneDb, UtteranceTrack, timing};
use triseme_viseme_model::{
    AxisOrder, BranchStrategy, ShellMetric, StarAxes, StarCoder, StarParams, Weighting,
};

use crate::Error;
use crate::config::{BranchFinder, BuildConfig, LandmarkSet, StarSpace, Threshold};
use crate::corpus::Corpus;
use crate::model::{LleSummary, Model, QuartetSource, ThinningSummary};
use crate::progress::Progress;

/// Numbers worth reporting about a build (what `triseme build` prints).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct BuildReport {
    /// Utterances and frames loaded.
    pub utterances: usize,
    /// Total frames.
    pub frames: usize,
    /// Missing frames filled by interpolation.
    pub filled_frames: usize,
    /// Missing frames that could not be filled (their utterances are left out of the database).
    pub unfilled_frames: usize,
    /// Utterances left out because of unfilled frames.
    pub skipped_utterances: Vec<String>,
    /// Frames dropped as implausible at registration, per utterance.
    pub outlier_frames: Vec<(String, Vec<usize>)>,
    /// Median distance (px) of the stable landmarks from their mean aligned position.
    pub stable_median_px: f64,
    /// The face PCA's subsampling step m and sample count.
    pub face_subsample: (usize, usize),
    /// Cumulative explained-variance ratio of the face PCA's kept components.
    pub face_explained: f64,
    /// Components kept by the face PCA.
    pub face_components: usize,
    /// Cumulative explained-variance ratio of the lip PCA.
    pub lip_explained: f64,
    /// Phonemes whose quartet fell back to the paper's Table 1.
    pub fallback_table1: Vec<Phoneme>,
    /// Phonemes whose quartet fell back to PIT.
    pub fallback_pit: Vec<Phoneme>,
    /// Triphones in the database.
    pub triphones: usize,
    /// The target predictor trained (`mlp`, `ridge`), if any.
    pub target: Option<String>,
    /// Seconds per stage.
    pub seconds: Vec<(&'static str, f64)>,
}

/// The indices of a configured landmark set, checked against the point count.
pub(crate) fn resolve_set(set: &LandmarkSet, points: usize) -> Result<Vec<usize>, Error> {
    let spec = match set {
        LandmarkSet::Named(n) => RegionSpec::Named(n.clone()),
        LandmarkSet::Indices(i) => RegionSpec::Indices(i.clone()),
    };
    Ok(spec.resolve(points)?)
}

/// Frame numbers for a note: the first ten, then how many more.
fn list_frames(frames: &[usize]) -> String {
    let shown: Vec<String> = frames.iter().take(10).map(|t| t.to_string()).collect();
    match frames.len() {
        n if n > 10 => format!("{} and {} more", shown.join(", "), n - 10),
        _ => shown.join(", "),
    }
}

fn gather(frame: &[f32], region: &[usize]) -> Vec<f64> {
    let mut v = Vec::with_capacity(3 * region.len());
    for &i in region {
        v.extend(frame[3 * i..3 * i + 3].iter().map(|&x| f64::from(x)));
    }
    v
}

fn frame_is_valid(frame: &[f32]) -> bool {
    frame.iter().all(|v| v.is_finite())
}

/// Builds a model from `corpus`.
pub fn build(
    corpus: &Corpus,
    config: &BuildConfig,
    progress: &dyn Progress,
) -> Result<(Model, BuildReport), Error> {
    config.validate("<config>")?;
    config.validate_regions("<config>", corpus.points)?;
    let mut report =
        BuildReport { utterances: corpus.utterances.len(), frames: corpus.frames(), ..Default::default() };
    let mut clock = Instant::now();
    let mut lap = |report: &mut BuildReport, name: &'static str| {
        report.seconds.push((name, clock.elapsed().as_secs_f64()));
        clock = Instant::now();
    };
    let points = corpus.points;
    let fps = config.corpus.fps;

    // Registration.
    progress.stage("registration", Some(corpus.utterances.len() as u64));
    let reg_config = RegistrationConfig {
        stable: resolve_set(&config.regions.stable, points)?,
        coordinate_scale: config.corpus.coordinate_scale,
        max_gap: config.corpus.max_gap,
        max_edge_gap: config.corpus.max_gap,
        ..RegistrationConfig::default()
    };
    let registrar =
        Registrar::fit_named(reg_config, corpus.utterances.iter().map(|u| (u.name.clone(), &u.landmarks)))?;
    let registered: Vec<Registered> = corpus
        .utterances
        .par_iter()
        .map(|u| {
            let r = registrar.register_named(&u.name, &u.landmarks);
            progress.advance(1);
            r
        })
        .collect::<Result<_, _>>()?;
    report.filled_frames = registered.iter().map(|r| r.filled.len()).sum();
    report.unfilled_frames = registered.iter().map(|r| r.unfilled.len()).sum();
    for (u, r) in corpus.utterances.iter().zip(&registered) {
        if !r.outliers.is_empty() {
            progress.note(&format!(
                "{}: {} implausible frame(s) dropped as missing (a landmark far outside the face, or a head pose that does not fit): frames {}",
                u.npy_path.display(),
                r.outliers.len(),
                list_frames(&r.outliers)
            ));
            report.outlier_frames.push((u.name.clone(), r.outliers.clone()));
        }
    }
    let usable: Vec<bool> = registered.iter().map(|r| r.unfilled.is_empty()).collect();
    for (u, ok) in corpus.utterances.iter().zip(&usable) {
        if !ok {
            report.skipped_utterances.push(u.name.clone());
            progress.note(&format!("{}: frames that could not be filled; left out of the model", u.name));
        }
    }
    let stable_idx = registrar.config().stable.clone();
    report.stable_median_px = stable_median(&registered, &stable_idx);
    lap(&mut report, "registration");

    // The mean aligned face (outside the PCA region the face stays at it).
    let mut mean_face = vec![0.0f64; 3 * points];
    let mut valid_count = 0usize;
    for r in &registered {
        for t in 0..r.frames.frames() {
            let f = r.frames.frame(t);
            if frame_is_valid(f) {
                valid_count += 1;
                mean_face.iter_mut().zip(f).for_each(|(m, &v)| *m += f64::from(v));
            }
        }
    }
    if valid_count < 3 {
        return Err(Error::Insufficient(format!(
            "the corpus has {valid_count} usable frames; a model needs many more"
        )));
    }
    mean_face.iter_mut().for_each(|m| *m /= valid_count as f64);

    // Face PCA, fitted on every m-th valid frame; every frame of the usable utterances is
    // projected one at a time (never one dense T × 3n matrix).
    progress.stage("face PCA", None);
    let face_region = resolve_set(&config.regions.face, points)?;
    let k = config.pca.components;
    let every =
        if config.pca.subsample > 0 { config.pca.subsample } else { (valid_count / (10 * k)).clamp(1, 100) };
    let valid_frames = || {
        registered
            .iter()
            .flat_map(|r| (0..r.frames.frames()).map(move |t| r.frames.frame(t)))
            .filter(|f| frame_is_valid(f))
    };
    let face_pca =
        Pca::fit(&PcaParams { components: k, every }, valid_frames().map(|f| gather(f, &face_region)))
            .map_err(|error| Error::Pca { stage: "face PCA", error })?;
    report.face_subsample = (every, face_pca.samples());
    report.face_components = face_pca.components();
    report.face_explained = face_pca.explained_variance_ratio().iter().sum();
    let face_coeffs: Vec<Option<Matrix>> = registered
        .par_iter()
        .zip(&usable)
        .map(|(r, &ok)| {
            if !ok {
                return Ok(None);
            }
            let rows = (0..r.frames.frames()).map(|t| gather(r.frames.frame(t), &face_region));
            face_pca.project_all(rows).map(Some)
        })
        .collect::<Result<_, _>>()
        .map_err(|error| Error::Pca { stage: "face PCA", error })?;
    lap(&mut report, "face PCA");

    // Lip PCA (the paper's nine points → 8-D), on every frame of the usable utterances.
    progress.stage("lip PCA", None);
    let lip_region = resolve_set(&config.regions.lips, points)?;
    let lip_frames = || {
        registered
            .iter()
            .zip(&usable)
            .filter(|(_, ok)| **ok)
            .flat_map(|(r, _)| (0..r.frames.frames()).map(move |t| r.frames.frame(t)))
    };
    let lip_pca = Pca::fit(
        &PcaParams { components: config.pca.lip_components, every: 1 },
        lip_frames().map(|f| gather(f, &lip_region)),
    )
    .map_err(|error| Error::Pca { stage: "lip PCA", error })?;
    report.lip_explained = lip_pca.explained_variance_ratio().iter().sum();
    let lip_vectors = lip_pca
        .project_all(lip_frames().map(|f| gather(f, &lip_region)))
        .map_err(|error| Error::Pca { stage: "lip PCA", error })?;
    lap(&mut report, "lip PCA");

    // Where each usable utterance's frames start in the concatenated sample list.
    let mut offsets = vec![usize::MAX; registered.len()];
    let mut next = 0usize;
    for (i, r) in registered.iter().enumerate() {
        if usable[i] {
            offsets[i] = next;
            next += r.frames.frames();
        }
    }

    // Thinning at the knee of the decay curve (or a fixed threshold).
    progress.stage("thinning", None);
    let thresholds = triseme_lle::thinning::default_thresholds(&lip_vectors, 40)?;
    // One thinner for the curve and the chosen threshold (they share a k-d tree and lists).
    let thinner = triseme_lle::Thinner::new(&lip_vectors, &thresholds)?;
    let curve = thinner.decay_curve();
    let (threshold, automatic) = match config.lle.threshold {
        Threshold::Fixed(k) => (k, false),
        Threshold::Auto(_) => match triseme_lle::knee(&curve) {
            Some(knee) => (knee.threshold, true),
            None => (0.0, true),
        },
    };
    let thinning = thinner.thin(threshold)?;
    let kept_points = thinning.kept_points(&lip_vectors);
    let thinning_summary = ThinningSummary {
        threshold,
        automatic,
        samples: lip_vectors.rows(),
        kept: thinning.kept.len(),
        curve_thresholds: curve.thresholds.clone(),
        curve_kept: curve.kept.clone(),
    };
    lap(&mut report, "thinning");

    // LLE on the kept samples.
    progress.stage("LLE", None);
    let lle = LleParams {
        neighbors: config.lle.neighbors,
        dim: config.lle.dim,
        reg: config.lle.reg,
        ..LleParams::default()
    }
    .validate()?;
    let embedding = lle.fit(&kept_points)?;
    let manifold = embedding.coordinates().clone();
    let fit = embedding.report();
    let lle_summary = LleSummary {
        eigenvalues: fit.eigenvalues.clone(),
        max_rel_residual: fit.max_rel_residual,
        solver: format!("{:?}", fit.solver),
    };
    lap(&mut report, "LLE");

    // Viseme samples: the first frame of every phone occurrence, at the LLE coordinates of the
    // kept sample it was merged into (the paper adds a removed sample's frame label to the
    // sample that remains).
    progress.stage("viseme model", None);
    let mut manifold_phonemes = vec![Phoneme::SIL; thinning.kept.len()];
    let mut samples: BTreeMap<Phoneme, Vec<Vec<f64>>> = BTreeMap::new();
    let mut sample_frames: BTreeMap<Phoneme, Vec<(usize, usize)>> = BTreeMap::new();
    for (ui, u) in corpus.utterances.iter().enumerate() {
        if !usable[ui] {
            continue;
        }
        let frames = registered[ui].frames.frames();
        for (j, &g) in thinning.kept.iter().enumerate() {
            if g >= offsets[ui] && g < offsets[ui] + frames {
                let t = timing::frame_centre(g - offsets[ui], fps);
                if let Some(s) = u.phones.index_at(t) {
                    manifold_phonemes[j] = u.phones.segments()[s].phoneme;
                }
            }
        }
        for seg in u.phones.segments() {
            let f = timing::nearest_frame(seg.start, fps, frames);
            let rep = thinning.representative[offsets[ui] + f];
            let coords = match config.viseme.space {
                StarSpace::Lle => manifold.row(rep).to_vec(),
                StarSpace::Lips => lip_vectors.row(offsets[ui] + f).to_vec(),
            };
            samples.entry(seg.phoneme).or_default().push(coords);
            sample_frames.entry(seg.phoneme).or_default().push((ui, f));
        }
    }
    let viseme_samples: BTreeMap<Phoneme, Matrix> =
        samples.iter().map(|(&p, rows)| (p, Matrix::from_rows(rows))).collect();
    let star_points = match config.viseme.space {
        StarSpace::Lle => &manifold,
        StarSpace::Lips => &kept_points,
    };
    let strategy = match config.viseme.branches {
        BranchFinder::Auto => BranchStrategy::Auto,
        BranchFinder::Pieces => BranchStrategy::Pieces(ShellMetric::Geodesic),
        BranchFinder::Directions => BranchStrategy::Directions,
    };
    let star = StarAxes::fit(
        star_points,
        &StarParams {
            clusters: config.viseme.clusters,
            strategy,
            extremity_quantile: config.viseme.extremity_quantile,
            ..StarParams::default()
        },
    )?;
    let paper = triseme_taxonomy::paper_table1();
    let order = if config.viseme.match_paper_axes {
        AxisOrder::MatchReference(paper.clone())
    } else {
        AxisOrder::AsFitted
    };
    let coder = StarCoder {
        star: star.clone(),
        weighting: Weighting::ParticipationRatio { exponent: config.viseme.weighting_exponent },
        max_digit: config.viseme.max_digit,
        order,
        scale_min_samples: config.viseme.scale_min_samples,
    };
    let coding = coder.code_detailed(&viseme_samples)?;
    let learned = coding.table.clone();

    // Complete the table: learned, else the paper's Table 1 (via the phoneme's Table 1
    // proxy), else PIT.
    let mut table = VisemeTable::new();
    let mut sources = BTreeMap::new();
    for &p in Phoneme::ALL {
        let (q, source) = if let Some(q) = learned.get(p) {
            (q, QuartetSource::Learned)
        } else if let Some(q) = paper.get(p.table1_proxy()) {
            report.fallback_table1.push(p);
            (q, QuartetSource::PaperTable1)
        } else {
            report.fallback_pit.push(p);
            (triseme_core::Quartet::PIT, QuartetSource::Pit)
        };
        table.insert(p, q);
        sources.insert(p, source);
    }
    let speech_fallbacks: Vec<String> = report
        .fallback_table1
        .iter()
        .filter(|p| p.table1_proxy() == **p && **p != Phoneme::PIT)
        .map(|p| p.to_string())
        .collect();
    if !speech_fallbacks.is_empty() {
        progress.note(&format!(
            "no viseme samples of {}: using the paper's Table 1 quartets for them",
            speech_fallbacks.join(", ")
        ));
    }

    // Cluster means in face-coefficient space (the paper's PCA-distance rule).
    let mut cluster_means = BTreeMap::new();
    for (&p, list) in &sample_frames {
        let mut mean = vec![0.0; face_pca.components()];
        for &(ui, f) in list {
            let c = face_coeffs[ui].as_ref().expect("samples come from usable utterances");
            mean.iter_mut().zip(c.row(f)).for_each(|(m, v)| *m += v);
        }
        mean.iter_mut().for_each(|m| *m /= list.len() as f64);
        cluster_means.insert(p, mean);
    }
    lap(&mut report, "viseme model");

    // Per-phoneme mean coefficients over all frames of its occurrences (keyframe baseline).
    let mut phone_sums: BTreeMap<Phoneme, (Vec<f64>, usize)> = BTreeMap::new();
    for (u, c) in corpus.utterances.iter().zip(&face_coeffs) {
        let Some(c) = c else { continue };
        for t in 0..c.rows() {
            if let Some(s) = u.phones.index_at(timing::frame_centre(t, fps)) {
                let entry = phone_sums
                    .entry(u.phones.segments()[s].phoneme)
                    .or_insert_with(|| (vec![0.0; c.cols()], 0));
                entry.0.iter_mut().zip(c.row(t)).for_each(|(a, v)| *a += v);
                entry.1 += 1;
            }
        }
    }
    let phone_means = phone_sums
        .into_iter()
        .map(|(p, (sum, n))| (p, sum.into_iter().map(|v| v / n as f64).collect()))
        .collect();

    // Expression vectors from marked corpus segments: mean of the marked aligned frames minus
    // the mean face.
    let mut expressions = Vec::with_capacity(config.expression.len());
    let neutral: Vec<f32> = mean_face.iter().map(|&v| v as f32).collect();
    for mark in &config.expression {
        let Some(ui) = corpus.utterances.iter().position(|u| u.name == mark.utterance) else {
            return Err(Error::Insufficient(format!(
                "expression {:?}: the corpus has no utterance {:?}",
                mark.name, mark.utterance
            )));
        };
        let frames = &registered[ui].frames;
        let timeline = triseme_animation::Timeline::new(0.0, fps, frames.frames())?;
        let range = timeline.frames_in(mark.start, mark.end);
        if range.is_empty() {
            return Err(Error::Insufficient(format!(
                "expression {:?}: {}–{} s of {} holds no frame",
                mark.name, mark.start, mark.end, mark.utterance
            )));
        }
        let segment = triseme_animation::MarkedSegment { frames, range };
        expressions.push(triseme_animation::Expression::from_segments(
            mark.name.clone(),
            &[segment],
            &neutral,
        )?);
    }

    // The triphone database.
    progress.stage("triphone database", None);
    let tracks: Vec<UtteranceTrack> = corpus
        .utterances
        .iter()
        .zip(&face_coeffs)
        .filter_map(|(u, c)| {
            c.as_ref().map(|c| UtteranceTrack::new(u.name.clone(), fps, u.phones.clone(), c))
        })
        .collect::<Result<_, _>>()?;
    let db = TriphoneDb::new(face_pca.components(), tracks)?;
    report.triphones = db.len();
    lap(&mut report, "triphone database");

    // The mesh topology, when the corpus has one.
    let topology = corpus.root.join(&config.corpus.topology);
    let triangles = if topology.is_file() {
        let mesh = triseme_formats::read_obj(&topology)?;
        if mesh.vertices.len() != points {
            return Err(Error::Insufficient(format!(
                "{}: {} vertices, but the landmarks have {points} points",
                topology.display(),
                mesh.vertices.len()
            )));
        }
        Some(mesh.triangles)
    } else {
        progress
            .note(&format!("{}: no topology file; .glb output and previews need one", topology.display()));
        None
    };

    // Phone durations for synthesis from text.
    let timed: Vec<(triseme_core::Alignment, Option<Vec<triseme_core::WordSegment>>)> =
        corpus.utterances.iter().map(|u| (u.phones.clone(), u.words.clone())).collect();
    let durations = triseme_lexicon::DurationModel::fit(&timed)?;

    let model = Model {
        config_toml: config.to_toml(),
        corpus: corpus.root.display().to_string(),
        utterances: corpus.utterances.iter().map(|u| u.name.clone()).collect(),
        points,
        registrar,
        triangles,
        mean_face,
        face_region,
        face_pca,
        lip_region,
        lip_pca,
        thinning: thinning_summary,
        lle: lle_summary,
        manifold,
        manifold_phonemes,
        viseme_samples,
        star,
        coding,
        learned,
        table,
        sources,
        cluster_means,
        phone_means,
        db,
        expressions,
        durations,
        target: None,
    };
    let model = train_target(model, config, progress, &mut report)?;
    lap(&mut report, "target predictor");
    Ok((model, report))
}

/// Trains the `[target]` predictor of guided synthesis on the model's own recordings.
fn train_target(
    mut model: Model,
    config: &BuildConfig,
    progress: &dyn Progress,
    report: &mut BuildReport,
) -> Result<Model, Error> {
    use crate::config::TargetKind;
    use crate::window::{self, WindowKind};
    let t = &config.target;
    let kinds: Vec<WindowKind> = match t.kind {
        TargetKind::None => return Ok(model),
        TargetKind::Ridge => vec![WindowKind::Ridge { input_frames: t.input_frames }],
        TargetKind::Mlp => (0..t.seeds as u64)
            .map(|seed| WindowKind::Mlp {
                input_frames: t.input_frames,
                config: triseme_window::MlpConfig {
                    hidden: t.hidden,
                    alpha: t.alpha,
                    max_epochs: t.max_epochs,
                    seed,
                    // 3× the default step and patience 2 (issue 17): the validation R² peaks
                    // after 3–5 epochs instead of 5–9 and as high (docs/benchmarks.md).
                    learning_rate: 3e-3,
                    patience: 2,
                    ..triseme_window::MlpConfig::default()
                },
            })
            .collect(),
    };
    progress.stage("target predictor", Some(kinds.len() as u64));
    // The ensemble's members are independent (each has its own seed): they train side by side,
    // each in order on its own data, so the weights do not depend on the thread count.
    let mut trained = kinds
        .par_iter()
        .map(|&kind| {
            let member = window::train(&model, kind);
            progress.advance(1);
            member
        })
        .collect::<Result<Vec<_>, Error>>()?;
    report.target = Some(format!("{:?}", t.kind).to_lowercase());
    model.target = Some(if trained.len() == 1 {
        trained.pop().expect("one")
    } else {
        triseme_window::WindowModel::Ensemble(trained)
    });
    Ok(model)
}

/// Median over frames and stable landmarks of the image-plane (x, y) distance to the
/// landmark's mean aligned position, in pixels.
fn stable_median(registered: &[Registered], stable: &[usize]) -> f64 {
    let mut mean = vec![[0.0f64; 3]; stable.len()];
    let mut n = 0usize;
    for r in registered {
        for t in 0..r.frames.frames() {
            if r.poses[t].is_none() {
                continue;
            }
            n += 1;
            for (m, &i) in mean.iter_mut().zip(stable) {
                let p = r.frames.point(t, i);
                for k in 0..3 {
                    m[k] += f64::from(p[k]);
                }
            }
        }
    }
    if n == 0 {
        return f64::NAN;
    }
    mean.iter_mut().for_each(|m| m.iter_mut().for_each(|v| *v /= n as f64));
    let mut d = Vec::with_capacity(n * stable.len());
    for r in registered {
        for t in 0..r.frames.frames() {
            if r.poses[t].is_none() {
                continue;
            }
            for (m, &i) in mean.iter().zip(stable) {
                let p = r.frames.point(t, i);
                d.push((f64::from(p[0]) - m[0]).hypot(f64::from(p[1]) - m[1]));
            }
        }
    }
    d.sort_by(f64::total_cmp);
    d[d.len() / 2]
}
