//! Synthesis from audio: forced alignment of a transcript's phones to the audio, or (feature
//! `pocketsphinx`) the phones recognised from the audio alone ([`recognize_file`]).
//!
//! With the `pocketsphinx` feature, CMU PocketSphinx (the recogniser the paper used) aligns at
//! phone level; without it, the phones are spread evenly over the detected speech — a crude
//! baseline that keeps the default build free of system libraries ([`ALIGNER`] says which).

use std::path::Path;

pub use triseme_align::Recognizer;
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

/// The pronunciations the aligners use: the bundled CMU dictionary, every variant (for
/// `triseme_align::RecognizerStream::with_transcript` (feature `pocketsphinx`) and other direct uses of the aligners).
pub fn pronouncer() -> impl Pronouncer + 'static {
    Cmudict
}

/// What the audio-without-transcript commands need when this build lacks it.
pub const RECOGNIZER_NEEDS: &str = "recognising phones without a transcript needs PocketSphinx: build with `--features pocketsphinx` (cargo build --release -p triseme-cli --features pocketsphinx), which needs Debian's libpocketsphinx-dev and pocketsphinx-en-us (apt-get install libpocketsphinx-dev pocketsphinx-en-us); or give the words spoken with --transcript";

/// Reads `wav` and recognises its phones without a transcript, by `method` (see
/// `docs/align.md` for how the two compare). Without the `pocketsphinx` feature this is an
/// error that says what to install.
#[cfg_attr(not(feature = "pocketsphinx"), allow(unused_variables))]
pub fn recognize_file(wav: &Path, method: triseme_align::Recognizer) -> Result<Recognition, Error> {
    #[cfg(feature = "pocketsphinx")]
    {
        let clip = triseme_align::read_wav(wav)?;
        let r = triseme_align::PocketSphinxRecognizer::new(method, Cmudict)?.recognize(&clip)?;
        Ok(Recognition { alignment: r.alignment, words: r.words, transcript: r.transcript })
    }
    #[cfg(not(feature = "pocketsphinx"))]
    {
        Err(Error::Unavailable(format!("{}: {RECOGNIZER_NEEDS}", wav.display())))
    }
}

/// Phones (and, with word recognition, words) recognised from audio alone.
#[derive(Debug, Clone, PartialEq)]
pub struct Recognition {
    /// Phones covering the whole clip.
    pub alignment: triseme_core::Alignment,
    /// The recognised words' spans (word recognition only).
    pub words: Option<Vec<triseme_core::WordSegment>>,
    /// The recognised words (word recognition only).
    pub transcript: Option<String>,
}
