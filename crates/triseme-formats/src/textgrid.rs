//! Praat TextGrid files: the long ("ooTextFile" with `item [1]:`) and the short text format,
//! interval and point tiers, conversion to and from [`Alignment`] and word segments.
//!
//! One tokenizer reads both text formats, the way Praat does: a TextGrid is a stream of
//! numbers, `"strings"` (with `""` for a quote, possibly spanning lines) and `<flags>`; the
//! long format merely adds labels (`xmin =`, `intervals [3]:`). Labels are checked where they
//! are present, so a long-format file with a missing or mangled line fails at that line
//! (`expected "xmax = <number>", found "text = \"a\""`), and `intervals [k]:` / `item [k]:`
//! markers are used to report count mismatches as such. `!` starts a comment to the end of the
//! line outside strings, as in Praat.

use std::borrow::Cow;
use std::io::Write;
use std::path::Path;

use triseme_core::{Alignment, AlignmentError, BOUNDARY_TOLERANCE, PhoneSegment, Phoneme, WordSegment};

use crate::error::MEMORY_ORIGIN;
use crate::{FormatError, FormatErrorKind, TimedTranscript, atomic, text};

/// A Praat TextGrid: a time range and its tiers.
///
/// Equality ignores where the grid was read from (its origin and the source lines of its
/// items), so a grid read back from a written file equals the original.
#[derive(Debug, Clone)]
pub struct TextGrid {
    /// Start time in seconds.
    pub xmin: f64,
    /// End time in seconds.
    pub xmax: f64,
    /// The tiers in file order.
    pub tiers: Vec<Tier>,
    origin: String,
}

impl PartialEq for TextGrid {
    fn eq(&self, other: &Self) -> bool {
        self.xmin == other.xmin && self.xmax == other.xmax && self.tiers == other.tiers
    }
}

/// One tier: intervals (`IntervalTier`) or points (`TextTier`).
#[derive(Debug, Clone, PartialEq)]
pub enum Tier {
    /// An `IntervalTier`.
    Interval(IntervalTier),
    /// A `TextTier` (point tier).
    Point(PointTier),
}

/// An `IntervalTier`: labelled, sorted, non-overlapping intervals.
#[derive(Debug, Clone, PartialEq)]
pub struct IntervalTier {
    /// Tier name.
    pub name: String,
    /// Start time in seconds.
    pub xmin: f64,
    /// End time in seconds.
    pub xmax: f64,
    /// The intervals in time order.
    pub intervals: Vec<Interval>,
}

/// A `TextTier`: labelled time points in order.
#[derive(Debug, Clone, PartialEq)]
pub struct PointTier {
    /// Tier name.
    pub name: String,
    /// Start time in seconds.
    pub xmin: f64,
    /// End time in seconds.
    pub xmax: f64,
    /// The points in time order.
    pub points: Vec<Point>,
}

/// One labelled interval `[xmin, xmax)`.
#[derive(Debug, Clone)]
pub struct Interval {
    /// Start time in seconds.
    pub xmin: f64,
    /// End time in seconds.
    pub xmax: f64,
    /// The label (may be empty).
    pub text: String,
    /// The 1-based source line of its `text` value, when read from a file (ignored by `==`).
    pub line: Option<usize>,
}

impl PartialEq for Interval {
    fn eq(&self, other: &Self) -> bool {
        self.xmin == other.xmin && self.xmax == other.xmax && self.text == other.text
    }
}

/// One labelled time point.
#[derive(Debug, Clone)]
pub struct Point {
    /// Time in seconds.
    pub time: f64,
    /// The label (may be empty).
    pub mark: String,
    /// The 1-based source line of its `mark` value, when read from a file (ignored by `==`).
    pub line: Option<usize>,
}

impl PartialEq for Point {
    fn eq(&self, other: &Self) -> bool {
        self.time == other.time && self.mark == other.mark
    }
}

impl Interval {
    /// An interval built in memory (no source line).
    pub fn new(xmin: f64, xmax: f64, text: impl Into<String>) -> Interval {
        Interval { xmin, xmax, text: text.into(), line: None }
    }
}

impl Point {
    /// A point built in memory (no source line).
    pub fn new(time: f64, mark: impl Into<String>) -> Point {
        Point { time, mark: mark.into(), line: None }
    }
}

impl Tier {
    /// The tier's name.
    pub fn name(&self) -> &str {
        match self {
            Tier::Interval(t) => &t.name,
            Tier::Point(t) => &t.name,
        }
    }

    /// The tier's range `(xmin, xmax)`.
    pub fn range(&self) -> (f64, f64) {
        match self {
            Tier::Interval(t) => (t.xmin, t.xmax),
            Tier::Point(t) => (t.xmin, t.xmax),
        }
    }

    /// Praat's class name: `IntervalTier` or `TextTier`.
    pub fn class(&self) -> &'static str {
        match self {
            Tier::Interval(_) => "IntervalTier",
            Tier::Point(_) => "TextTier",
        }
    }
}

/// Which of Praat's two text layouts a writer produces.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum TextGridFormat {
    /// Praat's default "text file": labelled lines (`xmin = 0`, `intervals [1]:`).
    #[default]
    Long,
    /// Praat's "short text file": one bare value per line.
    Short,
}

/// Reads a TextGrid file (long or short text format; UTF-8 with or without BOM, or UTF-16 with
/// BOM).
pub fn read_textgrid(path: &Path) -> Result<TextGrid, FormatError> {
    let bytes = crate::limits::read_capped(path, crate::limits::MAX_TEXT_BYTES, "text")?;
    parse_textgrid(&bytes, &path.display().to_string())
}

/// Parses TextGrid bytes; `origin` names them in errors.
pub fn parse_textgrid(bytes: &[u8], origin: &str) -> Result<TextGrid, FormatError> {
    if bytes.starts_with(b"ooBinaryFile") {
        return Err(FormatError::new(
            origin,
            Some(1),
            FormatErrorKind::Unsupported {
                detail: "binary TextGrid (ooBinaryFile); save it from Praat as a text file".to_owned(),
            },
        ));
    }
    let text = text::decode(bytes, origin)?;
    Parser { lex: Lexer::new(&text), origin }.textgrid()
}

/// Reads the `phones` tier (and the `words` tier, when present) of a TextGrid file.
pub fn read_textgrid_transcript(path: &Path) -> Result<TimedTranscript, FormatError> {
    read_textgrid(path)?.transcript()
}

/// Writes `grid` to `path` atomically (UTF-8, no BOM) in the given layout. The grid is
/// validated first (see [`TextGrid::validate`]).
pub fn write_textgrid(path: &Path, grid: &TextGrid, format: TextGridFormat) -> Result<(), FormatError> {
    let origin = path.display().to_string();
    grid.validate().map_err(|e| e.with_origin(&origin))?;
    let out = grid.to_text(format);
    atomic::write_with(path, |w| w.write_all(out.as_bytes())).map_err(|e| FormatError::io(path, e))
}

/// Writes a TextGrid with a `words` tier (when `words` is given) and a `phones` tier, as the
/// forced aligner does; see [`TextGrid::from_alignment`].
pub fn write_alignment_textgrid(
    path: &Path,
    alignment: &Alignment,
    words: Option<&[WordSegment]>,
    format: TextGridFormat,
) -> Result<(), FormatError> {
    let grid =
        TextGrid::from_alignment(alignment, words).map_err(|e| e.with_origin(path.display().to_string()))?;
    write_textgrid(path, &grid, format)
}

/// The label written for a phoneme: `sil` for silence (as aligners write it), else the symbol.
pub(crate) fn phone_label(p: Phoneme) -> &'static str {
    if p.is_silence() { "sil" } else { p.symbol() }
}

/// The index an [`AlignmentError`] refers to, if any.
pub(crate) fn alignment_error_index(e: &AlignmentError) -> Option<usize> {
    match e {
        AlignmentError::NonFinite { index, .. }
        | AlignmentError::Negative { index, .. }
        | AlignmentError::NotIncreasing { index, .. }
        | AlignmentError::Overlap { index, .. }
        | AlignmentError::Gap { index, .. } => Some(*index),
        _ => None,
    }
}

impl TextGrid {
    /// A grid built in memory.
    pub fn new(xmin: f64, xmax: f64, tiers: Vec<Tier>) -> TextGrid {
        TextGrid { xmin, xmax, tiers, origin: MEMORY_ORIGIN.to_owned() }
    }

    /// Where the grid was read from (`<memory>` for a grid built in memory).
    pub fn origin(&self) -> &str {
        &self.origin
    }

    fn error(&self, line: Option<usize>, kind: FormatErrorKind) -> FormatError {
        FormatError::new(&self.origin, line, kind)
    }

    /// The first tier whose name equals `name` ignoring ASCII case.
    pub fn tier(&self, name: &str) -> Option<&Tier> {
        self.tiers.iter().find(|t| t.name().eq_ignore_ascii_case(name))
    }

    /// Like [`TextGrid::tier`], but a missing tier is an error listing the tiers present.
    pub fn find_tier(&self, name: &str) -> Result<&Tier, FormatError> {
        let same: Vec<usize> =
            (0..self.tiers.len()).filter(|&i| self.tiers[i].name().eq_ignore_ascii_case(name)).collect();
        if same.len() > 1 {
            return Err(self.error(
                None,
                FormatErrorKind::DuplicateTier {
                    name: name.to_owned(),
                    positions: same.iter().map(|i| i + 1).collect(),
                },
            ));
        }
        self.tier(name).ok_or_else(|| {
            self.error(
                None,
                FormatErrorKind::MissingTier {
                    name: name.to_owned(),
                    available: self.tiers.iter().map(|t| t.name().to_owned()).collect(),
                },
            )
        })
    }

    /// The interval tier named `name` (ignoring case); a point tier of that name is an error.
    pub fn interval_tier(&self, name: &str) -> Result<&IntervalTier, FormatError> {
        match self.find_tier(name)? {
            Tier::Interval(t) => Ok(t),
            Tier::Point(t) => Err(self.error(
                None,
                FormatErrorKind::WrongTierClass {
                    name: t.name.clone(),
                    expected: "IntervalTier",
                    found: "TextTier",
                },
            )),
        }
    }

    /// The `phones` tier as an alignment; see [`TextGrid::alignment_from_tier`].
    pub fn phones(&self) -> Result<Alignment, FormatError> {
        self.alignment_from_tier("phones")
    }

    /// The interval tier `name` as an alignment. Labels go through [`Phoneme::parse_label`]
    /// (the empty label and `sil`, `sp`, ... are silence); a gap between intervals becomes
    /// `SIL`. Errors name the tier, the 1-based interval number and its line.
    pub fn alignment_from_tier(&self, name: &str) -> Result<Alignment, FormatError> {
        let tier = self.interval_tier(name)?;
        let mut segments = Vec::with_capacity(tier.intervals.len());
        for (i, iv) in tier.intervals.iter().enumerate() {
            let phoneme = Phoneme::parse_label(&iv.text).map_err(|error| {
                self.error(
                    iv.line,
                    FormatErrorKind::Phoneme {
                        context: format!("tier {:?} interval {}", tier.name, i + 1),
                        error,
                    },
                )
            })?;
            segments.push(PhoneSegment { phoneme, start: iv.xmin, end: iv.xmax });
        }
        Alignment::with_gaps_as_silence(segments).map_err(|error| {
            let index = alignment_error_index(&error);
            let context = match index {
                Some(i) => format!("tier {:?} interval {}", tier.name, i + 1),
                None => format!("tier {:?}", tier.name),
            };
            let line = index.and_then(|i| tier.intervals.get(i)).and_then(|iv| iv.line);
            self.error(line, FormatErrorKind::Alignment { context, error })
        })
    }

    /// The `words` tier as word segments, one per interval, including the empty (pause) ones.
    pub fn words(&self) -> Result<Vec<WordSegment>, FormatError> {
        let tier = self.interval_tier("words")?;
        Ok(tier
            .intervals
            .iter()
            .map(|iv| WordSegment { word: iv.text.clone(), start: iv.xmin, end: iv.xmax })
            .collect())
    }

    /// The `phones` alignment, and the `words` when the grid has such a tier.
    pub fn transcript(&self) -> Result<TimedTranscript, FormatError> {
        let phones = self.phones()?;
        let words = if self.tier("words").is_some() { Some(self.words()?) } else { None };
        Ok(TimedTranscript { phones, words })
    }

    /// A grid with a `words` tier (when `words` is given) followed by a `phones` tier, as the
    /// GRID data and the forced aligner write them. Both tiers span the union of the
    /// alignment's and the words' ranges; uncovered time is padded (`sil` in `phones`, the
    /// empty label in `words`), so the tiers tile their range as Praat requires. Silence is
    /// written `sil`. The words must be finite, non-empty spans in order without overlaps.
    pub fn from_alignment(
        alignment: &Alignment,
        words: Option<&[WordSegment]>,
    ) -> Result<TextGrid, FormatError> {
        let err = |kind| FormatError::new(MEMORY_ORIGIN, None, kind);
        let mut xmin = alignment.start();
        let mut xmax = alignment.end();
        if let Some(words) = words {
            let mut previous_end = f64::NEG_INFINITY;
            for (i, w) in words.iter().enumerate() {
                let what = format!("word {} ({:?})", i + 1, w.word);
                for (name, value) in [("start", w.start), ("end", w.end)] {
                    if !value.is_finite() {
                        return Err(err(FormatErrorKind::NonFinite {
                            what: format!("{what} {name}"),
                            value,
                        }));
                    }
                }
                if w.end - w.start <= 0.0 {
                    return Err(err(FormatErrorKind::EmptySpan { what, start: w.start, end: w.end }));
                }
                if w.start < previous_end - BOUNDARY_TOLERANCE {
                    return Err(err(FormatErrorKind::Unsorted { what, start: w.start, previous_end }));
                }
                previous_end = w.end;
            }
            if let (Some(first), Some(last)) = (words.first(), words.last()) {
                xmin = xmin.min(first.start);
                xmax = xmax.max(last.end);
            }
        }
        let phones = alignment.segments().iter().map(|s| (s.start, s.end, phone_label(s.phoneme)));
        let mut tiers = Vec::with_capacity(2);
        if let Some(words) = words {
            let spans = words.iter().map(|w| (w.start, w.end, w.word.as_str()));
            tiers.push(Tier::Interval(tile("words", xmin, xmax, spans, "")));
        }
        tiers.push(Tier::Interval(tile("phones", xmin, xmax, phones, "sil")));
        Ok(TextGrid::new(xmin, xmax, tiers))
    }

    /// Checks what the reader checks: finite times, positive ranges, intervals sorted,
    /// non-overlapping and inside their tier, points in order and inside their tier.
    pub fn validate(&self) -> Result<(), FormatError> {
        let c = Checker { origin: &self.origin };
        c.range(None, "TextGrid", self.xmin, self.xmax)?;
        for tier in &self.tiers {
            let (tmin, tmax) = tier.range();
            c.range(None, &format!("tier {:?}", tier.name()), tmin, tmax)?;
            match tier {
                Tier::Interval(t) => {
                    let mut previous_end = f64::NEG_INFINITY;
                    for (i, iv) in t.intervals.iter().enumerate() {
                        let what = format!("tier {:?} interval {}", t.name, i + 1);
                        c.interval(iv.line, &what, iv.xmin, iv.xmax, previous_end, (tmin, tmax))?;
                        previous_end = iv.xmax;
                    }
                }
                Tier::Point(t) => {
                    let mut previous = f64::NEG_INFINITY;
                    for (i, p) in t.points.iter().enumerate() {
                        let what = format!("tier {:?} point {}", t.name, i + 1);
                        c.point(p.line, &what, p.time, previous, (tmin, tmax))?;
                        previous = p.time;
                    }
                }
            }
        }
        Ok(())
    }

    /// The grid as Praat text (UTF-8) in the given layout. Numbers are written in Rust's
    /// shortest round-trip form, so reading the text back gives identical values.
    pub fn to_text(&self, format: TextGridFormat) -> String {
        let mut out = TextOut { text: String::new(), long: format == TextGridFormat::Long };
        out.text.push_str("File type = \"ooTextFile\"\nObject class = \"TextGrid\"\n\n");
        out.field(0, "xmin =", &num(self.xmin));
        out.field(0, "xmax =", &num(self.xmax));
        if self.tiers.is_empty() {
            out.field(0, "tiers?", "<absent>");
            return out.text;
        }
        out.field(0, "tiers?", "<exists>");
        out.field(0, "size =", &self.tiers.len().to_string());
        out.marker(0, "item []: ");
        for (t, tier) in self.tiers.iter().enumerate() {
            out.marker(4, &format!("item [{}]:", t + 1));
            out.field(8, "class =", &quote(tier.class()));
            out.field(8, "name =", &quote(tier.name()));
            let (tmin, tmax) = tier.range();
            out.field(8, "xmin =", &num(tmin));
            out.field(8, "xmax =", &num(tmax));
            match tier {
                Tier::Interval(tier) => {
                    out.field(8, "intervals: size =", &tier.intervals.len().to_string());
                    for (i, iv) in tier.intervals.iter().enumerate() {
                        out.marker(8, &format!("intervals [{}]:", i + 1));
                        out.field(12, "xmin =", &num(iv.xmin));
                        out.field(12, "xmax =", &num(iv.xmax));
                        out.field(12, "text =", &quote(&iv.text));
                    }
                }
                Tier::Point(tier) => {
                    out.field(8, "points: size =", &tier.points.len().to_string());
                    for (i, p) in tier.points.iter().enumerate() {
                        out.marker(8, &format!("points [{}]:", i + 1));
                        out.field(12, "number =", &num(p.time));
                        out.field(12, "mark =", &quote(&p.mark));
                    }
                }
            }
        }
        out.text
    }

    /// Writes [`TextGrid::to_text`] to `w` after validating the grid.
    pub fn write_to(&self, w: &mut dyn Write, format: TextGridFormat) -> Result<(), FormatError> {
        self.validate()?;
        w.write_all(self.to_text(format).as_bytes())
            .map_err(|e| FormatError::new(&self.origin, None, FormatErrorKind::Io(e)))
    }
}

/// Tiles `[xmin, xmax]` with `spans`, filling gaps with `filler`.
fn tile<'s>(
    name: &str,
    xmin: f64,
    xmax: f64,
    spans: impl Iterator<Item = (f64, f64, &'s str)>,
    filler: &str,
) -> IntervalTier {
    let mut intervals = Vec::new();
    let mut cursor = xmin;
    for (start, end, label) in spans {
        if start - cursor > BOUNDARY_TOLERANCE {
            intervals.push(Interval::new(cursor, start, filler));
        }
        // Snap near-identical boundaries together so the tier has no slivers.
        let start = if (start - cursor).abs() <= BOUNDARY_TOLERANCE { cursor } else { start };
        intervals.push(Interval::new(start, end, label));
        cursor = end;
    }
    if xmax - cursor > BOUNDARY_TOLERANCE {
        intervals.push(Interval::new(cursor, xmax, filler));
    }
    IntervalTier { name: name.to_owned(), xmin, xmax, intervals }
}

/// Text being written: labelled lines in the long layout, bare values in the short one.
struct TextOut {
    text: String,
    long: bool,
}

impl TextOut {
    /// `label value` in the long layout (with Praat's trailing space), `value` in the short.
    fn field(&mut self, indent: usize, label: &str, value: &str) {
        if self.long {
            self.text.push_str(&" ".repeat(indent));
            self.text.push_str(label);
            self.text.push(' ');
        }
        self.text.push_str(value);
        self.text.push_str(if self.long { " \n" } else { "\n" });
    }

    /// A structural line (`item [1]:`), long layout only.
    fn marker(&mut self, indent: usize, text: &str) {
        if self.long {
            self.text.push_str(&" ".repeat(indent));
            self.text.push_str(text);
            self.text.push('\n');
        }
    }
}

fn num(v: f64) -> String {
    format!("{v}")
}

fn quote(s: &str) -> String {
    format!("\"{}\"", s.replace('"', "\"\""))
}

/// The checks shared by the reader (with exact lines) and [`TextGrid::validate`].
struct Checker<'o> {
    origin: &'o str,
}

impl Checker<'_> {
    fn err(&self, line: Option<usize>, kind: FormatErrorKind) -> FormatError {
        FormatError::new(self.origin, line, kind)
    }

    fn finite(&self, line: Option<usize>, what: &str, value: f64) -> Result<(), FormatError> {
        if value.is_finite() {
            Ok(())
        } else {
            Err(self.err(line, FormatErrorKind::NonFinite { what: what.to_owned(), value }))
        }
    }

    fn range(&self, line: Option<usize>, what: &str, xmin: f64, xmax: f64) -> Result<(), FormatError> {
        self.finite(line, &format!("{what} xmin"), xmin)?;
        self.finite(line, &format!("{what} xmax"), xmax)?;
        if xmax <= xmin {
            return Err(
                self.err(line, FormatErrorKind::EmptySpan { what: what.to_owned(), start: xmin, end: xmax })
            );
        }
        Ok(())
    }

    fn order(
        &self,
        line: Option<usize>,
        what: &str,
        xmin: f64,
        previous_end: f64,
    ) -> Result<(), FormatError> {
        if xmin < previous_end - BOUNDARY_TOLERANCE {
            let kind = FormatErrorKind::Unsorted { what: what.to_owned(), start: xmin, previous_end };
            return Err(self.err(line, kind));
        }
        Ok(())
    }

    fn interval(
        &self,
        line: Option<usize>,
        what: &str,
        xmin: f64,
        xmax: f64,
        previous_end: f64,
        (tmin, tmax): (f64, f64),
    ) -> Result<(), FormatError> {
        self.range(line, what, xmin, xmax)?;
        self.order(line, what, xmin, previous_end)?;
        if xmin < tmin - BOUNDARY_TOLERANCE || xmax > tmax + BOUNDARY_TOLERANCE {
            let kind = FormatErrorKind::OutOfBounds {
                what: what.to_owned(),
                start: xmin,
                end: xmax,
                min: tmin,
                max: tmax,
            };
            return Err(self.err(line, kind));
        }
        Ok(())
    }

    fn point(
        &self,
        line: Option<usize>,
        what: &str,
        time: f64,
        previous: f64,
        (tmin, tmax): (f64, f64),
    ) -> Result<(), FormatError> {
        self.finite(line, what, time)?;
        if time < previous {
            return Err(self.err(
                line,
                FormatErrorKind::Unsorted { what: what.to_owned(), start: time, previous_end: previous },
            ));
        }
        if time < tmin - BOUNDARY_TOLERANCE || time > tmax + BOUNDARY_TOLERANCE {
            let kind = FormatErrorKind::OutOfBounds {
                what: what.to_owned(),
                start: time,
                end: time,
                min: tmin,
                max: tmax,
            };
            return Err(self.err(line, kind));
        }
        Ok(())
    }
}

// ---------------------------------------------------------------------------------------------
// Tokenizer

#[derive(Debug)]
enum Tok<'a> {
    /// Bare text that is not a number: labels (`xmin`, `=`, `intervals:`, `[3]:`) or garbage.
    Word(&'a str),
    /// A number (Rust float syntax, plus Praat's `--undefined--` as NaN), with its text.
    Num(f64, &'a str),
    /// Bare text that starts like a number but is not one (`1.2.3`, `0x10`).
    BadNum,
    /// A `"string"`, unescaped.
    Str(Cow<'a, str>),
    /// A `<flag>` such as `<exists>`.
    Flag(&'a str),
}

#[derive(Debug)]
struct Token<'a> {
    tok: Tok<'a>,
    line: usize,
    start: usize,
}

impl Token<'_> {
    fn is_value(&self) -> bool {
        !matches!(self.tok, Tok::Word(_))
    }
}

/// A cheap, clonable cursor: cloning it is how the parser looks ahead.
#[derive(Clone)]
struct Lexer<'a> {
    text: &'a str,
    pos: usize,
    line: usize,
    last_line: usize,
}

impl<'a> Lexer<'a> {
    fn new(text: &'a str) -> Lexer<'a> {
        Lexer { text, pos: 0, line: 1, last_line: 1 }
    }

    fn byte(&self, at: usize) -> Option<u8> {
        self.text.as_bytes().get(at).copied()
    }

    /// Consumes a line break at `pos` if there is one.
    fn newline(&mut self) -> bool {
        match self.byte(self.pos) {
            Some(b'\n') => {
                self.pos += 1;
                self.line += 1;
                true
            }
            Some(b'\r') => {
                self.pos += 1;
                if self.byte(self.pos) == Some(b'\n') {
                    self.pos += 1;
                }
                self.line += 1;
                true
            }
            _ => false,
        }
    }

    /// The trimmed text of the line containing byte `at`.
    fn line_text(&self, at: usize) -> &'a str {
        let at = at.min(self.text.len());
        let begin = self.text[..at].rfind(['\n', '\r']).map_or(0, |i| i + 1);
        let end = self.text[at..].find(['\n', '\r']).map_or(self.text.len(), |i| at + i);
        self.text[begin..end].trim()
    }

    fn next(&mut self, origin: &str) -> Result<Option<Token<'a>>, FormatError> {
        loop {
            if self.newline() {
                continue;
            }
            match self.byte(self.pos) {
                None => return Ok(None),
                Some(b) if b.is_ascii_whitespace() => self.pos += 1,
                Some(b'!') => {
                    while !matches!(self.byte(self.pos), None | Some(b'\n' | b'\r')) {
                        self.pos += 1;
                    }
                }
                Some(_) => break,
            }
        }
        let start = self.pos;
        let line = self.line;
        self.last_line = line;
        let text = self.text;
        let tok = if text.as_bytes()[start] == b'"' {
            self.pos += 1;
            let body_start = self.pos;
            let mut owned: Option<String> = None;
            loop {
                match self.byte(self.pos) {
                    None => {
                        return Err(FormatError::new(
                            origin,
                            Some(line),
                            FormatErrorKind::UnexpectedEof {
                                expected: format!(
                                    "the closing quote of the string that starts on line {line}"
                                ),
                            },
                        ));
                    }
                    Some(b'"') if self.byte(self.pos + 1) == Some(b'"') => {
                        let s = owned.get_or_insert_with(|| text[body_start..self.pos].to_owned());
                        s.push('"');
                        self.pos += 2;
                    }
                    Some(b'"') => break,
                    Some(b'\n' | b'\r') => {
                        let nl_start = self.pos;
                        self.newline();
                        if let Some(s) = owned.as_mut() {
                            s.push_str(&text[nl_start..self.pos]);
                        }
                    }
                    Some(_) => {
                        let ch_len = text[self.pos..].chars().next().map_or(1, char::len_utf8);
                        if let Some(s) = owned.as_mut() {
                            s.push_str(&text[self.pos..self.pos + ch_len]);
                        }
                        self.pos += ch_len;
                    }
                }
            }
            let body = match owned {
                Some(s) => Cow::Owned(s),
                None => Cow::Borrowed(&text[body_start..self.pos]),
            };
            self.pos += 1; // closing quote
            Tok::Str(body)
        } else {
            // `=` is a word of its own, so `xmin=0` reads like `xmin = 0` (Praat accepts both).
            if text.as_bytes()[start] == b'=' {
                self.pos += 1;
            } else {
                while let Some(b) = self.byte(self.pos) {
                    if b.is_ascii_whitespace() || b == b'"' || b == b'=' {
                        break;
                    }
                    self.pos += 1;
                }
            }
            // `pos` stops at ASCII bytes only, so this is a char boundary.
            let word = &text[start..self.pos];
            classify(word)
        };
        Ok(Some(Token { tok, line, start }))
    }
}

fn classify(word: &str) -> Tok<'_> {
    if word.len() > 2 && word.starts_with('<') && word.ends_with('>') {
        return Tok::Flag(&word[1..word.len() - 1]);
    }
    if word == "--undefined--" {
        return Tok::Num(f64::NAN, word);
    }
    if let Ok(v) = word.parse::<f64>() {
        return Tok::Num(v, word);
    }
    let b = word.as_bytes();
    let digit_at = |i: usize| b.get(i).is_some_and(u8::is_ascii_digit);
    let numberish = digit_at(0)
        || (matches!(b[0], b'+' | b'-' | b'.')
            && (digit_at(1) || (b[1..].first() == Some(&b'.') && digit_at(2))));
    if numberish { Tok::BadNum } else { Tok::Word(word) }
}

/// A `[k]` / `[k]:` index marker, alone (`[3]:`) or glued to its name (`intervals[3]:`).
fn marker_of(word: &str) -> Option<(&str, usize)> {
    let open = word.find('[')?;
    let rest = word[open + 1..].trim_end_matches(':');
    let digits = rest.strip_suffix(']')?;
    let k = digits.parse().ok()?;
    Some((&word[..open], k))
}

// ---------------------------------------------------------------------------------------------
// Parser

#[derive(Clone, Copy)]
enum Want {
    Number,
    Integer,
    Str,
    Flag,
}

struct Field<'k> {
    keys: &'k [&'k str],
    desc: &'k str,
    want: Want,
}

enum Value {
    Number(f64),
    Integer(usize),
    Str(String),
    Flag(String),
}

/// What follows the cursor, skipping labels.
enum Peek {
    Eof,
    Value,
    Marker { name: String, index: usize, line: usize, start: usize },
}

struct Parser<'a> {
    lex: Lexer<'a>,
    origin: &'a str,
}

/// A syntax description as messages show it: `"xmax = <number>"` (left alone when it already
/// contains quotes, like `File type = "ooTextFile"`).
fn quoted(desc: &str) -> String {
    if desc.contains('"') { desc.to_owned() } else { format!("\"{desc}\"") }
}

fn normalise_label(word: &str) -> String {
    word.trim_end_matches(['=', ':', '?']).to_ascii_lowercase()
}

impl<'a> Parser<'a> {
    fn err(&self, line: usize, kind: FormatErrorKind) -> FormatError {
        FormatError::new(self.origin, Some(line), kind)
    }

    fn expected(&self, desc: &str, token: &Token<'_>) -> FormatError {
        let found = self.lex.line_text(token.start).to_owned();
        self.err(token.line, FormatErrorKind::Expected { expected: quoted(desc), found })
    }

    fn eof(&self, desc: &str) -> FormatError {
        self.err(self.lex.last_line, FormatErrorKind::UnexpectedEof { expected: quoted(desc) })
    }

    /// Reads the next value, skipping labels; checks the label on the value's line, if any.
    fn value(&mut self, field: &Field<'_>) -> Result<(Value, usize), FormatError> {
        let mut labels: Vec<(&'a str, usize)> = Vec::new();
        let token = loop {
            let Some(token) = self.lex.next(self.origin)? else {
                return Err(self.eof(field.desc));
            };
            match token.tok {
                Tok::Word(w) => {
                    labels.push((w, token.line));
                    if w.ends_with('=') {
                        match self.lex.next(self.origin)? {
                            Some(t) if t.is_value() => break t,
                            Some(t) => return Err(self.expected(field.desc, &t)),
                            None => return Err(self.eof(field.desc)),
                        }
                    }
                }
                _ => break token,
            }
        };
        if let Some(&(first, _)) = labels.iter().find(|(_, line)| *line == token.line) {
            let key = normalise_label(first);
            if !field.keys.contains(&key.as_str()) {
                return Err(self.expected(field.desc, &token));
            }
        }
        let value = match (&token.tok, field.want) {
            (Tok::Num(v, _), Want::Number) => Value::Number(*v),
            (Tok::Num(_, raw), Want::Integer) => {
                match raw.strip_prefix('+').unwrap_or(raw).parse::<usize>() {
                    Ok(n) => Value::Integer(n),
                    Err(_) => return Err(self.expected(field.desc, &token)),
                }
            }
            (Tok::Str(s), Want::Str) => Value::Str(s.to_string()),
            (Tok::Flag(f), Want::Flag) => Value::Flag((*f).to_owned()),
            _ => return Err(self.expected(field.desc, &token)),
        };
        Ok((value, token.line))
    }

    fn number(&mut self, keys: &[&str], desc: &str) -> Result<(f64, usize), FormatError> {
        match self.value(&Field { keys, desc, want: Want::Number })? {
            (Value::Number(v), line) => Ok((v, line)),
            _ => unreachable!("value() returns the wanted kind"),
        }
    }

    fn integer(&mut self, keys: &[&str], desc: &str) -> Result<(usize, usize), FormatError> {
        match self.value(&Field { keys, desc, want: Want::Integer })? {
            (Value::Integer(v), line) => Ok((v, line)),
            _ => unreachable!("value() returns the wanted kind"),
        }
    }

    fn string(&mut self, keys: &[&str], desc: &str) -> Result<(String, usize), FormatError> {
        match self.value(&Field { keys, desc, want: Want::Str })? {
            (Value::Str(v), line) => Ok((v, line)),
            _ => unreachable!("value() returns the wanted kind"),
        }
    }

    fn flag(&mut self, keys: &[&str], desc: &str) -> Result<(String, usize), FormatError> {
        match self.value(&Field { keys, desc, want: Want::Flag })? {
            (Value::Flag(v), line) => Ok((v, line)),
            _ => unreachable!("value() returns the wanted kind"),
        }
    }

    /// Looks past the labels ahead for an index marker (`intervals [3]:`).
    fn peek(&self) -> Result<Peek, FormatError> {
        let mut lex = self.lex.clone();
        let mut previous: Option<&str> = None;
        let mut found = None;
        loop {
            let Some(token) = lex.next(self.origin)? else {
                return Ok(found.unwrap_or(Peek::Eof));
            };
            let Tok::Word(w) = token.tok else {
                return Ok(found.unwrap_or(Peek::Value));
            };
            if let Some((name, index)) = marker_of(w) {
                let name = if name.is_empty() { previous.unwrap_or("") } else { name };
                found = Some(Peek::Marker {
                    name: normalise_label(name),
                    index,
                    line: token.line,
                    start: token.start,
                });
            }
            previous = Some(w);
        }
    }

    /// Counts the markers named `name` ahead, stopping at an `item` marker.
    fn count_markers(&self, name: &str) -> Result<usize, FormatError> {
        let mut lex = self.lex.clone();
        let mut previous: Option<&str> = None;
        let mut count = 0;
        while let Some(token) = lex.next(self.origin)? {
            if let Tok::Word(w) = token.tok {
                if let Some((n, _)) = marker_of(w) {
                    let n = normalise_label(if n.is_empty() { previous.unwrap_or("") } else { n });
                    if n == name {
                        count += 1;
                    } else if n == "item" {
                        break;
                    }
                }
                previous = Some(w);
            }
        }
        Ok(count)
    }

    fn marker_mismatch(&self, desc: String, line: usize, start: usize) -> FormatError {
        let found = self.lex.line_text(start).to_owned();
        self.err(line, FormatErrorKind::Expected { expected: quoted(&desc), found })
    }

    fn textgrid(mut self) -> Result<TextGrid, FormatError> {
        let checker = Checker { origin: self.origin };
        let (file_type, line) = self.string(&["file"], "File type = \"ooTextFile\"")?;
        match file_type.as_str() {
            "ooTextFile" | "ooTextFile short" => {}
            "ooBinaryFile" => {
                return Err(self.err(
                    line,
                    FormatErrorKind::Unsupported { detail: "binary TextGrid (ooBinaryFile)".to_owned() },
                ));
            }
            other => {
                return Err(self.err(
                    line,
                    FormatErrorKind::Expected {
                        expected: "File type = \"ooTextFile\"".to_owned(),
                        found: format!("File type = \"{other}\""),
                    },
                ));
            }
        }
        let (class, line) = self.string(&["object"], "Object class = \"TextGrid\"")?;
        if class != "TextGrid" {
            return Err(self.err(
                line,
                FormatErrorKind::Unsupported {
                    detail: format!("object class {class:?}, expected \"TextGrid\""),
                },
            ));
        }
        let (xmin, xmin_line) = self.number(&["xmin"], "xmin = <number>")?;
        let (xmax, xmax_line) = self.number(&["xmax"], "xmax = <number>")?;
        checker.finite(Some(xmin_line), "TextGrid xmin", xmin)?;
        checker.range(Some(xmax_line), "TextGrid", xmin, xmax)?;
        let (flag, line) = self.flag(&["tiers"], "tiers? <exists>")?;
        let mut grid = TextGrid { xmin, xmax, tiers: Vec::new(), origin: self.origin.to_owned() };
        match flag.as_str() {
            "exists" => {}
            "absent" => return self.finish(grid),
            other => {
                return Err(self.err(
                    line,
                    FormatErrorKind::Expected {
                        expected: "tiers? <exists> or <absent>".to_owned(),
                        found: format!("<{other}>"),
                    },
                ));
            }
        }
        let (size, _) = self.integer(&["size"], "size = <integer>")?;
        grid.tiers.reserve(size.min(64));
        for t in 1..=size {
            match self.peek()? {
                Peek::Eof => {
                    let kind = FormatErrorKind::CountMismatch {
                        what: "tiers".to_owned(),
                        declared: size,
                        found: t - 1,
                    };
                    return Err(self.err(self.lex.last_line, kind));
                }
                Peek::Marker { name, index, line, start } if name == "item" && index != t => {
                    return Err(self.marker_mismatch(format!("item [{t}]:"), line, start));
                }
                _ => {}
            }
            let tier = self.tier(&checker)?;
            grid.tiers.push(tier);
        }
        if let Peek::Marker { name, line, .. } = self.peek()?
            && name == "item"
        {
            let extra = self.count_markers("item")?;
            let kind = FormatErrorKind::CountMismatch {
                what: "tiers".to_owned(),
                declared: size,
                found: size + extra,
            };
            return Err(self.err(line, kind));
        }
        self.finish(grid)
    }

    /// Only labels may follow the last tier.
    fn finish(mut self, grid: TextGrid) -> Result<TextGrid, FormatError> {
        while let Some(token) = self.lex.next(self.origin)? {
            if token.is_value() {
                let found = self.lex.line_text(token.start).to_owned();
                return Err(self.err(token.line, FormatErrorKind::TrailingContent { found }));
            }
        }
        Ok(grid)
    }

    fn tier(&mut self, checker: &Checker<'_>) -> Result<Tier, FormatError> {
        let (class, class_line) = self.string(&["class"], "class = \"IntervalTier\"")?;
        let is_interval = match class.as_str() {
            "IntervalTier" => true,
            "TextTier" => false,
            other => {
                return Err(self.err(
                    class_line,
                    FormatErrorKind::Expected {
                        expected: "class = \"IntervalTier\" or \"TextTier\"".to_owned(),
                        found: format!("class = \"{other}\""),
                    },
                ));
            }
        };
        let (name, _) = self.string(&["name"], "name = <string>")?;
        let tier_what = format!("tier {name:?}");
        let (tmin, line) = self.number(&["xmin"], "xmin = <number>")?;
        checker.finite(Some(line), &format!("{tier_what} xmin"), tmin)?;
        let (tmax, line) = self.number(&["xmax"], "xmax = <number>")?;
        checker.range(Some(line), &tier_what, tmin, tmax)?;
        let (item_name, size_desc) = if is_interval {
            ("intervals", "intervals: size = <integer>")
        } else {
            ("points", "points: size = <integer>")
        };
        let (n, _) = self.integer(&[item_name, "size"], size_desc)?;
        let count_what = format!("{tier_what} {item_name}");
        let mut intervals = Vec::new();
        let mut points = Vec::new();
        let mut previous = f64::NEG_INFINITY;
        for i in 1..=n {
            match self.peek()? {
                Peek::Eof => {
                    let kind = FormatErrorKind::CountMismatch { what: count_what, declared: n, found: i - 1 };
                    return Err(self.err(self.lex.last_line, kind));
                }
                Peek::Marker { name, line, .. } if name == "item" => {
                    let kind = FormatErrorKind::CountMismatch { what: count_what, declared: n, found: i - 1 };
                    return Err(self.err(line, kind));
                }
                Peek::Marker { name, index, line, start } if name == item_name && index != i => {
                    return Err(self.marker_mismatch(format!("{item_name} [{i}]:"), line, start));
                }
                _ => {}
            }
            if is_interval {
                let what = format!("{tier_what} interval {i}");
                let (xmin, line) = self.number(&["xmin"], "xmin = <number>")?;
                checker.finite(Some(line), &format!("{what} xmin"), xmin)?;
                checker.order(Some(line), &what, xmin, previous)?;
                let (xmax, line) = self.number(&["xmax"], "xmax = <number>")?;
                checker.interval(Some(line), &what, xmin, xmax, previous, (tmin, tmax))?;
                let (text, line) = self.string(&["text"], "text = <string>")?;
                previous = xmax;
                intervals.reserve(if intervals.is_empty() { n.min(1024) } else { 0 });
                intervals.push(Interval { xmin, xmax, text, line: Some(line) });
            } else {
                let what = format!("{tier_what} point {i}");
                let (time, line) = self.number(&["number", "time"], "number = <number>")?;
                checker.point(Some(line), &what, time, previous, (tmin, tmax))?;
                let (mark, line) = self.string(&["mark", "text"], "mark = <string>")?;
                previous = time;
                points.reserve(if points.is_empty() { n.min(1024) } else { 0 });
                points.push(Point { time, mark, line: Some(line) });
            }
        }
        if let Peek::Marker { name, line, .. } = self.peek()?
            && name == item_name
        {
            let extra = self.count_markers(item_name)?;
            let kind = FormatErrorKind::CountMismatch { what: count_what, declared: n, found: n + extra };
            return Err(self.err(line, kind));
        }
        Ok(if is_interval {
            Tier::Interval(IntervalTier { name, xmin: tmin, xmax: tmax, intervals })
        } else {
            Tier::Point(PointTier { name, xmin: tmin, xmax: tmax, points })
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn classify_tokens() {
        assert!(matches!(classify("0.59"), Tok::Num(v, _) if v == 0.59));
        assert!(matches!(classify("--undefined--"), Tok::Num(v, _) if v.is_nan()));
        assert!(matches!(classify("1.2.3"), Tok::BadNum));
        assert!(matches!(classify("-.5x"), Tok::BadNum));
        assert!(matches!(classify("xmin"), Tok::Word(_)));
        assert!(matches!(classify("="), Tok::Word(_)));
        assert!(matches!(classify("<exists>"), Tok::Flag("exists")));
    }

    #[test]
    fn markers() {
        assert_eq!(marker_of("[3]:"), Some(("", 3)));
        assert_eq!(marker_of("intervals[12]:"), Some(("intervals", 12)));
        assert_eq!(marker_of("[]:"), None);
        assert_eq!(marker_of("xmin"), None);
    }
}
