//! Integration tests of `triseme-lexicon`: the dictionary, transcription, the duration model
//! and text-to-alignment timing, on stubs, on the bundled GRID fixture subset and (when it is
//! present) on the full GRID dev set.

mod dictionary;
mod duration;
mod grid;
mod support;
mod timing;
mod transcribe;
