//! Integration tests of triseme-plots.

mod data;
mod errors;
mod figures;
mod properties;
