//! Synthesis: a target alignment → the optimal triphone sequence → a time-warped, filtered,
//! reconstructed animation (paper §6).

use std::str::FromStr;

use serde::{Deserialize, Serialize};
use triseme_animation::{
    Composition, Expression, ExpressionUse, FaceLayout, LowPass, PhoneChoice, Track, TriphoneSource,
};
use triseme_core::{Alignment, Animation, Matrix, Phoneme, SubstitutionRule};
use triseme_selection::{CostTable, Selection, Selector, Unit};
use triseme_substitution::{AnyRule, ExactMatchRule, PcaDistanceRule, QuartetRule, VisemeClassRule};

use crate::{Error, Model};

/// Which substitution rule selects the triphones.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum RuleKind {
    /// The paper's quartet inclusion rule (§5).
    Quartet,
    /// The paper's PCA-distance rule (§7): distance between cluster mean shapes.
    Pca,
    /// Substitution within fixed viseme classes (MPEG-4), as Video Rewrite does.
    Classes,
    /// Exact phoneme match only.
    Exact,
}

impl RuleKind {
    /// All four, in a fixed order.
    pub const ALL: [RuleKind; 4] = [RuleKind::Quartet, RuleKind::Pca, RuleKind::Classes, RuleKind::Exact];

    /// The name used on the command line.
    pub fn name(self) -> &'static str {
        match self {
            RuleKind::Quartet => "quartet",
            RuleKind::Pca => "pca",
            RuleKind::Classes => "classes",
            RuleKind::Exact => "exact",
        }
    }
}

impl std::fmt::Display for RuleKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for RuleKind {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        RuleKind::ALL
            .into_iter()
            .find(|r| r.name() == s)
            .ok_or_else(|| format!("unknown rule {s:?} (expected quartet, pca, classes or exact)"))
    }
}

/// The viseme classes of the class rule: MPEG-4's consonant visemes (the paper's Table 2,
/// from the taxonomy fixture) plus its five vowel visemes, which the paper does not list and
/// which we map to ARPAbet as A: = {AA AH AX AY AW}, e = {EH AE EY ER AXR}, I = {IH IY IX},
/// Q = {AO OW OY}, U = {UH UW UX}. Phonemes in no class only match themselves.
pub fn mpeg4_classes() -> Vec<Vec<Phoneme>> {
    use Phoneme::*;
    let mut classes: Vec<Vec<Phoneme>> = triseme_taxonomy::paper_taxonomies()
        .into_iter()
        .filter(|t| t.id.to_ascii_lowercase().contains("mpeg"))
        .flat_map(|t| t.groups.into_iter().map(|g| g.members))
        .collect();
    classes.extend([
        vec![AA, AH, AX, AY, AW],
        vec![EH, AE, EY, ER, AXR],
        vec![IH, IY, IX],
        vec![AO, OW, OY],
        vec![UH, UW, UX],
    ]);
    classes
}

/// Options of one synthesis.
#[derive(Debug, Clone, PartialEq)]
pub struct SynthOptions {
    /// Output frames per second.
    pub fps: f64,
    /// Low-pass cut-off in Hz; `None` turns the filter off.
    pub cutoff_hz: Option<f64>,
    /// Expressions to apply.
    pub expressions: Vec<ExpressionUse>,
    /// Extra expressions, beyond the model's library.
    pub extra_expressions: Vec<Expression>,
    /// Average the time-warped curves of this many candidates per slot: the optimal one and
    /// the next best by their local cost around the optimal path (θ plus φ to both chosen
    /// neighbours). 1 is the paper's single optimal sequence; the default
    /// ([`DEFAULT_AVERAGE`]) trades the paper's single recorded instance for a lower error.
    pub average: usize,
}

impl Default for SynthOptions {
    fn default() -> Self {
        SynthOptions {
            fps: triseme_animation::DEFAULT_FPS,
            cutoff_hz: Some(DEFAULT_CUTOFF_HZ),
            expressions: Vec::new(),
            extra_expressions: Vec::new(),
            average: DEFAULT_AVERAGE,
        }
    }
}

/// The result of one synthesis.
#[derive(Debug, Clone)]
pub struct Synthesis {
    /// The animation, in the model's aligned reference frame (pixel-like units).
    pub animation: Animation,
    /// The optimal selection (θ, φ, total cost, chosen triphones).
    pub selection: Selection,
}

/// Synthesises with one model under one rule; cheap to reuse across utterances.
pub struct Synthesizer<'m> {
    model: &'m Model,
    rule: AnyRule,
    table: CostTable,
    mean_face: Vec<f32>,
}

impl std::fmt::Debug for Synthesizer<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Synthesizer").field("rule", &self.rule.name()).finish_non_exhaustive()
    }
}

/// Builds the substitution rule `kind` for `model`.
pub fn rule_for(model: &Model, kind: RuleKind) -> Result<AnyRule, Error> {
    let quartet = QuartetRule::new(model.table.clone()).with_same_quartet_cost(SAME_QUARTET_COST)?;
    Ok(match kind {
        RuleKind::Quartet => quartet.into(),
        RuleKind::Pca => PcaDistanceRule::new(model.cluster_means.clone())?.normalised_to(&quartet)?.into(),
        RuleKind::Classes => VisemeClassRule::new(mpeg4_classes())?.into(),
        RuleKind::Exact => ExactMatchRule.into(),
    })
}

impl<'m> Synthesizer<'m> {
    /// A synthesizer for `model` under `rule`.
    pub fn new(model: &'m Model, rule: RuleKind) -> Result<Synthesizer<'m>, Error> {
        let rule = rule_for(model, rule)?;
        let table = CostTable::new(&model.db, &rule)?;
        let mean_face = model.mean_face.iter().map(|&v| v as f32).collect();
        Ok(Synthesizer { model, rule, table, mean_face })
    }

    /// The rule in use.
    pub fn rule(&self) -> &dyn SubstitutionRule {
        &self.rule
    }

    /// Synthesises `alignment`: its phones become target triphones (SIL beyond the ends), the
    /// optimal candidates are time-warped onto its timing, filtered, reconstructed into the
    /// full face and given the requested expressions.
    pub fn synthesize(&self, alignment: &Alignment, options: &SynthOptions) -> Result<Synthesis, Error> {
        let selection =
            Selector::with_table(&self.model.db, &self.rule, &self.table)?.select_alignment(alignment)?;
        let coefficients = self.coefficients(alignment, &selection, options)?;
        let basis = &self.model.face_pca;
        let face = FaceLayout { mean_face: &self.mean_face, region: &self.model.face_region };
        let mut frames = triseme_animation::reconstruct(&coefficients, basis, &face)?;
        let mut library: Vec<Expression> = self.model.expressions.clone();
        library.extend(options.extra_expressions.iter().cloned());
        let timeline =
            triseme_animation::Timeline::covering(alignment.start(), alignment.end(), options.fps)?;
        triseme_animation::apply_expressions(
            &mut frames,
            &timeline,
            &library,
            &options.expressions,
            triseme_animation::DEFAULT_RAMP_SECONDS,
        )?;
        Ok(Synthesis {
            animation: Animation { fps: options.fps, frames, coefficients: Some(coefficients) },
            selection,
        })
    }

    /// The time-warped, filtered face coefficients (`T × k`) of a selection (averaged over
    /// `options.average` candidates per slot, see [`SynthOptions::average`]).
    pub fn coefficients(
        &self,
        alignment: &Alignment,
        selection: &Selection,
        options: &SynthOptions,
    ) -> Result<Matrix, Error> {
        let db = &self.model.db;
        let ranked = self.ranked_units(selection, options.average.max(1))?;
        let timeline =
            triseme_animation::Timeline::covering(alignment.start(), alignment.end(), options.fps)?;
        let mut sum: Option<Matrix> = None;
        for rank in 0..ranked.iter().map(Vec::len).max().unwrap_or(1) {
            let units: Vec<Unit> = ranked.iter().map(|r| r[rank.min(r.len() - 1)]).collect();
            // The chosen entries' frames, cut out of their recordings (kept alive for the tracks).
            let cuts: Vec<Option<(Matrix, f64, f64)>> = units
                .iter()
                .map(|u| match *u {
                    Unit::Entry(id) => Some(db.entry_frames(id)),
                    Unit::Neutral => None,
                })
                .collect();
            let mut choices = Vec::with_capacity(cuts.len());
            for (unit, cut) in units.iter().zip(&cuts) {
                let choice = match (unit, cut) {
                    (Unit::Entry(id), Some((frames, origin, fps))) => {
                        let entry = db.entry(*id).expect("selected entries exist");
                        let track = Track { frames, fps: *fps, origin: *origin };
                        // An alignment may end up to a frame after its recording (GRID's
                        // 74-frame utterances): keep the source span inside the track.
                        let clamp = |t: f64| t.clamp(track.start(), track.end());
                        PhoneChoice::Recorded(TriphoneSource {
                            track,
                            prev_start: clamp(entry.spans.prev_start),
                            centre_start: clamp(entry.spans.centre_start),
                            centre_end: clamp(entry.spans.centre_end),
                        })
                    }
                    _ => PhoneChoice::Neutral,
                };
                choices.push(choice);
            }
            let composition = Composition::new(alignment, choices, db.dim())?;
            let rendered = composition.render(&timeline)?;
            match &mut sum {
                None => sum = Some(rendered),
                Some(s) => s.as_mut_slice().iter_mut().zip(rendered.as_slice()).for_each(|(a, b)| *a += b),
            }
        }
        let mut out = sum.expect("at least one rank");
        let ranks = ranked.iter().map(Vec::len).max().unwrap_or(1) as f64;
        out.as_mut_slice().iter_mut().for_each(|v| *v /= ranks);
        if let Some(cutoff_hz) = options.cutoff_hz {
            LowPass { cutoff_hz, ..LowPass::default() }.apply(&mut out, options.fps)?;
        }
        Ok(out)
    }

    /// Per slot, the chosen unit followed by up to `k − 1` others in order of their local cost
    /// around the optimal path: θ + φ(chosen previous → it) + φ(it → chosen next).
    fn ranked_units(&self, selection: &Selection, k: usize) -> Result<Vec<Vec<Unit>>, Error> {
        let chosen: Vec<Unit> = selection.slots.iter().map(|s| s.candidate.unit).collect();
        if k <= 1 {
            return Ok(chosen.into_iter().map(|u| vec![u]).collect());
        }
        let db = &self.model.db;
        let selector = Selector::with_table(db, &self.rule, &self.table)?;
        let cost = triseme_selection::NegativeCosine;
        let mut out = Vec::with_capacity(chosen.len());
        for (i, slot) in selection.slots.iter().enumerate() {
            // Candidates come sorted by θ and φ only spans [−2, 2] per side: once k − 1 are
            // scored, one whose weighted θ alone exceeds the worst kept score by more than
            // the φ span cannot enter, nor can any after it.
            let mut scored: Vec<(f64, usize, Unit)> = Vec::new();
            let span = if i > 0 { 2.0 } else { 0.0 } + if i + 1 < chosen.len() { 2.0 } else { 0.0 };
            for (j, c) in selector.candidates(&slot.target)?.into_iter().enumerate() {
                if c.unit == slot.candidate.unit {
                    continue;
                }
                if scored.len() >= k - 1 {
                    scored.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
                    scored.truncate(k - 1);
                    if THETA_WEIGHT * c.theta - span / 2.0 > scored[k - 2].0 {
                        break;
                    }
                }
                let here = db.join_point(c.unit);
                let mut local = THETA_WEIGHT * c.theta;
                if i > 0 {
                    local += triseme_core::ConcatenationCost::cost(&cost, db.join_point(chosen[i - 1]), here);
                }
                if i + 1 < chosen.len() {
                    local += triseme_core::ConcatenationCost::cost(&cost, here, db.join_point(chosen[i + 1]));
                }
                scored.push((local, j, c.unit));
            }
            scored.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
            let mut units = vec![slot.candidate.unit];
            units.extend(scored.into_iter().take(k - 1).map(|(_, _, u)| u));
            out.push(units);
        }
        Ok(out)
    }
}

/// Cost of showing another phoneme with the same quartet. The paper's cost is 0, and the
/// substitution crate's default tie-breaker 0.1 keeps exact phonemes first among equals; but a
/// learned table puts many phonemes on one quartet (GRID: ten on `0000`), and against a
/// concatenation cost that spans 2 a 0.1 tie-breaker lets φ swap phonemes freely. Chosen on a
/// validation split of GRID (docs/synthesis.md): 0.9, just below one digit.
pub const SAME_QUARTET_COST: f64 = 0.9;

/// Default of [`SynthOptions::average`], chosen on a validation split of GRID
/// (docs/synthesis.md).
pub const DEFAULT_AVERAGE: usize = 24;

/// Default low-pass cut-off (Hz), chosen on a validation split of GRID (docs/synthesis.md):
/// still above the 4–5 Hz syllable rate and the bulk of articulatory motion.
pub const DEFAULT_CUTOFF_HZ: f64 = 8.0;

/// In the ranking of extra candidates for averaging, θ counts this many times more than φ:
/// averaging wants many good instances of the target triphone, so substitutes only fill in
/// when few exact ones exist.
const THETA_WEIGHT: f64 = 10.0;

/// Parses `NAME:INTENSITY@START-END` (the CLI's `--expression`).
pub fn parse_expression_use(text: &str) -> Result<ExpressionUse, String> {
    let err = || format!("expression {text:?}: expected NAME:INTENSITY@START-END, e.g. happy:0.8@0.5-2.0");
    let (name, rest) = text.split_once(':').ok_or_else(err)?;
    let (intensity, span) = rest.split_once('@').ok_or_else(err)?;
    let (start, end) = span.split_once('-').ok_or_else(err)?;
    let num = |s: &str| s.trim().parse::<f64>().map_err(|_| err());
    let (intensity, start, end) = (num(intensity)?, num(start)?, num(end)?);
    if !(intensity.is_finite() && start.is_finite() && end.is_finite() && end > start && start >= 0.0) {
        return Err(format!("expression {text:?}: need finite numbers and 0 <= START < END"));
    }
    Ok(ExpressionUse { name: name.trim().to_owned(), intensity, start, end })
}
