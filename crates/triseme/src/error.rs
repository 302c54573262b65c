//! The facade's error type: every stage's error, with the context the facade knows.

use crate::bundle::BundleError;
use crate::config::ConfigError;
use crate::corpus::CorpusError;

/// Anything that can go wrong building, loading or using a model.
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
    /// Registration failed.
    #[error("registration: {0}")]
    Registration(#[from] triseme_registration::RegistrationError),
    /// A PCA failed.
    #[error("{stage}: {source}")]
    Pca {
        /// Which PCA (`face PCA`, `lip PCA`).
        stage: &'static str,
        /// The PCA error.
        source: triseme_pca::PcaError,
    },
    /// Thinning or LLE failed.
    #[error("LLE: {0}")]
    Lle(#[from] triseme_lle::LleError),
    /// The viseme model could not be built.
    #[error("viseme model: {0}")]
    VisemeModel(#[from] triseme_viseme_model::VisemeModelError),
    /// A substitution rule could not be built.
    #[error("substitution rule: {0}")]
    Substitution(#[from] triseme_substitution::SubstitutionError),
    /// The triphone database or the selection failed.
    #[error("selection: {0}")]
    Selection(#[from] triseme_selection::SelectionError),
    /// Animation failed.
    #[error("animation: {0}")]
    Animation(#[from] triseme_animation::AnimationError),
    /// The corpus is too small or too degenerate for a step of the build.
    #[error("{0}")]
    Insufficient(String),
}
