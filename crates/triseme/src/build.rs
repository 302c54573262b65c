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
use crate::builder::Stages;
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
    /// Seconds per stage, one after the other (they add up to the build's time).
    pub seconds: Vec<(&'static str, f64)>,
    /// Wall seconds the target predictor trained, beside the stages after the face PCA
    /// (`None` without one).
    pub target_seconds: Option<f64>,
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

/// The state one build threads through its stages: the inputs, the report being filled and the
/// stage clock.
struct Ctx<'a> {
    corpus: &'a Corpus,
    config: &'a BuildConfig,
    stages: &'a Stages<'a>,
    progress: &'a dyn Progress,
    report: BuildReport,
    clock: Instant,
}

impl Ctx<'_> {
    /// Records the time since the previous lap as stage `name`.
    fn lap(&mut self, name: &'static str) {
        self.report.seconds.push((name, self.clock.elapsed().as_secs_f64()));
        self.clock = Instant::now();
    }

    fn fps(&self) -> f64 {
        self.config.corpus.fps
    }
}

/// The registered corpus: every utterance aligned onto the reference.
struct RegisteredCorpus {
    registrar: Registrar,
    registered: Vec<Registered>,
    /// Per utterance: every frame could be filled (the others stay out of the model).
    usable: Vec<bool>,
}

impl RegisteredCorpus {
    /// Every valid frame of every utterance, in order.
    fn valid_frames(&self) -> impl Iterator<Item = &[f32]> {
        self.registered
            .iter()
            .flat_map(|r| (0..r.frames.frames()).map(move |t| r.frames.frame(t)))
            .filter(|f| frame_is_valid(f))
    }

    /// Every frame of the usable utterances, in order.
    fn usable_frames(&self) -> impl Iterator<Item = &[f32]> {
        self.registered
            .iter()
            .zip(&self.usable)
            .filter(|(_, ok)| **ok)
            .flat_map(|(r, _)| (0..r.frames.frames()).map(move |t| r.frames.frame(t)))
    }

    /// Where each usable utterance's frames start in the concatenated sample list of
    /// [`RegisteredCorpus::usable_frames`] (`usize::MAX` for the others).
    fn offsets(&self) -> Vec<usize> {
        let mut offsets = vec![usize::MAX; self.registered.len()];
        let mut next = 0usize;
        for (i, r) in self.registered.iter().enumerate() {
            if self.usable[i] {
                offsets[i] = next;
                next += r.frames.frames();
            }
        }
        offsets
    }
}

/// The face model and every usable utterance's face coefficients.
struct FaceModel {
    mean_face: Vec<f64>,
    region: Vec<usize>,
    pca: Pca,
    /// Per utterance: its `T × k` coefficients, `None` for an unusable one.
    coefficients: Vec<Option<Matrix>>,
}

/// The lip model and the lip vectors of every frame of the usable utterances.
struct LipModel {
    region: Vec<usize>,
    pca: Pca,
    vectors: Matrix,
}

/// The thinned samples and their LLE embedding.
struct Manifold {
    thinning: triseme_lle::Thinning,
    kept_points: Matrix,
    summary: ThinningSummary,
    coordinates: Matrix,
    lle: LleSummary,
}

/// The viseme samples: per phoneme, the coordinates of the first frame of each occurrence and
/// where that frame is (utterance, frame).
struct VisemeSamples {
    manifold_phonemes: Vec<Phoneme>,
    samples: BTreeMap<Phoneme, Matrix>,
    frames: BTreeMap<Phoneme, Vec<(usize, usize)>>,
}

/// The coded viseme model: the star, the coding, the learned and the completed table.
struct VisemeModel {
    star: StarAxes,
    coding: triseme_viseme_model::Coding,
    learned: VisemeTable,
    table: VisemeTable,
    sources: BTreeMap<Phoneme, QuartetSource>,
}

/// Builds a model from `corpus` with the default stages ([`crate::Builder`] swaps them).
pub fn build(
    corpus: &Corpus,
    config: &BuildConfig,
    progress: &dyn Progress,
) -> Result<(Model, BuildReport), Error> {
    build_with(corpus, config, &Stages::default(), progress)
}

/// Builds a model from `corpus` with `stages` swapped in: one function per stage over a small
/// context ([`Ctx`]).
pub(crate) fn build_with(
    corpus: &Corpus,
    config: &BuildConfig,
    stages: &Stages<'_>,
    progress: &dyn Progress,
) -> Result<(Model, BuildReport), Error> {
    config.validate("<config>")?;
    config.validate_regions("<config>", corpus.points)?;
    let report =
        BuildReport { utterances: corpus.utterances.len(), frames: corpus.frames(), ..Default::default() };
    let mut ctx = Ctx { corpus, config, stages, progress, report, clock: Instant::now() };
    let reg = register(&mut ctx)?;
    let face = face_model(&mut ctx, &reg)?;
    let db = triphone_db(&mut ctx, &face)?;
    // The target predictor needs only the triphone database, so it trains beside the stages from
    // the lip PCA on (issue 17): those are mostly serial and leave the second core idle. Its
    // members train each in order on its own data, so the weights do not depend on what runs
    // beside them; the progress of the stage shows once the other stages are done.
    let gate = TargetGate::default();
    let (paper, target) = rayon::join(
        || paper_stages(&mut ctx, &reg, &face),
        || {
            let start = Instant::now();
            train_target(&db, config, progress, &gate).map(|t| t.map(|t| (t, start.elapsed().as_secs_f64())))
        },
    );
    let paper = paper?;
    gate.open(progress, target_members(config));
    let (target, target_seconds) = target?.unzip();
    ctx.report.target_seconds = target_seconds;
    ctx.lap("target predictor (the rest)");
    let PaperStages { lips, manifold, visemes, coded, expressions, triangles, durations } = paper;
    let cluster_means = cluster_means(&visemes, &face);
    let phone_means = phone_means(&ctx, &face);
    ctx.report.target = target.as_ref().map(|_| format!("{:?}", config.target.kind).to_lowercase());

    let model = Model {
        config_toml: config.to_toml(),
        corpus: corpus.root.display().to_string(),
        utterances: corpus.utterances.iter().map(|u| u.name.clone()).collect(),
        points: corpus.points,
        registrar: reg.registrar,
        triangles,
        mean_face: face.mean_face,
        face_region: face.region,
        face_pca: face.pca,
        lip_region: lips.region,
        lip_pca: lips.pca,
        thinning: manifold.summary,
        lle: manifold.lle,
        manifold: manifold.coordinates,
        manifold_phonemes: visemes.manifold_phonemes,
        viseme_samples: visemes.samples,
        star: coded.star,
        coding: coded.coding,
        learned: coded.learned,
        table: coded.table,
        sources: coded.sources,
        cluster_means,
        phone_means,
        db,
        expressions,
        durations,
        target,
    };
    Ok((model, ctx.report))
}

/// What the stages after the face PCA give, besides the target predictor.
struct PaperStages {
    lips: LipModel,
    manifold: Manifold,
    visemes: VisemeSamples,
    coded: VisemeModel,
    expressions: Vec<triseme_animation::Expression>,
    triangles: Option<Vec<[u32; 3]>>,
    durations: triseme_lexicon::DurationModel,
}

/// The stages from the lip PCA on: lip model, thinning and LLE, viseme samples and model,
/// expressions, topology, and the duration model for synthesis from text.
fn paper_stages(ctx: &mut Ctx<'_>, reg: &RegisteredCorpus, face: &FaceModel) -> Result<PaperStages, Error> {
    let lips = lip_model(ctx, reg)?;
    let offsets = reg.offsets();
    let manifold = manifold(ctx, &lips)?;
    ctx.progress.stage("viseme model", None);
    let visemes = viseme_samples(ctx, reg, &offsets, &lips, &manifold);
    let coded = viseme_model(ctx, &manifold, &visemes)?;
    ctx.lap("viseme model");
    let expressions = expressions(ctx, reg, face)?;
    let triangles = topology(ctx)?;
    // Phone durations for synthesis from text.
    let timed: Vec<(triseme_core::Alignment, Option<Vec<triseme_core::WordSegment>>)> =
        ctx.corpus.utterances.iter().map(|u| (u.phones.clone(), u.words.clone())).collect();
    let durations = triseme_lexicon::DurationModel::fit(&timed)?;
    Ok(PaperStages { lips, manifold, visemes, coded, expressions, triangles, durations })
}

/// Registration: the reference from every utterance, then each utterance aligned onto it, with
/// the outliers, filled and unfilled frames reported.
fn register(ctx: &mut Ctx<'_>) -> Result<RegisteredCorpus, Error> {
    let (corpus, config, progress) = (ctx.corpus, ctx.config, ctx.progress);
    progress.stage("registration", Some(corpus.utterances.len() as u64));
    let reg_config = RegistrationConfig {
        stable: resolve_set(&config.regions.stable, corpus.points)?,
        coordinate_scale: config.corpus.coordinate_scale,
        max_gap: config.corpus.max_gap,
        max_edge_gap: config.corpus.max_gap,
        ..RegistrationConfig::default()
    };
    let registrar =
        Registrar::fit_named(reg_config, corpus.utterances.iter().map(|u| (u.name.clone(), &u.landmarks)))?;
    let registered: Vec<Registered> = match &ctx.stages.registration {
        None => corpus
            .utterances
            .par_iter()
            .map(|u| {
                let r = registrar.register_named(&u.name, &u.landmarks);
                progress.advance(1);
                r
            })
            .collect::<Result<_, _>>()?,
        Some((name, custom)) => corpus
            .utterances
            .par_iter()
            .map(|u| {
                let r = custom.register_frames(&u.landmarks).map_err(|message| Error::Stage {
                    stage: "registration",
                    name: name.clone(),
                    message: format!("{}: {message}", u.npy_path.display()),
                });
                progress.advance(1);
                r
            })
            .collect::<Result<_, _>>()?,
    };
    let report = &mut ctx.report;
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
    report.stable_median_px = stable_median(&registered, &registrar.config().stable);
    ctx.lap("registration");
    Ok(RegisteredCorpus { registrar, registered, usable })
}

/// The mean aligned face (outside the PCA region the face stays at it) and the face PCA, fitted
/// on every m-th valid frame; every frame of the usable utterances is projected one at a time
/// (never one dense T × 3n matrix).
fn face_model(ctx: &mut Ctx<'_>, reg: &RegisteredCorpus) -> Result<FaceModel, Error> {
    let (config, points) = (ctx.config, ctx.corpus.points);
    let mut mean_face = vec![0.0f64; 3 * points];
    let mut valid_count = 0usize;
    for f in reg.valid_frames() {
        valid_count += 1;
        mean_face.iter_mut().zip(f).for_each(|(m, &v)| *m += f64::from(v));
    }
    if valid_count < 3 {
        return Err(Error::Insufficient(format!(
            "the corpus has {valid_count} usable frames; a model needs many more"
        )));
    }
    mean_face.iter_mut().for_each(|m| *m /= valid_count as f64);

    ctx.progress.stage("face PCA", None);
    let region = resolve_set(&config.regions.face, points)?;
    let k = config.pca.components;
    let every =
        if config.pca.subsample > 0 { config.pca.subsample } else { (valid_count / (10 * k)).clamp(1, 100) };
    let pca = match &ctx.stages.face_basis {
        None => Pca::fit(&PcaParams { components: k, every }, reg.valid_frames().map(|f| gather(f, &region)))
            .map_err(|error| Error::Pca { stage: "face PCA", error })?,
        Some((name, fitter)) => {
            let rows: Vec<Vec<f64>> = reg.valid_frames().step_by(every).map(|f| gather(f, &region)).collect();
            fitter.fit_stored(&Matrix::from_rows(&rows), k).map_err(|message| Error::Stage {
                stage: "face basis",
                name: name.clone(),
                message,
            })?
        }
    };
    ctx.report.face_subsample = (every, pca.samples());
    ctx.report.face_components = pca.components();
    ctx.report.face_explained = pca.explained_variance_ratio().iter().sum();
    let coefficients: Vec<Option<Matrix>> = reg
        .registered
        .par_iter()
        .zip(&reg.usable)
        .map(|(r, &ok)| {
            if !ok {
                return Ok(None);
            }
            let rows = (0..r.frames.frames()).map(|t| gather(r.frames.frame(t), &region));
            pca.project_all(rows).map(Some)
        })
        .collect::<Result<_, _>>()
        .map_err(|error| Error::Pca { stage: "face PCA", error })?;
    ctx.lap("face PCA");
    Ok(FaceModel { mean_face, region, pca, coefficients })
}

/// The lip PCA (the paper's nine points → 8-D), on every frame of the usable utterances.
fn lip_model(ctx: &mut Ctx<'_>, reg: &RegisteredCorpus) -> Result<LipModel, Error> {
    ctx.progress.stage("lip PCA", None);
    let config = ctx.config;
    let region = resolve_set(&config.regions.lips, ctx.corpus.points)?;
    let k = config.pca.lip_components;
    let pca = match &ctx.stages.lip_basis {
        None => {
            Pca::fit(&PcaParams { components: k, every: 1 }, reg.usable_frames().map(|f| gather(f, &region)))
                .map_err(|error| Error::Pca { stage: "lip PCA", error })?
        }
        Some((name, fitter)) => {
            let rows: Vec<Vec<f64>> = reg.usable_frames().map(|f| gather(f, &region)).collect();
            fitter.fit_stored(&Matrix::from_rows(&rows), k).map_err(|message| Error::Stage {
                stage: "lip basis",
                name: name.clone(),
                message,
            })?
        }
    };
    ctx.report.lip_explained = pca.explained_variance_ratio().iter().sum();
    let vectors = pca
        .project_all(reg.usable_frames().map(|f| gather(f, &region)))
        .map_err(|error| Error::Pca { stage: "lip PCA", error })?;
    ctx.lap("lip PCA");
    Ok(LipModel { region, pca, vectors })
}

/// Thinning at the knee of the decay curve (or a fixed threshold), then LLE on the kept samples.
fn manifold(ctx: &mut Ctx<'_>, lips: &LipModel) -> Result<Manifold, Error> {
    ctx.progress.stage("thinning", None);
    let config = ctx.config;
    let lip_vectors = &lips.vectors;
    let thresholds = triseme_lle::thinning::default_thresholds(lip_vectors, 40)?;
    // One thinner for the curve and the chosen threshold (they share a k-d tree and lists).
    let thinner = triseme_lle::Thinner::new(lip_vectors, &thresholds)?;
    let curve = thinner.decay_curve();
    let (threshold, automatic) = match config.lle.threshold {
        Threshold::Fixed(k) => (k, false),
        Threshold::Auto(_) => match triseme_lle::knee(&curve) {
            Some(knee) => (knee.threshold, true),
            None => (0.0, true),
        },
    };
    let thinning = thinner.thin(threshold)?;
    let kept_points = thinning.kept_points(lip_vectors);
    let summary = ThinningSummary {
        threshold,
        automatic,
        samples: lip_vectors.rows(),
        kept: thinning.kept.len(),
        curve_thresholds: curve.thresholds.clone(),
        curve_kept: curve.kept.clone(),
    };
    ctx.lap("thinning");

    ctx.progress.stage("LLE", None);
    let (coordinates, lle) =
        match &ctx.stages.embedding {
            Some((name, embedding)) => {
                let coordinates = embedding
                    .fit_coordinates(&kept_points)
                    .map_err(|message| Error::Stage { stage: "embedding", name: name.clone(), message })?;
                let summary = LleSummary {
                    eigenvalues: Vec::new(),
                    max_rel_residual: 0.0,
                    solver: format!("custom: {name}"),
                };
                (coordinates, summary)
            }
            None => {
                let lle = LleParams {
                    neighbors: config.lle.neighbors,
                    dim: config.lle.dim,
                    reg: config.lle.reg,
                    ..LleParams::default()
                }
                .validate()?;
                let embedding = lle.fit(&kept_points)?;
                let fit = embedding.report();
                let summary = LleSummary {
                    eigenvalues: fit.eigenvalues.clone(),
                    max_rel_residual: fit.max_rel_residual,
                    solver: format!("{:?}", fit.solver),
                };
                (embedding.coordinates().clone(), summary)
            }
        };
    ctx.lap("LLE");
    Ok(Manifold { thinning, kept_points, summary, coordinates, lle })
}

/// Viseme samples: the first frame of every phone occurrence, at the LLE coordinates of the kept
/// sample it was merged into (the paper adds a removed sample's frame label to the sample that
/// remains), or at its lip vector (`viseme.space = "lips"`).
fn viseme_samples(
    ctx: &Ctx<'_>,
    reg: &RegisteredCorpus,
    offsets: &[usize],
    lips: &LipModel,
    manifold: &Manifold,
) -> VisemeSamples {
    let fps = ctx.fps();
    let thinning = &manifold.thinning;
    let mut manifold_phonemes = vec![Phoneme::SIL; thinning.kept.len()];
    let mut samples: BTreeMap<Phoneme, Vec<Vec<f64>>> = BTreeMap::new();
    let mut sample_frames: BTreeMap<Phoneme, Vec<(usize, usize)>> = BTreeMap::new();
    for (ui, u) in ctx.corpus.utterances.iter().enumerate() {
        if !reg.usable[ui] {
            continue;
        }
        let frames = reg.registered[ui].frames.frames();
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
            let coords = match ctx.config.viseme.space {
                StarSpace::Lle => manifold.coordinates.row(rep).to_vec(),
                StarSpace::Lips => lips.vectors.row(offsets[ui] + f).to_vec(),
            };
            samples.entry(seg.phoneme).or_default().push(coords);
            sample_frames.entry(seg.phoneme).or_default().push((ui, f));
        }
    }
    let samples = samples.iter().map(|(&p, rows)| (p, Matrix::from_rows(rows))).collect();
    VisemeSamples { manifold_phonemes, samples, frames: sample_frames }
}

/// The star axes and quartets (paper §4), the table completed by fallbacks: learned, else the
/// paper's Table 1 (via the phoneme's Table 1 proxy), else PIT.
fn viseme_model(
    ctx: &mut Ctx<'_>,
    manifold: &Manifold,
    visemes: &VisemeSamples,
) -> Result<VisemeModel, Error> {
    let config = ctx.config;
    let star_points = match config.viseme.space {
        StarSpace::Lle => &manifold.coordinates,
        StarSpace::Lips => &manifold.kept_points,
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
    let coding = coder.code_detailed(&visemes.samples)?;
    let learned = match &ctx.stages.coder {
        Some((name, custom)) => custom.code_table(&visemes.samples).map_err(|message| Error::Stage {
            stage: "viseme coder",
            name: name.clone(),
            message,
        })?,
        None => coding.table.clone(),
    };
    let (table, sources) = complete_table(ctx, &learned, &paper);
    Ok(VisemeModel { star, coding, learned, table, sources })
}

/// Completes `learned` for every phoneme: learned, else the paper's Table 1 (via the phoneme's
/// Table 1 proxy), else PIT; the fallbacks go into the report.
fn complete_table(
    ctx: &mut Ctx<'_>,
    learned: &VisemeTable,
    paper: &VisemeTable,
) -> (VisemeTable, BTreeMap<Phoneme, QuartetSource>) {
    let report = &mut ctx.report;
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
        ctx.progress.note(&format!(
            "no viseme samples of {}: using the paper's Table 1 quartets for them",
            speech_fallbacks.join(", ")
        ));
    }
    (table, sources)
}

/// Cluster means in face-coefficient space (the paper's PCA-distance rule).
fn cluster_means(visemes: &VisemeSamples, face: &FaceModel) -> BTreeMap<Phoneme, Vec<f64>> {
    let mut cluster_means = BTreeMap::new();
    for (&p, list) in &visemes.frames {
        let mut mean = vec![0.0; face.pca.components()];
        for &(ui, f) in list {
            // Samples come from usable utterances only, which all have coefficients.
            if let Some(c) = face.coefficients[ui].as_ref() {
                mean.iter_mut().zip(c.row(f)).for_each(|(m, v)| *m += v);
            }
        }
        mean.iter_mut().for_each(|m| *m /= list.len() as f64);
        cluster_means.insert(p, mean);
    }
    cluster_means
}

/// Per-phoneme mean coefficients over all frames of its occurrences (keyframe baseline).
fn phone_means(ctx: &Ctx<'_>, face: &FaceModel) -> BTreeMap<Phoneme, Vec<f64>> {
    let fps = ctx.fps();
    let mut phone_sums: BTreeMap<Phoneme, (Vec<f64>, usize)> = BTreeMap::new();
    for (u, c) in ctx.corpus.utterances.iter().zip(&face.coefficients) {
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
    phone_sums.into_iter().map(|(p, (sum, n))| (p, sum.into_iter().map(|v| v / n as f64).collect())).collect()
}

/// Expression vectors from marked corpus segments: mean of the marked aligned frames minus the
/// mean face.
fn expressions(
    ctx: &Ctx<'_>,
    reg: &RegisteredCorpus,
    face: &FaceModel,
) -> Result<Vec<triseme_animation::Expression>, Error> {
    let (corpus, config) = (ctx.corpus, ctx.config);
    let mut expressions = Vec::with_capacity(config.expression.len());
    let neutral: Vec<f32> = face.mean_face.iter().map(|&v| v as f32).collect();
    for mark in &config.expression {
        let Some(ui) = corpus.utterances.iter().position(|u| u.name == mark.utterance) else {
            return Err(Error::Insufficient(format!(
                "expression {:?}: the corpus has no utterance {:?}",
                mark.name, mark.utterance
            )));
        };
        let frames = &reg.registered[ui].frames;
        let timeline = triseme_animation::Timeline::new(0.0, ctx.fps(), frames.frames())?;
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
    Ok(expressions)
}

/// The triphone database over the usable utterances' face coefficients.
fn triphone_db(ctx: &mut Ctx<'_>, face: &FaceModel) -> Result<TriphoneDb, Error> {
    ctx.progress.stage("triphone database", None);
    let fps = ctx.fps();
    let tracks: Vec<UtteranceTrack> = ctx
        .corpus
        .utterances
        .iter()
        .zip(&face.coefficients)
        .filter_map(|(u, c)| {
            c.as_ref().map(|c| UtteranceTrack::new(u.name.clone(), fps, u.phones.clone(), c))
        })
        .collect::<Result<_, _>>()?;
    let db = TriphoneDb::new(face.pca.components(), tracks)?;
    ctx.report.triphones = db.len();
    ctx.lap("triphone database");
    Ok(db)
}

/// The mesh topology, when the corpus has one.
fn topology(ctx: &Ctx<'_>) -> Result<Option<Vec<[u32; 3]>>, Error> {
    let points = ctx.corpus.points;
    let topology = ctx.corpus.root.join(&ctx.config.corpus.topology);
    if topology.is_file() {
        let mesh = triseme_formats::read_obj(&topology)?;
        if mesh.vertices.len() != points {
            return Err(Error::Insufficient(format!(
                "{}: {} vertices, but the landmarks have {points} points",
                topology.display(),
                mesh.vertices.len()
            )));
        }
        Ok(Some(mesh.triangles))
    } else {
        ctx.progress
            .note(&format!("{}: no topology file; .glb output and previews need one", topology.display()));
        Ok(None)
    }
}

/// The members of the `[target]` predictor the build trains.
fn target_kinds(config: &BuildConfig) -> Vec<crate::window::WindowKind> {
    use crate::config::TargetKind;
    use crate::window::WindowKind;
    let t = &config.target;
    match t.kind {
        TargetKind::None => Vec::new(),
        TargetKind::Ridge => vec![WindowKind::Ridge { input_frames: t.input_frames }],
        TargetKind::Mlp => std::iter::once(t.input_frames)
            .chain(t.extra_input_frames.iter().copied())
            .flat_map(|input_frames| (0..t.seeds as u64).map(move |seed| (input_frames, seed)))
            .map(|(input_frames, seed)| WindowKind::Mlp {
                input_frames,
                config: triseme_window::MlpConfig {
                    hidden: t.hidden,
                    alpha: t.alpha,
                    max_epochs: t.max_epochs,
                    seed,
                    learning_rate: t.learning_rate,
                    patience: t.patience,
                    batch: t.batch,
                    decay: t.decay,
                    ..triseme_window::MlpConfig::default()
                },
            })
            .collect(),
    }
}

fn target_members(config: &BuildConfig) -> u64 {
    target_kinds(config).len() as u64
}

/// Holds back the target predictor's progress while other stages show theirs: members that
/// finish before [`TargetGate::open`] are counted, and shown when it opens.
#[derive(Default)]
struct TargetGate {
    state: std::sync::Mutex<(bool, u64)>,
}

impl TargetGate {
    fn done(&self, progress: &dyn Progress) {
        let mut s = self.state.lock().unwrap_or_else(std::sync::PoisonError::into_inner);
        if s.0 {
            progress.advance(1);
        } else {
            s.1 += 1;
        }
    }

    fn open(&self, progress: &dyn Progress, members: u64) {
        let mut s = self.state.lock().unwrap_or_else(std::sync::PoisonError::into_inner);
        if members > 0 {
            progress.stage("target predictor", Some(members));
            progress.advance(s.1);
        }
        *s = (true, 0);
    }
}

/// Trains the `[target]` predictor of guided synthesis on the triphone database's recordings
/// (`None` for `kind = "none"`).
fn train_target(
    db: &TriphoneDb,
    config: &BuildConfig,
    progress: &dyn Progress,
    gate: &TargetGate,
) -> Result<Option<triseme_window::WindowModel>, Error> {
    let kinds = target_kinds(config);
    if kinds.is_empty() {
        return Ok(None);
    }
    // The ensemble's members are independent (each has its own seed): they train side by side,
    // each in order on its own data, so the weights do not depend on the thread count.
    let mut trained = kinds
        .par_iter()
        .map(|&kind| {
            let member = crate::window::train_on(db, kind);
            gate.done(progress);
            member
        })
        .collect::<Result<Vec<_>, Error>>()?;
    Ok(Some(if trained.len() == 1 {
        trained.pop().expect("one")
    } else {
        triseme_window::WindowModel::Ensemble(trained)
    }))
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
