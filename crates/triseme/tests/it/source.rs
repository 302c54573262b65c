//! One build code path for every corpus source: a generated corpus read utterance by utterance
//! (and registered again for the face PCA) gives the same model bytes as the same utterances
//! loaded into a [`triseme::Corpus`].

use triseme::config::TargetKind;
use triseme::source::{CorpusSource, SyntheticSource};
use triseme::{BuildConfig, Builder, Quiet};
use triseme_synthetic::corpus::{CorpusConfig, Streamed};

fn source(frames: usize) -> SyntheticSource {
    let mesh = triseme_formats::read_obj(&crate::fixture_corpus().join("face_topology.obj")).unwrap();
    let cfg = CorpusConfig::new(triseme_taxonomy::paper_table1(), mesh.vertices, 11);
    SyntheticSource::new(Streamed::new(&cfg).unwrap(), frames)
}

#[test]
fn a_streamed_source_builds_the_same_model_as_the_loaded_corpus() {
    let source = source(1500);
    assert_eq!(source.total_frames(), 1500, "the last utterance is cut to the requested size");
    let corpus = source.to_corpus();
    let mut config = BuildConfig::default();
    // The target predictor trains on the model's triphone database alone, whatever the source;
    // leaving it out keeps the test fast.
    config.target.kind = TargetKind::None;
    let (loaded, _) = triseme::build(&corpus, &config, &Quiet).unwrap();
    let bytes = |m: &triseme::Model| m.to_bytes().unwrap();
    let expected = bytes(&loaded);
    // Streamed, with the face rows kept between passes and without (two more passes).
    let (kept, report) = triseme::build_source(&source, &config, &Quiet).unwrap();
    assert_eq!(report.frames, 1500);
    assert!(bytes(&kept) == expected, "the streamed build (face rows kept) differs");
    let (reread, _) = Builder::new(&config).face_rows_budget(0).build_source(&source, &Quiet).unwrap();
    assert!(bytes(&reread) == expected, "the streamed build (corpus read again) differs");
    // A subsampling step known up front: the face PCA's samples are gathered during
    // registration (no extra pass), and are the same.
    config.pca.subsample = 7;
    let (loaded, _) = triseme::build(&corpus, &config, &Quiet).unwrap();
    let (streamed, _) = Builder::new(&config).face_rows_budget(0).build_source(&source, &Quiet).unwrap();
    assert!(
        bytes(&streamed) == bytes(&loaded),
        "the streamed build (samples gathered while registering) differs"
    );
}
