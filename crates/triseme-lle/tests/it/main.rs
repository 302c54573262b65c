//! Integration tests of triseme-lle.

mod agreement;
mod cases;
mod knn;
mod lle;
mod npy;
mod thinning;
