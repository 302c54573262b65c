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

    /// Every unordered pair of samples strictly closer than `sqrt(r2)`, as (later original
    /// index, earlier original index, squared distance), in an order that depends only on the
    /// tree: a self-join of the tree with itself, each pair of leaves whose boxes are close
    /// enough compared once. Half the distances of a query per sample, and no descent from the
    /// root for each; the work is split into node pairs run in parallel.
    pub(crate) fn pairs_within(&self, r2: f64) -> Vec<(u32, u32, f64)> {
        if self.nodes.is_empty() {
            return Vec::new();
        }
        // Enough node pairs for rayon to balance; each is then joined on one thread.
        let wanted = 64 * rayon::current_num_threads().max(1);
        let mut tasks = vec![(0u32, 0u32)];
        loop {
            let mut next = Vec::with_capacity(tasks.len() * 3);
            let mut split = false;
            for &(a, b) in &tasks {
                if self.pair_bound(a, b) >= r2 {
                    continue;
                }
                match self.children(a, b) {
                    Some(c) => {
                        next.extend(c.into_iter().flatten());
                        split = true;
                    }
                    None => next.push((a, b)),
                }
            }
            tasks = next;
            if !split || tasks.len() >= wanted {
                break;
            }
        }
        use rayon::prelude::*;
        let parts: Vec<Vec<(u32, u32, f64)>> = tasks
            .par_iter()
            .map_init(Vec::new, |stack, &task| {
                let mut out = Vec::new();
                self.join(task, r2, stack, &mut out);
                out
            })
            .collect();
        parts.concat()
    }

    /// The node pairs that node pair `(a, b)` splits into: a node with itself into its
    /// children's three pairs, two nodes by splitting the larger (`None` for leaves).
    fn children(&self, a: u32, b: u32) -> Option<[Option<(u32, u32)>; 3]> {
        let (na, nb) = (&self.nodes[a as usize], &self.nodes[b as usize]);
        if a == b {
            return (na.left != NONE).then_some([
                Some((na.left, na.left)),
                Some((na.right, na.right)),
                Some((na.left, na.right)),
            ]);
        }
        let (a_leaf, b_leaf) = (na.left == NONE, nb.left == NONE);
        if a_leaf && b_leaf {
            None
        } else if !a_leaf && (b_leaf || na.end - na.start >= nb.end - nb.start) {
            Some([Some((na.left, b)), Some((na.right, b)), None])
        } else {
            Some([Some((a, nb.left)), Some((a, nb.right)), None])
        }
    }

    fn join(&self, task: (u32, u32), r2: f64, stack: &mut Vec<(u32, u32)>, out: &mut Vec<(u32, u32, f64)>) {
        stack.clear();
        stack.push(task);
        while let Some((a, b)) = stack.pop() {
            if self.pair_bound(a, b) >= r2 {
                continue;
            }
            if let Some(c) = self.children(a, b) {
                stack.extend(c.into_iter().flatten());
                continue;
            }
            let (na, nb) = (&self.nodes[a as usize], &self.nodes[b as usize]);
            for p in na.start..na.end {
                let from = if a == b { p + 1 } else { nb.start };
                let x = self.point(p);
                for q in from..nb.end {
                    let d = sq_dist(x, self.point(q));
                    if d < r2 {
                        let (i, j) = (self.ids[p] as u32, self.ids[q] as u32);
                        out.push((i.max(j), i.min(j), d));
                    }
                }
            }
        }
    }

    /// Lower bound of the squared distance between any point of node `a` and any of node `b`:
    /// per coordinate the gap between the boxes, summed in coordinate order (each term is at
    /// most the corresponding term of any pair inside, so nothing closer is ever pruned).
    fn pair_bound(&self, a: u32, b: u32) -> f64 {
        if a == b {
            return 0.0;
        }
        let dim = self.dim;
        let ba = &self.boxes[a as usize * 2 * dim..(a as usize + 1) * 2 * dim];
        let bb = &self.boxes[b as usize * 2 * dim..(b as usize + 1) * 2 * dim];
        let (lo_a, hi_a) = ba.split_at(dim);
        let (lo_b, hi_b) = bb.split_at(dim);
        let mut s = 0.0;
        for k in 0..dim {
            let d = if hi_a[k] < lo_b[k] {
                lo_b[k] - hi_a[k]
            } else if hi_b[k] < lo_a[k] {
                lo_a[k] - hi_b[k]
            } else {
                0.0
            };
            s += d * d;
        }
        s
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

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    /// The self-join finds exactly the pairs (and the distances) that comparing every pair
    /// finds, with duplicate samples, ties and a radius from none to all pairs.
    #[test]
    fn the_self_join_finds_every_close_pair_and_no_other() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
        for (n, dim) in [(1, 3), (2, 1), (17, 2), (300, 3), (700, 8)] {
            let mut data: Vec<f64> = (0..n * dim).map(|_| rng.random_range(-1.0..1.0)).collect();
            // Every fifth sample repeats the one before it (zero distances, boxes of no width).
            for i in (5..n).step_by(5) {
                let (a, b) = data.split_at_mut(i * dim);
                b[..dim].copy_from_slice(&a[(i - 1) * dim..]);
            }
            let points = Matrix::new(n, dim, data).expect("matrix");
            let tree = KeptTree::new(&points);
            for r in [0.0, 1e-12, 0.1, 0.3, 0.7, 10.0] {
                let r2: f64 = r * r;
                let mut got = tree.pairs_within(r2);
                got.sort_by_key(|p| (p.0, p.1));
                let mut want = Vec::new();
                for i in 0..n {
                    for j in 0..i {
                        let d = sq_dist(points.row(i), points.row(j));
                        if d < r2 {
                            want.push((i as u32, j as u32, d));
                        }
                    }
                }
                assert_eq!(got, want, "n {n}, dim {dim}, radius {r}");
            }
        }
    }
}
