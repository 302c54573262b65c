//! Rigid (similarity) registration of landmark frames, gap filling and region masks (paper §2:
//! frames "brought into correspondence").
//!
//! What it owns:
//! * a **reference** for the stable landmarks, fitted by generalised Procrustes analysis over a
//!   whole corpus ([`Registrar::fit_named`]);
//! * **per-frame similarity Procrustes** (rotation, translation, uniform scale, never a
//!   reflection: Umeyama's method with the determinant sign fix) of every frame onto that
//!   reference, keeping each frame's head pose ([`triseme_core::Registered::poses`]);
//! * **gap filling** of missing (NaN) frames within configurable limits, reporting the frames it
//!   could not fill instead of inventing them;
//! * the inverse map back to the corpus's coordinate convention, for exporters;
//! * named **region masks** ([`regions`]) for the MediaPipe FaceMesh topology.
//!
//! Design choice: all shape work happens in approximate pixels. The corpus stores normalised
//! image coordinates (GRID: x/360, y/288, z at x's scale), which distort shape when the two
//! axes scale differently, so a per-axis [`RegistrationConfig::coordinate_scale`] is applied
//! before any fit, and aligned frames are written in the reference's pixel-like frame. The
//! 3×3 SVD is written by hand: this crate has no linear-algebra dependency and knows nothing
//! about PCA or LLE.

// 3×3 linear algebra reads best with explicit indices over several arrays at once.
#![allow(clippy::needless_range_loop)]

mod error;
mod gaps;
pub mod procrustes;
pub mod regions;
mod registrar;

pub use error::RegistrationError;
pub use regions::{Region, RegionSpec};
pub use registrar::{Reference, Registrar, RegistrationConfig};
