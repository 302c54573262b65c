//! `cargo xtask`: the dispatcher over the subcommands in the `xtask` library.

use std::io::Write as _;
use std::process::ExitCode;

use anyhow::Result;
use xtask::args::Args;
use xtask::{bench, datasets, experiment, table2};

/// A subcommand: name, one-line summary, usage, entry point.
struct Command {
    name: &'static str,
    summary: &'static str,
    usage: &'static str,
    run: fn(Args) -> Result<ExitCode>,
}

const COMMANDS: &[Command] = &[
    Command {
        name: "adversarial",
        summary: "run issue 14's adversarial cases against the release CLI (ulimit -v 4000000, time limit)",
        usage: xtask::adversarial::USAGE,
        run: xtask::adversarial::run,
    },
    Command {
        name: "bench",
        summary: "run the benchmarks and write docs/benchmarks.md (`bench lle`: LLE vs scikit-learn only)",
        usage: bench::USAGE,
        run: bench::run,
    },
    Command {
        name: "experiment",
        summary: "`experiment reduction|tune|permutation`: corpus reduction (docs/results.md), tuning the synthesis on validation folds (docs/synthesis.md), the viseme permutation test",
        usage: experiment::USAGE,
        run: experiment::run,
    },
    Command {
        name: "fuzz",
        summary: "seed and run the cargo-fuzz targets of fuzz/ for a bounded time",
        usage: xtask::fuzz::USAGE,
        run: xtask::fuzz::run,
    },
    Command {
        name: "golden",
        summary: "check the golden output hashes of `triseme demo` and every rule/method (`--update`: on purpose)",
        usage: xtask::golden::USAGE,
        run: xtask::golden::run,
    },
    Command {
        name: "reproduce-table2",
        summary: "build the paper's Table 2 and keep fixtures/golden/table2.txt",
        usage: table2::USAGE,
        run: table2::run,
    },
    Command {
        name: "build-dataset",
        summary: "rebuild the datasets under fixtures/ and write fixtures/MANIFEST.sha256",
        usage: datasets::USAGE,
        run: datasets::run,
    },
];

fn help() -> String {
    let mut out = String::from("cargo xtask <SUBCOMMAND> [OPTIONS]\n\nSubcommands:\n");
    let width = COMMANDS.iter().map(|c| c.name.len()).max().unwrap_or(0).max(4);
    for c in COMMANDS {
        out.push_str(&format!("  {:width$}  {}\n", c.name, c.summary));
    }
    out.push_str(&format!("  {:width$}  {}\n", "help", "this list, or `help SUBCOMMAND` for its options"));
    out
}

/// Prints to stdout, ignoring a closed pipe (`cargo xtask help | head`).
fn say(text: &str) {
    let _ = std::io::stdout().write_all(text.as_bytes());
}

fn main() -> ExitCode {
    let mut args = std::env::args().skip(1);
    let name = args.next();
    let rest: Vec<String> = args.collect();
    let result = match name.as_deref() {
        None | Some("help" | "--help" | "-h") => match rest.first() {
            None => {
                say(&help());
                Ok(ExitCode::SUCCESS)
            }
            Some(sub) => match COMMANDS.iter().find(|c| c.name == sub) {
                Some(c) => {
                    say(&format!("{}\n", c.usage));
                    Ok(ExitCode::SUCCESS)
                }
                None => Err(anyhow::anyhow!("unknown subcommand {sub:?}\n\n{}", help())),
            },
        },
        Some(sub) => match COMMANDS.iter().find(|c| c.name == sub) {
            Some(c) if rest.iter().any(|a| a == "--help" || a == "-h") => {
                say(&format!("{}\n", c.usage));
                Ok(ExitCode::SUCCESS)
            }
            Some(c) => (c.run)(Args::new(rest)),
            None => Err(anyhow::anyhow!("unknown subcommand {sub:?}\n\n{}", help())),
        },
    };
    result.unwrap_or_else(|e| {
        eprintln!("error: {e:#}");
        ExitCode::FAILURE
    })
}
