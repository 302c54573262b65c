use faer::linalg::solvers::Solve;
use faer::{Mat, Side};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use triseme_core::{Embedded, Embedding, Matrix};
use triseme_lle::{EigenSolver, LleError, LleParams, SolverUsed, compare};
use triseme_synthetic::star::{self, StarConfig};

/// A bent, slightly noisy 2-D sheet in 3-D: a well-conditioned LLE problem.
fn sheet(n: usize, seed: u64) -> Matrix {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let rows: Vec<[f64; 3]> = (0..n)
        .map(|_| {
            let (u, v): (f64, f64) = (rng.random(), rng.random());
            [u, 0.6 * v, 0.3 * (3.0 * u).sin() + 1e-3 * rng.random::<f64>()]
        })
        .collect();
    Matrix::from_rows(&rows)
}

fn params() -> LleParams {
    LleParams::default()
}

/// Independent dense LLE: brute-force k-NN, dense solves, dense `M`, dense eigen-decomposition.
fn dense_lle(points: &Matrix, k: usize, d: usize, reg: f64) -> (Vec<f64>, Matrix) {
    let n = points.rows();
    let mut m = Mat::<f64>::zeros(n, n);
    let mut a = Mat::<f64>::identity(n, n);
    for i in 0..n {
        let mut order: Vec<(usize, f64)> = (0..n)
            .filter(|&j| j != i)
            .map(|j| (j, points.row(i).iter().zip(points.row(j)).map(|(x, y)| (x - y) * (x - y)).sum()))
            .collect();
        order.sort_by(|x, y| x.1.total_cmp(&y.1).then(x.0.cmp(&y.0)));
        let nb: Vec<usize> = order[..k].iter().map(|x| x.0).collect();
        let mut c = Mat::<f64>::zeros(k, k);
        for p in 0..k {
            for q in 0..k {
                c[(p, q)] = (0..points.cols())
                    .map(|t| {
                        (points.get(nb[p], t) - points.get(i, t)) * (points.get(nb[q], t) - points.get(i, t))
                    })
                    .sum();
            }
        }
        let tr: f64 = (0..k).map(|p| c[(p, p)]).sum();
        let r = if tr > 0.0 { reg * tr } else { reg };
        for p in 0..k {
            c[(p, p)] += r;
        }
        let ones = Mat::<f64>::from_fn(k, 1, |_, _| 1.0);
        let w = c.llt(Side::Lower).expect("spd").solve(&ones);
        let s: f64 = (0..k).map(|p| w[(p, 0)]).sum();
        for p in 0..k {
            a[(i, nb[p])] -= w[(p, 0)] / s;
        }
    }
    m.copy_from(a.transpose() * &a);
    let evd = m.self_adjoint_eigen(Side::Lower).expect("eigen");
    let vals: Vec<f64> = (1..=d).map(|j| evd.S().column_vector()[j]).collect();
    let vecs = Matrix::new(
        n,
        d,
        (0..n).flat_map(|i| (1..=d).map(move |j| (i, j))).map(|(i, j)| evd.U()[(i, j)]).collect(),
    )
    .unwrap();
    (vals, vecs)
}

#[test]
fn sparse_solver_matches_a_dense_reference() {
    let pts = sheet(500, 1);
    let fit = params().validate().unwrap().fit(&pts).unwrap();
    let (vals, vecs) = dense_lle(&pts, 6, 6, 1e-3);
    let cos = compare::principal_cosines(fit.coordinates(), &vecs).unwrap();
    assert!(cos.iter().all(|c| *c > 1.0 - 1e-6), "cosines {cos:?}");
    for (a, b) in fit.report().eigenvalues.iter().zip(&vals) {
        assert!(((a - b) / b).abs() < 1e-6, "eigenvalues {:?} vs dense {vals:?}", fit.report().eigenvalues);
    }
}

#[test]
fn direct_solve_is_verified_orthonormal_and_centred() {
    let pts = star::points(&StarConfig::new(2000, 42)).unwrap();
    let fit = params().validate().unwrap().fit(&pts).unwrap();
    let r = fit.report();
    assert!(matches!(r.solver, SolverUsed::Direct { .. }), "{r:?}");
    assert!(r.orthonormality < 1e-10, "{r:?}");
    // Ascending (up to rounding of the recomputed Rayleigh quotients) and non-negative.
    assert!(r.eigenvalues.windows(2).all(|w| w[0] <= w[1] + 1e-15), "{:?}", r.eigenvalues);
    assert!(r.eigenvalues[0] >= -1e-15, "{:?}", r.eigenvalues);
    let y = fit.coordinates();
    for j in 0..6 {
        let (s, ss): (f64, f64) = (0..2000)
            .map(|i| (y.get(i, j), y.get(i, j).powi(2)))
            .fold((0.0, 0.0), |a, b| (a.0 + b.0, a.1 + b.1));
        assert!(s.abs() < 1e-8 && (ss - 1.0).abs() < 1e-10, "column {j}: sum {s}, norm² {ss}");
    }
}

#[test]
fn same_seed_gives_the_same_bits() {
    let pts = star::points(&StarConfig::new(1500, 4)).unwrap();
    let lle = params().validate().unwrap();
    let a = lle.fit(&pts).unwrap();
    let b = lle.fit(&pts).unwrap();
    let bits = |m: &Matrix| m.as_slice().iter().map(|v| v.to_bits()).collect::<Vec<_>>();
    assert_eq!(bits(a.coordinates()), bits(b.coordinates()));
}

#[test]
fn out_of_sample_placement() {
    let pts = sheet(600, 2);
    let fit = params().validate().unwrap().fit(&pts).unwrap();
    // A training point is placed exactly where the fit put it.
    assert_eq!(fit.try_place(pts.row(17)).unwrap(), fit.coordinates().row(17).to_vec());
    // A point between two close training points lands near both of their coordinates.
    let mid: Vec<f64> =
        pts.row(17).iter().zip(pts.row(fit.points().rows() - 1)).map(|(a, _)| *a + 1e-4).collect();
    let y = fit.try_place(&mid).unwrap();
    let scale = (0..6)
        .map(|j| (0..600).map(|i| fit.coordinates().get(i, j).abs()).fold(0.0, f64::max))
        .fold(0.0, f64::max);
    let off: f64 = y.iter().zip(fit.coordinates().row(17)).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
    assert!(off < 0.2 * scale, "placement {off} off, coordinate scale {scale}");
    // Placement of all rows reproduces the training coordinates.
    let all = fit.place_all(&pts).unwrap();
    assert_eq!(all.as_slice(), fit.coordinates().as_slice());
    // Bad input: an error from try_place and from the trait method.
    assert!(matches!(fit.try_place(&[0.0, 1.0]), Err(LleError::WrongLength { expected: 3, got: 2 })));
    let e = fit.try_place(&[0.0, f64::NAN, 1.0]).unwrap_err();
    assert!(e.to_string().contains("column 1"), "{e}");
    assert!(matches!(fit.place(&[0.0]), Err(LleError::WrongLength { expected: 3, got: 1 })));
    let mut bad = pts.clone();
    bad.row_mut(5)[2] = f64::INFINITY;
    assert!(matches!(fit.place_all(&bad), Err(LleError::NonFinite { row: 5, col: 2, .. })));
}

#[test]
fn subset_route_places_everyone() {
    let pts = star::points(&StarConfig::new(6000, 42)).unwrap();
    let p = LleParams { solver: EigenSolver::Subset, subset_points: 2000, ..params() };
    let fit = p.validate().unwrap().fit(&pts).unwrap();
    let r = fit.report();
    assert!(matches!(r.solver, SolverUsed::Subset { subset_points: 2000, .. }), "{r:?}");
    assert!(fit.coordinates().as_slice().iter().all(|v| v.is_finite()));
    // The subset rows (every 3rd) hold an orthonormal basis.
    let sub: Vec<&[f64]> = (0..6000).step_by(3).map(|i| fit.coordinates().row(i)).collect();
    let s = Matrix::from_rows(&sub);
    for a in 0..6 {
        for b in 0..6 {
            let g: f64 = (0..s.rows()).map(|i| s.get(i, a) * s.get(i, b)).sum();
            assert!((g - if a == b { 1.0 } else { 0.0 }).abs() < 1e-8);
        }
    }
    // Placing the training points again reproduces the fit (anchors are the subset).
    let again = fit.place_all(&pts).unwrap();
    for (a, b) in again.as_slice().iter().zip(fit.coordinates().as_slice()) {
        assert!((a - b).abs() <= 1e-12 * b.abs().max(1.0), "{a} vs {b}");
    }
    // Auto picks the subset route above direct_max_points.
    let auto = LleParams { direct_max_points: 5000, subset_points: 2000, ..params() };
    let fit = auto.validate().unwrap().fit(&pts).unwrap();
    assert!(matches!(fit.report().solver, SolverUsed::Subset { .. }));
}

#[test]
fn user_errors_are_reported_not_panicked() {
    let lle = params().validate().unwrap();
    let mut pts = sheet(100, 3);
    pts.row_mut(42)[1] = f64::NAN;
    let e = lle.fit(&pts).unwrap_err();
    assert!(matches!(e, LleError::NonFinite { row: 42, col: 1, .. }), "{e}");
    assert!(matches!(lle.fit(&sheet(6, 3)), Err(LleError::TooFewPoints { .. })));
    assert!(matches!(lle.fit(&Matrix::zeros(0, 3)), Err(LleError::TooFewPoints { .. })));
    assert!(matches!(lle.fit(&Matrix::zeros(50, 0)), Err(LleError::UnsupportedDimension { .. })));
    // Eight identical points: each one's six nearest neighbours are all at distance 0.
    let mut rows: Vec<Vec<f64>> = (0..8).map(|_| vec![0.25, 0.25, 0.0]).collect();
    rows.extend(sheet(200, 4).iter_rows().map(|r| r.to_vec()));
    let e = lle.fit(&Matrix::from_rows(&rows)).unwrap_err();
    assert!(matches!(e, LleError::Duplicates { .. }), "{e}");
    // Two far-apart clusters: disconnected k-NN graph.
    let a = sheet(150, 5);
    let mut rows: Vec<Vec<f64>> = a.iter_rows().map(|r| r.to_vec()).collect();
    rows.extend(a.iter_rows().map(|r| r.iter().map(|v| v + 100.0).collect::<Vec<_>>()));
    let e = lle.fit(&Matrix::from_rows(&rows)).unwrap_err();
    assert!(matches!(e, LleError::Disconnected { components: 2, .. }), "{e}");
    assert!(e.to_string().contains("2 connected components"), "{e}");
}

#[test]
fn invalid_parameters_are_rejected_once() {
    for (p, name) in [
        (LleParams { neighbors: 0, ..params() }, "neighbors"),
        (LleParams { dim: 0, ..params() }, "dim"),
        (LleParams { reg: 0.0, ..params() }, "reg"),
        (LleParams { reg: f64::NAN, ..params() }, "reg"),
        (LleParams { tol: 2.0, ..params() }, "tol"),
        (LleParams { max_iter: 0, ..params() }, "max_iter"),
        (LleParams { subset_points: 3, ..params() }, "subset_points"),
    ] {
        match p.validate() {
            Err(LleError::InvalidParameter { name: got, .. }) => assert_eq!(got, name),
            other => panic!("{name}: {other:?}"),
        }
    }
}

#[test]
fn works_through_the_embedding_trait() {
    fn embed<E: Embedding>(e: &E, x: &Matrix) -> usize {
        e.fit(x).map(|f| f.coordinates().cols()).unwrap_or(0)
    }
    let lle = LleParams { dim: 2, ..params() }.validate().unwrap();
    assert_eq!(embed(&lle, &sheet(300, 6)), 2);
}

#[test]
fn a_few_exact_duplicates_are_fine() {
    // Repeated frames are common in recorded data: duplicate every 10th point once.
    let base = sheet(400, 7);
    let mut rows: Vec<Vec<f64>> = base.iter_rows().map(|r| r.to_vec()).collect();
    rows.extend(base.iter_rows().step_by(10).map(|r| r.to_vec()));
    let pts = Matrix::from_rows(&rows);
    let fit = params().validate().unwrap().fit(&pts).unwrap();
    assert!(fit.report().orthonormality < 1e-10);
    // Duplicates get (numerically) the same coordinates.
    for (j, i) in (0..400).step_by(10).enumerate() {
        let a = fit.coordinates().row(i);
        let b = fit.coordinates().row(400 + j);
        let diff = a.iter().zip(b).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max);
        assert!(diff < 1e-3, "row {i} and its duplicate differ by {diff}");
    }
}

#[test]
fn repeated_eigenvalues_of_a_symmetric_grid() {
    // A regular 24 × 24 grid: its symmetries give (nearly, after a 1e-7 jitter that breaks
    // the k-NN ties) repeated eigenvalues, where Lanczos-type solvers are known to hang or
    // return duplicated vectors (shared/CRATES.md).
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    let rows: Vec<[f64; 2]> = (0..24 * 24)
        .map(|i| [(i % 24) as f64 + 1e-7 * rng.random::<f64>(), (i / 24) as f64 + 1e-7 * rng.random::<f64>()])
        .collect();
    let pts = Matrix::from_rows(&rows);
    let fit = params().validate().unwrap().fit(&pts).unwrap();
    let (vals, _) = dense_lle(&pts, 6, 6, 1e-3);
    let ours = &fit.report().eigenvalues;
    for (a, b) in ours.iter().zip(&vals) {
        assert!((a - b).abs() <= 1e-6 * b.abs().max(1e-12), "ours {ours:?} dense {vals:?}");
    }
    assert!(fit.report().orthonormality < 1e-10);
}
