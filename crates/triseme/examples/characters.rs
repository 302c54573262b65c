//! Validation of the character output (docs/characters.md): builds a model without the held-out
//! utterances, resynthesises those from their alignments, and compares mouth cues and ARKit
//! weights with the recording.
//!
//! `cargo run --release -p triseme --example characters -- CORPUS HELD_OUT` where HELD_OUT is
//! `rows:N` (the last N rows of CORPUS/manifest.tsv; the README's GRID protocol is `rows:100`)
//! or `names:N` (the last N utterances by name, what `triseme demo` holds out: `names:2`).
//! Without arguments: `fixtures/grid-s1 names:2`.

use std::path::PathBuf;

use triseme::rig::HeldOut;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let corpus_dir = args.next().map_or_else(|| PathBuf::from("fixtures/grid-s1"), PathBuf::from);
    let held = args.next().unwrap_or_else(|| "names:2".into());
    let held = match held.split_once(':') {
        Some(("rows", n)) => HeldOut::ManifestTail(n.parse()?),
        Some(("names", n)) => HeldOut::NameTail(n.parse()?),
        _ => return Err(format!("held-out {held:?}: expected rows:N or names:N").into()),
    };
    let report = triseme::rig::validate_corpus(&corpus_dir, held)?;
    println!("{}", serde_json::to_string_pretty(&report)?);
    Ok(())
}
