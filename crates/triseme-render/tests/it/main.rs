//! Integration tests of triseme-render.

mod encode;
mod errors;
mod mesh;
mod properties;
mod support;
mod triangle;
