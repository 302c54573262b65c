//! Local reconstruction weights with scikit-learn's regularisation convention.
//!
//! For a point `x` with neighbours `η_1..η_k`: `Z` has rows `η_j − x`, `C = Z Zᵀ` (`k × k`),
//! `R = reg · trace(C)` when the trace is positive, else `R = reg`; then `C += R·I`, solve
//! `C w = 1` (Cholesky; `C` is symmetric positive definite after the shift) and normalise `w`
//! to sum to one. This is `sklearn.manifold._locally_linear.barycenter_weights`.

use crate::LleError;

/// Barycentric weights of `x` on the rows `neighbours` (each of `x.len()` values), written to
/// `out` (one weight per neighbour). `scratch` must hold `k * k + k * dim` values.
pub(crate) fn barycenter(
    x: &[f64],
    neighbours: &[&[f64]],
    reg: f64,
    out: &mut [f64],
    scratch: &mut Vec<f64>,
) -> Result<(), &'static str> {
    let k = neighbours.len();
    let d = x.len();
    scratch.clear();
    scratch.resize(k * k + k * d, 0.0);
    let (c, z) = scratch.split_at_mut(k * k);
    for (j, nb) in neighbours.iter().enumerate() {
        for t in 0..d {
            z[j * d + t] = nb[t] - x[t];
        }
    }
    for a in 0..k {
        for b in 0..=a {
            let mut s = 0.0;
            for t in 0..d {
                s += z[a * d + t] * z[b * d + t];
            }
            c[a * k + b] = s;
            c[b * k + a] = s;
        }
    }
    let trace: f64 = (0..k).map(|a| c[a * k + a]).sum();
    let r = if trace > 0.0 { reg * trace } else { reg };
    for a in 0..k {
        c[a * k + a] += r;
    }
    out.iter_mut().for_each(|w| *w = 1.0);
    cholesky_solve(c, k, out)?;
    let sum: f64 = out.iter().sum();
    if !(sum.is_finite() && sum.abs() > f64::MIN_POSITIVE) {
        return Err("weights sum to zero or are not finite");
    }
    out.iter_mut().for_each(|w| *w /= sum);
    Ok(())
}

/// Solves `C w = b` in place for a small dense symmetric positive definite `C` (row-major,
/// overwritten by its Cholesky factor).
fn cholesky_solve(c: &mut [f64], k: usize, b: &mut [f64]) -> Result<(), &'static str> {
    for j in 0..k {
        let mut s = c[j * k + j];
        for t in 0..j {
            s -= c[j * k + t] * c[j * k + t];
        }
        if !(s > 0.0 && s.is_finite()) {
            return Err("local Gram matrix is not positive definite");
        }
        let l = s.sqrt();
        c[j * k + j] = l;
        for i in j + 1..k {
            let mut s = c[i * k + j];
            for t in 0..j {
                s -= c[i * k + t] * c[j * k + t];
            }
            c[i * k + j] = s / l;
        }
    }
    for i in 0..k {
        let mut s = b[i];
        for t in 0..i {
            s -= c[i * k + t] * b[t];
        }
        b[i] = s / c[i * k + i];
    }
    for i in (0..k).rev() {
        let mut s = b[i];
        for t in i + 1..k {
            s -= c[t * k + i] * b[t];
        }
        b[i] = s / c[i * k + i];
    }
    Ok(())
}

/// Checks a whole weight table: every row finite.
pub(crate) fn check_finite(weights: &[f64], k: usize) -> Result<(), LleError> {
    if let Some(pos) = weights.iter().position(|w| !w.is_finite()) {
        return Err(LleError::Numerical {
            stage: "local weights",
            detail: format!("weight {} of point {} is {}", pos % k, pos / k, weights[pos]),
        });
    }
    Ok(())
}
