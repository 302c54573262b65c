//! The configuration, the generalised-Procrustes reference and per-sequence registration.

use std::borrow::Borrow;
use std::fmt::Display;

use serde::{Deserialize, Serialize};
use triseme_core::{LandmarkSeq, Pose, Registered, Registration};
use triseme_util::stats::median;

use crate::RegistrationError;
use crate::gaps::fill_gaps;
use crate::procrustes::{Degeneracy, invert, similarity};
use crate::regions::{STABLE_INDICES, validate_indices};

/// Parameters of a registration, validated when a [`Registrar`] is built.
///
/// The defaults suit MediaPipe FaceMesh landmarks stored as GRID stores them (x/360, y/288,
/// z at x's scale).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct RegistrationConfig {
    /// 0-based indices of the landmarks that do not move with speech; the pose of each frame
    /// is estimated from these alone. Default: the 19 [`crate::regions::STABLE`] landmarks.
    pub stable: Vec<usize>,
    /// Per-axis factors taking the corpus's coordinates to approximate pixels before any shape
    /// work. Default `[360, 288, 360]` (GRID: 360×288 video, z at x's scale).
    pub coordinate_scale: [f64; 3],
    /// Interior runs of missing frames up to this length are linearly interpolated. Default 12
    /// (0.48 s at 25 fps).
    pub max_gap: usize,
    /// Leading or trailing runs of missing frames up to this length hold the nearest valid
    /// frame. Default 12 (GRID's leading runs are 9–12 frames).
    pub max_edge_gap: usize,
    /// The reference is fitted on every `gpa_every`-th valid frame of the corpus. Default 1.
    pub gpa_every: usize,
    /// Upper bound on generalised-Procrustes iterations. Default 100.
    pub gpa_max_iterations: usize,
    /// The reference has converged when an iteration moves it by less than this RMS distance,
    /// in pixels. Default 1e-7.
    pub gpa_tolerance: f64,
}

impl Default for RegistrationConfig {
    fn default() -> Self {
        RegistrationConfig {
            stable: STABLE_INDICES.to_vec(),
            coordinate_scale: [360.0, 288.0, 360.0],
            max_gap: 12,
            max_edge_gap: 12,
            gpa_every: 1,
            gpa_max_iterations: 100,
            gpa_tolerance: 1e-7,
        }
    }
}

impl RegistrationConfig {
    /// Checks everything that does not depend on the corpus.
    pub fn validate(&self) -> Result<(), RegistrationError> {
        if self.stable.len() < 3 {
            return Err(RegistrationError::TooFewStablePoints { count: self.stable.len() });
        }
        let invalid =
            |field, value: String, expected| Err(RegistrationError::InvalidConfig { field, value, expected });
        if let Some(s) = self.coordinate_scale.iter().find(|s| !(s.is_finite() && **s > 0.0)) {
            return invalid("coordinate_scale", s.to_string(), "every factor must be finite and positive");
        }
        if self.gpa_every == 0 {
            return invalid("gpa_every", "0".into(), "must be at least 1");
        }
        if self.gpa_max_iterations == 0 {
            return invalid("gpa_max_iterations", "0".into(), "must be at least 1");
        }
        if !(self.gpa_tolerance.is_finite() && self.gpa_tolerance > 0.0) {
            return invalid("gpa_tolerance", self.gpa_tolerance.to_string(), "must be finite and positive");
        }
        Ok(())
    }
}

/// The generalised-Procrustes reference: the stable landmarks' consensus shape.
///
/// Its coordinates are pixel-like (the corpus's coordinates times
/// [`RegistrationConfig::coordinate_scale`]) and sit where the raw corpus mean sits: the
/// reference is gauge-fixed by a similarity onto the per-landmark mean of the unaligned frames,
/// so aligned frames look like the face held still at its average position, size and
/// orientation in the image.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Reference {
    /// Points per frame of the corpus it was fitted on.
    pub points: usize,
    /// The stable landmarks' reference positions (pixel-like), in the order of
    /// [`RegistrationConfig::stable`].
    pub shape: Vec<[f64; 3]>,
    /// Number of frames the fit used.
    pub frames: usize,
    /// Generalised-Procrustes iterations run.
    pub iterations: usize,
    /// Whether the last iteration moved the reference by less than the tolerance.
    pub converged: bool,
    /// RMS distance (pixels) of the aligned stable landmarks from the reference over the fit.
    pub rms_residual: f64,
}

/// A fitted registration: aligns frames onto the [`Reference`] with a per-frame similarity.
///
/// **Output convention.** [`Registered::frames`] are in the reference's pixel-like frame:
/// `aligned = s·R·(c ⊙ recorded) + t`, where `c` is the coordinate scale and
/// [`Registered::poses`] holds `(R, t, s)` per valid frame. [`Registrar::unregister`] and
/// [`Registrar::to_corpus_frame`] invert this, back to the corpus's own convention.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Registrar {
    config: RegistrationConfig,
    reference: Reference,
}

fn degenerate(sequence: impl Display, frame: usize, d: Degeneracy) -> RegistrationError {
    let Degeneracy::Singular(singular_values) = d;
    RegistrationError::Degenerate { sequence: sequence.to_string(), frame, singular_values }
}

fn centroid(shape: &[[f64; 3]]) -> [f64; 3] {
    let n = shape.len().max(1) as f64;
    let mut c = [0.0f64; 3];
    for p in shape {
        for k in 0..3 {
            c[k] += p[k] / n;
        }
    }
    c
}

/// RMS distance of `shape`'s points from their centroid.
fn reference_radius(shape: &[[f64; 3]]) -> f64 {
    let n = shape.len().max(1) as f64;
    let c = centroid(shape);
    (shape.iter().map(|p| (0..3).map(|k| (p[k] - c[k]).powi(2)).sum::<f64>()).sum::<f64>() / n).sqrt()
}

fn rms(a: &[[f64; 3]], b: &[[f64; 3]]) -> f64 {
    let ss: f64 = a.iter().zip(b).map(|(p, q)| (0..3).map(|k| (p[k] - q[k]).powi(2)).sum::<f64>()).sum();
    (ss / a.len() as f64).sqrt()
}

impl Registrar {
    /// Fits the reference by generalised Procrustes analysis on the stable landmarks of every
    /// valid frame of `corpus` (every [`RegistrationConfig::gpa_every`]-th), naming sequences
    /// `sequence <i>` in errors.
    pub fn fit<I, S>(config: RegistrationConfig, corpus: I) -> Result<Registrar, RegistrationError>
    where
        I: IntoIterator<Item = S>,
        S: Borrow<LandmarkSeq>,
    {
        Registrar::fit_named(
            config,
            corpus.into_iter().enumerate().map(|(i, s)| (format!("sequence {i}"), s)),
        )
    }

    /// Like [`Registrar::fit`], with a caller-given name per sequence (e.g. the utterance id).
    ///
    /// The corpus is read once and may be produced lazily (only the stable landmarks of each
    /// frame are kept). Every sequence must have the same point count and at least one valid
    /// frame.
    ///
    /// Algorithm: start from the per-landmark mean of the unaligned frames `M₀`; repeat
    /// {align every frame to the reference by similarity; average; map the average onto `M₀`
    /// by similarity (fixing the gauge)} until the reference moves by less than
    /// [`RegistrationConfig::gpa_tolerance`].
    pub fn fit_named<I, N, S>(config: RegistrationConfig, corpus: I) -> Result<Registrar, RegistrationError>
    where
        I: IntoIterator<Item = (N, S)>,
        N: Display,
        S: Borrow<LandmarkSeq>,
    {
        config.validate()?;
        let m = config.stable.len();
        let mut points = None;
        let mut names = Vec::new();
        let mut origin = Vec::new(); // (sequence, frame) per kept shape
        let mut shapes: Vec<[f64; 3]> = Vec::new();
        let mut valid_count = 0usize;
        let mut sequences = 0usize;
        for (name, seq) in corpus {
            let seq = seq.borrow();
            sequences += 1;
            match points {
                None => {
                    validate_indices("stable", &config.stable, seq.points())?;
                    points = Some(seq.points());
                }
                Some(p) if p != seq.points() => {
                    return Err(RegistrationError::PointCount {
                        sequence: name.to_string(),
                        expected: p,
                        actual: seq.points(),
                    });
                }
                Some(_) => {}
            }
            let mut any_valid = false;
            let outliers = extent_outliers(seq, &config.stable, config.coordinate_scale);
            for t in 0..seq.frames() {
                if seq.is_missing(t) || outliers.binary_search(&t).is_ok() {
                    continue;
                }
                any_valid = true;
                if valid_count.is_multiple_of(config.gpa_every) {
                    let frame = seq.frame(t);
                    shapes.extend(config.stable.iter().map(|&i| scaled(frame, i, config.coordinate_scale)));
                    origin.push((names.len(), t));
                }
                valid_count += 1;
            }
            if !any_valid {
                return Err(RegistrationError::NoValidFrame {
                    sequence: name.to_string(),
                    frames: seq.frames(),
                });
            }
            names.push(name.to_string());
        }
        let Some(points) = points.filter(|_| !origin.is_empty()) else {
            return Err(RegistrationError::EmptyCorpus { sequences });
        };
        let frames = origin.len();
        let mut mean0 = vec![[0.0; 3]; m];
        for shape in shapes.chunks_exact(m) {
            for (acc, p) in mean0.iter_mut().zip(shape) {
                for k in 0..3 {
                    acc[k] += p[k] / frames as f64;
                }
            }
        }
        let mut reference = mean0.clone();
        let mut iterations = 0;
        let mut converged = false;
        let mut aligned_mean = vec![[0.0; 3]; m];
        while iterations < config.gpa_max_iterations {
            iterations += 1;
            aligned_mean.iter_mut().for_each(|p| *p = [0.0; 3]);
            for (shape, &(s, t)) in shapes.chunks_exact(m).zip(&origin) {
                let pose = similarity(shape, &reference).map_err(|d| degenerate(&names[s], t, d))?;
                for (acc, p) in aligned_mean.iter_mut().zip(shape) {
                    let q = pose.apply(*p);
                    for k in 0..3 {
                        acc[k] += q[k] / frames as f64;
                    }
                }
            }
            let gauge = similarity(&aligned_mean, &mean0).map_err(|d| degenerate("reference", 0, d))?;
            let next: Vec<[f64; 3]> = aligned_mean.iter().map(|p| gauge.apply(*p)).collect();
            let delta = rms(&next, &reference);
            reference = next;
            if delta < config.gpa_tolerance {
                converged = true;
                break;
            }
        }
        let mut ss = 0.0;
        for (shape, &(s, t)) in shapes.chunks_exact(m).zip(&origin) {
            let pose = similarity(shape, &reference).map_err(|d| degenerate(&names[s], t, d))?;
            let aligned: Vec<[f64; 3]> = shape.iter().map(|p| pose.apply(*p)).collect();
            ss += rms(&aligned, &reference).powi(2);
        }
        let rms_residual = (ss / frames as f64).sqrt();
        let reference = Reference { points, shape: reference, frames, iterations, converged, rms_residual };
        Ok(Registrar { config, reference })
    }

    /// A registrar from a stored configuration and reference (e.g. from a model bundle).
    pub fn new(config: RegistrationConfig, reference: Reference) -> Result<Registrar, RegistrationError> {
        config.validate()?;
        validate_indices("stable", &config.stable, reference.points)?;
        if reference.shape.len() != config.stable.len() {
            return Err(RegistrationError::InvalidConfig {
                field: "stable",
                value: format!("{} landmarks", config.stable.len()),
                expected: "must match the reference shape's landmark count",
            });
        }
        if let Some(v) = reference.shape.iter().flatten().find(|v| !v.is_finite()) {
            return Err(RegistrationError::InvalidConfig {
                field: "reference.shape",
                value: v.to_string(),
                expected: "every coordinate must be finite",
            });
        }
        similarity(&reference.shape, &reference.shape).map_err(|d| degenerate("reference", 0, d))?;
        Ok(Registrar { config, reference })
    }

    /// The configuration.
    pub fn config(&self) -> &RegistrationConfig {
        &self.config
    }

    /// The fitted reference.
    pub fn reference(&self) -> &Reference {
        &self.reference
    }

    /// The pose `recorded (pixel-like) → reference` of one frame (`3P` values in the corpus's
    /// convention), or `None` when the frame has a non-finite coordinate.
    pub fn frame_pose(&self, frame: &[f32]) -> Result<Option<Pose>, RegistrationError> {
        self.check_len(frame.len())?;
        if frame.iter().any(|v| !v.is_finite()) {
            return Ok(None);
        }
        self.pose_of(frame).map(Some).map_err(|d| degenerate("frame", 0, d))
    }

    fn pose_of(&self, frame: &[f32]) -> Result<Pose, Degeneracy> {
        let cs = self.config.coordinate_scale;
        let src: Vec<[f64; 3]> = self.config.stable.iter().map(|&i| scaled(frame, i, cs)).collect();
        similarity(&src, &self.reference.shape)
    }

    fn check_len(&self, len: usize) -> Result<(), RegistrationError> {
        let expected = 3 * self.reference.points;
        if len != expected {
            return Err(RegistrationError::FrameLength { expected, actual: len });
        }
        Ok(())
    }

    /// Registers `seq`, naming it `name` in errors.
    ///
    /// A frame with any non-finite coordinate is missing. Every valid frame is aligned by the
    /// similarity that best maps its stable landmarks onto the reference; runs of missing frames
    /// are then filled in aligned space (interior runs up to
    /// [`RegistrationConfig::max_gap`] by linear interpolation, leading/trailing runs up to
    /// [`RegistrationConfig::max_edge_gap`] by holding the nearest valid frame). The rest stay
    /// NaN and are listed in [`Registered::unfilled`].
    pub fn register_named(&self, name: &str, seq: &LandmarkSeq) -> Result<Registered, RegistrationError> {
        let p = self.reference.points;
        if seq.points() != p {
            return Err(RegistrationError::PointCount {
                sequence: name.into(),
                expected: p,
                actual: seq.points(),
            });
        }
        let n = seq.frames();
        let frame_len = 3 * p;
        let cs = self.config.coordinate_scale;
        let mut data = vec![f32::NAN; n * frame_len];
        let mut poses = vec![None; n];
        let mut valid = vec![false; n];
        let mut outliers = extent_outliers(seq, &self.config.stable, cs);
        let mut residuals = Vec::with_capacity(n);
        let radius = reference_radius(&self.reference.shape);
        let centre = centroid(&self.reference.shape);
        for t in 0..n {
            if seq.is_missing(t) || outliers.binary_search(&t).is_ok() {
                continue;
            }
            let frame = seq.frame(t);
            let pose = self.pose_of(frame).map_err(|d| degenerate(name, t, d))?;
            for (i, out) in data[t * frame_len..(t + 1) * frame_len].chunks_exact_mut(3).enumerate() {
                let q = pose.apply(scaled(frame, i, cs));
                for k in 0..3 {
                    out[k] = q[k] as f32;
                }
            }
            let aligned: Vec<[f64; 3]> =
                self.config.stable.iter().map(|&i| pose.apply(scaled(frame, i, cs))).collect();
            // In the reference frame, no landmark of a face lies many face sizes away.
            let reach = data[t * frame_len..(t + 1) * frame_len].chunks_exact(3).fold(0.0f64, |m, q| {
                let d = (0..3).map(|k| (f64::from(q[k]) - centre[k]).powi(2)).sum::<f64>().sqrt();
                if d.is_finite() { m.max(d) } else { f64::INFINITY }
            });
            if reach > OUTLIER_REACH_FACTOR * radius {
                data[t * frame_len..(t + 1) * frame_len].fill(f32::NAN);
                outliers.push(t);
                continue;
            }
            residuals.push((t, rms(&aligned, &self.reference.shape)));
            poses[t] = Some(pose);
            valid[t] = true;
        }
        // Frames whose pose fits the stable landmarks far worse than the others'.
        let typical = median(&mut residuals.iter().map(|&(_, r)| r).collect::<Vec<_>>()).unwrap_or(f64::NAN);
        let floor = OUTLIER_MIN_RESIDUAL * radius;
        let limit = (OUTLIER_RESIDUAL_FACTOR * typical).max(floor);
        for &(t, r) in &residuals {
            if r.is_nan() || r > limit {
                valid[t] = false;
                poses[t] = None;
                data[t * frame_len..(t + 1) * frame_len].fill(f32::NAN);
                outliers.push(t);
            }
        }
        outliers.sort_unstable();
        if !valid.contains(&true) {
            return Err(RegistrationError::NoValidFrame { sequence: name.into(), frames: n });
        }
        let report = fill_gaps(&mut data, frame_len, &valid, self.config.max_gap, self.config.max_edge_gap);
        let frames = LandmarkSeq::new(n, p, data).expect("registered data has the input's shape");
        Ok(Registered { frames, poses, filled: report.filled, unfilled: report.unfilled, outliers })
    }

    /// Maps one aligned frame (`3P` values in the reference's pixel-like frame) back to the
    /// corpus's convention: through the inverse of `pose` when given, then dividing by the
    /// coordinate scale. With `pose = None` the frame is shown at the reference's position (the
    /// corpus's average head pose), which is how a synthesised animation is exported.
    pub fn to_corpus_frame(
        &self,
        aligned: &[f32],
        pose: Option<&Pose>,
    ) -> Result<Vec<f32>, RegistrationError> {
        self.check_len(aligned.len())?;
        let inverse = pose.map(invert);
        let cs = self.config.coordinate_scale;
        let mut out = Vec::with_capacity(aligned.len());
        for q in aligned.chunks_exact(3) {
            let mut v = [f64::from(q[0]), f64::from(q[1]), f64::from(q[2])];
            if let Some(inv) = &inverse {
                v = inv.apply(v);
            }
            out.extend((0..3).map(|k| (v[k] / cs[k]) as f32));
        }
        Ok(out)
    }

    /// The inverse of [`Registrar::register_named`]: every frame back in the corpus's
    /// convention, through its own pose. Filled frames (no pose of their own) use the pose of
    /// the nearest valid frame (the earlier one on a tie); unfilled frames stay NaN.
    pub fn unregister(&self, registered: &Registered) -> Result<LandmarkSeq, RegistrationError> {
        let seq = &registered.frames;
        self.check_len(3 * seq.points())?;
        let n = seq.frames();
        let valid: Vec<usize> =
            (0..n).filter(|&t| registered.poses.get(t).is_some_and(Option::is_some)).collect();
        let mut data = Vec::with_capacity(seq.as_slice().len());
        for t in 0..n {
            let nearest = match valid.binary_search(&t) {
                Ok(i) => Some(valid[i]),
                Err(i) => match (i.checked_sub(1).map(|j| valid[j]), valid.get(i).copied()) {
                    (Some(a), Some(b)) => Some(if t - a <= b - t { a } else { b }),
                    (a, b) => a.or(b),
                },
            };
            let pose = nearest.and_then(|v| registered.poses[v].as_ref());
            data.extend(self.to_corpus_frame(seq.frame(t), pose)?);
        }
        Ok(LandmarkSeq::new(n, seq.points(), data).expect("same shape as the registered frames"))
    }
}

/// A frame is implausible when its extent (the largest distance of a landmark from the
/// centroid of the stable landmarks) differs from the sequence's median extent by more than
/// this factor, either way. Speech, blinks and head turns change the extent by a few per cent;
/// a landmark at 1e30 or a frame collapsed to a point changes it by orders of magnitude.
pub const OUTLIER_EXTENT_FACTOR: f64 = 4.0;

/// A frame is implausible when its head pose leaves the stable landmarks farther from the
/// reference (RMS) than this many times the sequence's median residual, and farther than
/// [`OUTLIER_MIN_RESIDUAL`] of the reference's size.
pub const OUTLIER_RESIDUAL_FACTOR: f64 = 10.0;

/// A registered frame is implausible when a landmark lies farther from the reference's centre
/// than this many times the reference's RMS radius (the stable landmarks' spread: a FaceMesh
/// chin is about 3 radii away).
pub const OUTLIER_REACH_FACTOR: f64 = 12.0;

/// See [`OUTLIER_RESIDUAL_FACTOR`]: the floor, as a fraction of the reference's RMS radius.
pub const OUTLIER_MIN_RESIDUAL: f64 = 0.25;

/// The frames of `seq` (not missing) whose extent is implausible against the sequence's
/// median extent ([`OUTLIER_EXTENT_FACTOR`]), in frame order.
fn extent_outliers(seq: &LandmarkSeq, stable: &[usize], cs: [f64; 3]) -> Vec<usize> {
    let mut extents = Vec::new();
    for t in 0..seq.frames() {
        if seq.is_missing(t) {
            continue;
        }
        let frame = seq.frame(t);
        let mut c = [0.0f64; 3];
        for &i in stable {
            let p = scaled(frame, i, cs);
            for k in 0..3 {
                c[k] += p[k] / stable.len() as f64;
            }
        }
        // The largest squared distance, then one square root: the root is monotone and
        // correctly rounded, so this is the largest of the distances, bit for bit.
        let mut extent2 = 0.0f64;
        for i in 0..seq.points() {
            let p = scaled(frame, i, cs);
            let d2 = (p[0] - c[0]).powi(2) + (p[1] - c[1]).powi(2) + (p[2] - c[2]).powi(2);
            extent2 = if d2.is_finite() { extent2.max(d2) } else { f64::INFINITY };
        }
        extents.push((t, extent2.sqrt()));
    }
    let med = median(&mut extents.iter().map(|&(_, e)| e).filter(|e| e.is_finite()).collect::<Vec<_>>())
        .unwrap_or(f64::NAN);
    if !(med.is_finite() && med > 0.0) {
        return Vec::new();
    }
    extents
        .into_iter()
        .filter(|&(_, e)| {
            !(e.is_finite() && e <= OUTLIER_EXTENT_FACTOR * med && e >= med / OUTLIER_EXTENT_FACTOR)
        })
        .map(|(t, _)| t)
        .collect()
}

fn scaled(frame: &[f32], i: usize, cs: [f64; 3]) -> [f64; 3] {
    [
        f64::from(frame[3 * i]) * cs[0],
        f64::from(frame[3 * i + 1]) * cs[1],
        f64::from(frame[3 * i + 2]) * cs[2],
    ]
}

impl Registration for Registrar {
    type Error = RegistrationError;

    fn register(&self, seq: &LandmarkSeq) -> Result<Registered, RegistrationError> {
        self.register_named("sequence", seq)
    }
}
