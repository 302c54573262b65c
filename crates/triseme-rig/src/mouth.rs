//! The mouth geometry every output here is measured on: a few MediaPipe FaceMesh landmarks in
//! the model's aligned reference frame (pixel-like units, `x` to the image right, `y` down,
//! smaller `z` nearer the camera).
//!
//! | landmark | where |
//! |---|---|
//! | 13 / 14 | inner-lip midline, upper / lower (the lip gap) |
//! | 0 / 17 | outer-lip midline, upper / lower |
//! | 61 / 291 | mouth corners, image left (the speaker's right) / image right (the speaker's left) |
//! | 37 / 267 | upper outer lip beside the midline, speaker's right / left |
//! | 84 / 314 | lower outer lip beside the midline, speaker's right / left |
//! | 152 | chin |
//! | 1 | nose tip (outside the face PCA region, so it stays put in the aligned frame) |
//!
//! A frontal, non-mirrored video shows the speaker's left on the image right, so the ARKit
//! `…Left` shapes (the speaker's left) are measured on 291, 267 and 314.

use serde::{Deserialize, Serialize};

/// The FaceMesh landmarks that [`MouthFrame`] holds, in its field order.
pub const LANDMARKS: [usize; 11] = [13, 14, 0, 17, 61, 291, 37, 267, 84, 314, 152];
/// The nose tip, the reference point of the chin and whole-mouth features.
pub const NOSE_TIP: usize = 1;
/// Landmarks a frame must have (FaceMesh without irises).
pub const FACEMESH_POINTS: usize = 468;

/// The mouth landmarks of one frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MouthFrame {
    /// Positions of [`LANDMARKS`], in that order.
    pub lips: [[f64; 3]; 11],
    /// Position of the nose tip ([`NOSE_TIP`]).
    pub nose: [f64; 3],
}

impl MouthFrame {
    /// The mouth landmarks of a frame given by a point lookup (FaceMesh indices).
    pub fn from_lookup(point: impl Fn(usize) -> [f64; 3]) -> MouthFrame {
        MouthFrame { lips: LANDMARKS.map(&point), nose: point(NOSE_TIP) }
    }

    /// The mouth landmarks of a flat `3P` frame (`x y z` per landmark) with `P ≥ 468`.
    pub fn from_flat(frame: &[f32]) -> Option<MouthFrame> {
        if frame.len() < 3 * FACEMESH_POINTS {
            return None;
        }
        Some(MouthFrame::from_lookup(|i| {
            [f64::from(frame[3 * i]), f64::from(frame[3 * i + 1]), f64::from(frame[3 * i + 2])]
        }))
    }

    fn p(&self, landmark: usize) -> [f64; 3] {
        let k = LANDMARKS.iter().position(|&l| l == landmark).expect("a landmark of LANDMARKS");
        self.lips[k]
    }

    /// The geometric features of this frame.
    pub fn features(&self) -> MouthFeatures {
        let (p13, p14, p0, p17) = (self.p(13), self.p(14), self.p(0), self.p(17));
        let (p61, p291, p37, p267) = (self.p(61), self.p(291), self.p(37), self.p(267));
        let (p84, p314, p152, nose) = (self.p(84), self.p(314), self.p(152), self.nose);
        let mid_x = 0.5 * (p0[0] + p17[0]);
        let mid_y = 0.5 * (p13[1] + p14[1]);
        MouthFeatures {
            gap: p14[1] - p13[1],
            width: p291[0] - p61[0],
            half_width_right: mid_x - p61[0],
            half_width_left: p291[0] - mid_x,
            corner_up_right: mid_y - p61[1],
            corner_up_left: mid_y - p291[1],
            protrusion: 0.5 * (p61[2] + p291[2]) - 0.5 * (p0[2] + p17[2]),
            jaw_drop: p152[1] - nose[1],
            jaw_forward: nose[2] - p152[2],
            jaw_shift: p152[0] - nose[0],
            mouth_shift: mid_x - nose[0],
            upper_up_right: nose[1] - p37[1],
            upper_up_left: nose[1] - p267[1],
            lower_down_right: p84[1] - p152[1],
            lower_down_left: p314[1] - p152[1],
            upper_thickness: p13[1] - p0[1],
            lower_thickness: p17[1] - p14[1],
        }
    }
}

/// Geometric features of one frame (aligned-frame units; signs chosen so that larger means
/// more of what the name says).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct MouthFeatures {
    /// Inner-lip opening `y14 − y13` (the lip gap; |p13 − p14| on an upright face).
    pub gap: f64,
    /// Mouth width, corner to corner (`x291 − x61`).
    pub width: f64,
    /// Speaker's right corner to the lip midline.
    pub half_width_right: f64,
    /// Speaker's left corner to the lip midline.
    pub half_width_left: f64,
    /// Height of the speaker's right corner above the lip centre.
    pub corner_up_right: f64,
    /// Height of the speaker's left corner above the lip centre.
    pub corner_up_left: f64,
    /// How far the lip midline stands in front of the corners.
    pub protrusion: f64,
    /// Chin below the nose tip.
    pub jaw_drop: f64,
    /// Chin in front of the nose tip (depth).
    pub jaw_forward: f64,
    /// Chin to the image right of the nose tip (towards the speaker's left).
    pub jaw_shift: f64,
    /// Lip midline to the image right of the nose tip.
    pub mouth_shift: f64,
    /// Upper lip (speaker's right) raised towards the nose.
    pub upper_up_right: f64,
    /// Upper lip (speaker's left) raised towards the nose.
    pub upper_up_left: f64,
    /// Lower lip (speaker's right) lowered towards the chin.
    pub lower_down_right: f64,
    /// Lower lip (speaker's left) lowered towards the chin.
    pub lower_down_left: f64,
    /// Upper-lip height, outer to inner midline (`y13 − y0`): small when the lip rolls in.
    pub upper_thickness: f64,
    /// Lower-lip height, inner to outer midline (`y17 − y14`).
    pub lower_thickness: f64,
}

impl MouthFeatures {
    /// The features' names, in [`MouthFeatures::values`] order.
    pub const NAMES: [&'static str; 17] = [
        "gap",
        "width",
        "half_width_right",
        "half_width_left",
        "corner_up_right",
        "corner_up_left",
        "protrusion",
        "jaw_drop",
        "jaw_forward",
        "jaw_shift",
        "mouth_shift",
        "upper_up_right",
        "upper_up_left",
        "lower_down_right",
        "lower_down_left",
        "upper_thickness",
        "lower_thickness",
    ];

    /// The features as an array, in [`MouthFeatures::NAMES`] order.
    pub fn values(&self) -> [f64; 17] {
        [
            self.gap,
            self.width,
            self.half_width_right,
            self.half_width_left,
            self.corner_up_right,
            self.corner_up_left,
            self.protrusion,
            self.jaw_drop,
            self.jaw_forward,
            self.jaw_shift,
            self.mouth_shift,
            self.upper_up_right,
            self.upper_up_left,
            self.lower_down_right,
            self.lower_down_left,
            self.upper_thickness,
            self.lower_thickness,
        ]
    }
}
