//! `triseme analyze` on the fixture model: every figure is written as PNG and SVG (Fig. 7 too,
//! without Graphviz), and no two of their text labels overlap.

use triseme::Model;

#[test]
fn the_fixture_models_figures_have_no_overlapping_labels() {
    let config = triseme::BuildConfig::default();
    let corpus = triseme::corpus::load(&crate::fixture_corpus(), &config.corpus, &|| {}).unwrap();
    let (model, _): (Model, _) = triseme::build(&corpus, &config, &triseme::Quiet).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let files = triseme::figures::write_all(&model, dir.path()).unwrap();
    let names: Vec<String> =
        files.iter().map(|f| f.file_name().unwrap().to_string_lossy().into_owned()).collect();
    for stem in [
        "fig2-trajectories-g",
        "fig3-manifold",
        "fig4-decay",
        "fig5-clusters",
        "fig6-spreads",
        "fig7-substitution-graph",
    ] {
        for ext in ["png", "svg"] {
            assert!(names.contains(&format!("{stem}.{ext}")), "no {stem}.{ext} in {names:?}");
        }
    }
    assert!(names.contains(&"fig7-substitution-graph.dot".to_owned()));
    for f in files.iter().filter(|f| f.extension().is_some_and(|e| e == "svg")) {
        let svg = std::fs::read_to_string(f).unwrap();
        let overlaps = triseme_plots::overlapping_text(&svg, 1.0).unwrap();
        assert!(overlaps.is_empty(), "{}: overlapping text {overlaps:#?}", f.display());
    }
}
