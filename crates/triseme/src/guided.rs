//! Trajectory-guided unit selection: the paper's lattice of recorded triphones, searched with a
//! *target cost* that measures how far each candidate's time-warped motion lies from a learned
//! target trajectory (the sliding-window predictor of [`crate::window`]), next to the
//! substitution cost θ and a join cost (hybrid unit selection, as in concatenative speech
//! synthesis and trajectory-tiling TTS).
//!
//! Per target phone `i` (span `[sᵢ, eᵢ)`), every candidate `c` among the `candidates` best by θ
//! is warped linearly onto the span (the centre part of [`triseme_animation::Composition`]) and
//! scored by
//!
//! `cost(c) = target · mean_n ‖c(tₙ) − T(tₙ)‖² + theta · θ(c)`
//!
//! over the output frames `n` in the span (for a span shorter than a frame, its midpoint).
//! Consecutive choices pay `join · ‖c_{i}(end) − c_{i+1}(start)‖²`, the jump the composition's
//! cross-fade has to absorb. The exact minimum over the lattice is found by dynamic
//! programming (Viterbi: every slot's list is bounded, so exhaustive and exact).
//!
//! The `average` best units per slot (the optimal one first, then by local cost around the
//! optimal path) are composed and averaged, then blended with the target itself
//! (`blend` = share of the units) and finally scaled by `gain` around the mean face, restoring
//! the variance that averaging removes.

use serde::{Deserialize, Serialize};
use triseme_core::{Alignment, Phoneme, Triphone};
use triseme_selection::{Candidate, Selector, TriphoneDb, Unit, UtteranceTrack};

use crate::Error;

/// Settings of trajectory-guided selection (see the module docs).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct GuideOptions {
    /// Candidates per slot, the best by θ.
    pub candidates: usize,
    /// Weight of the target cost (per px² of mean squared coefficient distance).
    pub target: f64,
    /// Weight of θ.
    pub theta: f64,
    /// Weight of the join cost.
    pub join: f64,
    /// Units averaged per slot.
    pub average: usize,
    /// Share of the averaged units in the output (the rest is the target trajectory).
    pub blend: f64,
    /// Scale of the final coefficients around the mean face.
    pub gain: f64,
    /// Units from the target-guided lattice (`true`) or from the paper's θ/φ lattice with the
    /// ranked averaging of [`crate::SynthOptions::average`] (`false`).
    pub guided: bool,
    /// Gain of the detail (the output minus its 5-frame moving average) added back after the
    /// low-pass: restores the speed that averaging removes.
    pub detail: f64,
    /// Strength (0–1) of the bilabial closure constraint: at the middle of every P/B/M phone
    /// the output is pulled towards the corpus's closed shape of that phoneme (a raised-cosine
    /// bump over the phone).
    pub closure: f64,
}

impl Default for GuideOptions {
    fn default() -> Self {
        GuideOptions {
            candidates: 200,
            target: 1.0,
            theta: 1.0,
            join: 0.2,
            average: 8,
            blend: 0.5,
            gain: 1.0,
            guided: true,
            detail: 0.0,
            closure: 0.0,
        }
    }
}

impl GuideOptions {
    /// Checks every setting.
    pub fn validate(&self) -> Result<(), Error> {
        let bad = |what: &str| Err(Error::Insufficient(format!("guided synthesis: {what}")));
        if self.candidates == 0 {
            return bad("candidates must be at least 1");
        }
        if self.average == 0 {
            return bad("average must be at least 1");
        }
        for (name, v) in [
            ("target", self.target),
            ("theta", self.theta),
            ("join", self.join),
            ("gain", self.gain),
            ("detail", self.detail),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return bad(&format!("{name} = {v} must be finite and >= 0"));
            }
        }
        if !(0.0..=1.0).contains(&self.blend) {
            return bad(&format!("blend = {} must be in [0, 1]", self.blend));
        }
        if !(0.0..=1.0).contains(&self.closure) {
            return bad(&format!("closure = {} must be in [0, 1]", self.closure));
        }
        Ok(())
    }
}

/// Samples an utterance track at time `t` (frame `f` at `(f + ½)/fps`, held beyond the ends),
/// as `Track::sample_into` does.
fn sample(track: &UtteranceTrack, t: f64, out: &mut [f64]) {
    let (rows, d) = (track.frames(), track.dim());
    let c = track.coefficients();
    let p = t * track.fps() - 0.5;
    if p.is_nan() || p <= 0.0 {
        out.iter_mut().zip(&c[..d]).for_each(|(o, &v)| *o = f64::from(v));
    } else if p >= (rows - 1) as f64 {
        out.iter_mut().zip(&c[(rows - 1) * d..]).for_each(|(o, &v)| *o = f64::from(v));
    } else {
        let f = p.floor() as usize;
        let w = p - p.floor();
        let (a, b) = (&c[f * d..(f + 1) * d], &c[(f + 1) * d..(f + 2) * d]);
        for ((o, &x), &y) in out.iter_mut().zip(a).zip(b) {
            *o = (1.0 - w) * f64::from(x) + w * f64::from(y);
        }
    }
}

/// One scored candidate of a slot.
struct Scored {
    unit: Unit,
    cost: f64,
    /// Coefficients at the start and end of its centre phone.
    start: Vec<f64>,
    end: Vec<f64>,
}

/// The per-slot ranked units (the optimal one first) for `alignment`, guided by `target`
/// (`frames × k` on the timeline `start + (n + ½)/fps`).
pub(crate) fn ranked_units(
    db: &TriphoneDb,
    selector: &Selector<'_>,
    alignment: &Alignment,
    target: &triseme_core::Matrix,
    timeline_start: f64,
    fps: f64,
    options: &GuideOptions,
) -> Result<Vec<Vec<Unit>>, Error> {
    options.validate()?;
    let k = db.dim();
    let phones: Vec<Phoneme> = alignment.segments().iter().map(|s| s.phoneme).collect();
    let targets = Triphone::sequence(&phones);
    let frames = target.rows();
    let mut slots: Vec<Vec<Scored>> = Vec::with_capacity(targets.len());
    let mut buf = vec![0.0; k];
    for (seg, tri) in alignment.segments().iter().zip(&targets) {
        let list: Vec<Candidate> = selector.candidates(tri)?;
        // Output frames whose centre lies in the span (at least the one nearest its middle).
        let first = ((seg.start - timeline_start) * fps - 0.5).ceil().max(0.0) as usize;
        let mut span: Vec<usize> =
            (first..frames).take_while(|&n| timeline_start + (n as f64 + 0.5) / fps < seg.end).collect();
        if span.is_empty() {
            let mid = (((seg.start + seg.end) / 2.0 - timeline_start) * fps).floor().max(0.0) as usize;
            span.push(mid.min(frames.saturating_sub(1)));
        }
        let mut scored = Vec::with_capacity(options.candidates.min(list.len()));
        for c in list.into_iter().take(options.candidates) {
            let (cost, start, end) = match c.unit {
                Unit::Entry(id) => {
                    let e = db.entry(id).expect("listed entries exist");
                    let track = &db.utterances()[e.utterance.index()];
                    let (cs, ce) = (e.spans.centre_start, e.spans.centre_end);
                    let mut err = 0.0;
                    for &n in &span {
                        let t = timeline_start + (n as f64 + 0.5) / fps;
                        let u = ((t - seg.start) / (seg.end - seg.start)).clamp(0.0, 1.0);
                        sample(track, cs + u * (ce - cs), &mut buf);
                        err += buf.iter().zip(target.row(n)).map(|(a, b)| (a - b).powi(2)).sum::<f64>();
                    }
                    let mut start = vec![0.0; k];
                    let mut end = vec![0.0; k];
                    sample(track, cs, &mut start);
                    sample(track, ce, &mut end);
                    (err / span.len() as f64, start, end)
                }
                Unit::Neutral => {
                    let err =
                        span.iter().map(|&n| target.row(n).iter().map(|b| b * b).sum::<f64>()).sum::<f64>();
                    (err / span.len() as f64, vec![0.0; k], vec![0.0; k])
                }
            };
            scored.push(Scored {
                unit: c.unit,
                cost: options.target * cost + options.theta * c.theta,
                start,
                end,
            });
        }
        slots.push(scored);
    }
    let join = |a: &Scored, b: &Scored| -> f64 {
        options.join * a.end.iter().zip(&b.start).map(|(x, y)| (x - y).powi(2)).sum::<f64>()
    };
    // Viterbi over the bounded lattice.
    let mut best: Vec<f64> = slots[0].iter().map(|c| c.cost).collect();
    let mut back: Vec<Vec<usize>> = vec![Vec::new()];
    for i in 1..slots.len() {
        let mut next = Vec::with_capacity(slots[i].len());
        let mut from = Vec::with_capacity(slots[i].len());
        for c in &slots[i] {
            let (arg, val) = slots[i - 1]
                .iter()
                .zip(&best)
                .map(|(p, b)| b + join(p, c))
                .enumerate()
                .fold((0, f64::INFINITY), |acc, (j, v)| if v < acc.1 { (j, v) } else { acc });
            next.push(val + c.cost);
            from.push(arg);
        }
        best = next;
        back.push(from);
    }
    let mut choice = vec![0usize; slots.len()];
    let last = slots.len() - 1;
    choice[last] = best
        .iter()
        .enumerate()
        .fold((0, f64::INFINITY), |acc, (j, &v)| if v < acc.1 { (j, v) } else { acc })
        .0;
    for i in (1..slots.len()).rev() {
        choice[i - 1] = back[i][choice[i]];
    }
    // Rank the rest of each slot by local cost around the optimal path.
    let mut out = Vec::with_capacity(slots.len());
    for i in 0..slots.len() {
        let mut local: Vec<(f64, usize)> = slots[i]
            .iter()
            .enumerate()
            .filter(|&(j, _)| j != choice[i])
            .map(|(j, c)| {
                let mut v = c.cost;
                if i > 0 {
                    v += join(&slots[i - 1][choice[i - 1]], c);
                }
                if i + 1 < slots.len() {
                    v += join(c, &slots[i + 1][choice[i + 1]]);
                }
                (v, j)
            })
            .collect();
        local.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        let mut units = vec![slots[i][choice[i]].unit];
        units.extend(local.iter().take(options.average - 1).map(|&(_, j)| slots[i][j].unit));
        out.push(units);
    }
    Ok(out)
}

/// The mean coefficients at the middle of every recorded P, B and M phone of `db`: the closed
/// shapes the closure constraint pulls towards.
pub(crate) fn closed_shapes(db: &TriphoneDb) -> Vec<(Phoneme, Vec<f64>)> {
    let k = db.dim();
    let mut out = Vec::new();
    let mut buf = vec![0.0; k];
    for p in [Phoneme::P, Phoneme::B, Phoneme::M] {
        let mut sum = vec![0.0; k];
        let mut n = 0usize;
        for e in db.entries().iter().filter(|e| e.triphone.centre == p) {
            let track = &db.utterances()[e.utterance.index()];
            sample(track, (e.spans.centre_start + e.spans.centre_end) / 2.0, &mut buf);
            sum.iter_mut().zip(&buf).for_each(|(s, b)| *s += b);
            n += 1;
        }
        if n > 0 {
            sum.iter_mut().for_each(|s| *s /= n as f64);
            out.push((p, sum));
        }
    }
    out
}

/// Adds back `detail` times the output minus its 5-frame moving average.
pub(crate) fn add_detail(out: &mut triseme_core::Matrix, detail: f64) {
    if detail == 0.0 || out.rows() < 3 {
        return;
    }
    let (rows, k) = (out.rows(), out.cols());
    let src = out.clone();
    for n in 0..rows {
        let (a, b) = (n.saturating_sub(2), (n + 2).min(rows - 1));
        for j in 0..k {
            let mean = (a..=b).map(|m| src.row(m)[j]).sum::<f64>() / (b - a + 1) as f64;
            out.row_mut(n)[j] += detail * (src.row(n)[j] - mean);
        }
    }
}

/// Pulls the output towards each P/B/M phone's closed shape with a raised-cosine bump of height
/// `strength` over the phone (1 at its middle).
pub(crate) fn apply_closure(
    out: &mut triseme_core::Matrix,
    alignment: &Alignment,
    shapes: &[(Phoneme, Vec<f64>)],
    timeline_start: f64,
    fps: f64,
    strength: f64,
) {
    if strength == 0.0 {
        return;
    }
    for seg in alignment.segments() {
        let Some((_, shape)) = shapes.iter().find(|(p, _)| *p == seg.phoneme) else { continue };
        for n in 0..out.rows() {
            let t = timeline_start + (n as f64 + 0.5) / fps;
            if t < seg.start || t >= seg.end {
                continue;
            }
            let u = (t - seg.start) / (seg.end - seg.start);
            let w = strength * 0.5 * (1.0 - (2.0 * std::f64::consts::PI * u).cos());
            out.row_mut(n).iter_mut().zip(shape).for_each(|(o, s)| *o += w * (s - *o));
        }
    }
}
