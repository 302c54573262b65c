//! The text of a rendered SVG figure with each element's bounding box, measured with the bundled
//! font the PNG is drawn with, so a test can check that no two labels overlap
//! ([`overlapping_text`]). The boxes follow plotters' own anchor rules (its SVG backend's
//! `debug` outline): `text-anchor` start/middle/end, `dy` 0.76em/0.5ex/-0.5ex for a top, centre
//! or bottom anchor, `font-size` as plotters' size / 1.24, and `rotate(90|270, x, y)`.

use plotters::style::{FontDesc, FontFamily, FontStyle};

use crate::PlotError;

/// One `<text>` element and its box in pixels (`x0 ≤ x1`, `y0 ≤ y1`, y down).
#[derive(Debug, Clone, PartialEq)]
pub struct TextBox {
    /// The text, entities decoded.
    pub text: String,
    /// Left edge.
    pub x0: f64,
    /// Top edge.
    pub y0: f64,
    /// Right edge.
    pub x1: f64,
    /// Bottom edge.
    pub y1: f64,
}

impl TextBox {
    /// The overlap of two boxes as (width, height), 0 where they do not meet.
    pub fn overlap(&self, other: &TextBox) -> (f64, f64) {
        let w = self.x1.min(other.x1) - self.x0.max(other.x0);
        let h = self.y1.min(other.y1) - self.y0.max(other.y0);
        (w.max(0.0), h.max(0.0))
    }
}

fn attr<'a>(tag: &'a str, name: &str) -> Option<&'a str> {
    let key = format!(" {name}=\"");
    let start = tag.find(&key)? + key.len();
    let len = tag[start..].find('"')?;
    Some(&tag[start..start + len])
}

fn unescape(s: &str) -> String {
    s.replace("&lt;", "<")
        .replace("&gt;", ">")
        .replace("&quot;", "\"")
        .replace("&#39;", "'")
        .replace("&apos;", "'")
        .replace("&amp;", "&")
}

/// Every `<text>` element of `svg` (as this crate's figures write them) with its box.
pub fn text_boxes(svg: &str) -> Result<Vec<TextBox>, PlotError> {
    crate::font::ensure_registered()?;
    let bad = |what: &str| PlotError::Encode { message: format!("SVG text element: {what}") };
    let mut out = Vec::new();
    let mut rest = svg;
    while let Some(i) = rest.find("<text ") {
        rest = &rest[i..];
        let end = rest.find('>').ok_or_else(|| bad("unterminated tag"))?;
        let tag = &rest[..end];
        let close = rest.find("</text>").ok_or_else(|| bad("no </text>"))?;
        let text = unescape(rest[end + 1..close].trim());
        rest = &rest[close..];
        let num = |name: &str| -> Result<f64, PlotError> {
            attr(tag, name).and_then(|v| v.parse().ok()).ok_or_else(|| bad(&format!("no numeric {name}")))
        };
        let (x, y, size) = (num("x")?, num("y")?, num("font-size")? * 1.24);
        let font = FontDesc::new(FontFamily::SansSerif, size, FontStyle::Normal);
        let ((fx0, fy0), (fx1, fy1)) = font.layout_box(&text).map_err(|e| bad(&e.to_string()))?;
        let (w, h) = (f64::from(fx1 - fx0), f64::from(fy1 - fy0));
        let left = match attr(tag, "text-anchor") {
            Some("middle") => -w / 2.0,
            Some("end") => -w,
            _ => 0.0,
        };
        let top = match attr(tag, "dy") {
            Some("0.5ex") => -h / 2.0,
            Some("-0.5ex") => -h,
            _ => 0.0,
        };
        // The box relative to the anchor (x, y), then rotated about it.
        let (dx0, dy0, dx1, dy1) = (left, top, left + w, top + h);
        let (a, b, c, d) = match attr(tag, "transform") {
            Some(t) if t.starts_with("rotate(270") => (dy0, -dx1, dy1, -dx0),
            Some(t) if t.starts_with("rotate(90") => (-dy1, dx0, -dy0, dx1),
            Some(t) if t.starts_with("rotate(180") => (-dx1, -dy1, -dx0, -dy0),
            _ => (dx0, dy0, dx1, dy1),
        };
        out.push(TextBox { text, x0: x + a, y0: y + b, x1: x + c, y1: y + d });
    }
    Ok(out)
}

/// The pairs of text boxes of `svg` that overlap by more than `slack` pixels both ways.
pub fn overlapping_text(svg: &str, slack: f64) -> Result<Vec<(TextBox, TextBox)>, PlotError> {
    let boxes = text_boxes(svg)?;
    let mut out = Vec::new();
    for (i, a) in boxes.iter().enumerate() {
        for b in &boxes[i + 1..] {
            let (w, h) = a.overlap(b);
            if w > slack && h > slack {
                out.push((a.clone(), b.clone()));
            }
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn boxes_follow_the_anchor_and_rotation() {
        let svg = r##"<svg>
<text x="100" y="50" dy="0.76em" text-anchor="middle" font-family="sans-serif" font-size="16.129032258064516" fill="#000000">
Hello &amp; bye
</text>
<text x="8" y="255" dy="0.76em" text-anchor="middle" font-family="sans-serif" font-size="9.67741935483871" transform="rotate(270, 8, 255)">
LLE 2
</text>
<text x="200" y="80" dy="-0.5ex" text-anchor="end" font-size="16.129032258064516">
x
</text></svg>"##;
        let b = text_boxes(svg).unwrap();
        assert_eq!(b.len(), 3);
        assert_eq!(b[0].text, "Hello & bye");
        let w = b[0].x1 - b[0].x0;
        assert!((60.0..130.0).contains(&w), "{w}");
        assert!(((b[0].x0 + b[0].x1) / 2.0 - 100.0).abs() <= 1.0);
        assert_eq!(b[0].y0, 50.0);
        // Rotated: tall and narrow, centred on y = 255, right of x = 8.
        assert!(b[1].y1 - b[1].y0 > b[1].x1 - b[1].x0);
        assert!(((b[1].y0 + b[1].y1) / 2.0 - 255.0).abs() <= 1.0);
        assert_eq!(b[1].x0, 8.0);
        // End-anchored at the bottom.
        assert_eq!((b[2].x1, b[2].y1), (200.0, 80.0));
        assert!(overlapping_text(svg, 1.0).unwrap().is_empty());
        let twice = format!("{svg}{svg}");
        assert_eq!(overlapping_text(&twice, 1.0).unwrap().len(), 3);
    }
}
