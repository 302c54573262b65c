//! Where a build reads its corpus from: [`CorpusSource`], the narrow interface between the
//! build and a corpus, so that one build code path serves a loaded [`Corpus`] and corpora too
//! large to hold (a generated one, [`SyntheticSource`]).
//!
//! Design choice: a source gives everything small up front (names, phones, words, frame
//! counts) and one utterance's landmarks on demand ([`CorpusSource::load`]). The build reads
//! the landmarks in passes (load → register → accumulate → drop, a bounded chunk of
//! utterances at a time) and keeps only what its later stages need, so the landmarks of the
//! whole corpus are never held at once unless the source holds them itself (a [`Corpus`] does,
//! and lends them without copying).

use std::borrow::Cow;
use std::path::Path;

use triseme_core::{Alignment, LandmarkSeq, WordSegment};

use crate::Error;
use crate::corpus::Corpus;

/// A corpus as the build reads it: utterances `0..len()` in a fixed order.
///
/// `load(i)` must return the same landmarks every time it is called for `i` (the build may
/// call it several times per utterance, from several threads), with `frames(i)` frames of
/// `points()` points.
pub trait CorpusSource: Sync {
    /// The directory it came from (where the build looks for `corpus.topology`; recorded in
    /// the model).
    fn root(&self) -> &Path;
    /// Landmarks per frame, the same for every utterance.
    fn points(&self) -> usize;
    /// Number of utterances.
    fn len(&self) -> usize;
    /// True when there are no utterances.
    fn is_empty(&self) -> bool {
        self.len() == 0
    }
    /// Utterance `i`'s name (unique).
    fn name(&self, i: usize) -> &str;
    /// Utterance `i`'s landmark file, for messages.
    fn path(&self, i: usize) -> &Path;
    /// Utterance `i`'s frame count.
    fn frames(&self, i: usize) -> usize;
    /// Utterance `i`'s phone alignment.
    fn phones(&self, i: usize) -> &Alignment;
    /// Utterance `i`'s words, when it has them.
    fn words(&self, i: usize) -> Option<&[WordSegment]>;
    /// Utterance `i`'s landmarks `(T, P, 3)`, borrowed when the source holds them.
    fn load(&self, i: usize) -> Result<Cow<'_, LandmarkSeq>, Error>;
    /// Total frames.
    fn total_frames(&self) -> usize {
        (0..self.len()).map(|i| self.frames(i)).sum()
    }
}

impl CorpusSource for Corpus {
    fn root(&self) -> &Path {
        &self.root
    }
    fn points(&self) -> usize {
        self.points
    }
    fn len(&self) -> usize {
        self.utterances.len()
    }
    fn name(&self, i: usize) -> &str {
        &self.utterances[i].name
    }
    fn path(&self, i: usize) -> &Path {
        &self.utterances[i].npy_path
    }
    fn frames(&self, i: usize) -> usize {
        self.utterances[i].landmarks.frames()
    }
    fn phones(&self, i: usize) -> &Alignment {
        &self.utterances[i].phones
    }
    fn words(&self, i: usize) -> Option<&[WordSegment]> {
        self.utterances[i].words.as_deref()
    }
    fn load(&self, i: usize) -> Result<Cow<'_, LandmarkSeq>, Error> {
        Ok(Cow::Borrowed(&self.utterances[i].landmarks))
    }
}

/// A generated corpus of at least `frames` frames (`triseme-synthetic`'s
/// [`Streamed`](triseme_synthetic::corpus::Streamed) generator), as if loaded from a directory
/// `<synthetic>`: the phones of every utterance are planned up front, the landmarks are
/// generated again on every [`CorpusSource::load`] (a pure function of the seed and the index)
/// and never stored. The last utterance is cut so the corpus has exactly `frames` frames.
/// Feature `synthetic`.
#[cfg(feature = "synthetic")]
#[derive(Debug, Clone)]
pub struct SyntheticSource {
    generator: triseme_synthetic::corpus::Streamed,
    root: std::path::PathBuf,
    names: Vec<String>,
    paths: Vec<std::path::PathBuf>,
    plans: Vec<triseme_synthetic::corpus::Planned>,
    /// The cut of the last utterance.
    last_cut: Option<usize>,
}

#[cfg(feature = "synthetic")]
impl SyntheticSource {
    /// Plans utterances `0, 1, …` of `generator` until they hold `frames` frames (the last one
    /// cut to fit).
    pub fn new(generator: triseme_synthetic::corpus::Streamed, frames: usize) -> SyntheticSource {
        use triseme_synthetic::corpus::Streamed;
        let (mut plans, mut names, mut paths) = (Vec::new(), Vec::new(), Vec::new());
        let (mut total, mut last_cut) = (0usize, None);
        while total < frames {
            let mut plan = generator.plan(plans.len(), None);
            if total + plan.frames > frames {
                let cut = frames - total;
                plan = generator.plan(plans.len(), Some(cut));
                last_cut = Some(cut);
            }
            total += plan.frames;
            let name = Streamed::name(plans.len());
            paths.push(std::path::PathBuf::from(format!("{name}.npy")));
            names.push(name);
            plans.push(plan);
        }
        SyntheticSource { generator, root: "<synthetic>".into(), names, paths, plans, last_cut }
    }

    fn cut(&self, i: usize) -> Option<usize> {
        if i + 1 == self.plans.len() { self.last_cut } else { None }
    }

    /// Every utterance generated and held: the in-memory [`Corpus`] of the same data.
    pub fn to_corpus(&self) -> Corpus {
        Corpus::synthetic((0..self.plans.len()).map(|i| self.generator.utterance(i, self.cut(i))).collect())
    }
}

#[cfg(feature = "synthetic")]
impl CorpusSource for SyntheticSource {
    fn root(&self) -> &Path {
        &self.root
    }
    fn points(&self) -> usize {
        self.generator.points()
    }
    fn len(&self) -> usize {
        self.plans.len()
    }
    fn name(&self, i: usize) -> &str {
        &self.names[i]
    }
    fn path(&self, i: usize) -> &Path {
        &self.paths[i]
    }
    fn frames(&self, i: usize) -> usize {
        self.plans[i].frames
    }
    fn phones(&self, i: usize) -> &Alignment {
        &self.plans[i].phones
    }
    fn words(&self, _: usize) -> Option<&[WordSegment]> {
        None
    }
    fn load(&self, i: usize) -> Result<Cow<'_, LandmarkSeq>, Error> {
        Ok(Cow::Owned(self.generator.utterance(i, self.cut(i)).landmarks))
    }
}
