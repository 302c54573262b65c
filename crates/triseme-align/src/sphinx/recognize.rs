//! Audio without a transcript: the phones recognised from the audio alone, by either of two
//! methods ([`Recognizer`]):
//!
//! * **phones**: PocketSphinx's phone decoder (`allphone` search) with the phone language model
//!   `en-us-phone.lm.bin` (the method of Rhubarb Lip Sync's phonetic recogniser);
//! * **words**: word recognition with the general English language model `en-us.lm.bin` and
//!   the CMU dictionary, then forced alignment of the recognised words
//!   ([`crate::PocketSphinxAligner`]), so every phone comes from a dictionary pronunciation.
//!
//! `docs/align.md` measures both on the GRID WAVs (phone error rate, boundary accuracy, and the
//! animation's error); [`Recognizer::DEFAULT`] is the better one there.

use std::path::PathBuf;

use triseme_core::{Alignment, AudioClip, WordSegment};

use super::stream::{DEFAULT_PHONE_LM, check_phone_lm, decoded_phone, phone_options};
use super::{
    DEFAULT_DICT, DEFAULT_MODEL_DIR, FRAME_RATE, PocketSphinxAligner, check_model_dir, ffi, log_tail,
    open_decoder, temp_dir, to_pcm,
};
use crate::transcript::{WordPhone, assemble};
use crate::{AlignError, CLIP_ORIGIN, Pronouncer, Recognizer, TARGET_SAMPLE_RATE, prepare_clip};

/// Where Debian's `pocketsphinx-en-us` installs the general English word language model.
pub const DEFAULT_WORD_LM: &str = "/usr/share/pocketsphinx/model/en-us/en-us.lm.bin";

/// What was recognised in a clip.
#[derive(Debug, Clone, PartialEq)]
pub struct Recognized {
    /// Phones covering the whole clip, silences merged (as [`crate::AlignedUtterance`]'s).
    pub alignment: Alignment,
    /// [`Recognizer::Words`]: the recognised words' spans, tiling the clip like
    /// [`crate::AlignedUtterance::words`]. `None` for phone decoding.
    pub words: Option<Vec<WordSegment>>,
    /// [`Recognizer::Words`]: the recognised words, space-separated.
    pub transcript: Option<String>,
}

/// A recogniser of phones from audio alone (see the module docs).
pub struct PocketSphinxRecognizer {
    method: Recognizer,
    model_dir: PathBuf,
    phone_lm: PathBuf,
    word_lm: PathBuf,
    dict: PathBuf,
    aligner: Option<PocketSphinxAligner>,
    extra_args: Vec<String>,
}

impl std::fmt::Debug for PocketSphinxRecognizer {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("PocketSphinxRecognizer")
            .field("method", &self.method)
            .field("model_dir", &self.model_dir)
            .field("extra_args", &self.extra_args)
            .finish_non_exhaustive()
    }
}

impl PocketSphinxRecognizer {
    /// A recogniser with Debian's model files ([`DEFAULT_MODEL_DIR`], [`DEFAULT_PHONE_LM`],
    /// [`DEFAULT_WORD_LM`], [`DEFAULT_DICT`]). `pronouncer` gives the pronunciations the
    /// recognised words are aligned with ([`Recognizer::Words`]; it should know the
    /// dictionary's words, e.g. CMUdict).
    pub fn new(
        method: Recognizer,
        pronouncer: impl Pronouncer + 'static,
    ) -> Result<PocketSphinxRecognizer, AlignError> {
        let model_dir = PathBuf::from(DEFAULT_MODEL_DIR);
        check_model_dir(&model_dir)?;
        let (phone_lm, word_lm, dict) =
            (PathBuf::from(DEFAULT_PHONE_LM), PathBuf::from(DEFAULT_WORD_LM), PathBuf::from(DEFAULT_DICT));
        let aligner = match method {
            Recognizer::Phones => {
                check_phone_lm(&phone_lm)?;
                None
            }
            Recognizer::Words => {
                for (path, what) in
                    [(&word_lm, "word language model en-us.lm.bin"), (&dict, "dictionary cmudict-en-us.dict")]
                {
                    if !path.is_file() {
                        return Err(AlignError::Model {
                            path: path.display().to_string(),
                            detail: format!("no {what} there (install Debian's pocketsphinx-en-us)"),
                        });
                    }
                }
                Some(PocketSphinxAligner::with_model_dir(pronouncer, &model_dir)?)
            }
        };
        Ok(PocketSphinxRecognizer {
            method,
            model_dir,
            phone_lm,
            word_lm,
            dict,
            aligner,
            extra_args: Vec::new(),
        })
    }

    /// Extra decoder options of the recognition pass as name/value pairs (as
    /// [`PocketSphinxAligner::with_extra_args`]; the alignment pass of
    /// [`Recognizer::Words`] keeps its own).
    pub fn with_extra_args(
        mut self,
        args: impl IntoIterator<Item = impl Into<String>>,
    ) -> PocketSphinxRecognizer {
        self.extra_args = args.into_iter().map(Into::into).collect();
        self
    }

    /// The method.
    pub fn method(&self) -> Recognizer {
        self.method
    }

    /// Recognises the phones of `audio` (any rate; resampled to 16 kHz mono).
    pub fn recognize(&self, audio: &AudioClip) -> Result<Recognized, AlignError> {
        let clip = prepare_clip(audio, CLIP_ORIGIN)?;
        let duration = clip.samples.len() as f64 / f64::from(TARGET_SAMPLE_RATE);
        let pcm = to_pcm(&clip.samples);
        let model = self.model_dir.display().to_string();
        match (self.method, &self.aligner) {
            (Recognizer::Words, Some(aligner)) => {
                let (lm, dict) = (self.word_lm.display().to_string(), self.dict.display().to_string());
                let options = vec![
                    ("-hmm", model.as_str()),
                    ("-lm", lm.as_str()),
                    ("-dict", dict.as_str()),
                    ("-remove_silence", "no"),
                    ("-samprate", "16000"),
                    ("-frate", "100"),
                ];
                let (hyp, _) = self.run(options, &pcm)?;
                let words: Vec<&str> = hyp
                    .split_whitespace()
                    .filter(|w| !(w.starts_with('<') || w.starts_with('[') || w.starts_with('+')))
                    .collect();
                if words.is_empty() {
                    return Err(AlignError::Decoder {
                        detail: "no word was recognised in the audio (is it speech?)".into(),
                    });
                }
                let transcript = words.join(" ");
                let aligned = aligner.align_words(&clip, &transcript)?;
                Ok(Recognized {
                    alignment: aligned.alignment,
                    words: Some(aligned.words),
                    transcript: Some(transcript),
                })
            }
            _ => {
                let lm = self.phone_lm.display().to_string();
                let (_, segments) = self.run(phone_options(&model, &lm), &pcm)?;
                let phones: Vec<WordPhone> = segments
                    .into_iter()
                    .filter(|(_, first, last)| last >= first)
                    .map(|(unit, first, last)| WordPhone {
                        segment: triseme_core::PhoneSegment {
                            phoneme: decoded_phone(&unit),
                            start: f64::from(first) / f64::from(FRAME_RATE),
                            end: f64::from(last + 1) / f64::from(FRAME_RATE),
                        },
                        word: None,
                    })
                    .collect();
                if !phones.iter().any(|p| !p.segment.phoneme.is_silence()) {
                    return Err(AlignError::Decoder {
                        detail: "no speech phone was recognised in the audio (is it speech?)".into(),
                    });
                }
                Ok(Recognized {
                    alignment: assemble(phones, &[], duration)?.alignment,
                    words: None,
                    transcript: None,
                })
            }
        }
    }

    /// Decodes `pcm` as one utterance: the hypothesis text and the best path.
    fn run(
        &self,
        options: Vec<(&str, &str)>,
        pcm: &[i16],
    ) -> Result<(String, Vec<ffi::Segment>), AlignError> {
        let dir = temp_dir()?;
        let log = dir.path().join("pocketsphinx.log");
        let mut decoder = open_decoder(options, &self.extra_args, &log)?;
        let failure = |what: &str| AlignError::Decoder { detail: format!("{what}{}", log_tail(&log)) };
        decoder.start().map_err(|_| failure("ps_start_utt failed"))?;
        decoder.process(pcm, true).map_err(|_| failure("processing the audio failed"))?;
        decoder.end().map_err(|_| failure("ps_end_utt failed"))?;
        let hyp = decoder.hypothesis().unwrap_or_default();
        let path = decoder.best_path().unwrap_or_default();
        Ok((hyp, path))
    }
}
