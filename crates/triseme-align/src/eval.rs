//! Boundary accuracy of an alignment against a reference (the acceptance measure).
//!
//! The boundaries of an alignment are the start of every speech (non-`SIL`) phone, and the end
//! of every speech phone that is followed by silence or ends the alignment: every time at
//! which a speech phone begins or ends, each counted once. The speech phones of the two
//! alignments are paired by a longest common subsequence of their labels (identical sequences
//! pair one to one); a reference boundary is compared with the same boundary (start or end) of
//! its paired phone. Boundaries of unpaired reference phones are counted, not measured.

use triseme_core::{Alignment, PhoneSegment};

/// The measured boundary errors of one or more alignments.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct BoundaryComparison {
    /// `|hypothesis − reference|` in seconds, one per paired boundary, in reference order.
    pub errors: Vec<f64>,
    /// Reference boundaries whose phone had no partner in the hypothesis.
    pub unpaired: usize,
    /// Speech phones in the reference.
    pub reference_phones: usize,
    /// Speech phones in the hypothesis.
    pub hypothesis_phones: usize,
}

impl BoundaryComparison {
    /// Appends another comparison (e.g. the next utterance's).
    pub fn extend(&mut self, other: BoundaryComparison) {
        self.errors.extend(other.errors);
        self.unpaired += other.unpaired;
        self.reference_phones += other.reference_phones;
        self.hypothesis_phones += other.hypothesis_phones;
    }

    /// Fraction of all reference boundaries (paired or not) whose error is at most
    /// `tolerance` seconds; an unpaired boundary counts as outside. `None` with no boundary.
    pub fn within(&self, tolerance: f64) -> Option<f64> {
        let total = self.errors.len() + self.unpaired;
        if total == 0 {
            return None;
        }
        // A hair of slack: references are rounded to 1 ms, so 0.040 may be stored as 0.0400000001.
        let ok = self.errors.iter().filter(|&&e| e <= tolerance + 1e-9).count();
        Some(ok as f64 / total as f64)
    }

    /// The `q`-quantile (`0 ≤ q ≤ 1`) of the paired errors by the nearest-rank rule (the
    /// smallest error with at least `q` of the errors at or below it); `median` is `q = 0.5`.
    /// `None` with no paired boundary.
    pub fn quantile(&self, q: f64) -> Option<f64> {
        if self.errors.is_empty() {
            return None;
        }
        let mut sorted = self.errors.clone();
        sorted.sort_by(f64::total_cmp);
        let rank = (q.clamp(0.0, 1.0) * sorted.len() as f64).ceil() as usize;
        Some(sorted[rank.saturating_sub(1).min(sorted.len() - 1)])
    }
}

/// Compares the boundaries of `hypothesis` with those of `reference` (see the module docs).
pub fn compare_boundaries(reference: &Alignment, hypothesis: &Alignment) -> BoundaryComparison {
    let speech = |a: &Alignment| -> Vec<(usize, PhoneSegment)> {
        a.segments().iter().copied().enumerate().filter(|(_, s)| !s.phoneme.is_silence()).collect()
    };
    let r = speech(reference);
    let h = speech(hypothesis);
    let pairs = lcs_pairs(&r, &h);
    let mut partner: Vec<Option<usize>> = vec![None; r.len()];
    for (i, j) in pairs {
        partner[i] = Some(j);
    }
    let segs = reference.segments();
    let mut out =
        BoundaryComparison { reference_phones: r.len(), hypothesis_phones: h.len(), ..Default::default() };
    for (i, &(index, seg)) in r.iter().enumerate() {
        let ends_before_silence = segs.get(index + 1).is_none_or(|next| next.phoneme.is_silence());
        let count = 1 + usize::from(ends_before_silence);
        match partner[i] {
            Some(j) => {
                out.errors.push((h[j].1.start - seg.start).abs());
                if ends_before_silence {
                    out.errors.push((h[j].1.end - seg.end).abs());
                }
            }
            None => out.unpaired += count,
        }
    }
    out
}

/// Index pairs of a longest common subsequence of the two label sequences (ties broken
/// towards the earliest pairing, so the result is deterministic).
fn lcs_pairs(r: &[(usize, PhoneSegment)], h: &[(usize, PhoneSegment)]) -> Vec<(usize, usize)> {
    let (n, m) = (r.len(), h.len());
    // table[i][j]: LCS length of r[i..] and h[j..].
    let mut table = vec![vec![0u32; m + 1]; n + 1];
    for i in (0..n).rev() {
        for j in (0..m).rev() {
            table[i][j] = if r[i].1.phoneme == h[j].1.phoneme {
                table[i + 1][j + 1] + 1
            } else {
                table[i + 1][j].max(table[i][j + 1])
            };
        }
    }
    let (mut i, mut j) = (0, 0);
    let mut pairs = Vec::with_capacity(table[0][0] as usize);
    while i < n && j < m {
        if r[i].1.phoneme == h[j].1.phoneme && table[i][j] == table[i + 1][j + 1] + 1 {
            pairs.push((i, j));
            i += 1;
            j += 1;
        } else if table[i + 1][j] >= table[i][j + 1] {
            i += 1;
        } else {
            j += 1;
        }
    }
    pairs
}

/// The phone errors of a recognised phone sequence against a reference: the Levenshtein
/// alignment of their speech (non-`SIL`) phone labels, by unit costs.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct PhoneErrors {
    /// Reference phones replaced by another phone.
    pub substitutions: usize,
    /// Reference phones missing from the hypothesis.
    pub deletions: usize,
    /// Hypothesis phones with no reference phone.
    pub insertions: usize,
    /// Speech phones in the reference.
    pub reference_phones: usize,
}

impl PhoneErrors {
    /// Appends another count (e.g. the next utterance's).
    pub fn extend(&mut self, other: PhoneErrors) {
        self.substitutions += other.substitutions;
        self.deletions += other.deletions;
        self.insertions += other.insertions;
        self.reference_phones += other.reference_phones;
    }

    /// The phone error rate, (substitutions + deletions + insertions) / reference phones (it can
    /// exceed 1); `None` with no reference phone.
    pub fn rate(&self) -> Option<f64> {
        (self.reference_phones > 0).then(|| {
            (self.substitutions + self.deletions + self.insertions) as f64 / self.reference_phones as f64
        })
    }
}

/// Counts the phone errors of `hypothesis` against `reference` (see [`PhoneErrors`]).
pub fn phone_errors(reference: &Alignment, hypothesis: &Alignment) -> PhoneErrors {
    let speech = |a: &Alignment| -> Vec<triseme_core::Phoneme> {
        a.segments().iter().filter(|s| !s.phoneme.is_silence()).map(|s| s.phoneme).collect()
    };
    let (r, h) = (speech(reference), speech(hypothesis));
    let (n, m) = (r.len(), h.len());
    // cost[i][j]: edit distance of r[..i] and h[..j]; ties broken substitution, deletion,
    // insertion, so the counts are deterministic.
    let mut cost = vec![vec![0usize; m + 1]; n + 1];
    for (i, row) in cost.iter_mut().enumerate() {
        row[0] = i;
    }
    for (j, c) in cost[0].iter_mut().enumerate() {
        *c = j;
    }
    for i in 1..=n {
        for j in 1..=m {
            let sub = cost[i - 1][j - 1] + usize::from(r[i - 1] != h[j - 1]);
            cost[i][j] = sub.min(cost[i - 1][j] + 1).min(cost[i][j - 1] + 1);
        }
    }
    let mut out = PhoneErrors { reference_phones: n, ..PhoneErrors::default() };
    let (mut i, mut j) = (n, m);
    while i > 0 || j > 0 {
        if i > 0 && j > 0 && cost[i][j] == cost[i - 1][j - 1] + usize::from(r[i - 1] != h[j - 1]) {
            out.substitutions += usize::from(r[i - 1] != h[j - 1]);
            i -= 1;
            j -= 1;
        } else if i > 0 && cost[i][j] == cost[i - 1][j] + 1 {
            out.deletions += 1;
            i -= 1;
        } else {
            out.insertions += 1;
            j -= 1;
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use triseme_core::Phoneme as P;

    fn alignment(phones: &[P]) -> Alignment {
        let segs = phones
            .iter()
            .enumerate()
            .map(|(i, &phoneme)| PhoneSegment { phoneme, start: i as f64 * 0.1, end: (i + 1) as f64 * 0.1 })
            .collect();
        Alignment::new(segs).unwrap()
    }

    #[test]
    fn phone_errors_count_each_kind_and_ignore_silence() {
        let r = alignment(&[P::SIL, P::B, P::IH, P::N, P::SIL, P::B, P::L, P::UW]);
        // IH → EH (sub), N dropped (del), an extra T (ins); the silences do not count.
        let h = alignment(&[P::B, P::EH, P::SIL, P::SIL, P::B, P::L, P::UW, P::T]);
        let e = phone_errors(&r, &h);
        assert_eq!(e, PhoneErrors { substitutions: 1, deletions: 1, insertions: 1, reference_phones: 6 });
        assert_eq!(e.rate(), Some(0.5));
        assert_eq!(phone_errors(&r, &r).rate(), Some(0.0));
        let silence = alignment(&[P::SIL]);
        assert_eq!(phone_errors(&silence, &r).rate(), None);
        assert_eq!(phone_errors(&r, &silence).deletions, 6);
    }
}
