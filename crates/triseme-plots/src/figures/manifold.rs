//! Fig. 3: the LLE manifold, coloured by phoneme class, with the star axes.

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use triseme_core::Matrix;

use crate::PlotError;
use crate::figure::{DrawError, Figure, pair_panel, panels, sealed::Draw};
use crate::labels::{Label, Rect, place};
use crate::style::{
    Check, LEGEND_HEIGHT, LegendMark, PointClass, bounds, caption_style, legend, rgb, title_style,
};

/// The star model drawn over the manifold: a line from the centre to each branch extremity.
#[derive(Debug, Clone, PartialEq)]
pub struct StarLines {
    /// The star's centre, one coordinate per embedding dimension.
    pub centre: Vec<f64>,
    /// Each branch's extremity, in the fixed axis order.
    pub extremities: Vec<Vec<f64>>,
    /// A label per extremity (e.g. `"axis 1"` or the phoneme it points to), or empty for
    /// `1, 2, ...`.
    pub labels: Vec<String>,
}

/// The LLE manifold (the paper's Fig. 3): one scatter panel per pair of embedding dimensions,
/// points coloured by phoneme class, the star axes as black lines from the centre.
#[derive(Debug, Clone, PartialEq)]
pub struct ManifoldFigure {
    /// Title on top.
    pub title: String,
    /// Embedded points, `N × d`.
    pub points: Matrix,
    /// The class of each point (`N` entries).
    pub classes: Vec<PointClass>,
    /// The 0-based dimension pairs to show, one panel each (axes are labelled 1-based).
    pub pairs: Vec<(usize, usize)>,
    /// The star axes, if any.
    pub star: Option<StarLines>,
    /// Axis name prefix, e.g. `"LLE"` gives `LLE 1`, `LLE 2`, ...
    pub axis_prefix: String,
    /// Image size in pixels.
    pub size: (u32, u32),
}

impl ManifoldFigure {
    /// A figure of `points` with [`ManifoldFigure::default_pairs`], no star, 1000 × 900 pixels.
    pub fn new(title: impl Into<String>, points: Matrix, classes: Vec<PointClass>) -> ManifoldFigure {
        let pairs = ManifoldFigure::default_pairs(points.cols());
        ManifoldFigure {
            title: title.into(),
            points,
            classes,
            pairs,
            star: None,
            axis_prefix: "LLE".into(),
            size: (1000, 900),
        }
    }

    /// `(0,1), (0,2), (1,2), (2,3)`, keeping those that exist for `dims` dimensions.
    pub fn default_pairs(dims: usize) -> Vec<(usize, usize)> {
        [(0, 1), (0, 2), (1, 2), (2, 3)].into_iter().filter(|&(_, j)| j < dims).collect()
    }
}

impl Figure for ManifoldFigure {
    fn title(&self) -> &str {
        &self.title
    }

    fn size(&self) -> (u32, u32) {
        self.size
    }
}

impl Draw for ManifoldFigure {
    fn validate(&self) -> Result<(), PlotError> {
        let c = Check { figure: &self.title };
        c.non_empty("points", self.points.rows())?;
        c.length("classes", self.points.rows(), self.classes.len())?;
        c.non_empty("pairs", self.pairs.len())?;
        for (k, &(i, j)) in self.pairs.iter().enumerate() {
            c.dim(&format!("pairs[{k}]"), i, self.points.cols())?;
            c.dim(&format!("pairs[{k}]"), j, self.points.cols())?;
        }
        c.matrix("points", &self.points)?;
        if let Some(star) = &self.star {
            c.length("star centre", self.points.cols(), star.centre.len())?;
            c.values("star centre", &star.centre)?;
            for (k, e) in star.extremities.iter().enumerate() {
                c.length(&format!("star extremity {k}"), self.points.cols(), e.len())?;
                c.values(&format!("star extremity {k}"), e)?;
            }
            if !star.labels.is_empty() {
                c.length("star labels", star.extremities.len(), star.labels.len())?;
            }
        }
        Ok(())
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), DrawError> {
        let body = root.titled(&self.title, title_style())?;
        let (_, h) = body.dim_in_pixel();
        let (body, legend_area) = body.split_vertically(h.saturating_sub(LEGEND_HEIGHT));
        let mut order: Vec<usize> = (0..self.points.rows()).collect();
        order.sort_by_key(|&r| (self.classes[r].z_order(), r));
        for (area, &(i, j)) in panels(&body, self.pairs.len()).iter().zip(&self.pairs) {
            let star_i =
                self.star.iter().flat_map(|s| s.extremities.iter().map(|e| e[i]).chain([s.centre[i]]));
            let star_j =
                self.star.iter().flat_map(|s| s.extremities.iter().map(|e| e[j]).chain([s.centre[j]]));
            let (x0, x1) = bounds(self.points.iter_rows().map(|r| r[i]).chain(star_i)).unwrap_or((0.0, 1.0));
            let (y0, y1) = bounds(self.points.iter_rows().map(|r| r[j]).chain(star_j)).unwrap_or((0.0, 1.0));
            let p = self.axis_prefix.as_str();
            let caption = format!("{p} {} vs {p} {}", j + 1, i + 1);
            let mut chart = pair_panel(area, caption, (p, i, j), (x0, x1), (y0, y1), 50)?;
            chart.draw_series(order.iter().map(|&r| {
                let p = self.points.row(r);
                Circle::new((p[i], p[j]), 2, rgb(self.classes[r].colour()).mix(0.75).filled())
            }))?;
            if let Some(star) = &self.star {
                let c = (star.centre[i], star.centre[j]);
                let tips: Vec<(f64, f64)> = star.extremities.iter().map(|e| (e[i], e[j])).collect();
                for &tip in &tips {
                    chart.draw_series(std::iter::once(PathElement::new(
                        vec![c, tip],
                        BLACK.stroke_width(2),
                    )))?;
                    chart.draw_series(std::iter::once(Circle::new(tip, 4, BLACK.filled())))?;
                }
                chart.draw_series(std::iter::once(
                    EmptyElement::at(c) + Rectangle::new([(-4, -4), (4, 4)], BLACK.filled()),
                ))?;
                // Labels beside their tips, clear of each other and of every tip and the centre
                // (tips of different axes can lie a few pixels apart in a projection).
                let style = caption_style().pos(Pos::new(HPos::Left, VPos::Top));
                let c_px = chart.backend_coord(&c);
                let tips_px: Vec<(i32, i32)> = tips.iter().map(|t| chart.backend_coord(t)).collect();
                let (xs, ys) = chart.plotting_area().get_pixel_range();
                let plot = Rect { x0: xs.start, y0: ys.start, x1: xs.end, y1: ys.end };
                let names: Vec<String> = (0..tips.len())
                    .map(|k| star.labels.get(k).cloned().unwrap_or_else(|| format!("{}", k + 1)))
                    .collect();
                let mut wanted = Vec::with_capacity(tips.len());
                for (name, &tip) in names.iter().zip(&tips_px) {
                    wanted.push(Label {
                        anchor: tip,
                        size: area.estimate_text_size(name, &style)?,
                        outward: (f64::from(tip.0 - c_px.0), f64::from(tip.1 - c_px.1)),
                    });
                }
                let marks: Vec<Rect> = tips_px.iter().chain([&c_px]).map(|&p| Rect::around(p, 5)).collect();
                let boxes = place(&wanted, plot, &marks);
                for ((name, &tip), (b, tip_px)) in names.iter().zip(&tips).zip(boxes.iter().zip(&tips_px)) {
                    let offset = (b.x0 - tip_px.0, b.y0 - tip_px.1);
                    chart.draw_series(std::iter::once(
                        EmptyElement::at(tip) + Text::new(name.clone(), offset, style.clone()),
                    ))?;
                }
            }
        }
        let mut entries: Vec<(String, LegendMark)> = PointClass::ALL
            .iter()
            .filter_map(|&class| {
                let n = self.classes.iter().filter(|&&c| c == class).count();
                (n > 0).then(|| (format!("{} ({n})", class.name()), LegendMark::Dot(rgb(class.colour()))))
            })
            .collect();
        if self.star.is_some() {
            entries.push(("star axes".into(), LegendMark::Line(BLACK)));
        }
        legend(&legend_area, &entries)
    }
}
