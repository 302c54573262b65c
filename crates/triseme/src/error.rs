//! The facade's error type: every stage's error, with the context the facade knows.

use crate::bundle::BundleError;
use crate::config::ConfigError;
use crate::corpus::CorpusError;

/// Anything that can go wrong building, loading or using a model.
///
/// Stage errors are shown with the stage's name as a prefix and are not chained as a
/// `source()`: the message already contains them, and a report prints each cause once.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// The configuration is invalid.
    #[error(transparent)]
    Config(#[from] ConfigError),
    /// The corpus could not be loaded.
    #[error(transparent)]
    Corpus(#[from] CorpusError),
    /// A model bundle could not be read or written.
    #[error(transparent)]
    Bundle(#[from] BundleError),
    /// A file could not be read or written.
    #[error(transparent)]
    Format(#[from] triseme_formats::FormatError),
    /// A custom stage swapped in through [`crate::Builder`] or [`crate::Synthesizer`] failed.
    #[error("{stage} ({name}): {message}")]
    Stage {
        /// Which stage (`registration`, `face basis`, `lip basis`, `embedding`, `viseme coder`,
        /// `unit selector`).
        stage: &'static str,
        /// The name it was given.
        name: String,
        /// Its error message.
        message: String,
    },
    /// Registration failed.
    #[error("registration: {0}")]
    Registration(triseme_registration::RegistrationError),
    /// A PCA failed.
    #[error("{stage}: {error}")]
    Pca {
        /// Which PCA (`face PCA`, `lip PCA`).
        stage: &'static str,
        /// The PCA error.
        error: triseme_pca::PcaError,
    },
    /// Thinning or LLE failed.
    #[error("LLE: {0}")]
    Lle(triseme_lle::LleError),
    /// The viseme model could not be built.
    #[error("viseme model: {0}")]
    VisemeModel(triseme_viseme_model::VisemeModelError),
    /// A substitution rule could not be built.
    #[error("substitution rule: {0}")]
    Substitution(triseme_substitution::SubstitutionError),
    /// The triphone database or the selection failed.
    #[error("selection: {0}")]
    Selection(triseme_selection::SelectionError),
    /// Text could not be turned into timed phones.
    #[error("text: {0}")]
    Lexicon(triseme_lexicon::LexiconError),
    /// Audio could not be read or aligned.
    #[error("audio: {0}")]
    Align(triseme_align::AlignError),
    /// Animation failed.
    #[error("animation: {0}")]
    Animation(triseme_animation::AnimationError),
    /// A learned window predictor failed.
    #[error("window predictor: {0}")]
    Window(triseme_window::WindowError),
    /// The corpus is too small or too degenerate for a step of the build.
    #[error("{0}")]
    Insufficient(String),
    /// Character output (mouth cues, blendshapes, rig retargeting) failed.
    #[error("character output: {0}")]
    Rig(triseme_rig::RigError),
    /// This build lacks a cargo feature the request needs (the message says which, and what
    /// to install).
    #[error("{0}")]
    Unavailable(String),
}

macro_rules! from_stage {
    ($($variant:ident($ty:ty)),* $(,)?) => {
        $(impl From<$ty> for Error {
            fn from(e: $ty) -> Error {
                Error::$variant(e)
            }
        })*
    };
}

from_stage!(
    Registration(triseme_registration::RegistrationError),
    Lle(triseme_lle::LleError),
    VisemeModel(triseme_viseme_model::VisemeModelError),
    Substitution(triseme_substitution::SubstitutionError),
    Selection(triseme_selection::SelectionError),
    Lexicon(triseme_lexicon::LexiconError),
    Align(triseme_align::AlignError),
    Animation(triseme_animation::AnimationError),
    Window(triseme_window::WindowError),
    Rig(triseme_rig::RigError),
);
