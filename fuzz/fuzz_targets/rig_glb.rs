//! Fuzz target: arbitrary bytes as a user's glTF rig; see `triseme_fuzz::check_rig_glb`.

#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| triseme_fuzz::check_rig_glb(data));
