//! The paper's figures of a triseme model, and line plots for evaluation, as PNG or SVG:
//!
//! | figure | paper | type |
//! |---|---|---|
//! | LLE manifold coloured by phoneme class, with the star axes | Fig. 3 | [`ManifoldFigure`] |
//! | viseme clusters of chosen phonemes | Fig. 5 | [`ClusterFigure`] |
//! | decay curve of thinning | Fig. 4, right | [`DecayFigure`] |
//! | per-axis spreads behind the quartets | Fig. 6 | [`SpreadFigure`] |
//! | PCA trajectories of triphones sharing a centre phoneme | Fig. 2 | [`TrajectoryFigure`] |
//! | substitution graph (Hasse diagram), layered | Fig. 7 | [`GraphFigure`] |
//! | curves over time (e.g. lip opening, synthesis vs truth) | — | [`LineFigure`] |
//!
//! Design choice: every figure is plain data with public fields (matrices, labels, numbers — no
//! model types), and one drawing routine per figure serves both formats through the
//! [`Figure`] trait (`render(Format::Png | Format::Svg)`, `save`, `save_both`). Text uses a
//! bundled DejaVu Sans registered with plotters' `ab_glyph` backend, so rendering needs no
//! fontconfig and no system fonts, and the same data give the same bytes.
//!
//! ```
//! use triseme_plots::{Figure, Format, LineFigure, Series};
//!
//! let fig = LineFigure::new("Lip opening", "time (s)", "opening (px)", vec![Series {
//!     name: "synthesis".into(),
//!     points: (0..50).map(|i| (i as f64 / 25.0, (i as f64 / 4.0).sin())).collect(),
//! }]);
//! let svg = String::from_utf8(fig.render(Format::Svg)?)?;
//! assert!(svg.contains("Lip opening"));
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

mod error;
mod figure;
mod figures;
mod font;
mod labels;
mod style;
mod text_boxes;

pub use error::PlotError;
pub use figure::{Figure, Format};
pub use figures::clusters::{ClusterFigure, Highlight};
pub use figures::decay::DecayFigure;
pub use figures::graph::GraphFigure;
pub use figures::lines::{LineFigure, Series};
pub use figures::manifold::{ManifoldFigure, StarLines};
pub use figures::spreads::{SpreadFigure, SpreadRow};
pub use figures::trajectories::{Trajectory, TrajectoryFigure};
pub use style::PointClass;
pub use text_boxes::{TextBox, overlapping_text, text_boxes};
