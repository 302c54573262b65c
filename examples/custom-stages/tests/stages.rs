//! Each test builds or synthesises the bundled GRID fixture with one stage swapped for this
//! package's own, and checks that the output changes the way that stage says it should.

use std::path::{Path, PathBuf};
use std::sync::{Mutex, OnceLock};

use custom_stages::{
    CentroidRegistration, Greedy, KeyShapeBasis, KeyShapes, MouthCsv, PcaEmbedding, PositionJump, RangeCoder,
    SameClassRule, broad_class,
};
use triseme::stages::pca::Pca;
use triseme::stages::selection::{NegativeCosine, Selection, Selector, Unit};
use triseme::{
    BuildConfig, BuildReport, Builder, Corpus, Model, Quiet, RuleKind, SynthMode, SynthOptions, Synthesizer,
};
use triseme_core::{
    Alignment, ConcatenationCost, Exporter, FitBasis, LatticeNode, LinearBasis, Matrix, UnitSelector,
    VisemeCoder,
};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// The default configuration without the target predictor (the hybrid synthesis's MLPs are
/// not what these tests are about, and training them takes most of a build).
fn config() -> &'static BuildConfig {
    static CONFIG: OnceLock<BuildConfig> = OnceLock::new();
    CONFIG.get_or_init(|| {
        let mut config = BuildConfig::default();
        config.target.kind = triseme::config::TargetKind::None;
        config
    })
}

/// The fixture without the two utterances `triseme demo` holds out (so synthesising
/// [`utterance`] has to substitute).
fn corpus() -> &'static Corpus {
    static CORPUS: OnceLock<Corpus> = OnceLock::new();
    CORPUS.get_or_init(|| {
        let all = triseme::corpus::load(&root().join("fixtures/grid-s1"), &config().corpus, &|| {}).unwrap();
        all.split(&["swao4n".to_owned(), "swao7a".to_owned()]).unwrap().0
    })
}

/// The model of the default stages, and its build report.
fn default_build() -> &'static (Model, BuildReport) {
    static MODEL: OnceLock<(Model, BuildReport)> = OnceLock::new();
    MODEL.get_or_init(|| Builder::new(config()).build(corpus(), &Quiet).unwrap())
}

/// The model of the default stages.
fn default_model() -> &'static Model {
    &default_build().0
}

/// `model` survives its bundle as data: loaded back from its bytes (without any custom code)
/// it is the same model, and it synthesises the same finite frames (under the quartet rule).
fn round_trips_and_synthesises(model: &Model, name: &str) -> triseme::Synthesis {
    let again = Model::from_bytes(&model.to_bytes().unwrap(), name).unwrap();
    assert_eq!(&again, model);
    let out = quartet_synthesis(&again);
    assert_eq!(out.animation.frames, quartet_synthesis(model).animation.frames);
    assert!(out.animation.frames.as_slice().iter().all(|v| v.is_finite()));
    out
}

fn quartet_synthesis(model: &Model) -> triseme::Synthesis {
    Synthesizer::new(model, RuleKind::Quartet).unwrap().synthesize(&utterance(), &averaged()).unwrap()
}

#[test]
fn translation_only_registration_centres_the_stable_points_and_keeps_more_head_motion() {
    let stable = default_model().registrar.config().stable.clone();
    let ours = CentroidRegistration { stable: stable.clone(), scale: config().corpus.coordinate_scale };
    let (model, report) =
        Builder::new(config()).registration("centroid", ours).build(corpus(), &Quiet).unwrap();
    let (default, default_report) = default_build();
    // The mean face's stable landmarks are centred on the origin (each registered frame's are).
    let mut centre = [0.0f64; 3];
    for &i in &stable {
        for (k, c) in centre.iter_mut().enumerate() {
            *c += model.mean_face[3 * i + k] / stable.len() as f64;
        }
    }
    assert!(centre.iter().all(|c| c.abs() < 1e-3), "{centre:?}");
    // Translation alone leaves head rotation and scale in: the stable landmarks spread more
    // than after the similarity registration.
    assert!(
        report.stable_median_px > default_report.stable_median_px,
        "{} vs {}",
        report.stable_median_px,
        default_report.stable_median_px
    );
    assert_ne!(model.mean_face, default.mean_face);
    let ours = round_trips_and_synthesises(&model, "centroid.tsm");
    assert_ne!(ours.animation.frames, quartet_synthesis(default).animation.frames);
    // A failing registration is an error naming the stage and the recording.
    let bad = CentroidRegistration { stable: vec![10_000], scale: [1.0; 3] };
    let e = Builder::new(config()).registration("centroid", bad).build(corpus(), &Quiet).unwrap_err();
    let text = e.to_string();
    assert!(matches!(e, triseme::Error::Stage { stage: "registration", .. }), "{text}");
    assert!(text.contains("(centroid)") && text.contains(".npy") && text.contains("10000"), "{text}");
}

/// [`KeyShapes`], keeping a copy of the basis it fitted.
struct Recorded<'a>(&'a Mutex<Option<KeyShapeBasis>>);

impl FitBasis for Recorded<'_> {
    type Basis = KeyShapeBasis;
    type Error = custom_stages::StageError;

    fn fit(&self, samples: &Matrix, components: usize) -> Result<KeyShapeBasis, Self::Error> {
        let basis = KeyShapes.fit(samples, components)?;
        *self.0.lock().unwrap() = Some(basis.clone());
        Ok(basis)
    }
}

/// [`KeyShapes`] with every axis doubled in length (coefficients halved): a consistent basis,
/// but not an orthonormal one, which the model cannot store.
struct Doubled;

struct DoubledBasis(KeyShapeBasis);

impl FitBasis for Doubled {
    type Basis = DoubledBasis;
    type Error = custom_stages::StageError;

    fn fit(&self, samples: &Matrix, components: usize) -> Result<DoubledBasis, Self::Error> {
        Ok(DoubledBasis(KeyShapes.fit(samples, components)?))
    }
}

impl LinearBasis for DoubledBasis {
    type Error = custom_stages::StageError;

    fn project(&self, x: &[f64]) -> Result<Vec<f64>, Self::Error> {
        Ok(self.0.project(x)?.iter().map(|c| c / 2.0).collect())
    }

    fn reconstruct(&self, coefficients: &[f64]) -> Result<Vec<f64>, Self::Error> {
        self.0.reconstruct(&coefficients.iter().map(|c| c * 2.0).collect::<Vec<_>>())
    }
}

/// `stored` is `fitted` as data: the same mean, its axes in the order of the variance they
/// explain (each to re-orthonormalisation's rounding), and it maps as `fitted` does.
fn assert_stored(stored: &Pca, fitted: &KeyShapeBasis) {
    let scale = stored.mean().iter().map(|v| v.abs()).fold(1.0, f64::max);
    let mean = fitted.reconstruct(&vec![0.0; fitted.axes().len()]).unwrap();
    assert!(stored.mean().iter().zip(&mean).all(|(a, b)| (a - b).abs() <= 1e-9 * scale));
    assert_eq!(stored.components(), fitted.axes().len());
    // Stored component i is fitted axis order[i].
    let mut order: Vec<usize> = Vec::new();
    for i in 0..stored.components() {
        let close = |a: &[f64]| a.iter().zip(stored.component(i)).all(|(a, b)| (a - b).abs() < 1e-6);
        let j = (0..fitted.axes().len()).find(|j| !order.contains(j) && close(&fitted.axes()[*j]));
        order.push(j.unwrap_or_else(|| panic!("stored component {i} is none of the fitted axes")));
    }
    assert!(stored.explained_variance().windows(2).all(|w| w[0] >= w[1]));
    let x: Vec<f64> = mean.iter().enumerate().map(|(i, m)| m + (i % 7) as f64 - 3.0).collect();
    let ours = fitted.project(&x).unwrap();
    let theirs = stored.project(&x).unwrap();
    let norm = x.iter().zip(&mean).map(|(x, m)| (x - m).powi(2)).sum::<f64>().sqrt();
    for (i, &j) in order.iter().enumerate() {
        assert!((theirs[i] - ours[j]).abs() < 1e-6 * norm, "{} vs {}", theirs[i], ours[j]);
    }
}

#[test]
fn key_shape_bases_are_what_the_model_keeps_and_explain_less_variance_than_pca() {
    let (face, lips) = (Mutex::new(None), Mutex::new(None));
    let (model, report) = Builder::new(config())
        .face_basis("key shapes", Recorded(&face))
        .lip_basis("key shapes", Recorded(&lips))
        .build(corpus(), &Quiet)
        .unwrap();
    let (default, default_report) = default_build();
    // The fitted bases are the model's, stored as data.
    assert_stored(&model.face_pca, face.lock().unwrap().as_ref().unwrap());
    assert_stored(&model.lip_pca, lips.lock().unwrap().as_ref().unwrap());
    let (ours, pca) = (&model.face_pca, &default.face_pca);
    assert_eq!((ours.dim(), ours.components()), (pca.dim(), pca.components()));
    assert_eq!(report.face_subsample, default_report.face_subsample);
    // The same samples, so the same mean; PCA's first direction holds the most variance of any,
    // and its first k the most of any k-dimensional basis.
    let scale = pca.mean().iter().map(|v| v.abs()).fold(1.0, f64::max);
    assert!(ours.mean().iter().zip(pca.mean()).all(|(a, b)| (a - b).abs() < 1e-9 * scale));
    assert!(ours.explained_variance()[0] < pca.explained_variance()[0]);
    let sum = |p: &Pca| p.explained_variance_ratio().iter().sum::<f64>();
    assert!(sum(ours) < sum(pca), "{} vs {}", sum(ours), sum(pca));
    assert!((report.face_explained - sum(ours)).abs() < 1e-12);
    assert!(report.lip_explained < default_report.lip_explained);
    assert!((report.lip_explained - sum(&model.lip_pca)).abs() < 1e-12);
    // Synthesis reconstructs through the stored components, from the bundle as well.
    let out = round_trips_and_synthesises(&model, "keyshapes.tsm");
    assert_ne!(out.animation.frames, quartet_synthesis(default).animation.frames);
    // A basis the model cannot store as data is refused, naming the stage.
    let e = Builder::new(config()).face_basis("doubled", Doubled).build(corpus(), &Quiet).unwrap_err();
    let text = e.to_string();
    assert!(matches!(e, triseme::Error::Stage { stage: "face basis", .. }), "{text}");
    assert!(text.contains("(doubled)") && text.contains("orthonormal"), "{text}");
}

/// A unit selector that fails, or one that chooses a candidate beyond its slot.
enum Wrong {
    Fails,
    Beyond,
}

impl UnitSelector for Wrong {
    type Error = std::io::Error;

    fn select(
        &self,
        slots: &[Vec<LatticeNode<'_>>],
        _: &dyn ConcatenationCost,
    ) -> Result<Vec<usize>, std::io::Error> {
        match self {
            Wrong::Fails => Err(std::io::Error::other("no path today")),
            Wrong::Beyond => Ok(slots.iter().map(Vec::len).collect()),
        }
    }
}

#[test]
fn a_greedy_selector_takes_the_locally_best_unit_and_is_no_better_than_the_shortest_path() {
    let model = default_model();
    let utt = utterance();
    let greedy = Synthesizer::new(model, RuleKind::Quartet).unwrap().with_selector("greedy", Greedy);
    let exact = Synthesizer::new(model, RuleKind::Quartet).unwrap();
    let a = greedy.select(&utt).unwrap();
    let b = exact.select(&utt).unwrap();
    // Each slot: the candidate with the least θ + φ from the previous choice, over the slot's
    // full candidate list.
    let rule = triseme::synth::rule_for(model, RuleKind::Quartet).unwrap();
    let selector = Selector::new(&model.db, &rule).unwrap();
    let join = |u: Unit| model.db.join_point(u);
    let mut prev: Option<Unit> = None;
    for slot in &a.slots {
        let list = selector.candidates(&slot.target).unwrap();
        let local = |u: Unit, theta: f64| theta + prev.map_or(0.0, |p| NegativeCosine.cost(join(p), join(u)));
        let best = list.iter().map(|c| local(c.unit, c.theta)).fold(f64::INFINITY, f64::min);
        assert_eq!(local(slot.candidate.unit, slot.candidate.theta), best, "{}", slot.target);
        prev = Some(slot.candidate.unit);
    }
    // Its total is its path's Σ θ + Σ φ, never below the shortest path's; here it is another
    // path, so the animation differs.
    let units = |s: &Selection| s.slots.iter().map(|x| x.candidate.unit).collect::<Vec<_>>();
    let u = units(&a);
    let theta: f64 = a.slots.iter().map(|x| x.candidate.theta).sum();
    let phi: f64 = u.windows(2).map(|w| NegativeCosine.cost(join(w[0]), join(w[1]))).sum();
    assert!((a.total - theta - phi).abs() < 1e-9 * a.total.abs().max(1.0), "{} vs {}", a.total, theta + phi);
    assert!(a.total >= b.total - 1e-9, "{} < {}", a.total, b.total);
    assert_ne!(u, units(&b), "greedy found the shortest path");
    let paper = SynthOptions::mode(SynthMode::Paper);
    assert_ne!(
        greedy.synthesize(&utt, &paper).unwrap().animation.frames,
        exact.synthesize(&utt, &paper).unwrap().animation.frames
    );
    // A selector's failure, or a choice that does not fit the lattice, names the stage.
    for (wrong, says) in [(Wrong::Fails, "no path today"), (Wrong::Beyond, "candidates")] {
        let synth = Synthesizer::new(model, RuleKind::Quartet).unwrap().with_selector("wrong", wrong);
        let e = synth.synthesize(&utt, &paper).unwrap_err();
        let text = e.to_string();
        assert!(matches!(e, triseme::Error::Stage { stage: "unit selector", .. }), "{text}");
        assert!(text.contains("(wrong)") && text.contains(says), "{text}");
    }
}

/// The timing of a GRID utterance the models have not seen.
fn utterance() -> Alignment {
    triseme::corpus::read_alignment(&root().join("fixtures/grid-s1/utterances/swao7a.TextGrid"), "phones")
        .unwrap()
        .0
}

fn averaged() -> SynthOptions {
    SynthOptions::mode(SynthMode::Averaged)
}

fn column_variance(m: &triseme_core::Matrix, c: usize) -> f64 {
    let n = m.rows() as f64;
    let mean = m.iter_rows().map(|r| r[c]).sum::<f64>() / n;
    m.iter_rows().map(|r| (r[c] - mean).powi(2)).sum::<f64>() / n
}

#[test]
fn pca_in_place_of_lle_gives_a_manifold_ordered_by_variance() {
    let model =
        Builder::new(config()).embedding("pca", PcaEmbedding { dim: 6 }).build(corpus(), &Quiet).unwrap().0;
    let lle = default_model();
    assert_eq!(model.lle.solver, "custom: pca");
    assert_eq!((model.manifold.rows(), model.manifold.cols()), (lle.manifold.rows(), 6));
    assert_ne!(model.manifold, lle.manifold);
    // PCA coordinates: centred, variances falling from the first axis on. LLE's are scaled to
    // unit covariance, so its variances are all equal.
    let pca_var: Vec<f64> = (0..6).map(|c| column_variance(&model.manifold, c)).collect();
    assert!(pca_var.windows(2).all(|w| w[0] >= w[1] * (1.0 - 1e-9)), "{pca_var:?}");
    assert!(pca_var[0] > 2.0 * pca_var[5], "{pca_var:?}");
    let lle_var: Vec<f64> = (0..6).map(|c| column_variance(&lle.manifold, c)).collect();
    assert!(lle_var.iter().all(|v| (v / lle_var[0] - 1.0).abs() < 0.05), "{lle_var:?}");
    // The custom build's data survive the bundle, and it synthesises.
    round_trips_and_synthesises(&model, "pca.tsm");
}

#[test]
fn a_custom_viseme_coder_sets_the_learned_table() {
    let model = Builder::new(config()).viseme_coder("range", RangeCoder).build(corpus(), &Quiet).unwrap().0;
    // The learned table is exactly the coder's on the stored samples.
    let expected = RangeCoder.code(&model.viseme_samples).unwrap();
    assert_eq!(model.learned, expected);
    assert_ne!(model.learned, default_model().learned);
    for (p, q) in expected.iter() {
        assert_eq!(model.table.get(p), Some(q), "{p}");
    }
    // Synthesis under the quartet rule follows the new table, from the bundle as well.
    let ours = round_trips_and_synthesises(&model, "range.tsm");
    assert_ne!(ours.animation.frames, quartet_synthesis(default_model()).animation.frames);
}

#[test]
fn a_custom_rule_substitutes_only_within_the_broad_class() {
    let model = default_model();
    let utt = utterance();
    let synth = Synthesizer::with_rule(model, SameClassRule { cost: 1.0 }, "same-class").unwrap();
    assert_eq!(synth.rule_name(), "same-class");
    let selection = synth.select(&utt).unwrap();
    let mut substituted = 0;
    for slot in &selection.slots {
        if let Unit::Entry(id) = slot.candidate.unit {
            let shown = model.db.entry(id).unwrap().triphone.centre;
            let wanted = slot.target.centre;
            assert_eq!(broad_class(shown), broad_class(wanted), "{wanted} shown as {shown}");
            substituted += usize::from(shown != wanted);
        }
    }
    // Another rule, another selection: the output differs from the quartet rule's.
    let quartet = Synthesizer::new(model, RuleKind::Quartet).unwrap();
    let a = synth.synthesize(&utt, &averaged()).unwrap();
    let b = quartet.synthesize(&utt, &averaged()).unwrap();
    assert_ne!(a.animation.frames, b.animation.frames, "{substituted} substitutions");
}

#[test]
fn position_jump_changes_the_path_and_is_optimal_under_its_own_cost() {
    let model = default_model();
    let utt = utterance();
    let jump = PositionJump { scale: 1.0 };
    let ours = Synthesizer::new(model, RuleKind::Quartet).unwrap().with_cost(jump);
    let paper = Synthesizer::new(model, RuleKind::Quartet).unwrap();
    let a = ours.select(&utt).unwrap();
    let b = paper.select(&utt).unwrap();
    let units = |s: &triseme::stages::selection::Selection| {
        s.slots.iter().map(|x| x.candidate.unit).collect::<Vec<_>>()
    };
    assert_ne!(units(&a), units(&b), "the cost changed nothing");
    // The paper's path, scored under the position-jump cost, is no better than ours.
    let score = |s: &triseme::stages::selection::Selection| {
        let theta: f64 = s.slots.iter().map(|x| x.candidate.theta).sum();
        let u = units(s);
        theta
            + u.windows(2)
                .map(|w| jump.cost(model.db.join_point(w[0]), model.db.join_point(w[1])))
                .sum::<f64>()
    };
    assert!(score(&a) <= score(&b) + 1e-9, "{} > {}", score(&a), score(&b));
    assert!((score(&a) - a.total).abs() < 1e-6 * a.total.abs().max(1.0), "{} vs {}", score(&a), a.total);
    let paper_mode = SynthOptions::mode(SynthMode::Paper);
    assert_ne!(
        ours.synthesize(&utt, &paper_mode).unwrap().animation.frames,
        paper.synthesize(&utt, &paper_mode).unwrap().animation.frames
    );
}

/// An exporter that writes a line and then fails.
struct Broken;

impl Exporter for Broken {
    type Error = std::io::Error;
    fn export(
        &self,
        _: &triseme_core::Animation,
        out: &mut dyn std::io::Write,
    ) -> Result<(), std::io::Error> {
        writeln!(out, "half a file")?;
        Err(std::io::Error::other("the exporter gave up"))
    }
}

#[test]
fn a_custom_exporter_writes_through_the_facade_atomically() {
    let model = default_model();
    let anim = Synthesizer::new(model, RuleKind::Quartet)
        .unwrap()
        .synthesize(&utterance(), &averaged())
        .unwrap()
        .animation;
    let dir = std::env::temp_dir().join(format!("custom-stages-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("mouth.csv");
    triseme::export::write_with(&MouthCsv, &anim, &path).unwrap();
    let text = std::fs::read_to_string(&path).unwrap();
    let mut expected = Vec::new();
    MouthCsv.export(&anim, &mut expected).unwrap();
    assert_eq!(text.as_bytes(), expected.as_slice());
    assert_eq!(text.lines().count(), anim.frames.frames() + 1);
    assert_eq!(text.lines().next(), Some("frame,mean_y"));
    // A failing exporter leaves the previous file as it was, and says why.
    let err = triseme::export::write_with(&Broken, &anim, &path).unwrap_err().to_string();
    assert!(err.contains("the exporter gave up"), "{err}");
    assert_eq!(std::fs::read_to_string(&path).unwrap(), text);
    std::fs::remove_dir_all(&dir).unwrap();
}
