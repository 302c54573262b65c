//! Synthesis: a target alignment → the optimal triphone sequence → a time-warped, filtered,
//! reconstructed animation (paper §6).

use std::str::FromStr;

use serde::{Deserialize, Serialize};
use triseme_animation::{
    Composition, Expression, ExpressionUse, FaceLayout, LowPass, PhoneChoice, Track, TriphoneSource,
};
use triseme_core::{
    Alignment, Animation, ConcatenationCost, Matrix, Phoneme, SubstitutionRule, UnitSelector,
};
use triseme_selection::{CostTable, Selection, SelectionError, Selector, Unit};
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
    /// Trajectory-guided selection ([`crate::guided`]); needs a synthesizer with a window
    /// predictor ([`Synthesizer::with_window`]). `None` is the θ/φ selection of the paper.
    pub guide: Option<crate::guided::GuideOptions>,
}

impl Default for SynthOptions {
    /// The default synthesis, [`SynthMode::Hybrid`].
    fn default() -> Self {
        SynthOptions::mode(SynthMode::Hybrid)
    }
}

/// The synthesis methods (`--synthesis`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum SynthMode {
    /// The default: the paper's lattice with the 16 best units per slot averaged, blended with
    /// the model's learned target trajectory, liveliness restored and bilabials closed
    /// ([`DEFAULT_GUIDE`], `docs/synthesis.md`).
    Hybrid,
    /// The previous default: the 24 best units per slot averaged (no target).
    Averaged,
    /// The paper as published: one optimal triphone sequence (`--average 1`).
    Paper,
}

impl SynthMode {
    /// All three, in a fixed order.
    pub const ALL: [SynthMode; 3] = [SynthMode::Hybrid, SynthMode::Averaged, SynthMode::Paper];

    /// The name used on the command line.
    pub fn name(self) -> &'static str {
        match self {
            SynthMode::Hybrid => "hybrid",
            SynthMode::Averaged => "averaged",
            SynthMode::Paper => "paper",
        }
    }
}

impl std::fmt::Display for SynthMode {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for SynthMode {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        SynthMode::ALL
            .into_iter()
            .find(|m| m.name().eq_ignore_ascii_case(s.trim()))
            .ok_or_else(|| format!("unknown synthesis {s:?} (expected hybrid, averaged or paper)"))
    }
}

impl SynthOptions {
    /// The options of one synthesis method at the default frame rate and cut-off.
    pub fn mode(mode: SynthMode) -> SynthOptions {
        let base = SynthOptions {
            fps: triseme_animation::DEFAULT_FPS,
            cutoff_hz: Some(DEFAULT_CUTOFF_HZ),
            expressions: Vec::new(),
            extra_expressions: Vec::new(),
            average: DEFAULT_AVERAGE,
            guide: None,
        };
        match mode {
            SynthMode::Hybrid => SynthOptions {
                guide: Some(DEFAULT_GUIDE),
                average: DEFAULT_HYBRID_AVERAGE,
                cutoff_hz: Some(DEFAULT_HYBRID_CUTOFF_HZ),
                ..base
            },
            SynthMode::Averaged => base,
            SynthMode::Paper => SynthOptions { average: 1, ..base },
        }
    }

    /// Sets the units averaged per slot (in the hybrid mode too).
    pub fn with_average(mut self, average: usize) -> SynthOptions {
        self.average = average;
        if let Some(g) = &mut self.guide {
            g.average = average;
        }
        self
    }
}

/// The hybrid synthesis's settings, chosen by `cargo xtask experiment tune` on two validation
/// folds of the GRID dev data, never the test split (`docs/synthesis.md`): the paper's
/// lattice's 16 best units per slot, 30 % units and 70 % the target trajectory, coefficients
/// scaled by 1.12, 0.25 of the detail added back, bilabials pulled 70 % of the way to their
/// closed shape (and [`SAME_QUARTET_COST`] 0.6).
pub const DEFAULT_GUIDE: crate::guided::GuideOptions = crate::guided::GuideOptions {
    candidates: 200,
    target: 1.0,
    theta: 1.0,
    join: 0.2,
    average: DEFAULT_HYBRID_AVERAGE,
    blend: 0.3,
    gain: 1.12,
    guided: false,
    detail: 0.25,
    closure: 0.7,
};

/// Units averaged per slot in the hybrid synthesis (its target trajectory carries the
/// accuracy that the averaged synthesis gets from 24), chosen with [`DEFAULT_GUIDE`].
pub const DEFAULT_HYBRID_AVERAGE: usize = 16;

/// The result of one synthesis.
#[derive(Debug, Clone)]
pub struct Synthesis {
    /// The animation, in the model's aligned reference frame (pixel-like units).
    pub animation: Animation,
    /// The optimal selection (θ, φ, total cost, chosen triphones).
    pub selection: Selection,
}

/// Synthesises with one model under one rule; cheap to reuse across utterances.
///
/// The stages are swappable: [`Synthesizer::with_rule`] takes any [`SubstitutionRule`],
/// [`Synthesizer::with_cost`] any [`ConcatenationCost`] (the default is the paper's −cos α,
/// [`triseme_selection::NegativeCosine`], through its fast bulk kernel). The four built-in rules
/// ([`Synthesizer::new`]) are one configuration of the same path.
pub struct Synthesizer<'m> {
    model: &'m Model,
    rule: Box<dyn SubstitutionRule + Send + Sync + 'm>,
    rule_name: String,
    cost: Option<Box<dyn ConcatenationCost + Send + Sync + 'm>>,
    unit_selector: Option<(String, crate::builder::BoxedSelector<'m>)>,
    table: CostTable,
    mean_face: Vec<f32>,
    window: Option<std::borrow::Cow<'m, triseme_window::WindowModel>>,
    closed: Vec<(Phoneme, Vec<f64>)>,
}

impl std::fmt::Debug for Synthesizer<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Synthesizer")
            .field("rule", &self.rule_name)
            .field("custom_cost", &self.cost.is_some())
            .field("unit_selector", &self.unit_selector.as_ref().map(|(n, _)| n))
            .finish_non_exhaustive()
    }
}

/// Builds the substitution rule `kind` for `model`.
pub fn rule_for(model: &Model, kind: RuleKind) -> Result<AnyRule, Error> {
    rule_with_cost(model, kind, SAME_QUARTET_COST)
}

/// [`rule_for`] with another same-quartet substitution cost (the quartet rule's, and the scale
/// the PCA rule is normalised to).
pub fn rule_with_cost(model: &Model, kind: RuleKind, same_quartet_cost: f64) -> Result<AnyRule, Error> {
    let quartet = QuartetRule::new(model.table.clone()).with_same_quartet_cost(same_quartet_cost)?;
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
        Synthesizer::with_same_quartet_cost(model, rule, SAME_QUARTET_COST)
    }

    /// A synthesizer for `model` under `rule`, with another cost of substituting a phoneme with
    /// the same quartet ([`SAME_QUARTET_COST`] by default; `same-quartet` in
    /// [`crate::tuning::Overrides`]).
    pub fn with_same_quartet_cost(
        model: &'m Model,
        rule: RuleKind,
        same_quartet_cost: f64,
    ) -> Result<Synthesizer<'m>, Error> {
        let rule = rule_with_cost(model, rule, same_quartet_cost)?;
        let name = rule.name().to_owned();
        Synthesizer::with_rule(model, rule, &name)
    }

    /// A synthesizer for `model` under any substitution rule (a custom one is built at synthesis
    /// time from the model's data, e.g. its [`Model::table`] or [`Model::cluster_means`]);
    /// `name` names it in reports and `Debug`.
    pub fn with_rule<R: SubstitutionRule + Send + Sync + 'm>(
        model: &'m Model,
        rule: R,
        name: &str,
    ) -> Result<Synthesizer<'m>, Error> {
        let table = CostTable::new(&model.db, &rule)?;
        let mean_face = model.mean_face.iter().map(|&v| v as f32).collect();
        let closed = crate::guided::closed_shapes(&model.db);
        let window = model.target.as_ref().map(std::borrow::Cow::Borrowed);
        Ok(Synthesizer {
            model,
            rule: Box::new(rule),
            rule_name: name.to_owned(),
            cost: None,
            unit_selector: None,
            table,
            mean_face,
            window,
            closed,
        })
    }

    /// The same synthesizer with another concatenation cost φ (by default the paper's −cos α).
    /// The optimal path stays exact; the ranking of extra candidates for averaging prunes by the
    /// cost's [`ConcatenationCost::range`] when it has one, and scores every candidate otherwise.
    pub fn with_cost<C: ConcatenationCost + Send + Sync + 'm>(mut self, cost: C) -> Synthesizer<'m> {
        self.cost = Some(Box::new(cost));
        self
    }

    /// The same synthesizer with another unit selector (by default the exact shortest path):
    /// `unit_selector` picks one candidate per slot of the full candidate lists under this
    /// synthesizer's rule and cost ([`triseme_selection::Selector::select_with`]); `name`
    /// names it in errors and `Debug`; its failure, or a choice that does not fit the lattice,
    /// is an [`Error::Stage`] naming it. Its path is what [`Synthesizer::select`] returns and
    /// what averaged, paper and (unguided) hybrid synthesis warp; guided hybrid synthesis
    /// ([`crate::guided::GuideOptions::guided`]) ranks units by its own search, and the
    /// stream's fixed-lag search ([`crate::stream`]) stays exact.
    pub fn with_selector<U: UnitSelector + Send + Sync + 'm>(
        mut self,
        name: &str,
        unit_selector: U,
    ) -> Synthesizer<'m> {
        self.unit_selector = Some((name.to_owned(), crate::builder::boxed_selector(unit_selector)));
        self
    }

    /// The rule's name (`quartet`, `pca`, `classes`, `exact`, or the name given to
    /// [`Synthesizer::with_rule`]).
    pub fn rule_name(&self) -> &str {
        &self.rule_name
    }

    /// A selector over the model's database with this synthesizer's rule, table and cost.
    fn selector(&self) -> Result<Selector<'_>, Error> {
        let selector = Selector::with_table(&self.model.db, &*self.rule, &self.table)?;
        Ok(match &self.cost {
            Some(cost) => selector.with_cost(&**cost),
            None => selector,
        })
    }

    /// The same synthesizer with another learned target trajectory (by default the model's
    /// own, [`Model::target`]).
    pub fn with_window(mut self, window: triseme_window::WindowModel) -> Synthesizer<'m> {
        self.window = Some(std::borrow::Cow::Owned(window));
        self
    }

    /// Whether a target predictor is available (hybrid synthesis needs one).
    pub fn has_target(&self) -> bool {
        self.window.is_some()
    }

    /// The rule in use.
    pub fn rule(&self) -> &dyn SubstitutionRule {
        &*self.rule
    }

    /// The optimal selection (the paper's shortest path) for `alignment`, or the custom unit
    /// selector's ([`Synthesizer::with_selector`]).
    pub fn select(&self, alignment: &Alignment) -> Result<Selection, Error> {
        let selector = self.selector()?;
        match &self.unit_selector {
            None => Ok(selector.select_alignment(alignment)?),
            Some((name, custom)) => {
                let phones: Vec<Phoneme> = alignment.segments().iter().map(|s| s.phoneme).collect();
                let targets = triseme_core::Triphone::sequence(&phones);
                let stage = |message| Error::Stage { stage: "unit selector", name: name.clone(), message };
                // The custom selector's own failure, or a choice of it that does not fit the
                // lattice, is named as its; any other error is the selection's.
                selector.select_with(&targets, &**custom).map_err(|e| match e {
                    SelectionError::UnitSelector { message } => stage(message),
                    e @ SelectionError::InvalidChoice { .. } => stage(e.to_string()),
                    e => e.into(),
                })
            }
        }
    }

    /// Synthesises `alignment`: its phones become target triphones (SIL beyond the ends), the
    /// optimal candidates are time-warped onto its timing, filtered, reconstructed into the
    /// full face and given the requested expressions.
    pub fn synthesize(&self, alignment: &Alignment, options: &SynthOptions) -> Result<Synthesis, Error> {
        // The hybrid's target trajectory does not depend on the selection: both at once.
        let (selection, target) = match (&options.guide, &self.window) {
            (Some(_), Some(window)) => {
                let (selection, target) =
                    rayon::join(|| self.select(alignment), || self.target(window, alignment, options));
                (selection?, Some(target?))
            }
            _ => (self.select(alignment)?, None),
        };
        let coefficients = self.coefficients_with(alignment, &selection, options, target)?;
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
        self.coefficients_with(alignment, selection, options, None)
    }

    /// The target predictor's trajectory for `alignment` on the output timeline.
    fn target(
        &self,
        window: &triseme_window::WindowModel,
        alignment: &Alignment,
        options: &SynthOptions,
    ) -> Result<Matrix, Error> {
        let timeline =
            triseme_animation::Timeline::covering(alignment.start(), alignment.end(), options.fps)?;
        let model_fps = self.model.db.utterances().first().map_or(options.fps, |u| u.fps());
        crate::window::predict(window, model_fps, alignment, timeline.start(), options.fps, timeline.frames())
    }

    /// [`Synthesizer::coefficients`] with the hybrid's target trajectory already predicted
    /// (`None`: predicted here when the options need it).
    fn coefficients_with(
        &self,
        alignment: &Alignment,
        selection: &Selection,
        options: &SynthOptions,
        target: Option<Matrix>,
    ) -> Result<Matrix, Error> {
        let db = &self.model.db;
        let timeline =
            triseme_animation::Timeline::covering(alignment.start(), alignment.end(), options.fps)?;
        let mut guide_target = None;
        let ranked = match (&options.guide, &self.window) {
            (Some(guide), Some(window)) => {
                let target = match target {
                    Some(t) => t,
                    None => self.target(window.as_ref(), alignment, options)?,
                };
                let ranked = if guide.guided {
                    let selector = self.selector()?;
                    crate::guided::ranked_units(
                        db,
                        &selector,
                        alignment,
                        &target,
                        timeline.start(),
                        options.fps,
                        guide,
                    )?
                } else {
                    self.ranked_units(selection, guide.average.max(1))?
                };
                guide_target = Some((target, *guide));
                ranked
            }
            (Some(_), None) => {
                return Err(Error::Insufficient(
                    "this model has no target predictor, which hybrid synthesis needs (it was built with \
                     `target.kind = \"none\"` or by a triseme before format version 3): rebuild it with \
                     `triseme build`, or synthesise with `--synthesis averaged` or `--synthesis paper`"
                        .into(),
                ));
            }
            (None, _) => self.ranked_units(selection, options.average.max(1))?,
        };
        let mut out = self.average_compositions(alignment, &ranked, &timeline)?;
        if let Some((target, guide)) = &guide_target {
            let a = guide.blend;
            out.as_mut_slice()
                .iter_mut()
                .zip(target.as_slice())
                .for_each(|(o, t)| *o = a * *o + (1.0 - a) * t);
        }
        if let Some(cutoff_hz) = options.cutoff_hz {
            LowPass { cutoff_hz, ..LowPass::default() }.apply(&mut out, options.fps)?;
        }
        if let Some((_, guide)) = &guide_target {
            if guide.gain != 1.0 {
                out.as_mut_slice().iter_mut().for_each(|v| *v *= guide.gain);
            }
            crate::guided::add_detail(&mut out, guide.detail);
            crate::guided::apply_closure(
                &mut out,
                alignment,
                &self.closed,
                timeline.start(),
                options.fps,
                guide.closure,
            );
        }
        Ok(out)
    }

    /// The mean of the compositions of rank 0, 1, … of `ranked` (one list per slot). A slot
    /// with fewer units than the longest list cycles through its own, so each of its units
    /// gets (nearly) the same weight — not the last-ranked one all the remaining ranks.
    fn average_compositions(
        &self,
        alignment: &Alignment,
        ranked: &[Vec<Unit>],
        timeline: &triseme_animation::Timeline,
    ) -> Result<Matrix, Error> {
        let db = &self.model.db;
        let ranks = ranked.iter().map(Vec::len).max().unwrap_or(1).max(1);
        // Each rank's composition is independent: rendered side by side, summed in rank order
        // (so the same bits as one after another).
        use rayon::prelude::*;
        let rendered: Vec<Result<Matrix, Error>> = (0..ranks)
            .into_par_iter()
            .map(|rank| {
                let units: Vec<Unit> = ranked.iter().map(|r| r[rank % r.len()]).collect();
                with_composition(db, alignment, &units, |c| Ok(c.render(timeline)?))
            })
            .collect();
        let mut sum: Option<Matrix> = None;
        // The lowest failing rank's error, as one after another would report it.
        for rendered in rendered {
            let rendered = rendered?;
            match &mut sum {
                None => sum = Some(rendered),
                Some(s) => s.as_mut_slice().iter_mut().zip(rendered.as_slice()).for_each(|(a, b)| *a += b),
            }
        }
        let mut out = sum.expect("at least one rank");
        out.as_mut_slice().iter_mut().for_each(|v| *v /= ranks as f64);
        Ok(out)
    }

    /// Per slot, the chosen unit followed by up to `k − 1` others in order of their local cost
    /// around the optimal path: θ + φ(chosen previous → it) + φ(it → chosen next).
    fn ranked_units(&self, selection: &Selection, k: usize) -> Result<Vec<Vec<Unit>>, Error> {
        let chosen: Vec<Unit> = selection.slots.iter().map(|s| s.candidate.unit).collect();
        if k <= 1 {
            return Ok(chosen.into_iter().map(|u| vec![u]).collect());
        }
        let selector = self.selector()?;
        let mut out = Vec::with_capacity(chosen.len());
        for (i, slot) in selection.slots.iter().enumerate() {
            let prev = i.checked_sub(1).map(|p| chosen[p]);
            let next = chosen.get(i + 1).copied();
            out.push(self.rank_slot(&selector, &slot.target, slot.candidate.unit, prev, next, k)?);
        }
        Ok(out)
    }

    /// The model, a selector over its table, the target predictor and the closed shapes: what
    /// the streaming synthesis ([`crate::stream`]) shares with this synthesizer.
    #[allow(clippy::type_complexity)]
    pub(crate) fn stream_parts(
        &self,
    ) -> Result<(&'m Model, Selector<'_>, Option<&triseme_window::WindowModel>, &[(Phoneme, Vec<f64>)]), Error>
    {
        let selector = Selector::with_table(&self.model.db, &self.rule, &self.table)?;
        Ok((self.model, selector, self.window.as_deref(), &self.closed))
    }

    /// One slot of [`Synthesizer::ranked_units`]: `chosen` followed by up to `k − 1` other
    /// candidates of `target` by θ + φ(`prev` → it) + φ(it → `next`) (the neighbours' chosen
    /// units, `None` at an end). Shared with the streaming synthesis ([`crate::stream`]).
    pub(crate) fn rank_slot(
        &self,
        selector: &Selector<'_>,
        target: &triseme_core::Triphone,
        chosen: Unit,
        prev: Option<Unit>,
        next: Option<Unit>,
        k: usize,
    ) -> Result<Vec<Unit>, Error> {
        let db = &self.model.db;
        let default_cost = triseme_selection::NegativeCosine;
        let cost: &dyn ConcatenationCost = match &self.cost {
            Some(c) => &**c,
            None => &default_cost,
        };
        // φ's width per side (2 for −cos α); without one, nothing is pruned.
        let width = cost.range().unwrap_or(f64::INFINITY);
        // Candidates come sorted by θ and φ only spans its width per side: once k − 1 are
        // scored, one whose weighted θ alone exceeds the worst kept score by more than
        // the φ span cannot enter, nor can any after it.
        let mut scored: Vec<(f64, usize, Unit)> = Vec::new();
        let span = if prev.is_some() { width } else { 0.0 } + if next.is_some() { width } else { 0.0 };
        for (j, c) in selector.candidates(target)?.into_iter().enumerate() {
            if c.unit == chosen {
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
            if let Some(p) = prev {
                local += cost.cost(db.join_point(p), here);
            }
            if let Some(n) = next {
                local += cost.cost(here, db.join_point(n));
            }
            scored.push((local, j, c.unit));
        }
        scored.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        let mut units = vec![chosen];
        units.extend(scored.into_iter().take(k - 1).map(|(_, _, u)| u));
        Ok(units)
    }
}

/// Calls `f` with the [`Composition`] of `units` (one per phone of `alignment`) over `db`'s
/// recordings: each entry's frames are cut out of its recording and kept alive for the call.
/// Offline synthesis and the stream compose the same way through this.
pub(crate) fn with_composition<T>(
    db: &triseme_selection::TriphoneDb,
    alignment: &Alignment,
    units: &[Unit],
    f: impl FnOnce(&Composition<'_>) -> Result<T, Error>,
) -> Result<T, Error> {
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
                let entry = db.entry(*id).ok_or_else(|| {
                    Error::Insufficient(format!("triphone entry {id:?} is not in the model's database"))
                })?;
                let track = Track { frames, fps: *fps, origin: *origin };
                // An alignment may end up to a frame after its recording (GRID's 74-frame
                // utterances): keep the source span inside the track.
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
    f(&Composition::new(alignment, choices, db.dim())?)
}

/// Cost of showing another phoneme with the same quartet. The paper's cost is 0, and the
/// substitution crate's default tie-breaker 0.1 keeps exact phonemes first among equals; but a
/// learned table puts many phonemes on one quartet (GRID: ten on `0000`), and against a
/// concatenation cost that spans 2 a 0.1 tie-breaker lets φ swap phonemes freely. Chosen by
/// `cargo xtask experiment tune` for the hybrid synthesis (docs/synthesis.md): 0.6 (0.9 before,
/// chosen for the averaged synthesis with the 2-D scorer). It is the rule's, so it applies to
/// every synthesis mode.
pub const SAME_QUARTET_COST: f64 = 0.6;

/// Default of [`SynthOptions::average`], chosen on a validation split of GRID
/// (docs/synthesis.md).
pub const DEFAULT_AVERAGE: usize = 24;

/// The most units a slot may average (`--average`, `average=` in [`crate::tuning::Overrides`]).
pub const MAX_AVERAGE: usize = 64;

/// Default low-pass cut-off (Hz) of the averaged and paper syntheses, chosen on a validation
/// split of GRID (docs/synthesis.md): still above the 4–5 Hz syllable rate and the bulk of
/// articulatory motion.
pub const DEFAULT_CUTOFF_HZ: f64 = 8.0;

/// Default low-pass cut-off (Hz) of the hybrid synthesis, chosen by `cargo xtask experiment
/// tune` (docs/synthesis.md): its target trajectory is smooth already, and the units' faster
/// motion is what the liveliness bars want kept.
pub const DEFAULT_HYBRID_CUTOFF_HZ: f64 = 10.0;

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
