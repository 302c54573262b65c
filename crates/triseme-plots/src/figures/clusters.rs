//! Fig. 5: viseme clusters of chosen phonemes over the whole manifold.

use plotters::coord::Shift;
use plotters::prelude::*;
use triseme_core::Matrix;

use crate::PlotError;
use crate::figure::{DrawError, Figure, pair_panel, panels, sealed::Draw};
use crate::style::{Check, GREY, LEGEND_HEIGHT, LegendMark, SUCCEEDING, bounds, legend, title_style};

/// One highlighted cluster: the viseme samples of one phoneme.
#[derive(Debug, Clone, PartialEq)]
pub struct Highlight {
    /// Panel caption, e.g. `"EH 2023"`.
    pub label: String,
    /// The samples, `n × d` in the same embedding as the background.
    pub points: Matrix,
}

/// Viseme clusters (the paper's Fig. 5): one panel per chosen phoneme, every embedded point in
/// grey and that phoneme's viseme samples (the first frame of each occurrence) as red squares,
/// all panels on the same axes.
#[derive(Debug, Clone, PartialEq)]
pub struct ClusterFigure {
    /// Title on top.
    pub title: String,
    /// All embedded points, `N × d`, drawn grey.
    pub background: Matrix,
    /// The clusters to highlight, one panel each.
    pub clusters: Vec<Highlight>,
    /// The 0-based dimensions shown (x, y).
    pub pair: (usize, usize),
    /// Axis name prefix.
    pub axis_prefix: String,
    /// Image size in pixels.
    pub size: (u32, u32),
}

impl ClusterFigure {
    /// Dimensions (0, 1), 1000 × 900 pixels.
    pub fn new(title: impl Into<String>, background: Matrix, clusters: Vec<Highlight>) -> ClusterFigure {
        ClusterFigure {
            title: title.into(),
            background,
            clusters,
            pair: (0, 1),
            axis_prefix: "LLE".into(),
            size: (1000, 900),
        }
    }
}

impl Figure for ClusterFigure {
    fn title(&self) -> &str {
        &self.title
    }

    fn size(&self) -> (u32, u32) {
        self.size
    }
}

impl Draw for ClusterFigure {
    fn validate(&self) -> Result<(), PlotError> {
        let c = Check { figure: &self.title };
        c.non_empty("background", self.background.rows())?;
        c.non_empty("clusters", self.clusters.len())?;
        let d = self.background.cols();
        c.dim("pair", self.pair.0, d)?;
        c.dim("pair", self.pair.1, d)?;
        c.matrix("background", &self.background)?;
        for h in &self.clusters {
            c.length(&format!("cluster {:?} columns", h.label), d, h.points.cols())?;
            c.matrix(&format!("cluster {:?}", h.label), &h.points)?;
        }
        Ok(())
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), DrawError> {
        let body = root.titled(&self.title, title_style())?;
        let (_, h) = body.dim_in_pixel();
        let (body, legend_area) = body.split_vertically(h.saturating_sub(LEGEND_HEIGHT));
        let (i, j) = self.pair;
        let all =
            || self.background.iter_rows().chain(self.clusters.iter().flat_map(|h| h.points.iter_rows()));
        let (x0, x1) = bounds(all().map(|r| r[i])).unwrap_or((0.0, 1.0));
        let (y0, y1) = bounds(all().map(|r| r[j])).unwrap_or((0.0, 1.0));
        for (area, cluster) in panels(&body, self.clusters.len()).iter().zip(&self.clusters) {
            let caption = format!("{} ({} samples)", cluster.label, cluster.points.rows());
            let mut chart = pair_panel(area, caption, (&self.axis_prefix, i, j), (x0, x1), (y0, y1), 50)?;
            chart.draw_series(
                self.background.iter_rows().map(|p| Circle::new((p[i], p[j]), 1, GREY.filled())),
            )?;
            chart.draw_series(cluster.points.iter_rows().map(|p| {
                EmptyElement::at((p[i], p[j]))
                    + Rectangle::new([(-3, -3), (3, 3)], SUCCEEDING.filled())
                    + Rectangle::new([(-3, -3), (3, 3)], BLACK.stroke_width(1))
            }))?;
        }
        let entries = [
            (format!("all points ({})", self.background.rows()), LegendMark::Dot(GREY)),
            ("viseme samples of the phoneme".to_string(), LegendMark::Square(SUCCEEDING)),
        ];
        legend(&legend_area, &entries)
    }
}
