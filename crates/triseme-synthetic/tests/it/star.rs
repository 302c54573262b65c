use proptest::prelude::*;
use triseme_synthetic::star::{self, StarConfig, StarError};

#[test]
fn same_seed_same_bits_and_different_seed_differs() {
    let a = star::generate(&StarConfig::new(3000, 7)).unwrap();
    let b = star::generate(&StarConfig::new(3000, 7)).unwrap();
    let c = star::generate(&StarConfig::new(3000, 8)).unwrap();
    let bits = |m: &triseme_core::Matrix| m.as_slice().iter().map(|v| v.to_bits()).collect::<Vec<_>>();
    assert_eq!(bits(&a.points), bits(&b.points));
    assert_eq!(a.branch, b.branch);
    assert_ne!(bits(&a.points), bits(&c.points));
}

#[test]
fn shape_labels_and_rare_branch() {
    let cfg = StarConfig::new(20_000, 1);
    let s = star::generate(&cfg).unwrap();
    assert_eq!((s.points.rows(), s.points.cols()), (20_000, 8));
    assert_eq!(s.branch.len(), 20_000);
    assert_eq!(s.position.len(), 20_000);
    let mut counts = [0usize; 5];
    let mut rest = 0;
    for b in &s.branch {
        match b {
            Some(b) => counts[*b] += 1,
            None => rest += 1,
        }
    }
    // Resting frames are a sizeable minority; the rare fifth branch has far fewer samples
    // than any main branch.
    assert!(rest > 1000 && rest < 8000, "rest frames {rest}");
    let main_min = counts[..4].iter().copied().min().unwrap();
    assert!(counts[4] * 4 < main_min, "branch counts {counts:?}");
    // Directions are orthonormal.
    for i in 0..5 {
        for j in 0..5 {
            let d: f64 = (0..8).map(|k| s.directions.get(i, k) * s.directions.get(j, k)).sum();
            let want = if i == j { 1.0 } else { 0.0 };
            assert!((d - want).abs() < 1e-12, "d{i}.d{j} = {d}");
        }
    }
}

#[test]
fn samples_lie_near_their_branch() {
    let mut cfg = StarConfig::new(5000, 3);
    cfg.noise = 0.0;
    let s = star::generate(&cfg).unwrap();
    for i in 0..s.points.rows() {
        let row = s.points.row(i);
        match s.branch[i] {
            None => assert!(row.iter().all(|v| *v == 0.0)),
            Some(b) => {
                // The projection on the branch direction is L_b * s.
                let along: f64 = (0..8).map(|k| row[k] * s.directions.get(b, k)).sum();
                assert!((along - s.lengths[b] * s.position[i]).abs() < 1e-12);
                assert!((0.0..=1.0).contains(&s.position[i]));
            }
        }
    }
}

#[test]
fn trajectory_is_smooth_in_time() {
    // Consecutive frames of the noise-free trajectory move by at most one branch length
    // times the largest per-frame change of a 0.15 s sin² excursion at 40 Hz.
    let mut cfg = StarConfig::new(4000, 11);
    cfg.noise = 0.0;
    let s = star::generate(&cfg).unwrap();
    for i in 1..s.points.rows() {
        let d: f64 = s.points.row(i).iter().zip(s.points.row(i - 1)).map(|(a, b)| (a - b).powi(2)).sum();
        assert!(d.sqrt() < 0.6, "jump of {} at frame {i}", d.sqrt());
    }
}

#[test]
fn invalid_configs_are_errors() {
    let mut c = StarConfig::new(10, 0);
    c.branches = 9;
    assert!(matches!(star::generate(&c), Err(StarError::InvalidParameter { name: "branches", .. })));
    let mut c = StarConfig::new(10, 0);
    c.noise = f64::NAN;
    let e = star::generate(&c).unwrap_err();
    assert!(e.to_string().contains("noise = NaN"), "{e}");
    let mut c = StarConfig::new(10, 0);
    c.dim = 1;
    assert!(star::generate(&c).is_err());
    let mut c = StarConfig::new(10, 0);
    c.rare_weight = 1.0;
    assert!(star::generate(&c).is_err());
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(24))]
    #[test]
    fn any_valid_config_gives_n_finite_rows(n in 0usize..600, dim in 2usize..10, seed in 0u64..1000) {
        let mut cfg = StarConfig::new(n, seed);
        cfg.dim = dim;
        cfg.branches = dim.min(5);
        let s = star::generate(&cfg).unwrap();
        prop_assert_eq!(s.points.rows(), n);
        prop_assert_eq!(s.points.cols(), dim);
        prop_assert!(s.points.as_slice().iter().all(|v| v.is_finite()));
        prop_assert_eq!(s.branch.len(), n);
    }
}
