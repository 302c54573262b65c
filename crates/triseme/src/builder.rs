//! [`Builder`]: the build (corpus → model) with swappable stages.
//!
//! The default build ([`crate::build()`]) is `Builder::new(&config).build(..)` with no stage
//! swapped: registration and the face and lip PCA of `triseme-registration` and `triseme-pca`,
//! the LLE of `triseme-lle`, the star coder of `triseme-viseme-model`. A swapped stage's result is
//! stored in the model as data, so a bundle of a custom build loads and synthesises without the
//! custom code:
//!
//! - a registration's aligned frames become the mean face, the bases' samples and the triphone
//!   database (the model keeps the default similarity registrar, fitted on the same corpus, to
//!   map output back to the corpus's convention and to register evaluation recordings);
//! - a linear basis is stored as its mean and orthonormal components ([`Model::face_pca`],
//!   [`Model::lip_pca`]), ordered by the variance they explain;
//! - an embedding's coordinates are [`Model::manifold`];
//! - a viseme coder's table is [`Model::learned`], completed into [`Model::table`].

use std::collections::BTreeMap;

use triseme_core::{
    Embedded, Embedding, FitBasis, LandmarkSeq, LinearBasis, Matrix, Phoneme, Registered, Registration,
    UnitSelector, VisemeCoder, VisemeTable,
};
use triseme_pca::{Pca, PcaParts};

use crate::config::BuildConfig;
use crate::corpus::Corpus;
use crate::progress::Progress;
use crate::source::CorpusSource;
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

/// A registration as the build uses it: one utterance's landmarks → its aligned frames, checked.
pub(crate) trait RegisterFrames {
    fn register_frames(&self, seq: &LandmarkSeq) -> Result<Registered, String>;
}

impl<R: Registration> RegisterFrames for R {
    fn register_frames(&self, seq: &LandmarkSeq) -> Result<Registered, String> {
        let r = self.register(seq).map_err(|e| e.to_string())?;
        let (n, p) = (seq.frames(), seq.points());
        if r.frames.frames() != n || r.frames.points() != p {
            return Err(format!(
                "returned {} frames of {} points for {n} frames of {p} points",
                r.frames.frames(),
                r.frames.points()
            ));
        }
        if r.poses.len() != n {
            return Err(format!("returned {} poses for {n} frames", r.poses.len()));
        }
        if let Some(&t) = r.filled.iter().chain(&r.unfilled).chain(&r.outliers).find(|&&t| t >= n) {
            return Err(format!("lists frame {t} of a {n}-frame sequence as filled, unfilled or an outlier"));
        }
        // Every frame not listed as unfilled must be usable downstream.
        for t in (0..n).filter(|t| !r.unfilled.contains(t)) {
            if let Some(v) = r.frames.frame(t).iter().find(|v| !v.is_finite()) {
                return Err(format!("frame {t} holds {v} but is not listed as unfilled"));
            }
        }
        Ok(r)
    }
}

/// A linear-basis fitter as the build uses it: samples → the basis stored as data (a [`Pca`]
/// value: mean, orthonormal components, their variances).
pub(crate) trait FitStoredBasis {
    fn fit_stored(&self, samples: &Matrix, components: usize) -> Result<Pca, String>;
}

impl<F: FitBasis> FitStoredBasis for F {
    fn fit_stored(&self, samples: &Matrix, components: usize) -> Result<Pca, String> {
        let basis = self.fit(samples, components).map_err(|e| e.to_string())?;
        store_basis(&basis, samples, components)
    }
}

/// Inner products of stored components may be this far from 0 or 1.
const ORTHONORMAL_TOLERANCE: f64 = 1e-6;

/// `basis` as data: its mean is `reconstruct(0)`, component `i` is `reconstruct(eᵢ) − mean`;
/// the components must be orthonormal and `project` the orthogonal projection onto them
/// (checked on the first samples), so that the stored [`Pca`] maps as the basis does. The
/// components are re-orthonormalised (to the stored form's 1e-8) and ordered by the variance
/// of the samples along them (ties by index).
fn store_basis<B: LinearBasis>(basis: &B, samples: &Matrix, components: usize) -> Result<Pca, String> {
    let (n, dim) = (samples.rows(), samples.cols());
    let first = samples.iter_rows().next().ok_or("no samples to fit")?;
    let k = basis.project(first).map_err(|e| e.to_string())?.len();
    if k == 0 || k > components || k > dim {
        return Err(format!(
            "the basis has {k} coefficients; 1 to {} were asked for (vectors of {dim} values)",
            components.min(dim)
        ));
    }
    let mean = basis.reconstruct(&vec![0.0; k]).map_err(|e| e.to_string())?;
    if mean.len() != dim {
        return Err(format!("reconstruct returned {} values for vectors of {dim}", mean.len()));
    }
    let mut rows: Vec<Vec<f64>> = Vec::with_capacity(k);
    for i in 0..k {
        let mut unit = vec![0.0; k];
        unit[i] = 1.0;
        let v = basis.reconstruct(&unit).map_err(|e| e.to_string())?;
        rows.push(v.iter().zip(&mean).map(|(v, m)| v - m).collect());
    }
    if let Some(v) = mean.iter().chain(rows.iter().flatten()).find(|v| !v.is_finite()) {
        return Err(format!("reconstruct returned the non-finite value {v}"));
    }
    let dot = |a: &[f64], b: &[f64]| a.iter().zip(b).map(|(a, b)| a * b).sum::<f64>();
    for i in 0..k {
        for j in 0..=i {
            let d = dot(&rows[i], &rows[j]);
            let expect = if i == j { 1.0 } else { 0.0 };
            if (d - expect).abs() > ORTHONORMAL_TOLERANCE {
                return Err(format!(
                    "components {j} and {i} have inner product {d}, not {expect}: the model stores a basis as a mean and orthonormal components"
                ));
            }
        }
    }
    for x in samples.iter_rows().take(8) {
        let ours = basis.project(x).map_err(|e| e.to_string())?;
        if ours.len() != k {
            return Err(format!(
                "project gave {} coefficients for one sample and {k} for another",
                ours.len()
            ));
        }
        let centred: Vec<f64> = x.iter().zip(&mean).map(|(x, m)| x - m).collect();
        let scale = 1.0 + dot(&centred, &centred).sqrt();
        for (i, (row, &c)) in rows.iter().zip(&ours).enumerate() {
            let expected = dot(row, &centred);
            if (expected - c).abs() > 1e-6 * scale {
                return Err(format!(
                    "project gives coefficient {i} = {c}, the orthogonal projection onto component {i} {expected}: project must be the inverse of reconstruct"
                ));
            }
        }
    }
    // Modified Gram–Schmidt: already orthonormal to 1e-6, now to rounding.
    for i in 0..k {
        for j in 0..i {
            let d = dot(&rows[i], &rows[j]);
            let (head, tail) = rows.split_at_mut(i);
            tail[0].iter_mut().zip(&head[j]).for_each(|(a, b)| *a -= d * b);
        }
        let norm = dot(&rows[i], &rows[i]).sqrt();
        rows[i].iter_mut().for_each(|v| *v /= norm);
    }
    let mut variance = vec![0.0; k];
    let mut total = 0.0;
    for x in samples.iter_rows() {
        let centred: Vec<f64> = x.iter().zip(&mean).map(|(x, m)| x - m).collect();
        total += dot(&centred, &centred);
        variance.iter_mut().zip(&rows).for_each(|(v, row)| *v += dot(row, &centred).powi(2));
    }
    let denominator = n.saturating_sub(1).max(1) as f64;
    let mut order: Vec<usize> = (0..k).collect();
    order.sort_by(|&a, &b| variance[b].total_cmp(&variance[a]).then(a.cmp(&b)));
    let sorted: Vec<Vec<f64>> = order.iter().map(|&i| rows[i].clone()).collect();
    let parts = PcaParts {
        mean,
        components: Matrix::from_rows(&sorted),
        explained_variance: order.iter().map(|&i| variance[i] / denominator).collect(),
        total_variance: total / denominator,
        samples: n,
    };
    Pca::try_from(parts).map_err(|e| e.to_string())
}

/// A custom stage's error as the facade carries it: its message.
#[derive(Debug)]
pub(crate) struct StageMessage(String);

impl std::fmt::Display for StageMessage {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for StageMessage {}

/// A unit selector with its error type erased (so a synthesizer can hold any).
pub(crate) type BoxedSelector<'m> = Box<dyn UnitSelector<Error = StageMessage> + Send + Sync + 'm>;

struct Erased<U>(U);

impl<U: UnitSelector> UnitSelector for Erased<U> {
    type Error = StageMessage;

    fn select(
        &self,
        slots: &[Vec<triseme_core::LatticeNode<'_>>],
        cost: &dyn triseme_core::ConcatenationCost,
    ) -> Result<Vec<usize>, StageMessage> {
        self.0.select(slots, cost).map_err(|e| StageMessage(e.to_string()))
    }
}

/// `unit_selector`, boxed with its error type erased.
pub(crate) fn boxed_selector<'m, U: UnitSelector + Send + Sync + 'm>(unit_selector: U) -> BoxedSelector<'m> {
    Box::new(Erased(unit_selector))
}

/// The swapped stages of one build (`None`: the default stage).
#[derive(Default)]
pub(crate) struct Stages<'s> {
    pub(crate) registration: Option<(String, Box<dyn RegisterFrames + Sync + 's>)>,
    pub(crate) face_basis: Option<(String, Box<dyn FitStoredBasis + Sync + 's>)>,
    pub(crate) lip_basis: Option<(String, Box<dyn FitStoredBasis + Sync + 's>)>,
    pub(crate) embedding: Option<(String, Box<dyn FitEmbedding + Sync + 's>)>,
    pub(crate) coder: Option<(String, Box<dyn CodeVisemes + Sync + 's>)>,
    /// The most bytes of registered face-region rows the build keeps between its passes
    /// (`None`: [`crate::build`]'s default, 1 GiB); see [`Builder::face_rows_budget`].
    pub(crate) face_rows_budget: Option<usize>,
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
            .field("registration", &self.stages.registration.as_ref().map(|(n, _)| n))
            .field("face_basis", &self.stages.face_basis.as_ref().map(|(n, _)| n))
            .field("lip_basis", &self.stages.lip_basis.as_ref().map(|(n, _)| n))
            .field("embedding", &self.stages.embedding.as_ref().map(|(n, _)| n))
            .field("viseme_coder", &self.stages.coder.as_ref().map(|(n, _)| n))
            .field("face_rows_budget", &self.stages.face_rows_budget)
            .finish_non_exhaustive()
    }
}

impl<'s> Builder<'s> {
    /// The default build under `config`.
    pub fn new(config: &'s BuildConfig) -> Builder<'s> {
        Builder { config, stages: Stages::default() }
    }

    /// Aligns every utterance with `registration` instead of the similarity registrar: its
    /// frames (in the model's pixel-like reference frame, the corpus coordinates times
    /// `corpus.coordinate_scale`) feed the mean face, both bases and the triphone database. Its
    /// [`Registered::unfilled`] frames leave their utterance out, as the default's do. The model
    /// keeps the default registrar (fitted on the same corpus) to map output back to the
    /// corpus's convention.
    pub fn registration<R: Registration + Sync + 's>(mut self, name: &str, registration: R) -> Builder<'s> {
        self.stages.registration = Some((name.to_owned(), Box::new(registration)));
        self
    }

    /// Fits the face model with `fitter` instead of PCA, on the same samples (every m-th valid
    /// frame's face region) and with the same component budget (`pca.components`). The basis
    /// is stored as data in [`Model::face_pca`]: see the module docs.
    pub fn face_basis<F: FitBasis + Sync + 's>(mut self, name: &str, fitter: F) -> Builder<'s> {
        self.stages.face_basis = Some((name.to_owned(), Box::new(fitter)));
        self
    }

    /// Fits the lip model (the input of thinning and the embedding) with `fitter` instead of
    /// PCA, on every frame of the usable utterances and with `pca.lip_components`; stored in
    /// [`Model::lip_pca`] as for [`Builder::face_basis`].
    pub fn lip_basis<F: FitBasis + Sync + 's>(mut self, name: &str, fitter: F) -> Builder<'s> {
        self.stages.lip_basis = Some((name.to_owned(), Box::new(fitter)));
        self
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

    /// Keeps the registered face-region rows (4 bytes per coordinate) between the build's
    /// passes only when they take at most `bytes` (default 1 GiB, GRID's 500 utterances take
    /// 95 MB); above it the face PCA registers the corpus twice more instead, once for the
    /// fit's samples and once for the projection. The model is the same either way; only the
    /// time (the extra passes) and the peak memory (the rows) differ.
    pub fn face_rows_budget(mut self, bytes: usize) -> Builder<'s> {
        self.stages.face_rows_budget = Some(bytes);
        self
    }

    /// Builds a model from `corpus`.
    pub fn build(&self, corpus: &Corpus, progress: &dyn Progress) -> Result<(Model, BuildReport), Error> {
        crate::build::build_with(corpus, self.config, &self.stages, progress)
    }

    /// Builds a model from `source`, read utterance by utterance (see [`crate::source`]).
    pub fn build_source(
        &self,
        source: &dyn CorpusSource,
        progress: &dyn Progress,
    ) -> Result<(Model, BuildReport), Error> {
        crate::build::build_with(source, self.config, &self.stages, progress)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `x = mean + Σ cᵢ·scale·eᵢ` over the first `k` axes, projected by `project_scale`.
    struct Axes {
        k: usize,
        scale: f64,
        project_scale: f64,
    }

    impl LinearBasis for Axes {
        type Error = std::io::Error;

        fn project(&self, x: &[f64]) -> Result<Vec<f64>, std::io::Error> {
            Ok(x[..self.k].iter().map(|v| (v - 1.0) * self.project_scale).collect())
        }

        fn reconstruct(&self, c: &[f64]) -> Result<Vec<f64>, std::io::Error> {
            let mut out = vec![1.0; 4];
            out.iter_mut().zip(c).for_each(|(o, c)| *o += c * self.scale);
            Ok(out)
        }
    }

    fn samples() -> Matrix {
        Matrix::from_rows(&[[1.0, 3.0, 1.0, 1.0], [2.0, 1.0, 1.0, 1.0], [1.0, 1.0, 0.0, 1.0]])
    }

    #[test]
    fn a_basis_is_stored_by_variance_and_a_skewed_one_is_refused() {
        let pca = store_basis(&Axes { k: 2, scale: 1.0, project_scale: 1.0 }, &samples(), 2).unwrap();
        assert_eq!(pca.mean(), &[1.0; 4]);
        // About the mean 1 the samples vary more along the second axis (4) than the first (1):
        // the second is stored first.
        assert_eq!(pca.component(0), &[0.0, 1.0, 0.0, 0.0]);
        assert_eq!(pca.component(1), &[1.0, 0.0, 0.0, 0.0]);
        assert_eq!(pca.explained_variance(), &[2.0, 0.5]);
        assert_eq!(pca.total_variance(), 3.0);
        let e = store_basis(&Axes { k: 2, scale: 2.0, project_scale: 0.5 }, &samples(), 2).unwrap_err();
        assert!(e.contains("orthonormal"), "{e}");
        let e = store_basis(&Axes { k: 2, scale: 1.0, project_scale: 2.0 }, &samples(), 2).unwrap_err();
        assert!(e.contains("inverse of reconstruct"), "{e}");
        let e = store_basis(&Axes { k: 3, scale: 1.0, project_scale: 1.0 }, &samples(), 2).unwrap_err();
        assert!(e.contains("3 coefficients"), "{e}");
    }

    /// Returns a fixed registration, whatever the sequence.
    struct Fixed(Registered);

    impl Registration for Fixed {
        type Error = std::io::Error;

        fn register(&self, _: &LandmarkSeq) -> Result<Registered, std::io::Error> {
            Ok(self.0.clone())
        }
    }

    #[test]
    fn a_registration_of_the_wrong_shape_or_with_unlisted_gaps_is_refused() {
        let seq = LandmarkSeq::new(3, 2, vec![0.5; 18]).unwrap();
        let ok = Registered {
            frames: seq.clone(),
            poses: vec![Some(triseme_core::Pose::IDENTITY); 3],
            filled: Vec::new(),
            unfilled: Vec::new(),
            outliers: Vec::new(),
        };
        assert_eq!(Fixed(ok.clone()).register_frames(&seq).unwrap(), ok);
        let refused = |r: Registered| Fixed(r).register_frames(&seq).unwrap_err();
        let short = Registered { frames: LandmarkSeq::new(2, 2, vec![0.5; 12]).unwrap(), ..ok.clone() };
        assert!(refused(short).contains("2 frames of 2 points for 3 frames"));
        let poses = Registered { poses: vec![None; 2], ..ok.clone() };
        assert!(refused(poses).contains("2 poses for 3 frames"));
        let beyond = Registered { filled: vec![3], ..ok.clone() };
        assert!(refused(beyond).contains("frame 3 of a 3-frame sequence"));
        let mut data = vec![0.5; 18];
        data[7] = f32::NAN;
        let gap = Registered { frames: LandmarkSeq::new(3, 2, data).unwrap(), ..ok.clone() };
        let e = refused(gap.clone());
        assert!(e.contains("frame 1 holds NaN"), "{e}");
        // Listed as unfilled, the same gap is the registration's to report.
        let listed = Registered { unfilled: vec![1], ..gap };
        assert!(Fixed(listed).register_frames(&seq).is_ok());
    }
}
