//! Integration tests of triseme-synthetic.

mod star;
