//! Fig. 6: the per-axis spreads behind the quartets, as a heat map.

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use triseme_core::Quartet;

use crate::PlotError;
use crate::figure::{DrawError, Figure, sealed::Draw};
use crate::style::{Check, label_style, title_style};

/// One phoneme's spreads along the four star axes.
#[derive(Debug, Clone, PartialEq)]
pub struct SpreadRow {
    /// Row label, e.g. the phoneme symbol.
    pub label: String,
    /// The spread along each axis (e.g. eq. (2)'s `q_p(i)`, weighted or not).
    pub values: [f64; 4],
    /// The quantised quartet, shown in the cells and used for sorting when every row has one.
    pub quartet: Option<Quartet>,
}

/// The per-axis spreads behind the quartets (the paper's Fig. 6) as a heat map: a row per
/// phoneme, a column per axis, colour by value (white to dark blue over the whole table), each
/// cell annotated with its value and quartet digit. Rows are sorted by quartet (Table 1
/// order) when every row has one, else by their largest axis then value, then by label.
#[derive(Debug, Clone, PartialEq)]
pub struct SpreadFigure {
    /// Title on top.
    pub title: String,
    /// The rows, in any order.
    pub rows: Vec<SpreadRow>,
    /// Column headers.
    pub axis_names: [String; 4],
    /// Image width; the height follows the number of rows.
    pub width: u32,
}

impl SpreadFigure {
    /// Axes named `axis 1` ... `axis 4`, 720 pixels wide.
    pub fn new(title: impl Into<String>, rows: Vec<SpreadRow>) -> SpreadFigure {
        SpreadFigure {
            title: title.into(),
            rows,
            axis_names: ["axis 1", "axis 2", "axis 3", "axis 4"].map(String::from),
            width: 720,
        }
    }

    /// The rows in display order, top first.
    pub fn sorted_rows(&self) -> Vec<&SpreadRow> {
        let mut rows: Vec<&SpreadRow> = self.rows.iter().collect();
        if rows.iter().all(|r| r.quartet.is_some()) {
            rows.sort_by(|a, b| a.quartet.cmp(&b.quartet).then_with(|| a.label.cmp(&b.label)));
        } else {
            let key = |r: &SpreadRow| {
                let (axis, v) = r
                    .values
                    .iter()
                    .enumerate()
                    .fold((0, f64::NEG_INFINITY), |m, (i, &v)| if v > m.1 { (i, v) } else { m });
                (axis, v)
            };
            rows.sort_by(|a, b| {
                let (ka, kb) = (key(a), key(b));
                ka.0.cmp(&kb.0).then(kb.1.total_cmp(&ka.1)).then_with(|| a.label.cmp(&b.label))
            });
        }
        rows
    }
}

impl Figure for SpreadFigure {
    fn title(&self) -> &str {
        &self.title
    }

    fn size(&self) -> (u32, u32) {
        (self.width, 140 + 26 * self.rows.len().min(300) as u32)
    }
}

/// White (0) to dark blue (1).
fn heat(t: f64) -> RGBColor {
    let t = t.clamp(0.0, 1.0);
    let mix = |hi: f64, lo: f64| (hi + (lo - hi) * t).round() as u8;
    RGBColor(mix(247.0, 8.0), mix(251.0, 48.0), mix(255.0, 107.0))
}

impl Draw for SpreadFigure {
    fn validate(&self) -> Result<(), PlotError> {
        let c = Check { figure: &self.title };
        c.non_empty("rows", self.rows.len())?;
        for r in &self.rows {
            c.values(&format!("row {:?} value", r.label), &r.values)?;
        }
        Ok(())
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), DrawError> {
        let area = root.titled(&self.title, title_style())?;
        let rows = self.sorted_rows();
        let n = rows.len();
        let (lo, hi) = rows
            .iter()
            .flat_map(|r| r.values)
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| (lo.min(v), hi.max(v)));
        let lo = lo.min(0.0);
        let scale = if hi > lo { hi - lo } else { 1.0 };
        let labels: Vec<String> = rows
            .iter()
            .map(|r| match r.quartet {
                Some(q) => format!("{} {q}", r.label),
                None => r.label.clone(),
            })
            .collect();
        let mut chart = ChartBuilder::on(&area)
            .margin(12)
            .x_label_area_size(36)
            .y_label_area_size(110)
            // plotters' integer ranges include their end: 0..3 is four segments.
            .build_cartesian_2d((0..3usize).into_segmented(), (0..n - 1).into_segmented())?;
        let x_fmt = |v: &SegmentValue<usize>| match v {
            SegmentValue::CenterOf(i) if *i < 4 => self.axis_names[*i].clone(),
            _ => String::new(),
        };
        let y_fmt = |v: &SegmentValue<usize>| match v {
            SegmentValue::CenterOf(k) if *k < n => labels[n - 1 - k].clone(),
            _ => String::new(),
        };
        chart
            .configure_mesh()
            .disable_mesh()
            .x_labels(4)
            .y_labels(n)
            .x_label_formatter(&x_fmt)
            .y_label_formatter(&y_fmt)
            .label_style(label_style())
            .draw()?;
        let centred = Pos::new(HPos::Center, VPos::Center);
        for (r, row) in rows.iter().enumerate() {
            let y = n - 1 - r;
            for (c, &v) in row.values.iter().enumerate() {
                let t = (v - lo) / scale;
                chart.draw_series(std::iter::once(Rectangle::new(
                    [
                        (SegmentValue::Exact(c), SegmentValue::Exact(y)),
                        (SegmentValue::Exact(c + 1), SegmentValue::Exact(y + 1)),
                    ],
                    heat(t).filled(),
                )))?;
                let text = match row.quartet {
                    Some(q) => format!("{v:.3}  [{}]", q.digits()[c]),
                    None => format!("{v:.3}"),
                };
                let ink = if t > 0.55 { WHITE } else { BLACK };
                chart.draw_series(std::iter::once(Text::new(
                    text,
                    (SegmentValue::CenterOf(c), SegmentValue::CenterOf(y)),
                    label_style().color(&ink).pos(centred),
                )))?;
            }
        }
        Ok(())
    }
}
