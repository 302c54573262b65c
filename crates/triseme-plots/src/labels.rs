//! Placing text labels beside anchor points so that they overlap neither each other nor the
//! marks they label (Fig. 3's star-axis labels, whose tips can lie a few pixels apart).

/// A pixel rectangle `[x0, x1) × [y0, y1)`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct Rect {
    pub x0: i32,
    pub y0: i32,
    pub x1: i32,
    pub y1: i32,
}

impl Rect {
    /// A square of half-size `r` around `(x, y)`.
    pub(crate) fn around((x, y): (i32, i32), r: i32) -> Rect {
        Rect { x0: x - r, y0: y - r, x1: x + r + 1, y1: y + r + 1 }
    }

    fn overlap(&self, o: &Rect) -> i64 {
        let w = (self.x1.min(o.x1) - self.x0.max(o.x0)).max(0);
        let h = (self.y1.min(o.y1) - self.y0.max(o.y0)).max(0);
        i64::from(w) * i64::from(h)
    }

    fn inside(&self, o: &Rect) -> bool {
        self.x0 >= o.x0 && self.y0 >= o.y0 && self.x1 <= o.x1 && self.y1 <= o.y1
    }
}

/// One label to place: its anchor, its text size and the preferred direction away from the
/// anchor (e.g. outward from the star's centre; `(0, 0)` for no preference).
pub(crate) struct Label {
    pub anchor: (i32, i32),
    pub size: (u32, u32),
    pub outward: (f64, f64),
}

/// Where each label goes (its box), in order: the first candidate position that stays inside
/// `area` and overlaps no label placed before it and no `obstacle`. Candidates lie at growing
/// distances from the anchor, in 8 directions starting with the preferred one; when none is
/// free, the one with the least overlap is used. Deterministic.
pub(crate) fn place(labels: &[Label], area: Rect, obstacles: &[Rect]) -> Vec<Rect> {
    let mut placed: Vec<Rect> = Vec::with_capacity(labels.len());
    for l in labels {
        let (w, h) = (l.size.0 as i32, l.size.1 as i32);
        let base =
            if l.outward.0 == 0.0 && l.outward.1 == 0.0 { 0.0 } else { l.outward.1.atan2(l.outward.0) };
        let mut best: Option<(i64, Rect)> = None;
        'search: for radius in [6.0, 14.0, 24.0, 36.0, 52.0, 72.0, 96.0] {
            for k in [0, 1, -1, 2, -2, 3, -3, 4] {
                let a = base + f64::from(k) * std::f64::consts::FRAC_PI_4;
                let (dx, dy) = (a.cos(), a.sin());
                // The box's centre: `radius` beyond the anchor, plus half the box that way.
                let cx = f64::from(l.anchor.0) + dx * (radius + f64::from(w) / 2.0);
                let cy = f64::from(l.anchor.1) + dy * (radius + f64::from(h) / 2.0);
                let x0 = (cx - f64::from(w) / 2.0).round() as i32;
                let y0 = (cy - f64::from(h) / 2.0).round() as i32;
                let r = Rect { x0, y0, x1: x0 + w, y1: y0 + h };
                let mut cost: i64 = placed.iter().chain(obstacles).map(|o| r.overlap(o)).sum();
                if !r.inside(&area) {
                    cost += i64::from(w) * i64::from(h) * 4;
                }
                if best.is_none_or(|(c, _)| cost < c) {
                    best = Some((cost, r));
                }
                if cost == 0 {
                    break 'search;
                }
            }
        }
        placed.push(best.map_or(Rect::around(l.anchor, 0), |(_, r)| r));
    }
    placed
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn close_anchors_get_boxes_that_do_not_overlap() {
        let area = Rect { x0: 0, y0: 0, x1: 400, y1: 300 };
        // Four tips within a few pixels of each other, as Fig. 3's axes 1-3 can be.
        let labels: Vec<Label> = [(200, 150), (204, 152), (199, 146), (203, 149)]
            .into_iter()
            .map(|anchor| Label { anchor, size: (48, 16), outward: (1.0, -0.2) })
            .collect();
        let obstacles: Vec<Rect> = labels.iter().map(|l| Rect::around(l.anchor, 4)).collect();
        let boxes = place(&labels, area, &obstacles);
        for (i, a) in boxes.iter().enumerate() {
            assert!(a.inside(&area), "{a:?}");
            for o in &obstacles {
                assert_eq!(a.overlap(o), 0, "{a:?} covers a tip {o:?}");
            }
            for b in &boxes[i + 1..] {
                assert_eq!(a.overlap(b), 0, "{a:?} and {b:?}");
            }
        }
        // A lone label goes where it points: right of its tip, level with it.
        let lone = place(&[Label { anchor: (100, 100), size: (40, 12), outward: (1.0, 0.0) }], area, &[]);
        assert_eq!(lone[0], Rect { x0: 106, y0: 94, x1: 146, y1: 106 });
    }
}
