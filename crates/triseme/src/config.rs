//! The build configuration: a small TOML file (`triseme.toml` in the corpus directory, or
//! `--config FILE`). Every key is optional; the defaults suit MediaPipe FaceMesh landmarks
//! at 25 fps (the GRID corpus). Unknown keys are errors, so a typo never goes unnoticed.
//! `docs/config.md` lists every key.

use std::path::Path;

use serde::{Deserialize, Serialize};

/// Why a configuration could not be read.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ConfigError {
    /// The file could not be read.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: String,
        /// The I/O error.
        source: std::io::Error,
    },
    /// The TOML is malformed or has an unknown key or a wrong type.
    #[error("{path}: {message}")]
    Parse {
        /// The file.
        path: String,
        /// The parser's message (with line and column).
        message: String,
    },
    /// A value does not fit the corpus (or the model) it is used with.
    #[error("{path}: {key} = {value}: {reason}")]
    Mismatch {
        /// The file (or `<config>`, `<model configuration>`).
        path: String,
        /// The key, e.g. `regions.inner_lips`.
        key: &'static str,
        /// The value, as written.
        value: String,
        /// What is wrong with it and what to write instead.
        reason: String,
    },
    /// A value is out of range.
    #[error("{path}: {key} = {value}: {reason}")]
    Invalid {
        /// The file (or `<defaults>`).
        path: String,
        /// The key, e.g. `pca.components`.
        key: &'static str,
        /// The value.
        value: String,
        /// What is wrong with it.
        reason: &'static str,
    },
}

/// A landmark set: a named region (see `triseme_registration::regions`) or explicit indices.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum LandmarkSet {
    /// A region name such as `"lips9"`.
    Named(String),
    /// 0-based landmark indices.
    Indices(Vec<usize>),
}

impl LandmarkSet {
    fn named(s: &str) -> LandmarkSet {
        LandmarkSet::Named(s.to_owned())
    }
}

/// `[corpus]`: what the recorded data look like.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct CorpusConfig {
    /// Frames per second of the landmark sequences.
    pub fps: f64,
    /// Per-axis factors that turn stored coordinates into approximate pixels
    /// (GRID: x/360, y/288, z at x's scale → `[360, 288, 360]`).
    pub coordinate_scale: [f64; 3],
    /// The phone tier of TextGrids (and MFA JSON/CSV): a tier name, or a speaker whose
    /// `<speaker> - phones` tier to read (case-insensitive); when the file has neither, the
    /// only tier that looks like a phone tier (`phones`, `phone`, `MAU`, `PhonAlign`, ...;
    /// `triseme_formats::is_phone_tier_name`) is read, and several are an error naming them.
    pub phone_tier: String,
    /// Longest run of missing (NaN) frames filled by interpolation.
    pub max_gap: usize,
    /// An alignment may end up to this many seconds after the motion does (GRID's
    /// alignments run to the video length, which can exceed the frames by a fraction of one).
    pub alignment_slack: f64,
    /// The mesh topology (OBJ with `v`/`f` lines, vertex i = landmark i), relative to the
    /// corpus directory; used for `.glb` and OBJ output and previews. Optional.
    pub topology: String,
}

impl Default for CorpusConfig {
    fn default() -> Self {
        CorpusConfig {
            fps: 25.0,
            coordinate_scale: [360.0, 288.0, 360.0],
            phone_tier: "phones".to_owned(),
            max_gap: 40,
            alignment_slack: 0.08,
            topology: "face_topology.obj".to_owned(),
        }
    }
}

/// `[regions]`: which landmarks play which role.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct RegionsConfig {
    /// Landmarks that do not move with speech, for head-pose alignment.
    pub stable: LandmarkSet,
    /// The region whose PCA gives the face coefficients (the paper's "region around the mouth").
    pub face: LandmarkSet,
    /// The few lip points whose PCA feeds the LLE (the paper's nine points).
    pub lips: LandmarkSet,
    /// The lip landmarks over which LVE is measured.
    pub eval_lips: LandmarkSet,
    /// The two inner-lip midline landmarks (upper, lower) whose distance is the mouth opening.
    pub inner_lips: [usize; 2],
}

impl Default for RegionsConfig {
    fn default() -> Self {
        RegionsConfig {
            stable: LandmarkSet::named("stable"),
            face: LandmarkSet::named("lower_face"),
            lips: LandmarkSet::named("lips9"),
            eval_lips: LandmarkSet::named("lips"),
            inner_lips: [13, 14],
        }
    }
}

/// `[pca]`: the face model.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PcaConfig {
    /// Number of components (the paper: 50), capped by the rank of the fit sample.
    pub components: usize,
    /// Fit on every m-th frame (the paper: every 100th of ~17,000). 0 = automatic: the
    /// largest m ≤ 100 that still leaves at least 10 samples per component.
    pub subsample: usize,
    /// Number of lip PCA components fed to the LLE (the paper: 8).
    pub lip_components: usize,
}

impl Default for PcaConfig {
    fn default() -> Self {
        PcaConfig { components: 50, subsample: 0, lip_components: 8 }
    }
}

/// A thinning threshold: automatic (knee of the decay curve) or fixed.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum Threshold {
    /// `"auto"`.
    Auto(AutoKeyword),
    /// A fixed distance in lip-PCA units.
    Fixed(f64),
}

/// The literal `"auto"`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum AutoKeyword {
    /// Choose automatically.
    Auto,
}

/// `[lle]`: thinning and the embedding.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct LleConfig {
    /// Thinning threshold k (paper §3), `"auto"` for the knee of the decay curve.
    pub threshold: Threshold,
    /// Neighbours per point (the paper: 6).
    pub neighbors: usize,
    /// Target dimension (the paper: 6).
    pub dim: usize,
    /// Regularisation of the local weights (scikit-learn's convention).
    pub reg: f64,
}

impl Default for LleConfig {
    fn default() -> Self {
        LleConfig { threshold: Threshold::Auto(AutoKeyword::Auto), neighbors: 6, dim: 6, reg: 1e-3 }
    }
}

/// The space in which the star model is fitted.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum StarSpace {
    /// The LLE embedding (the paper).
    Lle,
    /// The lip-PCA space the LLE is computed from (linear; an alternative for comparison).
    Lips,
}

/// `[viseme]`: the star model and its quantisation.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct VisemeConfig {
    /// Direction clusters to look for before merging into branches (the paper saw 5 branches
    /// and kept the 4 most populated).
    pub clusters: usize,
    /// Exponent of the participation-ratio down-weighting (0 = eq. (2) as written).
    pub weighting_exponent: f64,
    /// Quantisation steps Q (the paper: 6).
    pub max_digit: u8,
    /// Order the axes to agree best with the paper's Table 1 (`true`), or keep the fitted
    /// order (most populated first).
    pub match_paper_axes: bool,
    /// Where the star is fitted: `"lle"` (the paper) or `"lips"`.
    pub space: StarSpace,
    /// Phonemes with fewer viseme samples do not set the quantisation scale.
    pub scale_min_samples: usize,
    /// Where a branch's extremity lies: this quantile of its points' projections.
    pub extremity_quantile: f64,
    /// How the star's branches are found: `"auto"` (try every finder, keep the star that
    /// explains the most of the points), `"pieces"` (connected pieces of the outer shell,
    /// geodesic), or `"directions"` (clusters of the outer points' directions).
    pub branches: BranchFinder,
}

/// `viseme.branches`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum BranchFinder {
    /// Every finder; the best-explaining star wins.
    Auto,
    /// Connected pieces of the outer shell (geodesic).
    Pieces,
    /// Direction clusters.
    Directions,
}

impl Default for VisemeConfig {
    fn default() -> Self {
        VisemeConfig {
            clusters: 8,
            weighting_exponent: 1.0,
            max_digit: 6,
            match_paper_axes: true,
            space: StarSpace::Lle,
            scale_min_samples: 30,
            extremity_quantile: 0.8,
            branches: BranchFinder::Auto,
        }
    }
}

/// `[target]`: the learned target trajectory that guides synthesis ([`crate::guided`]): a
/// sliding-window predictor trained at build time on the triphone database's recordings.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct TargetConfig {
    /// `"mlp"` (default), `"ridge"`, or `"none"` (no target: synthesis is the paper's θ/φ
    /// lattice with averaging, and the build skips the training).
    pub kind: TargetKind,
    /// Input window in frames (odd).
    pub input_frames: usize,
    /// Further input windows (odd): the ensemble trains `seeds` MLPs for each window of
    /// `input_frames` and these, and averages them all. Empty by default.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub extra_input_frames: Vec<usize>,
    /// Hidden units per layer of the MLP.
    pub hidden: usize,
    /// L2 penalty of the MLP.
    pub alpha: f64,
    /// MLPs trained with seeds 0, 1, … and averaged.
    pub seeds: usize,
    /// At most this many epochs per MLP.
    pub max_epochs: usize,
    /// Adam's step size. Like the three keys below, left out of the configuration text at its
    /// default, so bundles built before these keys existed keep their bytes.
    #[serde(skip_serializing_if = "is_default_step")]
    pub learning_rate: f64,
    /// Stop an MLP after this many epochs without a gain in validation R². Always written to the
    /// configuration text: its default changed from 2 to 1 (2026-12-24), so a stored
    /// configuration without the key is an older bundle's, trained with 2 (or, before commit
    /// e9d790c, 6; `docs/config.md`).
    pub patience: usize,
    /// Mini-batch size.
    #[serde(skip_serializing_if = "is_default_batch")]
    pub batch: usize,
    /// The step is multiplied by this after each epoch (1: a constant step).
    #[serde(skip_serializing_if = "is_default_decay")]
    pub decay: f64,
    /// Train on at most about this many frames of the triphone database: when it holds more,
    /// every ⌈frames / max_frames⌉-th utterance (from the first, in corpus order), so the
    /// subsample is deterministic and spread over the whole corpus. The training pairs and
    /// their active-input lists grow with the frames trained on (~1.2 KB per frame and MLP,
    /// two MLPs at a time on two cores) and the time with them; the default, 100,000 frames
    /// (67 minutes at 25 fps), trains
    /// GRID-size corpora on everything (issue 17's 1M-frame benchmark trains on every 10th
    /// utterance). Written to the model's configuration only when changed.
    #[serde(skip_serializing_if = "TargetConfig::is_default_max_frames")]
    pub max_frames: usize,
}

fn is_default_step(v: &f64) -> bool {
    *v == TargetConfig::default().learning_rate
}

fn is_default_batch(v: &usize) -> bool {
    *v == TargetConfig::default().batch
}

fn is_default_decay(v: &f64) -> bool {
    *v == TargetConfig::default().decay
}

impl TargetConfig {
    /// [`TargetConfig::max_frames`] by default.
    pub const DEFAULT_MAX_FRAMES: usize = 100_000;

    fn is_default_max_frames(v: &usize) -> bool {
        *v == TargetConfig::DEFAULT_MAX_FRAMES
    }
}

/// `target.kind`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum TargetKind {
    /// The two-layer MLP (ensemble of `seeds`).
    Mlp,
    /// Ridge regression.
    Ridge,
    /// No target.
    None,
}

impl Default for TargetConfig {
    fn default() -> Self {
        // 256-unit MLPs, two per input window of 21, 15 and 31 frames (0.84, 0.6 and 1.24 s),
        // L2 penalty 10⁻¹, all six averaged: stage 0 of `cargo xtask experiment tune`, the
        // target with which the hybrid's best setting has the lowest validation LVE (mixing
        // windows beat one window with more seeds there; docs/synthesis.md). One 256-unit MLP
        // is as accurate as the 1,024-unit baseline at a tenth of its training time.
        TargetConfig {
            kind: TargetKind::Mlp,
            input_frames: 21,
            extra_input_frames: vec![15, 31],
            hidden: 256,
            alpha: 1e-1,
            seeds: 2,
            // Early stopping ends each MLP after 5–7 epochs on GRID. Capped at 5 epochs the
            // build is cheaper but the synthesis worse (issue 17, docs/benchmarks.md), so the
            // cap stays off.
            max_epochs: 60,
            // 3× scikit-learn's step (issue 17): the validation R² peaks after 3–5 epochs
            // instead of 5–9 and as high.
            learning_rate: 3e-3,
            // Stop at the first epoch without a gain (issue 17): on GRID only one of the six
            // MLPs had gained again after a dip, and by 0.0005 of R²; a fifth of the epochs
            // goes, with the validation and held-out LVE within 0.1 % and the 40 WAVs' audio
            // routes 1.2–1.5 % worse (docs/benchmarks.md). Bundles built before 2026-12-24
            // trained with 2.
            patience: 1,
            batch: 256,
            decay: 1.0,
            max_frames: TargetConfig::DEFAULT_MAX_FRAMES,
        }
    }
}

/// `[[expression]]`: a corpus segment that shows an expression (paper §2: expression vectors
/// are deformations relative to the neutral face).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ExpressionMark {
    /// The expression's name (`[A-Za-z0-9_-]+`), as `--expression NAME:...` refers to it.
    pub name: String,
    /// The utterance (file stem) that shows it.
    pub utterance: String,
    /// Start of the segment, seconds.
    pub start: f64,
    /// End of the segment, seconds.
    pub end: f64,
}

/// The whole build configuration.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct BuildConfig {
    /// `[corpus]`.
    pub corpus: CorpusConfig,
    /// `[regions]`.
    pub regions: RegionsConfig,
    /// `[pca]`.
    pub pca: PcaConfig,
    /// `[lle]`.
    pub lle: LleConfig,
    /// `[viseme]`.
    pub viseme: VisemeConfig,
    /// `[target]`.
    pub target: TargetConfig,
    /// `[[expression]]` marks.
    pub expression: Vec<ExpressionMark>,
}

/// Lowest `corpus.fps` accepted.
pub const MIN_FPS: f64 = 1.0;
/// Highest `corpus.fps` accepted.
pub const MAX_FPS: f64 = 1000.0;
/// Largest `lle.neighbors` accepted.
pub const MAX_NEIGHBORS: usize = 100;

/// The indices of a landmark set checked against `points`, or why not (the reason names the
/// index and says what to write instead).
fn checked_set(set: &LandmarkSet, points: usize) -> Result<Vec<usize>, String> {
    let indices: Vec<usize> = match set {
        LandmarkSet::Named(n) => match triseme_registration::regions::by_name(n) {
            Ok(r) => r.indices.to_vec(),
            Err(_) => {
                let names: Vec<&str> = triseme_registration::regions::ALL.iter().map(|r| r.name).collect();
                return Err(format!("no region has this name (known: {})", names.join(", ")));
            }
        },
        LandmarkSet::Indices(i) => i.clone(),
    };
    if indices.is_empty() {
        return Err("the set is empty; give at least one landmark index".into());
    }
    let mut seen = std::collections::BTreeSet::new();
    for &i in &indices {
        if i >= points {
            return Err(format!(
                "landmark {i} does not exist: the corpus has {points} landmarks per frame (indices 0 to {})",
                points.saturating_sub(1)
            ));
        }
        if !seen.insert(i) {
            return Err(format!("landmark {i} is listed twice; list each landmark once"));
        }
    }
    Ok(indices)
}

fn show_set(set: &LandmarkSet) -> String {
    match set {
        LandmarkSet::Named(n) => format!("{n:?}"),
        LandmarkSet::Indices(i) if i.len() > 12 => format!("[{} indices]", i.len()),
        LandmarkSet::Indices(i) => format!("{i:?}"),
    }
}

impl BuildConfig {
    /// Checks every landmark index and region against `points` landmarks per frame: each index
    /// exists, no set is empty or lists an index twice, `stable` has at least 3 landmarks and
    /// `inner_lips` two different ones. `origin` names the configuration in errors.
    pub fn validate_regions(&self, origin: &str, points: usize) -> Result<(), ConfigError> {
        let mismatch = |key: &'static str, value: String, reason: String| {
            Err(ConfigError::Mismatch { path: origin.to_owned(), key, value, reason })
        };
        let r = &self.regions;
        for (key, set) in [
            ("regions.stable", &r.stable),
            ("regions.face", &r.face),
            ("regions.lips", &r.lips),
            ("regions.eval_lips", &r.eval_lips),
        ] {
            match checked_set(set, points) {
                Err(reason) => return mismatch(key, show_set(set), reason),
                Ok(i) if key == "regions.stable" && i.len() < 3 => {
                    return mismatch(
                        key,
                        show_set(set),
                        format!(
                            "{} landmarks cannot fix a head pose; give at least 3 that do not move with speech",
                            i.len()
                        ),
                    );
                }
                Ok(_) => {}
            }
        }
        let [upper, lower] = r.inner_lips;
        let value = format!("{:?}", r.inner_lips);
        if let Some(&i) = r.inner_lips.iter().find(|&&i| i >= points) {
            return mismatch(
                "regions.inner_lips",
                value,
                format!(
                    "landmark {i} does not exist: the corpus has {points} landmarks per frame (indices 0 to {})",
                    points.saturating_sub(1)
                ),
            );
        }
        if upper == lower {
            return mismatch(
                "regions.inner_lips",
                value,
                "the upper and lower inner-lip landmarks are the same point, so the mouth opening is always 0; give two different landmarks (FaceMesh: [13, 14])".into(),
            );
        }
        Ok(())
    }

    /// Checks the configuration against the corpus it builds from (after [`Self::validate`]):
    /// every region ([`Self::validate_regions`]), and counts that depend on the corpus's size.
    /// Returns the settings that will be ignored (a `corpus.topology` file that does not exist),
    /// each naming the file, for the caller to report (or refuse, under `--strict`).
    pub fn validate_for_corpus(
        &self,
        origin: &str,
        corpus: &crate::corpus::Corpus,
    ) -> Result<Vec<String>, ConfigError> {
        self.validate(origin)?;
        self.validate_regions(origin, corpus.points)?;
        let frames = corpus.frames();
        if self.lle.neighbors >= frames {
            return Err(ConfigError::Mismatch {
                path: origin.to_owned(),
                key: "lle.neighbors",
                value: self.lle.neighbors.to_string(),
                reason: format!(
                    "the corpus has only {frames} frames, and each needs more than that many others as neighbours; use fewer neighbours (the paper: 6) or a larger corpus"
                ),
            });
        }
        let mut ignored = Vec::new();
        let topology = corpus.root.join(&self.corpus.topology);
        if !topology.is_file() {
            ignored.push(format!(
                "{}: corpus.topology = {:?} names no file; the model gets no mesh, so .glb, OBJ faces and previews are unavailable",
                topology.display(),
                self.corpus.topology
            ));
        }
        Ok(ignored)
    }

    /// Parses TOML text; `origin` names it in errors.
    pub fn parse(text: &str, origin: &str) -> Result<BuildConfig, ConfigError> {
        let config: BuildConfig = toml::from_str(text)
            .map_err(|e| ConfigError::Parse { path: origin.to_owned(), message: e.to_string() })?;
        config.validate(origin)?;
        Ok(config)
    }

    /// Reads and validates a TOML file.
    pub fn read(path: &Path) -> Result<BuildConfig, ConfigError> {
        let text = std::fs::read_to_string(path)
            .map_err(|source| ConfigError::Io { path: path.display().to_string(), source })?;
        BuildConfig::parse(&text, &path.display().to_string())
    }

    /// The TOML text of this configuration (what `triseme build --print-config` shows).
    pub fn to_toml(&self) -> String {
        toml::to_string(self).unwrap_or_default()
    }

    /// Checks every value once, before any work.
    pub fn validate(&self, origin: &str) -> Result<(), ConfigError> {
        let invalid = |key: &'static str, value: String, reason: &'static str| {
            Err(ConfigError::Invalid { path: origin.to_owned(), key, value, reason })
        };
        let c = &self.corpus;
        if !(c.fps.is_finite() && c.fps > 0.0) {
            return invalid("corpus.fps", c.fps.to_string(), "must be a positive number");
        }
        if c.coordinate_scale.iter().any(|s| !(s.is_finite() && *s > 0.0)) {
            return invalid(
                "corpus.coordinate_scale",
                format!("{:?}", c.coordinate_scale),
                "every factor must be positive",
            );
        }
        if !(c.alignment_slack.is_finite() && c.alignment_slack >= 0.0) {
            return invalid("corpus.alignment_slack", c.alignment_slack.to_string(), "must be ≥ 0 seconds");
        }
        if self.pca.components == 0 {
            return invalid("pca.components", "0".into(), "must be at least 1");
        }
        if self.pca.lip_components == 0 {
            return invalid("pca.lip_components", "0".into(), "must be at least 1");
        }
        if let Threshold::Fixed(k) = self.lle.threshold
            && !(k.is_finite() && k >= 0.0)
        {
            return invalid("lle.threshold", k.to_string(), "must be \"auto\" or a distance ≥ 0");
        }
        if !(MIN_FPS..=MAX_FPS).contains(&c.fps) {
            let shown =
                if c.fps != 0.0 && c.fps.abs() < 1e-4 { format!("{:e}", c.fps) } else { c.fps.to_string() };
            return invalid("corpus.fps", shown, "must be between 1 and 1000 frames per second");
        }
        if self.lle.neighbors < 2 {
            return invalid("lle.neighbors", self.lle.neighbors.to_string(), "must be at least 2");
        }
        if self.lle.neighbors > MAX_NEIGHBORS {
            return invalid(
                "lle.neighbors",
                self.lle.neighbors.to_string(),
                "must be at most 100 (the paper uses 6; local weights over more neighbours than that are no longer local)",
            );
        }
        if self.lle.dim == 0 || self.lle.dim > self.pca.lip_components {
            return invalid("lle.dim", self.lle.dim.to_string(), "must be 1..=pca.lip_components");
        }
        if !(self.lle.reg.is_finite() && self.lle.reg > 0.0) {
            return invalid("lle.reg", self.lle.reg.to_string(), "must be a positive number");
        }
        if self.viseme.clusters < 4 {
            return invalid(
                "viseme.clusters",
                self.viseme.clusters.to_string(),
                "must be at least 4 (one per quartet digit)",
            );
        }
        if self.viseme.max_digit == 0 || self.viseme.max_digit > 6 {
            return invalid("viseme.max_digit", self.viseme.max_digit.to_string(), "must be 1..=6");
        }
        let t = &self.target;
        if t.input_frames == 0 || t.input_frames.is_multiple_of(2) || t.input_frames > 101 {
            return invalid("target.input_frames", t.input_frames.to_string(), "must be odd, 1..=101");
        }
        if let Some(&w) = t.extra_input_frames.iter().find(|&&w| w == 0 || w.is_multiple_of(2) || w > 101) {
            return invalid("target.extra_input_frames", w.to_string(), "each must be odd, 1..=101");
        }
        if t.extra_input_frames.len() > 4 {
            return invalid(
                "target.extra_input_frames",
                format!("{:?}", t.extra_input_frames),
                "at most 4 further windows",
            );
        }
        if t.hidden == 0 || t.hidden > 8192 {
            return invalid("target.hidden", t.hidden.to_string(), "must be 1..=8192");
        }
        if !(t.alpha.is_finite() && t.alpha >= 0.0) {
            return invalid("target.alpha", t.alpha.to_string(), "must be a number ≥ 0");
        }
        if t.seeds == 0 || t.seeds > 16 {
            return invalid("target.seeds", t.seeds.to_string(), "must be 1..=16");
        }
        if t.max_epochs == 0 || t.max_epochs > 1000 {
            return invalid("target.max_epochs", t.max_epochs.to_string(), "must be 1..=1000");
        }
        if !(t.learning_rate.is_finite() && t.learning_rate > 0.0 && t.learning_rate <= 1.0) {
            return invalid("target.learning_rate", t.learning_rate.to_string(), "must be in (0, 1]");
        }
        if t.patience == 0 || t.patience > 1000 {
            return invalid("target.patience", t.patience.to_string(), "must be 1..=1000");
        }
        if !(t.decay > 0.0 && t.decay <= 1.0) {
            return invalid("target.decay", t.decay.to_string(), "must be in (0, 1]");
        }
        if t.batch == 0 || t.batch > 65536 {
            return invalid("target.batch", t.batch.to_string(), "must be 1..=65536");
        }
        if t.max_frames < 1000 {
            return invalid("target.max_frames", t.max_frames.to_string(), "must be at least 1000");
        }
        if !(self.viseme.weighting_exponent.is_finite() && self.viseme.weighting_exponent >= 0.0) {
            return invalid(
                "viseme.weighting_exponent",
                self.viseme.weighting_exponent.to_string(),
                "must be ≥ 0",
            );
        }
        Ok(())
    }
}
