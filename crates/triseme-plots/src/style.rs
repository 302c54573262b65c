//! Shared colours, fonts, ranges and data checks.

use std::ops::Range;

use plotters::prelude::*;
use plotters::style::{FontFamily, TextStyle};
use triseme_core::{Matrix, Phoneme, PhonemeClass};

use crate::PlotError;

pub(crate) const FAMILY: FontFamily<'static> = FontFamily::SansSerif;

pub(crate) fn title_style() -> TextStyle<'static> {
    TextStyle::from((FAMILY, 26).into_font())
}

pub(crate) fn caption_style() -> TextStyle<'static> {
    TextStyle::from((FAMILY, 18).into_font())
}

pub(crate) fn label_style() -> TextStyle<'static> {
    TextStyle::from((FAMILY, 15).into_font())
}

/// Ten distinguishable series colours (matplotlib's "tab10").
pub(crate) const SERIES: [RGBColor; 10] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(255, 127, 14),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(127, 127, 127),
    RGBColor(188, 189, 34),
    RGBColor(23, 190, 207),
];

pub(crate) fn series_colour(i: usize) -> RGBColor {
    SERIES[i % SERIES.len()]
}

pub(crate) const GREY: RGBColor = RGBColor(190, 190, 190);
/// The paper's Fig. 2: preceding part blue, succeeding part red.
pub(crate) const PRECEDING: RGBColor = RGBColor(31, 90, 200);
pub(crate) const SUCCEEDING: RGBColor = RGBColor(214, 39, 40);

/// Broad phonetic class of a point in the manifold figure (the paper's Fig. 3 colours the LLE
/// samples by what the mouth does: vowels, lip closure, lip-teeth contact, the rest, silence).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum PointClass {
    /// Monophthongs and diphthongs.
    Vowel,
    /// P, B, M (lips closed).
    Bilabial,
    /// F, V (lower lip against the upper teeth).
    Labiodental,
    /// Every other consonant.
    OtherConsonant,
    /// Silence and the neutral pseudo-phoneme.
    Silence,
}

impl PointClass {
    /// Every class, in legend order.
    pub const ALL: [PointClass; 5] = [
        PointClass::Vowel,
        PointClass::Bilabial,
        PointClass::Labiodental,
        PointClass::OtherConsonant,
        PointClass::Silence,
    ];

    /// The class of a phoneme (via its Table 1 proxy, so syllabic `EM` is bilabial).
    pub fn of(phoneme: Phoneme) -> PointClass {
        let p = phoneme.table1_proxy();
        match p {
            Phoneme::P | Phoneme::B | Phoneme::M => PointClass::Bilabial,
            Phoneme::F | Phoneme::V => PointClass::Labiodental,
            _ => match p.class() {
                PhonemeClass::Vowel => PointClass::Vowel,
                PhonemeClass::Consonant => PointClass::OtherConsonant,
                _ => PointClass::Silence,
            },
        }
    }

    /// Legend name.
    pub fn name(self) -> &'static str {
        match self {
            PointClass::Vowel => "vowel",
            PointClass::Bilabial => "bilabial",
            PointClass::Labiodental => "labiodental",
            PointClass::OtherConsonant => "other consonant",
            PointClass::Silence => "silence",
        }
    }

    /// Marker colour, RGB.
    pub fn colour(self) -> [u8; 3] {
        match self {
            PointClass::Vowel => [214, 39, 40],
            PointClass::Bilabial => [31, 119, 180],
            PointClass::Labiodental => [44, 160, 44],
            PointClass::OtherConsonant => [255, 160, 60],
            PointClass::Silence => [70, 70, 70],
        }
    }

    /// Drawing order: the frequent classes first, so the rare ones stay visible on top.
    pub(crate) fn z_order(self) -> u8 {
        match self {
            PointClass::OtherConsonant => 0,
            PointClass::Vowel => 1,
            PointClass::Silence => 2,
            PointClass::Labiodental => 3,
            PointClass::Bilabial => 4,
        }
    }
}

pub(crate) fn rgb(c: [u8; 3]) -> RGBColor {
    RGBColor(c[0], c[1], c[2])
}

/// `[lo, hi]` widened by 5% each side (a degenerate range by ±max(10% of |lo|, 0.5)).
pub(crate) fn padded(lo: f64, hi: f64) -> Range<f64> {
    let span = hi - lo;
    if span > 1e-12 * lo.abs().max(hi.abs()).max(1e-300) {
        (lo - 0.05 * span)..(hi + 0.05 * span)
    } else {
        let pad = (0.1 * lo.abs()).max(0.5);
        (lo - pad)..(hi + pad)
    }
}

/// Min and max of finite values; `None` for no values.
pub(crate) fn bounds(values: impl IntoIterator<Item = f64>) -> Option<(f64, f64)> {
    values.into_iter().fold(None, |acc, v| match acc {
        None => Some((v, v)),
        Some((lo, hi)) => Some((lo.min(v), hi.max(v))),
    })
}

/// Data checks that name the figure.
pub(crate) struct Check<'a> {
    pub(crate) figure: &'a str,
}

impl Check<'_> {
    pub(crate) fn non_empty(&self, what: &str, len: usize) -> Result<(), PlotError> {
        if len == 0 {
            return Err(PlotError::Empty { figure: self.figure.into(), what: what.into() });
        }
        Ok(())
    }

    pub(crate) fn length(&self, what: &str, expected: usize, actual: usize) -> Result<(), PlotError> {
        if expected != actual {
            return Err(PlotError::Length {
                figure: self.figure.into(),
                what: what.into(),
                expected,
                actual,
            });
        }
        Ok(())
    }

    pub(crate) fn finite(&self, what: impl FnOnce() -> String, value: f64) -> Result<(), PlotError> {
        if !value.is_finite() {
            return Err(PlotError::NonFinite { figure: self.figure.into(), what: what(), value });
        }
        Ok(())
    }

    pub(crate) fn matrix(&self, what: &str, m: &Matrix) -> Result<(), PlotError> {
        for (r, row) in m.iter_rows().enumerate() {
            for (c, &v) in row.iter().enumerate() {
                self.finite(|| format!("{what} row {r} column {c}"), v)?;
            }
        }
        Ok(())
    }

    pub(crate) fn values(&self, what: &str, v: &[f64]) -> Result<(), PlotError> {
        for (i, &x) in v.iter().enumerate() {
            self.finite(|| format!("{what} {i}"), x)?;
        }
        Ok(())
    }

    pub(crate) fn dim(&self, what: &str, dim: usize, dims: usize) -> Result<(), PlotError> {
        if dim >= dims {
            return Err(PlotError::Dimension { figure: self.figure.into(), what: what.into(), dim, dims });
        }
        Ok(())
    }
}

/// Height of a legend strip (two lines of entries).
pub(crate) const LEGEND_HEIGHT: u32 = 48;

/// Draws a legend strip: one marker and label per entry, left to right, wrapping once onto a
/// second line when the first is full.
pub(crate) fn legend<DB: DrawingBackend>(
    area: &DrawingArea<DB, plotters::coord::Shift>,
    entries: &[(String, LegendMark)],
) -> Result<(), crate::figure::DrawError> {
    let style = label_style();
    let (w, _) = area.dim_in_pixel();
    let mut y = 12i32;
    let mut x = 16i32;
    for (text, mark) in entries {
        let (tw, _) = area.estimate_text_size(text, &style)?;
        if x > 16 && x + 22 + tw as i32 > w as i32 {
            x = 16;
            y += 22;
        }
        match *mark {
            LegendMark::Dot(c) => area.draw(&Circle::new((x + 6, y), 5, c.filled()))?,
            LegendMark::Square(c) => {
                area.draw(&Rectangle::new([(x + 1, y - 5), (x + 11, y + 5)], c.filled()))?
            }
            LegendMark::Line(c) => {
                area.draw(&PathElement::new(vec![(x - 4, y), (x + 16, y)], c.stroke_width(3)))?
            }
        }
        let tx = x + 22;
        area.draw(&Text::new(text.clone(), (tx, y - 8), style.clone()))?;
        x = tx + tw as i32 + 28;
    }
    Ok(())
}

/// A legend entry's marker.
#[derive(Debug, Clone, Copy)]
pub(crate) enum LegendMark {
    Dot(RGBColor),
    Square(RGBColor),
    Line(RGBColor),
}

/// A compact tick label: integers without a fraction, at most three decimals otherwise,
/// scientific notation for very large or small magnitudes.
pub(crate) fn tick(v: f64) -> String {
    let a = v.abs();
    if a == 0.0 {
        return "0".into();
    }
    if !(1e-3..1e6).contains(&a) {
        return format!("{v:.1e}");
    }
    let s = format!("{v:.3}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "-0" { "0".into() } else { s.into() }
}
