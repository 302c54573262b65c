//! Filling runs of missing frames in aligned space.
//!
//! * An **interior** run (valid frames on both sides) of at most `max_gap` frames is filled by
//!   linear interpolation between the two neighbouring valid frames.
//! * A **leading** or **trailing** run (valid frames on one side only) of at most `max_edge_gap`
//!   frames holds the nearest valid frame (there is nothing to interpolate towards, and
//!   extrapolating a motion would invent one).
//! * Any longer run is left NaN and reported as unfilled.

/// Which missing frames were filled and which were not, both ascending.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub(crate) struct GapReport {
    pub filled: Vec<usize>,
    pub unfilled: Vec<usize>,
}

/// Fills runs of invalid frames in `data` (`valid.len()` frames of `frame_len` values each).
///
/// Needs at least one valid frame (checked by the caller).
pub(crate) fn fill_gaps(
    data: &mut [f32],
    frame_len: usize,
    valid: &[bool],
    max_gap: usize,
    max_edge_gap: usize,
) -> GapReport {
    assert_eq!(data.len(), frame_len * valid.len(), "fill_gaps: data does not match the frame count");
    let n = valid.len();
    let mut report = GapReport::default();
    let mut t = 0;
    while t < n {
        if valid[t] {
            t += 1;
            continue;
        }
        let start = t;
        while t < n && !valid[t] {
            t += 1;
        }
        let end = t; // the run is start..end
        let len = end - start;
        let before = start.checked_sub(1);
        let after = (end < n).then_some(end);
        let frames = start..end;
        match (before, after) {
            (Some(a), Some(b)) if len <= max_gap => {
                for f in frames.clone() {
                    let w = (f - a) as f64 / (b - a) as f64;
                    for k in 0..frame_len {
                        let va = f64::from(data[a * frame_len + k]);
                        let vb = f64::from(data[b * frame_len + k]);
                        data[f * frame_len + k] = ((1.0 - w) * va + w * vb) as f32;
                    }
                }
                report.filled.extend(frames);
            }
            (Some(src), None) | (None, Some(src)) if len <= max_edge_gap => {
                for f in frames.clone() {
                    data.copy_within(src * frame_len..(src + 1) * frame_len, f * frame_len);
                }
                report.filled.extend(frames);
            }
            _ => report.unfilled.extend(frames),
        }
    }
    report
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn interior_edges_and_long_runs() {
        // One value per frame; NaN marks missing frames.
        let nan = f32::NAN;
        let mut data = vec![nan, nan, 1.0, nan, nan, nan, 5.0, nan, nan, nan, nan, 0.0, nan];
        let valid: Vec<bool> = data.iter().map(|v| v.is_finite()).collect();
        let r = fill_gaps(&mut data, 1, &valid, 3, 2);
        assert_eq!(r.filled, vec![0, 1, 3, 4, 5, 12]);
        assert_eq!(r.unfilled, vec![7, 8, 9, 10]);
        assert_eq!(&data[..7], &[1.0, 1.0, 1.0, 2.0, 3.0, 4.0, 5.0]);
        assert!(data[7..11].iter().all(|v| v.is_nan()));
        assert_eq!(data[12], 0.0);
    }

    #[test]
    fn zero_limits_fill_nothing() {
        let mut data = vec![f32::NAN, 2.0, f32::NAN, 4.0, f32::NAN];
        let valid: Vec<bool> = data.iter().map(|v| v.is_finite()).collect();
        let r = fill_gaps(&mut data, 1, &valid, 0, 0);
        assert!(r.filled.is_empty());
        assert_eq!(r.unfilled, vec![0, 2, 4]);
    }
}
