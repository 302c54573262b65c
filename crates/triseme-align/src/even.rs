//! The baseline aligner: find where the speech is by frame energy, then give every phone the
//! same share of it.

use triseme_core::{Aligner, Alignment, AudioClip, PhoneSegment};

use crate::transcript::{AlignedUtterance, Pronouncer, WordPhone, assemble, lookup_transcript};
use crate::{AlignError, CLIP_ORIGIN, prepare_clip};

/// Analysis frame step of the energy detector, in seconds.
pub const EVEN_FRAME_STEP: f64 = 0.010;

/// A forced aligner that needs no recogniser: the speech region is where 10 ms frames are
/// within [`EvenAligner::with_range_db`] (default 35 dB) of the loudest frame, and the
/// transcript's phones (each word's first pronunciation) share it evenly; before and after it
/// is `SIL`. There are no pauses between words.
///
/// It is the fallback when the `pocketsphinx` feature is off, the baseline the recogniser's
/// accuracy is compared with, and a second implementation of [`Aligner`].
pub struct EvenAligner {
    pronouncer: Box<dyn Pronouncer>,
    range_db: f64,
    min_phone: f64,
}

impl std::fmt::Debug for EvenAligner {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("EvenAligner")
            .field("range_db", &self.range_db)
            .field("min_phone", &self.min_phone)
            .finish()
    }
}

impl EvenAligner {
    /// An aligner that looks words up in `pronouncer`.
    pub fn new(pronouncer: impl Pronouncer + 'static) -> EvenAligner {
        EvenAligner { pronouncer: Box::new(pronouncer), range_db: 35.0, min_phone: 0.030 }
    }

    /// Frames quieter than the loudest by more than `range_db` dB count as silence.
    ///
    /// # Panics
    /// If `range_db` is not a positive finite number (a programming error, not user data).
    pub fn with_range_db(mut self, range_db: f64) -> EvenAligner {
        assert!(range_db.is_finite() && range_db > 0.0, "range_db must be positive, got {range_db}");
        self.range_db = range_db;
        self
    }

    /// Aligns and also returns the word spans.
    pub fn align_words(&self, audio: &AudioClip, transcript: &str) -> Result<AlignedUtterance, AlignError> {
        let words = lookup_transcript(transcript, self.pronouncer.as_ref())?;
        let clip = prepare_clip(audio, CLIP_ORIGIN)?;
        let duration = clip.samples.len() as f64 / f64::from(clip.sample_rate);
        let phones: Vec<(usize, triseme_core::Phoneme)> = words
            .iter()
            .enumerate()
            .flat_map(|(w, tw)| tw.pronunciations[0].iter().map(move |&p| (w, p)))
            .collect();
        let needed = phones.len() as f64 * self.min_phone;
        if needed > duration {
            return Err(AlignError::TooShort {
                origin: CLIP_ORIGIN.to_owned(),
                duration,
                phones: phones.len(),
                needed,
            });
        }
        let (mut start, mut end) = self.speech_region(&clip);
        // Widen a region too short for the phones, as evenly as the clip's edges allow.
        if end - start < needed {
            let missing = needed - (end - start);
            start = (start - missing / 2.0).max(0.0);
            end = (start + needed).min(duration);
            start = end - needed;
        }
        let step = (end - start) / phones.len() as f64;
        let mut aligned = Vec::with_capacity(phones.len());
        for (i, &(w, phoneme)) in phones.iter().enumerate() {
            let s = start + step * i as f64;
            let e = if i + 1 == phones.len() { end } else { start + step * (i + 1) as f64 };
            aligned.push(WordPhone { segment: PhoneSegment { phoneme, start: s, end: e }, word: Some(w) });
        }
        assemble(aligned, &words, duration)
    }

    /// `(start, end)` in seconds of the frames within `range_db` of the loudest.
    fn speech_region(&self, clip: &AudioClip) -> (f64, f64) {
        let step = (EVEN_FRAME_STEP * f64::from(clip.sample_rate)).round().max(1.0) as usize;
        let levels: Vec<f64> = clip.samples.chunks(step).map(crate::rms_dbfs).collect();
        let loudest = levels.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        let threshold = loudest - self.range_db;
        let first = levels.iter().position(|&l| l >= threshold).unwrap_or(0);
        let last = levels.iter().rposition(|&l| l >= threshold).unwrap_or(levels.len() - 1);
        let duration = clip.samples.len() as f64 / f64::from(clip.sample_rate);
        let to_time = |frame: usize| ((frame * step) as f64 / f64::from(clip.sample_rate)).min(duration);
        (to_time(first), to_time(last + 1))
    }
}

impl Aligner for EvenAligner {
    type Error = AlignError;

    fn align(&self, audio: &AudioClip, transcript: &str) -> Result<Alignment, AlignError> {
        Ok(self.align_words(audio, transcript)?.alignment)
    }
}
