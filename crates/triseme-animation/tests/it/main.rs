//! Integration tests of triseme-animation.

mod compose;
mod expression;
mod filter;
mod grid;
mod pipeline;
mod properties;
mod reconstruct;
mod support;
mod timeline;
