//! Hand-rolled argument parsing: `--flag`, `--name VALUE` and `--name=VALUE`.

use anyhow::{Result, bail};

/// The arguments of one subcommand, consumed option by option; [`Args::finish`] rejects the
/// rest.
#[derive(Debug, Clone, Default)]
pub struct Args {
    rest: Vec<String>,
}

impl Args {
    /// Wraps the arguments after the subcommand name.
    pub fn new<I: IntoIterator<Item = String>>(args: I) -> Args {
        Args { rest: args.into_iter().collect() }
    }

    /// True (and consumed) when `--name` is present.
    pub fn flag(&mut self, name: &str) -> bool {
        let before = self.rest.len();
        self.rest.retain(|a| a != name);
        self.rest.len() != before
    }

    /// The value of `--name VALUE` or `--name=VALUE` (consumed); an error when the value is
    /// missing or the option is given twice.
    pub fn value(&mut self, name: &str) -> Result<Option<String>> {
        let mut found = None;
        let mut i = 0;
        while i < self.rest.len() {
            let a = &self.rest[i];
            let value = if a == name {
                if i + 1 >= self.rest.len() {
                    bail!("option {name} needs a value");
                }
                let v = self.rest.remove(i + 1);
                self.rest.remove(i);
                v
            } else if let Some(v) = a.strip_prefix(name).and_then(|r| r.strip_prefix('=')) {
                let v = v.to_owned();
                self.rest.remove(i);
                v
            } else {
                i += 1;
                continue;
            };
            if found.replace(value).is_some() {
                bail!("option {name} is given more than once");
            }
        }
        Ok(found)
    }

    /// Fails on anything not consumed yet.
    pub fn finish(self) -> Result<()> {
        match self.rest.first() {
            None => Ok(()),
            Some(a) => bail!("unexpected argument {a:?} (see `cargo xtask help`)"),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn args(s: &[&str]) -> Args {
        Args::new(s.iter().map(|s| s.to_string()))
    }

    #[test]
    fn flags_values_and_leftovers() {
        let mut a = args(&["--check", "--table", "t.tsv", "--golden=g.txt"]);
        assert!(a.flag("--check"));
        assert!(!a.flag("--check"));
        assert_eq!(a.value("--table").unwrap().as_deref(), Some("t.tsv"));
        assert_eq!(a.value("--golden").unwrap().as_deref(), Some("g.txt"));
        assert_eq!(a.value("--only").unwrap(), None);
        a.finish().unwrap();

        assert!(args(&["--table"]).value("--table").is_err());
        assert!(args(&["--only", "a", "--only=b"]).value("--only").is_err());
        let err = args(&["--chek"]).finish().unwrap_err().to_string();
        assert_eq!(err, "unexpected argument \"--chek\" (see `cargo xtask help`)");
    }
}
