//! The triphone database: every ⟨prev, centre, next⟩ occurrence of a corpus, over per-utterance
//! coefficient trajectories stored once.

use serde::{Deserialize, Serialize};
use triseme_core::{Alignment, BOUNDARY_TOLERANCE, JoinPoint, Matrix, Phoneme, Triphone};

use crate::index::TriphoneIndex;
use crate::timing::{frames_covering, nearest_frame};
use crate::{SelectionError, Unit};

/// Index of an utterance in a [`TriphoneDb`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
pub struct UtteranceId(pub u32);

impl UtteranceId {
    /// The index as a `usize`.
    pub fn index(self) -> usize {
        self.0 as usize
    }
}

/// Index of an entry (one triphone occurrence) in a [`TriphoneDb`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
pub struct EntryId(pub u32);

impl EntryId {
    /// The index as a `usize`.
    pub fn index(self) -> usize {
        self.0 as usize
    }
}

/// One recorded utterance: its phone alignment and its coefficient trajectory (`frames × dim`,
/// row-major, `f32`), stored once and shared by the ~3 triphones each frame belongs to.
///
/// Invariants (checked by every constructor and on deserialisation): the id is any string, the
/// frame rate is finite and positive, there is at least one frame and one coefficient, every
/// coefficient is finite, and the alignment ends at most one frame after the trajectory
/// (`alignment.end() <= (frames + 1) / fps`; GRID's alignments end at 2.97 s on 74-frame, 2.96 s
/// videos). See [`crate::timing`] for how times map onto frames.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "TrackParts")]
pub struct UtteranceTrack {
    id: String,
    fps: f64,
    alignment: Alignment,
    frames: usize,
    dim: usize,
    coefficients: Vec<f32>,
}

#[derive(Deserialize)]
struct TrackParts {
    id: String,
    fps: f64,
    alignment: Alignment,
    frames: usize,
    dim: usize,
    coefficients: Vec<f32>,
}

impl TryFrom<TrackParts> for UtteranceTrack {
    type Error = SelectionError;
    fn try_from(p: TrackParts) -> Result<Self, Self::Error> {
        UtteranceTrack::from_f32(p.id, p.fps, p.alignment, p.frames, p.dim, p.coefficients)
    }
}

impl UtteranceTrack {
    /// An utterance from `f64` coefficients, one row per frame (as the PCA stage produces them),
    /// stored as `f32`.
    pub fn new(
        id: impl Into<String>,
        fps: f64,
        alignment: Alignment,
        coefficients: &Matrix,
    ) -> Result<UtteranceTrack, SelectionError> {
        let id = id.into();
        let (frames, dim) = (coefficients.rows(), coefficients.cols());
        let mut data = Vec::with_capacity(coefficients.as_slice().len());
        for (i, &v) in coefficients.as_slice().iter().enumerate() {
            let (frame, coefficient) = (i / dim.max(1), i % dim.max(1));
            if !v.is_finite() {
                return Err(SelectionError::NonFiniteCoefficient {
                    utterance: id,
                    frame,
                    coefficient,
                    value: v,
                });
            }
            let x = v as f32;
            if !x.is_finite() {
                return Err(SelectionError::CoefficientOverflow {
                    utterance: id,
                    frame,
                    coefficient,
                    value: v,
                });
            }
            data.push(x);
        }
        UtteranceTrack::from_f32(id, fps, alignment, frames, dim, data)
    }

    /// An utterance from `frames × dim` row-major `f32` coefficients.
    pub fn from_f32(
        id: impl Into<String>,
        fps: f64,
        alignment: Alignment,
        frames: usize,
        dim: usize,
        coefficients: Vec<f32>,
    ) -> Result<UtteranceTrack, SelectionError> {
        let id = id.into();
        if !(fps.is_finite() && fps > 0.0) {
            return Err(SelectionError::InvalidFps { utterance: id, fps });
        }
        if dim == 0 {
            return Err(SelectionError::ZeroDimension { dim });
        }
        if frames == 0 {
            return Err(SelectionError::NoFrames { utterance: id });
        }
        let expected = frames.checked_mul(dim);
        if expected != Some(coefficients.len()) {
            return Err(SelectionError::CoefficientShape {
                utterance: id,
                frames,
                dim,
                expected: expected.unwrap_or(usize::MAX),
                actual: coefficients.len(),
            });
        }
        if let Some(i) = coefficients.iter().position(|v| !v.is_finite()) {
            return Err(SelectionError::NonFiniteCoefficient {
                utterance: id,
                frame: i / dim,
                coefficient: i % dim,
                value: f64::from(coefficients[i]),
            });
        }
        if frames > u32::MAX as usize {
            return Err(SelectionError::TooLarge { what: "frames", count: frames, max: u32::MAX as usize });
        }
        let trajectory_end = frames as f64 / fps;
        if alignment.end() > (frames as f64 + 1.0) / fps + BOUNDARY_TOLERANCE {
            return Err(SelectionError::AlignmentBeyondTrajectory {
                utterance: id,
                alignment_end: alignment.end(),
                trajectory_end,
            });
        }
        Ok(UtteranceTrack { id, fps, alignment, frames, dim, coefficients })
    }

    /// The utterance's id (e.g. GRID's `bbaf2n`).
    pub fn id(&self) -> &str {
        &self.id
    }

    /// Frames per second.
    pub fn fps(&self) -> f64 {
        self.fps
    }

    /// The phone alignment.
    pub fn alignment(&self) -> &Alignment {
        &self.alignment
    }

    /// Number of frames `T` (at least 1).
    pub fn frames(&self) -> usize {
        self.frames
    }

    /// Coefficients per frame `k`.
    pub fn dim(&self) -> usize {
        self.dim
    }

    /// All coefficients, `T × k` row-major.
    pub fn coefficients(&self) -> &[f32] {
        &self.coefficients
    }

    /// The coefficients of frame `frame`.
    ///
    /// # Panics
    /// If `frame >= self.frames()`.
    pub fn frame(&self, frame: usize) -> &[f32] {
        &self.coefficients[frame * self.dim..(frame + 1) * self.dim]
    }

    /// The trajectory's end, `frames / fps`, in seconds.
    pub fn duration(&self) -> f64 {
        self.frames as f64 / self.fps
    }
}

/// The time spans of a triphone occurrence, in seconds. The three phones are contiguous:
/// prev is `[prev_start, centre_start)`, centre `[centre_start, centre_end)`, next
/// `[centre_end, next_end)`.
///
/// At an utterance edge the missing context is a *virtual* `SIL` of zero length: the first phone
/// has `prev_start == centre_start`, the last has `next_end == centre_end`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PhoneSpans {
    /// Start of the previous phone.
    pub prev_start: f64,
    /// Start of the centre phone (= end of the previous one).
    pub centre_start: f64,
    /// End of the centre phone (= start of the next one).
    pub centre_end: f64,
    /// End of the next phone.
    pub next_end: f64,
}

/// One triphone occurrence in the corpus.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct TriphoneEntry {
    /// The triphone; contexts beyond an utterance edge are `SIL`.
    pub triphone: Triphone,
    /// The utterance it was recorded in.
    pub utterance: UtteranceId,
    /// Index of the centre phone in that utterance's alignment.
    pub segment: u32,
    /// The three phones' time spans.
    pub spans: PhoneSpans,
    /// First frame whose span intersects `[prev_start, next_end)`.
    pub first_frame: u32,
    /// One past the last such frame (`end_frame > first_frame`).
    pub end_frame: u32,
    /// The centre viseme's frame: the frame nearest to `centre_start`
    /// ([`crate::timing::nearest_frame`]), the paper's viseme sample.
    pub centre_frame: u32,
}

/// The triphone database of a corpus (paper §6): every ⟨prev, centre, next⟩ occurrence of every
/// utterance, each with its spans, its frames, and the centre viseme's position and unit tangent
/// in coefficient space; plus the [`TriphoneIndex`] for candidate lookup.
///
/// Only the utterances are serialised (alignment + trajectory, once each). Entries, join points
/// and the index are derived data, rebuilt deterministically on deserialisation by the same code
/// as [`TriphoneDb::new`], so a bundle can never hold an inconsistent database.
///
/// **Tangent.** At the centre frame `f` of a trajectory `x(0..T)`, the tangent is the central
/// difference `x(f+1) − x(f−1)`, one-sided (`x(1) − x(0)`, `x(T−1) − x(T−2)`) at an utterance edge,
/// normalised to unit length; it is the zero vector where that difference is exactly zero (a
/// still curve, or a one-frame utterance).
#[derive(Debug, Clone)]
pub struct TriphoneDb {
    dim: usize,
    utterances: Vec<UtteranceTrack>,
    entries: Vec<TriphoneEntry>,
    /// `entries × dim` centre positions (f64 copies of one frame each, for the join points).
    positions: Vec<f64>,
    /// `entries × dim` unit tangents.
    tangents: Vec<f64>,
    /// `dim` zeros: the neutral face's position and tangent (the mean, in PCA coefficients).
    zeros: Vec<f64>,
    index: TriphoneIndex,
}

impl PartialEq for TriphoneDb {
    fn eq(&self, other: &Self) -> bool {
        // Everything else is derived from these two.
        self.dim == other.dim && self.utterances == other.utterances
    }
}

impl TriphoneDb {
    /// Builds the database of `utterances`, each with `dim` coefficients per frame. The order
    /// of the utterances fixes the entry ids (utterance by utterance, phone by phone). Ids must
    /// be unique. An empty list gives an empty database (every target then gets the neutral
    /// candidate).
    pub fn new(dim: usize, utterances: Vec<UtteranceTrack>) -> Result<TriphoneDb, SelectionError> {
        if dim == 0 {
            return Err(SelectionError::ZeroDimension { dim });
        }
        let mut ids: Vec<(&str, usize)> = utterances.iter().enumerate().map(|(i, u)| (u.id(), i)).collect();
        ids.sort_unstable();
        for w in ids.windows(2) {
            if w[0].0 == w[1].0 {
                return Err(SelectionError::DuplicateUtterance {
                    utterance: w[0].0.to_owned(),
                    first: w[0].1,
                    second: w[1].1,
                });
            }
        }
        let total: usize = utterances.iter().map(|u| u.alignment().len()).sum();
        if utterances.len() > u32::MAX as usize || total > u32::MAX as usize {
            let (what, count) = if utterances.len() > u32::MAX as usize {
                ("utterances", utterances.len())
            } else {
                ("entries", total)
            };
            return Err(SelectionError::TooLarge { what, count, max: u32::MAX as usize });
        }
        let mut entries = Vec::with_capacity(total);
        let mut positions = Vec::with_capacity(total * dim);
        let mut tangents = Vec::with_capacity(total * dim);
        let mut diff = vec![0.0f64; dim];
        for (u, track) in utterances.iter().enumerate() {
            if track.dim() != dim {
                return Err(SelectionError::DimensionMismatch {
                    utterance: track.id().to_owned(),
                    expected: dim,
                    actual: track.dim(),
                });
            }
            let segs = track.alignment().segments();
            let (fps, frames) = (track.fps(), track.frames());
            for (i, seg) in segs.iter().enumerate() {
                let prev = if i > 0 { Some(&segs[i - 1]) } else { None };
                let next = segs.get(i + 1);
                let triphone = Triphone::new(
                    prev.map_or(Phoneme::SIL, |s| s.phoneme),
                    seg.phoneme,
                    next.map_or(Phoneme::SIL, |s| s.phoneme),
                );
                let spans = PhoneSpans {
                    prev_start: prev.map_or(seg.start, |s| s.start),
                    centre_start: seg.start,
                    centre_end: seg.end,
                    next_end: next.map_or(seg.end, |s| s.end),
                };
                let (first, end) = frames_covering(spans.prev_start, spans.next_end, fps, frames);
                let centre = nearest_frame(spans.centre_start, fps, frames);
                positions.extend(track.frame(centre).iter().map(|&v| f64::from(v)));
                unit_tangent(track, centre, &mut diff);
                tangents.extend_from_slice(&diff);
                entries.push(TriphoneEntry {
                    triphone,
                    utterance: UtteranceId(u as u32),
                    segment: i as u32,
                    spans,
                    first_frame: first as u32,
                    end_frame: end as u32,
                    centre_frame: centre as u32,
                });
            }
        }
        let index = TriphoneIndex::build(&entries);
        Ok(TriphoneDb { dim, utterances, entries, positions, tangents, zeros: vec![0.0; dim], index })
    }

    /// Coefficients per frame `k`.
    pub fn dim(&self) -> usize {
        self.dim
    }

    /// The utterances, in the order given to [`TriphoneDb::new`].
    pub fn utterances(&self) -> &[UtteranceTrack] {
        &self.utterances
    }

    /// One utterance, if the id is in range.
    pub fn utterance(&self, id: UtteranceId) -> Option<&UtteranceTrack> {
        self.utterances.get(id.index())
    }

    /// Every entry, in id order.
    pub fn entries(&self) -> &[TriphoneEntry] {
        &self.entries
    }

    /// One entry, if the id is in range.
    pub fn entry(&self, id: EntryId) -> Option<&TriphoneEntry> {
        self.entries.get(id.index())
    }

    /// Number of entries (triphone occurrences).
    pub fn len(&self) -> usize {
        self.entries.len()
    }

    /// True when the database has no entries.
    pub fn is_empty(&self) -> bool {
        self.entries.is_empty()
    }

    /// The candidate-lookup index.
    pub fn index(&self) -> &TriphoneIndex {
        &self.index
    }

    /// The centre viseme's coefficients (as `f64`) of an entry.
    ///
    /// # Panics
    /// If `id` is out of range.
    pub fn position(&self, id: EntryId) -> &[f64] {
        &self.positions[id.index() * self.dim..(id.index() + 1) * self.dim]
    }

    /// The unit tangent (or zero vector) at an entry's centre viseme.
    ///
    /// # Panics
    /// If `id` is out of range.
    pub fn tangent(&self, id: EntryId) -> &[f64] {
        &self.tangents[id.index() * self.dim..(id.index() + 1) * self.dim]
    }

    /// Where a unit joins its neighbours: an entry's centre position and tangent, or for
    /// [`Unit::Neutral`] the mean face (all coefficients 0) with a zero tangent.
    ///
    /// # Panics
    /// If an entry id is out of range.
    pub fn join_point(&self, unit: Unit) -> JoinPoint<'_> {
        match unit {
            Unit::Entry(id) => JoinPoint { position: self.position(id), tangent: self.tangent(id) },
            Unit::Neutral => JoinPoint { position: &self.zeros, tangent: &self.zeros },
        }
    }

    /// The coefficient frames `first_frame..end_frame` of an entry, row-major `f32`.
    ///
    /// # Panics
    /// If `id` is out of range.
    pub fn frames_of(&self, id: EntryId) -> &[f32] {
        let e = &self.entries[id.index()];
        let track = &self.utterances[e.utterance.index()];
        &track.coefficients()[e.first_frame as usize * self.dim..e.end_frame as usize * self.dim]
    }

    /// An entry's frames `first_frame..end_frame` as a `f64` [`Matrix`] (one row per frame),
    /// with the time in seconds at which the first of them begins (`first_frame / fps`) and the
    /// frame rate: what a time-warping stage needs to cut the triphone out of its recording.
    ///
    /// # Panics
    /// If `id` is out of range.
    pub fn entry_frames(&self, id: EntryId) -> (Matrix, f64, f64) {
        let e = &self.entries[id.index()];
        let track = &self.utterances[e.utterance.index()];
        let rows = (e.end_frame - e.first_frame) as usize;
        let data = self.frames_of(id).iter().map(|&v| f64::from(v)).collect();
        let m = Matrix::new(rows, self.dim, data).expect("entry frames are rows × dim");
        (m, f64::from(e.first_frame) / track.fps(), track.fps())
    }
}

/// Writes the unit tangent of `track` at `frame` into `out` (see [`TriphoneDb`]).
fn unit_tangent(track: &UtteranceTrack, frame: usize, out: &mut [f64]) {
    let t = track.frames();
    if t < 2 {
        out.fill(0.0);
        return;
    }
    let (a, b) = if frame == 0 {
        (0, 1)
    } else if frame + 1 >= t {
        (t - 2, t - 1)
    } else {
        (frame - 1, frame + 1)
    };
    let (xa, xb) = (track.frame(a), track.frame(b));
    let mut norm2 = 0.0;
    for ((o, &va), &vb) in out.iter_mut().zip(xa).zip(xb) {
        *o = f64::from(vb) - f64::from(va);
        norm2 += *o * *o;
    }
    let norm = norm2.sqrt();
    if norm > 0.0 && norm.is_finite() {
        out.iter_mut().for_each(|o| *o /= norm);
    } else {
        out.fill(0.0);
    }
}

#[derive(Serialize)]
struct DbPartsRef<'a> {
    dim: usize,
    utterances: &'a [UtteranceTrack],
}

#[derive(Deserialize)]
struct DbParts {
    dim: usize,
    utterances: Vec<UtteranceTrack>,
}

impl Serialize for TriphoneDb {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        DbPartsRef { dim: self.dim, utterances: &self.utterances }.serialize(s)
    }
}

impl<'de> Deserialize<'de> for TriphoneDb {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let parts = DbParts::deserialize(d)?;
        TriphoneDb::new(parts.dim, parts.utterances).map_err(serde::de::Error::custom)
    }
}
