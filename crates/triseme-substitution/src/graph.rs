//! The substitution graph (paper §5, Fig. 7): quartets as nodes, valid substitutions as edges.

use std::collections::{BTreeMap, BTreeSet};
use std::fmt;

use petgraph::dot::{Config, Dot};
use petgraph::graph::{DiGraph, NodeIndex};
use petgraph::visit::{Dfs, EdgeRef};
use serde::{Deserialize, Serialize};
use triseme_core::{Phoneme, Quartet, VisemeTable};

/// One node of the substitution graph: a quartet and the phonemes the table gives it.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct QuartetNode {
    /// The quartet.
    pub quartet: Quartet,
    /// The table's phonemes with this quartet, in phoneme order; empty for a PIT node the table
    /// did not name.
    pub phonemes: Vec<Phoneme>,
}

impl fmt::Display for QuartetNode {
    /// `2113\nB P`: the quartet, then (if any) the phonemes on a second line.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.quartet)?;
        for (i, p) in self.phonemes.iter().enumerate() {
            f.write_str(if i == 0 { "\n" } else { " " })?;
            write!(f, "{p}")?;
        }
        Ok(())
    }
}

/// The paper's substitution graph over the distinct quartets of a [`VisemeTable`].
///
/// * **Nodes:** every distinct quartet of the table, plus PIT `0000` always (the bottom every
///   substitution chain ends at). Node `i` is the `i`-th quartet in lexicographic order in both
///   graphs, so PIT is node 0.
/// * **Edges** of [`graph`](Self::graph): `A → B` for *every* valid substitution `B ⊊ A`
///   (strict inclusion: different quartets), weighted by the cost `Σ (aᵢ − bᵢ)`. This is the
///   full transitive set, so "all candidates for A" is one hop. Every edge lowers at least one
///   digit and raises none, so the graph is a DAG and every path ends at PIT.
/// * **Edges** of [`hasse`](Self::hasse): only the covering edges (`B ⊊ A` with no node `C`
///   such that `B ⊊ C ⊊ A`), for drawing, as in the paper's Fig. 7. It has the same
///   reachability as the full graph.
///
/// The weights are the quartet rule's integer costs between *quartets*; the tie-breaker between
/// phonemes that share a quartet ([`crate::QuartetRule::same_quartet_cost`]) lives inside a
/// node and has no edge.
#[derive(Debug, Clone)]
pub struct SubstitutionGraph {
    full: DiGraph<QuartetNode, u32>,
    hasse: DiGraph<QuartetNode, u32>,
    index: BTreeMap<Quartet, NodeIndex>,
}

impl SubstitutionGraph {
    /// Builds both graphs for `table`.
    pub fn from_table(table: &VisemeTable) -> SubstitutionGraph {
        let mut groups = table.by_quartet();
        groups.entry(Quartet::PIT).or_default();
        let nodes: Vec<QuartetNode> =
            groups.into_iter().map(|(quartet, phonemes)| QuartetNode { quartet, phonemes }).collect();

        let mut full = DiGraph::with_capacity(nodes.len(), 0);
        let mut index = BTreeMap::new();
        for node in &nodes {
            let quartet = node.quartet;
            index.insert(quartet, full.add_node(node.clone()));
        }
        let mut hasse = full.clone();

        let strictly_below = |b: Quartet, a: Quartet| b != a && b.is_included_in(a);
        for (i, a) in nodes.iter().enumerate() {
            for (j, b) in nodes.iter().enumerate() {
                if !strictly_below(b.quartet, a.quartet) {
                    continue;
                }
                let cost = a.quartet.distance(b.quartet);
                let (ai, bj) = (NodeIndex::new(i), NodeIndex::new(j));
                full.add_edge(ai, bj, cost);
                let covered = nodes
                    .iter()
                    .any(|c| strictly_below(b.quartet, c.quartet) && strictly_below(c.quartet, a.quartet));
                if !covered {
                    hasse.add_edge(ai, bj, cost);
                }
            }
        }
        SubstitutionGraph { full, hasse, index }
    }

    /// The full graph: an edge for every valid substitution between different quartets.
    pub fn graph(&self) -> &DiGraph<QuartetNode, u32> {
        &self.full
    }

    /// The Hasse reduction: covering edges only, same nodes and node indices.
    pub fn hasse(&self) -> &DiGraph<QuartetNode, u32> {
        &self.hasse
    }

    /// The node of `quartet`, if the graph has one.
    pub fn node(&self, quartet: Quartet) -> Option<NodeIndex> {
        self.index.get(&quartet).copied()
    }

    /// The nodes, in quartet order.
    pub fn nodes(&self) -> impl Iterator<Item = &QuartetNode> + '_ {
        self.full.node_weights()
    }

    /// Number of nodes (distinct quartets, PIT included).
    pub fn len(&self) -> usize {
        self.full.node_count()
    }

    /// Always false: PIT is always a node.
    pub fn is_empty(&self) -> bool {
        self.full.node_count() == 0
    }

    /// The direct substitutes of `quartet` in the full graph with their costs, cheapest first
    /// (ties by quartet); `None` when `quartet` is not a node.
    pub fn substitutes(&self, quartet: Quartet) -> Option<Vec<(Quartet, u32)>> {
        let node = self.node(quartet)?;
        let mut out: Vec<(Quartet, u32)> =
            self.full.edges(node).map(|e| (self.full[e.target()].quartet, *e.weight())).collect();
        out.sort_by_key(|&(q, cost)| (cost, q));
        Some(out)
    }

    /// Every quartet reachable from `quartet` (itself excluded), found by walking the Hasse
    /// reduction: exactly the nodes `B` with `B ⊊ quartet`. `None` when `quartet` is not a node.
    pub fn reachable(&self, quartet: Quartet) -> Option<BTreeSet<Quartet>> {
        let start = self.node(quartet)?;
        let mut dfs = Dfs::new(&self.hasse, start);
        let mut out = BTreeSet::new();
        while let Some(n) = dfs.next(&self.hasse) {
            if n != start {
                out.insert(self.hasse[n].quartet);
            }
        }
        Some(out)
    }

    /// Graphviz DOT of the full graph: node labels like `2113\nB P`, edge labels the costs.
    pub fn dot(&self) -> String {
        dot(&self.full)
    }

    /// Graphviz DOT of the Hasse reduction (the drawing of the paper's Fig. 7).
    pub fn hasse_dot(&self) -> String {
        dot(&self.hasse)
    }
}

fn dot(graph: &DiGraph<QuartetNode, u32>) -> String {
    // Labels are written by hand: petgraph's own escaping turns a newline into `\l`
    // (left-justified); `\n` centres the two lines.
    let node_label = |_, (_, node): (NodeIndex, &QuartetNode)| {
        let text = node.to_string().replace('\n', "\\n");
        format!("label = \"{text}\" shape = box")
    };
    let config = [Config::NodeNoLabel];
    format!("{}", Dot::with_attr_getters(graph, &config, &|_, _| String::new(), &node_label))
}
