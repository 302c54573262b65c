//! Fig. 7: a directed acyclic graph (the substitution graph's Hasse diagram) in a layered
//! drawing, so the picture needs no Graphviz.
//!
//! Layout (a small Sugiyama-style one): each node's layer is the length of the longest path
//! from it to a sink, drawn top (longest) to bottom (sinks, e.g. PIT); within a layer nodes
//! are ordered by a few alternating sweeps of the barycentre heuristic (mean position of their
//! neighbours in the layer above or below, ties by index), which removes most crossings. Node
//! boxes are as wide as the widest label and spaced so no two touch; every row is centred.

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use plotters::style::{FontDesc, FontStyle};

use crate::PlotError;
use crate::figure::{DrawError, Figure, sealed::Draw};
use crate::style::{FAMILY, GREY, title_style};

/// Label font size (plotters' units).
const FONT: f64 = 15.0;
/// Padding inside a node box and gaps between boxes and rows.
const PAD: i32 = 6;
const GAP_X: i32 = 14;
const GAP_Y: i32 = 46;
const TOP: i32 = 56;
const SIDE: i32 = 24;
/// Height of the caption strip under the drawing.
const FOOT: i32 = 40;

/// A layered drawing of a DAG (the paper's Fig. 7): boxes with one or more text lines, edges
/// drawn from the upper node to the lower one.
#[derive(Debug, Clone, PartialEq)]
pub struct GraphFigure {
    /// Title on top.
    pub title: String,
    /// Each node's text lines (e.g. `["2113", "B P"]`).
    pub nodes: Vec<Vec<String>>,
    /// Directed edges `(from, to)` by node index; `to` is drawn in a lower row.
    pub edges: Vec<(usize, usize)>,
    /// A line under the drawing saying how to read it.
    pub caption: String,
}

/// Where every node goes.
struct Layout {
    /// Box of each node: left, top, width, height.
    boxes: Vec<(i32, i32, i32, i32)>,
    width: u32,
    height: u32,
}

fn text_size(text: &str) -> (i32, i32) {
    let font = FontDesc::new(FAMILY, FONT, FontStyle::Normal);
    match font.box_size(text) {
        Ok((w, h)) => (w as i32, h as i32),
        // Without the font (it is registered before drawing), a generous estimate.
        Err(_) => ((text.chars().count() as f64 * FONT * 0.7) as i32, FONT as i32),
    }
}

impl GraphFigure {
    fn valid_edges(&self) -> impl Iterator<Item = (usize, usize)> + '_ {
        let n = self.nodes.len();
        self.edges.iter().copied().filter(move |&(a, b)| a < n && b < n && a != b)
    }

    /// Longest path to a sink per node, or `None` when the edges have a cycle.
    fn layers(&self) -> Option<Vec<usize>> {
        let n = self.nodes.len();
        let mut out: Vec<Vec<usize>> = vec![Vec::new(); n];
        for (a, b) in self.valid_edges() {
            out[a].push(b);
        }
        // Iterative DFS with colours: 0 new, 1 on the stack, 2 done.
        let mut layer = vec![0usize; n];
        let mut colour = vec![0u8; n];
        for start in 0..n {
            if colour[start] != 0 {
                continue;
            }
            let mut stack = vec![(start, 0usize)];
            colour[start] = 1;
            while let Some(top) = stack.last_mut() {
                let (v, next) = *top;
                if let Some(&w) = out[v].get(next) {
                    top.1 += 1;
                    match colour[w] {
                        0 => {
                            colour[w] = 1;
                            stack.push((w, 0));
                        }
                        1 => return None,
                        _ => {}
                    }
                } else {
                    layer[v] = out[v].iter().map(|&w| layer[w] + 1).max().unwrap_or(0);
                    colour[v] = 2;
                    stack.pop();
                }
            }
        }
        Some(layer)
    }

    fn layout(&self) -> Layout {
        let n = self.nodes.len();
        let layer = self.layers().unwrap_or_else(|| vec![0; n]);
        let depth = layer.iter().copied().max().map_or(0, |d| d + 1);
        // Rows from the top: the deepest layer first.
        let mut rows: Vec<Vec<usize>> = vec![Vec::new(); depth];
        for v in 0..n {
            rows[depth - 1 - layer[v]].push(v);
        }
        let mut up: Vec<Vec<usize>> = vec![Vec::new(); n];
        let mut down: Vec<Vec<usize>> = vec![Vec::new(); n];
        for (a, b) in self.valid_edges() {
            down[a].push(b);
            up[b].push(a);
        }
        let mut pos = vec![0f64; n];
        let index = |rows: &Vec<Vec<usize>>, pos: &mut Vec<f64>| {
            for row in rows {
                for (k, &v) in row.iter().enumerate() {
                    pos[v] = k as f64;
                }
            }
        };
        index(&rows, &mut pos);
        for sweep in 0..8 {
            let order: Vec<usize> = if sweep % 2 == 0 {
                (1..depth).collect()
            } else {
                (0..depth.saturating_sub(1)).rev().collect()
            };
            for r in order {
                let neighbours = if sweep % 2 == 0 { &up } else { &down };
                let mut keyed: Vec<(f64, usize)> = rows[r]
                    .iter()
                    .map(|&v| {
                        let ns = &neighbours[v];
                        let key = if ns.is_empty() {
                            pos[v]
                        } else {
                            ns.iter().map(|&w| pos[w]).sum::<f64>() / ns.len() as f64
                        };
                        (key, v)
                    })
                    .collect();
                keyed.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
                rows[r] = keyed.into_iter().map(|(_, v)| v).collect();
                index(&rows, &mut pos);
            }
        }
        // Box sizes.
        let line_h = text_size("0000").1.max(1) + 3;
        let sizes: Vec<(i32, i32)> = self
            .nodes
            .iter()
            .map(|lines| {
                let w = lines.iter().map(|l| text_size(l).0).max().unwrap_or(0);
                (w + 2 * PAD, lines.len().max(1) as i32 * line_h + 2 * PAD - 3)
            })
            .collect();
        let row_w: Vec<i32> = rows
            .iter()
            .map(|row| {
                row.iter().map(|&v| sizes[v].0).sum::<i32>() + GAP_X * row.len().saturating_sub(1) as i32
            })
            .collect();
        let title_w = text_size(&self.title).0 * 26 / 15;
        let caption_w = text_size(&self.caption).0;
        let inner = row_w.iter().copied().max().unwrap_or(0).max(caption_w).max(title_w);
        let width = (inner + 2 * SIDE).clamp(400, 8192);
        let mut boxes = vec![(0, 0, 0, 0); n];
        let mut y = TOP;
        for (row, w) in rows.iter().zip(&row_w) {
            let h = row.iter().map(|&v| sizes[v].1).max().unwrap_or(0);
            let mut x = (width - w) / 2;
            for &v in row {
                boxes[v] = (x, y + (h - sizes[v].1) / 2, sizes[v].0, sizes[v].1);
                x += sizes[v].0 + GAP_X;
            }
            y += h + GAP_Y;
        }
        let height = (y - GAP_Y + FOOT + 16).clamp(200, 8192);
        Layout { boxes, width: width as u32, height: height as u32 }
    }
}

impl Figure for GraphFigure {
    fn title(&self) -> &str {
        &self.title
    }

    fn size(&self) -> (u32, u32) {
        let _ = crate::font::ensure_registered();
        let l = self.layout();
        (l.width, l.height)
    }
}

impl Draw for GraphFigure {
    fn validate(&self) -> Result<(), PlotError> {
        crate::style::Check { figure: &self.title }.non_empty("nodes", self.nodes.len())?;
        for (k, &(a, b)) in self.edges.iter().enumerate() {
            for end in [a, b] {
                if end >= self.nodes.len() {
                    return Err(PlotError::Dimension {
                        figure: self.title.clone(),
                        what: format!("edge {k}"),
                        dim: end,
                        dims: self.nodes.len(),
                    });
                }
            }
        }
        if self.layers().is_none() {
            return Err(PlotError::Cycle { figure: self.title.clone() });
        }
        Ok(())
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), DrawError> {
        let l = self.layout();
        root.draw(&Text::new(
            self.title.clone(),
            (l.width as i32 / 2, 12),
            title_style().pos(Pos::new(HPos::Center, VPos::Top)),
        ))?;
        let edge = RGBColor(90, 90, 90);
        for (a, b) in self.valid_edges() {
            let (ax, ay, aw, ah) = l.boxes[a];
            let (bx, by, bw, _) = l.boxes[b];
            let from = (ax + aw / 2, ay + ah);
            let to = (bx + bw / 2, by);
            root.draw(&PathElement::new(vec![from, to], edge.mix(0.7).stroke_width(1)))?;
            // An arrow head at the lower end.
            let (dx, dy) = (f64::from(to.0 - from.0), f64::from(to.1 - from.1));
            let len = (dx * dx + dy * dy).sqrt().max(1.0);
            let (ux, uy) = (dx / len, dy / len);
            let p = |along: f64, across: f64| {
                (
                    (f64::from(to.0) - ux * along - uy * across).round() as i32,
                    (f64::from(to.1) - uy * along + ux * across).round() as i32,
                )
            };
            root.draw(&Polygon::new(vec![to, p(8.0, 3.5), p(8.0, -3.5)], edge.filled()))?;
        }
        let style = TextStyle::from((FAMILY, FONT).into_font()).pos(Pos::new(HPos::Center, VPos::Top));
        let line_h = text_size("0000").1.max(1) + 3;
        for (v, lines) in self.nodes.iter().enumerate() {
            let (x, y, w, h) = l.boxes[v];
            root.draw(&Rectangle::new([(x, y), (x + w, y + h)], WHITE.filled()))?;
            root.draw(&Rectangle::new([(x, y), (x + w, y + h)], GREY.stroke_width(1)))?;
            for (k, line) in lines.iter().enumerate() {
                let colour = if k == 0 { BLACK } else { RGBColor(31, 90, 200) };
                root.draw(&Text::new(
                    line.clone(),
                    (x + w / 2, y + PAD + k as i32 * line_h),
                    style.clone().color(&colour),
                ))?;
            }
        }
        root.draw(&Text::new(
            self.caption.clone(),
            (l.width as i32 / 2, l.height as i32 - FOOT),
            TextStyle::from((FAMILY, FONT).into_font()).pos(Pos::new(HPos::Center, VPos::Top)),
        ))?;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Format;

    fn diamond() -> GraphFigure {
        GraphFigure {
            title: "diamond".into(),
            nodes: vec![
                vec!["0000".into(), "PIT".into()],
                vec!["1000".into()],
                vec!["0100".into()],
                vec!["1100".into(), "B P".into()],
            ],
            edges: vec![(3, 1), (3, 2), (1, 0), (2, 0)],
            caption: "an edge points to a substitute".into(),
        }
    }

    #[test]
    fn layers_put_sinks_at_the_bottom_and_boxes_apart() {
        let g = diamond();
        assert_eq!(g.layers(), Some(vec![0, 1, 1, 2]));
        let l = g.layout();
        // Top to bottom: 3, then 1 and 2 side by side, then 0.
        assert!(l.boxes[3].1 < l.boxes[1].1 && l.boxes[1].1 == l.boxes[2].1 && l.boxes[2].1 < l.boxes[0].1);
        let (a, b) = (l.boxes[1], l.boxes[2]);
        assert!(a.0 + a.2 < b.0 || b.0 + b.2 < a.0, "{a:?} {b:?}");
        let svg = String::from_utf8(g.render(Format::Svg).unwrap()).unwrap();
        assert!(svg.contains("B P") && svg.contains("PIT"));
        assert!(crate::overlapping_text(&svg, 1.0).unwrap().is_empty());
        assert!(g.render(Format::Png).unwrap().starts_with(b"\x89PNG"));
    }

    #[test]
    fn a_cycle_or_a_bad_edge_is_an_error() {
        let mut g = diamond();
        g.edges.push((0, 3));
        assert!(matches!(g.render(Format::Svg), Err(PlotError::Cycle { .. })));
        let mut g = diamond();
        g.edges.push((0, 9));
        assert!(matches!(g.render(Format::Svg), Err(PlotError::Dimension { dim: 9, .. })));
    }
}
