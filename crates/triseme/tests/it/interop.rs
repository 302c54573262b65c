//! Alignments written by other tools (`fixtures/interop`): each animates with the fixture
//! model or fails with a message naming the file, the place and the fix; a file whose first
//! label starts late still animates from 0, so frame i is at (i + ½)/fps of the audio in every
//! exporter; spoken noise is the neutral face, not closed silence.

use std::path::{Path, PathBuf};

use triseme::RuleKind;
use triseme::synth::{SynthOptions, Synthesizer};
use triseme_core::Phoneme;
use triseme_formats::{LabelChoice, ReadOptions, TierChoice};

fn interop_dir() -> PathBuf {
    crate::root().join("fixtures/interop")
}

/// `expected.tsv`: (file, options, outcome).
fn expectations() -> Vec<(String, String, String)> {
    std::fs::read_to_string(interop_dir().join("expected.tsv"))
        .unwrap()
        .lines()
        .filter(|l| !l.starts_with('#') && !l.trim().is_empty())
        .map(|l| {
            let mut f = l.splitn(3, '\t');
            let mut next = || f.next().unwrap_or("").to_owned();
            (next(), next(), next())
        })
        .collect()
}

fn options(spec: &str) -> ReadOptions {
    let mut o = ReadOptions::default();
    if spec.is_empty() {
        return o;
    }
    let (key, value) = spec.split_once('=').expect("key=value");
    match key {
        "speaker" => o.tier = TierChoice::Speaker(value.to_owned()),
        "tier" => o.tier = TierChoice::Exact(value.to_owned()),
        "labels" => o.labels = value.parse::<LabelChoice>().unwrap(),
        "utterance" => o.utterance = Some(value.to_owned()),
        other => panic!("unknown option {other}"),
    }
    o
}

#[test]
fn every_interop_fixture_animates_or_explains() {
    let rows = expectations();
    let files: Vec<String> = std::fs::read_dir(interop_dir())
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| !matches!(n.as_str(), "README.md" | "LICENSES.txt" | "expected.tsv"))
        .collect();
    assert!(files.len() >= 25, "only {} files", files.len());
    for f in &files {
        assert!(rows.iter().any(|r| &r.0 == f), "{f} has no row in expected.tsv");
    }
    let model = crate::synth::model();
    let synth = Synthesizer::new(model, RuleKind::Quartet).unwrap();
    let mut wrong = Vec::new();
    let mut animated = 0;
    for (file, spec, outcome) in &rows {
        let path = interop_dir().join(file);
        let read = triseme::corpus::read_alignment_with(&path, &options(spec));
        match (outcome.strip_prefix("error: "), read) {
            (None, Ok(r)) => {
                let s = synth.synthesize(&r.phones, &SynthOptions::default()).unwrap();
                let frames = s.animation.frames.frames();
                let expected = ((r.phones.end() * 25.0) - 1e-6).ceil() as usize;
                assert_eq!(r.phones.start(), 0.0, "{file}");
                if frames != expected || !s.animation.frames.as_slice().iter().all(|v| v.is_finite()) {
                    wrong.push(format!("{file}: {frames} frames for {} s", r.phones.end()));
                }
                animated += 1;
            }
            (Some(part), Err(e)) => {
                let msg = e.to_string();
                if !msg.contains(part) || !msg.contains(&path.display().to_string()) {
                    wrong.push(format!("{file} [{spec}]: expected an error containing {part:?}, got {msg}"));
                }
            }
            (None, Err(e)) => wrong.push(format!("{file} [{spec}]: expected to animate, got {e}")),
            (Some(part), Ok(r)) => {
                wrong.push(format!("{file} [{spec}]: expected {part:?}, read {}", r.note()))
            }
        }
    }
    assert!(wrong.is_empty(), "{}", wrong.join("\n"));
    assert!(animated >= 25, "{animated} animate");
}

/// The same phones, once starting at 0.5 s and once with the silence written out.
fn offset_pair(dir: &Path) -> (PathBuf, PathBuf) {
    let late = dir.join("late.lab");
    let explicit = dir.join("explicit.lab");
    let body = "5000000 6500000 b\n6500000 8500000 aa\n8500000 10000000 b\n10000000 12000000 sil\n";
    std::fs::write(&late, body).unwrap();
    std::fs::write(&explicit, format!("0 5000000 sil\n{body}")).unwrap();
    (late, explicit)
}

#[test]
fn a_late_first_label_is_covered_as_silence_in_every_exporter() {
    let tmp = tempfile::tempdir().unwrap();
    let (late, explicit) = offset_pair(tmp.path());
    let a = triseme::corpus::read_alignment_with(&late, &ReadOptions::default()).unwrap();
    let b = triseme::corpus::read_alignment_with(&explicit, &ReadOptions::default()).unwrap();
    assert_eq!(a.leading_silence, Some(0.5));
    assert!(a.note().contains("the 0.500 s before the first label are silence"), "{}", a.note());
    assert_eq!(a.phones, b.phones);
    let model = crate::synth::model();
    let synth = Synthesizer::new(model, RuleKind::Quartet).unwrap();
    let anim = synth.synthesize(&a.phones, &SynthOptions::default()).unwrap().animation;
    let same = synth.synthesize(&b.phones, &SynthOptions::default()).unwrap().animation;
    assert_eq!(anim.frames.as_slice(), same.frames.as_slice());
    // 1.2 s at 25 fps: 30 frames from 0, frame i centred at (i + 0.5)/25.
    let fps = anim.fps;
    let frames = anim.frames.frames();
    assert_eq!(frames, 30);
    let centre = |i: usize| (i as f64 + 0.5) / fps;

    // NPY: one frame per 1/fps from 0.
    let npy = tmp.path().join("a.npy");
    triseme::export::write(model, &anim, &npy).unwrap();
    assert_eq!(triseme_formats::read_npy(&npy).unwrap().shape[0], frames);

    // CSV: the time column.
    let csv = tmp.path().join("a.csv");
    triseme::export::write(model, &anim, &csv).unwrap();
    let text = std::fs::read_to_string(&csv).unwrap();
    let times: Vec<f64> =
        text.lines().skip(1).map(|l| l.split(',').nth(1).unwrap().parse().unwrap()).collect();
    assert_eq!(times.len(), frames);
    for (i, t) in times.iter().enumerate() {
        assert!((t - centre(i)).abs() < 1e-6, "csv frame {i} at {t}");
    }

    // OBJ sequence: each file names its frame's time.
    let objs = tmp.path().join("objs");
    triseme::export::write(model, &anim, &objs).unwrap();
    let mut names: Vec<PathBuf> = std::fs::read_dir(&objs).unwrap().map(|e| e.unwrap().path()).collect();
    names.sort();
    assert_eq!(names.len(), frames);
    for (i, p) in names.iter().enumerate() {
        let first = std::fs::read_to_string(p).unwrap().lines().next().unwrap().to_owned();
        let t: f64 = first.rsplit("t = ").next().unwrap().trim_end_matches(" s").parse().unwrap();
        assert!((t - centre(i)).abs() < 1e-6, "obj frame {i}: {first}");
    }

    // GLB: the weight animation's keyframe times (the sampler input accessor's min and max,
    // and its count).
    let glb = tmp.path().join("a.glb");
    triseme::export::write(model, &anim, &glb).unwrap();
    let bytes = std::fs::read(&glb).unwrap();
    let json_len = u32::from_le_bytes(bytes[12..16].try_into().unwrap()) as usize;
    let doc: serde_json::Value = serde_json::from_slice(&bytes[20..20 + json_len]).unwrap();
    let sampler = &doc["animations"][0]["samplers"][0];
    let input = &doc["accessors"][sampler["input"].as_u64().unwrap() as usize];
    assert_eq!(input["count"].as_u64().unwrap() as usize, frames);
    let (min, max) = (input["min"][0].as_f64().unwrap(), input["max"][0].as_f64().unwrap());
    assert!((min - centre(0)).abs() < 1e-6, "glb first keyframe {min}");
    assert!((max - centre(frames - 1)).abs() < 1e-6, "glb last keyframe {max}");
}

/// The inner-lip gap (FaceMesh points 13 and 14), averaged over the frames in `[from, to)`.
fn mouth_opening(frames: &triseme_core::LandmarkSeq, fps: f64, from: f64, to: f64) -> f64 {
    let mut sum = 0.0;
    let mut n = 0;
    for t in 0..frames.frames() {
        let time = (t as f64 + 0.5) / fps;
        if time >= from && time < to {
            let f = frames.frame(t);
            sum += (f[13 * 3 + 1] - f[14 * 3 + 1]).abs() as f64;
            n += 1;
        }
    }
    sum / n as f64
}

#[test]
fn spoken_noise_is_neutral_speech_not_closed_silence() {
    let tmp = tempfile::tempdir().unwrap();
    let grid = |label: &str| {
        format!(
            "File type = \"ooTextFile\"\nObject class = \"TextGrid\"\n\nxmin = 0\nxmax = 3\ntiers? <exists>\nsize = 1\n\
             item []:\n    item [1]:\n        class = \"IntervalTier\"\n        name = \"phones\"\n        xmin = 0\n        \
             xmax = 3\n        intervals: size = 5\n        intervals [1]:\n            xmin = 0\n            xmax = 0.5\n            \
             text = \"\"\n        intervals [2]:\n            xmin = 0.5\n            xmax = 0.7\n            text = \"B\"\n        \
             intervals [3]:\n            xmin = 0.7\n            xmax = 2.3\n            text = \"{label}\"\n        \
             intervals [4]:\n            xmin = 2.3\n            xmax = 2.5\n            text = \"AA1\"\n        \
             intervals [5]:\n            xmin = 2.5\n            xmax = 3\n            text = \"\"\n"
        )
    };
    let spn = tmp.path().join("spn.TextGrid");
    let sil = tmp.path().join("sil.TextGrid");
    std::fs::write(&spn, grid("spn")).unwrap();
    std::fs::write(&sil, grid("sil")).unwrap();
    let a = triseme::corpus::read_alignment_with(&spn, &ReadOptions::default()).unwrap();
    assert_eq!(a.noise.len(), 1);
    assert!(
        a.note().contains("spoken noise at 0.70-2.30 s (\"spn\") animated as neutral speech"),
        "{}",
        a.note()
    );
    assert_eq!(a.phones.segments()[2].phoneme, Phoneme::PIT);
    let b = triseme::corpus::read_alignment_with(&sil, &ReadOptions::default()).unwrap();
    let model = crate::synth::model();
    for rule in RuleKind::ALL {
        let synth = Synthesizer::new(model, rule).unwrap();
        let noisy = synth.synthesize(&a.phones, &SynthOptions::default()).unwrap().animation;
        let quiet = synth.synthesize(&b.phones, &SynthOptions::default()).unwrap().animation;
        assert!(noisy.frames.as_slice().iter().all(|v| v.is_finite()), "{rule}");
        // Well inside the 1.6 s span, away from the neighbours' blends.
        let open = mouth_opening(&noisy.frames, noisy.fps, 1.0, 2.0);
        let closed = mouth_opening(&quiet.frames, quiet.fps, 1.0, 2.0);
        assert!(open > closed, "{rule}: lip gap {open} with spn vs {closed} with sil");
    }
}
