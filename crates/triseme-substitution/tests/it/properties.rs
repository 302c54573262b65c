//! Property tests: inclusion is a partial order, the graph only descends to PIT, and every rule
//! charges 0 exactly for an exact match.

use std::collections::{BTreeMap, BTreeSet};

use petgraph::algo::{has_path_connecting, is_cyclic_directed};
use petgraph::visit::{Dfs, EdgeRef};
use proptest::prelude::*;
use proptest::test_runner::RngSeed;
use triseme_core::{Phoneme, Quartet, SubstitutionRule, Triphone, VisemeTable};
use triseme_substitution::{
    AnyRule, ExactMatchRule, PcaDistanceRule, QuartetRule, SubstitutionGraph, VisemeClassRule,
    viseme_candidates,
};

/// A small pool, so that random triphones often share phonemes (and tables share quartets).
const POOL: &[Phoneme] = {
    use Phoneme::*;
    &[P, B, M, F, V, AA, IY, UW, S, K, SIL, PIT]
};

fn phoneme() -> impl Strategy<Value = Phoneme> {
    prop::sample::select(POOL)
}

fn any_phoneme() -> impl Strategy<Value = Phoneme> {
    prop::sample::select(Phoneme::ALL)
}

fn quartet() -> impl Strategy<Value = Quartet> {
    // Mostly small digits (so inclusions and collisions are common), sometimes the full range.
    prop_oneof![
        2 => prop::array::uniform4(0u8..=1),
        2 => prop::array::uniform4(0u8..=2),
        1 => prop::array::uniform4(0u8..=Quartet::MAX_DIGIT),
    ]
    .prop_map(|d| Quartet::new(d).expect("digits in range"))
}

fn triphone() -> impl Strategy<Value = Triphone> {
    (phoneme(), phoneme(), phoneme()).prop_map(|(a, b, c)| Triphone::new(a, b, c))
}

/// A table over part of the pool (some phonemes missing on purpose).
fn table() -> impl Strategy<Value = VisemeTable> {
    prop::collection::btree_map(phoneme(), quartet(), 0..POOL.len())
        .prop_map(|m| m.into_iter().collect::<VisemeTable>())
}

/// A table over the whole pool.
fn full_table() -> impl Strategy<Value = VisemeTable> {
    prop::collection::vec(quartet(), POOL.len())
        .prop_map(|qs| POOL.iter().copied().zip(qs).collect::<VisemeTable>())
}

fn quartet_rule() -> impl Strategy<Value = QuartetRule> {
    (table(), prop_oneof![Just(QuartetRule::DEFAULT_SAME_QUARTET_COST), 0.001f64..0.999])
        .prop_map(|(t, c)| QuartetRule::new(t).with_same_quartet_cost(c).expect("cost in range"))
}

fn pca_rule() -> impl Strategy<Value = PcaDistanceRule> {
    // Means on a coarse grid so that some coincide (exercising the floor).
    let mean = prop::collection::vec((-3i32..=3).prop_map(|v| f64::from(v) * 0.5), 3);
    (prop::collection::btree_map(phoneme(), mean, 0..POOL.len()), 0.01f64..100.0).prop_map(|(m, s)| {
        PcaDistanceRule::new(m.into_iter().collect::<BTreeMap<_, _>>())
            .expect("finite means")
            .with_scale(s)
            .expect("finite scale")
    })
}

fn class_rule() -> impl Strategy<Value = VisemeClassRule> {
    // Each pool phoneme goes to one of 4 classes or to none (index 4).
    (prop::collection::vec(0usize..5, POOL.len()), 0.01f64..10.0).prop_map(|(assign, cost)| {
        let mut classes = vec![Vec::new(); 4];
        for (&p, &c) in POOL.iter().zip(&assign) {
            if c < 4 {
                classes[c].push(p);
            }
        }
        VisemeClassRule::new(classes).expect("a partition").with_within_class_cost(cost).expect("cost > 0")
    })
}

fn any_rule() -> impl Strategy<Value = AnyRule> {
    prop_oneof![
        quartet_rule().prop_map(AnyRule::from),
        pca_rule().prop_map(AnyRule::from),
        class_rule().prop_map(AnyRule::from),
        Just(AnyRule::from(ExactMatchRule)),
    ]
}

fn strictly_below(b: Quartet, a: Quartet) -> bool {
    b != a && b.is_included_in(a)
}

proptest! {
    // A fixed seed: the same cases on every run and machine.
    #![proptest_config(ProptestConfig {
        cases: 512,
        rng_seed: RngSeed::Fixed(0x7215_e0e5),
        failure_persistence: None,
        ..ProptestConfig::default()
    })]

    #[test]
    fn inclusion_is_a_partial_order(a in quartet(), b in quartet(), c in quartet()) {
        prop_assert!(a.is_included_in(a));
        if a.is_included_in(b) && b.is_included_in(a) {
            prop_assert_eq!(a, b);
        }
        if a.is_included_in(b) && b.is_included_in(c) {
            prop_assert!(a.is_included_in(c));
        }
        // PIT is the bottom.
        prop_assert!(Quartet::PIT.is_included_in(a));
    }

    #[test]
    fn every_edge_lowers_a_digit_and_raises_none(t in table()) {
        let g = SubstitutionGraph::from_table(&t);
        for graph in [g.graph(), g.hasse()] {
            for e in graph.edge_references() {
                let (a, b) = (graph[e.source()].quartet.digits(), graph[e.target()].quartet.digits());
                prop_assert!(a.iter().zip(&b).all(|(x, y)| y <= x), "{:?} -> {:?}", a, b);
                prop_assert!(a.iter().zip(&b).any(|(x, y)| y < x), "{:?} -> {:?}", a, b);
                let cost: u32 = a.iter().zip(&b).map(|(x, y)| u32::from(x - y)).sum();
                prop_assert_eq!(*e.weight(), cost);
            }
            prop_assert!(!is_cyclic_directed(graph));
        }
    }

    #[test]
    fn every_path_ends_at_pit_and_pit_is_reachable_from_every_node(t in table()) {
        let g = SubstitutionGraph::from_table(&t);
        let pit = g.node(Quartet::PIT).expect("PIT is always a node");
        for n in g.graph().node_indices() {
            // The only sink is PIT, so every maximal path ends there.
            let sink = g.graph().edges(n).next().is_none();
            prop_assert_eq!(sink, n == pit, "{}", g.graph()[n].quartet);
            prop_assert!(has_path_connecting(g.hasse(), n, pit, None));
        }
    }

    #[test]
    fn reachable_equals_strict_inclusion_and_hasse_preserves_reachability(t in table()) {
        let g = SubstitutionGraph::from_table(&t);
        let quartets: Vec<Quartet> = g.nodes().map(|n| n.quartet).collect();
        for &a in &quartets {
            let expect: BTreeSet<Quartet> = quartets.iter().copied().filter(|&b| strictly_below(b, a)).collect();
            prop_assert_eq!(g.reachable(a).expect("a node"), expect.clone());
            // The full graph's direct successors are the same set (it is transitively closed).
            let direct: BTreeSet<Quartet> = g.substitutes(a).expect("a node").into_iter().map(|(b, _)| b).collect();
            prop_assert_eq!(&direct, &expect);
            // Walking the full graph finds nothing more.
            let start = g.node(a).expect("a node");
            let mut dfs = Dfs::new(g.graph(), start);
            let mut walked = BTreeSet::new();
            while let Some(n) = dfs.next(g.graph()) {
                if n != start { walked.insert(g.graph()[n].quartet); }
            }
            prop_assert_eq!(walked, expect);
        }
        // Hasse edges are covering edges of the full graph.
        for e in g.hasse().edge_references() {
            let (a, b) = (g.hasse()[e.source()].quartet, g.hasse()[e.target()].quartet);
            prop_assert!(g.graph().find_edge(e.source(), e.target()).is_some());
            prop_assert!(!quartets.iter().any(|&c| strictly_below(b, c) && strictly_below(c, a)));
        }
    }

    #[test]
    fn triphone_cost_is_zero_exactly_for_an_exact_match(rule in any_rule(), d in triphone(), c in triphone()) {
        // The random candidate, plus every triphone that differs from d in one position.
        let mut candidates = vec![c];
        for &p in POOL {
            candidates.push(Triphone::new(p, d.centre, d.next));
            candidates.push(Triphone::new(d.prev, p, d.next));
            candidates.push(Triphone::new(d.prev, d.centre, p));
        }
        let exact = rule.triphone_cost(&d, &d);
        prop_assert_eq!(exact, Some(0.0));
        for c in candidates {
            if let Some(cost) = rule.triphone_cost(&d, &c) {
                prop_assert!(cost.is_finite() && cost >= 0.0, "{} for {}: {}", c, d, cost);
                prop_assert_eq!(cost == 0.0, c == d, "{} for {}: {} ({})", c, d, cost, rule.name());
                // Substitution never makes a triphone cheaper than the exact match.
                prop_assert!(cost >= exact.expect("exact is valid"));
            }
        }
    }

    #[test]
    fn viseme_cost_is_zero_exactly_for_an_exact_match(rule in any_rule(), extra in any_phoneme()) {
        // Every pair of the pool, plus one phoneme from the whole inventory.
        let phonemes: Vec<Phoneme> = POOL.iter().copied().chain([extra]).collect();
        for &a in &phonemes {
            prop_assert_eq!(rule.viseme_cost(a, a), Some(0.0));
            for &b in &phonemes {
                if let Some(cost) = rule.viseme_cost(a, b) {
                    prop_assert!(cost.is_finite() && cost >= 0.0);
                    prop_assert_eq!(cost == 0.0, a == b, "{} for {}: {} ({})", b, a, cost, rule.name());
                }
            }
        }
    }

    #[test]
    fn quartet_rule_is_valid_iff_all_three_inclusions_hold(
        t in full_table(), d in triphone(), c in triphone()
    ) {
        let rule = QuartetRule::new(t.clone());
        let quartet = |p: Phoneme| t.get(p).expect("the full table covers the pool");
        let pairs = [(d.prev, c.prev), (d.centre, c.centre), (d.next, c.next)];
        let valid = pairs.iter().all(|&(x, y)| quartet(y).is_included_in(quartet(x)));
        let cost = rule.triphone_cost(&d, &c);
        prop_assert_eq!(cost.is_some(), valid);
        if let Some(cost) = cost {
            let viseme = |x: Phoneme, y: Phoneme| {
                if x == y { 0.0 }
                else if quartet(x) == quartet(y) { QuartetRule::DEFAULT_SAME_QUARTET_COST }
                else { f64::from(quartet(x).distance(quartet(y))) }
            };
            let [p, m, n] = pairs.map(|(x, y)| viseme(x, y));
            prop_assert!((cost - (p + m * m + n)).abs() < 1e-12);
        }
    }

    #[test]
    fn pca_rule_is_symmetric_and_normalisation_equates_medians(
        t in full_table(), m in prop::collection::vec(prop::collection::vec(-5.0f64..5.0, 4), POOL.len())
    ) {
        let means: BTreeMap<Phoneme, Vec<f64>> = POOL.iter().copied().zip(m).collect();
        let quartets = QuartetRule::new(t);
        let rule = PcaDistanceRule::new(means).expect("finite means").normalised_to(&quartets).expect("non-degenerate");
        let mut pca = Vec::new();
        let mut quart = Vec::new();
        for (i, &a) in POOL.iter().enumerate() {
            for &b in &POOL[i + 1..] {
                prop_assert_eq!(rule.viseme_cost(a, b), rule.viseme_cost(b, a));
                pca.push(rule.viseme_cost(a, b).expect("every pair is valid"));
                quart.push(quartets.unrestricted_cost(a, b).expect("full table"));
            }
        }
        let median = |v: &mut Vec<f64>| { v.sort_by(f64::total_cmp); let n = v.len(); (v[n / 2 - 1] + v[n / 2]) / 2.0 };
        // 66 pairs: an even count, so the median is the mean of the two middle values.
        prop_assert_eq!(pca.len() % 2, 0);
        let (mp, mq) = (median(&mut pca), median(&mut quart));
        prop_assert!((mp - mq).abs() <= 1e-9 * mq.max(1.0), "{} vs {}", mp, mq);
    }

    #[test]
    fn candidates_are_complete_valid_unique_and_sorted(
        rule in any_rule(), d in phoneme(), avail in prop::collection::vec(phoneme(), 0..20)
    ) {
        let list = viseme_candidates(&rule, d, avail.iter().copied());
        let expect: BTreeSet<Phoneme> = avail.iter().copied().filter(|&p| rule.viseme_cost(d, p).is_some()).collect();
        let got: BTreeSet<Phoneme> = list.iter().map(|c| c.phoneme).collect();
        prop_assert_eq!(got.len(), list.len());
        prop_assert_eq!(got, expect);
        for c in &list {
            prop_assert_eq!(Some(c.cost), rule.viseme_cost(d, c.phoneme));
        }
        for w in list.windows(2) {
            prop_assert!((w[0].cost, w[0].phoneme) < (w[1].cost, w[1].phoneme));
        }
    }
}
