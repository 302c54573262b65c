//! A static k-d tree over all samples with per-node counts of *kept* samples, for thinning.
//!
//! The tree is built once over every sample (median splits on the widest coordinate, leaves
//! of at most [`LEAF`] samples, each node with its bounding box). A thinning pass marks
//! samples as kept one at a time and keeps, per node, the number of kept samples below it, so
//! a query only descends into subtrees that hold a kept sample and whose box is close enough.
//! One tree serves every threshold of the decay curve (a pass needs only `O(nodes + N)` of
//! state), and a pass costs `O(N log N)`: no tree is ever rebuilt.
//!
//! Exactness: distances are the same `Σ (a − b)²` in coordinate order as everywhere else in
//! thinning, and a box's lower bound sums, in the same order, terms that are each at most the
//! corresponding term of any point inside (rounding is monotone), so pruning never drops a
//! sample that the plain rule would consider.

use triseme_core::Matrix;

/// Largest number of samples in a leaf.
const LEAF: usize = 16;
const NONE: u32 = u32::MAX;

struct Node {
    start: usize,
    end: usize,
    left: u32,
    right: u32,
    parent: u32,
}

/// The static tree (shared, read-only, by every pass).
pub(crate) struct KeptTree {
    dim: usize,
    /// Rows in tree order.
    pts: Vec<f64>,
    /// Original index of the sample at each tree position.
    ids: Vec<usize>,
    /// Tree position of each original sample.
    pos_of: Vec<usize>,
    nodes: Vec<Node>,
    /// Per node: `dim` minima, then `dim` maxima.
    boxes: Vec<f64>,
    /// Leaf holding each tree position.
    leaf_of: Vec<u32>,
}

/// The per-pass state: which samples are kept.
pub(crate) struct Pass<'a> {
    tree: &'a KeptTree,
    count: Vec<u32>,
    /// Per node: the bounding box of its kept samples (`dim` minima, then `dim` maxima),
    /// much tighter than the node's box while few of its samples are kept.
    kept_boxes: Vec<f64>,
    kept: Vec<bool>,
    stack: Vec<u32>,
}

pub(crate) fn sq_dist(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| (x - y) * (x - y)).sum()
}

impl KeptTree {
    /// Builds the tree over the rows of `points` (finite; callers check).
    pub(crate) fn new(points: &Matrix) -> KeptTree {
        let (n, dim) = (points.rows(), points.cols());
        let mut ids: Vec<usize> = (0..n).collect();
        let mut nodes = Vec::with_capacity(2 * n / LEAF + 2);
        let mut boxes = Vec::with_capacity((2 * n / LEAF + 2) * 2 * dim);
        if n > 0 {
            build(points, &mut ids, 0, n, NONE, &mut nodes, &mut boxes);
        }
        let mut pts = Vec::with_capacity(n * dim);
        for &i in &ids {
            pts.extend_from_slice(points.row(i));
        }
        let mut pos_of = vec![0; n];
        for (p, &i) in ids.iter().enumerate() {
            pos_of[i] = p;
        }
        let mut leaf_of = vec![NONE; n];
        for (id, node) in nodes.iter().enumerate() {
            if node.left == NONE {
                leaf_of[node.start..node.end].iter_mut().for_each(|l| *l = id as u32);
            }
        }
        KeptTree { dim, pts, ids, pos_of, nodes, boxes, leaf_of }
    }

    /// Calls `f(original index, squared distance)` for every sample strictly closer than
    /// `sqrt(t2)` to `q` (in tree order).
    pub(crate) fn within(&self, q: &[f64], t2: f64, stack: &mut Vec<u32>, mut f: impl FnMut(usize, f64)) {
        if self.nodes.is_empty() {
            return;
        }
        stack.clear();
        stack.push(0);
        while let Some(id) = stack.pop() {
            let id = id as usize;
            if self.lower_bound(q, id) >= t2 {
                continue;
            }
            let node = &self.nodes[id];
            if node.left == NONE {
                for pos in node.start..node.end {
                    let d = sq_dist(q, self.point(pos));
                    if d < t2 {
                        f(self.ids[pos], d);
                    }
                }
            } else {
                stack.push(node.right);
                stack.push(node.left);
            }
        }
    }

    /// A fresh pass with nothing kept.
    pub(crate) fn pass(&self) -> Pass<'_> {
        Pass {
            tree: self,
            count: vec![0; self.nodes.len()],
            kept_boxes: (0..self.nodes.len())
                .flat_map(|_| {
                    std::iter::repeat_n(f64::INFINITY, self.dim)
                        .chain(std::iter::repeat_n(f64::NEG_INFINITY, self.dim))
                })
                .collect(),
            kept: vec![false; self.ids.len()],
            stack: Vec::with_capacity(64),
        }
    }

    fn point(&self, pos: usize) -> &[f64] {
        &self.pts[pos * self.dim..(pos + 1) * self.dim]
    }

    /// Lower bound of the squared distance from `q` to any point in node `id`'s box.
    fn lower_bound(&self, q: &[f64], id: usize) -> f64 {
        box_bound(q, &self.boxes[id * 2 * self.dim..(id + 1) * 2 * self.dim])
    }
}

/// Lower bound of the squared distance from `q` to any point in `b` (`dim` minima, then `dim`
/// maxima); infinite for an empty box.
fn box_bound(q: &[f64], b: &[f64]) -> f64 {
    {
        let (lo, hi) = b.split_at(q.len());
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
}

fn build(
    points: &Matrix,
    ids: &mut [usize],
    start: usize,
    end: usize,
    parent: u32,
    nodes: &mut Vec<Node>,
    boxes: &mut Vec<f64>,
) -> u32 {
    let dim = points.cols();
    let id = nodes.len() as u32;
    let mut lo = vec![f64::INFINITY; dim];
    let mut hi = vec![f64::NEG_INFINITY; dim];
    for &i in &ids[start..end] {
        for (j, &v) in points.row(i).iter().enumerate() {
            lo[j] = lo[j].min(v);
            hi[j] = hi[j].max(v);
        }
    }
    nodes.push(Node { start, end, left: NONE, right: NONE, parent });
    let axis = (0..dim)
        .map(|j| (j, hi[j] - lo[j]))
        .fold((0, f64::NEG_INFINITY), |a, b| if b.1 > a.1 { b } else { a })
        .0;
    let spread = hi[axis] - lo[axis];
    boxes.extend_from_slice(&lo);
    boxes.extend_from_slice(&hi);
    if end - start <= LEAF || spread <= 0.0 {
        return id;
    }
    let mid = start + (end - start) / 2;
    ids[start..end].select_nth_unstable_by(mid - start, |&a, &b| {
        points.get(a, axis).total_cmp(&points.get(b, axis)).then(a.cmp(&b))
    });
    let left = build(points, ids, start, mid, id, nodes, boxes);
    let right = build(points, ids, mid, end, id, nodes, boxes);
    nodes[id as usize].left = left;
    nodes[id as usize].right = right;
    id
}

impl Pass<'_> {
    /// Marks original sample `i` as kept.
    pub(crate) fn keep(&mut self, i: usize) {
        let tree = self.tree;
        let dim = tree.dim;
        let pos = tree.pos_of[i];
        self.kept[pos] = true;
        let p = tree.point(pos);
        let mut node = tree.leaf_of[pos];
        while node != NONE {
            let id = node as usize;
            self.count[id] += 1;
            let b = &mut self.kept_boxes[id * 2 * dim..(id + 1) * 2 * dim];
            let (lo, hi) = b.split_at_mut(dim);
            for ((l, h), &x) in lo.iter_mut().zip(hi.iter_mut()).zip(p) {
                *l = l.min(x);
                *h = h.max(x);
            }
            node = tree.nodes[id].parent;
        }
    }

    /// Whether original sample `i` is kept.
    pub(crate) fn is_kept(&self, i: usize) -> bool {
        self.kept[self.tree.pos_of[i]]
    }

    /// Lower bound of the squared distance from `q` to the kept samples under node `id`.
    fn kept_bound(&self, q: &[f64], id: usize) -> f64 {
        let dim = self.tree.dim;
        box_bound(q, &self.kept_boxes[id * 2 * dim..(id + 1) * 2 * dim])
    }

    /// Some kept sample strictly closer than `sqrt(t2)` to `q` (not necessarily the nearest),
    /// as its original index.
    pub(crate) fn any_within(&mut self, q: &[f64], t2: f64) -> Option<usize> {
        let tree = self.tree;
        if tree.nodes.is_empty() {
            return None;
        }
        self.stack.clear();
        self.stack.push(0);
        while let Some(id) = self.stack.pop() {
            let id = id as usize;
            if self.count[id] == 0 || self.kept_bound(q, id) >= t2 {
                continue;
            }
            let node = &tree.nodes[id];
            if node.left == NONE {
                for pos in node.start..node.end {
                    if self.kept[pos] && sq_dist(q, tree.point(pos)) < t2 {
                        return Some(tree.ids[pos]);
                    }
                }
            } else {
                // Nearer child last, so it is searched first.
                let (l, r) = (node.left, node.right);
                if self.kept_bound(q, l as usize) <= self.kept_bound(q, r as usize) {
                    self.stack.push(r);
                    self.stack.push(l);
                } else {
                    self.stack.push(l);
                    self.stack.push(r);
                }
            }
        }
        None
    }

    /// The kept sample nearest to `q` among those strictly closer than `sqrt(t2)`, as
    /// `(original index, squared distance)`; ties go to the smaller index.
    pub(crate) fn nearest_within(&mut self, q: &[f64], t2: f64) -> Option<(usize, f64)> {
        let tree = self.tree;
        if tree.nodes.is_empty() {
            return None;
        }
        let mut best: Option<(usize, f64)> = None;
        self.stack.clear();
        self.stack.push(0);
        while let Some(id) = self.stack.pop() {
            let id = id as usize;
            if self.count[id] == 0 {
                continue;
            }
            let lb = self.kept_bound(q, id);
            let pruned = match best {
                Some((_, d)) => lb > d,
                None => lb >= t2,
            };
            if pruned {
                continue;
            }
            let node = &tree.nodes[id];
            if node.left == NONE {
                for pos in node.start..node.end {
                    if !self.kept[pos] {
                        continue;
                    }
                    let d = sq_dist(q, tree.point(pos));
                    let i = tree.ids[pos];
                    if d < t2 && best.is_none_or(|(bi, bd)| d < bd || (d == bd && i < bi)) {
                        best = Some((i, d));
                    }
                }
            } else {
                let (l, r) = (node.left, node.right);
                if self.kept_bound(q, l as usize) <= self.kept_bound(q, r as usize) {
                    self.stack.push(r);
                    self.stack.push(l);
                } else {
                    self.stack.push(l);
                    self.stack.push(r);
                }
            }
        }
        best
    }
}
