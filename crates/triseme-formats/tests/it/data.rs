//! The real data: the bundled fixture subset (always) and the full shared GRID folder (when
//! this machine has it).

use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;

use triseme_core::Phoneme;
use triseme_formats::{Tier, read_npy, read_obj, read_textgrid};

use crate::{fixture_dir, shared_grid_dir};

struct Row {
    frames: usize,
    nan_frames: usize,
    text: String,
}

fn manifest(dir: &Path) -> BTreeMap<String, Row> {
    let text = std::fs::read_to_string(dir.join("manifest.tsv")).unwrap();
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some("utt\tframes\tfps\tnan_frames\thas_audio\ttext"));
    lines
        .map(|l| {
            let f: Vec<&str> = l.split('\t').collect();
            let row = Row {
                frames: f[1].parse().unwrap(),
                nan_frames: f[3].parse().unwrap(),
                text: f[5].to_owned(),
            };
            (f[0].to_owned(), row)
        })
        .collect()
}

#[derive(Default)]
struct Totals {
    utterances: usize,
    frames: usize,
    nan_frames: usize,
    nan_utterances: BTreeMap<String, Vec<usize>>,
    phone_tokens: usize,
    phone_types: BTreeSet<Phoneme>,
    word_tokens: usize,
}

/// Reads every TextGrid and NPY in `dir/utterances`, checking each against the manifest.
fn check_folder(dir: &Path) -> Totals {
    let rows = manifest(dir);
    let mut seen = BTreeSet::new();
    let mut totals = Totals::default();
    let mut names: Vec<_> =
        std::fs::read_dir(dir.join("utterances")).unwrap().map(|e| e.unwrap().path()).collect();
    names.sort();
    for path in names {
        let utt = path.file_stem().unwrap().to_string_lossy().into_owned();
        let row = rows.get(&utt).unwrap_or_else(|| panic!("{utt} is not in the manifest"));
        let xmax = row.frames as f64 / 25.0;
        match path.extension().and_then(|e| e.to_str()) {
            Some("TextGrid") => {
                let grid = read_textgrid(&path).unwrap_or_else(|e| panic!("{e}"));
                assert_eq!(
                    grid.tiers.iter().map(Tier::name).collect::<Vec<_>>(),
                    ["words", "phones"],
                    "{utt}"
                );
                assert!((grid.xmax - xmax).abs() < 1e-9, "{utt}: xmax {} vs {xmax}", grid.xmax);
                let t = grid.transcript().unwrap_or_else(|e| panic!("{e}"));
                assert!((t.phones.end() - xmax).abs() < 1e-9 && t.phones.start() == 0.0, "{utt}");
                let speech: Vec<Phoneme> =
                    t.phones.segments().iter().map(|s| s.phoneme).filter(|p| !p.is_silence()).collect();
                totals.phone_tokens += speech.len();
                totals.phone_types.extend(speech);
                let words: Vec<String> =
                    t.words.unwrap().into_iter().map(|w| w.word).filter(|w| !w.is_empty()).collect();
                assert_eq!(words.join(" "), row.text, "{utt}: words tier vs manifest text");
                totals.word_tokens += words.len();
                seen.insert((utt, "TextGrid"));
            }
            Some("npy") => {
                let arr = read_npy(&path).unwrap_or_else(|e| panic!("{e}"));
                assert_eq!(arr.shape, [row.frames, 468, 3], "{utt}");
                let seq = arr.into_landmarks().unwrap();
                let missing: Vec<usize> = (0..seq.frames()).filter(|&t| seq.is_missing(t)).collect();
                for t in 0..seq.frames() {
                    let nan = seq.frame(t).iter().filter(|v| v.is_nan()).count();
                    assert!(nan == 0 || nan == 468 * 3, "{utt} frame {t}: NaN only in part of the frame");
                }
                assert_eq!(missing.len(), row.nan_frames, "{utt}");
                totals.utterances += 1;
                totals.frames += seq.frames();
                totals.nan_frames += missing.len();
                if !missing.is_empty() {
                    totals.nan_utterances.insert(utt.clone(), missing);
                }
                seen.insert((utt, "npy"));
            }
            _ => panic!("unexpected file {}", path.display()),
        }
    }
    for utt in rows.keys() {
        assert!(
            seen.contains(&(utt.clone(), "TextGrid")) && seen.contains(&(utt.clone(), "npy")),
            "{utt} incomplete"
        );
    }
    totals
}

#[test]
fn fixture_subset_reads_fully() {
    let t = check_folder(&fixture_dir());
    assert_eq!(t.utterances, 42);
    assert_eq!(t.nan_utterances.keys().collect::<Vec<_>>(), ["brwg8p"]);
    assert_eq!(t.nan_utterances["brwg8p"], (0..12).collect::<Vec<_>>(), "brwg8p frames 0-11 are NaN");
    let short = read_npy(&fixture_dir().join("utterances/sbbbzp.npy")).unwrap();
    assert_eq!(short.shape, [74, 468, 3]);
}

#[test]
fn face_topology_has_468_vertices_and_898_triangles() {
    let mesh = read_obj(&fixture_dir().join("face_topology.obj")).unwrap();
    assert_eq!(mesh.vertices.len(), 468);
    assert_eq!(mesh.triangles.len(), 898);
    assert!(mesh.triangles.iter().flatten().all(|&i| i < 468));
}

#[test]
#[ignore = "needs the GRID dev set (../shared/data/grid-s1 or TRISEME_GRID_DIR)"]
fn shared_grid_folder_reads_fully() {
    let dir = shared_grid_dir().unwrap_or_else(|| {
        panic!(
            "this test needs the GRID dev set: no manifest.tsv in $TRISEME_GRID_DIR or ../shared/data/grid-s1"
        )
    });
    let t = check_folder(&dir);
    // The counts the data README states.
    assert_eq!(t.utterances, 500);
    assert_eq!(t.frames, 37_497);
    assert_eq!(t.nan_frames, 43);
    let expected: BTreeMap<String, Vec<usize>> =
        [("brwg8p", 12), ("lrarzn", 12), ("prii9a", 10), ("sran9s", 9)]
            .into_iter()
            .map(|(u, n)| (u.to_owned(), (0..n).collect()))
            .collect();
    assert_eq!(t.nan_utterances, expected, "all NaN frames are the leading frames the README lists");
    assert_eq!(t.word_tokens, 3_000);
    assert_eq!(t.phone_tokens, 8_449);
    assert_eq!(t.phone_types.len(), 33);
    let mesh = read_obj(&dir.join("face_topology.obj")).unwrap();
    assert_eq!((mesh.vertices.len(), mesh.triangles.len()), (468, 898));
}
