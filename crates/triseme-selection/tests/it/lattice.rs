//! The lattice search against brute force, pruned and unpruned, and its errors.

use std::num::NonZeroUsize;

use proptest::prelude::*;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use triseme_core::{ConcatenationCost, JoinPoint};
use triseme_selection::{
    CosineWithDistance, NegativeCosine, Node, Path, SearchOptions, SelectionError, shortest_path,
    shortest_path_negative_cosine,
};

/// One candidate of a test lattice: θ, position, tangent.
type Cand = (f64, Vec<f64>, Vec<f64>);

fn nodes(lattice: &[Vec<Cand>]) -> Vec<Vec<Node<'_>>> {
    lattice
        .iter()
        .map(|slot| {
            slot.iter()
                .map(|(t, p, g)| Node { theta: *t, join: JoinPoint { position: p, tangent: g } })
                .collect()
        })
        .collect()
}

/// Every path, the same accumulation order as the documented cost, ties broken towards the
/// path whose indices read backwards are lexicographically smallest.
fn brute_force(lattice: &[Vec<Cand>], cost: &dyn ConcatenationCost) -> (Vec<usize>, f64, Vec<f64>) {
    let n = lattice.len();
    let mut idx = vec![0usize; n];
    let mut best: Option<(Vec<usize>, f64, Vec<f64>)> = None;
    loop {
        let mut total = lattice[0][idx[0]].0;
        let mut phis = Vec::new();
        for i in 1..n {
            let (a, b) = (&lattice[i - 1][idx[i - 1]], &lattice[i][idx[i]]);
            let phi = cost.cost(
                JoinPoint { position: &a.1, tangent: &a.2 },
                JoinPoint { position: &b.1, tangent: &b.2 },
            );
            phis.push(phi);
            total = (total + phi) + b.0;
        }
        let better = match &best {
            None => true,
            Some((bi, bt, _)) => total < *bt || (total == *bt && idx.iter().rev().lt(bi.iter().rev())),
        };
        if better {
            best = Some((idx.clone(), total, phis));
        }
        // Next index vector.
        let mut i = 0;
        loop {
            if i == n {
                return best.expect("at least one path");
            }
            idx[i] += 1;
            if idx[i] < lattice[i].len() {
                break;
            }
            idx[i] = 0;
            i += 1;
        }
    }
}

fn search(lattice: &[Vec<Cand>], cost: &dyn ConcatenationCost, prune: bool) -> Path {
    shortest_path(&nodes(lattice), cost, &SearchOptions { prune, max_candidates: None }).expect("search")
}

fn kernel(lattice: &[Vec<Cand>], prune: bool) -> Path {
    shortest_path_negative_cosine(&nodes(lattice), &SearchOptions { prune, max_candidates: None })
        .expect("kernel")
}

fn bits(v: &[f64]) -> Vec<u64> {
    v.iter().map(|x| x.to_bits()).collect()
}

/// The pairwise search, pruned and not, and (when `bulk`, for `NegativeCosine` only) the bulk
/// kernel, pruned and not, all equal brute force bit for bit.
fn check_against_brute_force(
    lattice: &[Vec<Cand>],
    cost: &dyn ConcatenationCost,
    bulk: bool,
) -> Result<(), TestCaseError> {
    let (choice, total, phi) = brute_force(lattice, cost);
    let mut runs = vec![(false, false), (true, false)];
    if bulk {
        runs.extend([(false, true), (true, true)]);
    }
    for (prune, bulk) in runs {
        let path = if bulk { kernel(lattice, prune) } else { search(lattice, cost, prune) };
        prop_assert_eq!(&path.choice, &choice, "prune = {}, bulk = {}", prune, bulk);
        prop_assert_eq!(
            path.total.to_bits(),
            total.to_bits(),
            "prune = {}: {} vs {}",
            prune,
            path.total,
            total
        );
        prop_assert_eq!(bits(&path.phi), bits(&phi));
        let theta: Vec<f64> = choice.iter().enumerate().map(|(i, &j)| lattice[i][j].0).collect();
        prop_assert_eq!(&path.theta, &theta);
    }
    Ok(())
}

/// Tangents of 12 coefficients (a tenth of them zero), so that the bulk kernel's
/// 8-coefficient head has a tail.
fn random_lattice() -> impl Strategy<Value = Vec<Vec<Cand>>> {
    let cand = (
        0.0f64..6.0,
        prop::array::uniform3(-2.0f64..2.0),
        prop::collection::vec(-1.0f64..1.0, 12),
        prop::bool::weighted(0.1),
    )
        .prop_map(|(t, p, g, zero)| (t, p.to_vec(), if zero { vec![0.0; 12] } else { g }));
    prop::collection::vec(prop::collection::vec(cand, 1..=4), 1..=5)
}

/// θ on a half-integer grid and tangents among ±e₁, ±e₂, 0: every sum is exact, so ties are
/// frequent and real.
fn tied_lattice() -> impl Strategy<Value = Vec<Vec<Cand>>> {
    let dirs: [[f64; 3]; 5] =
        [[1.0, 0.0, 0.0], [-1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, -1.0, 0.0], [0.0; 3]];
    let cand =
        (0u8..=10, 0usize..5).prop_map(move |(t, d)| (f64::from(t) * 0.5, vec![0.0; 3], dirs[d].to_vec()));
    prop::collection::vec(prop::collection::vec(cand, 1..=4), 1..=5)
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 1000, failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn dp_equals_brute_force_with_negative_cosine(lattice in random_lattice()) {
        check_against_brute_force(&lattice, &NegativeCosine, true)?;
    }

    #[test]
    fn dp_equals_brute_force_with_ties(lattice in tied_lattice()) {
        check_against_brute_force(&lattice, &NegativeCosine, true)?;
    }

    #[test]
    fn dp_equals_brute_force_with_an_unbounded_cost(lattice in random_lattice(), weight in 0.0f64..2.0) {
        check_against_brute_force(&lattice, &CosineWithDistance { weight }, false)?;
    }
}

/// A GRID-like lattice: 30 slots of 1–80 candidates, θ on the quartet rule's grid (integers, a
/// 0.1 tie-breaker), tangents in 20-D with variance decaying like PCA coefficients'.
fn big_lattice(seed: u64) -> Vec<Vec<Cand>> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    (0..30)
        .map(|_| {
            let m = rng.random_range(1..=80);
            (0..m)
                .map(|_| {
                    let theta =
                        f64::from(rng.random_range(0..9u8)) + if rng.random_bool(0.3) { 0.1 } else { 0.0 };
                    let g: Vec<f64> =
                        (0..20).map(|d| rng.random_range(-1.0..1.0) / (d as f64 + 1.0)).collect();
                    (theta, vec![0.0; 20], g)
                })
                .collect()
        })
        .collect()
}

#[test]
fn pruning_changes_nothing_but_the_work_on_large_lattices() {
    for seed in 0..20 {
        let lattice = big_lattice(seed);
        let full = search(&lattice, &NegativeCosine, false);
        let pruned = search(&lattice, &NegativeCosine, true);
        for bulk in [kernel(&lattice, true), kernel(&lattice, false)] {
            assert_eq!(bulk.choice, full.choice, "seed {seed}: bulk kernel");
            assert_eq!(bulk.total.to_bits(), full.total.to_bits());
            assert_eq!(
                bulk.phi.iter().map(|x| x.to_bits()).collect::<Vec<_>>(),
                full.phi.iter().map(|x| x.to_bits()).collect::<Vec<_>>()
            );
        }
        let bulk = kernel(&lattice, true);
        assert!(bulk.stats.evaluations < pruned.stats.evaluations, "seed {seed}: the bound saved nothing");
        assert_eq!(pruned.choice, full.choice, "seed {seed}");
        assert_eq!(pruned.total.to_bits(), full.total.to_bits(), "seed {seed}");
        assert_eq!(pruned.phi, full.phi);
        assert_eq!(full.stats.kept, full.stats.candidates);
        assert!(pruned.stats.kept < full.stats.kept, "seed {seed}: θ pruning removed nothing");
        assert!(
            pruned.stats.evaluations * 2 < full.stats.evaluations,
            "seed {seed}: {} vs {} evaluations",
            pruned.stats.evaluations,
            full.stats.evaluations
        );
        // Deterministic.
        assert_eq!(search(&lattice, &NegativeCosine, true), pruned);
    }
}

#[test]
fn the_cost_is_the_sum_of_theta_and_phi() {
    let lattice = big_lattice(99);
    let path = search(&lattice, &NegativeCosine, true);
    let sum: f64 = path.theta.iter().sum::<f64>() + path.phi.iter().sum::<f64>();
    assert!((sum - path.total).abs() < 1e-9, "{sum} vs {}", path.total);
    assert_eq!(path.choice.len(), 30);
    assert_eq!(path.phi.len(), 29);
}

#[test]
fn a_single_slot_takes_the_lowest_theta_and_the_lowest_index_on_ties() {
    let z = || vec![0.0; 2];
    let lattice = vec![vec![(2.0, z(), z()), (1.0, z(), z()), (1.0, z(), z()), (3.0, z(), z())]];
    for prune in [false, true] {
        let p = search(&lattice, &NegativeCosine, prune);
        assert_eq!((p.choice, p.total), (vec![1], 1.0));
    }
    // All paths tie: every slot picks index 0.
    let lattice = vec![vec![(0.0, z(), z()); 3]; 4];
    assert_eq!(search(&lattice, &NegativeCosine, true).choice, vec![0; 4]);
    let empty = shortest_path(&[], &NegativeCosine, &SearchOptions::default()).unwrap();
    assert!(empty.choice.is_empty() && empty.phi.is_empty() && empty.total == 0.0);
}

#[test]
fn the_cap_keeps_the_lowest_theta_candidates() {
    let lattice = big_lattice(5);
    let capped = |k: usize| {
        let opts = SearchOptions { prune: true, max_candidates: NonZeroUsize::new(k) };
        shortest_path(&nodes(&lattice), &NegativeCosine, &opts).unwrap()
    };
    let one = capped(1);
    for (i, slot) in lattice.iter().enumerate() {
        let min = slot.iter().map(|c| c.0).fold(f64::INFINITY, f64::min);
        let first = slot.iter().position(|c| c.0 == min).unwrap();
        assert_eq!(one.choice[i], first, "slot {i}");
    }
    assert_eq!(
        capped(1000).choice,
        search(&lattice, &NegativeCosine, true).choice,
        "a cap above every slot is no cap"
    );
    let k8 = capped(8);
    assert!(k8.stats.kept <= 8 * 30);
    assert!(
        k8.total >= search(&lattice, &NegativeCosine, false).total,
        "a cap can only make the optimum worse"
    );
}

struct Fixed {
    value: f64,
    range: Option<f64>,
}

impl ConcatenationCost for Fixed {
    fn cost(&self, from: JoinPoint<'_>, _to: JoinPoint<'_>) -> f64 {
        self.value * from.tangent[0]
    }
    fn range(&self) -> Option<f64> {
        self.range
    }
}

#[test]
fn bad_input_and_numerical_failure_are_errors() {
    let c = |t: f64, g: f64| (t, vec![0.0], vec![g]);
    let opts = SearchOptions::default();
    let e = shortest_path(&nodes(&[vec![c(0.0, 1.0)], vec![]]), &NegativeCosine, &opts).unwrap_err();
    assert_eq!(e, SelectionError::EmptySlot { slot: 1 });
    let e =
        shortest_path(&nodes(&[vec![c(0.0, 1.0), c(f64::NAN, 1.0)]]), &NegativeCosine, &opts).unwrap_err();
    assert!(matches!(e, SelectionError::NonFiniteTheta { slot: 0, candidate: 1, .. }), "{e}");
    let lattice = [vec![c(0.0, 1.0), c(0.0, f64::NAN)], vec![c(0.0, 1.0)]];
    for prune in [false, true] {
        let e =
            shortest_path(&nodes(&lattice), &NegativeCosine, &SearchOptions { prune, max_candidates: None })
                .unwrap_err();
        assert!(matches!(e, SelectionError::NonFiniteConcatenation { slot: 0, from: 1, to: 0, .. }), "{e}");
        assert!(e.to_string().contains("slot 1 candidate 0"), "{e}");
    }
    for range in [-1.0, f64::NAN, f64::INFINITY] {
        let cost = Fixed { value: 1.0, range: Some(range) };
        let e = shortest_path(&nodes(&lattice[1..]), &cost, &opts).unwrap_err();
        assert!(matches!(e, SelectionError::InvalidRange { .. }), "{e}");
    }
    // A cost that lies about its range is caught instead of pruning on a false premise.
    let liar = Fixed { value: 1.0, range: Some(0.5) };
    let lattice = [vec![c(0.0, 1.0), c(0.0, -1.0)], vec![c(0.0, 1.0)], vec![c(0.0, 1.0)]];
    let e = shortest_path(&nodes(&lattice), &liar, &opts).unwrap_err();
    assert!(matches!(e, SelectionError::RangeExceeded { .. }), "{e}");
    // Without pruning the range is not used, so not checked.
    assert!(
        shortest_path(&nodes(&lattice), &liar, &SearchOptions { prune: false, max_candidates: None }).is_ok()
    );
    let huge = [vec![c(f64::MAX, 1.0)], vec![c(f64::MAX, 1.0)]];
    let e = shortest_path(&nodes(&huge), &Fixed { value: 0.0, range: None }, &opts).unwrap_err();
    assert!(matches!(e, SelectionError::CostOverflow { slot: 1, .. }), "{e}");
}
