//! Fuzz target: arbitrary bytes as triseme's JSON alignment; see `triseme_fuzz::check_json_alignment`.

#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| triseme_fuzz::check_json_alignment(data));
