//! Timed phone segments and the validated [`Alignment`] built from them.

use serde::{Deserialize, Serialize};

use crate::Phoneme;

/// Two boundaries closer than this (in seconds) are the same boundary. File formats round
/// times (TextGrids written by aligners use 3 decimals; HTK uses 100 ns units), so exact float
/// equality would reject valid files.
pub const BOUNDARY_TOLERANCE: f64 = 1e-6;

/// One phone with its time span `[start, end)` in seconds.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PhoneSegment {
    /// The phoneme heard in this span.
    pub phoneme: Phoneme,
    /// Start time in seconds.
    pub start: f64,
    /// End time in seconds (exclusive).
    pub end: f64,
}

impl PhoneSegment {
    /// Duration in seconds.
    pub fn duration(&self) -> f64 {
        self.end - self.start
    }
}

/// One word with its time span, as in a TextGrid `words` tier. An empty word is a pause.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct WordSegment {
    /// The word as written in the source (not normalised).
    pub word: String,
    /// Start time in seconds.
    pub start: f64,
    /// End time in seconds (exclusive).
    pub end: f64,
}

/// Why a list of segments is not a valid alignment. The `index` fields are 0-based; messages
/// count segments from 1, as people do.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum AlignmentError {
    /// No segments at all.
    #[error("alignment has no segments")]
    Empty,
    /// A time is NaN or infinite.
    #[error("segment {} ({phoneme}): time {value} is not finite", index + 1)]
    NonFinite {
        /// Segment index.
        index: usize,
        /// Its phoneme.
        phoneme: Phoneme,
        /// The offending value.
        value: f64,
    },
    /// A time is below zero.
    #[error("segment {} ({phoneme}): time {value} is negative", index + 1)]
    Negative {
        /// Segment index.
        index: usize,
        /// Its phoneme.
        phoneme: Phoneme,
        /// The offending value.
        value: f64,
    },
    /// `end <= start`.
    #[error("segment {} ({phoneme}): end {end} is not after start {start}", index + 1)]
    NotIncreasing {
        /// Segment index.
        index: usize,
        /// Its phoneme.
        phoneme: Phoneme,
        /// Start time.
        start: f64,
        /// End time.
        end: f64,
    },
    /// The segment starts before the previous one ended.
    #[error(
        "segment {} ({phoneme}) starts at {start}, before the previous segment ends at {previous_end} (overlapping or unsorted)",
        index + 1
    )]
    Overlap {
        /// Segment index.
        index: usize,
        /// Its phoneme.
        phoneme: Phoneme,
        /// Its start time.
        start: f64,
        /// End of the previous segment.
        previous_end: f64,
    },
    /// There is a gap between this segment and the previous one.
    #[error(
        "segment {} ({phoneme}) starts at {start}, leaving a gap after the previous segment ends at {previous_end}",
        index + 1
    )]
    Gap {
        /// Segment index.
        index: usize,
        /// Its phoneme.
        phoneme: Phoneme,
        /// Its start time.
        start: f64,
        /// End of the previous segment.
        previous_end: f64,
    },
}

/// A phone alignment that has been checked: non-empty, every time finite and ≥ 0, every
/// segment of positive length, sorted, non-overlapping and covering `[start(), end()]`
/// without gaps (boundaries within [`BOUNDARY_TOLERANCE`] are snapped together).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Alignment {
    segments: Vec<PhoneSegment>,
}

impl Alignment {
    /// Validates `segments` (see the type's invariants).
    pub fn new(segments: Vec<PhoneSegment>) -> Result<Alignment, AlignmentError> {
        Self::build(segments, false)
    }

    /// Like [`Alignment::new`], but a gap between two segments is filled with a `SIL`
    /// segment instead of being an error (HTK label files may leave gaps).
    pub fn with_gaps_as_silence(segments: Vec<PhoneSegment>) -> Result<Alignment, AlignmentError> {
        Self::build(segments, true)
    }

    fn build(segments: Vec<PhoneSegment>, fill_gaps: bool) -> Result<Alignment, AlignmentError> {
        if segments.is_empty() {
            return Err(AlignmentError::Empty);
        }
        let mut out: Vec<PhoneSegment> = Vec::with_capacity(segments.len());
        for (index, seg) in segments.into_iter().enumerate() {
            let phoneme = seg.phoneme;
            for value in [seg.start, seg.end] {
                if !value.is_finite() {
                    return Err(AlignmentError::NonFinite { index, phoneme, value });
                }
                if value < 0.0 {
                    return Err(AlignmentError::Negative { index, phoneme, value });
                }
            }
            if seg.end - seg.start <= BOUNDARY_TOLERANCE {
                return Err(AlignmentError::NotIncreasing { index, phoneme, start: seg.start, end: seg.end });
            }
            let mut seg = seg;
            if let Some(prev) = out.last() {
                let previous_end = prev.end;
                let delta = seg.start - previous_end;
                if delta < -BOUNDARY_TOLERANCE {
                    return Err(AlignmentError::Overlap { index, phoneme, start: seg.start, previous_end });
                }
                if delta > BOUNDARY_TOLERANCE {
                    if !fill_gaps {
                        return Err(AlignmentError::Gap { index, phoneme, start: seg.start, previous_end });
                    }
                    out.push(PhoneSegment { phoneme: Phoneme::SIL, start: previous_end, end: seg.start });
                } else {
                    seg.start = previous_end;
                    // Snapping may shorten it below the tolerance: then it is not a segment
                    // (and a written copy would not read back).
                    if seg.end - seg.start <= BOUNDARY_TOLERANCE {
                        return Err(AlignmentError::NotIncreasing {
                            index,
                            phoneme,
                            start: seg.start,
                            end: seg.end,
                        });
                    }
                }
            }
            out.push(seg);
        }
        Ok(Alignment { segments: out })
    }

    /// The segments in time order.
    pub fn segments(&self) -> &[PhoneSegment] {
        &self.segments
    }

    /// Number of segments (never 0).
    pub fn len(&self) -> usize {
        self.segments.len()
    }

    /// Always false: an alignment has at least one segment.
    pub fn is_empty(&self) -> bool {
        false
    }

    /// Start of the first segment.
    pub fn start(&self) -> f64 {
        self.segments[0].start
    }

    /// End of the last segment.
    pub fn end(&self) -> f64 {
        self.segments[self.segments.len() - 1].end
    }

    /// The index of the segment that contains time `t` (`start <= t < end`; the last
    /// segment also contains its end), or `None` outside the alignment.
    pub fn index_at(&self, t: f64) -> Option<usize> {
        if !(t >= self.start() && t <= self.end()) {
            return None;
        }
        let i = self.segments.partition_point(|s| s.end <= t);
        Some(i.min(self.segments.len() - 1))
    }

    /// Merges neighbouring segments with the same phoneme, e.g. `sil` followed by `sp`.
    pub fn merge_repeated_silence(self) -> Alignment {
        let mut out: Vec<PhoneSegment> = Vec::with_capacity(self.segments.len());
        for seg in self.segments {
            match out.last_mut() {
                Some(prev) if prev.phoneme.is_silence() && seg.phoneme.is_silence() => prev.end = seg.end,
                _ => out.push(seg),
            }
        }
        Alignment { segments: out }
    }

    /// Consumes the alignment, returning its segments.
    pub fn into_segments(self) -> Vec<PhoneSegment> {
        self.segments
    }
}

impl<'de> Deserialize<'de> for Alignment {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        #[derive(Deserialize)]
        struct Raw {
            segments: Vec<PhoneSegment>,
        }
        let raw = Raw::deserialize(d)?;
        Alignment::new(raw.segments).map_err(serde::de::Error::custom)
    }
}
