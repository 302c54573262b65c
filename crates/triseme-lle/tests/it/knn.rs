use proptest::prelude::*;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use triseme_core::Matrix;
use triseme_lle::KnnIndex;

fn random_points(n: usize, dim: usize, seed: u64) -> Matrix {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let data = (0..n * dim).map(|_| rng.random::<f64>()).collect();
    Matrix::new(n, dim, data).unwrap()
}

fn brute(points: &Matrix, q: &[f64], k: usize) -> Vec<(usize, f64)> {
    let mut all: Vec<(usize, f64)> = points
        .iter_rows()
        .enumerate()
        .map(|(i, r)| (i, r.iter().zip(q).map(|(a, b)| (a - b) * (a - b)).sum()))
        .collect();
    all.sort_by(|a, b| a.1.total_cmp(&b.1).then(a.0.cmp(&b.0)));
    all.truncate(k);
    all
}

#[test]
fn nearest_equals_brute_force_in_padded_and_exact_widths() {
    // Up to 16 columns the tree has the data's width; 17 and 40 are zero-padded to 32 and 64.
    for (dim, seed) in [(1, 1), (3, 2), (5, 3), (8, 4), (11, 5), (16, 6), (17, 7), (40, 8), (64, 9)] {
        let pts = random_points(700, dim, seed);
        let index = KnnIndex::new(&pts).unwrap();
        let queries = random_points(40, dim, seed + 100);
        for q in queries.iter_rows() {
            let got = index.nearest(q, 7);
            let want = brute(&pts, q, 7);
            let gd: Vec<f64> = got.iter().map(|x| x.1).collect();
            let wd: Vec<f64> = want.iter().map(|x| x.1).collect();
            for (a, b) in gd.iter().zip(&wd) {
                assert!((a - b).abs() <= 1e-12 * b.max(1.0), "dim {dim}: {gd:?} vs {wd:?}");
            }
        }
    }
}

#[test]
fn neighbour_table_excludes_self_even_with_duplicates() {
    // Rows 0..4 are identical; each must list the other three (and not itself) first.
    let mut rows = vec![vec![0.5, 0.5, 0.5]; 4];
    let extra = random_points(60, 3, 9);
    rows.extend(extra.iter_rows().map(|r| r.to_vec()));
    let pts = Matrix::from_rows(&rows);
    let index = KnnIndex::new(&pts).unwrap();
    let table = index.neighbours_of_all(&pts, 5);
    for i in 0..4 {
        let nb = &table[i * 5..(i + 1) * 5];
        assert!(!nb.contains(&(i as u32)), "row {i} lists itself: {nb:?}");
        let dups = nb.iter().filter(|&&j| j < 4).count();
        assert_eq!(dups, 3, "row {i}: {nb:?}");
    }
    for i in 0..pts.rows() {
        let nb = &table[i * 5..(i + 1) * 5];
        assert!(!nb.contains(&(i as u32)));
        let mut s = nb.to_vec();
        s.sort();
        s.dedup();
        assert_eq!(s.len(), 5, "duplicate neighbour indices for row {i}");
    }
}

#[test]
fn too_wide_points_are_an_error() {
    let pts = Matrix::zeros(3, 65);
    let e = KnnIndex::new(&pts).unwrap_err();
    assert!(e.to_string().contains("65 columns"), "{e}");
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(16))]
    #[test]
    fn knn_distances_match_brute_force(n in 10usize..200, dim in 1usize..9, k in 1usize..9, seed in 0u64..500) {
        let pts = random_points(n, dim, seed);
        let index = KnnIndex::new(&pts).unwrap();
        let q = random_points(1, dim, seed ^ 77);
        let got = index.nearest(q.row(0), k);
        let want = brute(&pts, q.row(0), k);
        prop_assert_eq!(got.len(), want.len());
        for (a, b) in got.iter().zip(&want) {
            prop_assert!((a.1 - b.1).abs() <= 1e-12);
        }
    }
}
