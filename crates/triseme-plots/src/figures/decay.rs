//! Fig. 4 (right): how many samples thinning keeps as the threshold grows.

use plotters::coord::Shift;
use plotters::coord::ranged1d::{AsRangedCoord, Ranged, ValueFormatter};
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use crate::PlotError;
use crate::figure::{DrawError, Figure, sealed::Draw};
use crate::style::{
    Check, SERIES, SUCCEEDING, bounds, caption_style, label_style, padded, tick, title_style,
};

/// The decay curve of thinning (the paper's Fig. 4, right): kept sample count against the
/// threshold `k`, with the chosen `k` marked by a dashed vertical line.
#[derive(Debug, Clone, PartialEq)]
pub struct DecayFigure {
    /// Title on top.
    pub title: String,
    /// Thresholds, increasing.
    pub thresholds: Vec<f64>,
    /// Samples kept at each threshold.
    pub kept: Vec<usize>,
    /// The chosen threshold, marked.
    pub chosen: Option<f64>,
    /// Logarithmic threshold axis (the default threshold grids are geometric).
    pub log_x: bool,
    /// Logarithmic count axis.
    pub log_y: bool,
    /// Image size in pixels.
    pub size: (u32, u32),
}

impl DecayFigure {
    /// Linear axes, 900 × 560 pixels.
    pub fn new(
        title: impl Into<String>,
        thresholds: Vec<f64>,
        kept: Vec<usize>,
        chosen: Option<f64>,
    ) -> DecayFigure {
        DecayFigure {
            title: title.into(),
            thresholds,
            kept,
            chosen,
            log_x: false,
            log_y: false,
            size: (900, 560),
        }
    }
}

impl Figure for DecayFigure {
    fn title(&self) -> &str {
        &self.title
    }

    fn size(&self) -> (u32, u32) {
        self.size
    }
}

/// `[lo, hi]` widened by a factor each side, for a log axis.
fn log_padded(lo: f64, hi: f64) -> std::ops::Range<f64> {
    let f = if hi > lo { (hi / lo).powf(0.04) } else { 2.0 };
    (lo / f)..(hi * f)
}

/// Tick values of a log axis over `[lo, hi]`: the 1-2-5 sequence, or every 1..9 × 10ⁿ when
/// that gives fewer than four (a range under a decade, where plotters' own log ticks show only
/// the one power of ten inside, or none), or the two ends when even that gives fewer than two.
pub(crate) fn log_ticks(lo: f64, hi: f64) -> Vec<f64> {
    if !(lo > 0.0 && hi > lo && hi.is_finite()) {
        return Vec::new();
    }
    let (e0, e1) = (lo.log10().floor() as i32, hi.log10().ceil() as i32);
    let pick = |mantissas: &[f64]| -> Vec<f64> {
        (e0..=e1)
            .flat_map(|e| mantissas.iter().map(move |m| m * 10f64.powi(e)))
            // Round away the error of m × 10ᵉ so that 0.3 is printed as 0.3.
            .map(|v| format!("{v:.12e}").parse::<f64>().unwrap_or(v))
            .filter(|v| (lo..=hi).contains(v))
            .collect()
    };
    let ticks = pick(&[1.0, 2.0, 5.0]);
    if ticks.len() >= 4 {
        return ticks;
    }
    let ticks = pick(&[1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0]);
    if ticks.len() >= 2 { ticks } else { vec![lo, hi] }
}

impl DecayFigure {
    fn chart<DB, XR, YR>(&self, area: &DrawingArea<DB, Shift>, xr: XR, yr: YR) -> Result<(), DrawError>
    where
        DB: DrawingBackend,
        XR: AsRangedCoord<Value = f64>,
        YR: AsRangedCoord<Value = f64>,
        XR::CoordDescType: Ranged<ValueType = f64> + ValueFormatter<f64>,
        YR::CoordDescType: Ranged<ValueType = f64> + ValueFormatter<f64>,
    {
        let mut chart = ChartBuilder::on(area)
            .margin(14)
            .x_label_area_size(44)
            .y_label_area_size(70)
            .build_cartesian_2d(xr, yr)?;
        chart
            .configure_mesh()
            .light_line_style(RGBColor(235, 235, 235))
            .x_labels(7)
            .y_labels(8)
            .x_label_formatter(&|v| tick(*v))
            .y_label_formatter(&|v| tick(*v))
            .x_desc("threshold k")
            .y_desc("samples kept")
            .axis_desc_style(label_style())
            .draw()?;
        let pts: Vec<(f64, f64)> =
            self.thresholds.iter().zip(&self.kept).map(|(&t, &k)| (t, k as f64)).collect();
        chart.draw_series(LineSeries::new(pts.iter().copied(), SERIES[0].stroke_width(2)))?;
        chart.draw_series(pts.iter().map(|&p| Circle::new(p, 3, SERIES[0].filled())))?;
        if let Some(k) = self.chosen {
            let (x_lo, x_hi) = bounds(self.thresholds.iter().copied()).unwrap_or((k, k));
            let (lo, hi) = bounds(self.kept.iter().map(|&n| n as f64)).unwrap_or((1.0, 1.0));
            let (lo, hi) = if self.log_y { (lo, hi) } else { (0f64.min(lo), hi) };
            chart.draw_series(DashedLineSeries::new([(k, lo), (k, hi)], 8, 5, SUCCEEDING.stroke_width(2)))?;
            let kept_at = self
                .thresholds
                .iter()
                .zip(&self.kept)
                .min_by(|a, b| (a.0 - k).abs().total_cmp(&(b.0 - k).abs()))
                .map(|(_, &n)| n);
            let text = match kept_at {
                Some(n) => format!("chosen k = {k:.3} ({n} kept)"),
                None => format!("chosen k = {k:.3}"),
            };
            let f = if self.log_x {
                (k / x_lo).ln() / (x_hi / x_lo).ln().max(f64::MIN_POSITIVE)
            } else {
                (k - x_lo) / (x_hi - x_lo).max(f64::MIN_POSITIVE)
            };
            let plot = chart.plotting_area();
            let (text_w, _) = plot.estimate_text_size(&text, &caption_style())?;
            let room = (1.0 - f) * f64::from(plot.dim_in_pixel().0);
            // Upper right of the line, or else lower left (both empty under a falling curve).
            let (at, offset, pos) = if room > f64::from(text_w) + 16.0 {
                ((k, hi), (8, 4), Pos::new(HPos::Left, VPos::Top))
            } else {
                ((k, lo), (-8, -4), Pos::new(HPos::Right, VPos::Bottom))
            };
            let style = caption_style().color(&SUCCEEDING).pos(pos);
            chart.draw_series(std::iter::once(EmptyElement::at(at) + Text::new(text, offset, style)))?;
        }
        Ok(())
    }
}

impl Draw for DecayFigure {
    fn validate(&self) -> Result<(), PlotError> {
        let c = Check { figure: &self.title };
        c.non_empty("thresholds", self.thresholds.len())?;
        c.length("kept", self.thresholds.len(), self.kept.len())?;
        c.values("thresholds", &self.thresholds)?;
        if let Some(k) = self.chosen {
            c.finite(|| "chosen threshold".into(), k)?;
        }
        let not_positive =
            |what: String, value: f64| PlotError::NotPositive { figure: self.title.clone(), what, value };
        if self.log_x {
            if let Some((i, &t)) = self.thresholds.iter().enumerate().find(|(_, t)| **t <= 0.0) {
                return Err(not_positive(format!("threshold {i}"), t));
            }
            if let Some(k) = self.chosen.filter(|k| *k <= 0.0) {
                return Err(not_positive("chosen threshold".into(), k));
            }
        }
        if let Some((i, &n)) = self.kept.iter().enumerate().find(|(_, n)| self.log_y && **n == 0) {
            return Err(not_positive(format!("kept {i}"), n as f64));
        }
        Ok(())
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), DrawError> {
        let area = root.titled(&self.title, title_style())?;
        let xs = self.thresholds.iter().copied().chain(self.chosen);
        let (x0, x1) = bounds(xs).unwrap_or((0.0, 1.0));
        let (y0, y1) = bounds(self.kept.iter().map(|&n| n as f64)).unwrap_or((0.0, 1.0));
        let y_lin = padded(0f64.min(y0), y1);
        let log_axis = |lo: f64, hi: f64| {
            let r = log_padded(lo, hi);
            let ticks = log_ticks(r.start, r.end);
            r.log_scale().with_key_points(ticks)
        };
        match (self.log_x, self.log_y) {
            (false, false) => self.chart(&area, padded(x0, x1), y_lin),
            (true, false) => self.chart(&area, log_axis(x0, x1), y_lin),
            (false, true) => self.chart(&area, padded(x0, x1), log_axis(y0, y1)),
            (true, true) => self.chart(&area, log_axis(x0, x1), log_axis(y0, y1)),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::log_ticks;

    #[test]
    fn log_ticks_label_a_range_under_a_decade() {
        // Fig. 4's thresholds span about 0.3 to 3.5: more than the single "1" plotters gives.
        assert_eq!(log_ticks(0.28, 3.6), [0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 1.0, 2.0, 3.0]);
        assert_eq!(log_ticks(15.0, 3000.0), [20.0, 50.0, 100.0, 200.0, 500.0, 1000.0, 2000.0]);
        assert_eq!(log_ticks(1.5, 1.9), [1.5, 1.9]);
        assert!(log_ticks(0.0, 1.0).is_empty());
    }
}
