//! Rhubarb Lip Sync's mouth shapes and its three output formats.
//!
//! Shapes (meanings from Rhubarb's README): A–F are the basic Hanna-Barbera shapes, G, H and X
//! the optional extended ones; without an extended shape Rhubarb substitutes the basic shape
//! that resembles it most (G → A, H → C, X → A, Rhubarb's `getBasicShape`).
//!
//! Here a cue follows what the synthesised mouth does: per frame, the lip gap and mouth width
//! (measured on the landmarks, against the speaker's [`Calibration`]) choose between closed,
//! slightly open, open, wide open, rounded and puckered, and the phone heard only decides what
//! geometry cannot see — teeth on the lower lip (G for F and V), the raised tongue (H for L) and
//! rest (X in silence). See [`shape_of`].

use std::fmt::Write as _;

use triseme_core::{Alignment, Phoneme};

use crate::RigError;
use crate::calibration::{Calibration, ramp};
use crate::mouth::MouthFeatures;

/// One of Rhubarb's nine mouth shapes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Shape {
    /// Closed mouth for P, B and M, with slight pressure between the lips.
    A,
    /// Slightly open mouth with clenched teeth: most consonants (K, S, T …) and EE.
    B,
    /// Open mouth: EH as in men, AE as in bat; the in-between from A or B to D.
    C,
    /// Wide open mouth: AA as in father.
    D,
    /// Slightly rounded mouth: AO as in off, ER as in bird; the in-between from C or D to F.
    E,
    /// Puckered lips: UW as in you, OW as in show, W as in way.
    F,
    /// (Extended) upper teeth touching the lower lip: F as in for, V as in very.
    G,
    /// (Extended) long L, tongue raised behind the upper teeth; at least as open as C.
    H,
    /// (Extended) idle position for pauses: closed but relaxed lips.
    X,
}

impl Shape {
    /// All nine, in Rhubarb's order.
    pub const ALL: [Shape; 9] =
        [Shape::A, Shape::B, Shape::C, Shape::D, Shape::E, Shape::F, Shape::G, Shape::H, Shape::X];

    /// The letter.
    pub fn letter(self) -> char {
        match self {
            Shape::A => 'A',
            Shape::B => 'B',
            Shape::C => 'C',
            Shape::D => 'D',
            Shape::E => 'E',
            Shape::F => 'F',
            Shape::G => 'G',
            Shape::H => 'H',
            Shape::X => 'X',
        }
    }

    /// Rhubarb's description of the shape.
    pub fn meaning(self) -> &'static str {
        match self {
            Shape::A => "closed mouth for P, B and M (slight pressure between the lips)",
            Shape::B => "slightly open mouth with clenched teeth: most consonants and EE",
            Shape::C => "open mouth: EH as in men, AE as in bat",
            Shape::D => "wide open mouth: AA as in father",
            Shape::E => "slightly rounded mouth: AO as in off, ER as in bird",
            Shape::F => "puckered lips: UW as in you, OW as in show, W as in way",
            Shape::G => "upper teeth touching the lower lip: F as in for, V as in very",
            Shape::H => "long L: tongue raised behind the upper teeth",
            Shape::X => "idle position for pauses: closed, relaxed lips",
        }
    }

    /// Rhubarb's closest basic shape (`getBasicShape`).
    pub fn basic(self) -> Shape {
        match self {
            Shape::G | Shape::X => Shape::A,
            Shape::H => Shape::C,
            s => s,
        }
    }
}

impl std::fmt::Display for Shape {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}", self.letter())
    }
}

/// Which extended shapes (G, H, X) may appear; the basic six always may.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ShapeSet {
    /// G allowed.
    pub g: bool,
    /// H allowed.
    pub h: bool,
    /// X allowed.
    pub x: bool,
}

impl Default for ShapeSet {
    /// Rhubarb's default `--extendedShapes GHX`.
    fn default() -> Self {
        ShapeSet { g: true, h: true, x: true }
    }
}

impl std::str::FromStr for ShapeSet {
    type Err = RigError;
    /// Parses Rhubarb's `--extendedShapes` value: any of `G`, `H`, `X` (case-insensitive), or
    /// the empty string for the basic six only.
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let mut set = ShapeSet { g: false, h: false, x: false };
        for c in s.chars() {
            match c.to_ascii_uppercase() {
                'G' => set.g = true,
                'H' => set.h = true,
                'X' => set.x = true,
                other => {
                    return Err(RigError::Invalid(format!(
                        "extended shapes {s:?}: {other:?} is not an extended shape (expected letters of GHX, e.g. GHX, GX, or \"\" for the basic six)"
                    )));
                }
            }
        }
        Ok(set)
    }
}

impl ShapeSet {
    /// `shape` if allowed, else its basic shape.
    pub fn convert(self, shape: Shape) -> Shape {
        let allowed = match shape {
            Shape::G => self.g,
            Shape::H => self.h,
            Shape::X => self.x,
            _ => true,
        };
        if allowed { shape } else { shape.basic() }
    }
}

/// A timed mouth shape.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Cue {
    /// Start (seconds).
    pub start: f64,
    /// End (seconds).
    pub end: f64,
    /// The shape.
    pub shape: Shape,
}

/// The shape of one frame (before the extended-shape conversion):
///
/// 1. lip gap ≤ `closed_gap` (the lips closed as in recorded P/B/M): X in silence, else A;
///    during a P, B or M a gap below the speech median also counts as closed (A): averaging and
///    low-pass filtering round off brief closures, and a nearly closed bilabial is drawn closed,
///    while a bilabial the mouth visibly does not close for keeps its open shape;
/// 2. F or V heard and the gap below the speech median: G;
/// 3. rounded lips (mouth width at least half-way from the median to the 2nd percentile):
///    F if the gap is below the speech median, else E;
/// 4. L heard and the gap at or above the speech median: H;
/// 5. otherwise by the gap: B below the speech median, C below its 85th percentile, else D.
pub fn shape_of(f: &MouthFeatures, phoneme: Phoneme, cal: &Calibration) -> Shape {
    use Phoneme::*;
    let gap = f.gap;
    if gap <= cal.closed_gap {
        return if phoneme == SIL { Shape::X } else { Shape::A };
    }
    if matches!(phoneme, P | B | M) && gap < cal.speech_gap_median {
        return Shape::A;
    }
    if matches!(phoneme, F | V) && gap < cal.speech_gap_median {
        return Shape::G;
    }
    let width = cal.range("width");
    let round = ramp(f.width, width.median, width.low);
    if round >= 0.5 {
        return if gap < cal.speech_gap_median { Shape::F } else { Shape::E };
    }
    if phoneme == L && gap >= cal.speech_gap_median {
        return Shape::H;
    }
    if gap < cal.speech_gap_median {
        Shape::B
    } else if gap < cal.speech_gap_wide {
        Shape::C
    } else {
        Shape::D
    }
}

/// Default shortest cue (seconds): shorter cues merge into a neighbour (closures excepted).
pub const DEFAULT_MIN_CUE: f64 = 0.05;

/// When frames are shown.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FrameTiming {
    /// Frames per second.
    pub fps: f64,
    /// Start of frame 0 (seconds).
    pub start: f64,
    /// End of the last frame (seconds).
    pub end: f64,
}

/// How cues are chosen and merged.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CueOptions {
    /// The extended shapes allowed.
    pub set: ShapeSet,
    /// Shortest cue in seconds (see [`cues`]).
    pub min_cue: f64,
}

impl Default for CueOptions {
    fn default() -> Self {
        CueOptions { set: ShapeSet::default(), min_cue: DEFAULT_MIN_CUE }
    }
}

/// Mouth cues for frames sampled at `start + (n + ½)/fps` (frame `n` shows from
/// `start + n/fps` to `start + (n + 1)/fps`, the last one until `end`), with `alignment` giving
/// the phone heard at each frame.
///
/// Consecutive frames of one shape form a cue; a cue shorter than `min_cue` seconds merges into
/// its longer neighbour, except an A (a closure is what viewers notice when it is missing).
/// Times are rounded to centiseconds as Rhubarb's are, and cues that become empty are dropped.
pub fn cues(
    features: &[MouthFeatures],
    alignment: &Alignment,
    cal: &Calibration,
    timing: FrameTiming,
    options: CueOptions,
) -> Result<Vec<Cue>, RigError> {
    let FrameTiming { fps, start, end } = timing;
    let CueOptions { set, min_cue } = options;
    if !(fps.is_finite() && fps > 0.0) {
        return Err(RigError::Invalid(format!("frame rate {fps} must be positive")));
    }
    if !(min_cue.is_finite() && min_cue >= 0.0) {
        return Err(RigError::Invalid(format!("minimum cue duration {min_cue} must be ≥ 0")));
    }
    if features.is_empty() {
        return Ok(Vec::new());
    }
    let mut raw: Vec<Cue> = Vec::new();
    for (n, f) in features.iter().enumerate() {
        let t = start + (n as f64 + 0.5) / fps;
        let phoneme = alignment.index_at(t).map_or(Phoneme::SIL, |i| alignment.segments()[i].phoneme);
        let shape = set.convert(shape_of(f, phoneme, cal));
        let (s, e) = (start + n as f64 / fps, (start + (n + 1) as f64 / fps).min(end.max(start)));
        match raw.last_mut() {
            Some(last) if last.shape == shape => last.end = e,
            _ => raw.push(Cue { start: s, end: e, shape }),
        }
    }
    if let Some(last) = raw.last_mut() {
        last.end = end.max(last.start);
    }
    // Merge short cues into the longer neighbour, shortest first, until none is left.
    loop {
        let short = raw
            .iter()
            .enumerate()
            .filter(|(_, c)| c.shape != Shape::A && c.end - c.start < min_cue - 1e-9)
            .min_by(|a, b| (a.1.end - a.1.start).total_cmp(&(b.1.end - b.1.start)).then(a.0.cmp(&b.0)))
            .map(|(i, _)| i);
        let Some(i) = short else { break };
        if raw.len() == 1 {
            break;
        }
        let prev = i.checked_sub(1).map(|j| raw[j].end - raw[j].start);
        let next = raw.get(i + 1).map(|c| c.end - c.start);
        let into_prev = match (prev, next) {
            (Some(p), Some(n)) => p >= n,
            (Some(_), None) => true,
            _ => false,
        };
        let c = raw.remove(i);
        if into_prev {
            raw[i - 1].end = c.end;
        } else {
            raw[i].start = c.start;
        }
        // Neighbours of one shape join.
        let mut j = 1;
        while j < raw.len() {
            if raw[j].shape == raw[j - 1].shape {
                raw[j - 1].end = raw[j].end;
                raw.remove(j);
            } else {
                j += 1;
            }
        }
    }
    // Centiseconds, as Rhubarb; drop cues that become empty and join equal neighbours.
    let cs = |t: f64| (t * 100.0).round() / 100.0;
    let mut out: Vec<Cue> = Vec::new();
    for c in raw {
        let (s, e) = (cs(c.start), cs(c.end));
        if e <= s {
            continue;
        }
        match out.last_mut() {
            Some(last) if last.shape == c.shape => last.end = e,
            Some(last) => {
                last.end = s;
                out.push(Cue { start: s, end: e, shape: c.shape });
            }
            None => out.push(Cue { start: s, end: e, shape: c.shape }),
        }
    }
    Ok(out)
}

/// The shape showing at time `t` (`None` outside the cues).
pub fn shape_at(cues: &[Cue], t: f64) -> Option<Shape> {
    cues.iter().find(|c| c.start <= t && t < c.end).map(|c| c.shape)
}

fn time(t: f64) -> String {
    format!("{t:.2}")
}

/// Rhubarb's TSV: `start<TAB>shape` per cue, then a last line with the end time and the
/// closed mouth (X, or A without X).
pub fn tsv(cues: &[Cue], set: ShapeSet) -> String {
    let mut out = String::new();
    for c in cues {
        let _ = writeln!(out, "{}\t{}", time(c.start), c.shape);
    }
    let end = cues.last().map_or(0.0, |c| c.end);
    let _ = writeln!(out, "{}\t{}", time(end), set.convert(Shape::X));
    out
}

fn json_escape(s: &str) -> String {
    serde_json::to_string(s).expect("a string serialises")
}

/// At least one cue: Rhubarb writes a zero-length closed mouth for an empty animation.
fn nonempty(cues: &[Cue], set: ShapeSet) -> Vec<Cue> {
    if cues.is_empty() {
        vec![Cue { start: 0.0, end: 0.0, shape: set.convert(Shape::X) }]
    } else {
        cues.to_vec()
    }
}

fn duration(cues: &[Cue]) -> f64 {
    match (cues.first(), cues.last()) {
        (Some(a), Some(b)) => b.end - a.start,
        _ => 0.0,
    }
}

/// Rhubarb's JSON: `metadata` (`soundFile`, `duration`) and `mouthCues` (`start`, `end`,
/// `value`), in Rhubarb's own layout (one cue per line).
pub fn json(cues: &[Cue], set: ShapeSet, sound_file: &str) -> String {
    let cues = nonempty(cues, set);
    let mut out = String::from("{\n  \"metadata\": {\n");
    let _ = writeln!(out, "    \"soundFile\": {},", json_escape(sound_file));
    let _ = writeln!(out, "    \"duration\": {}", time(duration(&cues)));
    out.push_str("  },\n  \"mouthCues\": [\n");
    let lines: Vec<String> = cues
        .iter()
        .map(|c| {
            format!(
                "    {{ \"start\": {}, \"end\": {}, \"value\": \"{}\" }}",
                time(c.start),
                time(c.end),
                c.shape
            )
        })
        .collect();
    out.push_str(&lines.join(",\n"));
    out.push_str("\n  ]\n}\n");
    out
}

fn xml_escape(s: &str) -> String {
    s.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;").replace('"', "&quot;")
}

/// Rhubarb's XML: `rhubarbResult` with `metadata` and `mouthCues/mouthCue` elements
/// (`start`/`end` attributes, the shape as text), indented by two spaces.
pub fn xml(cues: &[Cue], set: ShapeSet, sound_file: &str) -> String {
    let cues = nonempty(cues, set);
    let mut out = String::from("<?xml version=\"1.0\" encoding=\"utf-8\"?>\n<rhubarbResult>\n  <metadata>\n");
    let _ = writeln!(out, "    <soundFile>{}</soundFile>", xml_escape(sound_file));
    let _ = writeln!(out, "    <duration>{}</duration>", time(duration(&cues)));
    out.push_str("  </metadata>\n  <mouthCues>\n");
    for c in &cues {
        let _ = writeln!(
            out,
            "    <mouthCue start=\"{}\" end=\"{}\">{}</mouthCue>",
            time(c.start),
            time(c.end),
            c.shape
        );
    }
    out.push_str("  </mouthCues>\n</rhubarbResult>\n");
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn hi() -> Vec<Cue> {
        // The cues of Rhubarb's README example ("Hi").
        [
            (0.0, 0.05, Shape::X),
            (0.05, 0.27, Shape::D),
            (0.27, 0.31, Shape::C),
            (0.31, 0.43, Shape::B),
            (0.43, 0.47, Shape::X),
        ]
        .map(|(start, end, shape)| Cue { start, end, shape })
        .to_vec()
    }

    #[test]
    fn writers_reproduce_rhubarbs_documented_layouts() {
        // The README's TSV for "Hi" ends with the end time and X.
        assert_eq!(tsv(&hi(), ShapeSet::default()), "0.00\tX\n0.05\tD\n0.27\tC\n0.31\tB\n0.43\tX\n0.47\tX\n");
        let j = json(&hi(), ShapeSet::default(), "C:\\Users\\Daniel\\Desktop\\av\\hi\\hi.wav");
        let expected_json = "{\n  \"metadata\": {\n    \"soundFile\": \"C:\\\\Users\\\\Daniel\\\\Desktop\\\\av\\\\hi\\\\hi.wav\",\n    \"duration\": 0.47\n  },\n  \"mouthCues\": [\n    { \"start\": 0.00, \"end\": 0.05, \"value\": \"X\" },\n    { \"start\": 0.05, \"end\": 0.27, \"value\": \"D\" },\n    { \"start\": 0.27, \"end\": 0.31, \"value\": \"C\" },\n    { \"start\": 0.31, \"end\": 0.43, \"value\": \"B\" },\n    { \"start\": 0.43, \"end\": 0.47, \"value\": \"X\" }\n  ]\n}\n";
        assert_eq!(j, expected_json);
        let x = xml(&hi(), ShapeSet::default(), "C:\\Users\\Daniel\\Desktop\\av\\hi\\hi.wav");
        let expected_xml = "<?xml version=\"1.0\" encoding=\"utf-8\"?>\n<rhubarbResult>\n  <metadata>\n    <soundFile>C:\\Users\\Daniel\\Desktop\\av\\hi\\hi.wav</soundFile>\n    <duration>0.47</duration>\n  </metadata>\n  <mouthCues>\n    <mouthCue start=\"0.00\" end=\"0.05\">X</mouthCue>\n    <mouthCue start=\"0.05\" end=\"0.27\">D</mouthCue>\n    <mouthCue start=\"0.27\" end=\"0.31\">C</mouthCue>\n    <mouthCue start=\"0.31\" end=\"0.43\">B</mouthCue>\n    <mouthCue start=\"0.43\" end=\"0.47\">X</mouthCue>\n  </mouthCues>\n</rhubarbResult>\n";
        assert_eq!(x, expected_xml);
        // The JSON parses, and the values are what was written.
        let v: serde_json::Value = serde_json::from_str(&j).unwrap();
        assert_eq!(v["mouthCues"][1]["value"], "D");
        assert_eq!(v["metadata"]["duration"], 0.47);
    }

    fn calibration() -> Calibration {
        let r = crate::Range { low: 0.0, median: 10.0, high: 20.0 };
        Calibration {
            frames: 100,
            ranges: vec![r; MouthFeatures::NAMES.len()],
            closed_gap: 1.0,
            speech_gap_median: 3.0,
            speech_gap_wide: 6.0,
            bilabial_samples: 10,
        }
    }

    fn frames(gaps: &[f64]) -> Vec<MouthFeatures> {
        gaps.iter().map(|&gap| MouthFeatures { gap, width: 10.0, ..MouthFeatures::default() }).collect()
    }

    fn alignment(phones: &[(Phoneme, f64, f64)]) -> Alignment {
        Alignment::new(
            phones
                .iter()
                .map(|&(phoneme, start, end)| triseme_core::PhoneSegment { phoneme, start, end })
                .collect(),
        )
        .unwrap()
    }

    #[test]
    fn cues_follow_the_gap_and_merge_short_ones_but_keep_closures() {
        use Phoneme::*;
        let a =
            alignment(&[(SIL, 0.0, 0.2), (B, 0.2, 0.28), (AA, 0.28, 0.6), (F, 0.6, 0.68), (SIL, 0.68, 0.8)]);
        // 20 frames at 25 fps: rest, a 2-frame closure of B, open wide, one half-open frame
        // inside the AA (shorter than the minimum cue), F with the lip near the teeth, rest.
        let gaps = [
            0.0, 0.0, 0.0, 0.0, 0.0, 0.5, 0.5, 8.0, 8.0, 8.0, 4.0, 8.0, 8.0, 8.0, 8.0, 2.0, 2.0, 0.0, 0.0,
            0.0,
        ];
        let timing = FrameTiming { fps: 25.0, start: 0.0, end: 0.8 };
        let got_cues =
            super::cues(&frames(&gaps), &a, &calibration(), timing, CueOptions::default()).unwrap();
        let got: Vec<(f64, f64, char)> =
            got_cues.iter().map(|c| (c.start, c.end, c.shape.letter())).collect();
        assert_eq!(
            got,
            [(0.0, 0.2, 'X'), (0.2, 0.28, 'A'), (0.28, 0.6, 'D'), (0.6, 0.68, 'G'), (0.68, 0.8, 'X')],
            "the 40 ms C inside the D merges into it"
        );
        // With no minimum the in-between C stays; a 1-frame closure survives any minimum.
        let none = CueOptions { min_cue: 0.0, ..CueOptions::default() };
        let fine = super::cues(&frames(&gaps), &a, &calibration(), timing, none).unwrap();
        assert!(fine.iter().any(|c| c.shape == Shape::C && c.start == 0.4 && c.end == 0.44), "{fine:?}");
        let mut one = gaps;
        one[6] = 8.0;
        let long = CueOptions { min_cue: 0.2, ..CueOptions::default() };
        let merged = super::cues(&frames(&one), &a, &calibration(), timing, long).unwrap();
        assert!(merged.iter().any(|c| c.shape == Shape::A && c.end - c.start < 0.05), "{merged:?}");
        for w in merged.windows(2) {
            assert_eq!(w[0].end, w[1].start);
            assert_ne!(w[0].shape, w[1].shape);
        }
        // Without extended shapes: G → A, X → A.
        let basic = CueOptions { set: "".parse().unwrap(), ..CueOptions::default() };
        let b = super::cues(&frames(&gaps), &a, &calibration(), timing, basic).unwrap();
        assert!(b.iter().all(|c| !matches!(c.shape, Shape::G | Shape::H | Shape::X)), "{b:?}");
        assert!(
            cues(
                &frames(&gaps),
                &a,
                &calibration(),
                FrameTiming { fps: 0.0, ..timing },
                CueOptions::default()
            )
            .is_err()
        );
    }

    #[test]
    fn rounded_lips_are_e_or_f() {
        let cal = calibration();
        let rounded = MouthFeatures { gap: 2.0, width: 2.0, ..MouthFeatures::default() };
        assert_eq!(shape_of(&rounded, Phoneme::UW, &cal), Shape::F);
        assert_eq!(shape_of(&MouthFeatures { gap: 4.0, ..rounded }, Phoneme::AO, &cal), Shape::E);
        let wide = MouthFeatures { gap: 4.0, width: 10.0, ..MouthFeatures::default() };
        assert_eq!(shape_of(&wide, Phoneme::L, &cal), Shape::H);
        assert_eq!(shape_of(&wide, Phoneme::EH, &cal), Shape::C);
        assert_eq!(shape_of(&MouthFeatures { gap: 2.0, ..wide }, Phoneme::S, &cal), Shape::B);
        // A bilabial nearly closed is drawn closed; a wide-open one is not.
        assert_eq!(shape_of(&MouthFeatures { gap: 2.0, ..wide }, Phoneme::M, &cal), Shape::A);
        assert_eq!(shape_of(&MouthFeatures { gap: 7.0, ..wide }, Phoneme::M, &cal), Shape::D);
    }

    #[test]
    fn extended_shapes_fall_back_like_rhubarb() {
        let basic: ShapeSet = "".parse().unwrap();
        assert_eq!(basic.convert(Shape::G), Shape::A);
        assert_eq!(basic.convert(Shape::H), Shape::C);
        assert_eq!(basic.convert(Shape::X), Shape::A);
        let gx: ShapeSet = "gx".parse().unwrap();
        assert_eq!(
            (gx.convert(Shape::G), gx.convert(Shape::H), gx.convert(Shape::X)),
            (Shape::G, Shape::C, Shape::X)
        );
        assert!("GHQ".parse::<ShapeSet>().unwrap_err().to_string().contains("'Q'"));
        // Without X the TSV's final closed mouth is A.
        assert!(tsv(&hi(), basic).ends_with("0.47\tA\n"));
    }
}
