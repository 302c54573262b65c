//! The baseline aligner: find where the speech is by frame energy, then give every phone the
//! same share of it.

use triseme_core::{Aligner, Alignment, AudioClip, PhoneSegment};

use crate::transcript::{AlignedUtterance, Pronouncer, WordPhone, assemble, lookup_transcript};
use crate::{AlignError, CLIP_ORIGIN, prepare_clip};

/// Analysis frame step of the energy detector, in seconds.
pub const EVEN_FRAME_STEP: f64 = 0.010;

/// A forced aligner that needs no recogniser: the speech region runs from the first to the
/// last 10 ms frame whose level (dB) is above `floor + fraction · (peak − floor)`, where
/// `peak` is the loudest frame, `floor` the 10th-percentile frame (the background noise) and
/// `fraction` [`EvenAligner::with_threshold_fraction`] (default 0.5); the transcript's phones
/// (each word's first pronunciation) share that region evenly, and before and after it is
/// `SIL`. There are no pauses between words.
///
/// It is the fallback when the `pocketsphinx` feature is off, the baseline the recogniser's
/// accuracy is compared with, and a second implementation of [`Aligner`].
pub struct EvenAligner {
    pronouncer: Box<dyn Pronouncer>,
    fraction: f64,
    min_phone: f64,
}

impl std::fmt::Debug for EvenAligner {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("EvenAligner")
            .field("fraction", &self.fraction)
            .field("min_phone", &self.min_phone)
            .finish()
    }
}

impl EvenAligner {
    /// An aligner that looks words up in `pronouncer`.
    pub fn new(pronouncer: impl Pronouncer + 'static) -> EvenAligner {
        EvenAligner { pronouncer: Box::new(pronouncer), fraction: 0.5, min_phone: 0.030 }
    }

    /// Where between the noise floor (0) and the loudest frame (1) the speech threshold lies.
    ///
    /// # Panics
    /// If `fraction` is not in `[0, 1]` (a programming error, not user data).
    pub fn with_threshold_fraction(mut self, fraction: f64) -> EvenAligner {
        assert!((0.0..=1.0).contains(&fraction), "fraction must be in [0, 1], got {fraction}");
        self.fraction = fraction;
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

    /// `(start, end)` in seconds of the frames from the first to the last above the threshold.
    fn speech_region(&self, clip: &AudioClip) -> (f64, f64) {
        let step = (EVEN_FRAME_STEP * f64::from(clip.sample_rate)).round().max(1.0) as usize;
        // Digital silence (-inf dB) counts as a very quiet frame, so the arithmetic stays finite.
        let levels: Vec<f64> = clip.samples.chunks(step).map(|c| crate::rms_dbfs(c).max(-200.0)).collect();
        let mut sorted = levels.clone();
        sorted.sort_by(f64::total_cmp);
        let floor = sorted[sorted.len() / 10];
        let peak = sorted[sorted.len() - 1];
        let threshold = floor + self.fraction * (peak - floor);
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
