//! Reconstruction: model coefficients → region vertices → the full face.
//!
//! The linear model (PCA in the paper, fitted on the region around the mouth "to cancel the
//! influence of eye movements") describes only the region's points. [`reconstruct`] maps each
//! frame's coefficients through a [`LinearBasis`] to the region's `3·|region|` coordinates
//! (interleaved `x y z`, in the order of [`FaceLayout::region`]), writes them at those point
//! indices of the full face, and leaves every other point at the mean face.

use triseme_core::{LandmarkSeq, LinearBasis, Matrix};

use crate::AnimationError;

/// Where the modelled region sits in the full face.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FaceLayout<'a> {
    /// The mean full-face shape, `3P` interleaved coordinates (`P` points).
    pub mean_face: &'a [f32],
    /// The region's point indices into the full face, in the basis's order, without repeats.
    pub region: &'a [usize],
}

impl FaceLayout<'_> {
    /// Number of points `P` of the full face.
    pub fn points(&self) -> usize {
        self.mean_face.len() / 3
    }

    /// Checks the mean face (a positive multiple of 3 values, all finite) and the region
    /// (every index below `P`, none repeated).
    pub fn validate(&self) -> Result<(), AnimationError> {
        let len = self.mean_face.len();
        if len == 0 || !len.is_multiple_of(3) {
            return Err(AnimationError::MeanFaceLength { len });
        }
        if let Some((i, &v)) = self.mean_face.iter().enumerate().find(|(_, v)| !v.is_finite()) {
            return Err(AnimationError::NonFinite {
                what: "mean face",
                frame: 0,
                column: i,
                value: v as f64,
            });
        }
        let points = self.points();
        let mut seen = vec![usize::MAX; points];
        for (entry, &point) in self.region.iter().enumerate() {
            if point >= points {
                return Err(AnimationError::RegionPoint { entry, point, points });
            }
            if seen[point] != usize::MAX {
                return Err(AnimationError::DuplicateRegionPoint {
                    point,
                    first: seen[point],
                    second: entry,
                });
            }
            seen[point] = entry;
        }
        Ok(())
    }
}

/// The full-face landmark sequence of `coefficients` (`T × k`, one row per frame): region
/// points from `basis.reconstruct(row)`, all other points at `face.mean_face`. Coefficients
/// must be finite and of the basis's dimension `k` (the facade pairs them); a basis output of
/// the wrong length or a non-finite vertex is an error.
pub fn reconstruct<B: LinearBasis + ?Sized>(
    coefficients: &Matrix,
    basis: &B,
    face: &FaceLayout<'_>,
) -> Result<LandmarkSeq, AnimationError> {
    face.validate()?;
    let cols = coefficients.cols().max(1);
    if let Some((i, &value)) = coefficients.as_slice().iter().enumerate().find(|(_, v)| !v.is_finite()) {
        return Err(AnimationError::NonFinite {
            what: "coefficients to reconstruct",
            frame: i / cols,
            column: i % cols,
            value,
        });
    }
    let frames = coefficients.rows();
    let width = face.mean_face.len();
    let mut data = Vec::with_capacity(frames * width);
    // All rows at once (a basis may read its components once per block of rows); an error of
    // the basis names the first frame, as every row has the same shape.
    let all = basis
        .reconstruct_rows(coefficients)
        .map_err(|e| AnimationError::Basis { frame: 0, reason: e.to_string() })?;
    let expected = 3 * face.region.len();
    if all.len() != frames * expected {
        return Err(AnimationError::BasisOutput { frame: 0, expected, actual: all.len() / frames.max(1) });
    }
    for frame in 0..frames {
        let region = &all[frame * expected..(frame + 1) * expected];
        let start = data.len();
        data.extend_from_slice(face.mean_face);
        let out = &mut data[start..];
        for (xyz, &point) in region.chunks_exact(3).zip(face.region) {
            for (axis, &v) in xyz.iter().enumerate() {
                let v32 = v as f32;
                if !v32.is_finite() {
                    return Err(AnimationError::NonFinite {
                        what: "reconstructed vertices",
                        frame,
                        column: 3 * point + axis,
                        value: v,
                    });
                }
                out[3 * point + axis] = v32;
            }
        }
    }
    Ok(LandmarkSeq::new(frames, face.points(), data).expect("frames × points × 3 values by construction"))
}
