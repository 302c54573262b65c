//! Integration tests of triseme-selection.

mod candidates;
mod concat;
mod db;
mod lattice;
mod select;
mod serde;
mod support;
