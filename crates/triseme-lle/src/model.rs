//! Parameters, fitting and the fitted embedding.

use std::time::Instant;

use rayon::prelude::*;
use triseme_core::{Embedded, Embedding, Matrix};

use crate::eigen::{self, CholeskyPrecond, LobpcgOptions};
use crate::knn::KnnIndex;
use crate::sparse::{self, Csr};
use crate::{LleError, subset, weights};

/// How the bottom eigenvectors of `M` are computed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub enum EigenSolver {
    /// [`EigenSolver::Direct`] when `N ≤ direct_max_points` and the symbolic Cholesky analysis
    /// of `M` predicts at most `max_factor_nnz` factor entries, else [`EigenSolver::Subset`].
    Auto,
    /// Exact: LOBPCG preconditioned by the sparse Cholesky factor of `M + τI` (shift-and-invert).
    Direct,
    /// Approximate: the exact LLE of every `⌈N / subset_points⌉`-th point, every other point
    /// placed out of sample (its reconstruction weights on its nearest subset points).
    Subset,
}

/// LLE parameters as the user gives them; [`LleParams::validate`] turns them into an [`Lle`].
#[derive(Debug, Clone, PartialEq)]
pub struct LleParams {
    /// Neighbourhood size `k` (the paper: 6).
    pub neighbors: usize,
    /// Embedding dimension `d` (the paper: 6).
    pub dim: usize,
    /// Regularisation of the local Gram matrices, scikit-learn's convention (`1e-3`).
    pub reg: f64,
    /// Relative residual tolerance of the eigenpairs: `‖Mv − θv‖ ≤ tol · θ`.
    pub tol: f64,
    /// Iteration cap of the eigen-solver.
    pub max_iter: usize,
    /// Seed of the solver's random start (results are deterministic for a given seed).
    pub seed: u64,
    /// Eigen-solver choice.
    pub solver: EigenSolver,
    /// Largest Cholesky factor (non-zeros) [`EigenSolver::Auto`] accepts for the direct solver.
    pub max_factor_nnz: usize,
    /// [`EigenSolver::Auto`] goes straight to the subset route above this many points.
    pub direct_max_points: usize,
    /// [`EigenSolver::Subset`]: target size of the subset.
    pub subset_points: usize,
}

impl Default for LleParams {
    fn default() -> LleParams {
        LleParams {
            neighbors: 6,
            dim: 6,
            reg: 1e-3,
            tol: 1e-8,
            max_iter: 300,
            seed: 0,
            solver: EigenSolver::Auto,
            max_factor_nnz: 400_000_000,
            direct_max_points: 120_000,
            subset_points: 20_000,
        }
    }
}

/// Validated LLE parameters: the only way to fit.
#[derive(Debug, Clone, PartialEq)]
pub struct Lle {
    params: LleParams,
}

impl LleParams {
    /// Checks every parameter once.
    pub fn validate(self) -> Result<Lle, LleError> {
        let bad = |name, value: f64, expected| Err(LleError::InvalidParameter { name, value, expected });
        if self.neighbors == 0 {
            return bad("neighbors", 0.0, "at least 1");
        }
        if self.dim == 0 {
            return bad("dim", 0.0, "at least 1");
        }
        if !(self.reg.is_finite() && self.reg > 0.0) {
            return bad("reg", self.reg, "finite and > 0");
        }
        if !(self.tol.is_finite() && self.tol > 0.0 && self.tol < 1.0) {
            return bad("tol", self.tol, "in (0, 1)");
        }
        if self.max_iter == 0 {
            return bad("max_iter", 0.0, "at least 1");
        }
        if self.subset_points < 2 * self.neighbors.max(self.dim + 1) {
            return bad("subset_points", self.subset_points as f64, "at least 2 · max(neighbors, dim + 1)");
        }
        if self.max_factor_nnz == 0 {
            return bad("max_factor_nnz", 0.0, "at least 1");
        }
        Ok(Lle { params: self })
    }
}

impl Lle {
    /// The validated parameters.
    pub fn params(&self) -> &LleParams {
        &self.params
    }
}

/// Which solver actually ran, with its size figures.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum SolverUsed {
    /// Direct (shift-and-invert) solve.
    Direct {
        /// Non-zeros of the Cholesky factor.
        factor_nnz: usize,
        /// The diagonal shift `τ` of the factored `M + τI`.
        shift: f64,
    },
    /// Subset solve (approximate): direct solve on a subset, the rest placed out of sample.
    Subset {
        /// Points in the subset.
        subset_points: usize,
        /// Non-zeros of the subset's Cholesky factor.
        factor_nnz: usize,
    },
}

/// Diagnostics of one fit.
#[derive(Debug, Clone, PartialEq)]
pub struct FitReport {
    /// The solver that ran.
    pub solver: SolverUsed,
    /// The `d` smallest non-zero eigenvalues of `M` (ascending).
    pub eigenvalues: Vec<f64>,
    /// Eigen-solver iterations.
    pub iterations: usize,
    /// Largest relative residual `‖Mv − θv‖/θ` of the returned eigenpairs.
    pub max_rel_residual: f64,
    /// `‖VᵀV − I‖_max` of the returned basis.
    pub orthonormality: f64,
    /// Non-zeros of the `M` that was solved (the subset's for [`SolverUsed::Subset`]).
    pub m_nnz: usize,
    /// Seconds spent in: k-NN search and graph checks, local weights and assembly of `M`, the
    /// eigen-solve (factorization included), out-of-sample placement (subset route only).
    pub seconds: [f64; 4],
}

/// A fitted LLE: coordinates of the training points and the out-of-sample map.
#[derive(Debug)]
pub struct LleEmbedding {
    points: Matrix,
    coordinates: Matrix,
    /// The k-d tree over the anchor rows (all rows, or the subset of the subset route).
    index: KnnIndex,
    /// Training rows the index holds (`None`: all of them, in order).
    anchors: Option<Vec<usize>>,
    neighbors: usize,
    reg: f64,
    report: FitReport,
}

impl LleEmbedding {
    /// Fit diagnostics.
    pub fn report(&self) -> &FitReport {
        &self.report
    }

    /// The training points.
    pub fn points(&self) -> &Matrix {
        &self.points
    }

    /// Places `point` out of sample: its reconstruction weights on its `neighbors` nearest
    /// anchor points (the same regularisation as the fit), applied to their coordinates. The
    /// anchors are all training points after a direct fit, and the subset after a subset fit
    /// (so a training point outside the subset is placed exactly as the fit placed it). A point
    /// equal to an anchor gets that anchor's coordinates.
    pub fn try_place(&self, point: &[f64]) -> Result<Vec<f64>, LleError> {
        if point.len() != self.points.cols() {
            return Err(LleError::WrongLength { expected: self.points.cols(), got: point.len() });
        }
        if let Some(col) = point.iter().position(|v| !v.is_finite()) {
            return Err(LleError::NonFinite { row: 0, col, value: point[col] });
        }
        let row = |j: usize| self.anchors.as_ref().map_or(j, |a| a[j]);
        let nb: Vec<(usize, f64)> =
            self.index.nearest(point, self.neighbors).into_iter().map(|(j, d)| (row(j), d)).collect();
        let d = self.coordinates.cols();
        if nb.first().is_some_and(|n| n.1 == 0.0) {
            return Ok(self.coordinates.row(nb[0].0).to_vec());
        }
        let rows: Vec<&[f64]> = nb.iter().map(|n| self.points.row(n.0)).collect();
        let mut w = vec![0.0; rows.len()];
        let mut scratch = Vec::new();
        weights::barycenter(point, &rows, self.reg, &mut w, &mut scratch).map_err(|detail| {
            LleError::Numerical { stage: "out-of-sample weights", detail: detail.into() }
        })?;
        let mut out = vec![0.0; d];
        for (n, wj) in nb.iter().zip(&w) {
            out.iter_mut().zip(self.coordinates.row(n.0)).for_each(|(o, c)| *o += wj * c);
        }
        Ok(out)
    }

    /// Places every row of `points` (in parallel); an error names the first bad row.
    pub fn place_all(&self, points: &Matrix) -> Result<Matrix, LleError> {
        let d = self.coordinates.cols();
        let rows: Result<Vec<Vec<f64>>, LleError> = (0..points.rows())
            .into_par_iter()
            .map(|i| {
                self.try_place(points.row(i)).map_err(|e| match e {
                    LleError::NonFinite { col, value, .. } => LleError::NonFinite { row: i, col, value },
                    other => other,
                })
            })
            .collect();
        let data: Vec<f64> = rows?.into_iter().flatten().collect();
        Ok(Matrix::new(points.rows(), d, data).expect("d values per row"))
    }
}

impl Embedded for LleEmbedding {
    type Error = LleError;

    fn coordinates(&self) -> &Matrix {
        &self.coordinates
    }

    /// [`LleEmbedding::try_place`]: a point of the wrong length or with non-finite values is an
    /// error.
    fn place(&self, point: &[f64]) -> Result<Vec<f64>, LleError> {
        self.try_place(point)
    }
}

impl Embedding for Lle {
    type Embedded = LleEmbedding;
    type Error = LleError;

    fn fit(&self, points: &Matrix) -> Result<LleEmbedding, LleError> {
        self.fit_points(points)
    }
}

/// Rejects non-finite values and sizes LLE cannot handle.
pub(crate) fn check_points(points: &Matrix, k: usize, d: usize) -> Result<(), LleError> {
    let cols = points.cols();
    if cols == 0 || cols > crate::MAX_DIM {
        return Err(LleError::UnsupportedDimension { dim: cols, max: crate::MAX_DIM });
    }
    if let Some(pos) = points.as_slice().iter().position(|v| !v.is_finite()) {
        return Err(LleError::NonFinite { row: pos / cols, col: pos % cols, value: points.as_slice()[pos] });
    }
    let needed = k.max(d + 1);
    if points.rows() <= needed {
        return Err(LleError::TooFewPoints { needed, got: points.rows() });
    }
    Ok(())
}

/// The k-NN table, local weights and `M` of a point set.
pub(crate) struct Graph {
    pub index: KnnIndex,
    pub m: Csr,
    pub seconds: [f64; 2],
}

pub(crate) fn build_graph(points: &Matrix, k: usize, reg: f64) -> Result<Graph, LleError> {
    let t0 = Instant::now();
    let n = points.rows();
    let index = KnnIndex::new(points)?;
    let tb = t0.elapsed().as_secs_f64();
    let neighbours = index.neighbours_of_all(points, k);
    let tq = t0.elapsed().as_secs_f64();
    // A point whose k-th neighbour is at distance 0 sits in a clump of > k exact duplicates.
    if let Some(row) = (0..n).into_par_iter().find_first(|&i| {
        let last = neighbours[i * k + k - 1] as usize;
        points.row(i) == points.row(last)
    }) {
        return Err(LleError::Duplicates { row, neighbors: k });
    }
    sparse::check_connected(n, k, &neighbours)?;
    let t1 = Instant::now();
    let mut w = vec![0.0; n * k];
    w.par_chunks_mut(k).enumerate().try_for_each_init(Vec::new, |scratch, (i, out)| {
        let rows: Vec<&[f64]> =
            neighbours[i * k..(i + 1) * k].iter().map(|&j| points.row(j as usize)).collect();
        weights::barycenter(points.row(i), &rows, reg, out, scratch).map_err(|detail| LleError::Numerical {
            stage: "local weights",
            detail: format!("point {i}: {detail}"),
        })
    })?;
    weights::check_finite(&w, k)?;
    let tw = t1.elapsed().as_secs_f64();
    let m = sparse::cost_matrix(n, k, &neighbours, &w);
    let t2 = Instant::now();
    if std::env::var_os("TRISEME_LLE_TRACE").is_some() {
        eprintln!(
            "graph: k-d tree {tb:.4}s, k-NN queries {:.4}s, checks {:.4}s, weights {tw:.4}s, assembly of M {:.4}s",
            tq - tb,
            (t1 - t0).as_secs_f64() - tq,
            (t2 - t1).as_secs_f64() - tw
        );
    }
    Ok(Graph { index, m, seconds: [(t1 - t0).as_secs_f64(), (t2 - t1).as_secs_f64()] })
}

/// Shift-and-invert LOBPCG with the exact Cholesky factor.
pub(crate) fn direct_solve(
    m: &Csr,
    symbolic: faer::sparse::linalg::cholesky::SymbolicCholesky<usize>,
    d: usize,
    opts: LobpcgOptions,
) -> Result<(eigen::EigenResult, SolverUsed), LleError> {
    let factor_nnz = symbolic.len_val();
    let diag = m.diagonal();
    let mean_diag = diag.iter().sum::<f64>() / diag.len() as f64;
    let mut shift = 1e-13 * mean_diag;
    let mut last_err = None;
    for _ in 0..4 {
        let t = Instant::now();
        match CholeskyPrecond::new(m, &symbolic, shift) {
            Ok(pre) => {
                let tf = t.elapsed().as_secs_f64();
                let res = eigen::lobpcg(m, &pre, d, None, opts)?;
                if std::env::var_os("TRISEME_LLE_TRACE").is_some() {
                    eprintln!("numeric factor {tf:.3}s, lobpcg {:.3}s", t.elapsed().as_secs_f64() - tf);
                }
                return Ok((res, SolverUsed::Direct { factor_nnz, shift }));
            }
            Err(e) => {
                last_err = Some(e);
                shift *= 100.0;
            }
        }
    }
    Err(last_err.expect("at least one attempt"))
}

impl Lle {
    fn fit_points(&self, points: &Matrix) -> Result<LleEmbedding, LleError> {
        let p = &self.params;
        check_points(points, p.neighbors, p.dim)?;
        let opts = LobpcgOptions { tol: p.tol, max_iter: p.max_iter, extra: p.dim.max(4), seed: p.seed };
        let n = points.rows();
        let trace = std::env::var_os("TRISEME_LLE_TRACE").is_some();
        let direct = match p.solver {
            EigenSolver::Direct => true,
            EigenSolver::Subset => false,
            EigenSolver::Auto => n <= p.direct_max_points,
        };
        if direct {
            let graph = build_graph(points, p.neighbors, p.reg)?;
            let t2 = Instant::now();
            let symbolic = eigen::symbolic_factor(&graph.m)?;
            if trace {
                eprintln!(
                    "symbolic {:.3}s nnz {} multiply-adds {:.3e}",
                    t2.elapsed().as_secs_f64(),
                    symbolic.len_val(),
                    eigen::factor_flops(&symbolic)
                );
            }
            if p.solver == EigenSolver::Direct || symbolic.len_val() <= p.max_factor_nnz {
                let (res, solver) = direct_solve(&graph.m, symbolic, p.dim, opts)?;
                let seconds = [graph.seconds[0], graph.seconds[1], t2.elapsed().as_secs_f64(), 0.0];
                let report = FitReport {
                    solver,
                    eigenvalues: res.values.clone(),
                    iterations: res.iterations,
                    max_rel_residual: res.max_rel_residual,
                    orthonormality: res.orthonormality,
                    m_nnz: graph.m.nnz(),
                    seconds,
                };
                let coordinates = Matrix::new(n, p.dim, res.vectors).expect("n × d");
                return Ok(LleEmbedding {
                    points: points.clone(),
                    coordinates,
                    index: graph.index,
                    anchors: None,
                    neighbors: p.neighbors,
                    reg: p.reg,
                    report,
                });
            }
        }
        let sub = subset::solve(points, p, opts)?;
        let seconds = sub.seconds;
        let report = FitReport {
            solver: sub.solver,
            eigenvalues: sub.result.values.clone(),
            iterations: sub.result.iterations,
            max_rel_residual: sub.result.max_rel_residual,
            orthonormality: sub.result.orthonormality,
            m_nnz: sub.m_nnz,
            seconds,
        };
        let coordinates = Matrix::new(n, p.dim, sub.coordinates).expect("n × d");
        Ok(LleEmbedding {
            points: points.clone(),
            coordinates,
            index: sub.index,
            anchors: Some(sub.rows),
            neighbors: p.neighbors,
            reg: p.reg,
            report,
        })
    }
}
