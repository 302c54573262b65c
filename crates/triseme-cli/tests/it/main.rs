//! Integration tests of the `triseme` binary: whole commands, as a user runs them.

mod bad_input;
mod characters;
mod demo;
mod end_to_end;
mod golden;
mod live;
mod live_serve;
mod newcomer;
mod recognize;
mod reliability;

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// The workspace root.
pub fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// Runs `triseme` with `args` from the workspace root.
pub fn triseme(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_triseme")).current_dir(root()).args(args).output().expect("run triseme")
}

/// Stderr as text.
pub fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}
