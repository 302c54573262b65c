//! The bottom eigenvectors of the sparse, positive semi-definite `M`: preconditioned LOBPCG
//! (Knyazev 2001) with the constant null vector deflated explicitly.
//!
//! The preconditioner is a [`Precond`]; the one in use is [`CholeskyPrecond`], an exact solve
//! with the sparse Cholesky factor of `M + τI` (faer, AMD ordering), i.e. LOBPCG on the
//! shift-and-invert operator, which converges in a handful of iterations. (A two-level
//! approximate inverse was tried for sizes whose factor does not fit and failed; see
//! `docs/lle.md`.)
//!
//! Every block is row-major `n × b` (`Vec<f64>`); dense products go through faer's matmul.
//! After convergence the result is verified independently (orthonormality, residuals,
//! orthogonality to the constant vector) and a failure is an error, never a silent result.

use std::time::Instant;

use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::matmul::matmul;
use faer::sparse::linalg::cholesky::{
    CholeskySymbolicParams, LltRef, SymbolicCholesky, SymbolicCholeskyRaw, SymmetricOrdering,
    factorize_symbolic_cholesky,
};
use faer::sparse::{SparseColMatRef, SymbolicSparseColMatRef};
use faer::{Accum, Conj, Mat, MatMut, MatRef, Par, Side};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;

use crate::LleError;
use crate::sparse::Csr;

/// An approximate (or exact) inverse of `M` applied to a block.
pub(crate) trait Precond: Sync {
    /// `out ≈ M⁻¹ r` for a row-major `n × b` block.
    fn apply(&self, r: &[f64], b: usize, out: &mut [f64]) -> Result<(), LleError>;
}

/// Numeric factorisations above this many multiply-adds run on all cores, lighter ones on one.
///
/// faer parallelises inside the dense work of each supernode; for a light factor the pieces are
/// small and the fork/join costs more than it gains. Measured, interleaved runs: the GRID lip
/// vectors (7.9e9 multiply-adds) factor in 0.20–0.41 s sequentially against 0.29–0.98 s with
/// `Par::rayon` on the shared 2-core machine; the 17,000-point star sets (1.9e10–3.9e10) and
/// 30,000 points (1.9e11) stay parallel. Bytes are the same either way.
const PARALLEL_FACTOR_FLOPS: f64 = 1.5e10;

/// Parallelism of the numeric factorisation of `symbolic` (see [`PARALLEL_FACTOR_FLOPS`]).
fn factor_par(symbolic: &SymbolicCholesky<usize>) -> Par {
    if factor_flops(symbolic) > PARALLEL_FACTOR_FLOPS { Par::rayon(0) } else { Par::Seq }
}

/// Parallelism of the dense block products (`n × ≤ 36` blocks) and of the factor's solves.
///
/// Sequential on purpose: the products are a few MFlop each, and faer's supernodal solve walks
/// the supernodes one after the other, handing every small per-supernode product to the pool.
/// With `Par::rayon` the fork/join overhead and gemm's spinning workers (which also steal the
/// cores from our own rayon loops, e.g. `Csr::mul_block`) cost more than they gain: on the
/// 10,733 GRID lip vectors the five 12-column solves took 0.17 s with `Par::rayon` and 0.08 s
/// sequential, the products of the same run 0.04 s and 0.02 s. faer gives the same bytes
/// either way (checked on the GRID lips and the 8,000-point star set).
fn dense_par() -> Par {
    Par::Seq
}

fn rm(x: &[f64], n: usize, b: usize) -> MatRef<'_, f64> {
    MatRef::from_row_major_slice(x, n, b)
}

fn rm_mut(x: &mut [f64], n: usize, b: usize) -> MatMut<'_, f64> {
    MatMut::from_row_major_slice_mut(x, n, b)
}

/// `xᵀ y` for row-major blocks `x: n × p`, `y: n × q`.
pub(crate) fn gram(x: &[f64], p: usize, y: &[f64], q: usize) -> Mat<f64> {
    let n = x.len() / p.max(1);
    let mut g = Mat::<f64>::zeros(p, q);
    if p > 0 && q > 0 {
        matmul(g.as_mut(), Accum::Replace, rm(x, n, p).transpose(), rm(y, n, q), 1.0, dense_par());
    }
    g
}

/// `x c` for a row-major block `x: n × p` and `c: p × q`, as a row-major `n × q` block.
pub(crate) fn times(x: &[f64], p: usize, c: MatRef<'_, f64>) -> Vec<f64> {
    let n = x.len() / p.max(1);
    let q = c.ncols();
    let mut out = vec![0.0; n * q];
    if p > 0 && q > 0 {
        matmul(rm_mut(&mut out, n, q), Accum::Replace, rm(x, n, p), c, 1.0, dense_par());
    }
    out
}

/// Subtracts every column's mean (projects out the constant vector).
pub(crate) fn deflate_constant(x: &mut [f64], b: usize) {
    let n = x.len() / b;
    let mut mean = vec![0.0; b];
    for row in x.chunks_exact(b) {
        mean.iter_mut().zip(row).for_each(|(m, v)| *m += v);
    }
    mean.iter_mut().for_each(|m| *m /= n as f64);
    x.par_chunks_mut(b).for_each(|row| row.iter_mut().zip(&mean).for_each(|(v, m)| *v -= m));
}

/// Concatenates row-major blocks column-wise.
fn hcat(blocks: &[(&[f64], usize)]) -> (Vec<f64>, usize) {
    let total: usize = blocks.iter().map(|b| b.1).sum();
    let n = blocks.iter().find(|b| b.1 > 0).map_or(0, |b| b.0.len() / b.1);
    let mut out = vec![0.0; n * total];
    out.par_chunks_mut(total).enumerate().for_each(|(r, dst)| {
        let mut o = 0;
        for (x, w) in blocks {
            dst[o..o + w].copy_from_slice(&x[r * w..(r + 1) * w]);
            o += w;
        }
    });
    (out, total)
}

/// Orthonormalises the columns of `s` (n × m) by SVQB (Stathopoulos & Wu 2002), dropping
/// directions whose relative singular value is below `drop`; returns the new column count.
fn svqb(s: &mut Vec<f64>, m: usize, drop: f64) -> Result<usize, LleError> {
    let g = gram(s, m, s, m);
    let d: Vec<f64> = (0..m).map(|i| 1.0 / g[(i, i)].max(f64::MIN_POSITIVE).sqrt()).collect();
    let mut gs = Mat::<f64>::zeros(m, m);
    for i in 0..m {
        for j in 0..m {
            gs[(i, j)] = d[i] * g[(i, j)] * d[j];
        }
    }
    let evd = gs
        .self_adjoint_eigen(Side::Lower)
        .map_err(|e| LleError::Numerical { stage: "orthonormalisation", detail: format!("{e:?}") })?;
    let lam = evd.S().column_vector();
    let u = evd.U();
    let lmax = (0..m).map(|i| lam[i]).fold(0.0, f64::max);
    if !(lmax.is_finite() && lmax > 0.0) {
        return Err(LleError::Numerical {
            stage: "orthonormalisation",
            detail: format!("Gram matrix has largest eigenvalue {lmax}"),
        });
    }
    let keep: Vec<usize> = (0..m).filter(|&i| lam[i] > drop * lmax).collect();
    let mut t = Mat::<f64>::zeros(m, keep.len());
    for (c, &i) in keep.iter().enumerate() {
        let scale = 1.0 / lam[i].sqrt();
        for r in 0..m {
            t[(r, c)] = d[r] * u[(r, i)] * scale;
        }
    }
    *s = times(s, m, t.as_ref());
    Ok(keep.len())
}

/// Solver settings.
#[derive(Debug, Clone, Copy)]
pub(crate) struct LobpcgOptions {
    /// Relative residual tolerance: `‖M x − θ x‖ ≤ tol · θ` (plus a rounding floor).
    pub tol: f64,
    /// Iteration cap.
    pub max_iter: usize,
    /// Extra block vectors beyond the wanted ones.
    pub extra: usize,
    /// Seed of the random start.
    pub seed: u64,
}

/// Bottom eigenpairs of `M` orthogonal to the constant vector.
#[derive(Debug, Clone)]
pub(crate) struct EigenResult {
    /// Ascending eigenvalues (`d` of them).
    pub values: Vec<f64>,
    /// Row-major `n × d` orthonormal eigenvectors.
    pub vectors: Vec<f64>,
    /// LOBPCG iterations.
    pub iterations: usize,
    /// Largest relative residual `‖M x − θ x‖ / θ` at the end.
    pub max_rel_residual: f64,
    /// `‖XᵀX − I‖_max` at the end.
    pub orthonormality: f64,
}

/// LOBPCG for the `d` smallest eigenpairs of `m` orthogonal to the constant vector, starting
/// from `start` (row-major `n × b0`, any `b0`; random columns fill the block) or at random.
pub(crate) fn lobpcg(
    m: &Csr,
    precond: &dyn Precond,
    d: usize,
    start: Option<(&[f64], usize)>,
    opts: LobpcgOptions,
) -> Result<EigenResult, LleError> {
    let n = m.n;
    let b = (d + opts.extra).min(n.saturating_sub(1));
    assert!(d >= 1 && b >= d, "block size");
    let norm_m = m.norm_inf();
    let floor = 1e2 * f64::EPSILON * norm_m;
    let mut rng = ChaCha8Rng::seed_from_u64(opts.seed);
    let mut x: Vec<f64> = (0..n * b).map(|_| rng.random::<f64>() * 2.0 - 1.0).collect();
    if let Some((s, sb)) = start {
        let w = sb.min(b);
        for r in 0..n {
            x[r * b..r * b + w].copy_from_slice(&s[r * sb..r * sb + w]);
        }
    }
    deflate_constant(&mut x, b);
    let mut bx = svqb(&mut x, b, 1e-14)?;
    if bx < b {
        // Degenerate start: refill with random columns.
        let extra: Vec<f64> = (0..n * (b - bx)).map(|_| rng.random::<f64>() * 2.0 - 1.0).collect();
        let (cat, w) = hcat(&[(&x, bx), (&extra, b - bx)]);
        x = cat;
        deflate_constant(&mut x, w);
        bx = svqb(&mut x, w, 1e-14)?;
    }
    let b = bx;
    if b < d {
        return Err(LleError::Numerical {
            stage: "LOBPCG start",
            detail: format!("only {b} independent vectors"),
        });
    }
    let mut ax = vec![0.0; n * b];
    m.mul_block(&x, b, &mut ax);
    // Initial Rayleigh-Ritz.
    let (theta, c) = rayleigh_ritz(&x, &ax, b, b)?;
    x = times(&x, b, c.as_ref());
    ax = times(&ax, b, c.as_ref());
    let mut theta = theta;
    let mut p: Option<(Vec<f64>, usize)> = None;
    let mut worst = f64::INFINITY;
    let trace = std::env::var_os("TRISEME_LLE_TRACE").is_some();
    // Time split for the trace: solves, orthonormalisation, products with M.
    let mut split = [0.0f64; 3];
    let start = Instant::now();
    for iter in 0..opts.max_iter {
        // Residuals R = AX − X Θ.
        let mut r = ax.clone();
        r.par_chunks_mut(b).zip(x.par_chunks(b)).for_each(|(rr, xr)| {
            for j in 0..b {
                rr[j] -= theta[j] * xr[j];
            }
        });
        let rnorm = column_norms(&r, b);
        worst = (0..d).map(|j| rnorm[j] / theta[j].abs().max(floor)).fold(0.0, f64::max);
        let converged = (0..d).all(|j| rnorm[j] <= opts.tol * theta[j].abs() + floor);
        if trace {
            eprintln!("lobpcg it {iter} worst {worst:e} theta {:?}", &theta[..d]);
        }
        if converged {
            if trace {
                let total = start.elapsed().as_secs_f64();
                eprintln!(
                    "lobpcg {iter} iterations {total:.4}s: solves {:.4}s, orthonormalisation {:.4}s, products with M {:.4}s, rest {:.4}s",
                    split[0],
                    split[1],
                    split[2],
                    total - split.iter().sum::<f64>()
                );
            }
            return finish(m, x, b, d, iter, floor, opts.tol);
        }
        let mut w = vec![0.0; n * b];
        let t = Instant::now();
        precond.apply(&r, b, &mut w)?;
        split[0] += t.elapsed().as_secs_f64();
        if w.iter().any(|v| !v.is_finite()) {
            return Err(LleError::Numerical { stage: "preconditioner", detail: "non-finite output".into() });
        }
        deflate_constant(&mut w, b);
        // W ⟂ X, then S = [X, W, P] orthonormal.
        let xtw = gram(&x, b, &w, b);
        let xw = times(&x, b, xtw.as_ref());
        w.par_iter_mut().zip(xw.par_iter()).for_each(|(a, c)| *a -= c);
        let (mut s, mut ms) = match &p {
            Some((pp, pb)) => hcat(&[(&x, b), (&w, b), (pp, *pb)]),
            None => hcat(&[(&x, b), (&w, b)]),
        };
        let t = Instant::now();
        ms = svqb(&mut s, ms, 1e-12)?;
        ms = svqb(&mut s, ms, 1e-12)?;
        split[1] += t.elapsed().as_secs_f64();
        let t = Instant::now();
        let mut as_ = vec![0.0; n * ms];
        m.mul_block(&s, ms, &mut as_);
        split[2] += t.elapsed().as_secs_f64();
        let (th, cfull) = rayleigh_ritz(&s, &as_, ms, ms)?;
        let cx = cfull.as_ref().subcols(0, b);
        let xn = times(&s, ms, cx);
        let axn = times(&as_, ms, cx);
        // P: the part of the new X outside the old X, i.e. X_new − X_old (XᵀX_new).
        let xtxn = gram(&x, b, &xn, b);
        let mut pn = xn.clone();
        let xx = times(&x, b, xtxn.as_ref());
        pn.par_iter_mut().zip(xx.par_iter()).for_each(|(a, c)| *a -= c);
        let pb = svqb(&mut pn, b, 1e-12).unwrap_or(0);
        p = if pb > 0 { Some((pn, pb)) } else { None };
        x = xn;
        ax = axn;
        theta = th[..b].to_vec();
        if theta.iter().any(|t| !t.is_finite()) {
            return Err(LleError::Numerical { stage: "LOBPCG", detail: "non-finite Ritz value".into() });
        }
    }
    Err(LleError::NoConvergence { iterations: opts.max_iter, residual: worst, tol: opts.tol })
}

fn column_norms(x: &[f64], b: usize) -> Vec<f64> {
    let mut s = vec![0.0; b];
    for row in x.chunks_exact(b) {
        s.iter_mut().zip(row).for_each(|(a, v)| *a += v * v);
    }
    s.iter().map(|v| v.sqrt()).collect()
}

/// Rayleigh–Ritz on an orthonormal basis `s` (n × m) with `as_ = M s`: ascending Ritz values
/// and the `m × q` coefficient matrix of the first `q` Ritz vectors.
fn rayleigh_ritz(s: &[f64], as_: &[f64], m: usize, q: usize) -> Result<(Vec<f64>, Mat<f64>), LleError> {
    let mut h = gram(s, m, as_, m);
    for i in 0..m {
        for j in 0..i {
            let v = 0.5 * (h[(i, j)] + h[(j, i)]);
            h[(i, j)] = v;
            h[(j, i)] = v;
        }
    }
    let evd = h
        .self_adjoint_eigen(Side::Lower)
        .map_err(|e| LleError::Numerical { stage: "Rayleigh-Ritz", detail: format!("{e:?}") })?;
    let vals: Vec<f64> = (0..m).map(|i| evd.S().column_vector()[i]).collect();
    let c = evd.U().subcols(0, q).to_owned();
    Ok((vals, c))
}

/// Keeps the `d` wanted vectors and verifies them from scratch.
fn finish(
    m: &Csr,
    x: Vec<f64>,
    b: usize,
    d: usize,
    iterations: usize,
    floor: f64,
    tol: f64,
) -> Result<EigenResult, LleError> {
    let n = m.n;
    let mut v = vec![0.0; n * d];
    v.par_chunks_mut(d).zip(x.par_chunks(b)).for_each(|(dst, src)| dst.copy_from_slice(&src[..d]));
    verify(m, v, d, iterations, floor, tol)
}

/// Independent check of a candidate eigenbasis `v` (n × d, row-major).
pub(crate) fn verify(
    m: &Csr,
    v: Vec<f64>,
    d: usize,
    iterations: usize,
    floor: f64,
    tol: f64,
) -> Result<EigenResult, LleError> {
    let n = m.n;
    let g = gram(&v, d, &v, d);
    let mut orth: f64 = 0.0;
    for i in 0..d {
        for j in 0..d {
            let want = if i == j { 1.0 } else { 0.0 };
            orth = orth.max((g[(i, j)] - want).abs());
        }
    }
    if orth.is_nan() || orth >= 1e-8 {
        return Err(LleError::Verification {
            detail: format!("‖VᵀV − I‖_max = {orth:e} (limit 1e-8)")
        });
    }
    let mean_max = (0..d)
        .map(|j| (0..n).map(|r| v[r * d + j]).sum::<f64>().abs() / (n as f64).sqrt())
        .fold(0.0, f64::max);
    if mean_max.is_nan() || mean_max >= 1e-8 {
        return Err(LleError::Verification {
            detail: format!("eigenvector not orthogonal to the constant vector (|1ᵀv|/√n = {mean_max:e})"),
        });
    }
    let mut mv = vec![0.0; n * d];
    m.mul_block(&v, d, &mut mv);
    let vmv = gram(&v, d, &mv, d);
    let values: Vec<f64> = (0..d).map(|j| vmv[(j, j)]).collect();
    let mut r = mv;
    r.par_chunks_mut(d).zip(v.par_chunks(d)).for_each(|(rr, vr)| {
        for j in 0..d {
            rr[j] -= values[j] * vr[j];
        }
    });
    let rn = column_norms(&r, d);
    let mut max_rel: f64 = 0.0;
    for j in 0..d {
        let rel = rn[j] / values[j].abs().max(floor);
        max_rel = max_rel.max(rel);
        // Allow a little slack over the iteration's own test (rounding in the recomputation).
        if rn[j].is_nan() || rn[j] > 10.0 * (tol * values[j].abs() + floor) {
            return Err(LleError::Verification {
                detail: format!(
                    "eigenpair {j}: ‖Mv − θv‖ = {:e} for θ = {:e} (tolerance {tol:e})",
                    rn[j], values[j]
                ),
            });
        }
        if values[j] < -floor {
            return Err(LleError::Verification {
                detail: format!("negative eigenvalue {:e} of a positive semi-definite matrix", values[j]),
            });
        }
    }
    Ok(EigenResult { values, vectors: v, iterations, max_rel_residual: max_rel, orthonormality: orth })
}

/// Exact solves with the sparse Cholesky factor of `M + τI` (AMD ordering).
pub(crate) struct CholeskyPrecond<'a> {
    symbolic: &'a SymbolicCholesky<usize>,
    values: Vec<f64>,
}

/// The lower triangle of a symmetric [`Csr`] as CSC arrays (`col_ptr`, `row_idx`, `values`),
/// with `shift` added to the diagonal.
fn lower_csc(m: &Csr, shift: f64) -> (Vec<usize>, Vec<usize>, Vec<f64>) {
    // Row r of the symmetric CSR, entries with column ≥ r, is column r of the lower triangle.
    let mut col_ptr = Vec::with_capacity(m.n + 1);
    let mut row_idx = Vec::new();
    let mut vals = Vec::new();
    col_ptr.push(0);
    for r in 0..m.n {
        for p in m.row_ptr[r]..m.row_ptr[r + 1] {
            let c = m.col[p] as usize;
            if c >= r {
                row_idx.push(c);
                vals.push(if c == r { m.val[p] + shift } else { m.val[p] });
            }
        }
        col_ptr.push(row_idx.len());
    }
    (col_ptr, row_idx, vals)
}

/// Multiply-adds of the numeric factorisation a symbolic analysis implies (supernodal: the
/// dense work of every supernode, relaxation zeros included; simplicial: `Σ c_j²/2` over its
/// column counts).
pub(crate) fn factor_flops(s: &SymbolicCholesky<usize>) -> f64 {
    match s.raw() {
        SymbolicCholeskyRaw::Supernodal(s) => (0..s.n_supernodes())
            .map(|i| {
                let w = (s.supernode_end()[i] - s.supernode_begin()[i]) as f64;
                let h = (s.col_ptr_for_row_idx()[i + 1] - s.col_ptr_for_row_idx()[i]) as f64;
                w * w * w / 3.0 + w * w * h + w * h * h
            })
            .sum(),
        SymbolicCholeskyRaw::Simplicial(s) => {
            let cp = s.col_ptr();
            (0..s.ncols()).map(|j| ((cp[j + 1] - cp[j]) as f64).powi(2) / 2.0).sum()
        }
    }
}

/// Symbolic analysis only (AMD ordering): the structure of the Cholesky factor of `m`.
pub(crate) fn symbolic_factor(m: &Csr) -> Result<SymbolicCholesky<usize>, LleError> {
    let (col_ptr, row_idx, _) = lower_csc(m, 0.0);
    let sym = SymbolicSparseColMatRef::new_checked(m.n, m.n, &col_ptr, None, &row_idx);
    factorize_symbolic_cholesky(sym, Side::Lower, SymmetricOrdering::Amd, CholeskySymbolicParams::default())
        .map_err(|e| LleError::Numerical { stage: "symbolic Cholesky", detail: format!("{e:?}") })
}

impl<'a> CholeskyPrecond<'a> {
    /// Factors `M + shift·I` with a precomputed symbolic analysis.
    pub fn new(
        m: &Csr,
        symbolic: &'a SymbolicCholesky<usize>,
        shift: f64,
    ) -> Result<CholeskyPrecond<'a>, LleError> {
        let (col_ptr, row_idx, vals) = lower_csc(m, shift);
        let sym = SymbolicSparseColMatRef::new_checked(m.n, m.n, &col_ptr, None, &row_idx);
        let a = SparseColMatRef::new(sym, &vals);
        let mut values = Vec::new();
        values.try_reserve_exact(symbolic.len_val()).map_err(|_| LleError::Numerical {
            stage: "Cholesky",
            detail: format!("cannot allocate {} factor values", symbolic.len_val()),
        })?;
        values.resize(symbolic.len_val(), 0.0);
        let par = factor_par(symbolic);
        let req = symbolic.factorize_numeric_llt_scratch::<f64>(par, Default::default());
        let mut mem = MemBuffer::try_new(req).map_err(|_| LleError::Numerical {
            stage: "Cholesky",
            detail: "out of memory for workspace".into(),
        })?;
        symbolic
            .factorize_numeric_llt(
                &mut values,
                a,
                Side::Lower,
                Default::default(),
                par,
                MemStack::new(&mut mem),
                Default::default(),
            )
            .map_err(|e| LleError::Numerical {
                stage: "Cholesky",
                detail: format!("M + {shift:e}·I is not numerically positive definite ({e:?})"),
            })?;
        Ok(CholeskyPrecond { symbolic, values })
    }
}

impl Precond for CholeskyPrecond<'_> {
    fn apply(&self, r: &[f64], b: usize, out: &mut [f64]) -> Result<(), LleError> {
        let n = self.symbolic.nrows();
        let mut rhs = Mat::<f64>::zeros(n, b);
        for i in 0..n {
            for j in 0..b {
                rhs[(i, j)] = r[i * b + j];
            }
        }
        let req = self.symbolic.solve_in_place_scratch::<f64>(b, dense_par());
        let mut mem = MemBuffer::try_new(req)
            .map_err(|_| LleError::Numerical { stage: "Cholesky solve", detail: "out of memory".into() })?;
        LltRef::new(self.symbolic, &self.values).solve_in_place_with_conj(
            Conj::No,
            rhs.as_mut(),
            dense_par(),
            MemStack::new(&mut mem),
        );
        for i in 0..n {
            for j in 0..b {
                out[i * b + j] = rhs[(i, j)];
            }
        }
        Ok(())
    }
}
