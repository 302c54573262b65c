//! Viseme substitution: which visemes may stand in for which, at what cost, and the paper's
//! substitution graph (Bargmann, Blanz & Seidel, §5 and §7).
//!
//! Owns the rules behind [`triseme_core::SubstitutionRule`]:
//!
//! * [`QuartetRule`], the paper's: a candidate `B` may stand in for the desired `A` when its
//!   quartet is included in `A`'s (`B ⊂ A`, digit-wise ≤), at the cost of the digit
//!   differences, with a small documented tie-breaker between different phonemes that share a
//!   quartet;
//! * [`PcaDistanceRule`], the paper's §7 comparison: Euclidean distance between cluster means,
//!   every pair valid, normalised onto the quartet rule's scale;
//! * [`VisemeClassRule`], Video Rewrite's fixed classes; [`ExactMatchRule`], no substitution;
//! * [`AnyRule`], one of them chosen at run time;
//!
//! plus candidate lists ([`viseme_candidates`], [`triphone_candidates`]) and the
//! [`SubstitutionGraph`] (petgraph) with its Hasse reduction and DOT export.
//!
//! Design choice: a rule is a pure function of two phonemes, built once from plain data (a
//! [`triseme_core::VisemeTable`], a map of mean vectors, lists of phonemes). This crate knows
//! nothing about frames, embeddings or files; every constructor validates its input, so a rule
//! never returns NaN, a negative cost, or 0 for two different phonemes (unless the paper-exact
//! tie-breaker 0 is asked for).

mod any_rule;
mod candidates;
mod class_rule;
mod error;
mod graph;
mod pca_rule;
mod quartet_rule;

pub use any_rule::AnyRule;
pub use candidates::{Candidate, TriphoneCandidate, triphone_candidates, viseme_candidates};
pub use class_rule::{ExactMatchRule, VisemeClassRule};
pub use error::SubstitutionError;
pub use graph::{QuartetNode, SubstitutionGraph};
pub use pca_rule::PcaDistanceRule;
pub use quartet_rule::QuartetRule;
