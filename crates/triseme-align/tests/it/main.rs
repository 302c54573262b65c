//! Integration tests of triseme-align: WAV input and its errors, the resampler, transcripts,
//! the even-spacing aligner, the boundary measure, and (feature `pocketsphinx`) the
//! PocketSphinx aligner's accuracy on the GRID WAVs.

mod even;
mod measure;
mod resample;
#[cfg(feature = "pocketsphinx")]
mod sphinx;
#[cfg(feature = "pocketsphinx")]
mod stream;
mod support;
mod transcript;
mod wav;
