//! Quartets: the paper's four-digit description of how far a viseme cluster spreads along each
//! of the four branches of the star-shaped LLE manifold (§4, Table 1).

use std::fmt;
use std::str::FromStr;

use serde::{Deserialize, Serialize};

/// A string or digit array that is not a valid quartet.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[non_exhaustive]
pub enum QuartetError {
    /// The text is not exactly four characters long.
    #[error("quartet {text:?} must have exactly 4 digits")]
    Length {
        /// The offending text.
        text: String,
    },
    /// A character is not a digit in `0..=6`.
    #[error("quartet {text:?}: {found:?} at position {position} is not a digit 0..=6")]
    Digit {
        /// The offending text.
        text: String,
        /// The offending character.
        found: char,
        /// 1-based position of the character.
        position: usize,
    },
}

/// Four digits `0..=Quartet::MAX_DIGIT`, one per star axis in the model's fixed axis order.
///
/// `Ord` is lexicographic (for sorted tables); the paper's *inclusion* partial order is
/// [`Quartet::is_included_in`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(try_from = "String", into = "String")]
pub struct Quartet([u8; 4]);

impl Quartet {
    /// The paper's number of quantisation steps, `Q = 6`.
    pub const MAX_DIGIT: u8 = 6;
    /// `0000`, the neutral PIT viseme: included in every quartet.
    pub const PIT: Quartet = Quartet([0; 4]);

    /// Builds a quartet, checking every digit is in `0..=6`.
    pub fn new(digits: [u8; 4]) -> Result<Quartet, QuartetError> {
        if let Some(pos) = digits.iter().position(|&d| d > Self::MAX_DIGIT) {
            let text: String = digits.iter().map(|d| d.to_string()).collect();
            return Err(QuartetError::Digit {
                found: char::from_digit(u32::from(digits[pos] % 10), 10).unwrap_or('?'),
                text,
                position: pos + 1,
            });
        }
        Ok(Quartet(digits))
    }

    /// The four digits in axis order.
    pub const fn digits(self) -> [u8; 4] {
        self.0
    }

    /// The paper's inclusion `self ⊂ other`: every digit of `self` is ≤ the same digit of
    /// `other`. Reflexive (`A ⊂ A`), antisymmetric and transitive: a partial order.
    /// In the substitution rule, a candidate `B` may stand in for a desired `A` when `B ⊂ A`.
    pub fn is_included_in(self, other: Quartet) -> bool {
        self.0.iter().zip(other.0.iter()).all(|(a, b)| a <= b)
    }

    /// The paper's substitution distance: the sum of the digit differences, `Σ |aᵢ − bᵢ|`.
    /// For `B ⊂ A` this is `Σ (aᵢ − bᵢ)`, the paper's cost of substituting `B` for `A`.
    pub fn distance(self, other: Quartet) -> u32 {
        self.0.iter().zip(other.0.iter()).map(|(&a, &b)| u32::from(a.abs_diff(b))).sum()
    }

    /// Sum of the digits: how far the cluster spreads in total.
    pub fn spread(self) -> u32 {
        self.0.iter().map(|&d| u32::from(d)).sum()
    }
}

impl fmt::Display for Quartet {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let [a, b, c, d] = self.0;
        write!(f, "{a}{b}{c}{d}")
    }
}

impl FromStr for Quartet {
    type Err = QuartetError;
    fn from_str(text: &str) -> Result<Self, Self::Err> {
        let chars: Vec<char> = text.chars().collect();
        if chars.len() != 4 {
            return Err(QuartetError::Length { text: text.to_owned() });
        }
        let mut digits = [0u8; 4];
        for (i, &c) in chars.iter().enumerate() {
            match c.to_digit(10) {
                Some(d) if d <= u32::from(Self::MAX_DIGIT) => digits[i] = d as u8,
                _ => {
                    return Err(QuartetError::Digit { text: text.to_owned(), found: c, position: i + 1 });
                }
            }
        }
        Ok(Quartet(digits))
    }
}

impl TryFrom<String> for Quartet {
    type Error = QuartetError;
    fn try_from(s: String) -> Result<Self, Self::Error> {
        s.parse()
    }
}

impl From<Quartet> for String {
    fn from(q: Quartet) -> String {
        q.to_string()
    }
}
