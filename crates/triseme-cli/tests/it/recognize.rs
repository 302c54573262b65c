//! Audio without a transcript (`triseme align WAV`, `triseme synth --audio WAV`): with the
//! `pocketsphinx` feature the phones are recognised; without it the command says what it needs
//! and writes nothing.

use crate::{stderr, triseme};

const WAV: &str = "fixtures/grid-s1/audio/bbal7s.wav";

#[cfg(not(feature = "pocketsphinx"))]
#[test]
fn without_the_feature_audio_alone_names_what_to_install() {
    let dir = tempfile::tempdir().unwrap();
    let grid = dir.path().join("a.TextGrid");
    let glb = dir.path().join("a.glb");
    for args in [
        vec!["align", WAV, "-o", grid.to_str().unwrap()],
        vec!["synth", crate::end_to_end::model(), "--audio", WAV, "-o", glb.to_str().unwrap()],
    ] {
        let o = triseme(&args);
        let err = stderr(&o);
        assert!(!o.status.success(), "{args:?}");
        for needed in [
            "bbal7s.wav",
            "--features pocketsphinx",
            "libpocketsphinx-dev",
            "pocketsphinx-en-us",
            "--transcript",
        ] {
            assert!(err.contains(needed), "{args:?}: {err}");
        }
    }
    assert!(!grid.exists() && !glb.exists());
}

#[cfg(feature = "pocketsphinx")]
#[test]
fn audio_alone_is_recognised_by_either_method() {
    let dir = tempfile::tempdir().unwrap();
    for method in ["words", "phones"] {
        let grid = dir.path().join(format!("{method}.TextGrid"));
        let o = triseme(&["align", WAV, "--recognizer", method, "-o", grid.to_str().unwrap()]);
        assert!(o.status.success(), "{}", stderr(&o));
        assert!(stderr(&o).contains(&format!("recognised ({method})")), "{}", stderr(&o));
        let g = triseme_formats::read_textgrid(&grid).unwrap();
        let speech = g.phones().unwrap().segments().iter().filter(|s| !s.phoneme.is_silence()).count();
        // "bin blue at l seven soon" has 18 phones; a recogniser may miss or add some.
        assert!((8..=40).contains(&speech), "{method}: {speech} speech phones");
        assert_eq!(g.words().is_ok(), method == "words");
    }
    let glb = dir.path().join("a.glb");
    let o = triseme(&["synth", crate::end_to_end::model(), "--audio", WAV, "-o", glb.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(std::fs::metadata(&glb).unwrap().len() > 1000);
    // A transcript and a recogniser together are refused.
    let o =
        triseme(&["align", WAV, "--transcript", "bin blue", "--recognizer", "phones", "-o", "x.TextGrid"]);
    assert!(!o.status.success());
}
