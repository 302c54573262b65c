//! The substitution graph on a hand-copied subset of Table 1.

use petgraph::algo::{has_path_connecting, is_cyclic_directed};
use petgraph::visit::EdgeRef;
use triseme_core::{Phoneme, Quartet, SubstitutionRule, VisemeTable};
use triseme_substitution::{QuartetNode, QuartetRule, SubstitutionGraph};

use crate::support::{TABLE1_ROWS, q, table1_subset};

fn graph() -> SubstitutionGraph {
    SubstitutionGraph::from_table(&table1_subset())
}

fn edge(g: &petgraph::graph::DiGraph<QuartetNode, u32>, from: &str, to: &str) -> Option<u32> {
    let a = g.node_indices().find(|&n| g[n].quartet == q(from))?;
    let b = g.node_indices().find(|&n| g[n].quartet == q(to))?;
    g.find_edge(a, b).map(|e| g[e])
}

#[test]
fn nodes_are_the_distinct_quartets_in_order_with_their_phonemes() {
    let g = graph();
    assert_eq!(g.len(), TABLE1_ROWS.len());
    let quartets: Vec<Quartet> = g.nodes().map(|n| n.quartet).collect();
    let mut sorted = quartets.clone();
    sorted.sort();
    assert_eq!(quartets, sorted);
    assert_eq!(g.node(Quartet::PIT).map(|n| n.index()), Some(0));
    let pb = &g.graph()[g.node(q("2113")).unwrap()];
    assert_eq!(pb.phonemes, vec![Phoneme::B, Phoneme::P]);
    assert_eq!(pb.to_string(), "2113\nB P");
}

#[test]
fn pit_is_always_a_node() {
    let table: VisemeTable = [(Phoneme::P, q("2113"))].into_iter().collect();
    let g = SubstitutionGraph::from_table(&table);
    assert_eq!(g.len(), 2);
    assert_eq!(g.graph()[g.node(Quartet::PIT).unwrap()].to_string(), "0000");
    assert_eq!(g.substitutes(q("2113")), Some(vec![(Quartet::PIT, 7)]));
    let empty = SubstitutionGraph::from_table(&VisemeTable::new());
    assert_eq!(empty.len(), 1);
    assert!(!empty.is_empty());
    assert_eq!(empty.graph().edge_count(), 0);
}

#[test]
fn hand_checked_edges() {
    let g = graph();
    // F = 1111 stands in for V = 3112 at cost 3; never the reverse.
    assert_eq!(edge(g.graph(), "3112", "1111"), Some(3));
    assert_eq!(edge(g.graph(), "1111", "3112"), None);
    // V → F is not a covering edge: AH = 1112 lies between (1111 ⊊ 1112 ⊊ 3112).
    assert_eq!(edge(g.hasse(), "3112", "1111"), None);
    assert_eq!(edge(g.hasse(), "3112", "1112"), Some(2));
    assert_eq!(edge(g.hasse(), "1112", "1111"), Some(1));
    // SIL = 2223 → K,T = 2222 → S,... = 2122 are covering; SIL → 2122 is not.
    assert_eq!(edge(g.hasse(), "2223", "2222"), Some(1));
    assert_eq!(edge(g.hasse(), "2222", "2122"), Some(1));
    assert_eq!(edge(g.hasse(), "2223", "2122"), None);
    assert_eq!(edge(g.graph(), "2223", "2122"), Some(2));
}

#[test]
fn edge_weights_are_the_quartet_rule_costs() {
    let table = table1_subset();
    let rule = QuartetRule::new(table.clone());
    let g = SubstitutionGraph::from_table(&table);
    for e in g.graph().edge_references() {
        let (a, b) = (&g.graph()[e.source()], &g.graph()[e.target()]);
        for &pa in &a.phonemes {
            for &pb in &b.phonemes {
                assert_eq!(rule.viseme_cost(pa, pb), Some(f64::from(*e.weight())), "{pb} for {pa}");
            }
        }
    }
}

#[test]
fn graph_is_acyclic_and_reaches_pit_from_everywhere() {
    let g = graph();
    assert!(!is_cyclic_directed(g.graph()));
    let pit = g.node(Quartet::PIT).unwrap();
    for n in g.graph().node_indices() {
        assert!(has_path_connecting(g.hasse(), n, pit, None));
    }
}

#[test]
fn substitutes_and_reachable_for_v() {
    let g = graph();
    // V = 3112 includes PIT, ZH? (0002 ⊂ 3112: yes), CH 1011, F 1111, AH 1112.
    let expect = [q("1112"), q("1111"), q("1011"), q("0002"), Quartet::PIT];
    assert_eq!(
        g.substitutes(q("3112")),
        Some(vec![(q("1112"), 2), (q("1111"), 3), (q("1011"), 4), (q("0002"), 5), (Quartet::PIT, 7)])
    );
    assert_eq!(g.reachable(q("3112")), Some(expect.into_iter().collect()));
    assert_eq!(g.reachable(Quartet::PIT), Some(Default::default()));
    assert_eq!(g.reachable(q("5555")), None);
}

#[test]
fn dot_has_centred_two_line_labels_and_cost_labels() {
    let g = graph();
    let dot = g.hasse_dot();
    assert!(dot.starts_with("digraph {"), "{dot}");
    assert!(dot.contains(r#"label = "2113\nB P""#), "{dot}");
    assert!(dot.contains(r#"label = "0000\nPIT""#), "{dot}");
    let v = g.node(q("3112")).unwrap().index();
    let ah = g.node(q("1112")).unwrap().index();
    assert!(dot.contains(&format!("{v} -> {ah} [ label = \"2\" ]")), "{dot}");
    assert_eq!(dot.matches("->").count(), g.hasse().edge_count());
    assert_eq!(g.dot().matches("->").count(), g.graph().edge_count());
}
