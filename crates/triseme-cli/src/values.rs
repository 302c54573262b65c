//! Value parsers and shown defaults of the command line: the substitution rules (listed in
//! `--help`, any case), `--holdout N|P%`, and positive numbers that may be typed negative
//! (`--fps -1` is refused for what it is, not mistaken for a flag).

use clap::builder::{PossibleValue, TypedValueParser};
use triseme::RuleKind;
use triseme::holdout::Holdout;

/// `eval --rules`'s default, as the comma-separated list the option takes.
pub(crate) const ALL_RULES: &str = "quartet,pca,classes,exact";

/// A substitution rule by name, any case (`PCA`); `--help` lists the names, and an unknown
/// name is refused with the facade's message, which lists them too.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Rule;

fn rule_by_name(s: &str) -> Result<RuleKind, String> {
    s.to_ascii_lowercase().parse::<RuleKind>()
}

impl TypedValueParser for Rule {
    type Value = RuleKind;

    fn parse_ref(
        &self,
        cmd: &clap::Command,
        arg: Option<&clap::Arg>,
        value: &std::ffi::OsStr,
    ) -> Result<RuleKind, clap::Error> {
        TypedValueParser::parse_ref(&rule_by_name, cmd, arg, value)
    }

    fn possible_values(&self) -> Option<Box<dyn Iterator<Item = PossibleValue> + '_>> {
        Some(Box::new(RuleKind::ALL.iter().map(|r| PossibleValue::new(r.name()))))
    }
}

/// `--holdout`: a count (`4`) or a percentage (`10%`).
pub(crate) fn holdout(s: &str) -> Result<Holdout, String> {
    s.parse::<Holdout>().map_err(|e| e.to_string())
}

/// A finite number at or above 0 (a look-ahead in seconds).
pub(crate) fn non_negative(s: &str) -> Result<f64, String> {
    match s.trim().parse::<f64>() {
        Ok(v) if v.is_finite() && v >= 0.0 => Ok(v),
        _ => Err(format!("{s:?}: expected a finite number >= 0")),
    }
}

/// A finite number above 0 (frames per second).
pub(crate) fn positive(s: &str) -> Result<f64, String> {
    match s.trim().parse::<f64>() {
        Ok(v) if v.is_finite() && v > 0.0 => Ok(v),
        Ok(_) => Err(format!("{s} is not a finite number above 0")),
        Err(_) => Err(format!("{s:?} is not a number")),
    }
}

/// The build report's note on the star branches beyond the four axes.
pub(crate) fn dropped_branches(populations: &[usize]) -> String {
    match populations.len() {
        0 => "no further branch found".to_owned(),
        n => format!(
            "{n} smaller branch(es) found and not used as axes (populations {populations:?}; the four \
             most populated are the axes, as the paper kept four of its five)"
        ),
    }
}

/// A correlation to three decimals, or `n/a` when it is undefined (NaN: a constant series,
/// such as the mean face's lip opening).
pub(crate) fn correlation(r: f64) -> String {
    if r.is_finite() { format!("{r:.3}") } else { "n/a".to_owned() }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_shown_default_is_every_rule() {
        let names: Vec<&str> = RuleKind::ALL.iter().map(|r| r.name()).collect();
        assert_eq!(ALL_RULES, names.join(","));
    }

    #[test]
    fn an_undefined_correlation_is_not_a_number_shown() {
        assert_eq!(correlation(0.8004), "0.800");
        assert_eq!(correlation(f64::NAN), "n/a");
    }

    #[test]
    fn rules_in_any_case() {
        assert_eq!(rule_by_name("PCA"), Ok(RuleKind::Pca));
        assert_eq!(rule_by_name("Quartet"), Ok(RuleKind::Quartet));
        assert!(rule_by_name("fast").unwrap_err().contains("quartet, pca, classes or exact"));
        let names: Vec<String> = Rule.possible_values().unwrap().map(|v| v.get_name().to_owned()).collect();
        assert_eq!(names, ["quartet", "pca", "classes", "exact"]);
    }

    #[test]
    fn positive_numbers() {
        assert_eq!(positive("25"), Ok(25.0));
        assert_eq!(positive("-1"), Err("-1 is not a finite number above 0".into()));
        assert_eq!(positive("inf"), Err("inf is not a finite number above 0".into()));
        assert_eq!(positive("x"), Err("\"x\" is not a number".into()));
    }
}
