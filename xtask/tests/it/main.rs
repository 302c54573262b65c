//! Integration tests of the xtask library: golden-file checks, the manifest, and the dataset
//! recipes, all through plain functions on temporary directories (no cargo spawned).

mod datasets;
mod golden;
mod manifest;

use std::fs;
use std::path::{Path, PathBuf};

use xtask::datasets::{Context, GRID_IDS};
use xtask::fsutil::TempDir;

/// The real workspace root.
pub fn root() -> PathBuf {
    xtask::workspace_root()
}

/// A scratch workspace: `<tmp>/fixtures` with copies of the paper fixtures, and a fake GRID
/// source `<tmp>/grid-src` holding every id of [`GRID_IDS`] (the first 40 with audio) plus one
/// extra utterance that the subset must leave out.
pub struct Scratch {
    /// Keeps the directory alive.
    pub dir: TempDir,
    /// Context pointing into it.
    pub ctx: Context,
}

impl Scratch {
    /// Builds the scratch workspace under a fresh temporary directory.
    pub fn new(name: &str) -> Scratch {
        let dir = TempDir::new(name).unwrap();
        let ctx = Context {
            root: dir.path().to_owned(),
            fixtures: dir.path().join("fixtures"),
            grid_dir: dir.path().join("grid-src"),
        };
        for f in ["paper/table1.tsv", "paper/taxonomies.tsv"] {
            write(&ctx.fixtures.join(f), &fs::read(root().join("fixtures").join(f)).unwrap());
        }
        write(&ctx.fixtures.join("README.md"), b"# scratch\n");
        write(&ctx.fixtures.join("grid-s1/README.md"), b"# hand-written\n");
        let src = &ctx.grid_dir;
        let mut manifest = String::from("utt\tframes\tfps\tnan_frames\thas_audio\ttext\n");
        // The source lists the extra id first, and the subset ids in reverse order, so the
        // subset's order must come from GRID_IDS.
        let mut ids: Vec<&str> = GRID_IDS.iter().rev().copied().collect();
        ids.insert(0, "zzzz9z");
        for id in ids {
            let audio = GRID_IDS.iter().position(|&g| g == id).is_some_and(|i| i < 40);
            manifest.push_str(&format!("{id}\t75\t25\t0\t{}\tbin blue at {id}\n", u8::from(audio)));
            write(&src.join(format!("utterances/{id}.npy")), format!("npy {id}").as_bytes());
            write(&src.join(format!("utterances/{id}.TextGrid")), format!("tg {id}").as_bytes());
            if audio {
                write(&src.join(format!("audio/{id}.wav")), format!("wav {id}").as_bytes());
            }
        }
        write(&src.join("manifest.tsv"), manifest.as_bytes());
        write(&src.join("face_topology.obj"), b"v 0 0 0\n");
        Scratch { dir, ctx }
    }
}

/// Writes a file, creating its directory.
pub fn write(path: &Path, bytes: &[u8]) {
    fs::create_dir_all(path.parent().unwrap()).unwrap();
    fs::write(path, bytes).unwrap();
}
