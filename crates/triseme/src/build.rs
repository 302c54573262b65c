//! Building a model from a corpus: the paper's setup phase (§2–§5), composed from the stage
//! crates.
//!
//! registration → face PCA (every m-th frame, all frames projected) → lip PCA (9 points →
//! 8-D) → thinning (knee of the decay curve) → LLE (6 neighbours → 6-D) → viseme samples
//! (first frame of each phone, at its kept representative's LLE coordinates) → star axes and
//! quartets → table completed by fallbacks → cluster means → triphone database.

use std::borrow::Cow;
use std::collections::BTreeMap;
use std::time::Instant;

use rayon::prelude::*;
use triseme_core::{Embedded, Embedding, LandmarkSeq, Matrix, Phoneme, Registered, VisemeTable};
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
use crate::source::CorpusSource;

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

fn frame_is_valid(frame: &[f32]) -> bool {
    frame.iter().all(|v| v.is_finite())
}

/// The state one build threads through its stages: the inputs, the report being filled and the
/// stage clock.
struct Ctx<'a> {
    corpus: &'a dyn CorpusSource,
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

/// What the build keeps of the registered corpus: per-utterance counts and flags, the sums and
/// samples the later stages need, never every registered frame (see [`register`]).
struct RegisteredCorpus {
    registrar: Registrar,
    /// Per utterance: its frame count.
    frames: Vec<usize>,
    /// Per utterance: every frame could be filled (the others stay out of the model).
    usable: Vec<bool>,
    /// Per utterance and frame: every coordinate of the registered frame is finite.
    valid: Vec<Vec<bool>>,
    /// Valid frames in the corpus.
    valid_count: usize,
    /// Sum over the valid frames of the registered frame (f64, in corpus order).
    face_sum: Vec<f64>,
    /// The face region's rows (f32, as registered) of every frame of every utterance with a
    /// valid or usable frame, when they fit [`Stages::face_rows_budget`]; else `None` and the
    /// face PCA registers the corpus again (two more passes).
    face_rows: Option<Vec<Option<Vec<f32>>>>,
    face_region: Vec<usize>,
    /// The lip region's rows (f32) of every frame of the usable utterances, in order.
    lip_rows: Vec<f32>,
    lip_region: Vec<usize>,
    /// The registered frames of the utterances `[[expression]]` marks.
    marked: BTreeMap<usize, LandmarkSeq>,
    /// Without kept face rows: the face region of every `speculative_every`-th valid frame
    /// (f64), which are the face PCA's samples when its subsampling step turns out to be that
    /// (`pca.subsample`, else the step's cap of 100, which every corpus of at least
    /// 1000 × `pca.components` valid frames has), saving a pass.
    speculative: Vec<Vec<f64>>,
    speculative_every: usize,
}

impl RegisteredCorpus {
    /// Where each usable utterance's frames start in the concatenated sample list of the usable
    /// utterances' frames (`usize::MAX` for the others).
    fn offsets(&self) -> Vec<usize> {
        let mut offsets = vec![usize::MAX; self.frames.len()];
        let mut next = 0usize;
        for (i, &n) in self.frames.iter().enumerate() {
            if self.usable[i] {
                offsets[i] = next;
                next += n;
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

/// Builds a model from any [`CorpusSource`] with the default stages: the same build as
/// [`build()`], for corpora that are read utterance by utterance (e.g. generated ones too large
/// to hold). A [`Corpus`] gives the same model through either function.
pub fn build_source(
    source: &dyn CorpusSource,
    config: &BuildConfig,
    progress: &dyn Progress,
) -> Result<(Model, BuildReport), Error> {
    build_with(source, config, &Stages::default(), progress)
}

/// Builds a model from `corpus` with `stages` swapped in: one function per stage over a small
/// context ([`Ctx`]).
pub(crate) fn build_with(
    corpus: &dyn CorpusSource,
    config: &BuildConfig,
    stages: &Stages<'_>,
    progress: &dyn Progress,
) -> Result<(Model, BuildReport), Error> {
    config.validate("<config>")?;
    config.validate_regions("<config>", corpus.points())?;
    let report =
        BuildReport { utterances: corpus.len(), frames: corpus.total_frames(), ..Default::default() };
    let mut ctx = Ctx { corpus, config, stages, progress, report, clock: Instant::now() };
    let mut reg = register(&mut ctx)?;
    let mut face = face_model(&mut ctx, &mut reg)?;
    let db = triphone_db(&mut ctx, &face)?;
    // The target predictor needs only the triphone database, so it trains beside the stages from
    // the lip PCA on (issue 17): those are mostly serial and leave the second core idle. Its
    // members train each in order on their own data, so the weights do not depend on what runs
    // beside them; the progress of the stage shows once the other stages are done.
    let gate = TargetGate::default();
    let kinds = target_kinds(config);
    let (paper, target) = rayon::join(
        || paper_stages(&mut ctx, &mut reg, &face),
        || {
            let start = Instant::now();
            train_target(&db, &kinds, config.target.max_frames, progress, &gate)
                .map(|t| t.map(|t| (t, start.elapsed().as_secs_f64())))
        },
    );
    let paper = paper?;
    gate.open(progress, kinds.len() as u64);
    let (target, target_seconds) = target?.unzip();
    ctx.report.target_seconds = target_seconds;
    ctx.report.target = target.as_ref().map(|_| format!("{:?}", config.target.kind).to_lowercase());
    ctx.lap("target predictor (the rest)");
    let PaperStages { lips, manifold, visemes, coded, expressions, triangles, durations } = paper;
    let cluster_means = cluster_means(&visemes, &face);
    let phone_means = phone_means(&ctx, &face);
    // The database holds its own copy of the coefficients.
    face.coefficients = Vec::new();

    let model = Model {
        config_toml: config.to_toml(),
        corpus: corpus.root().display().to_string(),
        utterances: (0..corpus.len()).map(|i| corpus.name(i).to_owned()).collect(),
        points: corpus.points(),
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
fn paper_stages(
    ctx: &mut Ctx<'_>,
    reg: &mut RegisteredCorpus,
    face: &FaceModel,
) -> Result<PaperStages, Error> {
    let corpus = ctx.corpus;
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
        (0..corpus.len()).map(|i| (corpus.phones(i).clone(), corpus.words(i).map(<[_]>::to_vec))).collect();
    let durations = triseme_lexicon::DurationModel::fit(&timed)?;
    Ok(PaperStages { lips, manifold, visemes, coded, expressions, triangles, durations })
}

/// Frames per chunk of a pass over the source: a pass loads and registers this many frames'
/// utterances side by side (rayon), folds them into the build's sums in corpus order, and drops
/// them before the next chunk (~11 KB per frame of 468 landmarks while a chunk is held).
const CHUNK_FRAMES: usize = 16_384;

/// [`Stages::face_rows_budget`] by default: the face region's registered rows are kept after
/// the registration pass when they take at most this many bytes (GRID's 500 utterances:
/// 95 MB); above it the face PCA reads the source twice more instead.
pub(crate) const FACE_ROWS_BUDGET: usize = 1 << 30;

/// The utterances of `source` in chunks of about [`CHUNK_FRAMES`] frames (at least one
/// utterance each), in order.
fn chunks(source: &dyn CorpusSource) -> Vec<std::ops::Range<usize>> {
    let mut out = Vec::new();
    let (mut start, mut frames) = (0, 0);
    for i in 0..source.len() {
        frames += source.frames(i);
        if frames >= CHUNK_FRAMES {
            out.push(start..i + 1);
            (start, frames) = (i + 1, 0);
        }
    }
    if start < source.len() {
        out.push(start..source.len());
    }
    out
}

/// Utterance `i` of the source, checked against what the source declared.
fn load(source: &dyn CorpusSource, i: usize) -> Result<Cow<'_, LandmarkSeq>, Error> {
    let seq = source.load(i)?;
    if seq.frames() != source.frames(i) || seq.points() != source.points() {
        return Err(Error::Insufficient(format!(
            "{}: {} frames of {} landmarks, but the corpus declared {} of {}",
            source.path(i).display(),
            seq.frames(),
            seq.points(),
            source.frames(i),
            source.points()
        )));
    }
    Ok(seq)
}

/// One pass over the corpus: every utterance loaded and registered (by `registrar`, or the
/// swapped registration stage), `map` applied to it — chunk by chunk, the utterances of a
/// chunk side by side — and `fold` applied to the results in corpus order. The results do not
/// depend on the thread count. The first failing utterance's error ends the pass.
fn pass<T: Send>(
    ctx: &Ctx<'_>,
    registrar: &Registrar,
    map: impl Fn(usize, Registered) -> Result<T, Error> + Sync,
    mut fold: impl FnMut(usize, T) -> Result<(), Error>,
) -> Result<(), Error> {
    let (source, progress) = (ctx.corpus, ctx.progress);
    for chunk in chunks(source) {
        let results: Vec<Result<T, Error>> = chunk
            .clone()
            .into_par_iter()
            .map(|i| {
                let seq = load(source, i)?;
                let r = match &ctx.stages.registration {
                    None => registrar.register_named(source.name(i), &seq)?,
                    Some((name, custom)) => custom.register_frames(&seq).map_err(|message| Error::Stage {
                        stage: "registration",
                        name: name.clone(),
                        message: format!("{}: {message}", source.path(i).display()),
                    })?,
                };
                drop(seq);
                let t = map(i, r);
                progress.advance(1);
                t
            })
            .collect();
        for (i, r) in chunk.zip(results) {
            fold(i, r?)?;
        }
    }
    Ok(())
}

/// Gathers `region`'s coordinates of every frame of `r` (f32, as registered).
fn gather_rows(r: &Registered, region: &[usize]) -> Vec<f32> {
    let mut v = Vec::with_capacity(r.frames.frames() * 3 * region.len());
    for t in 0..r.frames.frames() {
        let frame = r.frames.frame(t);
        for &i in region {
            v.extend_from_slice(&frame[3 * i..3 * i + 3]);
        }
    }
    v
}

fn widen(row: &[f32]) -> Vec<f64> {
    row.iter().map(|&x| f64::from(x)).collect()
}

/// What the registration pass keeps of one utterance.
struct Kept {
    registered: Registered,
    valid: Vec<bool>,
    face_rows: Option<Vec<f32>>,
    lip_rows: Option<Vec<f32>>,
    /// The stable landmarks' (x, y) of every frame with a pose.
    stable_xy: Vec<f32>,
}

/// Registration: the reference from every utterance (one pass over the source), then each
/// utterance aligned onto it (a second pass) and reduced to what the later stages need — the
/// sums of the mean face and of the stable landmarks, the lip rows, the face rows (when they
/// fit the budget), the marked utterances' frames — with the outliers, filled and unfilled
/// frames reported.
fn register(ctx: &mut Ctx<'_>) -> Result<RegisteredCorpus, Error> {
    let (corpus, config, progress) = (ctx.corpus, ctx.config, ctx.progress);
    let points = corpus.points();
    progress.stage("registration", Some(corpus.len() as u64));
    let reg_config = RegistrationConfig {
        stable: resolve_set(&config.regions.stable, points)?,
        coordinate_scale: config.corpus.coordinate_scale,
        max_gap: config.corpus.max_gap,
        max_edge_gap: config.corpus.max_gap,
        ..RegistrationConfig::default()
    };
    // The reference: one sequential pass that keeps only the stable landmarks; the loads of a
    // chunk run side by side.
    let failed: std::cell::RefCell<Option<Error>> = std::cell::RefCell::new(None);
    let loads = chunks(corpus)
        .into_iter()
        .flat_map(|chunk| {
            let loaded: Vec<Result<Cow<'_, LandmarkSeq>, Error>> =
                chunk.clone().into_par_iter().map(|i| load(corpus, i)).collect();
            chunk.zip(loaded)
        })
        .map_while(|(i, r)| match r {
            Ok(seq) => Some((corpus.name(i), seq)),
            Err(e) => {
                *failed.borrow_mut() = Some(e);
                None
            }
        });
    let fitted = Registrar::fit_named(reg_config, loads);
    if let Some(e) = failed.into_inner() {
        return Err(e);
    }
    let registrar = fitted?;

    let face_region = resolve_set(&config.regions.face, points)?;
    let lip_region = resolve_set(&config.regions.lips, points)?;
    let budget = ctx.stages.face_rows_budget.unwrap_or(FACE_ROWS_BUDGET);
    let keep_face_rows = corpus.total_frames().saturating_mul(12 * face_region.len()) <= budget;
    let stable = registrar.config().stable.clone();
    let marked: Vec<usize> = config
        .expression
        .iter()
        .filter_map(|mark| (0..corpus.len()).find(|&i| corpus.name(i) == mark.utterance))
        .collect();

    let n = corpus.len();
    let mut reg = RegisteredCorpus {
        registrar,
        frames: Vec::with_capacity(n),
        usable: Vec::with_capacity(n),
        valid: Vec::with_capacity(n),
        valid_count: 0,
        face_sum: vec![0.0f64; 3 * points],
        face_rows: keep_face_rows.then(|| Vec::with_capacity(n)),
        face_region,
        lip_rows: Vec::new(),
        lip_region,
        marked: BTreeMap::new(),
        speculative: Vec::new(),
        speculative_every: if config.pca.subsample > 0 { config.pca.subsample } else { 100 },
    };
    let (mut filled, mut unfilled) = (0usize, 0usize);
    let mut outliers: Vec<(usize, Vec<usize>)> = Vec::new();
    let mut stable_sum = vec![[0.0f64; 3]; stable.len()];
    let mut stable_xy: Vec<f32> = Vec::new();
    let registrar = reg.registrar.clone();
    let (face_region, lip_region) = (reg.face_region.clone(), reg.lip_region.clone());
    pass(
        ctx,
        &registrar,
        |_, r| {
            let valid: Vec<bool> =
                (0..r.frames.frames()).map(|t| frame_is_valid(r.frames.frame(t))).collect();
            let usable = r.unfilled.is_empty();
            let face_rows =
                (keep_face_rows && (usable || valid.contains(&true))).then(|| gather_rows(&r, &face_region));
            let lip_rows = usable.then(|| gather_rows(&r, &lip_region));
            let mut xy = Vec::new();
            for t in (0..r.frames.frames()).filter(|&t| r.poses[t].is_some()) {
                for &i in &stable {
                    let p = r.frames.point(t, i);
                    xy.extend_from_slice(&p[..2]);
                }
            }
            Ok(Kept { registered: r, valid, face_rows, lip_rows, stable_xy: xy })
        },
        |i, kept| {
            let r = &kept.registered;
            // The sums in corpus order, frame by frame, as one loop over the corpus would.
            for t in 0..r.frames.frames() {
                if kept.valid[t] {
                    if !keep_face_rows && reg.valid_count.is_multiple_of(reg.speculative_every) {
                        let frame = r.frames.frame(t);
                        reg.speculative.push(
                            face_region
                                .iter()
                                .flat_map(|&i| &frame[3 * i..3 * i + 3])
                                .map(|&x| f64::from(x))
                                .collect(),
                        );
                    }
                    reg.valid_count += 1;
                    reg.face_sum.iter_mut().zip(r.frames.frame(t)).for_each(|(m, &v)| *m += f64::from(v));
                }
                if r.poses[t].is_some() {
                    for (m, &j) in stable_sum.iter_mut().zip(&stable) {
                        let p = r.frames.point(t, j);
                        for k in 0..3 {
                            m[k] += f64::from(p[k]);
                        }
                    }
                }
            }
            stable_xy.extend_from_slice(&kept.stable_xy);
            filled += r.filled.len();
            unfilled += r.unfilled.len();
            if !r.outliers.is_empty() {
                outliers.push((i, r.outliers.clone()));
            }
            reg.frames.push(r.frames.frames());
            reg.usable.push(r.unfilled.is_empty());
            if let Some(rows) = &mut reg.face_rows {
                rows.push(kept.face_rows);
            }
            if let Some(rows) = kept.lip_rows {
                reg.lip_rows.extend_from_slice(&rows);
            }
            if marked.contains(&i) {
                reg.marked.insert(i, kept.registered.frames);
            }
            reg.valid.push(kept.valid);
            Ok(())
        },
    )?;
    let report = &mut ctx.report;
    report.filled_frames = filled;
    report.unfilled_frames = unfilled;
    for (i, frames) in outliers {
        progress.note(&format!(
            "{}: {} implausible frame(s) dropped as missing (a landmark far outside the face, or a head pose that does not fit): frames {}",
            corpus.path(i).display(),
            frames.len(),
            list_frames(&frames)
        ));
        report.outlier_frames.push((corpus.name(i).to_owned(), frames));
    }
    for (i, ok) in reg.usable.iter().enumerate() {
        if !ok {
            report.skipped_utterances.push(corpus.name(i).to_owned());
            progress
                .note(&format!("{}: frames that could not be filled; left out of the model", corpus.name(i)));
        }
    }
    report.stable_median_px = stable_median(stable_sum, &stable_xy);
    ctx.lap("registration");
    Ok(reg)
}

/// The mean aligned face (outside the PCA region the face stays at it) and the face PCA, fitted
/// on every m-th valid frame; every frame of the usable utterances is projected, one utterance
/// at a time (never one dense T × 3n matrix). The face rows come from the registration pass
/// when it kept them, else from two more passes over the source (one for the fit's samples, one
/// for the projection).
fn face_model(ctx: &mut Ctx<'_>, reg: &mut RegisteredCorpus) -> Result<FaceModel, Error> {
    let config = ctx.config;
    let valid_count = reg.valid_count;
    if valid_count < 3 {
        return Err(Error::Insufficient(format!(
            "the corpus has {valid_count} usable frames; a model needs many more"
        )));
    }
    let mean_face: Vec<f64> = reg.face_sum.iter().map(|m| m / valid_count as f64).collect();

    let region = reg.face_region.clone();
    let dim = 3 * region.len();
    let k = config.pca.components;
    let every =
        if config.pca.subsample > 0 { config.pca.subsample } else { (valid_count / (10 * k)).clamp(1, 100) };
    // The fit's samples: the valid frames whose index among all valid frames is a multiple of
    // `every`.
    let mut first_valid = Vec::with_capacity(reg.valid.len());
    let mut next = 0usize;
    for v in &reg.valid {
        first_valid.push(next);
        next += v.iter().filter(|&&x| x).count();
    }
    let sample_rows = |ui: usize, rows: &[f32]| -> Vec<Vec<f64>> {
        let mut out = Vec::new();
        let mut index = first_valid[ui];
        for (t, &ok) in reg.valid[ui].iter().enumerate() {
            if ok {
                if index.is_multiple_of(every) {
                    out.push(widen(&rows[t * dim..(t + 1) * dim]));
                }
                index += 1;
            }
        }
        out
    };
    let mut sampled: Vec<Vec<f64>> = Vec::with_capacity(valid_count.div_ceil(every));
    match &reg.face_rows {
        Some(kept) => {
            ctx.progress.stage("face PCA", None);
            for (ui, rows) in kept.iter().enumerate() {
                if let Some(rows) = rows {
                    sampled.extend(sample_rows(ui, rows));
                }
            }
        }
        None if every == reg.speculative_every => {
            ctx.progress.stage("face PCA", None);
            sampled = std::mem::take(&mut reg.speculative);
        }
        None => {
            ctx.progress.stage("face PCA (samples: reading the corpus again)", Some(reg.frames.len() as u64));
            pass(
                ctx,
                &reg.registrar,
                |ui, r| {
                    let wanted = (0..reg.frames[ui])
                        .any(|t| reg.valid[ui][t])
                        .then(|| sample_rows(ui, &gather_rows(&r, &region)));
                    Ok(wanted.unwrap_or_default())
                },
                |_, rows| {
                    sampled.extend(rows);
                    Ok(())
                },
            )?;
        }
    }
    let pca = match &ctx.stages.face_basis {
        None => {
            // The same rows `Pca::fit` would take from every valid frame: the samples in place,
            // and rows of the right length (which it only measures) in between.
            let filler = vec![0.0f64; dim];
            let rows = (0..valid_count).map(|i| {
                if i.is_multiple_of(every) { sampled[i / every].as_slice() } else { filler.as_slice() }
            });
            Pca::fit(&PcaParams { components: k, every }, rows)
                .map_err(|error| Error::Pca { stage: "face PCA", error })?
        }
        Some((name, fitter)) => fitter
            .fit_stored(&Matrix::from_rows(&sampled), k)
            .map_err(|message| Error::Stage { stage: "face basis", name: name.clone(), message })?,
    };
    drop(sampled);
    ctx.report.face_subsample = (every, pca.samples());
    ctx.report.face_components = pca.components();
    ctx.report.face_explained = pca.explained_variance_ratio().iter().sum();
    let project = |rows: &[f32]| pca.project_all(rows.chunks_exact(dim).map(widen));
    let coefficients: Vec<Option<Matrix>> = match &reg.face_rows {
        Some(kept) => kept
            .par_iter()
            .zip(&reg.usable)
            .map(|(rows, &ok)| match rows {
                Some(rows) if ok => project(rows).map(Some),
                _ => Ok(None),
            })
            .collect::<Result<_, _>>()
            .map_err(|error| Error::Pca { stage: "face PCA", error })?,
        None => {
            ctx.progress
                .stage("face PCA (projection: reading the corpus again)", Some(reg.frames.len() as u64));
            let mut out = Vec::with_capacity(reg.frames.len());
            pass(
                ctx,
                &reg.registrar,
                |ui, r| {
                    if !reg.usable[ui] {
                        return Ok(None);
                    }
                    project(&gather_rows(&r, &region))
                        .map(Some)
                        .map_err(|error| Error::Pca { stage: "face PCA", error })
                },
                |_, c| {
                    out.push(c);
                    Ok(())
                },
            )?;
            out
        }
    };
    ctx.lap("face PCA");
    Ok(FaceModel { mean_face, region, pca, coefficients })
}

/// The lip PCA (the paper's nine points → 8-D), on every frame of the usable utterances (their
/// lip rows, kept by the registration pass and released here).
fn lip_model(ctx: &mut Ctx<'_>, reg: &mut RegisteredCorpus) -> Result<LipModel, Error> {
    ctx.progress.stage("lip PCA", None);
    let config = ctx.config;
    let region = reg.lip_region.clone();
    let dim = 3 * region.len();
    let lip_rows = std::mem::take(&mut reg.lip_rows);
    let rows = || lip_rows.chunks_exact(dim).map(widen);
    let k = config.pca.lip_components;
    let pca = match &ctx.stages.lip_basis {
        None => Pca::fit(&PcaParams { components: k, every: 1 }, rows())
            .map_err(|error| Error::Pca { stage: "lip PCA", error })?,
        Some((name, fitter)) => {
            let rows: Vec<Vec<f64>> = rows().collect();
            fitter.fit_stored(&Matrix::from_rows(&rows), k).map_err(|message| Error::Stage {
                stage: "lip basis",
                name: name.clone(),
                message,
            })?
        }
    };
    ctx.report.lip_explained = pca.explained_variance_ratio().iter().sum();
    let vectors = pca.project_all(rows()).map_err(|error| Error::Pca { stage: "lip PCA", error })?;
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
    for (ui, (&usable, &frames)) in reg.usable.iter().zip(&reg.frames).enumerate() {
        if !usable {
            continue;
        }
        let phones = ctx.corpus.phones(ui);
        // The kept samples are in sample order: this utterance's are one run of them.
        let from = thinning.kept.partition_point(|&g| g < offsets[ui]);
        let to = thinning.kept.partition_point(|&g| g < offsets[ui] + frames);
        for (j, &g) in thinning.kept.iter().enumerate().take(to).skip(from) {
            let t = timing::frame_centre(g - offsets[ui], fps);
            if let Some(s) = phones.index_at(t) {
                manifold_phonemes[j] = phones.segments()[s].phoneme;
            }
        }
        for seg in phones.segments() {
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
    for (ui, c) in face.coefficients.iter().enumerate() {
        let Some(c) = c else { continue };
        let phones = ctx.corpus.phones(ui);
        for t in 0..c.rows() {
            if let Some(s) = phones.index_at(timing::frame_centre(t, fps)) {
                let entry = phone_sums
                    .entry(phones.segments()[s].phoneme)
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
        let Some(ui) = (0..corpus.len()).find(|&i| corpus.name(i) == mark.utterance) else {
            return Err(Error::Insufficient(format!(
                "expression {:?}: the corpus has no utterance {:?}",
                mark.name, mark.utterance
            )));
        };
        let frames = &reg.marked[&ui];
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
    let corpus = ctx.corpus;
    let tracks: Vec<UtteranceTrack> = face
        .coefficients
        .iter()
        .enumerate()
        .filter_map(|(ui, c)| {
            c.as_ref()
                .map(|c| UtteranceTrack::new(corpus.name(ui).to_owned(), fps, corpus.phones(ui).clone(), c))
        })
        .collect::<Result<_, _>>()?;
    let db = TriphoneDb::new(face.pca.components(), tracks)?;
    ctx.report.triphones = db.len();
    ctx.lap("triphone database");
    Ok(db)
}

/// The mesh topology, when the corpus has one.
fn topology(ctx: &Ctx<'_>) -> Result<Option<Vec<[u32; 3]>>, Error> {
    let points = ctx.corpus.points();
    let topology = ctx.corpus.root().join(&ctx.config.corpus.topology);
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

/// Trains the `[target]` predictor's members ([`target_kinds`]) on the triphone database's
/// recordings (`None` when there are none: `kind = "none"`).
fn train_target(
    db: &TriphoneDb,
    kinds: &[crate::window::WindowKind],
    max_frames: usize,
    progress: &dyn Progress,
    gate: &TargetGate,
) -> Result<Option<triseme_window::WindowModel>, Error> {
    if kinds.is_empty() {
        return Ok(None);
    }
    // The ensemble's members are independent (each has its own seed): they train side by side,
    // each in order on its own data, so the weights do not depend on the thread count.
    let mut trained = kinds
        .par_iter()
        .map(|&kind| {
            let member = crate::window::train_on(db, kind, max_frames);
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
/// landmark's mean aligned position, in pixels: from the per-landmark sums over the frames
/// with a pose, and those frames' stable (x, y) in order (`stable_xy`, landmark by landmark).
fn stable_median(sums: Vec<[f64; 3]>, stable_xy: &[f32]) -> f64 {
    let m = sums.len();
    let n = if m == 0 { 0 } else { stable_xy.len() / (2 * m) };
    if n == 0 {
        return f64::NAN;
    }
    let mean: Vec<[f64; 3]> = sums.into_iter().map(|s| s.map(|v| v / n as f64)).collect();
    let mut d: Vec<f64> = stable_xy
        .chunks_exact(2)
        .zip(mean.iter().cycle())
        .map(|(p, m)| (f64::from(p[0]) - m[0]).hypot(f64::from(p[1]) - m[1]))
        .collect();
    // The middle element of the sorted distances, without sorting them all.
    let middle = d.len() / 2;
    *d.select_nth_unstable_by(middle, f64::total_cmp).1
}
