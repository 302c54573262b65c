//! GRID: the vocabulary is in the dictionary, and the duration model on the real data.

use std::collections::{BTreeMap, HashMap};

use triseme_core::Phoneme;
use triseme_lexicon::{
    DurationModel, TimingOptions, evaluate_durations, synthesize_timing, training_contexts,
};

use crate::support::{Utterance, dict, fixture_dir, load_grid, require_shared_dir, symbols};

/// Every (word, aligned phones) of the words tiers, with counts.
fn word_phones(grid: &[(String, Utterance)]) -> BTreeMap<(String, String), usize> {
    let mut out = BTreeMap::new();
    for (_, (alignment, words)) in grid {
        for w in words.as_deref().unwrap_or_default().iter().filter(|w| !w.word.is_empty()) {
            let phones = alignment
                .segments()
                .iter()
                .filter(|s| s.start >= w.start - 1e-6 && s.end <= w.end + 1e-6)
                .map(|s| s.phoneme);
            *out.entry((w.word.clone(), symbols(phones))).or_insert(0) += 1;
        }
    }
    out
}

fn check_vocabulary(grid: &[(String, Utterance)]) -> usize {
    let pairs = word_phones(grid);
    let mut words: Vec<&str> = pairs.keys().map(|(w, _)| w.as_str()).collect();
    words.dedup();
    for ((word, aligned), count) in &pairs {
        let entry =
            dict().lookup(word).unwrap_or_else(|| panic!("GRID word {word:?} is not in the dictionary"));
        let variants: Vec<String> = entry.iter().map(|v| symbols(v.iter().map(|p| p.phoneme))).collect();
        assert!(
            variants.contains(aligned),
            "{word:?} aligned as {aligned} ({count}x) is none of the dictionary's variants {variants:?}"
        );
    }
    words.len()
}

#[test]
fn every_fixture_word_is_in_the_dictionary_as_aligned() {
    let grid = load_grid(&fixture_dir());
    let n = check_vocabulary(&grid);
    assert!(n >= 40, "the fixture vocabulary has {n} words");
}

#[test]
#[ignore = "needs the GRID dev set (../shared/data/grid-s1 or TRISEME_GRID_DIR)"]
fn every_word_of_the_full_dev_set_is_in_the_dictionary() {
    let dir = require_shared_dir();
    let n = check_vocabulary(&load_grid(&dir));
    // 4 commands, 4 colours, 4 prepositions, 25 letters, 10 digits, 4 adverbs.
    assert_eq!(n, 51);
}

#[test]
fn fixture_transcripts_time_from_text() {
    let dir = fixture_dir();
    let grid = load_grid(&dir);
    let train: Vec<Utterance> = grid.iter().map(|(_, u)| u.clone()).collect();
    let model = DurationModel::fit(&train).unwrap();
    let manifest = std::fs::read_to_string(dir.join("manifest.tsv")).unwrap();
    for line in manifest.lines().skip(1) {
        let text = line.rsplit('\t').next().unwrap();
        let timed = synthesize_timing(text, dict(), &model, 1.0, &TimingOptions::default()).unwrap();
        let speech: Vec<Phoneme> =
            timed.alignment.segments().iter().map(|s| s.phoneme).filter(|p| !p.is_silence()).collect();
        assert_eq!(speech, timed.transcript.phonemes(), "{text}");
        assert_eq!(timed.words.iter().filter(|w| !w.word.is_empty()).count(), 6, "{text}");
        // Six GRID words last about a second and a half.
        let span = timed.alignment.end() - 0.6;
        assert!((0.8..2.5).contains(&span), "{text}: {span:.3} s of speech");
    }
}

/// The measurement of docs/text.md, as a test: fit on all but the last 100 manifest rows,
/// evaluate on those 100, against the per-phoneme-mean baseline.
#[test]
#[ignore = "needs the GRID dev set (../shared/data/grid-s1 or TRISEME_GRID_DIR)"]
fn beats_the_per_phoneme_mean_on_the_held_out_grid_utterances() {
    let dir = require_shared_dir();
    let all: Vec<Utterance> = load_grid(&dir).into_iter().map(|(_, u)| u).collect();
    assert!(all.len() > 200, "{} utterances", all.len());
    let (train, test) = all.split_at(all.len() - 100);
    let mut sums: HashMap<Phoneme, (f64, f64)> = HashMap::new();
    for (a, w) in train {
        for (c, d) in training_contexts(a, w.as_deref()).unwrap() {
            let e = sums.entry(c.phoneme).or_default();
            e.0 += d;
            e.1 += 1.0;
        }
    }
    let model = DurationModel::fit(train).unwrap();
    let base =
        evaluate_durations(test, |c| sums.get(&c.phoneme).map_or(0.08, |(s, n)| s / n)).unwrap().unwrap();
    let m = evaluate_durations(test, |c| model.predict(c)).unwrap().unwrap();
    println!(
        "GRID held-out {} phones: per-phoneme mean MAE {:.2} ms r {:.3}; model MAE {:.2} ms r {:.3}",
        m.phones, base.mae_ms, base.correlation, m.mae_ms, m.correlation
    );
    assert!(m.mae_ms < 0.9 * base.mae_ms, "model {:.2} ms vs baseline {:.2} ms", m.mae_ms, base.mae_ms);
    assert!(m.correlation > base.correlation + 0.05, "r {:.3} vs {:.3}", m.correlation, base.correlation);
}
