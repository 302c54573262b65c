//! Loading a corpus directory: landmark sequences with their phone alignments.
//!
//! Layout: `DIR/utterances/<utt>.npy` (or `DIR/<utt>.npy`), each `(T, P, 3)` landmarks — or
//! `DIR/utterances/<utt>/` holding one OBJ per frame (`v` lines, vertex i = landmark i, frames in
//! file-name order) — next to an alignment with the same stem — `<utt>.TextGrid` (tier `phones`, and `words` if present),
//! `<utt>.lab` (HTK, 100 ns units), `<utt>.phn` (TIMIT, 16 kHz samples) or `<utt>.json`
//! (triseme's schema, `docs/formats.md`). Utterances are loaded in name order.

use std::path::{Path, PathBuf};

use rayon::prelude::*;
use triseme_core::{Alignment, LandmarkSeq, WordSegment};
use triseme_formats::FormatError;

use crate::config::CorpusConfig;

/// Alignment file extensions, in the order they are looked for.
pub const ALIGNMENT_EXTENSIONS: &[&str] = &["TextGrid", "textgrid", "lab", "phn", "json"];

/// Why a corpus could not be loaded. Every variant names the file.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum CorpusError {
    /// The directory could not be listed.
    #[error("{path}: {source}")]
    Io {
        /// The directory.
        path: String,
        /// The I/O error.
        source: std::io::Error,
    },
    /// No landmark files at all.
    #[error(
        "{path}: no utterances found (expected <utt>.npy files or <utt>/ folders of OBJ frames in {path}/utterances or {path})"
    )]
    Empty {
        /// The corpus directory.
        path: String,
    },
    /// A landmark file has no alignment beside it.
    #[error("{path}: no alignment found beside it (looked for {looked_for})")]
    MissingAlignment {
        /// The landmark file.
        path: String,
        /// The names tried.
        looked_for: String,
    },
    /// A file could not be read or parsed.
    #[error(transparent)]
    Format(#[from] FormatError),
    /// A landmark file has another point count than the first one.
    #[error("{path}: {found} landmarks per frame, but {first} has {expected}")]
    PointCount {
        /// The landmark file.
        path: String,
        /// Its point count.
        found: usize,
        /// The first file.
        first: String,
        /// The first file's point count.
        expected: usize,
    },
    /// A landmark file has no frames.
    #[error("{path}: no frames")]
    NoFrames {
        /// The landmark file.
        path: String,
    },
    /// Every frame is missing.
    #[error(
        "{path}: every one of its {frames} frames is missing (NaN); remove the utterance or track the face again"
    )]
    AllMissing {
        /// The landmark file.
        path: String,
        /// Frame count.
        frames: usize,
    },
    /// The alignment runs past the end of the motion.
    #[error(
        "{alignment}: the alignment ends at {end:.3} s, but {npy} has {frames} frames at {fps} fps ({duration:.3} s); is corpus.fps right?"
    )]
    TooLong {
        /// The alignment file.
        alignment: String,
        /// The landmark file.
        npy: String,
        /// End of the alignment.
        end: f64,
        /// Frames of motion.
        frames: usize,
        /// Configured fps.
        fps: f64,
        /// Motion duration.
        duration: f64,
    },
    /// Every frame has a missing or non-finite coordinate, some of them ±Inf.
    #[error(
        "{path}: every one of its {frames} frames has a missing or non-finite coordinate ({inf} with ±Inf, {nan} with NaN only); remove the utterance or track the face again"
    )]
    AllNonFinite {
        /// The landmark file.
        path: String,
        /// Frame count.
        frames: usize,
        /// Frames with an infinite coordinate.
        inf: usize,
        /// Frames with NaN but no infinite coordinate.
        nan: usize,
    },
    /// Two entries of the corpus directory give the same utterance name.
    #[error(
        "{first} and {second} are both utterance {name:?}; keep one of them (an utterance is either <utt>.npy or an <utt>/ folder of OBJ frames)"
    )]
    Duplicate {
        /// The name.
        name: String,
        /// The first entry.
        first: String,
        /// The second entry.
        second: String,
    },
    /// `--strict`: something was skipped.
    #[error("{path}: {reason} (refused under --strict; without it the entry is skipped with a note)")]
    Strict {
        /// The entry.
        path: String,
        /// Why it would be skipped.
        reason: String,
    },
    /// The `--only` / holdout selection names an utterance the corpus lacks.
    #[error("{path}: no utterance named {name:?}")]
    UnknownUtterance {
        /// The corpus directory.
        path: String,
        /// The missing name.
        name: String,
    },
}

/// One recorded utterance.
#[derive(Debug, Clone)]
pub struct Utterance {
    /// The file stem, e.g. `bbaf2n`.
    pub name: String,
    /// The landmark file.
    pub npy_path: PathBuf,
    /// The alignment file.
    pub alignment_path: PathBuf,
    /// Landmarks `(T, P, 3)` in the corpus's convention; missing frames are NaN.
    pub landmarks: LandmarkSeq,
    /// The phone alignment.
    pub phones: Alignment,
    /// The words, when the alignment file has them.
    pub words: Option<Vec<WordSegment>>,
}

/// An entry of a corpus directory that is not loaded, and why.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Skipped {
    /// The entry.
    pub path: PathBuf,
    /// Why it is not an utterance, or what is ignored.
    pub reason: String,
}

impl std::fmt::Display for Skipped {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}: {}", self.path.display(), self.reason)
    }
}

/// A loaded corpus.
#[derive(Debug, Clone)]
pub struct Corpus {
    /// The directory it came from.
    pub root: PathBuf,
    /// Landmarks per frame, the same for every utterance.
    pub points: usize,
    /// Utterances in name order.
    pub utterances: Vec<Utterance>,
    /// Entries of the directory that were not loaded, each with its reason (reported by the
    /// CLI, and refused by `triseme build --strict`).
    pub skipped: Vec<Skipped>,
}

impl Corpus {
    /// A corpus of generated utterances (`triseme-synthetic`'s corpus generator), as if loaded
    /// from a directory `<synthetic>` (paths are the utterance names). Feature `synthetic`.
    #[cfg(feature = "synthetic")]
    pub fn synthetic(utterances: Vec<triseme_synthetic::corpus::SyntheticUtterance>) -> Corpus {
        let points = utterances.first().map_or(0, |u| u.landmarks.points());
        Corpus {
            root: PathBuf::from("<synthetic>"),
            points,
            utterances: utterances
                .into_iter()
                .map(|u| Utterance {
                    npy_path: PathBuf::from(format!("{}.npy", u.name)),
                    alignment_path: PathBuf::from(format!("{}.TextGrid", u.name)),
                    name: u.name,
                    landmarks: u.landmarks,
                    phones: u.phones,
                    words: None,
                })
                .collect(),
            skipped: Vec::new(),
        }
    }

    /// Total number of frames.
    pub fn frames(&self) -> usize {
        self.utterances.iter().map(|u| u.landmarks.frames()).sum()
    }

    /// Splits off the named utterances (e.g. a held-out set), returning `(rest, selected)`.
    pub fn split(self, names: &[String]) -> Result<(Corpus, Corpus), CorpusError> {
        for n in names {
            if !self.utterances.iter().any(|u| &u.name == n) {
                return Err(CorpusError::UnknownUtterance {
                    path: self.root.display().to_string(),
                    name: n.clone(),
                });
            }
        }
        let (selected, rest): (Vec<Utterance>, Vec<Utterance>) =
            self.utterances.into_iter().partition(|u| names.contains(&u.name));
        Ok((
            Corpus {
                root: self.root.clone(),
                points: self.points,
                utterances: rest,
                skipped: self.skipped.clone(),
            },
            Corpus { root: self.root, points: self.points, utterances: selected, skipped: self.skipped },
        ))
    }
}

/// The landmark files of a corpus directory, in name order (see [`scan_utterances`], which
/// also says what was skipped).
pub fn list_utterances(dir: &Path) -> Result<Vec<PathBuf>, CorpusError> {
    Ok(scan_utterances(dir)?.0)
}

fn is_npy_name(p: &Path) -> bool {
    p.extension().is_some_and(|x| x.eq_ignore_ascii_case("npy"))
}

fn is_alignment_name(p: &Path) -> bool {
    p.extension().is_some_and(|x| ALIGNMENT_EXTENSIONS.iter().any(|e| x.eq_ignore_ascii_case(e)))
}

/// Why `meta` (of a path that followed its links) is not a regular file.
fn kind_of(meta: &std::fs::Metadata) -> &'static str {
    triseme_formats::limits::not_a_file(meta).unwrap_or("a regular file")
}

/// The landmark files (`<utt>.npy`, any case of the extension) and OBJ-sequence folders of a
/// corpus directory in name order, and every entry that looks like an utterance but is not
/// loaded, with the reason: a broken or looping symbolic link, an `.npy` that is a device or a
/// folder without OBJ frames, a folder without `.obj` files, an alignment with no landmarks
/// beside it. Two entries with the same utterance name (`u1.npy` and `u1/`) are an error.
pub fn scan_utterances(dir: &Path) -> Result<(Vec<PathBuf>, Vec<Skipped>), CorpusError> {
    let sub = dir.join("utterances");
    let base = if sub.is_dir() { sub } else { dir.to_path_buf() };
    let entries = std::fs::read_dir(&base)
        .map_err(|source| CorpusError::Io { path: base.display().to_string(), source })?;
    let mut out = Vec::new();
    let mut skipped = Vec::new();
    let mut alignments = Vec::new();
    let mut paths: Vec<PathBuf> = Vec::new();
    for e in entries {
        let e = e.map_err(|source| CorpusError::Io { path: base.display().to_string(), source })?;
        paths.push(e.path());
    }
    paths.sort();
    for p in paths {
        let hidden = p.file_name().is_some_and(|n| n.to_string_lossy().starts_with('.'));
        if hidden {
            continue;
        }
        let skip = |reason: String| Skipped { path: p.clone(), reason };
        let link = std::fs::symlink_metadata(&p).is_ok_and(|m| m.file_type().is_symlink());
        let meta = match std::fs::metadata(&p) {
            Ok(m) => m,
            Err(e) if link => {
                let why = if e.raw_os_error() == Some(40) {
                    "a symbolic link that loops (ELOOP)".to_owned()
                } else {
                    format!("a broken symbolic link ({e})")
                };
                skipped.push(skip(why));
                continue;
            }
            Err(e) => {
                skipped.push(skip(format!("cannot be read ({e})")));
                continue;
            }
        };
        if meta.is_dir() {
            let has_obj = std::fs::read_dir(&p).is_ok_and(|mut d| {
                d.any(|f| {
                    f.is_ok_and(|f| f.path().extension().is_some_and(|x| x.eq_ignore_ascii_case("obj")))
                })
            });
            if has_obj {
                out.push(p);
            } else {
                skipped.push(skip("a folder without .obj frames, so not an utterance".into()));
            }
        } else if is_npy_name(&p) {
            if meta.is_file() {
                out.push(p);
            } else {
                skipped.push(skip(format!("{}, not a regular file", kind_of(&meta))));
            }
        } else if is_alignment_name(&p) && meta.is_file() {
            alignments.push(p);
        }
    }
    // One name, one utterance.
    let mut names: std::collections::BTreeMap<String, &PathBuf> = std::collections::BTreeMap::new();
    for p in &out {
        let name = utterance_name(p);
        if let Some(first) = names.insert(name.clone(), p) {
            return Err(CorpusError::Duplicate {
                name,
                first: first.display().to_string(),
                second: p.display().to_string(),
            });
        }
    }
    for a in alignments {
        let stem = a.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default();
        if !names.contains_key(&stem) {
            skipped.push(Skipped {
                path: a,
                reason: format!("an alignment with no landmarks beside it (no {stem}.npy or {stem}/ folder)"),
            });
        }
    }
    skipped.sort_by(|a, b| a.path.cmp(&b.path));
    if out.is_empty() {
        return Err(CorpusError::Empty { path: dir.display().to_string() });
    }
    Ok((out, skipped))
}

/// The utterance name of a landmark file (its stem) or OBJ folder (its name).
fn utterance_name(p: &Path) -> String {
    if p.is_dir() { p.file_name() } else { p.file_stem() }
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default()
}

/// Finds the alignment file beside a landmark file (or OBJ-sequence folder).
pub fn alignment_beside(npy: &Path) -> Result<PathBuf, CorpusError> {
    for ext in ALIGNMENT_EXTENSIONS {
        let p = if npy.is_dir() {
            let mut name = npy.as_os_str().to_owned();
            name.push(format!(".{ext}"));
            PathBuf::from(name)
        } else {
            npy.with_extension(ext)
        };
        if p.is_file() {
            return Ok(p);
        }
    }
    // Any case of the extension (`U.TEXTGRID`, `u.LAB`), when no exact name exists.
    let stem = std::ffi::OsString::from(utterance_name(npy));
    if let Some(Ok(entries)) = npy.parent().map(std::fs::read_dir) {
        let mut found: Vec<PathBuf> = entries
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| p.file_stem() == Some(stem.as_os_str()) && is_alignment_name(p) && p.is_file())
            .collect();
        found.sort();
        if let Some(p) = found.into_iter().next() {
            return Ok(p);
        }
    }
    Err(CorpusError::MissingAlignment {
        path: npy.display().to_string(),
        looked_for: ALIGNMENT_EXTENSIONS.iter().map(|e| format!(".{e}")).collect::<Vec<_>>().join(", "),
    })
}

/// Reads an alignment file of any supported format (detected by content, see
/// [`triseme_formats::read_alignment_file`]); `tier` is a build config's `phone_tier` (a tier
/// or speaker name, else the file's only phone tier). The phones start at 0.
pub fn read_alignment(path: &Path, tier: &str) -> Result<(Alignment, Option<Vec<WordSegment>>), FormatError> {
    let options = triseme_formats::ReadOptions {
        tier: triseme_formats::TierChoice::Preferred(tier.to_owned()),
        ..Default::default()
    };
    let read = read_alignment_with(path, &options)?;
    Ok((read.phones, read.words))
}

/// Reads an alignment file with explicit choices (`--tier`, `--speaker`, `--labels`,
/// `--utterance`), returning what the reader detected as well (for the CLI's note).
pub fn read_alignment_with(
    path: &Path,
    options: &triseme_formats::ReadOptions,
) -> Result<triseme_formats::ReadAlignment, FormatError> {
    triseme_formats::read_alignment_file(path, options)
}

/// Loads every utterance of `dir` (in parallel), validating what the build relies on.
/// `progress` is called once per loaded utterance.
pub fn load(dir: &Path, config: &CorpusConfig, progress: &(dyn Fn() + Sync)) -> Result<Corpus, CorpusError> {
    let (files, mut skipped) = scan_utterances(dir)?;
    let loaded: Vec<Result<Utterance, CorpusError>> = files
        .par_iter()
        .map(|npy| {
            let r = load_one(npy, config);
            progress();
            r
        })
        .collect();
    let mut utterances = Vec::with_capacity(loaded.len());
    for u in loaded {
        utterances.push(u?);
    }
    // An utterance with more than one alignment: one is used, the others are named.
    for u in &utterances {
        for ext in ALIGNMENT_EXTENSIONS {
            let other = if u.npy_path.is_dir() {
                let mut name = u.npy_path.as_os_str().to_owned();
                name.push(format!(".{ext}"));
                PathBuf::from(name)
            } else {
                u.npy_path.with_extension(ext)
            };
            if other != u.alignment_path && other.is_file() && !same_file(&other, &u.alignment_path) {
                skipped.push(Skipped {
                    path: other,
                    reason: format!(
                        "ignored: {} is the alignment used for {}",
                        u.alignment_path.display(),
                        u.name
                    ),
                });
            }
        }
    }
    skipped.sort_by(|a, b| a.path.cmp(&b.path));
    let first = &utterances[0];
    let points = first.landmarks.points();
    for u in &utterances {
        if u.landmarks.points() != points {
            return Err(CorpusError::PointCount {
                path: u.npy_path.display().to_string(),
                found: u.landmarks.points(),
                first: first.npy_path.display().to_string(),
                expected: points,
            });
        }
    }
    Ok(Corpus { root: dir.to_path_buf(), points, utterances, skipped })
}

/// Whether two paths are the same file (on a case-insensitive file system `u.TextGrid` and
/// `u.textgrid` are).
fn same_file(a: &Path, b: &Path) -> bool {
    match (std::fs::canonicalize(a), std::fs::canonicalize(b)) {
        (Ok(a), Ok(b)) => a == b,
        _ => false,
    }
}

/// Reads an OBJ sequence: every `*.obj` in `dir`, in file-name order, one frame each.
fn read_obj_sequence(dir: &Path) -> Result<LandmarkSeq, CorpusError> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(dir)
        .map_err(|source| CorpusError::Io { path: dir.display().to_string(), source })?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x.eq_ignore_ascii_case("obj")))
        .collect();
    files.sort();
    let mut points = None;
    let mut data = Vec::new();
    for f in &files {
        let mesh = triseme_formats::read_obj(f)?;
        let n = *points.get_or_insert(mesh.vertices.len());
        if mesh.vertices.len() != n {
            return Err(CorpusError::PointCount {
                path: f.display().to_string(),
                found: mesh.vertices.len(),
                first: files[0].display().to_string(),
                expected: n,
            });
        }
        data.extend(mesh.vertices.iter().flat_map(|v| v.map(|c| c as f32)));
    }
    Ok(LandmarkSeq::new(files.len(), points.unwrap_or(0), data).expect("frames × points × 3"))
}

fn load_one(npy: &Path, config: &CorpusConfig) -> Result<Utterance, CorpusError> {
    let landmarks =
        if npy.is_dir() { read_obj_sequence(npy)? } else { triseme_formats::read_npy_landmarks(npy)? };
    let frames = landmarks.frames();
    if frames == 0 || landmarks.points() == 0 {
        return Err(CorpusError::NoFrames { path: npy.display().to_string() });
    }
    if (0..frames).all(|t| landmarks.is_missing(t)) {
        let inf = (0..frames).filter(|&t| landmarks.frame(t).iter().any(|v| v.is_infinite())).count();
        if inf > 0 {
            return Err(CorpusError::AllNonFinite {
                path: npy.display().to_string(),
                frames,
                inf,
                nan: frames - inf,
            });
        }
        return Err(CorpusError::AllMissing { path: npy.display().to_string(), frames });
    }
    let alignment_path = alignment_beside(npy)?;
    let (phones, words) = read_alignment(&alignment_path, &config.phone_tier)?;
    let phones = phones.merge_repeated_silence();
    let duration = frames as f64 / config.fps;
    if phones.end() > duration + config.alignment_slack {
        return Err(CorpusError::TooLong {
            alignment: alignment_path.display().to_string(),
            npy: npy.display().to_string(),
            end: phones.end(),
            frames,
            fps: config.fps,
            duration,
        });
    }
    let name = utterance_name(npy);
    Ok(Utterance { name, npy_path: npy.to_path_buf(), alignment_path, landmarks, phones, words })
}
