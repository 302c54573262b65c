//! Similarity Procrustes (Umeyama 1991) with a hand-written 3×3 SVD.
//!
//! A 3×3 one-sided Jacobi SVD is a few dozen lines, exact to rounding, and keeps this crate free
//! of a linear-algebra dependency (and of faer's slow debug builds).

use triseme_core::Pose;

/// Singular value decomposition `A = U · diag(s) · Vᵀ` of a 3×3 matrix, singular values in
/// non-increasing order. `U` and `V` are orthogonal (their determinants may be −1).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Svd3 {
    /// Left singular vectors, as columns of a row-major matrix.
    pub u: [[f64; 3]; 3],
    /// Singular values, largest first.
    pub s: [f64; 3],
    /// Right singular vectors, as columns of a row-major matrix.
    pub v: [[f64; 3]; 3],
}

fn col(m: &[[f64; 3]; 3], j: usize) -> [f64; 3] {
    [m[0][j], m[1][j], m[2][j]]
}

fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
}

/// Determinant of a 3×3 matrix.
pub fn det3(m: &[[f64; 3]; 3]) -> f64 {
    dot(col(m, 0), cross(col(m, 1), col(m, 2)))
}

/// The SVD of a 3×3 matrix by one-sided Jacobi rotations.
///
/// Columns of `U` belonging to zero singular values are completed to an orthonormal basis, so
/// `U` is always orthogonal. Non-finite input gives non-finite output (callers check their data).
pub fn svd3(a: &[[f64; 3]; 3]) -> Svd3 {
    let mut w = *a; // W = A·V, its columns converge to mutually orthogonal vectors.
    let mut v = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
    for _sweep in 0..60 {
        let mut rotated = false;
        for (p, q) in [(0, 1), (0, 2), (1, 2)] {
            let (cp, cq) = (col(&w, p), col(&w, q));
            let alpha = dot(cp, cp);
            let beta = dot(cq, cq);
            let gamma = dot(cp, cq);
            if gamma == 0.0 || gamma.abs() <= f64::EPSILON * (alpha * beta).sqrt() {
                continue;
            }
            rotated = true;
            let zeta = (beta - alpha) / (2.0 * gamma);
            let t = zeta.signum() / (zeta.abs() + (1.0 + zeta * zeta).sqrt());
            let c = 1.0 / (1.0 + t * t).sqrt();
            let s = c * t;
            for m in [&mut w, &mut v] {
                for row in m.iter_mut() {
                    let (xp, xq) = (row[p], row[q]);
                    row[p] = c * xp - s * xq;
                    row[q] = s * xp + c * xq;
                }
            }
        }
        if !rotated {
            break;
        }
    }
    let mut order = [0usize, 1, 2];
    let norms = [0, 1, 2].map(|j| dot(col(&w, j), col(&w, j)).sqrt());
    order.sort_by(|&i, &j| norms[j].total_cmp(&norms[i]));
    let s = order.map(|j| norms[j]);
    let mut u_cols = [[0.0; 3]; 3];
    let mut v_cols = [[0.0; 3]; 3];
    for (k, &j) in order.iter().enumerate() {
        v_cols[k] = col(&v, j);
        let c = col(&w, j);
        u_cols[k] = if s[k] > 0.0 { c.map(|x| x / s[k]) } else { [0.0; 3] };
    }
    // Complete U where singular values vanish (relative to the largest).
    let tiny = s[0] * 1e-13;
    if s[1] <= tiny {
        // Pick the axis least aligned with u0 and orthogonalise.
        let u0 = if s[0] > 0.0 { u_cols[0] } else { [1.0, 0.0, 0.0] };
        u_cols[0] = u0;
        let axis = (0..3).min_by(|&i, &j| u0[i].abs().total_cmp(&u0[j].abs())).unwrap_or(0);
        let mut e = [0.0; 3];
        e[axis] = 1.0;
        let p = dot(e, u0);
        let u1 = [e[0] - p * u0[0], e[1] - p * u0[1], e[2] - p * u0[2]];
        let n = dot(u1, u1).sqrt();
        u_cols[1] = u1.map(|x| x / n);
    }
    if s[2] <= tiny {
        u_cols[2] = cross(u_cols[0], u_cols[1]);
    }
    let to_rows = |cols: [[f64; 3]; 3]| -> [[f64; 3]; 3] {
        [
            [cols[0][0], cols[1][0], cols[2][0]],
            [cols[0][1], cols[1][1], cols[2][1]],
            [cols[0][2], cols[1][2], cols[2][2]],
        ]
    };
    Svd3 { u: to_rows(u_cols), s, v: to_rows(v_cols) }
}

/// Why a similarity could not be determined.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Degeneracy {
    /// Singular values of the cross-covariance, largest first.
    Singular([f64; 3]),
}

/// The similarity `y ≈ s·R·x + t` (proper rotation, `s > 0`) that minimises
/// `Σ‖yᵢ − (s·R·xᵢ + t)‖²` (Umeyama 1991, with the determinant sign fix that rules out
/// reflections).
///
/// Fails when the source points are (nearly) coincident or collinear, or the cross-covariance
/// has rank below 2, because the rotation is then not unique.
pub(crate) fn similarity(src: &[[f64; 3]], dst: &[[f64; 3]]) -> Result<Pose, Degeneracy> {
    assert_eq!(src.len(), dst.len(), "similarity: point sets differ in size");
    let n = src.len() as f64;
    let mean = |pts: &[[f64; 3]]| {
        let mut m = [0.0; 3];
        for p in pts {
            for k in 0..3 {
                m[k] += p[k];
            }
        }
        m.map(|x| x / n)
    };
    let (mx, my) = (mean(src), mean(dst));
    let mut cov = [[0.0; 3]; 3];
    let mut var_x = 0.0;
    for (x, y) in src.iter().zip(dst) {
        let xc = [x[0] - mx[0], x[1] - mx[1], x[2] - mx[2]];
        let yc = [y[0] - my[0], y[1] - my[1], y[2] - my[2]];
        var_x += dot(xc, xc);
        for i in 0..3 {
            for j in 0..3 {
                cov[i][j] += yc[i] * xc[j];
            }
        }
    }
    var_x /= n;
    for row in cov.iter_mut() {
        for c in row.iter_mut() {
            *c /= n;
        }
    }
    let svd = svd3(&cov);
    let s = svd.s;
    // Rank ≥ 2 is needed for a unique rotation; also reject coincident source points.
    if !(s[0].is_finite() && var_x > 0.0 && s[1] > 1e-10 * s[0]) {
        return Err(Degeneracy::Singular(s));
    }
    let d = if det3(&svd.u) * det3(&svd.v) < 0.0 { -1.0 } else { 1.0 };
    let diag = [1.0, 1.0, d];
    let mut r = [[0.0; 3]; 3];
    for (i, row) in r.iter_mut().enumerate() {
        for (j, rij) in row.iter_mut().enumerate() {
            *rij = (0..3).map(|k| svd.u[i][k] * diag[k] * svd.v[j][k]).sum();
        }
    }
    let scale = (s[0] + s[1] + d * s[2]) / var_x;
    if !(scale > 0.0 && scale.is_finite()) {
        return Err(Degeneracy::Singular(s));
    }
    let rx = [dot(r[0], mx), dot(r[1], mx), dot(r[2], mx)];
    let translation = [my[0] - scale * rx[0], my[1] - scale * rx[1], my[2] - scale * rx[2]];
    Ok(Pose { rotation: r, translation, scale })
}

/// The inverse of a similarity: `x = (1/s)·Rᵀ·(y − t)`.
pub fn invert(pose: &Pose) -> Pose {
    let r = &pose.rotation;
    let rt = [[r[0][0], r[1][0], r[2][0]], [r[0][1], r[1][1], r[2][1]], [r[0][2], r[1][2], r[2][2]]];
    let inv_s = 1.0 / pose.scale;
    let t = pose.translation;
    let translation = [-inv_s * dot(rt[0], t), -inv_s * dot(rt[1], t), -inv_s * dot(rt[2], t)];
    Pose { rotation: rt, translation, scale: inv_s }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn matmul(a: &[[f64; 3]; 3], b: &[[f64; 3]; 3]) -> [[f64; 3]; 3] {
        let mut c = [[0.0; 3]; 3];
        for i in 0..3 {
            for j in 0..3 {
                c[i][j] = (0..3).map(|k| a[i][k] * b[k][j]).sum();
            }
        }
        c
    }

    fn check_svd(a: [[f64; 3]; 3]) {
        let svd = svd3(&a);
        assert!(svd.s[0] >= svd.s[1] && svd.s[1] >= svd.s[2] && svd.s[2] >= 0.0, "{:?}", svd.s);
        let mut us = svd.u;
        for row in us.iter_mut() {
            for k in 0..3 {
                row[k] *= svd.s[k];
            }
        }
        let vt = [0, 1, 2].map(|i| [svd.v[0][i], svd.v[1][i], svd.v[2][i]]);
        let back = matmul(&us, &vt);
        let ut = [0, 1, 2].map(|i| [svd.u[0][i], svd.u[1][i], svd.u[2][i]]);
        let utu = matmul(&ut, &svd.u);
        let vtv = matmul(&vt, &svd.v);
        let scale = svd.s[0].max(1.0);
        for i in 0..3 {
            for j in 0..3 {
                assert!((back[i][j] - a[i][j]).abs() < 1e-12 * scale, "A = {a:?} back = {back:?}");
                let id = if i == j { 1.0 } else { 0.0 };
                assert!((utu[i][j] - id).abs() < 1e-12, "UᵀU = {utu:?}");
                assert!((vtv[i][j] - id).abs() < 1e-12, "VᵀV = {vtv:?}");
            }
        }
    }

    #[test]
    fn svd_of_general_rank_deficient_and_zero_matrices() {
        check_svd([[1.0, 2.0, 3.0], [4.0, 5.0, 6.0], [7.0, 8.0, 10.0]]);
        check_svd([[1.0, 2.0, 3.0], [2.0, 4.0, 6.0], [0.0, 1.0, 0.0]]); // rank 2
        check_svd([[1.0, 2.0, 3.0], [2.0, 4.0, 6.0], [3.0, 6.0, 9.0]]); // rank 1
        check_svd([[0.0; 3]; 3]);
        check_svd([[0.0, 0.0, 1.0], [0.0, -1.0, 0.0], [1.0, 0.0, 0.0]]); // reflection
        check_svd([[1e-8, 0.0, 0.0], [0.0, 3e4, 0.0], [0.0, 0.0, 2.0]]);
    }

    proptest::proptest! {
        /// Random matrices, including nearly rank-deficient ones (a column replaced by a
        /// multiple of another plus a tiny perturbation).
        #[test]
        fn svd_reconstructs_random_matrices(
            entries in proptest::array::uniform9(-1e3f64..1e3),
            collapse in proptest::option::of((0usize..3, 0usize..3, -2.0f64..2.0, -1e-9f64..1e-9)),
        ) {
            let mut a = [[entries[0], entries[1], entries[2]], [entries[3], entries[4], entries[5]], [entries[6], entries[7], entries[8]]];
            if let Some((from, to, f, eps)) = collapse {
                for row in a.iter_mut() {
                    row[to] = f * row[from] + eps;
                }
            }
            check_svd(a);
        }
    }

    #[test]
    fn invert_undoes_a_pose() {
        let c = 0.6f64;
        let s = 0.8f64;
        let pose = Pose {
            rotation: [[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]],
            translation: [1.0, -2.0, 3.0],
            scale: 2.5,
        };
        let p = [0.3, -4.0, 7.0];
        let back = invert(&pose).apply(pose.apply(p));
        for k in 0..3 {
            assert!((back[k] - p[k]).abs() < 1e-12);
        }
    }
}
