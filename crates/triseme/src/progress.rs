//! Progress reporting for long work, without tying the library to a terminal UI: the CLI
//! implements [`Progress`] with progress bars, tests and libraries pass [`Quiet`].

/// Receives progress of long-running work.
pub trait Progress: Sync {
    /// A stage begins; `total` units of work when known.
    fn stage(&self, name: &str, total: Option<u64>);
    /// `n` more units of the current stage are done.
    fn advance(&self, n: u64);
    /// A message worth showing (e.g. a fallback the build had to take).
    fn note(&self, message: &str) {
        let _ = message;
    }
}

/// Reports nothing.
#[derive(Debug, Clone, Copy, Default)]
pub struct Quiet;

impl Progress for Quiet {
    fn stage(&self, _: &str, _: Option<u64>) {}
    fn advance(&self, _: u64) {}
}
