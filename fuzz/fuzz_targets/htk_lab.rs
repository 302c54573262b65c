//! Fuzz target: arbitrary bytes as an HTK `.lab` label file; see `triseme_fuzz::check_htk_lab`.

#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| triseme_fuzz::check_htk_lab(data));
