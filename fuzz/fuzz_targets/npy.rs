//! Fuzz target: arbitrary bytes as an NPY array (and the landmark reader); see `triseme_fuzz::check_npy`.

#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| triseme_fuzz::check_npy(data));
