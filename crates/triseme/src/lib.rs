//! The triseme facade: composes the stage crates into building a model from a corpus
//! ([`build()`]), synthesising mouth motion for new utterances, and evaluating it.
//!
//! Design choice: this is the only crate that knows every stage. Each stage crate depends on
//! `triseme-core` alone and exchanges plain data with the others through this crate, so a
//! stage can be swapped without touching the rest.

pub mod audio;
pub mod build;
pub mod builder;
pub mod bundle;
pub mod config;
pub mod corpus;
mod error;
pub mod eval;
pub mod export;
#[cfg(feature = "plots")]
pub mod figures;
pub mod guided;
pub mod holdout;
pub mod live;
pub mod model;
#[cfg(feature = "render")]
pub mod preview;
pub mod progress;
pub mod rig;
pub mod source;
pub mod stability;
pub mod stages;
pub mod stream;
pub mod synth;
pub mod text;
pub mod tuning;
pub mod window;

pub use build::{BuildReport, build, build_source};
pub use builder::Builder;
pub use config::BuildConfig;
pub use corpus::{Corpus, Utterance};
pub use error::Error;
pub use model::{Model, QuartetSource};
pub use progress::{Progress, Quiet};
pub use synth::{RuleKind, SynthMode, SynthOptions, Synthesis, Synthesizer};
