//! The PCA model: fit on a subsample, stream-project, reconstruct.

use faer::diag::Diag;
use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::matmul::matmul;
use faer::linalg::svd::{ComputeSvdVectors, svd, svd_scratch};
use faer::{Accum, Mat, MatRef, Par};
use serde::{Deserialize, Serialize};
use triseme_core::{LinearBasis, Matrix};

use crate::PcaError;

/// Rows projected per matrix product by [`Pca::project_all`]: the working set is
/// `CHUNK × dim` values, whatever the number of rows.
pub const CHUNK: usize = 256;

/// Fit parameters, validated by [`PcaParams::validate`] before any work.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PcaParams {
    /// Components to keep (capped by the numerical rank of the subsample). Default 50, the
    /// paper's face model.
    pub components: usize,
    /// Fit on rows `0, every, 2·every, …` of the input (the paper uses every 100th of about
    /// 17,000 frames). Default 1 (all rows).
    pub every: usize,
}

impl Default for PcaParams {
    fn default() -> Self {
        PcaParams { components: 50, every: 1 }
    }
}

impl PcaParams {
    /// The paper's face model (§2): 50 components fitted on every 100th frame.
    pub const PAPER_FACE: PcaParams = PcaParams { components: 50, every: 100 };
    /// The paper's lip model (§3): 27-D lip vectors reduced to 8 components, fitted on all frames.
    pub const PAPER_LIPS: PcaParams = PcaParams { components: 8, every: 1 };

    /// Checks that `components` and `every` are at least 1.
    pub fn validate(&self) -> Result<(), PcaError> {
        if self.components == 0 {
            return Err(PcaError::InvalidParams {
                field: "components",
                value: "0".into(),
                expected: "must be at least 1",
            });
        }
        if self.every == 0 {
            return Err(PcaError::InvalidParams {
                field: "every",
                value: "0".into(),
                expected: "must be at least 1",
            });
        }
        Ok(())
    }
}

/// A fitted principal component analysis: `x ≈ mean + Σᵢ cᵢ·componentᵢ`.
///
/// Components are orthonormal, ordered by decreasing variance, and sign-normalised: each
/// component's entry of largest magnitude (the first such on a tie) is positive, so the same
/// data give the same bytes. Variances use the `n − 1` denominator (like NumPy's `ddof = 1`
/// and scikit-learn).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "PcaParts", into = "PcaParts")]
pub struct Pca {
    dim: usize,
    k: usize,
    mean: Vec<f64>,
    /// `k × dim`, row-major; row `i` is component `i`.
    components: Vec<f64>,
    explained_variance: Vec<f64>,
    total_variance: f64,
    samples: usize,
}

/// The stored form of a [`Pca`], validated on the way back in.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PcaParts {
    /// Mean of the fit's samples (`dim` values).
    pub mean: Vec<f64>,
    /// Components, one row each (`k × dim`).
    pub components: Matrix,
    /// Variance along each component (`k` values, non-increasing).
    pub explained_variance: Vec<f64>,
    /// Total variance of the fit's samples (trace of their covariance).
    pub total_variance: f64,
    /// Number of samples the fit used.
    pub samples: usize,
}

impl From<Pca> for PcaParts {
    fn from(p: Pca) -> PcaParts {
        let components = Matrix::new(p.k, p.dim, p.components).expect("k × dim by construction");
        PcaParts {
            mean: p.mean,
            components,
            explained_variance: p.explained_variance,
            total_variance: p.total_variance,
            samples: p.samples,
        }
    }
}

impl TryFrom<PcaParts> for Pca {
    type Error = PcaError;

    fn try_from(p: PcaParts) -> Result<Pca, PcaError> {
        let bad = |reason: String| Err(PcaError::InvalidModel { reason });
        let (k, dim) = (p.components.rows(), p.components.cols());
        if k == 0 || dim == 0 {
            return bad(format!("components are {k}×{dim}, need at least 1×1"));
        }
        if p.mean.len() != dim {
            return bad(format!("mean has {} values, components have {dim} columns", p.mean.len()));
        }
        if p.explained_variance.len() != k {
            return bad(format!("{} explained variances for {k} components", p.explained_variance.len()));
        }
        let all = p.mean.iter().chain(p.components.as_slice()).chain(&p.explained_variance);
        if let Some(v) = all.chain([&p.total_variance]).find(|v| !v.is_finite()) {
            return bad(format!("non-finite value {v}"));
        }
        if let Some(w) = p.explained_variance.windows(2).find(|w| w[1] > w[0]) {
            return bad(format!("explained variances increase ({} then {})", w[0], w[1]));
        }
        if p.explained_variance.iter().any(|&v| v < 0.0) || p.total_variance < 0.0 {
            return bad("negative variance".into());
        }
        for i in 0..k {
            for j in 0..=i {
                let d: f64 = p.components.row(i).iter().zip(p.components.row(j)).map(|(a, b)| a * b).sum();
                let expect = if i == j { 1.0 } else { 0.0 };
                if (d - expect).abs() > 1e-8 {
                    return bad(format!("components {i} and {j} have inner product {d}, not {expect}"));
                }
            }
        }
        Ok(Pca {
            dim,
            k,
            mean: p.mean,
            components: p.components.into_vec(),
            explained_variance: p.explained_variance,
            total_variance: p.total_variance,
            samples: p.samples,
        })
    }
}

fn check_row(row: usize, x: &[f64], dim: usize) -> Result<(), PcaError> {
    if x.len() != dim {
        return Err(PcaError::DimensionMismatch { row, expected: dim, actual: x.len() });
    }
    if let Some((column, &value)) = x.iter().enumerate().find(|(_, v)| !v.is_finite()) {
        return Err(PcaError::NonFinite { row, column, value });
    }
    Ok(())
}

impl Pca {
    /// Fits on rows `0, every, 2·every, …` of `rows` (all rows when `every = 1`).
    ///
    /// Only the subsample is held in memory. The rows are centred on their mean and decomposed
    /// by faer's thin SVD (sequentially, so results do not depend on the thread count); the
    /// number of components kept is `params.components`, capped by the numerical rank of the
    /// centred subsample (singular values above `σ₁·max(s, dim)·ε`, which is also at most
    /// `s − 1` for `s` samples).
    pub fn fit<I, R>(params: &PcaParams, rows: I) -> Result<Pca, PcaError>
    where
        I: IntoIterator<Item = R>,
        R: AsRef<[f64]>,
    {
        params.validate()?;
        let mut dim = None;
        let mut data = Vec::new();
        let mut offered = 0usize;
        for (i, row) in rows.into_iter().enumerate() {
            offered += 1;
            let row = row.as_ref();
            let d = *dim.get_or_insert(row.len());
            if d == 0 {
                return Err(PcaError::EmptyDimension);
            }
            if !i.is_multiple_of(params.every) {
                if row.len() != d {
                    return Err(PcaError::DimensionMismatch { row: i, expected: d, actual: row.len() });
                }
                continue;
            }
            check_row(i, row, d)?;
            data.extend_from_slice(row);
        }
        let dim = dim.unwrap_or(0);
        let samples = data.len().checked_div(dim).unwrap_or(0);
        if samples < 2 {
            return Err(PcaError::TooFewSamples { samples, rows: offered, every: params.every });
        }
        Pca::fit_dense(params.components, samples, dim, data)
    }

    /// Fits on the rows of `samples` (every `params.every`-th).
    pub fn fit_matrix(params: &PcaParams, samples: &Matrix) -> Result<Pca, PcaError> {
        Pca::fit(params, samples.iter_rows())
    }

    fn fit_dense(components: usize, s: usize, dim: usize, mut data: Vec<f64>) -> Result<Pca, PcaError> {
        let mut mean = vec![0.0; dim];
        for row in data.chunks_exact(dim) {
            for (m, v) in mean.iter_mut().zip(row) {
                *m += v;
            }
        }
        mean.iter_mut().for_each(|m| *m /= s as f64);
        let mut total_ss = 0.0;
        for row in data.chunks_exact_mut(dim) {
            for (v, m) in row.iter_mut().zip(&mean) {
                *v -= m;
                total_ss += *v * *v;
            }
        }
        let x = MatRef::from_row_major_slice(&data, s, dim);
        let size = s.min(dim);
        let mut sv = Diag::<f64>::zeros(size);
        let mut v = Mat::<f64>::zeros(dim, size);
        let par = Par::Seq;
        let scratch = svd_scratch::<f64>(
            s,
            dim,
            ComputeSvdVectors::No,
            ComputeSvdVectors::Thin,
            par,
            Default::default(),
        );
        let mut buffer = MemBuffer::new(scratch);
        svd(x, sv.as_mut(), None, Some(v.as_mut()), par, MemStack::new(&mut buffer), Default::default())
            .map_err(|_| PcaError::Svd { samples: s, dim })?;
        let sigma: Vec<f64> = (0..size).map(|i| sv.column_vector()[i]).collect();
        if sigma.iter().any(|x| !x.is_finite()) {
            return Err(PcaError::Svd { samples: s, dim });
        }
        let tol = sigma.first().copied().unwrap_or(0.0) * s.max(dim) as f64 * f64::EPSILON;
        let rank = sigma.iter().take_while(|&&x| x > tol).count().min(s - 1);
        let k = components.min(rank);
        if k == 0 {
            return Err(PcaError::NoVariance { samples: s });
        }
        let mut comps = Vec::with_capacity(k * dim);
        for j in 0..k {
            let col = v.col(j);
            let mut best = 0;
            for i in 1..dim {
                if col[i].abs() > col[best].abs() {
                    best = i;
                }
            }
            let sign = if col[best] < 0.0 { -1.0 } else { 1.0 };
            comps.extend((0..dim).map(|i| sign * col[i]));
        }
        let denom = (s - 1) as f64;
        Ok(Pca {
            dim,
            k,
            mean,
            components: comps,
            explained_variance: sigma[..k].iter().map(|x| x * x / denom).collect(),
            total_variance: total_ss / denom,
            samples: s,
        })
    }

    /// Dimension of the shape vectors.
    pub fn dim(&self) -> usize {
        self.dim
    }

    /// Number of components kept.
    pub fn components(&self) -> usize {
        self.k
    }

    /// Number of samples the fit used.
    pub fn samples(&self) -> usize {
        self.samples
    }

    /// Mean of the fit's samples.
    pub fn mean(&self) -> &[f64] {
        &self.mean
    }

    /// Component `i` (a unit vector of `dim` values).
    pub fn component(&self, i: usize) -> &[f64] {
        &self.components[i * self.dim..(i + 1) * self.dim]
    }

    /// Variance of the fit's samples along each kept component, largest first.
    pub fn explained_variance(&self) -> &[f64] {
        &self.explained_variance
    }

    /// Total variance of the fit's samples (the trace of their covariance).
    pub fn total_variance(&self) -> f64 {
        self.total_variance
    }

    /// Each kept component's share of the total variance.
    pub fn explained_variance_ratio(&self) -> Vec<f64> {
        let total = self.total_variance;
        self.explained_variance.iter().map(|v| if total > 0.0 { v / total } else { 0.0 }).collect()
    }

    /// The same model with only its first `k` components (`k` is capped at
    /// [`Pca::components`]; at least one is kept).
    pub fn truncated(&self, k: usize) -> Pca {
        let k = k.clamp(1, self.k);
        Pca {
            k,
            components: self.components[..k * self.dim].to_vec(),
            explained_variance: self.explained_variance[..k].to_vec(),
            mean: self.mean.clone(),
            ..*self
        }
    }

    /// Writes the coefficients of `x` into `out` (`components()` values).
    pub fn project_into(&self, x: &[f64], out: &mut [f64]) -> Result<(), PcaError> {
        assert_eq!(
            out.len(),
            self.k,
            "project_into: output has {} slots for {} components",
            out.len(),
            self.k
        );
        check_row(0, x, self.dim)?;
        for (o, c) in out.iter_mut().zip(self.components.chunks_exact(self.dim)) {
            *o = dot(c, x, &self.mean);
        }
        Ok(())
    }

    /// The coefficients of `x`.
    pub fn try_project(&self, x: &[f64]) -> Result<Vec<f64>, PcaError> {
        let mut out = vec![0.0; self.k];
        self.project_into(x, &mut out)?;
        Ok(out)
    }

    /// Projects a stream of rows, returning the `T × k` coefficients.
    ///
    /// Rows are consumed in chunks of [`CHUNK`], so memory stays `O(k·dim + CHUNK·dim + T·k)`:
    /// a corpus is never held as one `T × dim` matrix. A row of the wrong length or with a
    /// non-finite value is an error naming it (filter out unfilled frames first).
    pub fn project_all<I, R>(&self, rows: I) -> Result<Matrix, PcaError>
    where
        I: IntoIterator<Item = R>,
        R: AsRef<[f64]>,
    {
        let (k, dim) = (self.k, self.dim);
        let basis_t = MatRef::from_row_major_slice(&self.components, k, dim).transpose();
        let mut chunk = Vec::with_capacity(CHUNK * dim);
        let mut out = Vec::new();
        let mut coeffs = Mat::<f64>::zeros(CHUNK, k);
        let mut flush = |chunk: &mut Vec<f64>, out: &mut Vec<f64>| {
            let n = chunk.len() / dim;
            if n == 0 {
                return;
            }
            let x = MatRef::from_row_major_slice(chunk, n, dim);
            let mut dst = coeffs.as_mut().subrows_mut(0, n);
            matmul(dst.as_mut(), Accum::Replace, x, basis_t, 1.0, Par::Seq);
            for i in 0..n {
                out.extend((0..k).map(|j| dst[(i, j)]));
            }
            chunk.clear();
        };
        let mut count = 0;
        for (i, row) in rows.into_iter().enumerate() {
            let row = row.as_ref();
            check_row(i, row, dim)?;
            chunk.extend(row.iter().zip(&self.mean).map(|(v, m)| v - m));
            count += 1;
            if chunk.len() == CHUNK * dim {
                flush(&mut chunk, &mut out);
            }
        }
        flush(&mut chunk, &mut out);
        Ok(Matrix::new(count, k, out).expect("count × k coefficients"))
    }

    /// Writes the shape vector with coefficients `coefficients` into `out` (`dim` values).
    ///
    /// Fewer coefficients than components use the leading components only.
    pub fn reconstruct_into(&self, coefficients: &[f64], out: &mut [f64]) -> Result<(), PcaError> {
        assert_eq!(
            out.len(),
            self.dim,
            "reconstruct_into: output has {} slots for {} values",
            out.len(),
            self.dim
        );
        if coefficients.len() > self.k {
            return Err(PcaError::DimensionMismatch { row: 0, expected: self.k, actual: coefficients.len() });
        }
        if let Some((column, &value)) = coefficients.iter().enumerate().find(|(_, v)| !v.is_finite()) {
            return Err(PcaError::NonFinite { row: 0, column, value });
        }
        out.copy_from_slice(&self.mean);
        for (&c, comp) in coefficients.iter().zip(self.components.chunks_exact(self.dim)) {
            for (o, v) in out.iter_mut().zip(comp) {
                *o += c * v;
            }
        }
        Ok(())
    }

    /// The shape vector with coefficients `coefficients`.
    pub fn try_reconstruct(&self, coefficients: &[f64]) -> Result<Vec<f64>, PcaError> {
        let mut out = vec![0.0; self.dim];
        self.reconstruct_into(coefficients, &mut out)?;
        Ok(out)
    }
}

/// `c · (x − mean)` with four partial sums (vectorises, fixed order).
fn dot(c: &[f64], x: &[f64], mean: &[f64]) -> f64 {
    let mut acc = [0.0; 4];
    let n = c.len() / 4 * 4;
    for ((c4, x4), m4) in c[..n].chunks_exact(4).zip(x[..n].chunks_exact(4)).zip(mean[..n].chunks_exact(4)) {
        for l in 0..4 {
            acc[l] += c4[l] * (x4[l] - m4[l]);
        }
    }
    let tail: f64 = c[n..].iter().zip(&x[n..]).zip(&mean[n..]).map(|((c, x), m)| c * (x - m)).sum();
    (acc[0] + acc[1]) + (acc[2] + acc[3]) + tail
}

/// The trait view: [`Pca::try_project`] and [`Pca::try_reconstruct`] (a vector of the wrong
/// length or a non-finite value is a [`PcaError`]).
impl LinearBasis for Pca {
    type Error = PcaError;

    fn project(&self, x: &[f64]) -> Result<Vec<f64>, PcaError> {
        self.try_project(x)
    }

    fn reconstruct(&self, coefficients: &[f64]) -> Result<Vec<f64>, PcaError> {
        self.try_reconstruct(coefficients)
    }

    /// Row by row as [`Pca::reconstruct_into`] (the same sums in the same order, so the same
    /// bits), but in blocks of rows that read each component once per block instead of once per
    /// row: the components (dimension × k) are what the memory traffic was.
    fn reconstruct_rows(&self, coefficients: &triseme_core::Matrix) -> Result<Vec<f64>, PcaError> {
        const BLOCK: usize = 8;
        let (rows, k) = (coefficients.rows(), coefficients.cols());
        if k > self.k {
            return Err(PcaError::DimensionMismatch { row: 0, expected: self.k, actual: k });
        }
        for (row, values) in coefficients.iter_rows().enumerate() {
            if let Some((column, &value)) = values.iter().enumerate().find(|(_, v)| !v.is_finite()) {
                return Err(PcaError::NonFinite { row, column, value });
            }
        }
        let dim = self.dim;
        let mut out = Vec::with_capacity(rows * dim);
        for _ in 0..rows {
            out.extend_from_slice(&self.mean);
        }
        if dim == 0 {
            return Ok(out);
        }
        // With the widest SIMD the CPU has (`pulp`, detected at run time): the same products
        // and sums in the same order, so the same bits on every CPU.
        struct Fill<'a> {
            components: &'a [f64],
            coefficients: &'a triseme_core::Matrix,
            dim: usize,
            k: usize,
            first_row: usize,
            block: &'a mut [f64],
        }
        impl pulp::WithSimd for Fill<'_> {
            type Output = ();
            #[inline(always)]
            fn with_simd<S: pulp::Simd>(self, _simd: S) {
                for (c, comp) in self.components.chunks_exact(self.dim).take(self.k).enumerate() {
                    for (r, o) in self.block.chunks_exact_mut(self.dim).enumerate() {
                        let coefficient = self.coefficients.row(self.first_row + r)[c];
                        for (x, v) in o.iter_mut().zip(comp) {
                            *x += coefficient * v;
                        }
                    }
                }
            }
        }
        let fill = |(b, block): (usize, &mut [f64])| {
            pulp::Arch::new().dispatch(Fill {
                components: &self.components,
                coefficients,
                dim,
                k,
                first_row: b * BLOCK,
                block,
            });
        };
        // Blocks are independent (each row's sums stay in component order): side by side when
        // there is enough work (a 3 s utterance of a 50-component face is ~5 M products).
        if rows * dim * k >= 1 << 20 {
            use rayon::prelude::*;
            out.par_chunks_mut(BLOCK * dim).enumerate().for_each(fill);
        } else {
            out.chunks_mut(BLOCK * dim).enumerate().for_each(fill);
        }
        Ok(out)
    }
}
