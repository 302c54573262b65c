//! Fuzz target: arbitrary bytes as an OBJ mesh; see `triseme_fuzz::check_obj`.

#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| triseme_fuzz::check_obj(data));
