use proptest::prelude::*;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use triseme_core::Matrix;
use triseme_lle::thinning::default_thresholds;
use triseme_lle::{DecayCurve, decay_curve, knee, thin};
use triseme_synthetic::star::{self, StarConfig};

fn dist(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| (x - y) * (x - y)).sum::<f64>().sqrt()
}

/// The paper's rule, literally: O(N²).
fn naive(points: &Matrix, k: f64) -> (Vec<usize>, Vec<usize>) {
    let mut kept: Vec<usize> = Vec::new();
    let mut rep = Vec::new();
    for i in 0..points.rows() {
        let best = kept
            .iter()
            .enumerate()
            .map(|(p, &j)| (p, dist(points.row(i), points.row(j))))
            .min_by(|a, b| a.1.total_cmp(&b.1).then(a.0.cmp(&b.0)));
        match best {
            Some((p, d)) if d < k => rep.push(p),
            _ => {
                rep.push(kept.len());
                kept.push(i);
            }
        }
    }
    (kept, rep)
}

#[test]
fn thinning_equals_the_naive_rule_on_star_data() {
    let pts = star::points(&StarConfig::new(3000, 5)).unwrap();
    for k in [0.0, 0.02, 0.05, 0.1, 0.3] {
        let t = thin(&pts, k).unwrap();
        let (kept, rep) = naive(&pts, k);
        assert_eq!(t.kept, kept, "k = {k}");
        assert_eq!(t.representative, rep, "k = {k}");
    }
}

#[test]
fn members_and_kept_points_are_consistent() {
    let pts = star::points(&StarConfig::new(2000, 6)).unwrap();
    let t = thin(&pts, 0.08).unwrap();
    let total: usize = (0..t.kept.len()).map(|j| t.members(j).len()).sum();
    assert_eq!(total, 2000);
    for (j, &i) in t.kept.iter().enumerate() {
        assert!(t.members(j).contains(&i));
        assert_eq!(t.representative[i], j);
    }
    assert_eq!(t.kept_points(&pts).rows(), t.kept.len());
    assert_eq!(t.kept[0], 0);
}

#[test]
fn bad_threshold_and_nan_are_errors() {
    let pts = Matrix::from_rows(&[[0.0, 1.0], [f64::NAN, 0.0]]);
    let e = thin(&pts, 0.1).unwrap_err();
    assert!(e.to_string().contains("point 1 column 0"), "{e}");
    let ok = Matrix::from_rows(&[[0.0, 1.0]]);
    assert!(thin(&ok, -1.0).is_err());
    assert!(thin(&ok, f64::INFINITY).is_err());
    assert_eq!(thin(&Matrix::zeros(0, 3), 0.5).unwrap().kept, Vec::<usize>::new());
}

#[test]
fn knee_of_a_slow_then_fast_curve() {
    // ln(kept) flat-ish until 0.6, then falling fast: the knee is at the bend (a grid from 0
    // uses the linear threshold axis).
    let thresholds: Vec<f64> = (0..40).map(|i| i as f64 * 0.05).collect();
    let kept: Vec<usize> = thresholds
        .iter()
        .map(|&t| {
            if t <= 0.6 {
                (10_000.0 * (1.0 - 0.2 * t)) as usize
            } else {
                (8800.0 * (-(t - 0.6) * 4.0).exp()) as usize + 1
            }
        })
        .collect();
    let k = knee(&DecayCurve { thresholds, kept }).unwrap();
    assert!((k.threshold - 0.6).abs() < 0.051, "knee at {}", k.threshold);
    assert!(knee(&DecayCurve { thresholds: vec![0.1, 0.2], kept: vec![5, 4] }).is_none());
    assert!(knee(&DecayCurve { thresholds: vec![0.1, 0.2, 0.3], kept: vec![5, 5, 5] }).is_none());
}

#[test]
fn decay_curve_is_monotone_on_star_data_and_has_a_knee() {
    let pts = star::points(&StarConfig::new(4000, 8)).unwrap();
    let grid = default_thresholds(&pts, 24).unwrap();
    let curve = decay_curve(&pts, &grid).unwrap();
    assert!(curve.kept.windows(2).all(|w| w[0] >= w[1]), "{:?}", curve.kept);
    assert!(curve.kept[0] < 4000 && *curve.kept.last().unwrap() >= 1);
    println!("grid {grid:?}\ndecay {:?}", curve.kept);
    let k = knee(&curve).expect("a knee");
    println!("knee {k:?}");
    assert!(k.index > 0 && k.index < grid.len() - 1, "knee at the end of the grid: {k:?}");
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(24))]
    #[test]
    fn kept_are_separated_and_everyone_is_covered(n in 1usize..300, k in 0.0f64..0.6, seed in 0u64..1000) {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let data: Vec<f64> = (0..n * 3).map(|_| rng.random::<f64>()).collect();
        let pts = Matrix::new(n, 3, data).unwrap();
        let t = thin(&pts, k).unwrap();
        for (a, &i) in t.kept.iter().enumerate() {
            for &j in &t.kept[a + 1..] {
                prop_assert!(dist(pts.row(i), pts.row(j)) >= k);
            }
        }
        for i in 0..n {
            let r = t.kept[t.representative[i]];
            prop_assert!(r <= i);
            prop_assert!(r == i || dist(pts.row(i), pts.row(r)) < k);
        }
    }
}

/// The naive rule with squared distances (the comparison `thin` makes), for exact equality.
fn naive_sq(points: &Matrix, k: f64) -> (Vec<usize>, Vec<usize>) {
    let sq = |a: &[f64], b: &[f64]| a.iter().zip(b).map(|(x, y)| (x - y) * (x - y)).sum::<f64>();
    let mut kept: Vec<usize> = Vec::new();
    let mut rep = Vec::new();
    for i in 0..points.rows() {
        let best = kept
            .iter()
            .enumerate()
            .map(|(p, &j)| (p, sq(points.row(i), points.row(j))))
            .min_by(|a, b| a.1.total_cmp(&b.1).then(a.0.cmp(&b.0)));
        match best {
            Some((p, d)) if d < k * k => rep.push(p),
            _ => {
                rep.push(kept.len());
                kept.push(i);
            }
        }
    }
    (kept, rep)
}

#[test]
fn the_shared_thinner_equals_the_naive_rule_at_every_threshold() {
    // Enough points that the small thresholds go through the neighbour lists and the large ones
    // through the k-d tree (TRISEME_LLE_TRACE=1 shows which); plus a threshold beyond the grid.
    let pts = star::points(&StarConfig::new(6000, 3)).unwrap();
    let grid = default_thresholds(&pts, 16).unwrap();
    let thinner = triseme_lle::Thinner::new(&pts, &grid).unwrap();
    let curve = thinner.decay_curve();
    assert_eq!(curve, decay_curve(&pts, &grid).unwrap());
    for (&k, &count) in grid.iter().zip(&curve.kept).step_by(3).chain([(&(grid[15] * 1.5), &0)]) {
        let (kept, rep) = naive_sq(&pts, k);
        if count > 0 {
            assert_eq!(count, kept.len(), "k = {k}");
        }
        let t = thinner.thin(k).unwrap();
        assert_eq!(t.kept, kept, "k = {k}");
        assert_eq!(t.representative, rep, "k = {k}");
    }
}
