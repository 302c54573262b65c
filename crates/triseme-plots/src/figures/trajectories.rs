//! Fig. 2: PCA trajectories of triphones that share a centre phoneme.

use plotters::coord::Shift;
use plotters::prelude::*;
use triseme_core::Matrix;

use crate::PlotError;
use crate::figure::{DrawError, Figure, pair_panel, panels, sealed::Draw};
use crate::style::{
    Check, LEGEND_HEIGHT, LegendMark, PRECEDING, SUCCEEDING, bounds, caption_style, legend, padded, tick,
    title_style,
};

/// One triphone occurrence's path through PCA space.
#[derive(Debug, Clone, PartialEq)]
pub struct Trajectory {
    /// E.g. `"⟨B,EH,T⟩ bbal7s"` (not drawn; kept for callers and errors).
    pub label: String,
    /// Frames × PCA coefficients.
    pub points: Matrix,
    /// The row of the centre phoneme's first frame: rows up to it are the coarticulation path
    /// from the preceding phoneme (blue), rows from it on the path to the succeeding one (red).
    pub centre_start: usize,
}

/// PCA trajectories of triphones sharing a centre phoneme (the paper's Fig. 2): one panel per
/// pair of PCA dimensions, each trajectory blue before and red after the centre phoneme's first
/// frame, which is marked with a black dot.
#[derive(Debug, Clone, PartialEq)]
pub struct TrajectoryFigure {
    /// Title on top.
    pub title: String,
    /// The centre phoneme's label, for the legend.
    pub centre: String,
    /// The trajectories.
    pub trajectories: Vec<Trajectory>,
    /// 0-based dimension pairs, one panel each.
    pub pairs: Vec<(usize, usize)>,
    /// Axis name prefix.
    pub axis_prefix: String,
    /// Image size in pixels.
    pub size: (u32, u32),
    /// One small panel per trajectory (its label as the caption, the first pair of `pairs`,
    /// the same axis ranges in every panel) instead of all of them overlaid in each pair's
    /// panel, which turns into a tangle beyond a few trajectories.
    pub small_multiples: bool,
}

impl TrajectoryFigure {
    /// Pairs (0,1), (0,2), (1,2) of the first three PCA dimensions (those that exist), in one
    /// row 460 pixels high.
    pub fn new(
        title: impl Into<String>,
        centre: impl Into<String>,
        trajectories: Vec<Trajectory>,
    ) -> TrajectoryFigure {
        let dims = trajectories.first().map_or(0, |t| t.points.cols());
        let pairs: Vec<(usize, usize)> =
            [(0, 1), (0, 2), (1, 2)].into_iter().filter(|&(_, j)| j < dims).collect();
        let width = 100 + 360 * pairs.len().max(1) as u32;
        TrajectoryFigure {
            title: title.into(),
            centre: centre.into(),
            trajectories,
            pairs,
            axis_prefix: "PCA".into(),
            size: (width, 460),
            small_multiples: false,
        }
    }
}

impl Figure for TrajectoryFigure {
    fn title(&self) -> &str {
        &self.title
    }

    fn size(&self) -> (u32, u32) {
        self.size
    }
}

impl Draw for TrajectoryFigure {
    fn validate(&self) -> Result<(), PlotError> {
        let c = Check { figure: &self.title };
        c.non_empty("trajectories", self.trajectories.len())?;
        c.non_empty("pairs", self.pairs.len())?;
        let dims = self.trajectories[0].points.cols();
        for (k, &(i, j)) in self.pairs.iter().enumerate() {
            c.dim(&format!("pairs[{k}]"), i, dims)?;
            c.dim(&format!("pairs[{k}]"), j, dims)?;
        }
        for t in &self.trajectories {
            c.non_empty(&format!("trajectory {:?}", t.label), t.points.rows())?;
            c.length(&format!("trajectory {:?} columns", t.label), dims, t.points.cols())?;
            if t.centre_start >= t.points.rows() {
                return Err(PlotError::Length {
                    figure: self.title.clone(),
                    what: format!(
                        "trajectory {:?} (centre_start {} needs more rows)",
                        t.label, t.centre_start
                    ),
                    expected: t.centre_start + 1,
                    actual: t.points.rows(),
                });
            }
            c.matrix(&format!("trajectory {:?}", t.label), &t.points)?;
        }
        Ok(())
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), DrawError> {
        let body = root.titled(&self.title, title_style())?;
        let (_, h) = body.dim_in_pixel();
        let (body, legend_area) = body.split_vertically(h.saturating_sub(LEGEND_HEIGHT));
        let rows = || self.trajectories.iter().flat_map(|t| t.points.iter_rows());
        if self.small_multiples {
            self.draw_small_multiples(&body)?;
            return legend(&legend_area, &self.legend_entries());
        }
        for (area, &(i, j)) in panels(&body, self.pairs.len()).iter().zip(&self.pairs) {
            let (x0, x1) = bounds(rows().map(|r| r[i])).unwrap_or((0.0, 1.0));
            let (y0, y1) = bounds(rows().map(|r| r[j])).unwrap_or((0.0, 1.0));
            let p = self.axis_prefix.as_str();
            let caption = format!("{p} {} vs {p} {}", j + 1, i + 1);
            let mut chart = pair_panel(area, caption, (p, i, j), (x0, x1), (y0, y1), 56)?;
            for t in &self.trajectories {
                let xy = |r: usize| (t.points.get(r, i), t.points.get(r, j));
                let s = t.centre_start;
                chart.draw_series(LineSeries::new((0..=s).map(xy), PRECEDING.mix(0.8).stroke_width(2)))?;
                chart.draw_series(LineSeries::new(
                    (s..t.points.rows()).map(xy),
                    SUCCEEDING.mix(0.8).stroke_width(2),
                ))?;
            }
            chart.draw_series(self.trajectories.iter().map(|t| {
                Circle::new(
                    (t.points.get(t.centre_start, i), t.points.get(t.centre_start, j)),
                    4,
                    BLACK.filled(),
                )
            }))?;
        }
        legend(&legend_area, &self.legend_entries())
    }
}

impl TrajectoryFigure {
    fn legend_entries(&self) -> [(String, LegendMark); 3] {
        [
            ("from the preceding phoneme".to_string(), LegendMark::Line(PRECEDING)),
            ("to the succeeding phoneme".to_string(), LegendMark::Line(SUCCEEDING)),
            (
                format!("first frame of {} ({} triphones)", self.centre, self.trajectories.len()),
                LegendMark::Dot(BLACK),
            ),
        ]
    }

    fn draw_small_multiples<DB: DrawingBackend>(
        &self,
        body: &DrawingArea<DB, Shift>,
    ) -> Result<(), DrawError> {
        let (i, j) = self.pairs[0];
        let rows = || self.trajectories.iter().flat_map(|t| t.points.iter_rows());
        let (x0, x1) = bounds(rows().map(|r| r[i])).unwrap_or((0.0, 1.0));
        let (y0, y1) = bounds(rows().map(|r| r[j])).unwrap_or((0.0, 1.0));
        let p = self.axis_prefix.as_str();
        for (area, t) in panels(body, self.trajectories.len()).iter().zip(&self.trajectories) {
            let mut chart = ChartBuilder::on(area)
                .margin(6)
                .caption(t.label.clone(), caption_style())
                .x_label_area_size(30)
                .y_label_area_size(44)
                .build_cartesian_2d(padded(x0, x1), padded(y0, y1))?;
            chart
                .configure_mesh()
                .light_line_style(RGBColor(240, 240, 240))
                .x_labels(4)
                .y_labels(4)
                .x_label_formatter(&|v| tick(*v))
                .y_label_formatter(&|v| tick(*v))
                .x_desc(format!("{p} {}", i + 1))
                .y_desc(format!("{p} {}", j + 1))
                .draw()?;
            let xy = |r: usize| (t.points.get(r, i), t.points.get(r, j));
            let s = t.centre_start;
            chart.draw_series(LineSeries::new((0..=s).map(xy), PRECEDING.stroke_width(2)))?;
            chart.draw_series(LineSeries::new((s..t.points.rows()).map(xy), SUCCEEDING.stroke_width(2)))?;
            chart.draw_series(std::iter::once(Circle::new(xy(s), 4, BLACK.filled())))?;
        }
        Ok(())
    }
}
