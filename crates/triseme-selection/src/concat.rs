//! Concatenation costs φ between consecutive candidates (paper §6, Fig. 9-left).

use serde::{Deserialize, Serialize};
use triseme_core::{ConcatenationCost, JoinPoint};

/// The paper's concatenation cost `φ = −cos α`.
///
/// **Which angle (Fig. 9-left).** Let `v = ⟨v₁, v₂, v₃⟩` be the candidate chosen for slot `i` and
/// `w = ⟨w₁, w₂, w₃⟩` the one for slot `i + 1`, each a piece of some recorded trajectory in
/// coefficient space. The synthesised curve runs through the "quadriphone" `⟨v₁, v₂, w₂, w₃⟩`
/// and keeps only the transition `⟨v₂, w₂⟩`; at `v₂` it keeps the tangent of `v`'s recorded
/// curve, at `w₂` that of `w`'s. `α` is the angle between those two tangents: the unit tangent
/// of `v`'s original trajectory at its centre viseme `v₂` and the unit tangent of `w`'s original
/// trajectory at its centre viseme `w₂` (the [`JoinPoint::tangent`]s, see
/// [`crate::TriphoneDb`] for the central difference). `φ = −cos α ∈ [−1, 1]`: parallel tangents
/// (the two pieces move the same way) cost −1, the best; opposite ones +1.
///
/// The tangents are normalised here as well, so any non-zero vectors may be passed. A zero
/// tangent (a still curve, the neutral face) has no direction: `φ = 0`, the cost of
/// perpendicular tangents. Rounding is clamped into `[−1, 1]`; the result is NaN only when a
/// tangent holds NaN or overflows, which the search reports as an error.
///
/// [`ConcatenationCost::range`] is `Some(2.0)`, which lets the lattice search prune exactly.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct NegativeCosine;

/// `cos` of the angle between `a` and `b`, 0 when either is the zero vector.
///
/// Each of the three sums is a [`dot`]; [`crate::lattice`]'s bulk kernel for this cost uses the
/// same [`dot`]s, so both give the same bits.
pub(crate) fn cosine(a: &[f64], b: &[f64]) -> f64 {
    assert_eq!(a.len(), b.len(), "tangents of different dimension");
    let (aa, bb) = (dot(a, a), dot(b, b));
    if aa == 0.0 || bb == 0.0 {
        return 0.0;
    }
    clamp_cos(dot(a, b) / (aa.sqrt() * bb.sqrt()))
}

/// The dot product in a fixed order: 8 lanes (lane `l` sums the coefficients `l, l + 8, …`
/// left to right), then the lanes pairwise. Independent lanes let the compiler vectorise and
/// hide the addition latency; the fixed order keeps it deterministic.
#[inline(always)]
pub(crate) fn dot(a: &[f64], b: &[f64]) -> f64 {
    const L: usize = 8;
    let mut acc = [0.0f64; L];
    let (ca, cb) = (a.chunks_exact(L), b.chunks_exact(L));
    let (ra, rb) = (ca.remainder(), cb.remainder());
    for (x, y) in ca.zip(cb) {
        for l in 0..L {
            acc[l] += x[l] * y[l];
        }
    }
    for (l, (&x, &y)) in ra.iter().zip(rb).enumerate() {
        acc[l] += x * y;
    }
    ((acc[0] + acc[4]) + (acc[2] + acc[6])) + ((acc[1] + acc[5]) + (acc[3] + acc[7]))
}

/// Clamps rounding into `[−1, 1]`, keeping NaN.
#[inline(always)]
pub(crate) fn clamp_cos(c: f64) -> f64 {
    if c.is_nan() { c } else { c.clamp(-1.0, 1.0) }
}

impl ConcatenationCost for NegativeCosine {
    fn cost(&self, from: JoinPoint<'_>, to: JoinPoint<'_>) -> f64 {
        -cosine(from.tangent, to.tangent)
    }

    fn range(&self) -> Option<f64> {
        Some(2.0)
    }
}

/// `φ = −cos α + weight · ‖v₂ − w₂‖`: [`NegativeCosine`] plus the Euclidean distance between the
/// two centre visemes' coefficients. The paper tried this ("additional criteria, such as the
/// distance between |v₂| and |w₂|, did not improve the results"); it is here for experiments and
/// so that the search is exercised with an unbounded cost: [`ConcatenationCost::range`] is
/// `None` for any `weight > 0`, which turns pruning off.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct CosineWithDistance {
    /// Weight of the distance term (≥ 0; 0 is [`NegativeCosine`]).
    pub weight: f64,
}

impl ConcatenationCost for CosineWithDistance {
    fn cost(&self, from: JoinPoint<'_>, to: JoinPoint<'_>) -> f64 {
        assert_eq!(from.position.len(), to.position.len(), "positions of different dimension");
        let d2: f64 = from.position.iter().zip(to.position).map(|(&a, &b)| (a - b) * (a - b)).sum();
        -cosine(from.tangent, to.tangent) + self.weight * d2.sqrt()
    }

    fn range(&self) -> Option<f64> {
        (self.weight == 0.0).then_some(2.0)
    }
}
