//! Fuzz target: arbitrary bytes as a TIMIT `.phn` file (16 kHz, and at the rate in the first four bytes); see `triseme_fuzz::check_timit_phn`.

#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| triseme_fuzz::check_timit_phn(data));
