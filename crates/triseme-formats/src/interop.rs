//! Reading the alignments users already have: one entry point, [`read_alignment_file`], for
//! every alignment format triseme reads, with the format detected by content, the phone tier
//! chosen automatically (or by `--tier` / `--speaker`), the label set detected (or chosen with
//! `--labels`), spoken noise reported, and the timeline starting at 0.
//!
//! Every reader turns its file into [`RawTier`]s (labelled spans with their source lines);
//! [`build`] then maps the labels, fills gaps and the time before the first label with
//! silence, and reports what it did in a [`ReadAlignment`]. The formats, the tier names
//! recognised and the label tables are documented in `docs/formats.md`.

use std::fmt;
use std::path::Path;

use triseme_core::{Alignment, BOUNDARY_TOLERANCE, LabelSet, PhoneSegment, Phoneme, WordSegment};

use crate::textgrid::alignment_error_index;
use crate::{FormatError, FormatErrorKind, Tier, foreign, labfile, text};

/// Which label set maps the labels.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum LabelChoice {
    /// The first of ARPAbet, IPA, SAMPA that maps every label of the tier.
    #[default]
    Auto,
    /// This set.
    Set(LabelSet),
}

impl std::str::FromStr for LabelChoice {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        if s.trim().eq_ignore_ascii_case("auto") {
            return Ok(LabelChoice::Auto);
        }
        s.parse::<LabelSet>()
            .map(LabelChoice::Set)
            .map_err(|_| format!("unknown label set {s:?} (expected auto, arpabet, ipa or sampa)"))
    }
}

/// Which tier of a multi-tier file (TextGrid, MFA JSON/CSV) holds the phones.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub enum TierChoice {
    /// The only tier that looks like a phone tier (see [`is_phone_tier_name`]).
    #[default]
    Auto,
    /// The tier of this name (case-insensitive) if present, else this speaker's phone tier,
    /// else [`TierChoice::Auto`]: what a build config's `phone_tier` means (its default
    /// `phones` then still finds `phone`, `MAU`, ...).
    Preferred(String),
    /// Exactly this tier (`--tier`).
    Exact(String),
    /// The phone tier of this speaker, `<speaker> - phones` (`--speaker`).
    Speaker(String),
}

/// How to read an alignment file.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct ReadOptions {
    /// Which tier.
    pub tier: TierChoice,
    /// Which label set.
    pub labels: LabelChoice,
    /// Which utterance of an HTK master label file (`--utterance`).
    pub utterance: Option<String>,
}

/// The format a file was read as.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum SourceFormat {
    /// Praat TextGrid (MFA, P2FA, FAVE, WebMAUS, SPPAS, praatIO, Praat).
    TextGrid,
    /// HTK label file (`.lab`, HVite's `.rec`), one utterance, or a seconds-based `start end label` list.
    HtkLabel,
    /// HTS full-context labels (the centre phone is read).
    HtsFullContext,
    /// HTK master label file (`#!MLF!#`).
    HtkMlf,
    /// Festival / EMU / ESPS xlabel (`signal`, `nfields`, `#` header; end times in seconds).
    Xlabel,
    /// TIMIT `.phn` (sample numbers at 16 kHz).
    TimitPhn,
    /// triseme's own JSON schema.
    TrisemeJson,
    /// Gentle's JSON (`words[].phones[]`).
    GentleJson,
    /// MFA's JSON output (`tiers.<name>.entries`).
    MfaJson,
    /// MFA's CSV output (`Begin,End,Label,Type,Speaker`).
    MfaCsv,
    /// Phone timings as text-to-speech engines emit them (phoneme, start, duration), JSON.
    TtsJson,
    /// The same as CSV.
    TtsCsv,
}

impl SourceFormat {
    /// A human-readable name, as the CLI's note shows it.
    pub const fn name(self) -> &'static str {
        match self {
            SourceFormat::TextGrid => "Praat TextGrid",
            SourceFormat::HtkLabel => "HTK label file",
            SourceFormat::HtsFullContext => "HTS full-context labels",
            SourceFormat::HtkMlf => "HTK master label file",
            SourceFormat::Xlabel => "xlabel (Festival/EMU)",
            SourceFormat::TimitPhn => "TIMIT .phn",
            SourceFormat::TrisemeJson => "triseme JSON",
            SourceFormat::GentleJson => "Gentle JSON",
            SourceFormat::MfaJson => "MFA JSON",
            SourceFormat::MfaCsv => "MFA CSV",
            SourceFormat::TtsJson => "TTS phone timings (JSON)",
            SourceFormat::TtsCsv => "TTS phone timings (CSV)",
        }
    }
}

impl fmt::Display for SourceFormat {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// A span labelled as spoken noise (`spn`, `<unk>`, ...), animated as neutral speech.
#[derive(Debug, Clone, PartialEq)]
pub struct NoiseSpan {
    /// The label as written.
    pub label: String,
    /// Start in seconds.
    pub start: f64,
    /// End in seconds.
    pub end: f64,
}

/// An alignment read by [`read_alignment_file`], with what the reader decided.
#[derive(Debug, Clone, PartialEq)]
pub struct ReadAlignment {
    /// The phones, starting at 0 (time before the first label is silence).
    pub phones: Alignment,
    /// The words, when the file has them.
    pub words: Option<Vec<WordSegment>>,
    /// The format the file was read as.
    pub format: SourceFormat,
    /// The tier read, for multi-tier formats.
    pub tier: Option<String>,
    /// The utterance read, for a master label file.
    pub utterance: Option<String>,
    /// The label set that mapped the labels.
    pub labels: LabelSet,
    /// Whether the label set was detected (rather than chosen).
    pub labels_detected: bool,
    /// The spoken-noise spans, animated as neutral speech.
    pub noise: Vec<NoiseSpan>,
    /// The time before the first label, covered with silence (`None` when the file starts at 0).
    pub leading_silence: Option<f64>,
    /// Zero-length phones that were dropped (HTK's skipped `sp`, rounding in Gentle output).
    pub dropped_empty: usize,
}

impl ReadAlignment {
    /// One line saying how the file was read, for the CLI's note, e.g.
    /// `read as Praat TextGrid, tier "phones", labels ipa (detected); spoken noise at 1.20-2.80 s ("spn") animated as neutral speech`.
    pub fn note(&self) -> String {
        let mut out = format!("read as {}", self.format);
        if let Some(t) = &self.tier {
            out.push_str(&format!(", tier {t:?}"));
        }
        if let Some(u) = &self.utterance {
            out.push_str(&format!(", utterance {u:?}"));
        }
        out.push_str(&format!(", labels {}", self.labels));
        if self.labels_detected {
            out.push_str(" (detected)");
        }
        if let Some(t) = self.leading_silence {
            out.push_str(&format!("; the {t:.3} s before the first label are silence"));
        }
        if !self.noise.is_empty() {
            let spans: Vec<String> =
                self.noise.iter().map(|n| format!("{:.2}-{:.2} s ({:?})", n.start, n.end, n.label)).collect();
            out.push_str(&format!("; spoken noise at {} animated as neutral speech", spans.join(", ")));
        }
        if self.dropped_empty > 0 {
            out.push_str(&format!("; {} zero-length phones skipped", self.dropped_empty));
        }
        out
    }
}

/// One labelled span as a file writes it.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct RawLabel {
    pub start: f64,
    pub end: f64,
    pub label: String,
    /// 1-based source line, when the format has lines.
    pub line: Option<usize>,
}

/// The labelled spans of one tier, before mapping.
#[derive(Debug, Clone, PartialEq, Default)]
pub(crate) struct RawTier {
    pub name: Option<String>,
    pub labels: Vec<RawLabel>,
    pub words: Option<Vec<WordSegment>>,
    pub utterance: Option<String>,
    /// How a message names one span: `"interval"` (TextGrid), `"line"`, `"phone"`.
    pub unit: &'static str,
}

/// Reads an alignment file of any supported format; see the module docs.
pub fn read_alignment_file(path: &Path, options: &ReadOptions) -> Result<ReadAlignment, FormatError> {
    let bytes = std::fs::read(path).map_err(|e| FormatError::io(path, e))?;
    let ext = path.extension().and_then(|e| e.to_str()).unwrap_or("").to_ascii_lowercase();
    parse_alignment(&bytes, &path.display().to_string(), &ext, options)
}

/// Parses alignment bytes; `origin` names them in errors, `extension` (lower case, without the
/// dot) breaks ties the content leaves open (`.phn` is TIMIT, not HTK).
pub fn parse_alignment(
    bytes: &[u8],
    origin: &str,
    extension: &str,
    options: &ReadOptions,
) -> Result<ReadAlignment, FormatError> {
    let format = detect(bytes, origin, extension)?;
    match format {
        SourceFormat::TextGrid => {
            let grid = crate::parse_textgrid(bytes, origin)?;
            let raw = textgrid_tier(&grid, &options.tier, origin)?;
            build(raw, origin, format, options.labels)
        }
        SourceFormat::TimitPhn => {
            let a = crate::parse_timit_phn(bytes, origin)?;
            Ok(from_alignment(a, None, format))
        }
        SourceFormat::TrisemeJson => {
            let t = crate::parse_json_alignment(bytes, origin)?;
            Ok(from_alignment(t.phones, t.words, format))
        }
        SourceFormat::HtkLabel | SourceFormat::HtsFullContext => {
            let text = text::decode(bytes, origin)?;
            let raw = labfile::parse_htk(&text, origin)?;
            build(raw, origin, format, options.labels)
        }
        SourceFormat::HtkMlf => {
            let text = text::decode(bytes, origin)?;
            let raw = labfile::parse_mlf(&text, origin, options.utterance.as_deref())?;
            build(raw, origin, format, options.labels)
        }
        SourceFormat::Xlabel => {
            let text = text::decode(bytes, origin)?;
            let raw = labfile::parse_xlabel(&text, origin)?;
            build(raw, origin, format, options.labels)
        }
        SourceFormat::GentleJson | SourceFormat::MfaJson | SourceFormat::TtsJson => {
            let value = json_value(bytes, origin)?;
            let raw = match format {
                SourceFormat::GentleJson => foreign::gentle(&value, origin)?,
                SourceFormat::MfaJson => {
                    let tiers = foreign::mfa_json_tiers(&value, origin)?;
                    choose_named(tiers, &options.tier, origin)?
                }
                _ => foreign::tts_json(&value, origin)?,
            };
            build(raw, origin, format, options.labels)
        }
        SourceFormat::MfaCsv | SourceFormat::TtsCsv => {
            let text = text::decode(bytes, origin)?;
            let raw = if format == SourceFormat::MfaCsv {
                choose_named(foreign::mfa_csv_tiers(&text, origin)?, &options.tier, origin)?
            } else {
                foreign::tts_csv(&text, origin)?
            };
            build(raw, origin, format, options.labels)
        }
    }
}

fn json_value(bytes: &[u8], origin: &str) -> Result<serde_json::Value, FormatError> {
    let text = text::decode(bytes, origin)?;
    serde_json::from_str(&text).map_err(|e| {
        let message = e.to_string();
        let suffix = format!(" at line {} column {}", e.line(), e.column());
        let message = message.strip_suffix(&suffix).unwrap_or(&message).to_owned();
        FormatError::new(origin, Some(e.line()), FormatErrorKind::Json { column: e.column(), message })
    })
}

/// An alignment a typed reader already validated (TIMIT, triseme JSON), padded to start at 0.
fn from_alignment(a: Alignment, words: Option<Vec<WordSegment>>, format: SourceFormat) -> ReadAlignment {
    let (phones, leading_silence) = pad_to_zero(a);
    ReadAlignment {
        phones,
        words,
        format,
        tier: None,
        utterance: None,
        labels: LabelSet::Arpabet,
        labels_detected: false,
        noise: Vec::new(),
        leading_silence,
        dropped_empty: 0,
    }
}

/// Prepends a silence from 0 to the first segment, when it starts later.
fn pad_to_zero(a: Alignment) -> (Alignment, Option<f64>) {
    let start = a.start();
    if start <= BOUNDARY_TOLERANCE {
        return (a, None);
    }
    let mut segments = Vec::with_capacity(a.len() + 1);
    segments.push(PhoneSegment { phoneme: Phoneme::SIL, start: 0.0, end: start });
    segments.extend(a.into_segments());
    let padded = Alignment::new(segments).expect("a silence before a valid alignment keeps it valid");
    (padded, Some(start))
}

/// What the content says the format is; the extension only separates TIMIT from HTK and lets a
/// broken `.TextGrid` or `.json` be reported by its own parser.
pub fn detect(bytes: &[u8], origin: &str, extension: &str) -> Result<SourceFormat, FormatError> {
    if bytes.starts_with(b"ooBinaryFile") {
        return Ok(SourceFormat::TextGrid);
    }
    let text = text::decode(bytes, origin)?;
    let head: String = text.chars().take(400).collect();
    let trimmed = head.trim_start();
    if head.contains("ooTextFile") || trimmed.starts_with("File type") {
        return Ok(SourceFormat::TextGrid);
    }
    if trimmed.starts_with("#!MLF!#") {
        return Ok(SourceFormat::HtkMlf);
    }
    if trimmed.starts_with('{') || trimmed.starts_with('[') {
        let Ok(value) = json_value(bytes, origin) else {
            // Not valid JSON: triseme's own reader locates the syntax error.
            return Ok(SourceFormat::TrisemeJson);
        };
        return foreign::json_kind(&value).ok_or_else(|| {
            unknown(
                origin,
                "a JSON file that is none of the schemas read: triseme's (\"format\": \"triseme-alignment\"), \
                 Gentle's (\"words\" with \"phones\"), MFA's (\"tiers\" with \"entries\") or TTS phone timings \
                 (objects with \"phoneme\", \"start\" and \"duration\"); see docs/formats.md",
            )
        });
    }
    if labfile::looks_like_xlabel(&text) {
        return Ok(SourceFormat::Xlabel);
    }
    let first = text::lines(&text).map(|(_, l)| l.trim()).find(|l| !l.is_empty()).unwrap_or("");
    if let Some(kind) = foreign::csv_kind(first) {
        return Ok(kind);
    }
    let fields: Vec<&str> = first.split_whitespace().collect();
    if fields.len() >= 3 && fields[0].parse::<f64>().is_ok() && fields[1].parse::<f64>().is_ok() {
        if extension == "phn" {
            return Ok(SourceFormat::TimitPhn);
        }
        let hts = text::lines(&text).take(50).any(|(_, l)| {
            l.split_whitespace().nth(2).is_some_and(|label| label.contains('^') && label.contains('+'))
        });
        return Ok(if hts { SourceFormat::HtsFullContext } else { SourceFormat::HtkLabel });
    }
    match extension {
        "textgrid" => Ok(SourceFormat::TextGrid),
        "json" => Ok(SourceFormat::TrisemeJson),
        "phn" => Ok(SourceFormat::TimitPhn),
        _ => Err(unknown(
            origin,
            &format!(
                "cannot tell the alignment format from the content (first line {:?}): it is not a Praat TextGrid, \
                 an HTK/HTS label file (\"start end label\"), an HTK master label file (#!MLF!#), an xlabel file \
                 (header ending in \"#\"), a TIMIT .phn, JSON (triseme, Gentle, MFA, TTS timings) or CSV \
                 (MFA, TTS timings); see docs/formats.md",
                first.chars().take(60).collect::<String>()
            ),
        )),
    }
}

fn unknown(origin: &str, detail: &str) -> FormatError {
    FormatError::new(origin, None, FormatErrorKind::UnknownFormat { detail: detail.to_owned() })
}

/// Tier names recognised as phone tiers, compared ignoring case: `phones`, `phone`,
/// `phonemes`, `phoneme`, `phons`, `phon`, `segments`, `segment`, `MAU` ((Web)MAUS),
/// `PhonAlign` (SPPAS), `phn`, and `<speaker> - phones` / `<speaker> - phone` (multi-speaker
/// MFA, FAVE-align).
pub fn is_phone_tier_name(name: &str) -> bool {
    let lower = name.trim().to_lowercase();
    const NAMES: &[&str] = &[
        "phones",
        "phone",
        "phonemes",
        "phoneme",
        "phons",
        "phon",
        "segments",
        "segment",
        "mau",
        "phonalign",
        "phn",
    ];
    NAMES.contains(&lower.as_str()) || speaker_of(&lower).is_some()
}

/// The speaker of a `<speaker> - phones` tier name (as written).
pub fn speaker_of(name: &str) -> Option<&str> {
    let (speaker, kind) = name.rsplit_once(" - ")?;
    let kind = kind.trim().to_lowercase();
    matches!(kind.as_str(), "phones" | "phone" | "phonemes" | "phoneme").then_some(speaker.trim())
}

/// The index of the phone tier among `names` (interval tiers only: `usable[i]`).
fn choose_tier(names: &[&str], usable: &[bool], choice: &TierChoice) -> Result<usize, FormatErrorKind> {
    let available = || names.iter().map(|n| (*n).to_owned()).collect::<Vec<_>>();
    // A name given twice (ignoring case) is refused, not resolved to the first.
    let exact = |want: &str| -> Result<Option<usize>, FormatErrorKind> {
        let same: Vec<usize> =
            (0..names.len()).filter(|&i| names[i].trim().eq_ignore_ascii_case(want.trim())).collect();
        match same.as_slice() {
            [] => Ok(None),
            [one] => Ok(Some(*one)),
            many => Err(FormatErrorKind::DuplicateTier {
                name: want.to_owned(),
                positions: many.iter().map(|i| i + 1).collect(),
            }),
        }
    };
    let speaker = |want: &str| -> Vec<usize> {
        (0..names.len())
            .filter(|&i| {
                usable[i] && speaker_of(names[i]).is_some_and(|s| s.eq_ignore_ascii_case(want.trim()))
            })
            .collect()
    };
    let auto = || -> Result<usize, FormatErrorKind> {
        let candidates: Vec<usize> =
            (0..names.len()).filter(|&i| usable[i] && is_phone_tier_name(names[i])).collect();
        match candidates.as_slice() {
            [one] => Ok(*one),
            [] => Err(FormatErrorKind::NoPhoneTier {
                what: "no phone tier found".to_owned(),
                available: available(),
            }),
            many => {
                let speakers: Vec<&str> = many.iter().filter_map(|&i| speaker_of(names[i])).collect();
                let fix = match speakers.first() {
                    Some(s) if speakers.len() == many.len() => format!(
                        "--speaker NAME (e.g. --speaker {s:?}) or --tier NAME (in a build config: phone_tier = {s:?})"
                    ),
                    _ => format!(
                        "--tier NAME (e.g. --tier {:?}; in a build config: phone_tier = {:?})",
                        names[many[0]], names[many[0]]
                    ),
                };
                Err(FormatErrorKind::AmbiguousTier {
                    candidates: many.iter().map(|&i| names[i].to_owned()).collect(),
                    fix,
                })
            }
        }
    };
    match choice {
        TierChoice::Auto => auto(),
        TierChoice::Exact(want) => exact(want)?.ok_or_else(|| FormatErrorKind::NoPhoneTier {
            what: format!("no tier named {want:?}"),
            available: available(),
        }),
        TierChoice::Speaker(want) => match speaker(want).as_slice() {
            [one] => Ok(*one),
            [] => Err(FormatErrorKind::NoPhoneTier {
                what: format!("no phone tier of speaker {want:?} (a tier named \"{want} - phones\")"),
                available: available(),
            }),
            many => Err(FormatErrorKind::AmbiguousTier {
                candidates: many.iter().map(|&i| names[i].to_owned()).collect(),
                fix: "--tier NAME".to_owned(),
            }),
        },
        TierChoice::Preferred(want) => {
            if let Some(i) = exact(want)? {
                return Ok(i);
            }
            if let [one] = speaker(want).as_slice() {
                return Ok(*one);
            }
            auto()
        }
    }
}

/// The word tier that goes with phone tier `phones`: the same speaker's `- words`/`- word`,
/// else `words`, `word` or `ORT`.
fn word_tier_index(names: &[&str], phones: &str) -> Option<usize> {
    if let Some(s) = speaker_of(phones) {
        return names.iter().position(|n| {
            n.rsplit_once(" - ").is_some_and(|(sp, kind)| {
                sp.trim().eq_ignore_ascii_case(s)
                    && matches!(kind.trim().to_lowercase().as_str(), "words" | "word")
            })
        });
    }
    ["words", "word", "ort"].iter().find_map(|w| names.iter().position(|n| n.trim().eq_ignore_ascii_case(w)))
}

fn textgrid_tier(grid: &crate::TextGrid, choice: &TierChoice, origin: &str) -> Result<RawTier, FormatError> {
    let names: Vec<&str> = grid.tiers.iter().map(|t| t.name()).collect();
    let usable: Vec<bool> = grid.tiers.iter().map(|t| matches!(t, Tier::Interval(_))).collect();
    let i = choose_tier(&names, &usable, choice).map_err(|k| FormatError::new(origin, None, k))?;
    let tier = match &grid.tiers[i] {
        Tier::Interval(t) => t,
        Tier::Point(t) => {
            return Err(FormatError::new(
                origin,
                None,
                FormatErrorKind::WrongTierClass {
                    name: t.name.clone(),
                    expected: "IntervalTier",
                    found: "TextTier",
                },
            ));
        }
    };
    let words = word_tier_index(&names, &tier.name).and_then(|w| match &grid.tiers[w] {
        Tier::Interval(t) => Some(
            t.intervals
                .iter()
                .map(|iv| WordSegment { word: iv.text.clone(), start: iv.xmin, end: iv.xmax })
                .collect(),
        ),
        Tier::Point(_) => None,
    });
    Ok(RawTier {
        name: Some(tier.name.clone()),
        labels: tier
            .intervals
            .iter()
            .map(|iv| RawLabel { start: iv.xmin, end: iv.xmax, label: iv.text.clone(), line: iv.line })
            .collect(),
        words,
        utterance: None,
        unit: "interval",
    })
}

/// Picks a tier of a format whose tiers are named spans (MFA JSON and CSV).
fn choose_named(tiers: Vec<RawTier>, choice: &TierChoice, origin: &str) -> Result<RawTier, FormatError> {
    let names: Vec<String> = tiers.iter().map(|t| t.name.clone().unwrap_or_default()).collect();
    let refs: Vec<&str> = names.iter().map(String::as_str).collect();
    let usable = vec![true; refs.len()];
    let i = choose_tier(&refs, &usable, choice).map_err(|k| FormatError::new(origin, None, k))?;
    let words = word_tier_index(&refs, refs[i]).map(|w| {
        tiers[w]
            .labels
            .iter()
            .map(|l| WordSegment { word: l.label.clone(), start: l.start, end: l.end })
            .collect::<Vec<_>>()
    });
    let mut tier = tiers.into_iter().nth(i).expect("index from the list");
    tier.words = words;
    Ok(tier)
}

/// The longest overlap between neighbouring spans that is taken as rounding (Gentle writes
/// durations to 10 ms) and resolved by moving the boundary; a larger one is an error.
pub const ROUNDING_OVERLAP: f64 = 0.02;

/// The label set of `raw`'s labels: the forced one, or the first that maps every label
/// (`detected`); when none does, the one that maps the most, with the message for the labels
/// it cannot map (`partial`).
fn choose_label_set(raw: &RawTier, labels: LabelChoice) -> (LabelSet, bool, Option<String>) {
    let mapped = |s: LabelSet| raw.labels.iter().filter(|l| s.parse(&l.label).is_ok()).count();
    // In auto mode, when no set maps every label: how far each got, for the message.
    let mut partial: Option<String> = None;
    let (set, detected) = match labels {
        LabelChoice::Set(s) => (s, false),
        LabelChoice::Auto => {
            let accepting = triseme_core::sets_accepting(raw.labels.iter().map(|l| l.label.as_str()));
            match accepting.first() {
                Some(&s) => (s, true),
                None => {
                    // The set that maps the most labels names the failure.
                    let best = LabelSet::ALL
                        .into_iter()
                        .max_by_key(|&s| (mapped(s), std::cmp::Reverse(s)))
                        .expect("three sets");
                    let counts: Vec<String> =
                        LabelSet::ALL.into_iter().map(|s| format!("{s} {}", mapped(s))).collect();
                    partial = Some(format!(
                        "no label set maps every label of {} ({} labels; mapped by {}): relabel the file (the \
                         labels read are listed in docs/formats.md), or force a set with --labels arpabet|ipa|sampa",
                        raw.name
                            .as_ref()
                            .map(|n| format!("tier {n:?}"))
                            .unwrap_or_else(|| "the file".to_owned()),
                        raw.labels.len(),
                        counts.join(", ")
                    ));
                    (best, true)
                }
            }
        }
    };
    (set, detected, partial)
}

/// Maps the labels of `raw`, fills gaps and the time before the first label with silence.
pub(crate) fn build(
    raw: RawTier,
    origin: &str,
    format: SourceFormat,
    labels: LabelChoice,
) -> Result<ReadAlignment, FormatError> {
    let where_ = |i: usize| -> String {
        let l = &raw.labels[i];
        let tier = raw.name.as_ref().map(|n| format!("tier {n:?} ")).unwrap_or_default();
        format!("{tier}{} {} ({:.3}-{:.3} s)", raw.unit, i + 1, l.start, l.end)
    };
    let err_at = |i: usize, kind: FormatErrorKind| FormatError::new(origin, raw.labels[i].line, kind);
    if raw.labels.is_empty() {
        let what = raw.name.as_ref().map(|n| format!("tier {n:?}")).unwrap_or_else(|| "the file".to_owned());
        return Err(FormatError::new(
            origin,
            None,
            FormatErrorKind::UnknownFormat { detail: format!("{what} has no timed phone labels") },
        ));
    }
    let (set, detected, partial) = choose_label_set(&raw, labels);
    let mut segments: Vec<PhoneSegment> = Vec::with_capacity(raw.labels.len());
    let mut index_of: Vec<usize> = Vec::with_capacity(raw.labels.len());
    let mut noise: Vec<NoiseSpan> = Vec::new();
    let mut dropped_empty = 0;
    for (i, l) in raw.labels.iter().enumerate() {
        for v in [l.start, l.end] {
            if !v.is_finite() {
                return Err(err_at(i, FormatErrorKind::NonFinite { what: where_(i), value: v }));
            }
            if v < 0.0 {
                return Err(err_at(i, FormatErrorKind::Negative { what: where_(i), value: v }));
            }
        }
        let phoneme = set.parse(&l.label).map_err(|_| {
            let others: Vec<&str> =
                LabelSet::ALL.into_iter().filter(|s| *s != set && s.parse(&l.label).is_ok()).map(|s| s.name()).collect();
            let fix = if let Some(p) = &partial {
                p.clone()
            } else if let Some(other) = others.first() {
                format!("it is a label of the {other} set: read the file with --labels {other}")
            } else {
                "no supported label set maps it: relabel it (docs/formats.md lists the labels read) or choose another \
                 label set with --labels arpabet|ipa|sampa"
                    .to_owned()
            };
            err_at(
                i,
                FormatErrorKind::UnmappableLabel(Box::new(crate::error::UnmappableLabel {
                    context: where_(i),
                    label: l.label.clone(),
                    set: if detected { format!("{set} (detected)") } else { set.name().to_owned() },
                    closest: set.closest(&l.label, 4).into_iter().map(str::to_owned).collect(),
                    fix,
                })),
            )
        })?;
        if l.end - l.start <= BOUNDARY_TOLERANCE {
            if l.end < l.start - BOUNDARY_TOLERANCE {
                return Err(err_at(
                    i,
                    FormatErrorKind::EmptySpan { what: where_(i), start: l.start, end: l.end },
                ));
            }
            if !phoneme.is_silence() {
                dropped_empty += 1;
            }
            continue;
        }
        let mut start = l.start;
        if let Some(prev) = segments.last_mut() {
            let overlap = prev.end - start;
            if overlap > BOUNDARY_TOLERANCE {
                if overlap <= ROUNDING_OVERLAP && start - prev.start > BOUNDARY_TOLERANCE {
                    prev.end = start;
                } else if overlap <= ROUNDING_OVERLAP && l.end - prev.end > BOUNDARY_TOLERANCE {
                    start = prev.end;
                } else {
                    return Err(err_at(
                        i,
                        FormatErrorKind::Unsorted { what: where_(i), start, previous_end: prev.end },
                    ));
                }
            }
        }
        if phoneme == Phoneme::PIT && triseme_core::is_spoken_noise(&l.label) {
            match noise.last_mut() {
                Some(n) if (n.end - start).abs() <= BOUNDARY_TOLERANCE => n.end = l.end,
                _ => noise.push(NoiseSpan { label: l.label.trim().to_owned(), start, end: l.end }),
            }
        }
        segments.push(PhoneSegment { phoneme, start, end: l.end });
        index_of.push(i);
    }
    if segments.is_empty() {
        return Err(FormatError::new(
            origin,
            None,
            FormatErrorKind::UnknownFormat { detail: "every phone label has zero length".to_owned() },
        ));
    }
    let alignment = Alignment::with_gaps_as_silence(segments).map_err(|error| {
        let i = alignment_error_index(&error).and_then(|k| index_of.get(k).copied());
        let context = i.map(where_).unwrap_or_else(|| "alignment".to_owned());
        FormatError::new(
            origin,
            i.and_then(|i| raw.labels[i].line),
            FormatErrorKind::Alignment { context, error },
        )
    })?;
    let (phones, leading_silence) = pad_to_zero(alignment);
    Ok(ReadAlignment {
        phones,
        words: raw.words,
        format,
        tier: raw.name,
        utterance: raw.utterance,
        labels: set,
        labels_detected: detected,
        noise,
        leading_silence,
        dropped_empty,
    })
}
