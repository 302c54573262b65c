//! k-nearest-neighbour search with kiddo's immutable k-d tree.
//!
//! kiddo's trees have the dimension as a const generic. Up to 16 columns the tree has the data's
//! own width; wider points are zero-padded to 32 or 64 columns (padding with zeros leaves every
//! Euclidean distance unchanged). kiddo splits on the dimensions in turn (`level % K`), so a
//! padded column wastes every `K`-th level of the tree: a 12-D set in a 16-wide tree took 25 %
//! more query time than in a 12-wide one (`docs/lle.md`). Items are `u32` (kiddo's default), so
//! an index holds at most `u32::MAX` points.

use std::num::NonZeroUsize;

use kiddo::{ImmutableKdTree, SquaredEuclidean};
use rayon::prelude::*;
use triseme_core::Matrix;

use crate::LleError;

/// Largest number of columns the index supports.
pub const MAX_DIM: usize = 64;

/// One tree per supported width: the data's own up to 16 columns, then 32 and 64.
macro_rules! trees {
    ($($v:ident = $k:literal),* $(,)?) => {
        enum Tree {
            $($v(ImmutableKdTree<f64, $k>),)*
        }

        impl Tree {
            fn build(points: &Matrix) -> Result<Tree, LleError> {
                let dim = points.cols();
                $(if dim <= $k {
                    return Ok(Tree::$v(build::<$k>(points)?));
                })*
                Err(LleError::UnsupportedDimension { dim, max: MAX_DIM })
            }

            fn query(&self, q: &[f64], k: usize) -> Vec<(u32, f64)> {
                match self {
                    $(Tree::$v(t) => query(t, q, k),)*
                }
            }
        }
    };
}

trees!(
    D1 = 1,
    D2 = 2,
    D3 = 3,
    D4 = 4,
    D5 = 5,
    D6 = 6,
    D7 = 7,
    D8 = 8,
    D9 = 9,
    D10 = 10,
    D11 = 11,
    D12 = 12,
    D13 = 13,
    D14 = 14,
    D15 = 15,
    D16 = 16,
    D32 = 32,
    D64 = 64,
);

/// A k-d tree over the rows of a matrix.
pub struct KnnIndex {
    tree: Tree,
    dim: usize,
    len: usize,
}

impl std::fmt::Debug for KnnIndex {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("KnnIndex").field("dim", &self.dim).field("len", &self.len).finish()
    }
}

fn padded<const K: usize>(points: &Matrix) -> Vec<[f64; K]> {
    points
        .iter_rows()
        .map(|r| {
            let mut a = [0.0; K];
            a[..r.len()].copy_from_slice(r);
            a
        })
        .collect()
}

fn build<const K: usize>(points: &Matrix) -> Result<ImmutableKdTree<f64, K>, LleError> {
    ImmutableKdTree::new_from_slice(&padded::<K>(points))
        .map_err(|e| LleError::Numerical { stage: "k-d tree construction", detail: format!("{e:?}") })
}

fn query<const K: usize>(tree: &ImmutableKdTree<f64, K>, q: &[f64], k: usize) -> Vec<(u32, f64)> {
    let mut a = [0.0; K];
    a[..q.len()].copy_from_slice(q);
    let Some(k) = NonZeroUsize::new(k) else { return Vec::new() };
    tree.query(&a)
        .nearest_n::<SquaredEuclidean<f64>>(k)
        .execute()
        .into_iter()
        .map(|n| (n.item, n.distance))
        .collect()
}

impl KnnIndex {
    /// Builds an index over the rows of `points` (assumed finite; callers validate).
    pub fn new(points: &Matrix) -> Result<KnnIndex, LleError> {
        let dim = points.cols();
        if dim == 0 || dim > MAX_DIM {
            return Err(LleError::UnsupportedDimension { dim, max: MAX_DIM });
        }
        if points.rows() > u32::MAX as usize {
            return Err(LleError::InvalidParameter {
                name: "points.rows",
                value: points.rows() as f64,
                expected: "at most u32::MAX rows",
            });
        }
        let tree = Tree::build(points)?;
        Ok(KnnIndex { tree, dim, len: points.rows() })
    }

    /// Number of indexed points.
    pub fn len(&self) -> usize {
        self.len
    }

    /// True when the index holds no point.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// Number of columns of the indexed points.
    pub fn dim(&self) -> usize {
        self.dim
    }

    /// The `k` nearest indexed points of `q` as `(index, squared distance)`, nearest first.
    ///
    /// # Panics
    /// If `q.len() != self.dim()`.
    pub fn nearest(&self, q: &[f64], k: usize) -> Vec<(usize, f64)> {
        assert_eq!(q.len(), self.dim, "query length");
        let k = k.min(self.len);
        let mut out: Vec<(usize, f64)> =
            self.tree.query(q, k).into_iter().map(|(i, d)| (i as usize, d)).collect();
        // Deterministic order under ties: by distance, then index.
        out.sort_by(|a, b| a.1.total_cmp(&b.1).then(a.0.cmp(&b.0)));
        out
    }

    /// For every row `i` of `points` (the indexed points), its `k` nearest other rows, as a
    /// row-major `n × k` index table (the point itself is excluded by index, so exact
    /// duplicates of it can be neighbours), nearest first.
    pub fn neighbours_of_all(&self, points: &Matrix, k: usize) -> Vec<u32> {
        assert_eq!(points.rows(), self.len, "points must be the indexed points");
        assert!(k < self.len, "k must be below the number of points");
        if brute_force_pays(points.rows(), points.cols()) {
            return brute_table(points, k);
        }
        self.tree_table(points, k)
    }

    /// [`KnnIndex::neighbours_of_all`] through the k-d tree.
    fn tree_table(&self, points: &Matrix, k: usize) -> Vec<u32> {
        let mut out = vec![0u32; points.rows() * k];
        out.par_chunks_mut(k).enumerate().for_each(|(i, dst)| {
            let found = self.nearest(points.row(i), k + 1);
            others(dst, i, found.into_iter().map(|(idx, _)| idx));
        });
        out
    }
}

/// Fills `dst` (a row of a neighbour table) with the first `dst.len()` of `nearest` (nearest
/// first) other than row `i` itself.
fn others(dst: &mut [u32], i: usize, nearest: impl Iterator<Item = usize>) {
    let mut j = 0;
    for idx in nearest.filter(|&idx| idx != i).take(dst.len()) {
        dst[j] = idx as u32;
        j += 1;
    }
    debug_assert_eq!(j, dst.len());
}

/// Whether the all-points table of `n` points in `dim` columns is computed by brute force
/// ([`brute_table`], `n² · dim` work) rather than through the tree: above 16 columns (the tree
/// is zero-padded to 32 or 64 columns, splits on the columns in turn and prunes little) and up to
/// [`BRUTE_POINTS_PER_COLUMN`] points per column. Measured on one core on 6-branch stars
/// (`docs/lle.md`, "k-NN above 16 columns"), tree against brute force: 10,000 points, 27 columns
/// 0.52–0.56 s against 0.25–0.26 s; 30,000 points, 17 columns 2.9 s against 1.6 s, 27 columns
/// 5.9 s against 2.9 s; 50,000 points, 17 columns 12.1 s against 4.6 s; 60,000 points, 27
/// columns 23.5 s against 8.5 s. At 12 and 16 columns the two are even, at 6 and 8 the tree is
/// 2–4× faster. The choice changes only the time: the tables are the same (under exact ties the
/// tree may pick any of the tied points, brute force the lowest indices).
fn brute_force_pays(n: usize, dim: usize) -> bool {
    dim > 16 && n <= BRUTE_POINTS_PER_COLUMN * dim
}

/// Brute force is used up to this many points per column (34,000 at 17 columns, 54,000 at 27,
/// 128,000 at 64): as far as it was measured to win, not further, because on data of a low
/// intrinsic dimension the tree's cost may grow more slowly than the `n^1.9` of these stars.
const BRUTE_POINTS_PER_COLUMN: usize = 2000;

/// Queries of one register tile.
const QUERY_TILE: usize = 4;

/// Points of one register tile (two AVX2 vectors of `f64`).
const POINT_TILE: usize = 8;

/// Queries handled by one task (their tiles read the same panels while they are in cache).
const QUERY_BLOCK: usize = 64;

/// The `k` nearest other rows of every row by brute force, exactly as the tree gives them: the
/// same squared distances bit for bit (the sum over the columns in order of `(q − x)²`, as
/// kiddo's `SquaredEuclidean` adds them; padding zeros add nothing), the `k + 1` nearest by
/// (distance, index), the row itself left out by index.
#[allow(clippy::needless_range_loop)] // packing: two indices per entry
fn brute_table(points: &Matrix, k: usize) -> Vec<u32> {
    let (n, dim) = (points.rows(), points.cols());
    // Panels of POINT_TILE points, column after column, so that a tile's reads are contiguous;
    // the last panel is filled up with copies of the last point (indices past n are skipped).
    let panels = n.div_ceil(POINT_TILE);
    let mut panel = vec![[0.0f64; POINT_TILE]; panels * dim];
    for p in 0..panels {
        for l in 0..POINT_TILE {
            let j = (p * POINT_TILE + l).min(n - 1);
            for (c, &v) in points.row(j).iter().enumerate() {
                panel[p * dim + c][l] = v;
            }
        }
    }
    let k1 = k + 1;
    let mut out = vec![0u32; n * k];
    out.par_chunks_mut(QUERY_BLOCK * k).enumerate().for_each(|(b, dst)| {
        let first = b * QUERY_BLOCK;
        let rows = dst.len() / k;
        let found = Block { panel: &panel, n, dim, points, first, rows, k1 }.nearest();
        for (r, (best, dst)) in found.iter().zip(dst.chunks_exact_mut(k)).enumerate() {
            others(dst, first + r, best.iter().map(|&(_, idx)| idx as usize));
        }
    });
    out
}

/// One task of [`brute_table`]: the `k1` nearest points (by squared distance, then index) of
/// rows `first..first + rows` of `points`, against all `n` points in `panel` (its layout).
#[derive(Clone, Copy)]
struct Block<'a> {
    panel: &'a [[f64; POINT_TILE]],
    n: usize,
    dim: usize,
    points: &'a Matrix,
    first: usize,
    rows: usize,
    k1: usize,
}

impl pulp::WithSimd for Block<'_> {
    type Output = Vec<Vec<(f64, u32)>>;
    #[inline(always)]
    fn with_simd<S: pulp::Simd>(self, _simd: S) -> Self::Output {
        self.nearest_inline()
    }
}

/// Inserts point `j` at squared distance `d` into `list` (the `k1` nearest so far, ascending by
/// (distance, index)) when it belongs there; returns the new cut-off distance.
#[inline(always)]
fn offer(list: &mut Vec<(f64, u32)>, d: f64, j: u32, k1: usize) -> f64 {
    if list.len() == k1 && (d, j) >= (list[k1 - 1].0, list[k1 - 1].1) {
        return list[k1 - 1].0;
    }
    let at = list.partition_point(|e| (e.0, e.1) < (d, j));
    list.insert(at, (d, j));
    list.truncate(k1);
    if list.len() == k1 { list[k1 - 1].0 } else { f64::INFINITY }
}

impl Block<'_> {
    /// The nearest points of the block's rows, compiled for the widest SIMD the CPU has.
    fn nearest(self) -> Vec<Vec<(f64, u32)>> {
        pulp::Arch::new().dispatch(self)
    }

    /// [`Block::nearest`]'s body, compiled for the widest SIMD the CPU has (`pulp`). A tile of
    /// QUERY_TILE queries × POINT_TILE points keeps its sums in registers over all columns; the
    /// compiler vectorises them across the points without reordering or fusing the operations,
    /// so the distances are the same bits on every CPU.
    #[inline(always)]
    #[allow(clippy::needless_range_loop)] // fixed-size tile loops the compiler unrolls into registers
    fn nearest_inline(self) -> Vec<Vec<(f64, u32)>> {
        let Block { panel, n, dim, points, first, rows, k1 } = self;
        let mut best: Vec<Vec<(f64, u32)>> = (0..rows).map(|_| Vec::with_capacity(k1 + 1)).collect();
        let tiles = rows.div_ceil(QUERY_TILE);
        let mut cutoff = vec![f64::INFINITY; tiles * QUERY_TILE];
        // The queries, QUERY_TILE at a time, column after column (missing rows repeat the last).
        let mut q = vec![[0.0f64; QUERY_TILE]; tiles * dim];
        for t in 0..tiles {
            for r in 0..QUERY_TILE {
                let row = points.row(first + (t * QUERY_TILE + r).min(rows - 1));
                for (c, &v) in row.iter().enumerate() {
                    q[t * dim + c][r] = v;
                }
            }
        }
        for (p, xs) in panel.chunks_exact(dim).enumerate() {
            for (t, qs) in q.chunks_exact(dim).enumerate() {
                let mut acc = [[0.0f64; POINT_TILE]; QUERY_TILE];
                for (x, qc) in xs.iter().zip(qs) {
                    for r in 0..QUERY_TILE {
                        for l in 0..POINT_TILE {
                            let d = qc[r] - x[l];
                            acc[r][l] += d * d;
                        }
                    }
                }
                for r in 0..QUERY_TILE {
                    let qi = t * QUERY_TILE + r;
                    let cut = cutoff[qi];
                    if qi >= rows || !acc[r].iter().any(|&d| d <= cut) {
                        continue;
                    }
                    for (l, &d) in acc[r].iter().enumerate() {
                        let j = p * POINT_TILE + l;
                        // At the cut-off distance a lower index still displaces a higher one.
                        if d <= cutoff[qi] && j < n {
                            cutoff[qi] = offer(&mut best[qi], d, j as u32, k1);
                        }
                    }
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
    use rand_chacha::ChaCha8Rng;

    /// Random rows, a quarter of them clustered around seven centres (near ties), and, with
    /// `duplicates`, three exact copies of row 10.
    fn points(n: usize, dim: usize, seed: u64, duplicates: bool) -> Matrix {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let mut data: Vec<f64> = (0..n * dim).map(|_| rng.random::<f64>()).collect();
        for r in 0..n / 4 {
            for c in 0..dim {
                data[r * dim + c] = data[(r % 7) * dim + c] + 1e-6 * rng.random::<f64>();
            }
        }
        if duplicates {
            for r in [n - 1, n - 2, n - 3] {
                let (a, b) = data.split_at_mut(r * dim);
                b[..dim].copy_from_slice(&a[dim * 10..dim * 11]);
            }
        }
        Matrix::new(n, dim, data).unwrap()
    }

    fn sq(a: &[f64], b: &[f64]) -> f64 {
        a.iter().zip(b).fold(0.0, |s, (x, y)| s + (x - y) * (x - y))
    }

    /// Brute force and the tree give the same table, entry for entry, at exact and padded
    /// widths, without exact ties.
    #[test]
    fn the_brute_force_table_is_the_tree_table() {
        for (n, dim, seed) in [(700, 17, 1u64), (1_000, 27, 2), (513, 40, 3), (300, 64, 4), (600, 5, 5)] {
            let pts = points(n, dim, seed, false);
            let index = KnnIndex::new(&pts).unwrap();
            for k in [1, 6, 12] {
                assert_eq!(brute_table(&pts, k), index.tree_table(&pts, k), "n {n}, dim {dim}, k {k}");
            }
        }
    }

    /// Under exact ties the tree may return any of the tied points; brute force returns the
    /// lowest indices. Both are nearest-neighbour tables: the same distances row by row.
    #[test]
    fn with_exact_duplicates_both_tables_hold_the_same_distances() {
        for (n, dim, seed) in [(700, 17, 1u64), (1_000, 27, 2)] {
            let pts = points(n, dim, seed, true);
            let index = KnnIndex::new(&pts).unwrap();
            let k = 6;
            let (b, t) = (brute_table(&pts, k), index.tree_table(&pts, k));
            for i in 0..n {
                let d = |table: &[u32]| -> Vec<f64> {
                    table[i * k..(i + 1) * k].iter().map(|&j| sq(pts.row(i), pts.row(j as usize))).collect()
                };
                assert_eq!(d(&b), d(&t), "row {i}");
                assert!(!b[i * k..(i + 1) * k].contains(&(i as u32)));
            }
        }
    }
}
