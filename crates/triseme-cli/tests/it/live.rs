//! `triseme live`: frames come out while the input is still open; bad input is refused.

use std::io::{BufRead, BufReader, Write};
use std::process::{Command, Stdio};
use std::sync::mpsc;
use std::time::Duration;

use crate::{root, stderr, triseme};

pub(crate) const UTTERANCE: &str = "fixtures/grid-s1/utterances/bbal7s.TextGrid";
pub(crate) const WAV: &str = "fixtures/grid-s1/audio/bbal7s.wav";

/// The fixture WAV's samples as raw 16-bit little-endian PCM (it is 16 kHz mono 16-bit with a
/// 44-byte header).
pub(crate) fn pcm() -> Vec<u8> {
    let bytes = std::fs::read(root().join(WAV)).unwrap();
    assert_eq!(&bytes[36..40], b"data");
    assert_eq!(u32::from_le_bytes(bytes[24..28].try_into().unwrap()), 16_000);
    bytes[44..].to_vec()
}

/// Runs `live` with `args` and stdin fed `first`, then checks that a frame line arrives while
/// stdin is still open, then feeds `rest`, closes stdin and returns (lines, stderr).
fn live_with_open_stdin(args: &[&str], first: &[u8], rest: &[u8]) -> (Vec<serde_json::Value>, String) {
    let mut child = Command::new(env!("CARGO_BIN_EXE_triseme"))
        .current_dir(root())
        .args(args)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut stdin = child.stdin.take().unwrap();
    let stdout = child.stdout.take().unwrap();
    let (tx, rx) = mpsc::channel();
    let reader = std::thread::spawn(move || {
        for line in BufReader::new(stdout).lines() {
            if tx.send(line.unwrap()).is_err() {
                break;
            }
        }
    });
    stdin.write_all(first).unwrap();
    stdin.flush().unwrap();
    // The first frame line must come while stdin is open (generous for a loaded machine).
    let line = rx.recv_timeout(Duration::from_secs(120)).expect("a frame line before the input ended");
    let mut lines = vec![serde_json::from_str::<serde_json::Value>(&line).unwrap()];
    stdin.write_all(rest).unwrap();
    drop(stdin);
    let out = child.wait_with_output().unwrap();
    reader.join().unwrap();
    lines.extend(rx.try_iter().map(|l| serde_json::from_str::<serde_json::Value>(&l).unwrap()));
    assert!(out.status.success(), "{}", stderr(&out));
    (lines, stderr(&out))
}

#[test]
fn live_writes_frames_from_piped_pcm_and_phone_timings_before_the_input_ends() {
    let model = crate::end_to_end::model();
    let pcm = pcm();
    // The first 1.5 s of a 3 s utterance, then the rest.
    let (first, rest) = pcm.split_at(2 * 24_000);
    let (lines, err) = live_with_open_stdin(&["-q", "live", model, "--phones", UTTERANCE], first, rest);
    assert_eq!(lines.len(), 75, "3.0 s at 25 fps");
    for (i, l) in lines.iter().enumerate() {
        let t = l["t"].as_f64().unwrap();
        assert!((t - (i as f64 + 0.5) / 25.0).abs() < 1e-9, "frame {i} at {t}");
        let w = l["weights"].as_array().unwrap();
        assert!(!w.is_empty() && w.iter().all(|v| v.as_f64().unwrap().is_finite()));
    }
    assert!(err.contains("latency p50 ") && err.contains(" ms p95 "), "{err}");
}

#[test]
fn live_arkit_and_npy_output() {
    let model = crate::end_to_end::model();
    let dir = tempfile::tempdir().unwrap();
    let npy = dir.path().join("live.npy");
    let o = triseme(&[
        "-q",
        "live",
        model,
        "--input",
        WAV,
        "--phones",
        UTTERANCE,
        "--format",
        "arkit",
        "-o",
        npy.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = String::from_utf8(o.stdout).unwrap();
    let mut lines = text.lines();
    let header: serde_json::Value = serde_json::from_str(lines.next().unwrap()).unwrap();
    assert_eq!(header["names"].as_array().unwrap().len(), 52);
    assert_eq!(header["names"][0], "eyeBlinkLeft");
    let frames: Vec<serde_json::Value> = lines.map(|l| serde_json::from_str(l).unwrap()).collect();
    assert_eq!(frames.len(), 75);
    for f in &frames {
        let w = f["weights"].as_array().unwrap();
        assert_eq!(w.len(), 52);
        assert!(w.iter().all(|v| (0.0..=1.0).contains(&v.as_f64().unwrap())));
    }
    let bytes = std::fs::read(&npy).unwrap();
    assert_eq!(&bytes[..6], b"\x93NUMPY");
    let header = String::from_utf8_lossy(&bytes[..128]);
    assert!(header.contains("(75, 468, 3)"), "{header}");
}

#[test]
fn live_refuses_a_wav_on_stdin_and_half_a_sample_and_synthesises_phones_past_the_audio() {
    let model = crate::end_to_end::model();
    let run = |stdin: Vec<u8>| {
        let mut child = Command::new(env!("CARGO_BIN_EXE_triseme"))
            .current_dir(root())
            .args(["-q", "live", model, "--phones", UTTERANCE])
            .stdin(Stdio::piped())
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        let mut input = child.stdin.take().unwrap();
        // The child may exit before reading it all.
        let _ = input.write_all(&stdin);
        drop(input);
        child.wait_with_output().unwrap()
    };
    let o = run(std::fs::read(root().join(WAV)).unwrap());
    assert!(!o.status.success());
    assert!(stderr(&o).contains("--input FILE"), "{}", stderr(&o));
    let o = run(vec![0u8; 321]);
    assert!(!o.status.success());
    assert!(stderr(&o).contains("odd number of bytes"), "{}", stderr(&o));
    // No audio at all: the timing's phones are still synthesised (with a note), none skipped.
    let o = run(Vec::new());
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(String::from_utf8_lossy(&o.stdout).lines().count(), 75);
}

#[cfg(not(feature = "pocketsphinx"))]
#[test]
fn live_from_audio_alone_says_what_it_needs_without_pocketsphinx() {
    let o = triseme(&["-q", "live", crate::end_to_end::model(), "--input", WAV]);
    assert!(!o.status.success());
    let e = stderr(&o);
    assert!(e.contains("pocketsphinx") && e.contains("--phones"), "{e}");
}

#[test]
#[cfg_attr(not(feature = "pocketsphinx"), ignore = "needs pocketsphinx (build with --features pocketsphinx)")]
fn live_recognises_piped_pcm_with_a_transcript_before_the_input_ends() {
    let model = crate::end_to_end::model();
    let pcm = pcm();
    let (first, rest) = pcm.split_at(2 * 24_000);
    let (lines, err) =
        live_with_open_stdin(&["-q", "live", model, "--transcript", "bin blue at l seven soon"], first, rest);
    assert!(lines.len() >= 70, "{} frames", lines.len());
    assert!(err.contains("latency p50 "), "{err}");
}

#[test]
#[cfg_attr(not(feature = "pocketsphinx"), ignore = "needs pocketsphinx (build with --features pocketsphinx)")]
fn live_guesses_frames_within_250_ms_and_carries_the_cepstral_mean_between_runs() {
    let model = crate::end_to_end::model();
    let dir = tempfile::tempdir().unwrap();
    let state = dir.path().join("mic.cmn");
    let state_s = state.to_str().unwrap();
    let run = |extra: &[&str]| {
        let mut args = vec!["-q", "live", model, "--input", WAV, "--transcript", "bin blue at l seven soon"];
        args.extend_from_slice(&["--format", "none", "--cmn-state", state_s]);
        args.extend_from_slice(extra);
        triseme(&args)
    };
    let p95 = |err: &str| -> f64 {
        let line = err.lines().find(|l| l.starts_with("latency p50")).unwrap_or_else(|| panic!("{err}"));
        line.split(" p95 ").nth(1).and_then(|r| r.split_whitespace().next()).unwrap().parse().unwrap()
    };
    // First run: no state yet; the mean the utterance ended with is written.
    let o = run(&[]);
    assert!(o.status.success(), "{}", stderr(&o));
    let written = std::fs::read_to_string(&state).unwrap();
    let values: Vec<f64> = written.split_whitespace().map(|v| v.parse().unwrap()).collect();
    assert_eq!(values.len(), 13, "{written}");
    // Guesses write every frame about a look-ahead after its audio (audio clock: unpaced input).
    assert!(p95(&stderr(&o)) <= 250.0, "{}", stderr(&o));
    let off = run(&["--guess", "off"]);
    assert!(off.status.success(), "{}", stderr(&off));
    assert!(p95(&stderr(&off)) > p95(&stderr(&o)) + 100.0, "{} / {}", stderr(&off), stderr(&o));
    // A broken state file is refused with the file and the fix, and left as it was.
    std::fs::write(&state, "1 2 three").unwrap();
    let bad = run(&[]);
    assert!(!bad.status.success());
    let e = stderr(&bad);
    assert!(
        e.contains("mic.cmn") && e.contains("\"three\" is not a number") && e.contains("delete it"),
        "{e}"
    );
    assert_eq!(std::fs::read_to_string(&state).unwrap(), "1 2 three");
    std::fs::write(&state, "1 2 3").unwrap();
    let e = stderr(&run(&[]));
    assert!(e.contains("13 finite numbers, this one has 3"), "{e}");
}

/// What `docs/live.md` scores through the library (`examples/live_eval.rs`) is what the command
/// writes: the same recogniser options, stream and guesses, frame for frame.
#[test]
#[cfg_attr(not(feature = "pocketsphinx"), ignore = "needs pocketsphinx (build with --features pocketsphinx)")]
fn live_writes_the_frames_of_the_library_live_recognition() {
    #[cfg(feature = "pocketsphinx")]
    {
        let model_path = crate::end_to_end::model();
        let text = "bin blue at l seven soon";
        let o = triseme(&["-q", "live", model_path, "--input", WAV, "--transcript", text]);
        assert!(o.status.success(), "{}", stderr(&o));
        let cli: Vec<Vec<f64>> = String::from_utf8(o.stdout)
            .unwrap()
            .lines()
            .map(|l| {
                let v: serde_json::Value = serde_json::from_str(l).unwrap();
                v["weights"].as_array().unwrap().iter().map(|w| w.as_f64().unwrap()).collect()
            })
            .collect();
        let model = triseme::Model::load(&root().join(model_path)).unwrap();
        let synth = triseme::synth::Synthesizer::new(&model, triseme::RuleKind::Quartet).unwrap();
        assert!(synth.has_target());
        let options = triseme::synth::SynthOptions {
            fps: model.config().unwrap().corpus.fps,
            ..triseme::synth::SynthOptions::mode(triseme::SynthMode::Hybrid)
        };
        let recognizer = triseme::stream::Recognizer::with_options(
            Some(text),
            &triseme::stream::RecognizerOptions::default(),
        )
        .unwrap();
        let lookahead = triseme::stream::DEFAULT_LOOKAHEAD;
        let stream =
            triseme::live::LiveStream::new(&synth, &options, lookahead, 0.0, triseme::live::Guess::Tail)
                .unwrap()
                .with_average_from(lookahead - 0.04);
        let mut live = triseme::live::LiveRecognition::new(recognizer, stream);
        let pcm = triseme::stream::read_wav_pcm16(&root().join(WAV)).unwrap();
        let mut frames = Vec::new();
        for (i, c) in pcm.chunks(160).enumerate() {
            frames.extend(live.push(c, (i * 160 + c.len()) as f64 / 16_000.0).unwrap());
        }
        frames.extend(live.finish().unwrap());
        assert_eq!(cli.len(), frames.len());
        for (f, (a, b)) in cli.iter().zip(&frames).enumerate() {
            assert_eq!(b.index, f);
            let b: Vec<f64> = b.coefficients.iter().map(|&v| f64::from(v as f32)).collect();
            assert_eq!(a, &b, "frame {f}");
        }
    }
}
