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
        let mut out = vec![0u32; points.rows() * k];
        out.par_chunks_mut(k).enumerate().for_each(|(i, dst)| {
            let found = self.nearest(points.row(i), k + 1);
            let mut j = 0;
            for (idx, _) in found {
                if idx != i && j < k {
                    dst[j] = idx as u32;
                    j += 1;
                }
            }
            debug_assert_eq!(j, k);
        });
        out
    }
}
