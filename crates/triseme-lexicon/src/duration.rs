//! The phone-duration model: a log-domain additive model fitted with medians.
//!
//! `ln d = μ(phoneme) + Σ_f e_f(class, level_f)`, where the intercept `μ` is the phoneme's
//! robust (median) log duration, shrunk towards its manner class, and each context factor `f`
//! adds a log offset that depends on the phone's duration class (vowel, voiced or voiceless
//! consonant) and the factor's level:
//!
//! | factor | levels |
//! |---|---|
//! | position in word × phrase-final word | single/initial/medial/final/unknown × no/yes |
//! | phrase-initial word | no/yes |
//! | previous phone | silence, vowel, voiced consonant, voiceless consonant |
//! | next phone | the same four |
//! | word length in phones | unknown, 1, 2, 3, 4 or more |
//!
//! "Phrase" means a run of words between silences, so the final lengthening before a pause and
//! at the end of an utterance is one effect. The factors were chosen by measurement on GRID
//! (`docs/text.md`); the offsets are fitted by backfitting with medians (robust to the
//! aligner's outliers), each shrunk towards 0 by `n / (n + shrinkage)`. Phonemes without
//! samples back off to their manner class, then to the global median; every prediction is at
//! least `min_duration` (30 ms by default: the forced aligner's floor of 3 states × 10 ms).

use serde::{Deserialize, Serialize};
use triseme_core::{Alignment, Phoneme, PhonemeClass, SILENCE_LABELS, WordSegment};
use triseme_util::stats::median;

use crate::LexiconError;

/// The default floor of every predicted duration, in seconds.
pub const MIN_DURATION: f64 = 0.030;

/// Where a phone sits in its word.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum WordPosition {
    /// The word's only phone.
    Single,
    /// First of several.
    Initial,
    /// Neither first nor last.
    Medial,
    /// Last of several.
    Final,
    /// Word boundaries are not known (training data without a words tier).
    Unknown,
}

impl WordPosition {
    fn index(self) -> usize {
        self as usize
    }
}

/// The class of a neighbouring phone.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum Neighbour {
    /// Silence (a pause, or the start or end of the utterance).
    Silence,
    /// A vowel.
    Vowel,
    /// A voiced consonant.
    VoicedConsonant,
    /// A voiceless consonant.
    VoicelessConsonant,
}

impl Neighbour {
    /// The class of phoneme `p` as a neighbour (`SIL` and `PIT` are silence).
    pub fn of(p: Phoneme) -> Neighbour {
        match DurationClass::of(p) {
            None => Neighbour::Silence,
            Some(DurationClass::Vowel) => Neighbour::Vowel,
            Some(DurationClass::VoicedConsonant) => Neighbour::VoicedConsonant,
            Some(DurationClass::VoicelessConsonant) => Neighbour::VoicelessConsonant,
        }
    }

    fn index(self) -> usize {
        self as usize
    }
}

/// The three classes whose context effects are fitted separately.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum DurationClass {
    /// Vowels.
    Vowel,
    /// Voiced consonants (nasals, liquids, glides, voiced stops, fricatives, affricates, flaps).
    VoicedConsonant,
    /// Voiceless consonants.
    VoicelessConsonant,
}

impl DurationClass {
    /// The class of `p`; `None` for `SIL` and `PIT`, which have no modelled duration.
    pub fn of(p: Phoneme) -> Option<DurationClass> {
        use Phoneme::*;
        match p.class() {
            PhonemeClass::Vowel => Some(DurationClass::Vowel),
            PhonemeClass::Silence | PhonemeClass::Neutral => None,
            _ => Some(match p {
                P | T | K | CH | F | TH | S | SH | HH | WH | Q => DurationClass::VoicelessConsonant,
                _ => DurationClass::VoicedConsonant,
            }),
        }
    }

    fn index(self) -> usize {
        self as usize
    }
}

/// Manner classes: the back-off of a phoneme the training data lack.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
pub enum MannerClass {
    /// Monophthongs (`AA AE AH AO EH ER IH IY UH UW`, TIMIT's reduced vowels).
    Monophthong,
    /// Diphthongs (`AW AY EY OW OY`).
    Diphthong,
    /// Stops and flaps.
    Stop,
    /// `CH JH`.
    Affricate,
    /// Fricatives and `HH`.
    Fricative,
    /// Nasals.
    Nasal,
    /// `L R` and syllabic `EL`.
    Liquid,
    /// `W Y WH`.
    Glide,
    /// `SIL`, `PIT`.
    Other,
}

impl MannerClass {
    /// The manner class of `p`.
    pub fn of(p: Phoneme) -> MannerClass {
        use Phoneme::*;
        match p {
            AW | AY | EY | OW | OY => MannerClass::Diphthong,
            _ if p.class() == PhonemeClass::Vowel => MannerClass::Monophthong,
            B | D | G | P | T | K | DX | Q => MannerClass::Stop,
            CH | JH => MannerClass::Affricate,
            F | V | TH | DH | S | Z | SH | ZH | HH => MannerClass::Fricative,
            M | N | NG | EM | EN | NX => MannerClass::Nasal,
            L | R | EL => MannerClass::Liquid,
            W | Y | WH => MannerClass::Glide,
            _ => MannerClass::Other,
        }
    }
}

/// Everything the model looks at for one phone.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub struct PhoneContext {
    /// The phone.
    pub phoneme: Phoneme,
    /// Its place in its word.
    pub position: WordPosition,
    /// The word follows a silence (or starts the utterance).
    pub phrase_initial: bool,
    /// The word precedes a silence (or ends the utterance).
    pub phrase_final: bool,
    /// The phone before (silence at a pause).
    pub previous: Neighbour,
    /// The phone after (silence at a pause).
    pub next: Neighbour,
    /// Phones in the word; 0 when word boundaries are unknown.
    pub word_length: usize,
}

/// A unit of a phone sequence, for [`contexts`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Unit<'a> {
    /// A word's phones.
    Word(&'a [Phoneme]),
    /// Speech phones whose word boundaries are unknown.
    Phones(&'a [Phoneme]),
    /// A silence.
    Pause,
}

/// The context of every phone of `units`, in order (one per phone of every `Word` and
/// `Phones` unit; pauses have none). Empty units are skipped.
pub fn contexts(units: &[Unit<'_>]) -> Vec<PhoneContext> {
    let units: Vec<Unit<'_>> =
        units.iter().copied().filter(|u| !matches!(u, Unit::Word([]) | Unit::Phones([]))).collect();
    // The flat sequence with pauses as None, to find neighbours across words.
    let mut seq: Vec<Option<Phoneme>> = Vec::new();
    let mut partial: Vec<(usize, PhoneContext)> = Vec::new();
    for (k, unit) in units.iter().enumerate() {
        let (phones, known) = match *unit {
            Unit::Pause => {
                seq.push(None);
                continue;
            }
            Unit::Word(p) => (p, true),
            Unit::Phones(p) => (p, false),
        };
        let initial = k == 0 || matches!(units[k - 1], Unit::Pause);
        let last = k + 1 == units.len() || matches!(units[k + 1], Unit::Pause);
        let n = phones.len();
        for (i, &phoneme) in phones.iter().enumerate() {
            let position = if !known {
                WordPosition::Unknown
            } else if n == 1 {
                WordPosition::Single
            } else if i == 0 {
                WordPosition::Initial
            } else if i + 1 == n {
                WordPosition::Final
            } else {
                WordPosition::Medial
            };
            let ctx = PhoneContext {
                phoneme,
                position,
                phrase_initial: known && initial,
                phrase_final: known && last,
                previous: Neighbour::Silence,
                next: Neighbour::Silence,
                word_length: if known { n } else { 0 },
            };
            partial.push((seq.len(), ctx));
            seq.push(Some(phoneme));
        }
    }
    let class = |j: Option<usize>| {
        j.and_then(|j| seq.get(j).copied().flatten()).map_or(Neighbour::Silence, Neighbour::of)
    };
    partial
        .into_iter()
        .map(|(j, mut ctx)| {
            ctx.previous = class(j.checked_sub(1));
            ctx.next = class(Some(j + 1));
            ctx
        })
        .collect()
}

/// Number of context factors.
pub const FACTORS: usize = 5;
/// The levels of each factor.
const LEVELS: [usize; FACTORS] = [10, 2, 4, 4, 5];
const CLASSES: usize = 3;
/// Names of the factors, in table order (as serialised and as [`Explanation`] lists them).
pub const FACTOR_NAMES: [&str; FACTORS] =
    ["position x phrase-final", "phrase-initial", "previous phone", "next phone", "word length"];

fn levels(ctx: &PhoneContext) -> [usize; FACTORS] {
    [
        ctx.position.index() * 2 + usize::from(ctx.phrase_final),
        usize::from(ctx.phrase_initial),
        ctx.previous.index(),
        ctx.next.index(),
        ctx.word_length.min(4),
    ]
}

/// Fitting parameters of [`DurationModel::fit_with`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct DurationParams {
    /// Floor of every prediction, seconds (default [`MIN_DURATION`]).
    pub min_duration: f64,
    /// A context offset fitted from `n` samples is multiplied by `n / (n + shrinkage)`
    /// (default 5).
    pub shrinkage: f64,
    /// A phoneme's intercept from `n` samples is `(n μ_p + prior μ_class) / (n + prior)`
    /// (default 3).
    pub prior: f64,
    /// Backfitting sweeps (default 10; 0 fits the per-phoneme intercepts alone).
    pub iterations: usize,
    /// Which context factors to fit, in [`FACTOR_NAMES`] order (default all); a factor left
    /// out keeps offsets of 0. For ablations.
    pub factors: [bool; FACTORS],
}

impl Default for DurationParams {
    fn default() -> Self {
        DurationParams {
            min_duration: MIN_DURATION,
            shrinkage: 5.0,
            prior: 3.0,
            iterations: 10,
            factors: [true; FACTORS],
        }
    }
}

/// A phoneme's fitted intercept.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PhonemeStat {
    /// The phoneme.
    pub phoneme: Phoneme,
    /// Its intercept, natural log of seconds.
    pub log_duration: f64,
    /// Training samples.
    pub count: usize,
}

/// A manner class's fitted intercept (the back-off).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ClassStat {
    /// The class.
    pub class: MannerClass,
    /// Its intercept, natural log of seconds.
    pub log_duration: f64,
    /// Training samples.
    pub count: usize,
}

/// Which level of the back-off chain gave a phoneme's intercept.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Backoff {
    /// The phoneme had training samples.
    Phoneme,
    /// Its manner class had samples.
    Class(MannerClass),
    /// Neither: the global intercept.
    Global,
}

/// How a prediction was made.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Explanation {
    /// The intercept (log seconds).
    pub intercept: f64,
    /// Where it came from.
    pub backoff: Backoff,
    /// The offset of each factor (log seconds), in [`FACTOR_NAMES`] order.
    pub effects: [f64; FACTORS],
    /// The prediction in seconds (after the floor).
    pub seconds: f64,
}

/// A fitted phone-duration model (see the module docs). Serialisable; a deserialised model is
/// validated.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "ModelData")]
pub struct DurationModel {
    min_duration: f64,
    global: f64,
    phonemes: Vec<PhonemeStat>,
    classes: Vec<ClassStat>,
    /// One table per factor, `CLASSES × LEVELS[f]`, row-major by class.
    effects: Vec<Vec<f64>>,
    samples: usize,
}

#[derive(Deserialize)]
struct ModelData {
    min_duration: f64,
    global: f64,
    phonemes: Vec<PhonemeStat>,
    classes: Vec<ClassStat>,
    effects: Vec<Vec<f64>>,
    samples: usize,
}

impl TryFrom<ModelData> for DurationModel {
    type Error = LexiconError;
    fn try_from(d: ModelData) -> Result<Self, Self::Error> {
        let bad = |message: String| Err(LexiconError::InvalidModel { message });
        if !(d.min_duration.is_finite() && d.min_duration > 0.0) {
            return bad(format!("min_duration {} is not a positive number", d.min_duration));
        }
        if !d.global.is_finite() {
            return bad(format!("global intercept {} is not finite", d.global));
        }
        for (i, s) in d.phonemes.iter().enumerate() {
            if !s.log_duration.is_finite() {
                return bad(format!("phoneme {} intercept {} is not finite", s.phoneme, s.log_duration));
            }
            if d.phonemes[..i].iter().any(|t| t.phoneme == s.phoneme) {
                return bad(format!("phoneme {} appears twice", s.phoneme));
            }
        }
        for (i, s) in d.classes.iter().enumerate() {
            if !s.log_duration.is_finite() {
                return bad(format!("class {:?} intercept {} is not finite", s.class, s.log_duration));
            }
            if d.classes[..i].iter().any(|t| t.class == s.class) {
                return bad(format!("class {:?} appears twice", s.class));
            }
        }
        if d.effects.len() != FACTORS {
            return bad(format!("{} effect tables, expected {FACTORS}", d.effects.len()));
        }
        for (f, table) in d.effects.iter().enumerate() {
            if table.len() != CLASSES * LEVELS[f] {
                return bad(format!(
                    "effect table {f} ({}) has {} entries, expected {}",
                    FACTOR_NAMES[f],
                    table.len(),
                    CLASSES * LEVELS[f]
                ));
            }
            if let Some((i, v)) = table.iter().enumerate().find(|(_, v)| !v.is_finite()) {
                return bad(format!("effect table {f} ({}) entry {i} is {v}", FACTOR_NAMES[f]));
            }
        }
        Ok(DurationModel {
            min_duration: d.min_duration,
            global: d.global,
            phonemes: d.phonemes,
            classes: d.classes,
            effects: d.effects,
            samples: d.samples,
        })
    }
}

fn phoneme_index(p: Phoneme) -> usize {
    Phoneme::ALL.iter().position(|&q| q == p).unwrap_or(0)
}

fn is_pause_label(word: &str) -> bool {
    let w = word.trim().to_ascii_lowercase();
    w.is_empty() || SILENCE_LABELS.contains(&w.as_str())
}

/// The speech phones of one training utterance with their contexts and durations.
fn observations(
    utterance: usize,
    alignment: &Alignment,
    words: Option<&[WordSegment]>,
) -> Result<Vec<(PhoneContext, f64)>, LexiconError> {
    let spoken: Vec<&WordSegment> = match words {
        Some(ws) => {
            for (index, w) in ws.iter().enumerate() {
                if !(w.start.is_finite() && w.end.is_finite() && w.end > w.start) {
                    return Err(LexiconError::InvalidWord {
                        utterance,
                        index,
                        word: w.word.clone(),
                        start: w.start,
                        end: w.end,
                    });
                }
            }
            ws.iter().filter(|w| !is_pause_label(&w.word)).collect()
        }
        None => Vec::new(),
    };
    let segments = alignment.segments();
    // The word (index into `spoken`) holding each segment's midpoint, if any.
    let word_of = |start: f64, end: f64| {
        let mid = 0.5 * (start + end);
        spoken.iter().position(|w| mid >= w.start && mid < w.end)
    };
    let mut units: Vec<(Option<usize>, Vec<Phoneme>)> = Vec::new(); // (word, phones); empty phones = pause
    let mut durations = Vec::new();
    for seg in segments {
        if DurationClass::of(seg.phoneme).is_none() {
            if units.last().is_none_or(|(_, p)| !p.is_empty()) {
                units.push((None, Vec::new()));
            }
            continue;
        }
        let w = if words.is_some() { word_of(seg.start, seg.end) } else { None };
        durations.push(seg.duration());
        match units.last_mut() {
            Some((last_w, phones)) if !phones.is_empty() && *last_w == w => phones.push(seg.phoneme),
            _ => units.push((w, vec![seg.phoneme])),
        }
    }
    let unit_refs: Vec<Unit<'_>> = units
        .iter()
        .map(|(w, p)| match (w, p.is_empty()) {
            (_, true) => Unit::Pause,
            (Some(_), false) => Unit::Word(p),
            (None, false) => Unit::Phones(p),
        })
        .collect();
    let ctx = contexts(&unit_refs);
    debug_assert_eq!(ctx.len(), durations.len());
    Ok(ctx.into_iter().zip(durations).collect())
}

impl DurationModel {
    /// Fits the model with [`DurationParams::default`]; see [`DurationModel::fit_with`].
    pub fn fit(utterances: &[(Alignment, Option<Vec<WordSegment>>)]) -> Result<DurationModel, LexiconError> {
        DurationModel::fit_with(utterances, &DurationParams::default())
    }

    /// Fits the model to the speech phones of `utterances` (silence and `PIT` are not
    /// modelled). With a words tier (`Some`), each phone belongs to the non-pause word whose
    /// span holds its midpoint (empty and silence labels such as `sil` are pauses); without
    /// one, its position is unknown and only the phoneme and neighbours count.
    pub fn fit_with(
        utterances: &[(Alignment, Option<Vec<WordSegment>>)],
        params: &DurationParams,
    ) -> Result<DurationModel, LexiconError> {
        let invalid = |name: &'static str, value: f64| LexiconError::InvalidOption { name, value };
        if !(params.min_duration.is_finite() && params.min_duration > 0.0) {
            return Err(invalid("min_duration", params.min_duration));
        }
        if !(params.shrinkage.is_finite() && params.shrinkage >= 0.0) {
            return Err(invalid("shrinkage", params.shrinkage));
        }
        if !(params.prior.is_finite() && params.prior >= 0.0) {
            return Err(invalid("prior", params.prior));
        }
        let mut obs = Vec::new();
        for (u, (alignment, words)) in utterances.iter().enumerate() {
            obs.extend(observations(u, alignment, words.as_deref())?);
        }
        if obs.is_empty() {
            return Err(LexiconError::NoTrainingData { utterances: utterances.len() });
        }
        let y: Vec<f64> = obs.iter().map(|(_, d)| d.max(1e-4).ln()).collect();
        let pid: Vec<usize> = obs.iter().map(|(c, _)| phoneme_index(c.phoneme)).collect();
        let cells: Vec<[usize; FACTORS]> = obs
            .iter()
            .map(|(c, _)| {
                let class = DurationClass::of(c.phoneme).map_or(0, DurationClass::index);
                let lv = levels(c);
                std::array::from_fn(|f| class * LEVELS[f] + lv[f])
            })
            .collect();
        let np = Phoneme::ALL.len();
        let mut mu = vec![0.0; np];
        let mut effects: Vec<Vec<f64>> = LEVELS.iter().map(|&l| vec![0.0; CLASSES * l]).collect();
        let total = |effects: &[Vec<f64>], i: usize, skip: Option<usize>| -> f64 {
            (0..FACTORS).filter(|&f| Some(f) != skip).map(|f| effects[f][cells[i][f]]).sum()
        };
        let update_mu = |effects: &[Vec<f64>], mu: &mut Vec<f64>| {
            let mut groups: Vec<Vec<f64>> = vec![Vec::new(); np];
            for i in 0..y.len() {
                groups[pid[i]].push(y[i] - total(effects, i, None));
            }
            for (m, g) in mu.iter_mut().zip(&mut groups) {
                *m = median(g).unwrap_or(0.0);
            }
        };
        update_mu(&effects, &mut mu);
        for _ in 0..params.iterations {
            for f in (0..FACTORS).filter(|&f| params.factors[f]) {
                let mut groups: Vec<Vec<f64>> = vec![Vec::new(); effects[f].len()];
                for i in 0..y.len() {
                    groups[cells[i][f]].push(y[i] - mu[pid[i]] - total(&effects, i, Some(f)));
                }
                for (e, g) in effects[f].iter_mut().zip(&mut groups) {
                    let n = g.len() as f64;
                    *e = median(g).map_or(0.0, |m| m * n / (n + params.shrinkage));
                }
            }
            update_mu(&effects, &mut mu);
        }
        // Intercepts: residual medians per phoneme, per manner class, overall.
        let residual: Vec<f64> = (0..y.len()).map(|i| y[i] - total(&effects, i, None)).collect();
        let mut global_values = residual.clone();
        let global = median(&mut global_values).unwrap_or(0.0);
        let mut classes = Vec::new();
        let mut by_class: Vec<(MannerClass, Vec<f64>)> = Vec::new();
        for (i, (c, _)) in obs.iter().enumerate() {
            let class = MannerClass::of(c.phoneme);
            match by_class.iter_mut().find(|(k, _)| *k == class) {
                Some((_, v)) => v.push(residual[i]),
                None => by_class.push((class, vec![residual[i]])),
            }
        }
        by_class.sort_by_key(|(k, _)| *k);
        for (class, mut v) in by_class {
            let count = v.len();
            classes.push(ClassStat { class, log_duration: median(&mut v).unwrap_or(global), count });
        }
        let mut phonemes = Vec::new();
        for &p in Phoneme::ALL {
            let count = pid.iter().filter(|&&k| Phoneme::ALL[k] == p).count();
            if count == 0 {
                continue;
            }
            let class = MannerClass::of(p);
            let prior_mu = classes.iter().find(|s| s.class == class).map_or(global, |s| s.log_duration);
            let n = count as f64;
            let log_duration = (n * mu[phoneme_index(p)] + params.prior * prior_mu) / (n + params.prior);
            phonemes.push(PhonemeStat { phoneme: p, log_duration, count });
        }
        Ok(DurationModel {
            min_duration: params.min_duration,
            global,
            phonemes,
            classes,
            effects,
            samples: obs.len(),
        })
    }

    /// The predicted duration of the phone described by `ctx`, in seconds (at least the
    /// model's minimum). `SIL` and `PIT` are not modelled: they get the global intercept.
    pub fn predict(&self, ctx: &PhoneContext) -> f64 {
        self.explain(ctx).seconds
    }

    /// Like [`DurationModel::predict`], with the intercept, its back-off level and each factor's
    /// offset.
    pub fn explain(&self, ctx: &PhoneContext) -> Explanation {
        let (intercept, backoff) = self.intercept(ctx.phoneme);
        let mut effects = [0.0; FACTORS];
        if let Some(class) = DurationClass::of(ctx.phoneme) {
            let lv = levels(ctx);
            for f in 0..FACTORS {
                effects[f] = self.effects[f][class.index() * LEVELS[f] + lv[f]];
            }
        }
        let seconds = (intercept + effects.iter().sum::<f64>()).exp().max(self.min_duration);
        Explanation { intercept, backoff, effects, seconds }
    }

    /// The predicted durations of every phone of `units`, in order (see [`contexts`]).
    pub fn predict_units(&self, units: &[Unit<'_>]) -> Vec<f64> {
        contexts(units).iter().map(|c| self.predict(c)).collect()
    }

    fn intercept(&self, p: Phoneme) -> (f64, Backoff) {
        if DurationClass::of(p).is_none() {
            return (self.global, Backoff::Global);
        }
        if let Some(s) = self.phonemes.iter().find(|s| s.phoneme == p) {
            return (s.log_duration, Backoff::Phoneme);
        }
        let class = MannerClass::of(p);
        if let Some(s) = self.classes.iter().find(|s| s.class == class) {
            return (s.log_duration, Backoff::Class(class));
        }
        (self.global, Backoff::Global)
    }

    /// Where `p`'s intercept comes from.
    pub fn backoff(&self, p: Phoneme) -> Backoff {
        self.intercept(p).1
    }

    /// The per-phoneme intercepts (phonemes with training samples).
    pub fn phonemes(&self) -> &[PhonemeStat] {
        &self.phonemes
    }

    /// The manner-class intercepts.
    pub fn classes(&self) -> &[ClassStat] {
        &self.classes
    }

    /// The global intercept (log seconds).
    pub fn global_log_duration(&self) -> f64 {
        self.global
    }

    /// The floor of every prediction, seconds.
    pub fn min_duration(&self) -> f64 {
        self.min_duration
    }

    /// Training phones the model was fitted on.
    pub fn samples(&self) -> usize {
        self.samples
    }

    /// The offset (log seconds) of factor `factor` (an index into [`FACTOR_NAMES`]) for
    /// `class` at level `level` (see the module docs for the level order), or `None` out of range.
    pub fn effect(&self, factor: usize, class: DurationClass, level: usize) -> Option<f64> {
        let l = *LEVELS.get(factor)?;
        (level < l).then(|| self.effects[factor][class.index() * l + level])
    }
}

/// The observations of one utterance, as `fit` sees them: for evaluation code that wants to
/// compare predictions with the durations of held-out utterances.
pub fn training_contexts(
    alignment: &Alignment,
    words: Option<&[WordSegment]>,
) -> Result<Vec<(PhoneContext, f64)>, LexiconError> {
    observations(0, alignment, words)
}

/// Accuracy of duration predictions against the speech phones of some utterances.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct DurationMetrics {
    /// Speech phones compared.
    pub phones: usize,
    /// Mean absolute error per phone, milliseconds.
    pub mae_ms: f64,
    /// Median absolute error per phone, milliseconds.
    pub median_ae_ms: f64,
    /// Pearson correlation of predicted and actual durations (0 when either is constant).
    pub correlation: f64,
}

/// Compares `predict` with the actual durations of the speech phones of `utterances` (the
/// contexts are built as [`DurationModel::fit`] builds them). `None` when there is no speech
/// phone.
pub fn evaluate_durations(
    utterances: &[(Alignment, Option<Vec<WordSegment>>)],
    mut predict: impl FnMut(&PhoneContext) -> f64,
) -> Result<Option<DurationMetrics>, LexiconError> {
    let mut pairs = Vec::new();
    for (u, (alignment, words)) in utterances.iter().enumerate() {
        for (ctx, actual) in observations(u, alignment, words.as_deref())? {
            pairs.push((predict(&ctx), actual));
        }
    }
    if pairs.is_empty() {
        return Ok(None);
    }
    let n = pairs.len() as f64;
    let mut abs: Vec<f64> = pairs.iter().map(|(p, a)| (p - a).abs()).collect();
    let mae = abs.iter().sum::<f64>() / n;
    let median_ae = median(&mut abs).unwrap_or(0.0);
    let (mp, ma) = (pairs.iter().map(|p| p.0).sum::<f64>() / n, pairs.iter().map(|p| p.1).sum::<f64>() / n);
    let (mut sxy, mut sxx, mut syy) = (0.0, 0.0, 0.0);
    for (p, a) in &pairs {
        sxy += (p - mp) * (a - ma);
        sxx += (p - mp) * (p - mp);
        syy += (a - ma) * (a - ma);
    }
    // A constant predictor leaves rounding noise in sxx; treat that as no variance.
    let tiny = 1e-18 * n;
    let correlation = if sxx > tiny && syy > tiny { sxy / (sxx * syy).sqrt() } else { 0.0 };
    Ok(Some(DurationMetrics {
        phones: pairs.len(),
        mae_ms: 1000.0 * mae,
        median_ae_ms: 1000.0 * median_ae,
        correlation,
    }))
}
