//! The crate's error type.

use triseme_core::Phoneme;

/// A substitution rule could not be built from the parameters or data it was given.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum SubstitutionError {
    /// A numeric parameter is outside its documented range.
    #[error("{name} = {value} is invalid: expected {expected}")]
    InvalidParameter {
        /// The parameter's name, e.g. `same_quartet_cost`.
        name: &'static str,
        /// The offending value.
        value: f64,
        /// The accepted range, in words.
        expected: &'static str,
    },
    /// A phoneme's mean shape has no coordinates.
    #[error("mean shape of phoneme {phoneme} is empty")]
    EmptyMean {
        /// The phoneme.
        phoneme: Phoneme,
    },
    /// Two mean shapes have different lengths.
    #[error(
        "mean shape of phoneme {phoneme} has {found} coordinates, but that of {reference} has {expected}"
    )]
    MeanDimension {
        /// The phoneme whose mean disagrees.
        phoneme: Phoneme,
        /// Its number of coordinates.
        found: usize,
        /// The phoneme whose length is taken as the reference (the first in phoneme order).
        reference: Phoneme,
        /// The reference length.
        expected: usize,
    },
    /// A mean shape holds NaN or an infinity.
    #[error("mean shape of phoneme {phoneme}: coordinate {index} is {value}, expected a finite number")]
    NonFiniteMean {
        /// The phoneme.
        phoneme: Phoneme,
        /// 0-based index of the coordinate.
        index: usize,
        /// The offending value.
        value: f64,
    },
    /// A distance or a scaled cost does not fit in an `f64`.
    #[error("the substitution cost between {a} and {b} overflows ({value})")]
    CostOverflow {
        /// One phoneme of the pair.
        a: Phoneme,
        /// The other phoneme of the pair.
        b: Phoneme,
        /// The non-finite value that came out.
        value: f64,
    },
    /// Normalising one rule to another needs pairs of phonemes both rules know.
    #[error(
        "cannot normalise the PCA-distance rule: {found} phoneme(s) have both a mean and a quartet, at least 2 are needed"
    )]
    TooFewCommonPhonemes {
        /// How many phonemes both rules know.
        found: usize,
    },
    /// The median distance of one of the rules is 0, so no scale maps one onto the other.
    #[error(
        "cannot normalise the PCA-distance rule: the median pairwise {which} over {phonemes} phonemes is 0"
    )]
    DegenerateNormalisation {
        /// Which median is 0: `"mean-shape distance"` or `"quartet distance"`.
        which: &'static str,
        /// How many phonemes entered the median.
        phonemes: usize,
    },
    /// A phoneme is listed in two different viseme classes.
    #[error("phoneme {phoneme} is in viseme class {first} and in viseme class {second} (0-based)")]
    AmbiguousClass {
        /// The phoneme.
        phoneme: Phoneme,
        /// The first class (0-based index) that lists it.
        first: usize,
        /// The second class that lists it.
        second: usize,
    },
}
