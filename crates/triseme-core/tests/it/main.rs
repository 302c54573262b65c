//! Integration tests of triseme-core.

mod alignment;
mod phoneme;
mod quartet;
mod traits;
