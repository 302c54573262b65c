//! The model: everything a build learns from a corpus, in one serialisable value, saved as a
//! [`crate::bundle`].

use std::collections::BTreeMap;
use std::path::Path;

use serde::{Deserialize, Serialize};
use triseme_core::{Matrix, Phoneme, VisemeTable};
use triseme_pca::Pca;
use triseme_registration::Registrar;
use triseme_selection::TriphoneDb;
use triseme_viseme_model::{Coding, StarAxes};

use crate::config::BuildConfig;
use crate::{Error, bundle};

/// Where a phoneme's quartet came from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum QuartetSource {
    /// Learned from the corpus's viseme samples.
    Learned,
    /// The corpus has no sample of it: the paper's reusable Table 1 quartet.
    PaperTable1,
    /// Neither: the neutral PIT quartet `0000`.
    Pit,
}

/// The thinning step (paper §3, Fig. 4-right).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ThinningSummary {
    /// The threshold k used.
    pub threshold: f64,
    /// Whether it was chosen at the knee of the decay curve (`false`: fixed in the config).
    pub automatic: bool,
    /// Samples before thinning (valid frames).
    pub samples: usize,
    /// Samples kept.
    pub kept: usize,
    /// The decay curve: thresholds.
    pub curve_thresholds: Vec<f64>,
    /// The decay curve: kept count at each threshold.
    pub curve_kept: Vec<usize>,
}

/// The LLE step's diagnostics.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LleSummary {
    /// The smallest non-zero eigenvalues of M.
    pub eigenvalues: Vec<f64>,
    /// Largest relative residual of the eigenpairs.
    pub max_rel_residual: f64,
    /// Which solver ran (human-readable).
    pub solver: String,
    // No wall-clock times here: a bundle is a function of its inputs (the same corpus and
    // configuration give the same bytes); the build report carries the timings.
}

/// A built model. It is not the bundle format: `bundle` keeps its own private, versioned
/// payload types and converts them to and from this struct, so its fields can change without a
/// format break (and old bundles keep loading).
#[derive(Debug, Clone, PartialEq)]
pub struct Model {
    /// The configuration it was built with, as TOML (kept as text: the configuration's
    /// untagged enums need a self-describing format, which bincode is not).
    pub config_toml: String,
    /// Where the corpus was (as given to the build).
    pub corpus: String,
    /// Names of the utterances it was built from.
    pub utterances: Vec<String>,
    /// Landmarks per frame.
    pub points: usize,
    /// The registration (reference + configuration), to align new recordings the same way and
    /// to map output back to the corpus's coordinate convention.
    pub registrar: Registrar,
    /// The mesh's triangles (0-based landmark indices), from the corpus's topology file.
    pub triangles: Option<Vec<[u32; 3]>>,
    /// The mean aligned face (`3P`, reference frame): what the face outside the PCA region shows.
    pub mean_face: Vec<f64>,
    /// Landmark indices of the face PCA region.
    pub face_region: Vec<usize>,
    /// The face model (paper §2: 50 components of the mouth region).
    pub face_pca: Pca,
    /// Landmark indices of the lip points fed to the LLE (paper §3: nine points).
    pub lip_region: Vec<usize>,
    /// The lip model (27-D → 8-D).
    pub lip_pca: Pca,
    /// Thinning.
    pub thinning: ThinningSummary,
    /// LLE diagnostics.
    pub lle: LleSummary,
    /// LLE coordinates of the kept samples (the manifold, paper Fig. 3), one row each.
    pub manifold: Matrix,
    /// The phoneme heard at each kept sample (for colouring Fig. 3).
    pub manifold_phonemes: Vec<Phoneme>,
    /// Viseme samples in LLE space, per phoneme (paper Fig. 5).
    pub viseme_samples: BTreeMap<Phoneme, Matrix>,
    /// The star (paper Fig. 6).
    pub star: StarAxes,
    /// The coding behind the learned table (spreads per axis, scale, axis order).
    pub coding: Coding,
    /// The table learned from the corpus (phonemes with samples only).
    pub learned: VisemeTable,
    /// The table synthesis uses: learned, completed by fallbacks for every phoneme.
    pub table: VisemeTable,
    /// For every phoneme of `table`, where its quartet came from.
    pub sources: BTreeMap<Phoneme, QuartetSource>,
    /// Mean face coefficients of each phoneme's viseme samples (the paper's PCA-distance rule).
    pub cluster_means: BTreeMap<Phoneme, Vec<f64>>,
    /// Mean face coefficients over every frame of each phoneme's occurrences (the
    /// phoneme-keyframe baseline of `triseme eval`).
    pub phone_means: BTreeMap<Phoneme, Vec<f64>>,
    /// The triphone database.
    pub db: TriphoneDb,
    /// Expression vectors (paper §2) built from corpus segments marked in the configuration.
    pub expressions: Vec<triseme_animation::Expression>,
    /// Phone durations learned from the corpus alignments, for synthesis from text.
    pub durations: triseme_lexicon::DurationModel,
    /// The learned target trajectory predictor of guided synthesis (`[target]` in the build
    /// configuration; `None` for `kind = "none"` and for version-2 bundles). Stored after the
    /// version-2 payload (format version 3).
    pub target: Option<triseme_window::WindowModel>,
}

impl Model {
    /// The configuration it was built with.
    pub fn config(&self) -> Result<BuildConfig, Error> {
        Ok(BuildConfig::parse(&self.config_toml, "<model configuration>")?)
    }

    /// Saves the model as a bundle, atomically.
    pub fn save(&self, path: &Path) -> Result<(), Error> {
        let bytes = self.to_bytes()?;
        triseme_formats::atomic::write_with(path, |w| w.write_all(&bytes))
            .map_err(|source| bundle::BundleError::Io { path: path.display().to_string(), source })?;
        Ok(())
    }

    /// Loads a model bundle, checking magic, version, length and checksum, then that its parts
    /// agree ([`Model::validate`]).
    pub fn load(path: &Path) -> Result<Model, Error> {
        let bytes = bundle::read_bytes(path)?;
        Model::from_bytes(&bytes, &path.display().to_string())
    }

    /// The model as bundle bytes (current format version).
    pub fn to_bytes(&self) -> Result<Vec<u8>, Error> {
        Ok(bundle::encode_model(self, bundle::FORMAT_VERSION)?)
    }

    /// The model as a version-2 bundle (without the target predictor): what builds before
    /// format version 3 wrote; for compatibility tests.
    pub fn to_bytes_v2(&self) -> Result<Vec<u8>, Error> {
        Ok(bundle::encode_model(self, 2)?)
    }

    /// A model from bundle bytes of any readable version; `origin` names them in errors.
    pub fn from_bytes(bytes: &[u8], origin: &str) -> Result<Model, Error> {
        bundle::decode_model(bytes, origin)?.checked(origin)
    }

    /// `self` if [`Model::validate`] passes, else the bundle error naming `origin`.
    fn checked(self, origin: &str) -> Result<Model, Error> {
        match self.validate() {
            Ok(()) => Ok(self),
            Err(reason) => Err(bundle::BundleError::Inconsistent { path: origin.to_owned(), reason }.into()),
        }
    }

    /// Checks that the parts agree with each other: point counts, region indices, PCA and
    /// database dimensions, the manifold's shape. Each stage's own data is validated when it
    /// is decoded (a PCA's shapes and finiteness, the triphone database rebuilt from its
    /// utterances); this catches a payload with a valid checksum whose parts were crafted or
    /// mixed from different models, which would otherwise reach the stages' `assert!`s.
    pub fn validate(&self) -> Result<(), String> {
        let n = self.points;
        if n == 0 {
            return Err("the model has 0 landmarks".into());
        }
        // The stored configuration's regions are used by `eval` (lip error, mouth opening):
        // an index beyond the landmarks would panic there.
        if let Ok(config) = self.config() {
            config.validate_regions("the model's configuration", n).map_err(|e| e.to_string())?;
        }
        let reference = self.registrar.reference();
        if reference.points != n {
            return Err(format!(
                "the registration reference is for {} landmarks, the model has {n}",
                reference.points
            ));
        }
        if self.mean_face.len() != 3 * n {
            return Err(format!(
                "the mean face has {} values, {n} landmarks need {}",
                self.mean_face.len(),
                3 * n
            ));
        }
        if let Some(v) = self.mean_face.iter().find(|v| !v.is_finite()) {
            return Err(format!("the mean face holds the non-finite value {v}"));
        }
        for (name, region, pca) in
            [("face", &self.face_region, &self.face_pca), ("lip", &self.lip_region, &self.lip_pca)]
        {
            if region.is_empty() {
                return Err(format!("the {name} region is empty"));
            }
            if let Some(&i) = region.iter().find(|&&i| i >= n) {
                return Err(format!("the {name} region holds landmark {i}, the model has {n}"));
            }
            if pca.dim() != 3 * region.len() {
                return Err(format!(
                    "the {name} PCA has dimension {}, its region of {} landmarks needs {}",
                    pca.dim(),
                    region.len(),
                    3 * region.len()
                ));
            }
        }
        if let Some(t) =
            self.triangles.as_ref().and_then(|t| t.iter().find(|t| t.iter().any(|&i| i as usize >= n)))
        {
            return Err(format!("the topology has the triangle {t:?}, the model has {n} landmarks"));
        }
        let k = self.face_pca.components();
        if self.db.dim() != k {
            return Err(format!(
                "the triphone database has dimension {}, the face PCA {k} components",
                self.db.dim()
            ));
        }
        for (name, means) in [("cluster", &self.cluster_means), ("phone", &self.phone_means)] {
            if let Some((p, m)) = means.iter().find(|(_, m)| m.len() != k) {
                return Err(format!(
                    "the {name} mean of {p} has {} values, the face PCA {k} components",
                    m.len()
                ));
            }
        }
        let d = self.manifold.cols();
        if self.manifold.rows() != self.manifold_phonemes.len() {
            return Err(format!(
                "the manifold has {} samples but {} labels",
                self.manifold.rows(),
                self.manifold_phonemes.len()
            ));
        }
        // The star and the viseme samples live in the space the star was fitted in: the LLE
        // manifold by default, the lip-PCA space with `viseme.space = "lips"`.
        let (d, space) = match self.config().map(|c| c.viseme.space) {
            Ok(crate::config::StarSpace::Lips) => (self.lip_pca.components(), "the lip space"),
            _ => (d, "the manifold"),
        };
        if let Some((p, m)) = self.viseme_samples.iter().find(|(_, m)| m.cols() != d) {
            return Err(format!("the viseme samples of {p} have {} coordinates, {space} {d}", m.cols()));
        }
        let mut star_dims = std::iter::once(&self.star.centre)
            .chain(self.star.axes.iter().chain(&self.star.dropped).map(|b| &b.extremity));
        if let Some(v) = star_dims.find(|v| v.len() != d) {
            return Err(format!("the star has a point of {} coordinates, {space} {d}", v.len()));
        }
        Ok(())
    }

    /// The paper's Table 1 layout of the model's table: phonemes grouped by quartet.
    pub fn table1(&self) -> String {
        self.table1_marked(&std::collections::BTreeSet::new())
    }

    /// [`Model::table1`] with a `?` after the learned phonemes in `unstable` (quartets the
    /// bootstrap of [`crate::stability::bootstrap`] does not reproduce).
    pub fn table1_marked(&self, unstable: &std::collections::BTreeSet<Phoneme>) -> String {
        let mut out = String::new();
        for (q, phonemes) in self.table.by_quartet() {
            let names: Vec<String> = phonemes
                .iter()
                .map(|p| match self.sources.get(p) {
                    Some(QuartetSource::Learned) | None if unstable.contains(p) => format!("{p}?"),
                    Some(QuartetSource::Learned) | None => p.to_string(),
                    Some(QuartetSource::PaperTable1) => format!("{p}†"),
                    Some(QuartetSource::Pit) => format!("{p}‡"),
                })
                .collect();
            out.push_str(&format!("{q}  {}\n", names.join(", ")));
        }
        out
    }
}
