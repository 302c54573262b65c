//! Integration tests of triseme-lle.

mod agreement;
mod cases;
mod npy;
