//! The stage crates a front end needs beyond the facade's own functions, re-exported so that the
//! CLI (and any other front end) depends on `triseme` alone and reaches no stage crate directly:
//! `formats` (readers, writers, exporters, atomic writes), `animation` (expressions, timelines),
//! `lle` and `pca` (`triseme embed`), `render` (feature `render`: preview conventions),
//! `selection` (the units and join points a custom concatenation cost or test looks at).

pub use triseme_animation as animation;
pub use triseme_formats as formats;
pub use triseme_lle as lle;
pub use triseme_pca as pca;
#[cfg(feature = "render")]
pub use triseme_render as render;
pub use triseme_selection as selection;
