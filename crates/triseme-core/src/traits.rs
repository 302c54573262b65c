//! The stage traits: the narrow seams between the pipeline's stages.
//!
//! Each trait has one or two required methods; everything else is provided. A stage crate
//! implements one of these and depends on nothing but `triseme-core`, so a developer can swap
//! a registration, an embedding, a substitution rule or a selector without touching the rest.
//! Errors are associated types: each implementation keeps its own `thiserror` enum, and every
//! method that can fail on its input returns a `Result` (no NaN or panic as an error channel).

use std::collections::BTreeMap;
use std::io::Write;

use serde::{Deserialize, Serialize};

use crate::{Alignment, LandmarkSeq, Matrix, Phoneme, Triphone, VisemeTable};

/// The error bound every stage error satisfies (so the CLI can wrap it in `anyhow`).
pub trait StageError: std::error::Error + Send + Sync + 'static {}
impl<T: std::error::Error + Send + Sync + 'static> StageError for T {}

/// A similarity transform that maps a recorded frame onto the reference:
/// `aligned = scale · rotation · recorded + translation`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Pose {
    /// Proper rotation (determinant +1), row-major.
    pub rotation: [[f64; 3]; 3],
    /// Translation applied after rotation and scale.
    pub translation: [f64; 3],
    /// Uniform scale (> 0).
    pub scale: f64,
}

impl Pose {
    /// The identity transform.
    pub const IDENTITY: Pose = Pose {
        rotation: [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
        translation: [0.0; 3],
        scale: 1.0,
    };

    /// Applies the transform to one point.
    pub fn apply(&self, p: [f64; 3]) -> [f64; 3] {
        let r = &self.rotation;
        let mut out = [0.0; 3];
        for (i, o) in out.iter_mut().enumerate() {
            *o = self.scale * (r[i][0] * p[0] + r[i][1] * p[1] + r[i][2] * p[2]) + self.translation[i];
        }
        out
    }
}

/// The result of registering one landmark sequence.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Registered {
    /// Frames mapped onto the reference; frames in `unfilled` stay NaN.
    pub frames: LandmarkSeq,
    /// Per-frame head pose (recorded → reference); `None` where the frame was missing.
    pub poses: Vec<Option<Pose>>,
    /// Missing frames that were filled by interpolation.
    pub filled: Vec<usize>,
    /// Missing frames that could not be filled (gap too long, or at an edge with no neighbour).
    pub unfilled: Vec<usize>,
    /// Frames with implausible coordinates (a landmark far outside the face, a head pose that
    /// fits the stable landmarks far worse than the sequence's others), dropped as missing
    /// before gap filling; each is also in `filled` or `unfilled`.
    pub outliers: Vec<usize>,
}

/// Rigid alignment of landmark frames to a common reference (paper §2: "brought into
/// correspondence").
pub trait Registration {
    /// This registration's error type.
    type Error: StageError;
    /// Aligns every frame of `seq` onto the reference, filling short gaps.
    fn register(&self, seq: &LandmarkSeq) -> Result<Registered, Self::Error>;
}

/// A linear model of shape vectors (PCA is one implementation): coefficients ↔ vectors.
pub trait LinearBasis {
    /// This basis's error type (a vector of the wrong length, a non-finite value).
    type Error: StageError;
    /// The coefficients of shape vector `x`.
    fn project(&self, x: &[f64]) -> Result<Vec<f64>, Self::Error>;
    /// The shape vector with coefficients `coefficients`.
    fn reconstruct(&self, coefficients: &[f64]) -> Result<Vec<f64>, Self::Error>;

    /// The shape vectors of every row of `coefficients`, one after another (`rows × length`):
    /// by default [`LinearBasis::reconstruct`] row by row; a basis may compute them together
    /// (e.g. reading its components once per block of rows), with the same values.
    fn reconstruct_rows(&self, coefficients: &crate::Matrix) -> Result<Vec<f64>, Self::Error> {
        let mut out = Vec::new();
        for row in coefficients.iter_rows() {
            out.extend(self.reconstruct(row)?);
        }
        Ok(out)
    }

    /// `(coefficients, vector length)` when the basis knows them, so callers can check
    /// shapes before projecting or reconstructing.
    fn dims(&self) -> Option<(usize, usize)> {
        None
    }
}

/// Fits a [`LinearBasis`] to sample shape vectors (PCA is one such fitter).
pub trait FitBasis {
    /// The fitted basis.
    type Basis: LinearBasis;
    /// This fitter's error type.
    type Error: StageError;
    /// Fits a basis of at most `components` coefficients to `samples` (one shape vector per
    /// row).
    fn fit(&self, samples: &Matrix, components: usize) -> Result<Self::Basis, Self::Error>;
}

/// A fitted embedding: coordinates of its training points, and a map for new points.
pub trait Embedded {
    /// This embedding's error type for placing a point (wrong length, non-finite values).
    type Error: StageError;
    /// One row of embedding coordinates per training point.
    fn coordinates(&self) -> &Matrix;
    /// Embedding coordinates of a point that was not in the training set (out of sample).
    fn place(&self, point: &[f64]) -> Result<Vec<f64>, Self::Error>;
}

/// A (possibly nonlinear) dimension reduction: LLE in the paper, PCA as its comparison.
pub trait Embedding {
    /// The fitted embedding.
    type Embedded: Embedded;
    /// This embedding's error type.
    type Error: StageError;
    /// Fits the embedding to `points` (one row per sample).
    fn fit(&self, points: &Matrix) -> Result<Self::Embedded, Self::Error>;
}

/// Turns viseme samples (per phoneme, one row per occurrence, in embedding coordinates) into a
/// phoneme → quartet table (paper §4, Table 1).
pub trait VisemeCoder {
    /// This coder's error type.
    type Error: StageError;
    /// Codes every phoneme that has samples.
    fn code(&self, samples: &BTreeMap<Phoneme, Matrix>) -> Result<VisemeTable, Self::Error>;
}

/// Which visemes may stand in for which, and at what cost (paper §5).
pub trait SubstitutionRule {
    /// Cost of showing a `candidate` viseme where `desired` was asked for, or `None` when the
    /// candidate is not a valid substitute. An exact match costs 0.
    fn viseme_cost(&self, desired: Phoneme, candidate: Phoneme) -> Option<f64>;

    /// Cost of a whole triphone: the sum of the three viseme costs, with the centre's cost
    /// squared (the paper penalises substituting the central viseme).
    fn triphone_cost(&self, desired: &Triphone, candidate: &Triphone) -> Option<f64> {
        let prev = self.viseme_cost(desired.prev, candidate.prev)?;
        let centre = self.viseme_cost(desired.centre, candidate.centre)?;
        let next = self.viseme_cost(desired.next, candidate.next)?;
        Some(prev + centre * centre + next)
    }
}

impl<R: SubstitutionRule + ?Sized> SubstitutionRule for &R {
    fn viseme_cost(&self, desired: Phoneme, candidate: Phoneme) -> Option<f64> {
        (**self).viseme_cost(desired, candidate)
    }
}

impl<R: SubstitutionRule + ?Sized> SubstitutionRule for Box<R> {
    fn viseme_cost(&self, desired: Phoneme, candidate: Phoneme) -> Option<f64> {
        (**self).viseme_cost(desired, candidate)
    }
}

/// Where two chosen triphones meet: the centre viseme's position in coefficient space and the
/// trajectory's tangent there.
#[derive(Debug, Clone, Copy)]
pub struct JoinPoint<'a> {
    /// Coefficients at the centre viseme.
    pub position: &'a [f64],
    /// Tangent of the triphone's trajectory at the centre viseme.
    pub tangent: &'a [f64],
}

/// Cost of concatenating two consecutive candidates (paper §6: `φ = −cos α`).
pub trait ConcatenationCost {
    /// Cost of going from the centre of `from` to the centre of `to`.
    fn cost(&self, from: JoinPoint<'_>, to: JoinPoint<'_>) -> f64;

    /// The width `max − min` of the values [`ConcatenationCost::cost`] can take, if bounded
    /// (2 for `−cos α`). A selector may use it to prune candidates exactly: a partial path
    /// more than this much worse than the best one into the same slot can never be optimal.
    fn range(&self) -> Option<f64> {
        None
    }
}

/// One candidate of a lattice slot, as a [`UnitSelector`] sees it: its substitution cost θ and
/// where it joins its neighbours.
#[derive(Debug, Clone, Copy)]
pub struct LatticeNode<'a> {
    /// Substitution cost θ.
    pub theta: f64,
    /// Where the candidate joins its neighbours.
    pub join: JoinPoint<'a>,
}

/// Chooses one candidate per slot of a lattice (paper §6: the shortest path under
/// `Σ θ + Σ φ`; a selector may search differently, e.g. greedily or under a beam).
pub trait UnitSelector {
    /// This selector's error type.
    type Error: StageError;
    /// One index into each slot of `slots` (every slot has at least one candidate, sorted by
    /// θ); `cost` is the concatenation cost φ between consecutive slots' choices.
    fn select(
        &self,
        slots: &[Vec<LatticeNode<'_>>],
        cost: &dyn ConcatenationCost,
    ) -> Result<Vec<usize>, Self::Error>;
}

/// A synthesised animation.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Animation {
    /// Frames per second.
    pub fps: f64,
    /// Vertex / landmark positions per frame.
    pub frames: LandmarkSeq,
    /// Model coefficients per frame (`T × k`), when the animation came from a linear model.
    pub coefficients: Option<Matrix>,
}

/// Writes an animation in some file format.
pub trait Exporter {
    /// This exporter's error type.
    type Error: StageError;
    /// Writes `animation` to `out`.
    fn export(&self, animation: &Animation, out: &mut dyn Write) -> Result<(), Self::Error>;
}

/// Mono audio samples in `[-1, 1]`.
#[derive(Debug, Clone, PartialEq)]
pub struct AudioClip {
    /// Samples per second.
    pub sample_rate: u32,
    /// Mono samples.
    pub samples: Vec<f32>,
}

/// Finds the phone timing of a known transcript in audio (forced alignment).
pub trait Aligner {
    /// This aligner's error type.
    type Error: StageError;
    /// Aligns `transcript` (words separated by spaces) to `audio`.
    fn align(&self, audio: &AudioClip, transcript: &str) -> Result<Alignment, Self::Error>;
}
