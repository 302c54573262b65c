//! Core vocabulary of triseme: the phoneme inventory, timed phone segments and validated
//! alignments, the paper's quartets, plain matrices, and the stage traits through which the
//! pipeline's crates compose.
//!
//! Design choice: this crate knows nothing about files, command lines or linear algebra
//! libraries. Everything here is plain data with validated constructors, so every other crate
//! can depend on it without pulling in heavy dependencies.

mod alignment;
mod labels;
mod matrix;
pub mod mesh;
mod phoneme;
mod quartet;
mod traits;
mod viseme;

pub use alignment::{Alignment, AlignmentError, BOUNDARY_TOLERANCE, PhoneSegment, WordSegment};
pub use labels::{LabelSet, SPOKEN_NOISE_LABELS, is_spoken_noise, sets_accepting};
pub use matrix::{LandmarkSeq, Matrix, ShapeError};
pub use phoneme::{Phoneme, PhonemeClass, PhonemeError, SILENCE_LABELS};
pub use quartet::{Quartet, QuartetError};
pub use traits::{
    Aligner, Animation, AudioClip, ConcatenationCost, Embedded, Embedding, Exporter, FitBasis, JoinPoint,
    LatticeNode, LinearBasis, Pose, Registered, Registration, StageError, SubstitutionRule, UnitSelector,
    VisemeCoder,
};
pub use viseme::{Triphone, VisemeTable};
