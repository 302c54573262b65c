//! Deterministic synthetic data for triseme's tests and scaling benchmarks, with known ground
//! truth.
//!
//! Design choice: every generator is a pure function of a plain config struct whose `seed`
//! drives a `ChaCha8Rng`, so the same config gives the same bits on every platform, and a
//! benchmark or a reference fixture can be regenerated instead of stored. Each generator lives
//! in its own module; this file is only the module list.
//!
//! - [`corpus`]: a talking-face corpus (landmark sequences + phone alignments) whose mouth moves
//!   on a star with planted per-phoneme quartets (paper §4, Table 1), for end-to-end tests of the
//!   viseme model.
//! - [`star`]: a star-shaped 8-D point cloud like the paper's lip vectors (paper §3, Fig. 3): a
//!   neutral centre with one-dimensional branches, sampled as a 40 Hz trajectory with noise.

pub mod corpus;
pub mod star;
