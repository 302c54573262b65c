//! Integration tests of triseme-substitution.

mod candidates;
mod class_rule;
mod graph;
mod pca_rule;
mod properties;
mod quartet_rule;
mod support;
