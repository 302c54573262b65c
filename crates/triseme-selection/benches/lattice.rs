//! Lattice benchmark (in progress).
fn main() {}
