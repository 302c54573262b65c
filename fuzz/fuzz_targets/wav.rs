//! Fuzz target: arbitrary bytes as a WAV file (triseme-align: decode, mix to mono, check,
//! resample to 16 kHz); see `triseme_fuzz::check_wav`.

#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| triseme_fuzz::check_wav(data));
