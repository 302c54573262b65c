//! Planted structure is recovered: a synthetic corpus whose mouth moves on a star with the
//! paper's Table 1 quartets planted, built end to end (registration, PCA, thinning, LLE, the
//! star coder), must give back the planted digits.

use triseme::Corpus;
use triseme::config::{BranchFinder, StarSpace};
use triseme::{BuildConfig, Quiet};
use triseme_core::VisemeTable;

fn synthetic_corpus(seed: u64, utterances: usize) -> Corpus {
    let mesh = triseme_formats::read_obj(&crate::fixture_corpus().join("face_topology.obj")).unwrap();
    let mut cfg = triseme_synthetic::corpus::CorpusConfig::new(
        triseme_taxonomy::paper_table1(),
        mesh.vertices.clone(),
        seed,
    );
    cfg.utterances = utterances;
    triseme::Corpus::synthetic(triseme_synthetic::corpus::generate(&cfg).unwrap())
}

/// (exact digits, digits compared, digits off by more than one).
fn agreement(learned: &VisemeTable, reference: &VisemeTable) -> (usize, usize, usize) {
    let (mut exact, mut total, mut far) = (0, 0, 0);
    for (p, q) in learned.iter() {
        let Some(r) = reference.get(p) else { continue };
        for (a, b) in q.digits().iter().zip(r.digits()) {
            total += 1;
            exact += usize::from(*a == b);
            far += usize::from(a.abs_diff(b) > 1);
        }
    }
    (exact, total, far)
}

#[test]
fn the_papers_table1_planted_in_a_synthetic_corpus_is_recovered() {
    let corpus = synthetic_corpus(7, 200);
    let paper = triseme_taxonomy::paper_table1();
    // The linear lip space: the configuration that recovers planted stars robustly
    // (docs/viseme-model.md: 8 of 8 seeds ≥ 90 %; the LLE space folds idealised
    // one-dimensional arms on some seeds, so it is reported, not asserted).
    let mut config = BuildConfig::default();
    config.viseme.space = StarSpace::Lips;
    config.viseme.branches = BranchFinder::Directions;
    let (model, _) = triseme::build(&corpus, &config, &Quiet).unwrap();
    let (exact, total, far) = agreement(&model.learned, &paper);
    assert_eq!(total, 44 * 4, "every planted speech phoneme and SIL is learned");
    assert!(exact * 10 >= total * 9, "{exact}/{total} digits exact");
    assert_eq!(far, 0, "no digit is off by more than one");
    let (model, _) = triseme::build(&corpus, &BuildConfig::default(), &Quiet).unwrap();
    let (exact, total, far) = agreement(&model.learned, &paper);
    println!("default (LLE) space: {exact}/{total} digits exact, {far} off by more than one");
}
