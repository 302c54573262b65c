//! Project automation (placeholder until the tasks land).
fn main() {}
