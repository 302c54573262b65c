//! Comparing two embeddings: cosines of the principal angles between column spaces.

use faer::Mat;
use triseme_core::Matrix;

use crate::LleError;

/// Cosines of the principal angles between the **centred** column spaces of `a` and `b`
/// (same number of rows), descending. All equal to 1 means the two span the same subspace;
/// this is the agreement measure against scikit-learn (invariant to sign flips, rotations and
/// scaling within the subspace).
pub fn principal_cosines(a: &Matrix, b: &Matrix) -> Result<Vec<f64>, LleError> {
    if a.rows() != b.rows() {
        return Err(LleError::WrongLength { expected: a.rows(), got: b.rows() });
    }
    let qa = centred_q(a)?;
    let qb = centred_q(b)?;
    let g = qa.transpose() * &qb;
    let mut s = g
        .singular_values()
        .map_err(|e| LleError::Numerical { stage: "principal angles", detail: format!("{e:?}") })?;
    s.iter_mut().for_each(|v| *v = v.min(1.0));
    s.sort_by(|x, y| y.total_cmp(x));
    Ok(s)
}

fn centred_q(a: &Matrix) -> Result<Mat<f64>, LleError> {
    let (n, c) = (a.rows(), a.cols());
    if let Some(pos) = a.as_slice().iter().position(|v| !v.is_finite()) {
        return Err(LleError::NonFinite {
            row: pos / c.max(1),
            col: pos % c.max(1),
            value: a.as_slice()[pos],
        });
    }
    let mut m = Mat::<f64>::zeros(n, c);
    for j in 0..c {
        let mean = (0..n).map(|i| a.get(i, j)).sum::<f64>() / n.max(1) as f64;
        for i in 0..n {
            m[(i, j)] = a.get(i, j) - mean;
        }
    }
    Ok(m.qr().compute_thin_Q())
}
