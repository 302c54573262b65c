//! `fixtures/MANIFEST.sha256`: one `sha256sum`-compatible line `<hex>  <path>` per file under
//! `fixtures/` (paths relative to it, sorted bytewise), except the manifest itself.
//! `cd fixtures && sha256sum -c MANIFEST.sha256` verifies it without xtask.

use std::collections::BTreeMap;
use std::fmt;
use std::path::Path;

use anyhow::{Context, Result, bail};
use sha2::{Digest, Sha256};

use crate::fsutil::{list_files, write_output};

/// The manifest's file name, directly under `fixtures/`.
pub const MANIFEST_NAME: &str = "MANIFEST.sha256";

/// Lower-case hex SHA-256 of `bytes`.
pub fn sha256_hex(bytes: &[u8]) -> String {
    Sha256::digest(bytes).iter().map(|b| format!("{b:02x}")).collect()
}

/// Lower-case hex SHA-256 of a file's content.
pub fn hash_file(path: &Path) -> Result<String> {
    let bytes = std::fs::read(path).with_context(|| format!("cannot read {}", path.display()))?;
    Ok(sha256_hex(&bytes))
}

/// The manifest text for the files now under `fixtures`.
pub fn generate(fixtures: &Path) -> Result<String> {
    let mut out = String::new();
    for rel in list_files(fixtures)? {
        if rel == MANIFEST_NAME {
            continue;
        }
        out.push_str(&format!("{}  {rel}\n", hash_file(&fixtures.join(&rel))?));
    }
    Ok(out)
}

/// Regenerates and atomically writes `fixtures/MANIFEST.sha256`; returns the number of files.
pub fn write(fixtures: &Path) -> Result<usize> {
    let text = generate(fixtures)?;
    write_output(&fixtures.join(MANIFEST_NAME), text.as_bytes())?;
    Ok(text.lines().count())
}

/// One manifest line.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Entry {
    /// Lower-case hex SHA-256.
    pub hash: String,
    /// Path relative to `fixtures/`.
    pub path: String,
    /// 1-based line in the manifest.
    pub line: usize,
}

/// Parses manifest text; malformed lines are errors naming the line.
pub fn parse(text: &str, origin: &str) -> Result<Vec<Entry>> {
    let mut entries = Vec::new();
    for (i, line) in text.lines().enumerate() {
        let line_no = i + 1;
        let Some((hash, path)) = line.split_once("  ") else {
            bail!("{origin}, line {line_no}: expected \"<sha256 hex>  <path>\", found {line:?}");
        };
        if hash.len() != 64 || !hash.bytes().all(|b| b.is_ascii_digit() || (b'a'..=b'f').contains(&b)) {
            bail!("{origin}, line {line_no}: {hash:?} is not a lower-case hex SHA-256");
        }
        if path.is_empty() {
            bail!("{origin}, line {line_no}: empty path");
        }
        entries.push(Entry { hash: hash.to_owned(), path: path.to_owned(), line: line_no });
    }
    Ok(entries)
}

/// A disagreement between the manifest and the files.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Problem {
    /// There is no manifest.
    NoManifest,
    /// A listed file does not exist.
    Missing {
        /// Path relative to `fixtures/`.
        path: String,
    },
    /// A listed file's content has another hash.
    Mismatch {
        /// Path relative to `fixtures/`.
        path: String,
        /// Hash in the manifest.
        expected: String,
        /// Hash of the file now.
        actual: String,
    },
    /// A file is not listed.
    Unlisted {
        /// Path relative to `fixtures/`.
        path: String,
    },
    /// A path is listed twice.
    Duplicate {
        /// Path relative to `fixtures/`.
        path: String,
        /// 1-based line of the second listing.
        line: usize,
    },
    /// The lines are not in the sorted order `build-dataset` writes.
    Unsorted {
        /// 1-based line that comes before its predecessor.
        line: usize,
    },
}

impl fmt::Display for Problem {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Problem::NoManifest => write!(f, "fixtures/{MANIFEST_NAME} does not exist"),
            Problem::Missing { path } => write!(f, "{path}: listed in the manifest but missing"),
            Problem::Mismatch { path, expected, actual } => {
                write!(f, "{path}: sha256 is {actual}, the manifest says {expected}")
            }
            Problem::Unlisted { path } => write!(f, "{path}: not listed in the manifest"),
            Problem::Duplicate { path, line } => {
                write!(f, "{MANIFEST_NAME}, line {line}: {path} is listed twice")
            }
            Problem::Unsorted { line } => write!(f, "{MANIFEST_NAME}, line {line}: paths are not sorted"),
        }
    }
}

/// Checks the files under `fixtures` against its manifest: every listed file exists with its
/// hash, no file is unlisted, no path is listed twice, the lines are sorted. An empty result
/// means the manifest is exactly what [`generate`] would write.
pub fn verify(fixtures: &Path) -> Result<Vec<Problem>> {
    let manifest_path = fixtures.join(MANIFEST_NAME);
    if !manifest_path.exists() {
        return Ok(vec![Problem::NoManifest]);
    }
    let text = std::fs::read_to_string(&manifest_path)
        .with_context(|| format!("cannot read {}", manifest_path.display()))?;
    let entries = parse(&text, &manifest_path.display().to_string())?;
    let mut problems = Vec::new();
    let mut listed: BTreeMap<&str, usize> = BTreeMap::new();
    for (k, e) in entries.iter().enumerate() {
        if listed.insert(&e.path, e.line).is_some() {
            problems.push(Problem::Duplicate { path: e.path.clone(), line: e.line });
            continue;
        }
        if k > 0 && entries[k - 1].path > e.path {
            problems.push(Problem::Unsorted { line: e.line });
        }
        let file = fixtures.join(&e.path);
        if e.path == MANIFEST_NAME || !file.is_file() {
            problems.push(Problem::Missing { path: e.path.clone() });
            continue;
        }
        let actual = hash_file(&file)?;
        if actual != e.hash {
            problems.push(Problem::Mismatch { path: e.path.clone(), expected: e.hash.clone(), actual });
        }
    }
    for rel in list_files(fixtures)? {
        if rel != MANIFEST_NAME && !listed.contains_key(rel.as_str()) {
            problems.push(Problem::Unlisted { path: rel });
        }
    }
    Ok(problems)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sha256_of_known_inputs() {
        assert_eq!(sha256_hex(b""), "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
        assert_eq!(sha256_hex(b"abc"), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
    }

    #[test]
    fn malformed_lines_name_the_line() {
        let good = format!("{}  a.txt\n", "0".repeat(64));
        assert_eq!(parse(&good, "m").unwrap()[0].path, "a.txt");
        let err = parse(&format!("{good}{} b.txt\n", "0".repeat(64)), "m").unwrap_err().to_string();
        assert!(err.starts_with("m, line 2: expected"), "{err}");
        let err = parse("XYZ  a.txt\n", "m").unwrap_err().to_string();
        assert_eq!(err, "m, line 1: \"XYZ\" is not a lower-case hex SHA-256");
    }
}
