//! A synthetic talking-face corpus with planted viseme structure (issue 4).
//!
//! The generator animates a base face (e.g. MediaPipe's canonical mesh) so that the mouth
//! moves on a **star**: four main one-dimensional branches (lip deformation modes) and a rare
//! fifth, all leaving a neutral centre. Each phone occurrence has a *target* on the star,
//! reached exactly at the phone's onset (the frame the paper takes as the viseme sample);
//! between onsets the mouth moves smoothly along the star (through the centre when the branch
//! changes), which gives coarticulated trajectories.
//!
//! **Planted quartets.** For a phoneme with digits `D = (D₁..D₄)` of the planted table, a
//! fraction `fᵢ = c · Dᵢ · PR(D)` of its occurrences has its target at the tip of branch `i`
//! and the rest at the centre, where `PR(D) = (ΣD)² / ΣD²` is the participation ratio and `c`
//! makes the largest `Σfᵢ` equal to 1. Targets at the tips make eq. (2) of the paper give
//! `q_i = fᵢ` whatever monotone distortion an embedding applies along a branch, and the
//! factor `PR(D)` undoes the model's participation-ratio down-weighting, so a correct
//! pipeline recovers `D` after normalising the largest digit to 6. Branch choices follow exact
//! quotas per phoneme (largest deficit first), not coin flips, so small corpora still carry
//! the planted fractions. The rare fifth branch is only visited in the middle of silences, so
//! it adds manifold points but no viseme samples.
//!
//! The output is in GRID's convention: `x/360`, `y/288` (image coordinates, y down) and z at
//! x's scale, at `fps` frames per second, with a slow per-utterance head motion that
//! registration must remove. Everything is drawn from one `ChaCha8Rng` in a fixed order.

use std::f64::consts::PI;

use rand::seq::SliceRandom;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use triseme_core::{Alignment, LandmarkSeq, PhoneSegment, Phoneme, VisemeTable};

/// MediaPipe FaceMesh's nine lip points (the paper's Fig. 4-left): corners, upper outer lip
/// either side of the midline, lower outer lip either side, inner-lip midline up/down, lower
/// outer midline.
pub const LIPS9: [usize; 9] = [61, 291, 37, 267, 84, 314, 13, 14, 17];

/// A corpus configuration the generator cannot use.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum CorpusError {
    /// A parameter is out of range.
    #[error("synthetic corpus: {name} = {value} is invalid ({expected})")]
    InvalidParameter {
        /// Field name.
        name: &'static str,
        /// The value.
        value: String,
        /// What it must satisfy.
        expected: &'static str,
    },
}

/// Parameters of the synthetic corpus.
#[derive(Debug, Clone, PartialEq)]
pub struct CorpusConfig {
    /// Number of utterances.
    pub utterances: usize,
    /// Phones per utterance between the leading and trailing silence (inclusive range).
    pub phones: (usize, usize),
    /// Frames per second.
    pub fps: f64,
    /// Seed of the `ChaCha8Rng`.
    pub seed: u64,
    /// The planted phoneme → quartet table; its phonemes (except PIT) are the inventory.
    pub table: VisemeTable,
    /// Base face vertices in the canonical model's frame (cm; +x subject's left, +y up,
    /// +z towards the camera).
    pub base_face: Vec<[f64; 3]>,
    /// The lip points that carry the deformation modes (MediaPipe: [`LIPS9`]).
    pub lip_points: [usize; 9],
    /// Pixels per centimetre of the face in the image.
    pub pixels_per_cm: f64,
    /// Displacement of the most-moving lip point at a branch tip, in pixels.
    pub amplitude_px: f64,
    /// Standard deviation of the i.i.d. measurement noise per coordinate, in pixels.
    pub noise_px: f64,
    /// Relative jitter of a target's position along its branch (standard deviation).
    pub target_jitter: f64,
    /// Standard deviation of the admixture of the other deformation modes at a target, so
    /// branches are thin cigars rather than lines (one-dimensional branches make LLE's local
    /// weights ill-posed; recorded mouths are never exactly one-dimensional either).
    pub thickness: f64,
    /// Probability that a mid-utterance silence visits the rare fifth branch.
    pub rare_visit: f64,
    /// Apply a slow random head motion per utterance.
    pub head_motion: bool,
}

impl CorpusConfig {
    /// Defaults: 200 utterances of 12–20 phones at 25 fps, 6 px at the tips, 0.1 px noise.
    pub fn new(table: VisemeTable, base_face: Vec<[f64; 3]>, seed: u64) -> CorpusConfig {
        CorpusConfig {
            utterances: 200,
            phones: (12, 20),
            fps: 25.0,
            seed,
            table,
            base_face,
            lip_points: LIPS9,
            pixels_per_cm: 7.0,
            amplitude_px: 6.0,
            noise_px: 0.1,
            target_jitter: 0.04,
            thickness: 0.0,
            rare_visit: 0.5,
            head_motion: true,
        }
    }

    fn validate(&self) -> Result<Vec<Phoneme>, CorpusError> {
        let bad = |name: &'static str, value: String, expected: &'static str| {
            Err(CorpusError::InvalidParameter { name, value, expected })
        };
        if self.utterances == 0 {
            return bad("utterances", "0".into(), "at least 1");
        }
        if self.phones.0 == 0 || self.phones.1 < self.phones.0 {
            return bad("phones", format!("{:?}", self.phones), "1 ≤ min ≤ max");
        }
        if !(self.fps.is_finite() && self.fps > 0.0) {
            return bad("fps", self.fps.to_string(), "positive");
        }
        if let Some(&p) = self.lip_points.iter().find(|&&p| p >= self.base_face.len()) {
            return bad("lip_points", p.to_string(), "indices into base_face");
        }
        for (name, v) in [
            ("pixels_per_cm", self.pixels_per_cm),
            ("amplitude_px", self.amplitude_px),
            ("noise_px", self.noise_px + 1.0),
            ("target_jitter", self.target_jitter + 1.0),
            ("thickness", self.thickness + 1.0),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return bad(name, v.to_string(), "positive (noise and jitter ≥ 0)");
            }
        }
        if !(0.0..=1.0).contains(&self.rare_visit) {
            return bad("rare_visit", self.rare_visit.to_string(), "a probability");
        }
        let inventory: Vec<Phoneme> =
            self.table.iter().map(|(p, _)| p).filter(|p| *p != Phoneme::PIT && !p.is_silence()).collect();
        if inventory.is_empty() {
            return bad("table", "no speech phonemes".into(), "at least one phoneme besides SIL and PIT");
        }
        Ok(inventory)
    }
}

/// One generated utterance.
#[derive(Debug, Clone, PartialEq)]
pub struct SyntheticUtterance {
    /// Name, `syn0000`, `syn0001`, ...
    pub name: String,
    /// Landmarks `(T, P, 3)` in GRID's convention.
    pub landmarks: LandmarkSeq,
    /// The phone alignment.
    pub phones: Alignment,
}

/// Where the mouth is on the star: a branch (0..=4; 4 is the rare one) and a position along it
/// (0 = centre, 1 = tip).
#[derive(Debug, Clone, Copy, PartialEq)]
struct StarPoint {
    branch: usize,
    position: f64,
    /// Small admixture of the other deformation modes (scaled by `position`): real arms are
    /// not infinitely thin lines.
    mix: [f64; 5],
}

const CENTRE: StarPoint = StarPoint { branch: 0, position: 0.0, mix: [0.0; 5] };

/// Fractions of occurrences at each tip for planted digits `d` (before the global factor).
fn raw_fractions(d: [u8; 4]) -> [f64; 4] {
    let s: f64 = d.iter().map(|&x| f64::from(x)).sum();
    let s2: f64 = d.iter().map(|&x| f64::from(x).powi(2)).sum();
    let pr = if s2 > 0.0 { s * s / s2 } else { 1.0 };
    d.map(|x| f64::from(x) * pr)
}

/// The deformation modes: per branch, a displacement (cm, canonical frame) of each lip point.
fn lip_modes() -> [[[f64; 3]; 9]; 5] {
    // Lip point order: 61 (right corner, image left), 291 (left corner), 37, 267 (upper outer),
    // 84, 314 (lower outer), 13 (inner upper), 14 (inner lower), 17 (lower outer midline).
    // +x is the subject's left, so the right corner 61 has negative x.
    let z = [0.0; 3];
    [
        // 1 "W": rounding: corners in, lips forward, a small opening.
        [
            [0.45, 0.0, 0.3],
            [-0.45, 0.0, 0.3],
            [0.1, 0.0, 0.35],
            [-0.1, 0.0, 0.35],
            [0.1, -0.1, 0.35],
            [-0.1, -0.1, 0.35],
            [0.0, 0.05, 0.3],
            [0.0, -0.15, 0.3],
            [0.0, -0.1, 0.35],
        ],
        // 2 "AW": jaw open: lower lip and chin down.
        [
            [0.0, -0.25, 0.0],
            [0.0, -0.25, 0.0],
            [0.0, 0.05, 0.0],
            [0.0, 0.05, 0.0],
            [0.0, -0.7, -0.05],
            [0.0, -0.7, -0.05],
            [0.0, 0.05, 0.0],
            [0.0, -0.8, 0.0],
            [0.0, -0.85, -0.05],
        ],
        // 3 "I": spread: corners out and up, lips thinner.
        [
            [-0.45, 0.12, -0.1],
            [0.45, 0.12, -0.1],
            [-0.15, 0.0, -0.05],
            [0.15, 0.0, -0.05],
            [-0.15, 0.05, -0.05],
            [0.15, 0.05, -0.05],
            [0.0, -0.05, -0.05],
            [0.0, 0.05, -0.05],
            [0.0, 0.05, -0.05],
        ],
        // 4 "EH": upper lip raised, mid opening.
        [
            [0.0, 0.05, 0.0],
            [0.0, 0.05, 0.0],
            [0.0, 0.35, 0.05],
            [0.0, 0.35, 0.05],
            [0.0, -0.2, 0.0],
            [0.0, -0.2, 0.0],
            [0.0, 0.4, 0.0],
            [0.0, -0.25, 0.0],
            [0.0, -0.2, 0.0],
        ],
        // 5, rare: asymmetric pull of the right corner.
        [
            [-0.3, 0.35, 0.0],
            z,
            [-0.1, 0.15, 0.0],
            z,
            [-0.1, 0.1, 0.0],
            z,
            [0.0, 0.1, 0.0],
            [0.0, 0.05, 0.0],
            z,
        ],
    ]
}

fn gauss(rng: &mut ChaCha8Rng) -> f64 {
    let u1: f64 = rng.random::<f64>().max(1e-300);
    let u2: f64 = rng.random();
    (-2.0 * u1.ln()).sqrt() * (2.0 * PI * u2).cos()
}

/// Smooth 0→1 ease with zero slope at both ends.
fn ease(u: f64) -> f64 {
    let u = u.clamp(0.0, 1.0);
    0.5 - 0.5 * (PI * u).cos()
}

/// The star point at fraction `u` of the way from `a` to `b`, through the centre when the
/// branches differ.
fn path(a: StarPoint, b: StarPoint, u: f64) -> StarPoint {
    let at = |p: StarPoint, position: f64| StarPoint { branch: p.branch, position, mix: p.mix };
    if a.position == 0.0 {
        return at(b, b.position * ease(u));
    }
    if b.position == 0.0 {
        return at(a, a.position * (1.0 - ease(u)));
    }
    if a.branch == b.branch {
        let e = ease(u);
        let mut mix = [0.0; 5];
        for (m, (x, y)) in mix.iter_mut().zip(a.mix.iter().zip(&b.mix)) {
            *m = x + (y - x) * e;
        }
        return StarPoint { branch: a.branch, position: a.position + (b.position - a.position) * e, mix };
    }
    let split = a.position / (a.position + b.position);
    if u < split {
        at(a, a.position * (1.0 - ease(u / split)))
    } else {
        at(b, b.position * ease((u - split) / (1.0 - split)))
    }
}

/// Durations for `phones` (silences 0.3–0.9 s, 10 % of phones 30 ms, the rest 60–180 ms, in
/// whole milliseconds), with the final silence running to the end of the last whole frame:
/// `(segments, frames, duration)`.
fn timed_segments(phones: &[Phoneme], fps: f64, rng: &mut ChaCha8Rng) -> (Vec<PhoneSegment>, usize, f64) {
    let mut segments = Vec::with_capacity(phones.len());
    let mut t = 0.0;
    for (i, &p) in phones.iter().enumerate() {
        let d = if p.is_silence() {
            if i == 0 { rng.random_range(0.3..0.8) } else { rng.random_range(0.4..0.9) }
        } else if rng.random::<f64>() < 0.1 {
            0.03
        } else {
            rng.random_range(0.06..0.18)
        };
        let d = (d * 1000.0f64).round() / 1000.0;
        segments.push(PhoneSegment { phoneme: p, start: t, end: t + d });
        t += d;
    }
    // The motion covers whole frames; the final silence runs to the last frame's end.
    let frames = (t * fps).ceil() as usize;
    let duration = frames as f64 / fps;
    if let Some(last) = segments.last_mut() {
        last.end = duration;
    }
    (segments, frames, duration)
}

/// Per branch, the displacement (cm) of every vertex at the branch's tip: the lip modes in
/// pixels, spread to every vertex with a Gaussian fall-off around the lips.
fn displacement_fields(cfg: &CorpusConfig) -> Vec<Vec<[f64; 3]>> {
    // Lip modes in pixels, spread to every vertex with a Gaussian fall-off around the lips.
    let modes = lip_modes();
    let max_disp = modes
        .iter()
        .flat_map(|m| m.iter().map(|d| (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt()))
        .fold(0.0, f64::max);
    let mode_scale = cfg.amplitude_px / (max_disp * cfg.pixels_per_cm);
    let lips: Vec<[f64; 3]> = cfg.lip_points.iter().map(|&i| cfg.base_face[i]).collect();
    let sigma2 = 2.0 * 0.8f64.powi(2);
    let weights: Vec<Vec<f64>> = cfg
        .base_face
        .iter()
        .enumerate()
        .map(|(vi, v)| {
            if let Some(j) = cfg.lip_points.iter().position(|&l| l == vi) {
                let mut w = vec![0.0; 9];
                w[j] = 1.0;
                return w;
            }
            let w: Vec<f64> = lips
                .iter()
                .map(|l| {
                    (-((v[0] - l[0]).powi(2) + (v[1] - l[1]).powi(2) + (v[2] - l[2]).powi(2)) / sigma2).exp()
                })
                .collect();
            let s: f64 = w.iter().sum();
            w.iter().map(|x| x / s.max(1.0)).collect()
        })
        .collect();
    // Per branch, per vertex displacement (cm) at the tip.
    modes
        .iter()
        .map(|m| {
            weights
                .iter()
                .map(|w| {
                    let mut d = [0.0; 3];
                    for (j, wj) in w.iter().enumerate() {
                        for k in 0..3 {
                            d[k] += wj * m[j][k] * mode_scale;
                        }
                    }
                    d
                })
                .collect()
        })
        .collect()
}

/// A slow drift of the head over one utterance: rotation about z and y, translation and
/// scale, each from its start value to its end value.
#[derive(Debug, Clone, Copy)]
struct HeadMotion {
    rz: [f64; 2],
    ry: [f64; 2],
    tx: [f64; 2],
    ty: [f64; 2],
    sc: [f64; 2],
}

/// The star target of choice `pick` (a branch 0..=3, or 4 for the centre): a branch tip with
/// the other modes mixed in by `thickness` and its position jittered by `target_jitter`, in
/// this order of draws.
fn star_target(cfg: &CorpusConfig, pick: usize, rng: &mut ChaCha8Rng) -> StarPoint {
    if pick == 4 {
        return CENTRE;
    }
    let mut mix = [0.0; 5];
    for (j, m) in mix.iter_mut().enumerate() {
        if j != pick {
            *m = cfg.thickness * gauss(rng);
        }
    }
    StarPoint { branch: pick, position: (1.0 + cfg.target_jitter * gauss(rng)).max(0.5), mix }
}

fn head_motion(cfg: &CorpusConfig, rng: &mut ChaCha8Rng) -> HeadMotion {
    if cfg.head_motion {
        HeadMotion {
            rz: [gauss(rng) * 0.02, gauss(rng) * 0.02],
            ry: [gauss(rng) * 0.03, gauss(rng) * 0.03],
            tx: [gauss(rng) * 3.0, gauss(rng) * 3.0],
            ty: [gauss(rng) * 3.0, gauss(rng) * 3.0],
            sc: [1.0 + gauss(rng) * 0.02, 1.0 + gauss(rng) * 0.02],
        }
    } else {
        HeadMotion { rz: [0.0; 2], ry: [0.0; 2], tx: [0.0; 2], ty: [0.0; 2], sc: [1.0; 2] }
    }
}

/// The landmark data (`frames × points × 3`, GRID's convention) of one utterance: the mouth
/// on its star path between the onset targets, the rare-branch bumps, the head motion and the
/// measurement noise `noise()` (one standard normal per coordinate, in order).
#[allow(clippy::too_many_arguments)]
fn render(
    cfg: &CorpusConfig,
    fields: &[Vec<[f64; 3]>],
    alignment: &Alignment,
    segments: &[PhoneSegment],
    targets: &[StarPoint],
    rare: &[Option<f64>],
    head: HeadMotion,
    frames: usize,
    duration: f64,
    mut noise: impl FnMut() -> f64,
) -> Vec<f32> {
    let HeadMotion { rz, ry, tx, ty, sc } = head;
    let points = cfg.base_face.len();
    let mut data = Vec::with_capacity(frames * points * 3);
    for f in 0..frames {
        let time = (f as f64 + 0.5) / cfg.fps;
        let i = alignment.index_at(time).unwrap_or(segments.len() - 1);
        let seg = segments[i];
        let u = (time - seg.start) / (seg.end - seg.start);
        let here = targets[i];
        let next = targets.get(i + 1).copied().unwrap_or(CENTRE);
        let mut sp = path(here, next, u);
        if let Some(amp) = rare[i] {
            // A bump along the rare branch, centred in the silence, leaving and rejoining
            // the centre; the onset targets are untouched.
            let bump = (PI * ((u - 0.2) / 0.6).clamp(0.0, 1.0)).sin().powi(2) * amp;
            if bump > sp.position {
                sp = StarPoint { branch: 4, position: bump, mix: [0.0; 5] };
            }
        }
        let w = if duration > 0.0 { time / duration } else { 0.0 };
        let lerp = |a: [f64; 2]| a[0] + (a[1] - a[0]) * w;
        let (rot_z, rot_y, dx, dy, s) = (lerp(rz), lerp(ry), lerp(tx), lerp(ty), lerp(sc));
        let (cy, sy) = (rot_y.cos(), rot_y.sin());
        let (cz, sz) = (rot_z.cos(), rot_z.sin());
        let ppc = cfg.pixels_per_cm * s;
        for (vi, v) in cfg.base_face.iter().enumerate() {
            let mut d = fields[sp.branch][vi];
            for (j, m) in sp.mix.iter().enumerate() {
                if *m != 0.0 {
                    for k in 0..3 {
                        d[k] += m * fields[j][vi][k];
                    }
                }
            }
            let p = [v[0] + d[0] * sp.position, v[1] + d[1] * sp.position, v[2] + d[2] * sp.position];
            // Rotate (about y, then z), scale, project to pixels.
            let x1 = cy * p[0] + sy * p[2];
            let z1 = -sy * p[0] + cy * p[2];
            let x2 = cz * x1 - sz * p[1];
            let y2 = sz * x1 + cz * p[1];
            let px = 180.0 + dx + ppc * x2 + cfg.noise_px * noise();
            let py = 160.0 + dy - ppc * y2 + cfg.noise_px * noise();
            let pz = -ppc * z1 + cfg.noise_px * noise();
            data.push((px / 360.0) as f32);
            data.push((py / 288.0) as f32);
            data.push((pz / 360.0) as f32);
        }
    }
    data
}

/// Generates the corpus.
pub fn generate(cfg: &CorpusConfig) -> Result<Vec<SyntheticUtterance>, CorpusError> {
    let inventory = cfg.validate()?;
    let mut rng = ChaCha8Rng::seed_from_u64(cfg.seed);

    // Per phoneme: tip fractions, scaled so the largest total is 1.
    let mut speakers: Vec<Phoneme> = inventory.clone();
    speakers.push(Phoneme::SIL);
    let raw: Vec<[f64; 4]> =
        speakers.iter().map(|&p| raw_fractions(cfg.table.get(p).map_or([0; 4], |q| q.digits()))).collect();
    let scale = raw.iter().map(|f| f.iter().sum::<f64>()).fold(0.0, f64::max);
    let fractions: Vec<[f64; 4]> =
        raw.iter().map(|f| f.map(|x| if scale > 0.0 { x / scale } else { 0.0 })).collect();
    let mut counts: Vec<[usize; 5]> = vec![[0; 5]; speakers.len()]; // 4 tips + centre
    let mut seen: Vec<usize> = vec![0; speakers.len()];

    let fields = displacement_fields(cfg);

    let mut deck: Vec<Phoneme> = Vec::new();
    let mut out = Vec::with_capacity(cfg.utterances);
    for u in 0..cfg.utterances {
        // Phone sequence: SIL, n phones drawn from a shuffled deck of the inventory, SIL.
        let n = rng.random_range(cfg.phones.0..=cfg.phones.1);
        let mut phones = vec![Phoneme::SIL];
        for _ in 0..n {
            if deck.is_empty() {
                deck = inventory.clone();
                deck.shuffle(&mut rng);
            }
            let p = deck.pop().expect("refilled above");
            if phones.last() == Some(&p) {
                deck.insert(0, p);
                let q = deck.pop().expect("deck has another");
                phones.push(q);
            } else {
                phones.push(p);
            }
        }
        phones.push(Phoneme::SIL);

        let (segments, frames, duration) = timed_segments(&phones, cfg.fps, &mut rng);
        let alignment = Alignment::new(segments.clone()).expect("generated segments are contiguous");

        // Targets at onsets, by quota.
        let mut targets: Vec<StarPoint> = Vec::with_capacity(phones.len());
        for &p in &phones {
            let s = speakers.iter().position(|&x| x == p).expect("inventory or SIL");
            seen[s] += 1;
            let f = fractions[s];
            let centre_share = (1.0 - f.iter().sum::<f64>()).max(0.0);
            let shares = [f[0], f[1], f[2], f[3], centre_share];
            let pick = (0..5)
                .max_by(|&a, &b| {
                    let da = shares[a] * seen[s] as f64 - counts[s][a] as f64;
                    let db = shares[b] * seen[s] as f64 - counts[s][b] as f64;
                    da.partial_cmp(&db).unwrap_or(std::cmp::Ordering::Equal).then(b.cmp(&a))
                })
                .expect("five choices");
            counts[s][pick] += 1;
            targets.push(star_target(cfg, pick, &mut rng));
        }
        // Rare-branch visits in the middle of non-initial silences.
        let rare: Vec<Option<f64>> = phones
            .iter()
            .enumerate()
            .map(|(i, p)| {
                (p.is_silence() && i > 0 && rng.random::<f64>() < cfg.rare_visit)
                    .then(|| rng.random_range(0.5..1.0))
            })
            .collect();

        let head = head_motion(cfg, &mut rng);
        let data =
            render(cfg, &fields, &alignment, &segments, &targets, &rare, head, frames, duration, || {
                gauss(&mut rng)
            });
        let points = cfg.base_face.len();
        let landmarks = LandmarkSeq::new(frames, points, data).expect("frames × points × 3 values");
        out.push(SyntheticUtterance { name: format!("syn{u:04}"), landmarks, phones: alignment });
    }
    Ok(out)
}

/// A corpus generated one utterance at a time, for corpora too large to hold (issue 17's
/// 1M-frame benchmark): utterance `i` is a pure function of `(cfg.seed, i)`, drawn from its own
/// `ChaCha8Rng` stream (`set_stream(i)`), so any utterance can be regenerated on every pass
/// over the corpus, in any order and on any thread, and gives the same bytes.
///
/// The statistics are [`generate`]'s (12–20 phones between silences, silences 0.3–0.9 s, 10 %
/// of phones 30 ms and the rest 60–180 ms, the planted quartets, the rare fifth branch, head
/// motion, noise) with two differences that make utterances independent: the phones of an
/// utterance come from a deck of the inventory shuffled for that utterance alone, and each
/// onset's branch is drawn with the planted fractions as probabilities instead of by exact
/// quotas over the corpus (so the fractions hold on average, which a large corpus needs).
/// [`CorpusConfig::utterances`] is not used: the caller says which indices exist.
#[derive(Debug, Clone)]
pub struct Streamed {
    cfg: CorpusConfig,
    inventory: Vec<Phoneme>,
    speakers: Vec<Phoneme>,
    fractions: Vec<[f64; 4]>,
    fields: Vec<Vec<[f64; 3]>>,
}

/// One utterance's phones and length, before its landmarks are generated.
#[derive(Debug, Clone, PartialEq)]
pub struct Planned {
    /// The phone alignment (ends with the last frame).
    pub phones: Alignment,
    /// Frames.
    pub frames: usize,
}

/// Standard normals by Box–Muller, both values of each pair used.
struct Normals {
    spare: Option<f64>,
}

impl Normals {
    fn next(&mut self, rng: &mut ChaCha8Rng) -> f64 {
        if let Some(v) = self.spare.take() {
            return v;
        }
        let u1: f64 = rng.random::<f64>().max(1e-300);
        let u2: f64 = rng.random();
        let r = (-2.0 * u1.ln()).sqrt();
        let (s, c) = (2.0 * PI * u2).sin_cos();
        self.spare = Some(r * s);
        r * c
    }
}

impl Streamed {
    /// Checks `cfg` and precomputes what every utterance shares (the displacement fields).
    pub fn new(cfg: &CorpusConfig) -> Result<Streamed, CorpusError> {
        let inventory = cfg.validate()?;
        let mut speakers = inventory.clone();
        speakers.push(Phoneme::SIL);
        let raw: Vec<[f64; 4]> = speakers
            .iter()
            .map(|&p| raw_fractions(cfg.table.get(p).map_or([0; 4], |q| q.digits())))
            .collect();
        let scale = raw.iter().map(|f| f.iter().sum::<f64>()).fold(0.0, f64::max);
        let fractions = raw.iter().map(|f| f.map(|x| if scale > 0.0 { x / scale } else { 0.0 })).collect();
        let fields = displacement_fields(cfg);
        Ok(Streamed { cfg: cfg.clone(), inventory, speakers, fractions, fields })
    }

    /// The generator's configuration.
    pub fn config(&self) -> &CorpusConfig {
        &self.cfg
    }

    /// Landmarks per frame.
    pub fn points(&self) -> usize {
        self.cfg.base_face.len()
    }

    /// The utterance name of index `i`: `syn0000000`, ….
    pub fn name(i: usize) -> String {
        format!("syn{i:07}")
    }

    /// The phones and timing of utterance `index`, cut after `max_frames` frames when given
    /// (the phones that start after the cut are dropped, the last one ends at the cut). The
    /// generator state after drawing them, for [`Streamed::utterance`].
    fn draw(&self, index: usize, max_frames: Option<usize>) -> (ChaCha8Rng, Vec<PhoneSegment>, usize, f64) {
        let cfg = &self.cfg;
        let mut rng = ChaCha8Rng::seed_from_u64(cfg.seed);
        rng.set_stream(index as u64);
        let n = rng.random_range(cfg.phones.0..=cfg.phones.1);
        let mut phones = vec![Phoneme::SIL];
        let mut deck: Vec<Phoneme> = Vec::new();
        for _ in 0..n {
            if deck.is_empty() {
                deck = self.inventory.clone();
                deck.shuffle(&mut rng);
            }
            let mut p = deck.pop().expect("refilled above");
            if phones.last() == Some(&p) {
                // Only at a refill: the previous deck's last phone came up first again.
                deck.insert(0, p);
                p = deck.pop().expect("just put back");
            }
            phones.push(p);
        }
        phones.push(Phoneme::SIL);
        let (mut segments, mut frames, mut duration) = timed_segments(&phones, cfg.fps, &mut rng);
        if let Some(cap) = max_frames.filter(|&c| c >= 1 && c < frames) {
            let cut = cap as f64 / cfg.fps;
            segments.retain(|s| s.start < cut);
            if let Some(last) = segments.last_mut() {
                last.end = cut;
            }
            (frames, duration) = (cap, cut);
        }
        (rng, segments, frames, duration)
    }

    /// The phones and length of utterance `index` (cheap: no landmarks are generated).
    pub fn plan(&self, index: usize, max_frames: Option<usize>) -> Planned {
        let (_, segments, frames, _) = self.draw(index, max_frames);
        Planned { phones: Alignment::new(segments).expect("generated segments are contiguous"), frames }
    }

    /// Utterance `index` (named [`Streamed::name`]), cut after `max_frames` frames when given:
    /// the same bytes for the same configuration, index and cut.
    pub fn utterance(&self, index: usize, max_frames: Option<usize>) -> SyntheticUtterance {
        let cfg = &self.cfg;
        let (mut rng, segments, frames, duration) = self.draw(index, max_frames);
        let alignment = Alignment::new(segments.clone()).expect("generated segments are contiguous");
        let mut targets: Vec<StarPoint> = Vec::with_capacity(segments.len());
        for seg in &segments {
            let s = self.speakers.iter().position(|&x| x == seg.phoneme).expect("inventory or SIL");
            let f = self.fractions[s];
            let centre_share = (1.0 - f.iter().sum::<f64>()).max(0.0);
            let shares = [f[0], f[1], f[2], f[3], centre_share];
            let total: f64 = shares.iter().sum();
            let mut u = rng.random::<f64>() * total;
            let mut pick = 4;
            for (j, &w) in shares.iter().enumerate() {
                if u < w {
                    pick = j;
                    break;
                }
                u -= w;
            }
            targets.push(star_target(cfg, pick, &mut rng));
        }
        let rare: Vec<Option<f64>> = segments
            .iter()
            .enumerate()
            .map(|(i, s)| {
                (s.phoneme.is_silence() && i > 0 && rng.random::<f64>() < cfg.rare_visit)
                    .then(|| rng.random_range(0.5..1.0))
            })
            .collect();
        let head = head_motion(cfg, &mut rng);
        let mut normals = Normals { spare: None };
        let data =
            render(cfg, &self.fields, &alignment, &segments, &targets, &rare, head, frames, duration, || {
                normals.next(&mut rng)
            });
        let landmarks = LandmarkSeq::new(frames, self.points(), data).expect("frames × points × 3 values");
        SyntheticUtterance { name: Streamed::name(index), landmarks, phones: alignment }
    }
}
