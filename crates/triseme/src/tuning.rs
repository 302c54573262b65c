//! Named overrides of the synthesis settings: what `triseme synth --set`, `triseme eval
//! --variant` and `cargo xtask experiment tune` change, written `key=value,key=value`.
//!
//! | key | meaning | default |
//! |---|---|---|
//! | `average` | recorded units averaged per slot | [`crate::synth::DEFAULT_AVERAGE`] |
//! | `blend` | hybrid only: share of the averaged units (the rest is the target trajectory) | [`crate::synth::DEFAULT_GUIDE`] |
//! | `gain` | hybrid only: scale of the coefficients around the mean face | idem |
//! | `detail` | hybrid only: share of the 5-frame detail added back | idem |
//! | `closure` | hybrid only: pull of P/B/M towards their closed shape (0–1) | idem |
//! | `cutoff` | low-pass cut-off in Hz | [`crate::synth::DEFAULT_HYBRID_CUTOFF_HZ`] (hybrid), [`crate::synth::DEFAULT_CUTOFF_HZ`] |
//! | `same-quartet` | substitution cost of another phoneme with the same quartet | [`crate::synth::SAME_QUARTET_COST`] |
//!
//! Unknown keys, repeated keys and values out of range are errors that name the key.

use std::fmt;
use std::str::FromStr;

use crate::{Error, SynthOptions};

/// Overrides of the synthesis settings; `None` keeps the method's own value.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Overrides {
    /// Units averaged per slot.
    pub average: Option<usize>,
    /// Share of the units in the hybrid blend.
    pub blend: Option<f64>,
    /// Hybrid gain.
    pub gain: Option<f64>,
    /// Hybrid detail.
    pub detail: Option<f64>,
    /// Hybrid bilabial closure strength.
    pub closure: Option<f64>,
    /// Low-pass cut-off (Hz).
    pub cutoff_hz: Option<f64>,
    /// Same-quartet substitution cost.
    pub same_quartet_cost: Option<f64>,
}

/// The keys, in the canonical order of [`Overrides`]'s `Display`.
pub const KEYS: [&str; 7] = ["average", "blend", "gain", "detail", "closure", "cutoff", "same-quartet"];

impl Overrides {
    /// Whether nothing is overridden.
    pub fn is_empty(&self) -> bool {
        *self == Overrides::default()
    }

    /// Whether a hybrid-only setting is overridden.
    pub fn touches_hybrid(&self) -> bool {
        self.blend.is_some() || self.gain.is_some() || self.detail.is_some() || self.closure.is_some()
    }

    /// `options` with the overrides applied (the same-quartet cost belongs to the rule:
    /// [`crate::Synthesizer::with_same_quartet_cost`]). Hybrid-only settings on a method without a
    /// target blend are an error.
    pub fn apply(&self, options: SynthOptions) -> Result<SynthOptions, Error> {
        let mut o = options;
        if let Some(a) = self.average {
            o = o.with_average(a);
        }
        if let Some(c) = self.cutoff_hz {
            o.cutoff_hz = Some(c);
        }
        if self.touches_hybrid() {
            let Some(g) = &mut o.guide else {
                return Err(Error::Insufficient(
                    "blend, gain, detail and closure are settings of the hybrid synthesis; use them with \
                     `--synthesis hybrid`"
                        .into(),
                ));
            };
            if let Some(v) = self.blend {
                g.blend = v;
            }
            if let Some(v) = self.gain {
                g.gain = v;
            }
            if let Some(v) = self.detail {
                g.detail = v;
            }
            if let Some(v) = self.closure {
                g.closure = v;
            }
            g.validate()?;
        }
        Ok(o)
    }
}

fn number(key: &str, value: &str) -> Result<f64, String> {
    let v: f64 = value.trim().parse().map_err(|_| format!("{key}={value:?} is not a number"))?;
    if !v.is_finite() {
        return Err(format!("{key}={value} must be finite"));
    }
    Ok(v)
}

fn unit(key: &str, value: &str) -> Result<f64, String> {
    let v = number(key, value)?;
    if !(0.0..=1.0).contains(&v) {
        return Err(format!("{key}={value} must be in [0, 1]"));
    }
    Ok(v)
}

fn non_negative(key: &str, value: &str) -> Result<f64, String> {
    let v = number(key, value)?;
    if v < 0.0 {
        return Err(format!("{key}={value} must be >= 0"));
    }
    Ok(v)
}

impl FromStr for Overrides {
    type Err = String;

    /// Parses `key=value,key=value` (spaces around the parts are ignored; an empty string is no
    /// override).
    fn from_str(text: &str) -> Result<Overrides, String> {
        let mut o = Overrides::default();
        let mut seen: Vec<&str> = Vec::new();
        for part in text.split(',').map(str::trim).filter(|p| !p.is_empty()) {
            let (key, value) = part
                .split_once('=')
                .ok_or_else(|| format!("{part:?}: expected key=value (keys: {})", KEYS.join(", ")))?;
            let key = key.trim();
            if seen.contains(&key) {
                return Err(format!("{key} is given twice"));
            }
            match key {
                "average" => {
                    let k: usize =
                        value.trim().parse().map_err(|_| format!("average={value:?} is not a count"))?;
                    if !(1..=crate::synth::MAX_AVERAGE).contains(&k) {
                        return Err(format!("average={k} must be in 1..={}", crate::synth::MAX_AVERAGE));
                    }
                    o.average = Some(k);
                }
                "blend" => o.blend = Some(unit(key, value)?),
                "gain" => o.gain = Some(non_negative(key, value)?),
                "detail" => o.detail = Some(non_negative(key, value)?),
                "closure" => o.closure = Some(unit(key, value)?),
                "cutoff" => {
                    let v = number(key, value)?;
                    if v <= 0.0 {
                        return Err(format!("cutoff={value} must be > 0 Hz"));
                    }
                    o.cutoff_hz = Some(v);
                }
                "same-quartet" => {
                    let v = non_negative(key, value)?;
                    if v >= 1.0 {
                        return Err(format!(
                            "same-quartet={value} must be below 1 (a cost of 1 or more would rank another \
                             phoneme with the same quartet below a one-digit substitution)"
                        ));
                    }
                    o.same_quartet_cost = Some(v);
                }
                other => return Err(format!("unknown setting {other:?} (keys: {})", KEYS.join(", "))),
            }
            seen.push(KEYS.iter().copied().find(|k| *k == key).unwrap_or("?"));
        }
        Ok(o)
    }
}

impl fmt::Display for Overrides {
    /// The canonical `key=value,…` form (keys in [`KEYS`] order; parses back to the same value).
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let mut parts: Vec<String> = Vec::new();
        if let Some(v) = self.average {
            parts.push(format!("average={v}"));
        }
        for (key, v) in [
            ("blend", self.blend),
            ("gain", self.gain),
            ("detail", self.detail),
            ("closure", self.closure),
            ("cutoff", self.cutoff_hz),
            ("same-quartet", self.same_quartet_cost),
        ] {
            if let Some(v) = v {
                parts.push(format!("{key}={v}"));
            }
        }
        f.write_str(&parts.join(","))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::SynthMode;

    #[test]
    fn parses_prints_and_round_trips() {
        let o: Overrides = " gain=1.1 , blend=0.3,average=12,same-quartet=0.5,cutoff=7".parse().unwrap();
        assert_eq!(o.gain, Some(1.1));
        assert_eq!(o.blend, Some(0.3));
        assert_eq!(o.average, Some(12));
        assert_eq!(o.same_quartet_cost, Some(0.5));
        assert_eq!(o.to_string(), "average=12,blend=0.3,gain=1.1,cutoff=7,same-quartet=0.5");
        assert_eq!(o.to_string().parse::<Overrides>().unwrap(), o);
        assert!("".parse::<Overrides>().unwrap().is_empty());
    }

    #[test]
    fn refuses_bad_settings_by_name() {
        for (text, needle) in [
            ("gian=1", "unknown setting \"gian\""),
            ("gain", "expected key=value"),
            ("blend=1.5", "blend=1.5 must be in [0, 1]"),
            ("closure=-0.1", "closure=-0.1 must be in [0, 1]"),
            ("gain=nan", "must be finite"),
            ("average=0", "average=0 must be in"),
            ("cutoff=0", "must be > 0 Hz"),
            ("gain=1,gain=2", "gain is given twice"),
            ("same-quartet=1", "must be below 1"),
            ("detail=x", "not a number"),
        ] {
            let err = text.parse::<Overrides>().unwrap_err();
            assert!(err.contains(needle), "{text}: {err}");
        }
    }

    #[test]
    fn applies_to_the_hybrid_and_refuses_hybrid_keys_elsewhere() {
        let o: Overrides = "blend=0.5,gain=1.2,detail=0.1,closure=0.3,average=8,cutoff=6".parse().unwrap();
        let h = o.apply(SynthOptions::mode(SynthMode::Hybrid)).unwrap();
        let g = h.guide.unwrap();
        assert_eq!((g.blend, g.gain, g.detail, g.closure, g.average), (0.5, 1.2, 0.1, 0.3, 8));
        assert_eq!((h.average, h.cutoff_hz), (8, Some(6.0)));
        let err = o.apply(SynthOptions::mode(SynthMode::Averaged)).unwrap_err().to_string();
        assert!(err.contains("hybrid"), "{err}");
        let a =
            "average=3".parse::<Overrides>().unwrap().apply(SynthOptions::mode(SynthMode::Averaged)).unwrap();
        assert_eq!(a.average, 3);
    }
}
