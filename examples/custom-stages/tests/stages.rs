//! Each test builds or synthesises the bundled GRID fixture with one stage swapped for this
//! package's own, and checks that the output changes the way that stage says it should.

use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use custom_stages::{MouthCsv, PcaEmbedding, PositionJump, RangeCoder, SameClassRule, broad_class};
use triseme::stages::selection::Unit;
use triseme::{BuildConfig, Builder, Corpus, Model, Quiet, RuleKind, SynthMode, SynthOptions, Synthesizer};
use triseme_core::{Alignment, ConcatenationCost, Exporter, VisemeCoder};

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

/// The model of the default stages.
fn default_model() -> &'static Model {
    static MODEL: OnceLock<Model> = OnceLock::new();
    MODEL.get_or_init(|| Builder::new(config()).build(corpus(), &Quiet).unwrap().0)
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
    let again = Model::from_bytes(&model.to_bytes().unwrap(), "pca.tsm").unwrap();
    assert_eq!(again, model);
    let out =
        Synthesizer::new(&again, RuleKind::Quartet).unwrap().synthesize(&utterance(), &averaged()).unwrap();
    assert!(out.animation.frames.as_slice().iter().all(|v| v.is_finite()));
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
    // Synthesis under the quartet rule follows the new table.
    let utt = utterance();
    let ours = Synthesizer::new(&model, RuleKind::Quartet).unwrap().synthesize(&utt, &averaged()).unwrap();
    let theirs =
        Synthesizer::new(default_model(), RuleKind::Quartet).unwrap().synthesize(&utt, &averaged()).unwrap();
    assert_ne!(ours.animation.frames, theirs.animation.frames);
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
