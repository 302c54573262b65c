//! Exact k nearest neighbours on a small static k-d tree, in `O(m log m)` instead of all pairs.
//!
//! "Nearest" is the total order (squared distance, index): the result is the same set as
//! sorting every other point by `(Σ (a − b)², index)` and taking the first `k`, bit for bit —
//! distances are summed in coordinate order as in the rest of the crate, and a box's lower
//! bound sums, in the same order, terms each at most the corresponding term of any point in
//! the box (rounding is monotone), so pruning never drops a candidate.

use triseme_core::Matrix;

const LEAF: usize = 16;
const NONE: u32 = u32::MAX;

struct Node {
    start: usize,
    end: usize,
    left: u32,
    right: u32,
}

/// A k-d tree over selected rows of a matrix.
pub(crate) struct Tree {
    dim: usize,
    /// Selected rows in tree order.
    pts: Vec<f64>,
    /// The position (in the caller's selection) of each tree slot.
    ids: Vec<usize>,
    nodes: Vec<Node>,
    boxes: Vec<f64>,
}

fn sq_dist(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| (x - y) * (x - y)).sum()
}

impl Tree {
    /// A tree over `points.row(rows[p])` for every `p`; results name positions `p`.
    pub(crate) fn new(points: &Matrix, rows: &[usize]) -> Tree {
        let dim = points.cols();
        let m = rows.len();
        let mut ids: Vec<usize> = (0..m).collect();
        let mut tree = Tree { dim, pts: Vec::new(), ids: Vec::new(), nodes: Vec::new(), boxes: Vec::new() };
        if m > 0 {
            let row = |p: usize| points.row(rows[p]);
            tree.build(&row, &mut ids, 0, m);
        }
        tree.pts = ids.iter().flat_map(|&p| points.row(rows[p]).iter().copied()).collect();
        tree.ids = ids;
        tree
    }

    fn build<'a>(
        &mut self,
        row: &impl Fn(usize) -> &'a [f64],
        ids: &mut [usize],
        start: usize,
        end: usize,
    ) -> u32 {
        let dim = self.dim;
        let id = self.nodes.len() as u32;
        let mut lo = vec![f64::INFINITY; dim];
        let mut hi = vec![f64::NEG_INFINITY; dim];
        for &p in &ids[start..end] {
            for (j, &v) in row(p).iter().enumerate() {
                lo[j] = lo[j].min(v);
                hi[j] = hi[j].max(v);
            }
        }
        let axis = (0..dim)
            .map(|j| (j, hi[j] - lo[j]))
            .fold((0, f64::NEG_INFINITY), |a, b| if b.1 > a.1 { b } else { a })
            .0;
        let spread = hi[axis] - lo[axis];
        self.nodes.push(Node { start, end, left: NONE, right: NONE });
        self.boxes.extend_from_slice(&lo);
        self.boxes.extend_from_slice(&hi);
        if end - start <= LEAF || spread <= 0.0 {
            return id;
        }
        let mid = start + (end - start) / 2;
        ids[start..end].select_nth_unstable_by(mid - start, |&a, &b| {
            row(a)[axis].total_cmp(&row(b)[axis]).then(a.cmp(&b))
        });
        let left = self.build(row, ids, start, mid);
        let right = self.build(row, ids, mid, end);
        self.nodes[id as usize].left = left;
        self.nodes[id as usize].right = right;
        id
    }

    fn lower_bound(&self, q: &[f64], id: usize) -> f64 {
        let b = &self.boxes[id * 2 * self.dim..(id + 1) * 2 * self.dim];
        let (lo, hi) = b.split_at(self.dim);
        let mut s = 0.0;
        for ((&x, &l), &h) in q.iter().zip(lo).zip(hi) {
            let d = if x < l {
                l - x
            } else if x > h {
                x - h
            } else {
                0.0
            };
            s += d * d;
        }
        s
    }

    /// The `k` nearest positions to `q` other than `skip`, as `(squared distance, position)`
    /// in the order (distance, position).
    pub(crate) fn nearest(&self, q: &[f64], k: usize, skip: usize) -> Vec<(f64, usize)> {
        // Sorted ascending; at most k entries.
        let mut best: Vec<(f64, usize)> = Vec::with_capacity(k + 1);
        if k == 0 || self.nodes.is_empty() {
            return best;
        }
        let worse = |a: &(f64, usize), b: &(f64, usize)| a.0 > b.0 || (a.0 == b.0 && a.1 > b.1);
        let mut stack = vec![0u32];
        while let Some(id) = stack.pop() {
            let id = id as usize;
            if best.len() == k && self.lower_bound(q, id) > best[k - 1].0 {
                continue;
            }
            let node = &self.nodes[id];
            if node.left == NONE {
                for slot in node.start..node.end {
                    let p = self.ids[slot];
                    if p == skip {
                        continue;
                    }
                    let c = (sq_dist(q, &self.pts[slot * self.dim..(slot + 1) * self.dim]), p);
                    if best.len() == k && !worse(&best[k - 1], &c) {
                        continue;
                    }
                    let at = best.partition_point(|b| !worse(b, &c));
                    best.insert(at, c);
                    best.truncate(k);
                }
            } else {
                let (l, r) = (node.left, node.right);
                if self.lower_bound(q, l as usize) <= self.lower_bound(q, r as usize) {
                    stack.push(r);
                    stack.push(l);
                } else {
                    stack.push(l);
                    stack.push(r);
                }
            }
        }
        best
    }
}
