//! The one home of triseme's small shared helpers, so that no crate keeps its own copy:
//!
//! - [`atomic`]: atomic file output (temporary file beside the target, then rename), with the
//!   registry of writes in progress that the CLI's signal handler cleans up;
//! - [`timing`]: the frame-timing convention (frame `f` is sampled at its centre `(f + 0.5)/fps`);
//! - [`stats`]: median, quantile, mean, dot product, Pearson correlation.
//!
//! Design choice: a leaf crate that depends on no triseme crate (only `tempfile`), so every
//! stage crate may use it without breaking the layering rule (`.ci/check-layers`: a stage crate
//! depends on `triseme-core` and `triseme-util` only), and the xtask may use it without
//! compiling faer.

pub mod atomic;
pub mod stats;
pub mod timing;
