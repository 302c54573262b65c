//! Fuzz target: arbitrary bytes as a Praat TextGrid (long, short, UTF-16); see `triseme_fuzz::check_textgrid`.

#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| triseme_fuzz::check_textgrid(data));
