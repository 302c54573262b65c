//! `cargo xtask golden [--update]`: checks (or regenerates on purpose) the golden output table
//! `crates/triseme-cli/tests/golden/outputs.sha256`, the SHA-256 of every file `triseme demo`
//! writes and of `triseme synth` under every rule and synthesis method.
//!
//! The work is the CLI test `golden::demo_and_synthesis_outputs_match_the_golden_hashes`; this
//! command runs it (release, as the README's test command does), with
//! `TRISEME_GOLDEN_UPDATE=1` for `--update`.

use std::process::{Command, ExitCode};

use anyhow::{Context, Result};

use crate::args::Args;
use crate::workspace_root;

/// Usage text.
pub const USAGE: &str = "\
cargo xtask golden [--update]

Runs the golden-output test of the CLI: the bytes of `triseme demo` and of `triseme synth` under
every rule (quartet, pca, classes, exact) and synthesis method (hybrid, averaged, paper), against
crates/triseme-cli/tests/golden/outputs.sha256.

  --update   rewrite the table from the current outputs instead of checking it; only for a
             change of the outputs on purpose (say why in the commit), never for a refactoring";

/// The test that does the work.
const TEST: &str = "golden::demo_and_synthesis_outputs_match_the_golden_hashes";

/// Entry point.
pub fn run(mut args: Args) -> Result<ExitCode> {
    let update = args.flag("--update");
    args.finish()?;
    let cargo = std::env::var_os("CARGO").unwrap_or_else(|| "cargo".into());
    let mut command = Command::new(cargo);
    command.current_dir(workspace_root()).args([
        "test",
        "--release",
        "--locked",
        "-p",
        "triseme-cli",
        "--test",
        "it",
        "--",
        "--exact",
        TEST,
    ]);
    if update {
        command.env("TRISEME_GOLDEN_UPDATE", "1");
    }
    let status = command.status().context("running cargo test")?;
    Ok(if status.success() { ExitCode::SUCCESS } else { ExitCode::FAILURE })
}
