//! Candidate lists, sorted by cost then phoneme.

use triseme_core::{Phoneme, Triphone};
use triseme_substitution::{Candidate, ExactMatchRule, QuartetRule, triphone_candidates, viseme_candidates};

use crate::support::table1_subset;

fn phonemes(list: &[Candidate]) -> Vec<(Phoneme, f64)> {
    list.iter().map(|c| (c.phoneme, c.cost)).collect()
}

#[test]
fn candidates_for_v_are_v_then_f_then_pit() {
    use Phoneme::*;
    let rule = QuartetRule::new(table1_subset());
    // V = 3112: F = 1111 (3), PIT (7); B = 2113, K = 2222 and W = 6111 are not included.
    let got = viseme_candidates(&rule, V, [F, K, V, W, PIT, B, V, F]);
    assert_eq!(phonemes(&got), vec![(V, 0.0), (F, 3.0), (PIT, 7.0)]);
}

#[test]
fn ties_are_broken_by_phoneme_order() {
    use Phoneme::*;
    let rule = QuartetRule::new(table1_subset());
    // K = 2222: T shares the quartet (0.1); S, N, L = 2122 cost 1 each.
    let got = viseme_candidates(&rule, K, [S, N, T, L]);
    assert_eq!(phonemes(&got), vec![(T, 0.1), (L, 1.0), (N, 1.0), (S, 1.0)]);
}

#[test]
fn no_valid_candidate_gives_an_empty_list() {
    assert!(viseme_candidates(&ExactMatchRule, Phoneme::P, [Phoneme::B, Phoneme::M]).is_empty());
    assert!(viseme_candidates(&ExactMatchRule, Phoneme::P, []).is_empty());
}

#[test]
fn triphone_candidates_are_sorted_and_deduplicated() {
    use Phoneme::*;
    let rule = QuartetRule::new(table1_subset());
    let desired = Triphone::new(SIL, V, K);
    let exact = desired;
    let cheap = Triphone::new(SIL, V, T); // next: 0.1
    let costly = Triphone::new(K, F, S); // 1 + 9 + 1
    let invalid = Triphone::new(SIL, W, K);
    let got = triphone_candidates(&rule, &desired, [costly, invalid, cheap, exact, costly]);
    let got: Vec<(Triphone, f64)> = got.iter().map(|c| (c.triphone, c.cost)).collect();
    assert_eq!(got, vec![(exact, 0.0), (cheap, 0.1), (costly, 11.0)]);
}
