//! The fit's stages one by one, for benchmarks and for comparing a stage in isolation.
//!
//! `Lle::fit` (the [`triseme_core::Embedding`] implementation of [`crate::Lle`]) is the normal entry point; these functions expose its pieces with the
//! same validation (a [`CostMatrix`] is the k-NN graph, the local weights and `M`).

use triseme_core::Matrix;

use crate::eigen::{self, LobpcgOptions};
use crate::model::{self, Graph};
use crate::{LleError, LleParams};

/// The assembled LLE problem of a point set: k-NN graph (checked for duplicates and
/// connectivity), regularised local weights and the sparse `M = (I − W)ᵀ(I − W)`.
pub struct CostMatrix {
    graph: Graph,
}

impl std::fmt::Debug for CostMatrix {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("CostMatrix").field("n", &self.graph.m.n).field("nnz", &self.graph.m.nnz()).finish()
    }
}

impl CostMatrix {
    /// k-NN search, weights and assembly with `params.neighbors` and `params.reg`.
    pub fn build(points: &Matrix, params: &LleParams) -> Result<CostMatrix, LleError> {
        let lle = params.clone().validate()?;
        model::check_points(points, lle.params().neighbors, lle.params().dim)?;
        Ok(CostMatrix { graph: model::build_graph(points, params.neighbors, params.reg)? })
    }

    /// Number of points.
    pub fn len(&self) -> usize {
        self.graph.m.n
    }

    /// True for an empty problem (never, after a successful build).
    pub fn is_empty(&self) -> bool {
        self.graph.m.n == 0
    }

    /// Stored non-zeros of `M`.
    pub fn nnz(&self) -> usize {
        self.graph.m.nnz()
    }

    /// Non-zeros of the Cholesky factor of `M` after AMD ordering (symbolic analysis only).
    pub fn factor_nnz(&self) -> Result<usize, LleError> {
        Ok(eigen::symbolic_factor(&self.graph.m)?.len_val())
    }

    /// The exact direct eigen-solve: the `params.dim` smallest non-zero eigenvalues and their
    /// orthonormal eigenvectors (`n × dim`).
    pub fn solve_direct(&self, params: &LleParams) -> Result<(Vec<f64>, Matrix), LleError> {
        let opts = LobpcgOptions {
            tol: params.tol,
            max_iter: params.max_iter,
            extra: params.dim.max(4),
            seed: params.seed,
        };
        let (res, _) =
            model::direct_solve(&self.graph.m, eigen::symbolic_factor(&self.graph.m)?, params.dim, opts)?;
        let v = Matrix::new(self.graph.m.n, params.dim, res.vectors).expect("n × d");
        Ok((res.values, v))
    }
}
