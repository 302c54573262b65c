//! Generic line plots for evaluation (e.g. lip opening over time, synthesis against truth).

use plotters::coord::Shift;
use plotters::prelude::*;

use crate::PlotError;
use crate::figure::{DrawError, Figure, sealed::Draw};
use crate::style::{Check, bounds, label_style, padded, series_colour, title_style};

/// One named curve.
#[derive(Debug, Clone, PartialEq)]
pub struct Series {
    /// Legend entry.
    pub name: String,
    /// `(x, y)` points, drawn in order.
    pub points: Vec<(f64, f64)>,
}

/// Line plot: named series on shared axes, with a legend, title and axis labels.
#[derive(Debug, Clone, PartialEq)]
pub struct LineFigure {
    /// Title on top.
    pub title: String,
    /// X axis description.
    pub x_label: String,
    /// Y axis description.
    pub y_label: String,
    /// The curves, drawn in order with the series colours (blue, red, green, ...).
    pub series: Vec<Series>,
    /// Image size in pixels.
    pub size: (u32, u32),
}

impl LineFigure {
    /// 960 × 480 pixels.
    pub fn new(
        title: impl Into<String>,
        x_label: impl Into<String>,
        y_label: impl Into<String>,
        series: Vec<Series>,
    ) -> LineFigure {
        LineFigure {
            title: title.into(),
            x_label: x_label.into(),
            y_label: y_label.into(),
            series,
            size: (960, 480),
        }
    }
}

impl Figure for LineFigure {
    fn title(&self) -> &str {
        &self.title
    }

    fn size(&self) -> (u32, u32) {
        self.size
    }
}

impl Draw for LineFigure {
    fn validate(&self) -> Result<(), PlotError> {
        let c = Check { figure: &self.title };
        c.non_empty("series", self.series.len())?;
        for s in &self.series {
            c.non_empty(&format!("series {:?}", s.name), s.points.len())?;
            for (k, &(x, y)) in s.points.iter().enumerate() {
                c.finite(|| format!("series {:?} point {k} x", s.name), x)?;
                c.finite(|| format!("series {:?} point {k} y", s.name), y)?;
            }
        }
        Ok(())
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), DrawError> {
        let area = root.titled(&self.title, title_style())?;
        let all = || self.series.iter().flat_map(|s| s.points.iter().copied());
        let (x0, x1) = bounds(all().map(|p| p.0)).unwrap_or((0.0, 1.0));
        let (y0, y1) = bounds(all().map(|p| p.1)).unwrap_or((0.0, 1.0));
        let mut chart = ChartBuilder::on(&area)
            .margin(14)
            .x_label_area_size(44)
            .y_label_area_size(70)
            .build_cartesian_2d(padded(x0, x1), padded(y0, y1))?;
        chart
            .configure_mesh()
            .light_line_style(RGBColor(235, 235, 235))
            .x_desc(self.x_label.as_str())
            .y_desc(self.y_label.as_str())
            .axis_desc_style(label_style())
            .draw()?;
        for (k, s) in self.series.iter().enumerate() {
            let colour = series_colour(k);
            chart
                .draw_series(LineSeries::new(s.points.iter().copied(), colour.stroke_width(2)))?
                .label(s.name.as_str())
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 24, y)], colour.stroke_width(3)));
        }
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperRight)
            .background_style(WHITE.mix(0.85))
            .border_style(RGBColor(160, 160, 160))
            .label_font(label_style())
            .draw()?;
        Ok(())
    }
}
