//! Phone-level forced alignment with CMU PocketSphinx 0.8 (Debian's `libpocketsphinx-dev` and
//! `pocketsphinx-en-us`), through the `pocketsphinx` crate.
//!
//! PocketSphinx 0.8 reports segment times for *words* only, so every phone of the transcript
//! becomes a word of its own: the dictionary written for each call has one entry per phone
//! position, named after its word, pronunciation variant and place (`w3a1p0 EY` is the first
//! phone of variant 2 of word 4), and the JSGF grammar is the transcript's phone sequence with
//! every variant of a word as an alternative and an optional `sil` between words and at both
//! ends. The recogniser therefore can only choose variants and silences, and the name of each
//! recognised "word" says exactly which phone of which word it is. Cross-word (here:
//! cross-phone) triphone context is kept, because the dictionary entries are real phones.
//!
//! The options given to the decoder, all of them (the rest are PocketSphinx's defaults and the
//! model's own `feat.params`, e.g. `-cmn batch`, `-feat 1s_c_d_dd`):
//!
//! | option | value | why |
//! |---|---|---|
//! | `-hmm` | the model directory | the en-us continuous model (default `/usr/share/pocketsphinx/model/en-us/en-us`) |
//! | `-dict` | the per-call phone dictionary | one word per phone position (above) |
//! | `-jsgf` | the per-call grammar | the transcript's phone sequence |
//! | `-remove_silence` | `no` | the default voice-activity filter drops silent frames, and every later time shifts (by about 0.34 s on GRID) |
//! | `-samprate` | `16000` | the model's rate; the input is resampled to it |
//! | `-frate` | `100` | 10 ms frames: times are frame indices / 100 |
//! | `-fsgusefiller` | `no` | no filler words inside a word; silence only where the grammar allows it |
//! | `-bestpath` | `no` | the Viterbi path of the grammar search itself (no lattice rescoring) |
//! | `-beam`, `-pbeam`, `-wbeam` | `1e-80` | wide beams, so the single grammar path is not pruned away (forced alignment, not recognition) |
//! | `-logfn` | a file in the call's temporary directory | the decoder's log; its tail is quoted in errors |
//!
//! The audio is processed as one utterance (`full_utt`), so cepstral mean normalisation uses
//! the whole clip. One process-wide lock serialises every call into the library (in `ffi`):
//! PocketSphinx's log file is global.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use triseme_core::{Aligner, Alignment, AudioClip, PhoneSegment, Phoneme};

use crate::transcript::{
    AlignedUtterance, Pronouncer, TranscriptWord, WordPhone, assemble, lookup_transcript,
};
use crate::{AlignError, CLIP_ORIGIN, TARGET_SAMPLE_RATE, prepare_clip};

mod ffi;
mod recognize;
mod stream;

pub use recognize::{DEFAULT_WORD_LM, PocketSphinxRecognizer, Recognized};
pub use stream::{
    CEPSTRA, DEFAULT_LAG_FRAMES, DEFAULT_PHONE_LM, DEFAULT_QUIET_DB, DEFAULT_STABLE_FRAMES,
    HARD_UTTERANCE_SECONDS, MAX_TRANSCRIPT_SECONDS, RecognizerStream, SOFT_UTTERANCE_SECONDS, StreamOptions,
    StreamPhone,
};

/// Where Debian's `pocketsphinx-en-us` installs the acoustic model.
pub const DEFAULT_MODEL_DIR: &str = "/usr/share/pocketsphinx/model/en-us/en-us";
/// Where Debian's `pocketsphinx-en-us` installs its pronunciation dictionary (CMUdict in
/// Sphinx format; readable with [`crate::PronunciationMap::from_sphinx_dict`]).
pub const DEFAULT_DICT: &str = "/usr/share/pocketsphinx/model/en-us/cmudict-en-us.dict";
/// Frames per second of the decoder (`-frate`).
pub const FRAME_RATE: u32 = 100;
/// The shortest phone the decoder can place: 3 HMM states of one frame each.
pub const MIN_PHONE_SECONDS: f64 = 0.030;

/// Files the acoustic model directory must hold.
const MODEL_FILES: &[&str] = &["mdef", "means", "variances", "transition_matrices", "feat.params"];

/// The PocketSphinx phone a phoneme is aligned as, or `None` when it has no acoustic model
/// of its own and is left out (`Q`, the glottal stop). The 39 CMUdict phones are themselves;
/// TIMIT's extras map to their nearest CMUdict phone (`AX` → `AH`, `AXR` → `ER`, `IX` → `IH`,
/// `UX` → `UW`, `DX` → `D`, `EL`/`EM`/`EN` → `L`/`M`/`N`, `NX` → `N`, `WH` → `W`); `SIL` is
/// `SIL`; `PIT` has none.
pub fn model_phone(p: Phoneme) -> Option<&'static str> {
    use Phoneme as P;
    let mapped = match p {
        P::AX => P::AH,
        P::AXR => P::ER,
        P::IX => P::IH,
        P::UX => P::UW,
        P::DX => P::D,
        P::EL => P::L,
        P::EM => P::M,
        P::EN => P::N,
        P::NX => P::N,
        P::WH => P::W,
        P::Q | P::PIT => return None,
        other => other,
    };
    Some(mapped.symbol())
}

/// A forced aligner backed by PocketSphinx (see the module docs for the method and every
/// option it sets).
pub struct PocketSphinxAligner {
    pronouncer: Box<dyn Pronouncer>,
    model_dir: PathBuf,
    extra_args: Vec<String>,
}

impl std::fmt::Debug for PocketSphinxAligner {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("PocketSphinxAligner")
            .field("model_dir", &self.model_dir)
            .field("extra_args", &self.extra_args)
            .finish()
    }
}

impl PocketSphinxAligner {
    /// An aligner with the model at [`DEFAULT_MODEL_DIR`].
    pub fn new(pronouncer: impl Pronouncer + 'static) -> Result<PocketSphinxAligner, AlignError> {
        PocketSphinxAligner::with_model_dir(pronouncer, Path::new(DEFAULT_MODEL_DIR))
    }

    /// An aligner with the acoustic model in `model_dir` (checked to hold `mdef`, `means`,
    /// `variances`, `transition_matrices` and `feat.params`).
    pub fn with_model_dir(
        pronouncer: impl Pronouncer + 'static,
        model_dir: &Path,
    ) -> Result<PocketSphinxAligner, AlignError> {
        check_model_dir(model_dir)?;
        Ok(PocketSphinxAligner {
            pronouncer: Box::new(pronouncer),
            model_dir: model_dir.to_path_buf(),
            extra_args: Vec::new(),
        })
    }

    /// Extra decoder options as name/value pairs (`["-beam", "1e-60"]`): a name this crate
    /// already sets gets the new value, others are added. For experiments; the defaults are
    /// what the accuracy test measures.
    pub fn with_extra_args(
        mut self,
        args: impl IntoIterator<Item = impl Into<String>>,
    ) -> PocketSphinxAligner {
        self.extra_args = args.into_iter().map(Into::into).collect();
        self
    }

    /// The acoustic model directory.
    pub fn model_dir(&self) -> &Path {
        &self.model_dir
    }

    /// Aligns and also returns the word spans.
    pub fn align_words(&self, audio: &AudioClip, transcript: &str) -> Result<AlignedUtterance, AlignError> {
        let words = lookup_transcript(transcript, self.pronouncer.as_ref())?;
        let plan = Plan::new(&words)?;
        let clip = prepare_clip(audio, CLIP_ORIGIN)?;
        let duration = clip.samples.len() as f64 / f64::from(TARGET_SAMPLE_RATE);
        let needed = plan.min_phones as f64 * MIN_PHONE_SECONDS;
        if needed > duration {
            return Err(AlignError::TooShort {
                origin: CLIP_ORIGIN.to_owned(),
                duration,
                phones: plan.min_phones,
                needed,
            });
        }
        let pcm = to_pcm(&clip.samples);
        let segments = self.decode(&plan, &pcm)?;
        let mut phones = Vec::with_capacity(segments.len());
        for (name, first, last) in segments {
            let start = f64::from(first) / f64::from(FRAME_RATE);
            let end = f64::from(last + 1) / f64::from(FRAME_RATE);
            let (phoneme, word) = match plan.lookup(&name) {
                Some((w, phoneme)) => (phoneme, Some(w)),
                // `sil`, and anything else the decoder reports (fillers, `<s>`), is silence.
                None => (Phoneme::SIL, None),
            };
            phones.push(WordPhone { segment: PhoneSegment { phoneme, start, end }, word });
        }
        assemble(phones, &words, duration)
    }

    /// Runs the decoder; returns `(word name, first frame, last frame)` of every segment with
    /// at least one frame.
    fn decode(&self, plan: &Plan, pcm: &[i16]) -> Result<Vec<(String, i32, i32)>, AlignError> {
        let dir = temp_dir()?;
        let dict = dir.path().join("phones.dict");
        let jsgf = dir.path().join("utterance.jsgf");
        let log = dir.path().join("pocketsphinx.log");
        for (path, text) in [(&dict, &plan.dictionary), (&jsgf, &plan.grammar)] {
            std::fs::write(path, text)
                .map_err(|source| AlignError::Io { origin: path.display().to_string(), source })?;
        }
        let model = self.model_dir.display().to_string();
        let (dict_s, jsgf_s) = (dict.display().to_string(), jsgf.display().to_string());
        let options = alignment_options(&model, &dict_s, &jsgf_s);
        let failure = |what: &str| AlignError::Decoder { detail: format!("{what}{}", log_tail(&log)) };
        let mut decoder = open_decoder(options, &self.extra_args, &log)?;
        let segments = decoder.decode(pcm).map_err(|f| match f {
            ffi::Failure::Utterance(what) => failure(what),
            _ => failure("decoding failed"),
        })?;
        drop(decoder);
        let Some(segments) = segments else {
            return Err(failure(
                "no alignment: the search did not reach the end of the grammar (does the audio say the transcript?)",
            ));
        };
        let out: Vec<(String, i32, i32)> =
            segments.into_iter().filter(|(_, first, last)| last >= first).collect();
        if !out.iter().any(|(name, _, _)| plan.lookup(name).is_some()) {
            return Err(failure("the decoder returned no phone of the transcript"));
        }
        Ok(out)
    }
}

impl Aligner for PocketSphinxAligner {
    type Error = AlignError;

    fn align(&self, audio: &AudioClip, transcript: &str) -> Result<Alignment, AlignError> {
        Ok(self.align_words(audio, transcript)?.alignment)
    }
}

/// The per-call dictionary and grammar, and the map back from dictionary words to phones.
struct Plan {
    dictionary: String,
    grammar: String,
    /// `names[w][a][k]`: the phoneme of dictionary word `w{w}a{a}p{k}`, the `k`-th aligned
    /// phone of variant `a` of word `w` (as the pronouncer gave it, before [`model_phone`]).
    names: Vec<Vec<Vec<Phoneme>>>,
    /// Phones in the shortest path through the grammar.
    min_phones: usize,
}

impl Plan {
    fn new(words: &[TranscriptWord]) -> Result<Plan, AlignError> {
        let mut dictionary = String::from("sil SIL\n");
        let mut grammar = String::from("#JSGF V1.0;\n\ngrammar triseme;\n\npublic <utterance> = [ sil ]");
        let mut rules = String::new();
        let mut names = Vec::with_capacity(words.len());
        let mut min_phones = 0;
        for (w, word) in words.iter().enumerate() {
            let mut variants = Vec::with_capacity(word.pronunciations.len());
            let mut alternatives = Vec::with_capacity(word.pronunciations.len());
            for (a, pron) in word.pronunciations.iter().enumerate() {
                let kept: Vec<(Phoneme, &str)> =
                    pron.iter().filter_map(|&p| model_phone(p).map(|m| (p, m))).collect();
                if kept.is_empty() {
                    return Err(AlignError::EmptyPronunciation {
                        position: w + 1,
                        word: word.written.clone(),
                        pronunciation: pron.iter().map(|p| p.symbol()).collect::<Vec<_>>().join(" "),
                    });
                }
                let mut tokens = Vec::with_capacity(kept.len());
                for (k, (_, model)) in kept.iter().enumerate() {
                    let name = format!("w{w}a{a}p{k}");
                    let _ = writeln!(dictionary, "{name} {model}");
                    tokens.push(name);
                }
                alternatives.push(tokens.join(" "));
                variants.push(kept.iter().map(|(p, _)| *p).collect::<Vec<_>>());
            }
            min_phones += variants.iter().map(Vec::len).min().unwrap_or(0);
            let _ = write!(grammar, " <w{w}> [ sil ]");
            let _ = writeln!(rules, "<w{w}> = {};", alternatives.join(" | "));
            names.push(variants);
        }
        grammar.push_str(";\n\n");
        grammar.push_str(&rules);
        Ok(Plan { dictionary, grammar, names, min_phones })
    }

    /// `(word index, phone index)` of a dictionary word written by [`Plan::new`].
    fn place(&self, name: &str) -> Option<(usize, usize)> {
        let rest = name.strip_prefix('w')?;
        let (w, rest) = rest.split_once('a')?;
        let (a, k) = rest.split_once('p')?;
        let (w, a, k): (usize, usize, usize) = (w.parse().ok()?, a.parse().ok()?, k.parse().ok()?);
        self.names.get(w)?.get(a)?.get(k)?;
        Some((w, k))
    }

    /// `(word, variant, phone)` indices of a dictionary word written by [`Plan::new`].
    fn position(&self, name: &str) -> Option<(usize, usize, usize)> {
        let rest = name.strip_prefix('w')?;
        let (w, rest) = rest.split_once('a')?;
        let (a, k) = rest.split_once('p')?;
        let (w, a, k): (usize, usize, usize) = (w.parse().ok()?, a.parse().ok()?, k.parse().ok()?);
        self.names.get(w)?.get(a)?.get(k)?;
        Some((w, a, k))
    }

    /// The phones after position `(w, a, k)`: the rest of that variant, then the first variant
    /// of every later word.
    fn after(&self, (w, a, k): (usize, usize, usize)) -> Vec<Phoneme> {
        let mut out = self.names[w][a][k + 1..].to_vec();
        out.extend(self.names[w + 1..].iter().flat_map(|variants| variants[0].iter().copied()));
        out
    }

    /// Every word's first variant: the phones expected before any has been heard.
    fn after_start(&self) -> Vec<Phoneme> {
        self.names.iter().flat_map(|variants| variants[0].iter().copied()).collect()
    }

    /// `(word index, phoneme)` of a dictionary word written by [`Plan::new`].
    fn lookup(&self, name: &str) -> Option<(usize, Phoneme)> {
        let rest = name.strip_prefix('w')?;
        let (w, rest) = rest.split_once('a')?;
        let (a, k) = rest.split_once('p')?;
        let (w, a, k): (usize, usize, usize) = (w.parse().ok()?, a.parse().ok()?, k.parse().ok()?);
        let phoneme = *self.names.get(w)?.get(a)?.get(k)?;
        Some((w, phoneme))
    }
}

/// The decoder options of forced alignment (the table in the module docs), less `-logfn`.
fn alignment_options<'a>(model: &'a str, dict: &'a str, jsgf: &'a str) -> Vec<(&'static str, &'a str)> {
    vec![
        ("-hmm", model),
        ("-dict", dict),
        ("-jsgf", jsgf),
        ("-remove_silence", "no"),
        ("-samprate", "16000"),
        ("-frate", "100"),
        ("-fsgusefiller", "no"),
        ("-bestpath", "no"),
        ("-beam", "1e-80"),
        ("-pbeam", "1e-80"),
        ("-wbeam", "1e-80"),
    ]
}

/// Opens a decoder with `options`, then `extra` name/value pairs (a name already set gets the
/// new value, others are added), logging to `log`.
fn open_decoder(
    options: Vec<(&str, &str)>,
    extra: &[String],
    log: &Path,
) -> Result<ffi::Decoder, AlignError> {
    let log_s = log.display().to_string();
    let mut options: Vec<(String, String)> =
        options.into_iter().map(|(k, v)| (k.to_owned(), v.to_owned())).collect();
    options.push(("-logfn".to_owned(), log_s));
    for pair in extra.chunks(2) {
        let value = pair.get(1).cloned().unwrap_or_default();
        match options.iter_mut().find(|(k, _)| *k == pair[0]) {
            Some(slot) => slot.1 = value,
            None => options.push((pair[0].clone(), value)),
        }
    }
    let mut args = vec!["triseme-align".to_owned()];
    args.extend(options.into_iter().flat_map(|(k, v)| [k, v]));
    if let Some(bad) = args.iter().find(|a| a.contains('\0')) {
        return Err(AlignError::Decoder { detail: format!("option {bad:?} contains a NUL byte") });
    }
    ffi::Decoder::new(&args).map_err(|f| {
        let what = match f {
            ffi::Failure::Options => "the options were refused",
            _ => {
                "the decoder could not be initialised (model, dictionary, grammar or language model rejected)"
            }
        };
        AlignError::Decoder { detail: format!("{what}{}", log_tail(log)) }
    })
}

/// The decoder's temporary directory (dictionary, grammar, log).
fn temp_dir() -> Result<tempfile::TempDir, AlignError> {
    tempfile::Builder::new()
        .prefix("triseme-align-")
        .tempdir()
        .map_err(|source| AlignError::Io { origin: std::env::temp_dir().display().to_string(), source })
}

/// Checks that `model_dir` holds a PocketSphinx acoustic model.
fn check_model_dir(model_dir: &Path) -> Result<(), AlignError> {
    let missing: Vec<&str> = MODEL_FILES.iter().copied().filter(|f| !model_dir.join(f).is_file()).collect();
    if missing.is_empty() {
        return Ok(());
    }
    Err(AlignError::Model {
        path: model_dir.display().to_string(),
        detail: format!(
            "missing {} (install Debian's pocketsphinx-en-us, or give the directory of a PocketSphinx acoustic model)",
            missing.join(", ")
        ),
    })
}

/// 16-bit PCM of a prepared clip (samples in [-1, 1]).
fn to_pcm(samples: &[f32]) -> Vec<i16> {
    samples.iter().map(|&s| (f64::from(s) * 32767.0).round().clamp(-32768.0, 32767.0) as i16).collect()
}

/// The last lines of the decoder's log, for error messages.
fn log_tail(log: &Path) -> String {
    let Ok(text) = std::fs::read_to_string(log) else {
        return String::new();
    };
    let lines: Vec<&str> = text.lines().filter(|l| !l.trim().is_empty()).collect();
    let tail = &lines[lines.len().saturating_sub(4)..];
    if tail.is_empty() { String::new() } else { format!("; decoder log ends: {}", tail.join(" | ")) }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn plan_names_every_phone_of_every_variant() {
        let words = vec![
            TranscriptWord {
                written: "a".into(),
                pronunciations: vec![vec![Phoneme::AH], vec![Phoneme::EY]],
            },
            TranscriptWord {
                written: "button".into(),
                pronunciations: vec![vec![Phoneme::B, Phoneme::AH, Phoneme::Q, Phoneme::EN]],
            },
        ];
        let plan = Plan::new(&words).unwrap();
        assert_eq!(plan.dictionary, "sil SIL\nw0a0p0 AH\nw0a1p0 EY\nw1a0p0 B\nw1a0p1 AH\nw1a0p2 N\n");
        assert_eq!(
            plan.grammar,
            "#JSGF V1.0;\n\ngrammar triseme;\n\npublic <utterance> = [ sil ] <w0> [ sil ] <w1> [ sil ];\n\n\
             <w0> = w0a0p0 | w0a1p0;\n<w1> = w1a0p0 w1a0p1 w1a0p2;\n"
        );
        assert_eq!(plan.min_phones, 4);
        assert_eq!(plan.lookup("w0a1p0"), Some((0, Phoneme::EY)));
        // The syllabic EN keeps its own label in the output, aligned as N.
        assert_eq!(plan.lookup("w1a0p2"), Some((1, Phoneme::EN)));
        assert_eq!(plan.lookup("w1a0p3"), None);
        assert_eq!(plan.lookup("sil"), None);
        assert_eq!(plan.lookup("<sil>"), None);
    }

    #[test]
    fn only_q_is_an_empty_pronunciation() {
        let words = vec![TranscriptWord { written: "uh".into(), pronunciations: vec![vec![Phoneme::Q]] }];
        let e = Plan::new(&words).err().unwrap().to_string();
        assert_eq!(e, "word 1 \"uh\": pronunciation \"Q\" has no speech phone");
    }
}
