//! Invariants on random data (proptest).

use proptest::prelude::*;
use triseme_pca::{Pca, PcaParams};

use crate::planted;

proptest! {
    #![proptest_config(ProptestConfig::with_cases(32))]

    /// Components are orthonormal (1e-10), variances are non-increasing, positive and sum to at
    /// most the total, the mean projects to zero, and k ≤ min(samples − 1, dim, requested).
    #[test]
    fn invariants(seed in any::<u64>(), n in 2usize..60, d in 1usize..25, k in 1usize..30, every in 1usize..4) {
        let data = planted(seed, n, d, &[3.0, 1.0, 0.5][..d.min(3)], 0.2);
        let pca = match Pca::fit(&PcaParams { components: k, every }, &data.rows) {
            Ok(p) => p,
            Err(e) => {
                // Only a subsample of one row is allowed to fail.
                prop_assert!(n.div_ceil(every) < 2, "{e}");
                return Ok(());
            }
        };
        let s = n.div_ceil(every);
        prop_assert_eq!(pca.samples(), s);
        prop_assert!(pca.components() <= k.min(s - 1).min(d));
        for i in 0..pca.components() {
            for j in 0..=i {
                let dot: f64 = pca.component(i).iter().zip(pca.component(j)).map(|(a, b)| a * b).sum();
                let want = if i == j { 1.0 } else { 0.0 };
                prop_assert!((dot - want).abs() < 1e-10, "⟨c{i}, c{j}⟩ = {dot}");
            }
        }
        let ev = pca.explained_variance();
        prop_assert!(ev.windows(2).all(|w| w[0] >= w[1]));
        prop_assert!(ev.iter().all(|&v| v > 0.0));
        prop_assert!(ev.iter().sum::<f64>() <= pca.total_variance() * (1.0 + 1e-10));
        let c = pca.try_project(pca.mean()).unwrap();
        prop_assert!(c.iter().all(|v| v.abs() < 1e-9));
    }
}
