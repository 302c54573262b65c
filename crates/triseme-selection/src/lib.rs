//! Triphone selection (Bargmann, Blanz & Seidel, §6 "Sentence Generation", eq. (3), Fig. 8–9):
//! the triphone database of a corpus, candidate lists under a substitution rule, the
//! concatenation cost, and the exact shortest path through the candidate lattice.
//!
//! Owns:
//!
//! * [`TriphoneDb`]: every ⟨prev, centre, next⟩ occurrence of every [`UtteranceTrack`]
//!   (alignment + `T × k` coefficient trajectory, stored once per utterance), each
//!   [`TriphoneEntry`] with its phone spans, frame range, centre frame, and the centre viseme's
//!   position and unit tangent; plus the [`TriphoneIndex`] for lookup. Timing convention in
//!   [`timing`].
//! * [`candidates()`] / [`CostTable`]: the entries a rule accepts for a target, each with its θ,
//!   found through the index, with a fallback ladder ([`Tier`]) that never returns an empty list.
//! * [`NegativeCosine`] (the paper's `φ = −cos α`, α defined precisely there) and
//!   [`CosineWithDistance`], behind core's [`triseme_core::ConcatenationCost`].
//! * [`shortest_path`]: exact minimum of `Σ θ + Σ φ`, with exact pruning proved in [`lattice`],
//!   and [`shortest_path_negative_cosine`], the same search with a bulk kernel for the default
//!   cost; [`Selector`] ties it all together.
//!
//! Design choice: selection is a pure function of plain data. Rules arrive as
//! `&dyn SubstitutionRule` and costs as `&dyn ConcatenationCost`; this crate knows nothing
//! about quartets, vertices or files, and depends on `triseme-core` alone. Only the utterances
//! are serialised; everything derived (entries, tangents, index) is rebuilt by the same code on
//! load, so a model bundle cannot carry an inconsistent database.

mod candidates;
mod concat;
mod db;
mod error;
pub mod incremental;
mod index;
pub mod lattice;
mod select;
/// The frame-timing convention; its one implementation lives in `triseme-util`.
pub use triseme_util::timing;

pub use candidates::{Candidate, CandidateOptions, CostTable, Tier, Unit, candidates};
pub use concat::{CosineWithDistance, NegativeCosine};
pub use db::{EntryId, PhoneSpans, TriphoneDb, TriphoneEntry, UtteranceId, UtteranceTrack};
pub use error::SelectionError;
pub use incremental::FixedLag;
pub use index::TriphoneIndex;
pub use lattice::{Node, Path, SearchOptions, SearchStats, shortest_path, shortest_path_negative_cosine};
pub use select::{SelectOptions, SelectedSlot, Selection, Selector};
