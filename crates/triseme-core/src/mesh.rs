//! Mesh topology helpers shared by the `.glb` exporter and the preview renderer: the landmark
//! sets of MediaPipe FaceMesh's openings and dropping the triangles that close them.

/// Landmark index sets of the MediaPipe FaceMesh topology (468 landmarks, 0-based).
///
/// The canonical face model closes the mouth and the eyes with 46 triangles: 18 with all three
/// corners on the inner-lip contour and 14 inside each eye contour. Dropping the triangles whose
/// corners all lie in [`OPENINGS`](mediapipe::OPENINGS) ([`drop_triangles_within`]) lets the
/// mouth open in a preview and in a `.glb`.
pub mod mediapipe {
    /// Inner-lip contour, in contour order.
    pub const INNER_LIP: [usize; 20] =
        [78, 95, 88, 178, 87, 14, 317, 402, 318, 324, 308, 415, 310, 311, 312, 13, 82, 81, 80, 191];

    /// The subject's right eye contour (on the image's left), `FACEMESH_RIGHT_EYE`.
    pub const RIGHT_EYE: [usize; 16] =
        [33, 7, 163, 144, 145, 153, 154, 155, 133, 173, 157, 158, 159, 160, 161, 246];

    /// The subject's left eye contour, `FACEMESH_LEFT_EYE`.
    pub const LEFT_EYE: [usize; 16] =
        [263, 249, 390, 373, 374, 380, 381, 382, 362, 398, 384, 385, 386, 387, 388, 466];

    /// The three opening contours together: inner lip, right eye, left eye.
    pub const OPENINGS: [usize; 52] = {
        let mut out = [0; 52];
        let mut i = 0;
        while i < 20 {
            out[i] = INNER_LIP[i];
            i += 1;
        }
        while i < 36 {
            out[i] = RIGHT_EYE[i - 20];
            i += 1;
        }
        while i < 52 {
            out[i] = LEFT_EYE[i - 36];
            i += 1;
        }
        out
    };
}

/// The triangles not dropped by `drop_within` (those with a corner outside the set), in order.
pub fn drop_triangles_within(triangles: &[[usize; 3]], drop_within: &[usize]) -> Vec<[usize; 3]> {
    let max = drop_within.iter().copied().max().map_or(0, |m| m + 1);
    let mut mask = vec![false; max];
    for &i in drop_within {
        mask[i] = true;
    }
    let inside = |i: usize| mask.get(i).copied().unwrap_or(false);
    triangles.iter().copied().filter(|t| !t.iter().all(|&i| inside(i))).collect()
}
