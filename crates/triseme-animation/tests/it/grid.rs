//! Real data: every GRID utterance resynthesised from its own triphones (same recording, same
//! timing) reproduces its recorded lip trajectory, at the corpus rate and resampled.

use std::path::Path;

use triseme_animation::{AnimationError, Composition, LowPass, Timeline, Track};

use crate::support::{
    fixture_dir, lip_track, max_abs_diff, own_choices, read_npy_f16, read_phones, reference_sample,
    shared_grid_dir, utterances,
};

const FPS: f64 = 25.0;

struct Outcome {
    checked: usize,
    with_nan: usize,
    /// Sum of squared low-pass changes (px²) and their count, over complete utterances.
    filter_sq: f64,
    filter_n: usize,
}

fn check_dir(dir: &Path, resample: bool) -> Outcome {
    let mut out = Outcome { checked: 0, with_nan: 0, filter_sq: 0.0, filter_n: 0 };
    for utt in utterances(dir) {
        let (frames, points, data) = read_npy_f16(&dir.join(format!("utterances/{utt}.npy")));
        let alignment = read_phones(&dir.join(format!("utterances/{utt}.TextGrid")));
        let track = lip_track(points, frames, &data);
        let composition = Composition::new(&alignment, own_choices(&alignment, Track::new(&track, FPS)), 27)
            .unwrap_or_else(|e| panic!("{utt}: {e}"));
        let tl = Timeline::for_alignment(&alignment, FPS).unwrap();
        assert_eq!(tl.frames(), frames, "{utt}: frame count of the alignment span");
        let missing = (0..frames).filter(|&t| track.row(t).iter().any(|v| v.is_nan())).count();
        match composition.render(&tl) {
            Ok(synth) => {
                assert_eq!(missing, 0, "{utt}: NaN frames did not surface as an error");
                let err = max_abs_diff(synth.as_slice(), track.as_slice());
                assert!(err < 1e-9, "{utt}: resynthesis differs from the recording by {err} px");
                if resample {
                    for fps in [30.0, 60.0] {
                        let tl = Timeline::for_alignment(&alignment, fps).unwrap();
                        let synth = composition.render(&tl).unwrap();
                        for n in 0..tl.frames() {
                            let want = reference_sample(&track, FPS, tl.time(n));
                            let err = max_abs_diff(synth.row(n), &want);
                            assert!(err < 1e-9, "{utt} at {fps} fps, frame {n}: {err} px");
                        }
                    }
                }
                let mut filtered = synth.clone();
                LowPass::default().apply(&mut filtered, FPS).unwrap();
                for (a, b) in filtered.as_slice().iter().zip(synth.as_slice()) {
                    out.filter_sq += (a - b) * (a - b);
                    out.filter_n += 1;
                }
            }
            Err(AnimationError::NonFiniteComposed { frame, .. }) => {
                assert!(missing > 0, "{utt}: NaN reported in a complete recording");
                assert!(
                    frame <= missing,
                    "{utt}: NaN reported at frame {frame}, after the {missing} missing frames"
                );
                out.with_nan += 1;
            }
            Err(e) => panic!("{utt}: {e}"),
        }
        out.checked += 1;
    }
    out
}

#[test]
fn fixture_utterances_resynthesise_exactly_from_their_own_triphones() {
    let out = check_dir(&fixture_dir(), true);
    assert_eq!(out.checked, 42);
    assert_eq!(out.with_nan, 1, "brwg8p has 12 leading NaN frames");
    let rms = (out.filter_sq / out.filter_n as f64).sqrt();
    println!(
        "fixtures: low-pass at {} Hz changes the 9 lip points by {rms:.4} px RMS",
        LowPass::default().cutoff_hz
    );
    // A 10 Hz cut-off at 25 fps removes only the top of the band: sub-pixel on real lips.
    assert!(rms < 0.2, "the default low-pass changes real lip motion by {rms} px RMS");
}

#[test]
#[ignore = "needs the GRID dev set (../shared/data/grid-s1 or TRISEME_GRID_DIR)"]
fn all_shared_utterances_resynthesise_exactly_from_their_own_triphones() {
    let dir = shared_grid_dir();
    let out = check_dir(&dir, false);
    assert_eq!(out.checked, 500);
    assert_eq!(out.with_nan, 4, "4 utterances have leading NaN frames");
    let rms = (out.filter_sq / out.filter_n as f64).sqrt();
    println!(
        "shared: low-pass changes the 9 lip points by {rms:.4} px RMS over {} utterances",
        out.checked - out.with_nan
    );
}
