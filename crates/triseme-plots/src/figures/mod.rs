//! One module per figure.

pub(crate) mod clusters;
pub(crate) mod decay;
pub(crate) mod graph;
pub(crate) mod lines;
pub(crate) mod manifold;
pub(crate) mod spreads;
pub(crate) mod trajectories;
