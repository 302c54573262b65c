//! The large-N route: LLE of a subset, every other point placed out of sample.
//!
//! Measured on the star data (see `docs/lle.md`): the Cholesky factor of `M` grows from 27 M
//! non-zeros at 17k points to 269 M at 50k and billions beyond, and a coarse-to-fine
//! refinement (prolonged coarse eigenvectors + LOBPCG with a two-level preconditioner) does
//! not work because LLE's bottom eigenvectors (eigenvalues ~1e-9) are not interpolable: the
//! prolonged vectors had Rayleigh quotients of 1e-2. So above the direct solver's budget, the
//! embedding is computed on every `⌈N / subset_points⌉`-th sample (time order: the subset has
//! the data's density) with the exact direct solver, and every other sample gets the
//! out-of-sample coordinates (its regularised reconstruction weights on its `k` nearest
//! subset samples applied to their coordinates) — the paper's own scheme for frames removed
//! by thinning. It is an approximation of the full LLE, reported as such ([`SolverUsed::Subset`]).

use std::time::Instant;

use rayon::prelude::*;
use triseme_core::Matrix;

use crate::LleError;
use crate::eigen::{self, EigenResult, LobpcgOptions};
use crate::knn::KnnIndex;
use crate::model::{self, LleParams, SolverUsed};
use crate::weights;

/// The subset's rows (indices) for `n` points.
pub(crate) fn subset_rows(n: usize, target: usize) -> Vec<usize> {
    let stride = n.div_ceil(target.clamp(1, n.max(1)));
    (0..n).step_by(stride.max(1)).collect()
}

/// What the subset route computed.
pub(crate) struct SubsetFit {
    /// Row-major `n × d` coordinates of all points.
    pub coordinates: Vec<f64>,
    /// The subset's eigen-result.
    pub result: EigenResult,
    pub solver: SolverUsed,
    pub m_nnz: usize,
    pub seconds: [f64; 4],
    /// The subset's rows and the k-d tree over them (the anchors of later placements).
    pub rows: Vec<usize>,
    pub index: KnnIndex,
}

/// Fits the subset and places all points.
pub(crate) fn solve(points: &Matrix, p: &LleParams, opts: LobpcgOptions) -> Result<SubsetFit, LleError> {
    let n = points.rows();
    let (k, d) = (p.neighbors, p.dim);
    let rows = subset_rows(n, p.subset_points);
    let sub_rows: Vec<&[f64]> = rows.iter().map(|&i| points.row(i)).collect();
    let sub = Matrix::from_rows(&sub_rows);
    let graph = model::build_graph(&sub, k, p.reg)?;
    let t2 = Instant::now();
    let symbolic = eigen::symbolic_factor(&graph.m)?;
    let factor_nnz = symbolic.len_val();
    let (res, _) = model::direct_solve(&graph.m, symbolic, d, opts)?;
    let t3 = Instant::now();
    let mut coords = vec![0.0; n * d];
    let mut in_subset = vec![usize::MAX; n];
    for (j, &i) in rows.iter().enumerate() {
        in_subset[i] = j;
    }
    coords.par_chunks_mut(d).enumerate().try_for_each_init(Vec::new, |scratch, (i, out)| {
        if in_subset[i] != usize::MAX {
            let j = in_subset[i];
            out.copy_from_slice(&res.vectors[j * d..(j + 1) * d]);
            return Ok(());
        }
        let nb = graph.index.nearest(points.row(i), k);
        if nb[0].1 == 0.0 {
            let j = nb[0].0;
            out.copy_from_slice(&res.vectors[j * d..(j + 1) * d]);
            return Ok(());
        }
        let nrows: Vec<&[f64]> = nb.iter().map(|x| sub.row(x.0)).collect();
        let mut w = vec![0.0; k];
        weights::barycenter(points.row(i), &nrows, p.reg, &mut w, scratch).map_err(|detail| {
            LleError::Numerical { stage: "out-of-sample weights", detail: format!("point {i}: {detail}") }
        })?;
        out.iter_mut().for_each(|v| *v = 0.0);
        for (x, wj) in nb.iter().zip(&w) {
            for (o, c) in out.iter_mut().zip(&res.vectors[x.0 * d..(x.0 + 1) * d]) {
                *o += wj * c;
            }
        }
        Ok(())
    })?;
    let seconds = [graph.seconds[0], graph.seconds[1], (t3 - t2).as_secs_f64(), t3.elapsed().as_secs_f64()];
    Ok(SubsetFit {
        coordinates: coords,
        result: res,
        solver: SolverUsed::Subset { subset_points: rows.len(), factor_nnz },
        m_nnz: graph.m.nnz(),
        seconds,
        rows,
        index: graph.index,
    })
}
