//! ARKit's 52 face blendshapes, solved per frame from the mouth landmarks, and the Live Link
//! Face CSV layout.
//!
//! The solver is geometric: each mouth and jaw blendshape is a measured feature
//! ([`MouthFeatures`]) mapped onto `[0, 1]` between two of its per-speaker percentiles
//! ([`Calibration`]); see [`solve`] for the definitions. Eyes, brows, cheeks, nose and tongue
//! are not modelled (the synthesis animates the lower face only) and stay 0, as do
//! `mouthDimple*` and `mouthShrug*`.

use std::fmt::Write as _;

use crate::calibration::{Calibration, ramp};
use crate::mouth::{MouthFeatures, MouthFrame};

/// The 52 blendshape names in Apple's spelling (`ARFaceAnchor.BlendShapeLocation` raw values),
/// in the column order of Live Link Face CSV exports.
pub const ARKIT_NAMES: [&str; 52] = [
    "eyeBlinkLeft",
    "eyeLookDownLeft",
    "eyeLookInLeft",
    "eyeLookOutLeft",
    "eyeLookUpLeft",
    "eyeSquintLeft",
    "eyeWideLeft",
    "eyeBlinkRight",
    "eyeLookDownRight",
    "eyeLookInRight",
    "eyeLookOutRight",
    "eyeLookUpRight",
    "eyeSquintRight",
    "eyeWideRight",
    "jawForward",
    "jawRight",
    "jawLeft",
    "jawOpen",
    "mouthClose",
    "mouthFunnel",
    "mouthPucker",
    "mouthRight",
    "mouthLeft",
    "mouthSmileLeft",
    "mouthSmileRight",
    "mouthFrownLeft",
    "mouthFrownRight",
    "mouthDimpleLeft",
    "mouthDimpleRight",
    "mouthStretchLeft",
    "mouthStretchRight",
    "mouthRollLower",
    "mouthRollUpper",
    "mouthShrugLower",
    "mouthShrugUpper",
    "mouthPressLeft",
    "mouthPressRight",
    "mouthLowerDownLeft",
    "mouthLowerDownRight",
    "mouthUpperUpLeft",
    "mouthUpperUpRight",
    "browDownLeft",
    "browDownRight",
    "browInnerUp",
    "browOuterUpLeft",
    "browOuterUpRight",
    "cheekPuff",
    "cheekSquintLeft",
    "cheekSquintRight",
    "noseSneerLeft",
    "noseSneerRight",
    "tongueOut",
];

/// The columns Live Link Face writes after the 52 blendshapes: head and eye rotations.
pub const LIVE_LINK_EXTRA: [&str; 9] = [
    "HeadYaw",
    "HeadPitch",
    "HeadRoll",
    "LeftEyeYaw",
    "LeftEyePitch",
    "LeftEyeRoll",
    "RightEyeYaw",
    "RightEyePitch",
    "RightEyeRoll",
];

/// The index of an ARKit name in [`ARKIT_NAMES`]; also accepts Live Link Face's capitalised
/// spelling (`JawOpen`).
pub fn index_of(name: &str) -> Option<usize> {
    ARKIT_NAMES.iter().position(|n| *n == name).or_else(|| {
        let mut chars = name.chars();
        let first = chars.next()?;
        let lowered: String = first.to_lowercase().chain(chars).collect();
        ARKIT_NAMES.iter().position(|n| *n == lowered)
    })
}

fn idx(name: &str) -> usize {
    index_of(name).expect("an ARKit name")
}

/// Per-frame weights of the 52 blendshapes, each in `[0, 1]`.
#[derive(Debug, Clone, PartialEq)]
pub struct ArkitWeights {
    /// Frames per second.
    pub fps: f64,
    /// Time of the first frame's sample (seconds).
    pub first_time: f64,
    /// One row of 52 weights per frame, in [`ARKIT_NAMES`] order.
    pub frames: Vec<[f32; 52]>,
}

impl ArkitWeights {
    /// The weight track of one blendshape.
    pub fn track(&self, name: &str) -> Option<Vec<f32>> {
        let i = index_of(name)?;
        Some(self.frames.iter().map(|f| f[i]).collect())
    }

    /// Sample time of frame `n`.
    pub fn time(&self, n: usize) -> f64 {
        self.first_time + n as f64 / self.fps
    }
}

/// The weights of one frame. Definitions (`ramp(x, a, b)` maps `a → 0`, `b → 1`, clamped;
/// `lo`/`med`/`hi` are the feature's 2nd/50th/98th percentiles on the corpus):
///
/// | blendshape | definition |
/// |---|---|
/// | `jawOpen` | `ramp(gap, lo, hi)` — the inner-lip opening |
/// | `mouthClose` | `ramp(jaw_drop, lo, hi) − jawOpen`, at least 0: the jaw lowered with the lips kept together |
/// | `mouthFunnel` | `round · ramp(gap, lo, med)` with `round = ramp(width, med, lo)`: narrowed and open |
/// | `mouthPucker` | `½(round + ramp(protrusion, med, hi)) · (1 − ramp(gap, lo, med))`: narrowed or pushed forward, nearly closed |
/// | `mouthSmile{L,R}` | `ramp(corner_up, med, hi)` per side |
/// | `mouthFrown{L,R}` | `ramp(corner_up, med, lo)` per side |
/// | `mouthStretch{L,R}` | `ramp(half_width, med, hi) · (1 − smile)` per side: wider without the smile's raise |
/// | `mouthLowerDown{L,R}` | `ramp(lower_down, med, hi)` per side |
/// | `mouthUpperUp{L,R}` | `ramp(upper_up, med, hi)` per side |
/// | `mouthPress{L,R}` | `(1 − ramp(gap, lo, med)) · ramp(upper + lower thickness, med, lo)`: closed and thinned |
/// | `mouthRollLower` / `Upper` | `ramp(lower / upper thickness, med, lo)` |
/// | `jawForward` | `ramp(jaw_forward, med, hi)` |
/// | `jawLeft` / `jawRight` | `ramp(jaw_shift, med, hi)` / `ramp(jaw_shift, med, lo)` |
/// | `mouthLeft` / `mouthRight` | `ramp(mouth_shift, med, hi)` / `ramp(mouth_shift, med, lo)` |
pub fn solve(frame: &MouthFrame, cal: &Calibration) -> [f32; 52] {
    let f = frame.features();
    weights_of(&f, cal)
}

/// [`solve`] on precomputed features.
pub fn weights_of(f: &MouthFeatures, cal: &Calibration) -> [f32; 52] {
    let r = |name: &str| cal.range(name);
    let mut w = [0.0f64; 52];
    let gap = r("gap");
    let jaw_open = ramp(f.gap, gap.low, gap.high);
    let nearly_open = ramp(f.gap, gap.low, gap.median);
    w[idx("jawOpen")] = jaw_open;
    let jaw = r("jaw_drop");
    w[idx("mouthClose")] = (ramp(f.jaw_drop, jaw.low, jaw.high) - jaw_open).max(0.0);
    let width = r("width");
    let round = ramp(f.width, width.median, width.low);
    w[idx("mouthFunnel")] = round * nearly_open;
    let prot = r("protrusion");
    w[idx("mouthPucker")] = 0.5 * (round + ramp(f.protrusion, prot.median, prot.high)) * (1.0 - nearly_open);
    let sides = [
        ("Left", f.corner_up_left, f.half_width_left, f.lower_down_left, f.upper_up_left),
        ("Right", f.corner_up_right, f.half_width_right, f.lower_down_right, f.upper_up_right),
    ];
    for (side, up, half, lower, upper) in sides {
        let lc = side.to_ascii_lowercase();
        let ru = r(&format!("corner_up_{lc}"));
        let smile = ramp(up, ru.median, ru.high);
        w[idx(&format!("mouthSmile{side}"))] = smile;
        w[idx(&format!("mouthFrown{side}"))] = ramp(up, ru.median, ru.low);
        let rh = r(&format!("half_width_{lc}"));
        w[idx(&format!("mouthStretch{side}"))] = ramp(half, rh.median, rh.high) * (1.0 - smile);
        let rl = r(&format!("lower_down_{lc}"));
        w[idx(&format!("mouthLowerDown{side}"))] = ramp(lower, rl.median, rl.high);
        let rp = r(&format!("upper_up_{lc}"));
        w[idx(&format!("mouthUpperUp{side}"))] = ramp(upper, rp.median, rp.high);
    }
    let (ut, lt) = (r("upper_thickness"), r("lower_thickness"));
    let thick = f.upper_thickness + f.lower_thickness;
    let press = (1.0 - nearly_open) * ramp(thick, ut.median + lt.median, ut.low + lt.low);
    w[idx("mouthPressLeft")] = press;
    w[idx("mouthPressRight")] = press;
    w[idx("mouthRollLower")] = ramp(f.lower_thickness, lt.median, lt.low);
    w[idx("mouthRollUpper")] = ramp(f.upper_thickness, ut.median, ut.low);
    let jf = r("jaw_forward");
    w[idx("jawForward")] = ramp(f.jaw_forward, jf.median, jf.high);
    let js = r("jaw_shift");
    w[idx("jawLeft")] = ramp(f.jaw_shift, js.median, js.high);
    w[idx("jawRight")] = ramp(f.jaw_shift, js.median, js.low);
    let ms = r("mouth_shift");
    w[idx("mouthLeft")] = ramp(f.mouth_shift, ms.median, ms.high);
    w[idx("mouthRight")] = ramp(f.mouth_shift, ms.median, ms.low);
    w.map(|v| if v.is_finite() { v.clamp(0.0, 1.0) as f32 } else { 0.0 })
}

/// Solves every frame.
pub fn solve_all(frames: &[MouthFrame], cal: &Calibration, fps: f64, first_time: f64) -> ArkitWeights {
    ArkitWeights { fps, first_time, frames: frames.iter().map(|m| solve(m, cal)).collect() }
}

/// Live Link Face's capitalised spelling of an ARKit name (`jawOpen` → `JawOpen`).
pub fn live_link_name(name: &str) -> String {
    let mut chars = name.chars();
    chars.next().map(|c| c.to_uppercase().chain(chars).collect()).unwrap_or_default()
}

/// The header line of a Live Link Face CSV export (without the line break): `Timecode`,
/// `BlendShapeCount`, the 52 blendshapes capitalised, then the 9 head and eye rotations.
pub fn live_link_header() -> String {
    let mut cols = vec!["Timecode".to_owned(), "BlendShapeCount".to_owned()];
    cols.extend(ARKIT_NAMES.iter().map(|n| live_link_name(n)));
    cols.extend(LIVE_LINK_EXTRA.iter().map(|s| (*s).to_owned()));
    cols.join(",")
}

/// Live Link Face's timecode `HH:MM:SS:FF.fff` of time `t` (seconds) at `fps`: the frame
/// within the second, then the fraction of a frame in thousandths.
pub fn timecode(t: f64, fps: f64) -> String {
    let t = t.max(0.0);
    let frames_total = t * fps;
    let whole_seconds = t.floor();
    let frame_in_second = ((t - whole_seconds) * fps).floor();
    let sub = frames_total - frames_total.floor();
    let s = whole_seconds as u64;
    format!(
        "{:02}:{:02}:{:02}:{:02}.{:03}",
        s / 3600,
        (s / 60) % 60,
        s % 60,
        frame_in_second as u64,
        ((sub * 1000.0).round() as u64).min(999)
    )
}

/// The weights as a Live Link Face CSV (header, then one row per frame; head and eye rotations
/// 0; `BlendShapeCount` 61 like the app, which counts the rotations too).
pub fn live_link_csv(weights: &ArkitWeights) -> String {
    let mut out = live_link_header();
    out.push('\n');
    let count = ARKIT_NAMES.len() + LIVE_LINK_EXTRA.len();
    for (n, row) in weights.frames.iter().enumerate() {
        out.push_str(&timecode(weights.time(n), weights.fps));
        let _ = write!(out, ",{count}");
        for v in row {
            let _ = write!(out, ",{v:.6}");
        }
        for _ in LIVE_LINK_EXTRA {
            out.push_str(",0.000000");
        }
        out.push('\n');
    }
    out
}
