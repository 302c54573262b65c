//! [`Builder`]: the build (corpus → model) with swappable stages.
//!
//! The default build ([`crate::build()`]) is `Builder::new(&config).build(..)` with no stage
//! swapped: registration and the face and lip PCA of `triseme-registration` and `triseme-pca`,
//! the LLE of `triseme-lle`, the star coder of `triseme-viseme-model`. A swapped stage's result is
//! stored in the model as data (an embedding's coordinates in [`Model::manifold`], a coder's
//! table in [`Model::learned`] and [`Model::table`]), so a bundle of a custom build loads and
//! synthesises without the custom code.

use std::collections::BTreeMap;

use triseme_core::{Embedded, Embedding, Matrix, Phoneme, VisemeCoder, VisemeTable};

use crate::config::BuildConfig;
use crate::corpus::Corpus;
use crate::progress::Progress;
use crate::{BuildReport, Error, Model};

/// An embedding as the build uses it: the coordinates of the kept lip samples.
pub(crate) trait FitEmbedding {
    fn fit_coordinates(&self, points: &Matrix) -> Result<Matrix, String>;
}

impl<E: Embedding> FitEmbedding for E {
    fn fit_coordinates(&self, points: &Matrix) -> Result<Matrix, String> {
        let fitted = self.fit(points).map_err(|e| e.to_string())?;
        let coordinates = fitted.coordinates();
        if coordinates.rows() != points.rows() {
            return Err(format!(
                "the embedding returned {} rows for {} samples",
                coordinates.rows(),
                points.rows()
            ));
        }
        if coordinates.cols() == 0 {
            return Err("the embedding returned 0 coordinates per sample".into());
        }
        if let Some(v) = coordinates.as_slice().iter().find(|v| !v.is_finite()) {
            return Err(format!("the embedding returned the non-finite coordinate {v}"));
        }
        Ok(coordinates.clone())
    }
}

/// A viseme coder as the build uses it: samples per phoneme → their quartets.
pub(crate) trait CodeVisemes {
    fn code_table(&self, samples: &BTreeMap<Phoneme, Matrix>) -> Result<VisemeTable, String>;
}

impl<V: VisemeCoder> CodeVisemes for V {
    fn code_table(&self, samples: &BTreeMap<Phoneme, Matrix>) -> Result<VisemeTable, String> {
        self.code(samples).map_err(|e| e.to_string())
    }
}

/// The swapped stages of one build (`None`: the default stage).
#[derive(Default)]
pub(crate) struct Stages<'s> {
    pub(crate) embedding: Option<(String, Box<dyn FitEmbedding + Sync + 's>)>,
    pub(crate) coder: Option<(String, Box<dyn CodeVisemes + Sync + 's>)>,
}

/// The build with swappable stages; see the module docs.
///
/// ```no_run
/// # fn main() -> Result<(), triseme::Error> {
/// let config = triseme::BuildConfig::default();
/// let corpus = triseme::corpus::load("fixtures/grid-s1".as_ref(), &config.corpus, &|| {})?;
/// let (model, _report) = triseme::Builder::new(&config).build(&corpus, &triseme::Quiet)?;
/// # Ok(()) }
/// ```
pub struct Builder<'s> {
    config: &'s BuildConfig,
    stages: Stages<'s>,
}

impl std::fmt::Debug for Builder<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Builder")
            .field("embedding", &self.stages.embedding.as_ref().map(|(n, _)| n))
            .field("viseme_coder", &self.stages.coder.as_ref().map(|(n, _)| n))
            .finish_non_exhaustive()
    }
}

impl<'s> Builder<'s> {
    /// The default build under `config`.
    pub fn new(config: &'s BuildConfig) -> Builder<'s> {
        Builder { config, stages: Stages::default() }
    }

    /// Embeds the kept lip samples with `embedding` instead of LLE (`name` goes into
    /// [`Model::lle`]'s solver field). Its coordinates are the model's manifold, where (with
    /// `viseme.space = "lle"`) the viseme samples are taken and the star is fitted.
    pub fn embedding<E: Embedding + Sync + 's>(mut self, name: &str, embedding: E) -> Builder<'s> {
        self.stages.embedding = Some((name.to_owned(), Box::new(embedding)));
        self
    }

    /// Codes the viseme samples with `coder` instead of the star coder: its table becomes the
    /// learned table (completed by the paper's Table 1 and PIT for phonemes without samples).
    /// The star is still fitted and coded, for [`Model::star`] and [`Model::coding`] (figures).
    pub fn viseme_coder<V: VisemeCoder + Sync + 's>(mut self, name: &str, coder: V) -> Builder<'s> {
        self.stages.coder = Some((name.to_owned(), Box::new(coder)));
        self
    }

    /// Builds a model from `corpus`.
    pub fn build(&self, corpus: &Corpus, progress: &dyn Progress) -> Result<(Model, BuildReport), Error> {
        crate::build::build_with(corpus, self.config, &self.stages, progress)
    }
}
