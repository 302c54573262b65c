//! Prints the substitution graph of a phoneme → quartet table as Graphviz DOT (the paper's
//! Fig. 7), with a few statistics on stderr.
//!
//! ```text
//! cargo run -p triseme-substitution --example substitution_graph -- fixtures/paper/table1.tsv [--full] > fig7.dot
//! ```
//!
//! The table is a TSV of `phoneme<TAB>quartet` rows after a header row; `#` starts a comment.
//! By default the Hasse reduction is printed (covering edges only); `--full` prints every edge.

use std::process::ExitCode;

use triseme_core::{Phoneme, Quartet, VisemeTable};
use triseme_substitution::{QuartetRule, SubstitutionGraph};

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let Some(path) = args.iter().find(|a| !a.starts_with("--")) else {
        eprintln!("usage: substitution_graph TABLE.tsv [--full]");
        return ExitCode::FAILURE;
    };
    match run(path, args.iter().any(|a| a == "--full")) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::FAILURE
        }
    }
}

fn run(path: &str, full: bool) -> Result<(), String> {
    let text = std::fs::read_to_string(path).map_err(|e| format!("{path}: {e}"))?;
    let mut table = VisemeTable::new();
    let rows = text.lines().enumerate().filter(|(_, l)| !l.trim().is_empty() && !l.starts_with('#'));
    for (i, line) in rows.skip(1) {
        let mut fields = line.split('\t');
        let (Some(p), Some(q)) = (fields.next(), fields.next()) else {
            return Err(format!("{path}:{}: expected phoneme<TAB>quartet, got {line:?}", i + 1));
        };
        let p: Phoneme = p.parse().map_err(|e| format!("{path}:{}: {e}", i + 1))?;
        let q: Quartet = q.trim().parse().map_err(|e| format!("{path}:{}: {e}", i + 1))?;
        table.insert(p, q);
    }
    let graph = SubstitutionGraph::from_table(&table);
    let rule = QuartetRule::new(table.clone());
    let phonemes: Vec<Phoneme> = table.iter().map(|(p, _)| p).collect();
    let mut costs = Vec::new();
    let mut valid = 0usize;
    for (i, &a) in phonemes.iter().enumerate() {
        for &b in &phonemes[i + 1..] {
            costs.push(rule.unrestricted_cost(a, b).expect("both in the table"));
        }
        for &b in &phonemes {
            valid += usize::from(
                a != b && rule.quartet(b).is_some_and(|qb| qb.is_included_in(rule.quartet(a).unwrap())),
            );
        }
    }
    costs.sort_by(f64::total_cmp);
    let n = costs.len();
    let median = if n == 0 {
        f64::NAN
    } else if n % 2 == 1 {
        costs[n / 2]
    } else {
        (costs[n / 2 - 1] + costs[n / 2]) / 2.0
    };
    eprintln!(
        "{} phonemes, {} quartet nodes, {} edges (full), {} edges (Hasse), {} valid ordered phoneme substitutions of {}, median unrestricted quartet cost {}",
        phonemes.len(),
        graph.len(),
        graph.graph().edge_count(),
        graph.hasse().edge_count(),
        valid,
        phonemes.len() * phonemes.len().saturating_sub(1),
        median
    );
    print!("{}", if full { graph.dot() } else { graph.hasse_dot() });
    Ok(())
}
