//! Integration tests of triseme-synthetic.

mod corpus;
mod star;
