//! Named landmark index sets ("region masks") for the MediaPipe FaceMesh topology (468 points).
//!
//! All four sets are 0-based FaceMesh landmark indices, left-right symmetric (checked against
//! the mirror pairs of MediaPipe's canonical face model), and come from the data README of the
//! GRID speaker-s1 release (`shared/data/grid-s1/README.md`):
//!
//! | name | points | what |
//! |---|---|---|
//! | `stable` | 19 | forehead, nose bridge and eye corners: the head-pose alignment set |
//! | `lips9` | 9 | the paper's nine lip points (§3): mouth corners, outer lip either side of the midline, inner-lip midline, lower outer-lip midline |
//! | `lips` | 40 | MediaPipe's `FACEMESH_LIPS` (outer and inner lip contours) |
//! | `lower_face` | 211 | every landmark below the nose tip in the mean shape, plus 439 for symmetry: the region the face PCA models (paper §2) |
//!
//! `lips9 ⊂ lips ⊂ lower_face`, and `stable` shares no landmark with `lower_face`.

use serde::{Deserialize, Serialize};

use crate::RegistrationError;

/// The 19 stable landmarks in the README's order: forehead 151, 9, 8, 108/337, 69/299; nose bridge
/// 168, 6, 197, 195, 193/417, 122/351; eye corners 33/133 and 362/263.
pub const STABLE_INDICES: &[usize] =
    &[151, 9, 8, 108, 337, 69, 299, 168, 6, 197, 195, 193, 417, 122, 351, 33, 133, 362, 263];
/// `FACEMESH_LIPS`: the 40 landmarks of the outer and inner lip contours, ascending.
pub const LIPS_INDICES: &[usize] = &[
    0, 13, 14, 17, 37, 39, 40, 61, 78, 80, 81, 82, 84, 87, 88, 91, 95, 146, 178, 181, 185, 191, 267, 269,
    270, 291, 308, 310, 311, 312, 314, 317, 318, 321, 324, 375, 402, 405, 409, 415,
];
/// The 211 lower-face landmarks (below the nose tip, plus 439), ascending.
pub const LOWER_FACE_INDICES: &[usize] = &[
    0, 2, 11, 12, 13, 14, 15, 16, 17, 18, 19, 20, 32, 37, 38, 39, 40, 41, 42, 43, 57, 58, 59, 60, 61, 62, 64,
    72, 73, 74, 75, 76, 77, 78, 80, 81, 82, 83, 84, 85, 86, 87, 88, 89, 90, 91, 92, 94, 95, 96, 97, 98, 99,
    106, 125, 132, 135, 136, 138, 140, 141, 146, 147, 148, 149, 150, 152, 164, 165, 166, 167, 169, 170, 171,
    172, 175, 176, 177, 178, 179, 180, 181, 182, 183, 184, 185, 186, 187, 191, 192, 194, 199, 200, 201, 202,
    203, 204, 205, 206, 207, 208, 210, 211, 212, 213, 214, 215, 216, 219, 235, 238, 240, 241, 242, 250, 262,
    267, 268, 269, 270, 271, 272, 273, 287, 288, 289, 290, 291, 292, 294, 302, 303, 304, 305, 306, 307, 308,
    310, 311, 312, 313, 314, 315, 316, 317, 318, 319, 320, 321, 322, 324, 325, 326, 327, 328, 335, 354, 361,
    364, 365, 367, 369, 370, 375, 376, 377, 378, 379, 391, 392, 393, 394, 395, 396, 397, 400, 401, 402, 403,
    404, 405, 406, 407, 408, 409, 410, 411, 415, 416, 418, 421, 422, 423, 424, 425, 426, 427, 428, 430, 431,
    432, 433, 434, 435, 436, 439, 455, 458, 460, 461, 462,
];

/// The paper's nine lip points: corners 61/291, upper outer lip 37/267, lower outer lip 84/314,
/// inner-lip midline 13 (upper) and 14 (lower), lower outer-lip midline 17.
pub const LIPS9_INDICES: &[usize] = &[61, 291, 37, 267, 84, 314, 13, 14, 17];

/// A named, documented landmark index set.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Region {
    /// The name used in configuration files (`stable`, `lips9`, `lips`, `lower_face`).
    pub name: &'static str,
    /// One line saying what the set covers.
    pub description: &'static str,
    /// 0-based landmark indices; the order is the order of [`Region::gather`]'s output.
    pub indices: &'static [usize],
}

/// The head-pose alignment set (19 points).
pub const STABLE: Region = Region {
    name: "stable",
    description: "forehead, nose bridge and eye corners, for head-pose alignment",
    indices: STABLE_INDICES,
};

/// The paper's nine lip points (27-D lip vectors).
pub const LIPS9: Region = Region {
    name: "lips9",
    description: "the paper's nine lip points (27-D lip vectors)",
    indices: LIPS9_INDICES,
};

/// `FACEMESH_LIPS` (40 points).
pub const LIPS: Region = Region {
    name: "lips",
    description: "FACEMESH_LIPS, outer and inner lip contours",
    indices: LIPS_INDICES,
};

/// The lower face / mouth region of the face PCA (211 points).
pub const LOWER_FACE: Region = Region {
    name: "lower_face",
    description: "every landmark below the nose tip, plus 439: the face PCA region",
    indices: LOWER_FACE_INDICES,
};

/// Every built-in region, in the order of the table in the module docs.
pub const ALL: [Region; 4] = [STABLE, LIPS9, LIPS, LOWER_FACE];

/// Looks a built-in region up by its name (as written in a configuration file).
pub fn by_name(name: &str) -> Result<Region, RegistrationError> {
    ALL.iter()
        .copied()
        .find(|r| r.name == name)
        .ok_or_else(|| RegistrationError::UnknownRegion { name: name.into() })
}

impl Region {
    /// Number of landmarks in the set.
    pub fn len(&self) -> usize {
        self.indices.len()
    }

    /// True when the set is empty (no built-in region is).
    pub fn is_empty(&self) -> bool {
        self.indices.is_empty()
    }

    /// Checks that every index is below `points` and appears once.
    pub fn validate(&self, points: usize) -> Result<(), RegistrationError> {
        validate_indices(self.name, self.indices, points)
    }

    /// The region's coordinates of one frame (`3P` interleaved values), as `3·len` values
    /// `x y z` per landmark in index order.
    ///
    /// # Panics
    /// If an index is out of range for `frame` (call [`Region::validate`] first).
    pub fn gather(&self, frame: &[f32]) -> Vec<f64> {
        let mut out = Vec::with_capacity(3 * self.indices.len());
        self.gather_into(frame, &mut out);
        out
    }

    /// Like [`Region::gather`], appending to `out` (so a caller can reuse one buffer).
    ///
    /// # Panics
    /// If an index is out of range for `frame`.
    pub fn gather_into(&self, frame: &[f32], out: &mut Vec<f64>) {
        for &i in self.indices {
            out.extend(frame[3 * i..3 * i + 3].iter().map(|&v| f64::from(v)));
        }
    }
}

/// An index set chosen by name in a configuration file: a built-in region or an explicit list.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum RegionSpec {
    /// A built-in region's name.
    Named(String),
    /// Explicit 0-based landmark indices.
    Indices(Vec<usize>),
}

impl RegionSpec {
    /// The indices this spec stands for, checked against `points`.
    pub fn resolve(&self, points: usize) -> Result<Vec<usize>, RegistrationError> {
        match self {
            RegionSpec::Named(name) => {
                let region = by_name(name)?;
                region.validate(points)?;
                Ok(region.indices.to_vec())
            }
            RegionSpec::Indices(indices) => {
                validate_indices("custom", indices, points)?;
                Ok(indices.clone())
            }
        }
    }
}

/// Checks that every index of the set called `name` is below `points` and appears once.
pub fn validate_indices(name: &str, indices: &[usize], points: usize) -> Result<(), RegistrationError> {
    let mut seen = vec![false; points];
    for &index in indices {
        if index >= points {
            return Err(RegistrationError::IndexOutOfRange { region: name.into(), index, points });
        }
        if std::mem::replace(&mut seen[index], true) {
            return Err(RegistrationError::DuplicateIndex { region: name.into(), index });
        }
    }
    Ok(())
}
