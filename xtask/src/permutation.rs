//! `cargo xtask experiment permutation`: is there a viseme signal in a learned Table 1? The
//! statistic is the mean L1 quartet distance within MPEG-4's consonant groups minus the mean
//! between them (`triseme_taxonomy::group_separation`); the null shuffles the quartets among the
//! grouped consonants the table has (seeded), and the one-sided p-value is
//! `(1 + #{shuffled ≤ observed}) / (1 + shuffles)`.
//!
//! It builds two models on the whole GRID dev set, the default (star fitted in LLE space) and
//! the same with `viseme.space = "lips"` (the linear lip-PCA space), and tests both learned
//! tables and the paper's own Table 1.

use std::path::{Path, PathBuf};
use std::process::{Command, ExitCode};

use anyhow::{Context, Result, bail, ensure};
use rand_chacha::ChaCha8Rng;
use rand_chacha::rand_core::{RngCore, SeedableRng};
use triseme_core::{Phoneme, VisemeTable};
use triseme_taxonomy::{VisemeGroup, group_separation};

use crate::args::Args;
use crate::bench;
use crate::experiment::run_tool;
use crate::fsutil::write_output;

/// Usage of `cargo xtask experiment permutation`.
pub const USAGE: &str = "\
cargo xtask experiment permutation [--grid DIR] [--shuffles N] [--seed S] [--work DIR] [--reuse]
  --grid DIR     the GRID dev set (default $TRISEME_GRID_DIR or ../shared/data/grid-s1)
  --shuffles N   permutations (default 5000)
  --seed S       seed of the permutations (default 0)
  --work DIR     models and logs (default target/xtask-permutation)
  --reuse        reuse models already in --work";

/// The result of one test.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Outcome {
    /// Mean within-group distance.
    pub within: f64,
    /// Mean between-group distance.
    pub between: f64,
    /// One-sided p-value of within − between being this low by chance.
    pub p: f64,
    /// Phonemes shuffled.
    pub phonemes: usize,
}

fn below(rng: &mut ChaCha8Rng, n: usize) -> usize {
    // Rejection sampling: no modulo bias.
    let n64 = n as u64;
    let zone = u64::MAX - u64::MAX % n64;
    loop {
        let v = rng.next_u64();
        if v < zone {
            return (v % n64) as usize;
        }
    }
}

/// The permutation test of `table` against `groups` (see the module docs).
pub fn test(table: &VisemeTable, groups: &[VisemeGroup], shuffles: usize, seed: u64) -> Result<Outcome> {
    let observed = group_separation(table, groups);
    ensure!(
        observed.within_pairs > 0 && observed.between_pairs > 0,
        "the table has too few of the groups' phonemes for a within/between comparison"
    );
    let members: Vec<Phoneme> = {
        let mut m: Vec<Phoneme> = groups
            .iter()
            .flat_map(|g| g.members.iter().copied())
            .filter(|&p| table.get(p).is_some())
            .collect();
        m.sort();
        m.dedup();
        m
    };
    let quartets: Vec<_> = members.iter().map(|&p| table.get(p).expect("filtered")).collect();
    let stat = observed.within - observed.between;
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut order: Vec<usize> = (0..members.len()).collect();
    let mut as_low = 0usize;
    for _ in 0..shuffles {
        for i in (1..order.len()).rev() {
            let j = below(&mut rng, i + 1);
            order.swap(i, j);
        }
        let shuffled: VisemeTable = members.iter().zip(&order).map(|(&p, &o)| (p, quartets[o])).collect();
        let s = group_separation(&shuffled, groups);
        if s.within - s.between <= stat + 1e-12 {
            as_low += 1;
        }
    }
    Ok(Outcome {
        within: observed.within,
        between: observed.between,
        p: (1 + as_low) as f64 / (1 + shuffles) as f64,
        phonemes: members.len(),
    })
}

fn learned_table(triseme: &Path, model: &Path) -> Result<VisemeTable> {
    let out = Command::new(triseme)
        .arg("table1")
        .arg(model)
        .args(["--tsv", "--learned"])
        .output()
        .with_context(|| format!("cannot run triseme table1 {}", model.display()))?;
    ensure!(out.status.success(), "triseme table1 {} failed", model.display());
    Ok(triseme_taxonomy::parse_table1(&String::from_utf8_lossy(&out.stdout), &model.display().to_string())?)
}

/// Entry point.
pub fn run(mut args: Args) -> Result<ExitCode> {
    let root = crate::workspace_root();
    let cwd = std::env::current_dir().context("cannot determine the current directory")?;
    let reuse = args.flag("--reuse");
    let grid = bench::grid_dir(args.value("--grid")?.map(|p| cwd.join(p)), &root);
    let shuffles: usize = match args.value("--shuffles")? {
        Some(v) => v.parse().map_err(|_| anyhow::anyhow!("option --shuffles: {v:?} is not a count"))?,
        None => 5000,
    };
    ensure!(shuffles >= 100, "option --shuffles: at least 100");
    let seed: u64 = match args.value("--seed")? {
        Some(v) => v.parse().map_err(|_| anyhow::anyhow!("option --seed: {v:?} is not a number"))?,
        None => 0,
    };
    let work: PathBuf = args
        .value("--work")?
        .map_or_else(|| bench::target_dir(&root).join("xtask-permutation"), |p| cwd.join(p));
    args.finish()?;
    if !grid.join("manifest.tsv").is_file() {
        bail!("{}: no GRID manifest (pass --grid DIR or set TRISEME_GRID_DIR)", grid.display());
    }
    std::fs::create_dir_all(&work).with_context(|| format!("cannot create {}", work.display()))?;
    eprintln!("permutation: building the release triseme binary");
    let triseme = bench::build_cli(&root)?;
    let defaults = run_tool(
        Command::new(&triseme).args(["build", "--print-config"]).arg(&grid),
        "triseme build --print-config",
        &work.join("config.log"),
    )?;
    let lips_config = work.join("lips.toml");
    let lips = defaults.replace("space = \"lle\"", "space = \"lips\"");
    ensure!(lips != defaults, "the default configuration has no `space = \"lle\"` line to change");
    write_output(&lips_config, lips.as_bytes())?;
    let taxonomies = triseme_taxonomy::paper_taxonomies();
    let mpeg4 = taxonomies
        .iter()
        .find(|t| t.id.to_ascii_lowercase().contains("mpeg"))
        .context("the paper's taxonomies have no MPEG-4 column")?;
    println!(
        "Permutation test of the MPEG-4 consonant groups ({shuffles} shuffles of the grouped consonants' quartets, seed {seed}; \
         `cargo xtask experiment permutation`):\n"
    );
    println!("| table | within | between | p | phonemes |\n|---|---|---|---|---|");
    let show = |name: &str, o: &Outcome| {
        println!("| {name} | {:.2} | {:.2} | {:.4} | {} |", o.within, o.between, o.p, o.phonemes);
    };
    show("paper's Table 1", &test(&triseme_taxonomy::paper_table1(), &mpeg4.groups, shuffles, seed)?);
    for (name, config) in [("learned, LLE space (default)", None), ("learned, lip space", Some(&lips_config))]
    {
        let tag = if config.is_some() { "lips" } else { "lle" };
        let model = work.join(format!("model-{tag}.tsm"));
        if !(reuse && model.is_file()) {
            eprintln!("permutation: building the {tag} model");
            let mut cmd = Command::new(&triseme);
            cmd.arg("-q").arg("build").arg(&grid).arg("-o").arg(&model);
            if let Some(c) = config {
                cmd.arg("--config").arg(c);
            }
            run_tool(&mut cmd, &format!("triseme build ({tag})"), &work.join(format!("build-{tag}.log")))?;
        }
        show(name, &test(&learned_table(&triseme, &model)?, &mpeg4.groups, shuffles, seed)?);
    }
    Ok(ExitCode::SUCCESS)
}

#[cfg(test)]
mod tests {
    use super::*;
    use triseme_core::Quartet;

    fn q(s: &str) -> Quartet {
        let d: Vec<u8> = s.bytes().map(|b| b - b'0').collect();
        Quartet::new([d[0], d[1], d[2], d[3]]).unwrap()
    }

    fn groups() -> Vec<VisemeGroup> {
        use Phoneme::*;
        vec![
            VisemeGroup::new(vec![P, B, M], false),
            VisemeGroup::new(vec![F, V], false),
            VisemeGroup::new(vec![S, Z], false),
        ]
    }

    #[test]
    fn a_table_that_matches_the_groups_is_significant_and_a_flat_one_is_not() {
        use Phoneme::*;
        let clean: VisemeTable = [
            (P, q("6000")),
            (B, q("6000")),
            (M, q("6001")),
            (F, q("0600")),
            (V, q("0600")),
            (S, q("0060")),
            (Z, q("0061")),
        ]
        .into_iter()
        .collect();
        let o = test(&clean, &groups(), 2000, 0).unwrap();
        assert!(o.within < o.between);
        // 7 phonemes in groups of 3, 2, 2 allow few arrangements, so p cannot go far below 1/100.
        assert!(o.p < 0.03, "{o:?}");
        let flat: VisemeTable = [P, B, M, F, V, S, Z].into_iter().map(|p| (p, q("1111"))).collect();
        let o = test(&flat, &groups(), 2000, 0).unwrap();
        assert_eq!(o.p, 1.0, "all shuffles tie with a flat table");
        // Same seed, same p.
        assert_eq!(test(&clean, &groups(), 500, 7).unwrap(), test(&clean, &groups(), 500, 7).unwrap());
        let empty: VisemeTable = std::iter::empty().collect();
        assert!(test(&empty, &groups(), 200, 0).is_err());
    }
}
