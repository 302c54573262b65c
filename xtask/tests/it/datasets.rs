//! The dataset recipes and `build-dataset` / `build-dataset --check`.

use std::fs;
use std::path::PathBuf;

use xtask::datasets::{GRID_IDS, build, check, grid_subset, registry};
use xtask::fsutil::{TempDir, list_files};
use xtask::manifest::MANIFEST_NAME;

use crate::{Scratch, root, write};

#[test]
fn grid_subset_copies_the_fixed_ids_in_order() {
    let s = Scratch::new("grid-order");
    let out = TempDir::new("grid-order-out").unwrap();
    let files = grid_subset(&s.ctx.grid_dir, &GRID_IDS, out.path()).unwrap();
    // 42 npy + 42 TextGrid + 40 wav + topology + manifest + held-out list.
    assert_eq!(files.len(), 127);
    assert_eq!(files, list_files(out.path()).unwrap());
    assert!(!files.iter().any(|f| f.contains("zzzz9z")));
    let manifest = fs::read_to_string(out.path().join("grid-s1/manifest.tsv")).unwrap();
    let ids: Vec<&str> = manifest.lines().skip(1).map(|l| l.split('\t').next().unwrap()).collect();
    assert_eq!(ids, GRID_IDS);
    assert!(manifest.starts_with("utt\tframes\tfps\tnan_frames\thas_audio\ttext\npbac3a\t75\t25\t0\t1\t"));
    assert_eq!(fs::read(out.path().join("grid-s1/audio/pbac3a.wav")).unwrap(), b"wav pbac3a");
    assert!(!out.path().join("grid-s1/audio/sbbbzp.wav").exists());
    // The held-out list: the last 10% (4) of the ids, after its comment.
    let held = fs::read_to_string(out.path().join("grid-s1/heldout.txt")).unwrap();
    let names: Vec<&str> = held.lines().filter(|l| !l.starts_with('#')).collect();
    assert_eq!(names, GRID_IDS[38..]);
    assert!(held.starts_with(
        "# The held-out utterances of fixtures/grid-s1: the last 4 of its 42 manifest rows (10%)"
    ));
}

#[test]
fn grid_subset_errors_name_the_problem() {
    let s = Scratch::new("grid-errors");
    let out = TempDir::new("grid-errors-out").unwrap();
    let err = grid_subset(&s.ctx.grid_dir, &["nothere"], out.path()).unwrap_err().to_string();
    assert!(err.ends_with("manifest.tsv: utterance \"nothere\" is not listed"), "{err}");
    fs::remove_file(s.ctx.grid_dir.join("audio/pbac3a.wav")).unwrap();
    let err = grid_subset(&s.ctx.grid_dir, &GRID_IDS, out.path()).unwrap_err().to_string();
    assert!(err.contains("pbac3a has has_audio = 1 but"), "{err}");
    fs::remove_file(s.ctx.grid_dir.join("utterances/pgwr5s.TextGrid")).unwrap();
    let err = grid_subset(&s.ctx.grid_dir, &["pgwr5s"], out.path()).unwrap_err().to_string();
    assert!(err.ends_with("utterances/pgwr5s.TextGrid: missing (utterance pgwr5s)"), "{err}");
}

#[test]
fn build_then_check_passes_and_check_catches_each_kind_of_drift() {
    let s = Scratch::new("cycle");
    let recipes = registry();
    let report = build(&s.ctx, &recipes, None).unwrap();
    // Every generated file is new: the golden table, the 127 GRID files and the test rig.
    assert_eq!(report.changed.len(), 129, "{report:?}");
    assert!(s.ctx.fixtures.join(MANIFEST_NAME).is_file());
    let clean = check(&s.ctx, &recipes, None).unwrap();
    assert_eq!(clean.problems, Vec::<String>::new());

    // A second build changes nothing.
    let again = build(&s.ctx, &recipes, None).unwrap();
    assert!(again.changed.is_empty() && again.removed.is_empty(), "{again:?}");

    // A changed byte in a generated file: the manifest and the rebuild both notice.
    let npy = s.ctx.fixtures.join("grid-s1/utterances/lgaf4n.npy");
    let mut bytes = fs::read(&npy).unwrap();
    bytes[0] ^= 1;
    fs::write(&npy, &bytes).unwrap();
    let drift = check(&s.ctx, &recipes, None).unwrap();
    assert_eq!(drift.problems.len(), 2, "{drift:?}");
    assert!(drift.problems[0].starts_with("grid-s1/utterances/lgaf4n.npy: sha256 is "));
    assert_eq!(drift.problems[1], "grid-s1/utterances/lgaf4n.npy: differs from what recipe grid-s1 builds");
    // Checking only another recipe still checks every hash.
    assert_eq!(check(&s.ctx, &recipes, Some("golden")).unwrap().problems.len(), 1);

    // Rebuilding restores it; a stale generated file is removed, a hand-written one kept.
    write(&s.ctx.fixtures.join("grid-s1/utterances/old.npy"), b"stale");
    let stale = check(&s.ctx, &recipes, Some("grid-s1")).unwrap();
    assert!(stale.problems.contains(&"grid-s1/utterances/old.npy: not listed in the manifest".to_owned()));
    assert!(
        stale
            .problems
            .contains(&"grid-s1/utterances/old.npy: stale, recipe grid-s1 no longer builds it".to_owned())
    );
    let fixed = build(&s.ctx, &recipes, Some("grid-s1")).unwrap();
    assert_eq!(fixed.changed, ["grid-s1/utterances/lgaf4n.npy"]);
    assert_eq!(fixed.removed, ["grid-s1/utterances/old.npy"]);
    assert!(s.ctx.fixtures.join("grid-s1/README.md").is_file());
    assert_eq!(check(&s.ctx, &recipes, None).unwrap().problems, Vec::<String>::new());

    // A hand edit of the golden table fails the check even after the manifest is refreshed.
    let golden = s.ctx.fixtures.join("golden/table2.txt");
    fs::write(&golden, fs::read_to_string(&golden).unwrap().replace("F ⊂ V", "V ⊂ F")).unwrap();
    xtask::manifest::write(&s.ctx.fixtures).unwrap();
    assert_eq!(
        check(&s.ctx, &recipes, None).unwrap().problems,
        ["golden/table2.txt: differs from what recipe golden builds"]
    );
    assert!(
        check(&s.ctx, &recipes, Some("nope")).unwrap_err().to_string().starts_with("unknown recipe \"nope\"")
    );
}

#[test]
fn an_unavailable_source_is_skipped_with_a_note_in_both_modes() {
    let s = Scratch::new("skip");
    let recipes = registry();
    build(&s.ctx, &recipes, None).unwrap();
    let mut ctx = s.ctx.clone();
    ctx.grid_dir = s.dir.path().join("no-such-dir");
    let built = build(&ctx, &recipes, None).unwrap();
    assert!(built.notes.iter().any(|n| n.starts_with("skipped grid-s1: no GRID source at ")), "{built:?}");
    // The committed subset is kept and still verified by its hashes.
    assert!(ctx.fixtures.join("grid-s1/manifest.tsv").is_file());
    let checked = check(&ctx, &recipes, None).unwrap();
    assert!(checked.problems.is_empty(), "{checked:?}");
    assert!(checked.notes.iter().any(|n| n.starts_with("skipped grid-s1")));
    fs::write(ctx.fixtures.join("grid-s1/face_topology.obj"), b"v 1 0 0\n").unwrap();
    assert_eq!(check(&ctx, &recipes, None).unwrap().problems.len(), 1);
}

/// The real GRID folder, when this machine has it.
fn real_grid_dir() -> Option<PathBuf> {
    let dir = std::env::var_os("TRISEME_GRID_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| root().join("../shared/data/grid-s1"));
    dir.join("manifest.tsv").is_file().then_some(dir)
}

#[test]
#[ignore = "needs the GRID dev set (../shared/data/grid-s1 or TRISEME_GRID_DIR)"]
fn the_real_source_rebuilds_the_committed_grid_subset_byte_for_byte() {
    let src = real_grid_dir().unwrap_or_else(|| {
        panic!(
            "this test needs the GRID source: no manifest.tsv in $TRISEME_GRID_DIR or ../shared/data/grid-s1"
        )
    });
    let out = TempDir::new("grid-real").unwrap();
    let files = grid_subset(&src, &GRID_IDS, out.path()).unwrap();
    let committed: Vec<String> = list_files(&root().join("fixtures"))
        .unwrap()
        .into_iter()
        .filter(|f| f.starts_with("grid-s1/") && f != "grid-s1/README.md")
        .collect();
    assert_eq!(files, committed);
    for f in &files {
        assert!(
            fs::read(out.path().join(f)).unwrap() == fs::read(root().join("fixtures").join(f)).unwrap(),
            "{f}"
        );
    }
}
