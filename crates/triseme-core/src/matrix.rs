//! Plain row-major matrices and landmark sequences: the data that crosses crate boundaries.
//!
//! These are deliberately not `faer` types: crates that never do linear algebra (formats,
//! substitution, selection, the xtask) then do not compile faer at all. A [`Matrix`] is
//! zero-copy viewable as a faer matrix with `faer::MatRef::from_row_major_slice(m.as_slice(),
//! m.rows(), m.cols())` in the crates that need one.

use serde::{Deserialize, Serialize};

/// Data whose length does not match the shape it was given.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("shape {shape:?} needs {expected} values, got {actual}")]
#[non_exhaustive]
pub struct ShapeError {
    /// The requested shape.
    pub shape: Vec<usize>,
    /// Product of the shape.
    pub expected: usize,
    /// Length of the data.
    pub actual: usize,
}

/// A dense row-major `rows × cols` matrix of `f64`. Rows are samples, columns are features.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Matrix {
    rows: usize,
    cols: usize,
    data: Vec<f64>,
}

impl Matrix {
    /// Wraps row-major `data`; its length must be `rows * cols`.
    pub fn new(rows: usize, cols: usize, data: Vec<f64>) -> Result<Matrix, ShapeError> {
        if rows.checked_mul(cols) != Some(data.len()) {
            return Err(ShapeError {
                shape: vec![rows, cols],
                expected: rows.saturating_mul(cols),
                actual: data.len(),
            });
        }
        Ok(Matrix { rows, cols, data })
    }

    /// A matrix of zeros.
    pub fn zeros(rows: usize, cols: usize) -> Matrix {
        Matrix { rows, cols, data: vec![0.0; rows * cols] }
    }

    /// Builds a matrix from equally long rows.
    ///
    /// # Panics
    /// If the rows differ in length (a programming error, not a data error).
    pub fn from_rows<R: AsRef<[f64]>>(rows: &[R]) -> Matrix {
        let cols = rows.first().map_or(0, |r| r.as_ref().len());
        let mut data = Vec::with_capacity(rows.len() * cols);
        for r in rows {
            assert_eq!(r.as_ref().len(), cols, "Matrix::from_rows: ragged rows");
            data.extend_from_slice(r.as_ref());
        }
        Matrix { rows: rows.len(), cols, data }
    }

    /// Number of rows.
    pub fn rows(&self) -> usize {
        self.rows
    }

    /// Number of columns.
    pub fn cols(&self) -> usize {
        self.cols
    }

    /// Row `i` as a slice.
    pub fn row(&self, i: usize) -> &[f64] {
        &self.data[i * self.cols..(i + 1) * self.cols]
    }

    /// Row `i` as a mutable slice.
    pub fn row_mut(&mut self, i: usize) -> &mut [f64] {
        &mut self.data[i * self.cols..(i + 1) * self.cols]
    }

    /// Element `(i, j)`.
    pub fn get(&self, i: usize, j: usize) -> f64 {
        assert!(j < self.cols, "column {j} out of range for {} columns", self.cols);
        self.data[i * self.cols + j]
    }

    /// Iterates over rows.
    pub fn iter_rows(&self) -> impl ExactSizeIterator<Item = &[f64]> + '_ {
        // `chunks_exact(0)` panics; a matrix with no columns has `rows` empty rows.
        (0..self.rows).map(move |i| self.row(i))
    }

    /// All values, row-major.
    pub fn as_slice(&self) -> &[f64] {
        &self.data
    }

    /// All values, row-major, mutable.
    pub fn as_mut_slice(&mut self) -> &mut [f64] {
        &mut self.data
    }

    /// Consumes the matrix, returning its row-major values.
    pub fn into_vec(self) -> Vec<f64> {
        self.data
    }
}

/// A sequence of `frames × points` 3-D landmarks (`(T, P, 3)` in C order), `f32` like the
/// recorded data. A missing frame (no face found) holds NaN in every coordinate.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LandmarkSeq {
    frames: usize,
    points: usize,
    data: Vec<f32>,
}

impl LandmarkSeq {
    /// Wraps `(T, P, 3)` C-order data; its length must be `frames * points * 3`.
    pub fn new(frames: usize, points: usize, data: Vec<f32>) -> Result<LandmarkSeq, ShapeError> {
        let expected = frames.checked_mul(points).and_then(|n| n.checked_mul(3));
        if expected != Some(data.len()) {
            return Err(ShapeError {
                shape: vec![frames, points, 3],
                expected: expected.unwrap_or(usize::MAX),
                actual: data.len(),
            });
        }
        Ok(LandmarkSeq { frames, points, data })
    }

    /// Number of frames `T`.
    pub fn frames(&self) -> usize {
        self.frames
    }

    /// Number of points `P` per frame.
    pub fn points(&self) -> usize {
        self.points
    }

    /// Frame `t` as `3P` interleaved coordinates `x0 y0 z0 x1 ...`.
    pub fn frame(&self, t: usize) -> &[f32] {
        let n = self.points * 3;
        &self.data[t * n..(t + 1) * n]
    }

    /// Frame `t`, mutable.
    pub fn frame_mut(&mut self, t: usize) -> &mut [f32] {
        let n = self.points * 3;
        &mut self.data[t * n..(t + 1) * n]
    }

    /// Point `p` of frame `t`.
    pub fn point(&self, t: usize, p: usize) -> [f32; 3] {
        let i = (t * self.points + p) * 3;
        [self.data[i], self.data[i + 1], self.data[i + 2]]
    }

    /// True when any coordinate of frame `t` is not finite.
    pub fn is_missing(&self, t: usize) -> bool {
        // Branch-free over each chunk so that it vectorises (frames are almost never missing,
        // so stopping at the first bad value saves nothing).
        self.frame(t).chunks(64).any(|c| c.iter().fold(false, |bad, v| bad | !v.is_finite()))
    }

    /// All values, C order.
    pub fn as_slice(&self) -> &[f32] {
        &self.data
    }

    /// Consumes the sequence, returning its values.
    pub fn into_vec(self) -> Vec<f32> {
        self.data
    }
}
