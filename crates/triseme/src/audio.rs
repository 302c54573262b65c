//! Synthesis from audio + transcript: forced alignment of the transcript's phones to the audio.
//!
//! With the `pocketsphinx` feature, CMU PocketSphinx (the recogniser the paper used) aligns at
//! phone level; without it, the phones are spread evenly over the detected speech — a crude
//! baseline that keeps the default build free of system libraries ([`ALIGNER`] says which).

use std::path::Path;

use triseme_align::{AlignedUtterance, Pronouncer};
use triseme_core::Phoneme;

use crate::Error;

/// Which aligner this build uses.
pub const ALIGNER: &str = if cfg!(feature = "pocketsphinx") { "pocketsphinx" } else { "even" };

/// Pronunciations from the bundled CMU dictionary, every variant (the recogniser picks one).
struct Cmudict;

impl Pronouncer for Cmudict {
    fn pronunciations(&self, word: &str) -> Vec<Vec<Phoneme>> {
        match crate::text::dictionary().lookup(word) {
            Some(p) => p.iter().map(|v| v.iter().map(|ph| ph.phoneme).collect()).collect(),
            None => Vec::new(),
        }
    }
}

/// Reads `wav` (any rate, depth and channel count; resampled to 16 kHz mono) and aligns
/// `transcript` to it.
pub fn align_file(wav: &Path, transcript: &str) -> Result<AlignedUtterance, Error> {
    let clip = triseme_align::read_wav(wav)?;
    align_clip(&clip, transcript)
}

/// Aligns `transcript` to `clip`.
pub fn align_clip(clip: &triseme_core::AudioClip, transcript: &str) -> Result<AlignedUtterance, Error> {
    #[cfg(feature = "pocketsphinx")]
    {
        Ok(triseme_align::PocketSphinxAligner::new(Cmudict)?.align_words(clip, transcript)?)
    }
    #[cfg(not(feature = "pocketsphinx"))]
    {
        Ok(triseme_align::EvenAligner::new(Cmudict).align_words(clip, transcript)?)
    }
}
