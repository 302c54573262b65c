//! Reads alignment files the way `triseme synth --alignment` does and prints how each was read
//! (format, tier, label set, noise, leading silence) or the error.
//!
//! `cargo run --release -p triseme-formats --example read_alignment -- FILE... [--tier NAME]
//! [--speaker NAME] [--labels auto|arpabet|ipa|sampa] [--utterance NAME]`

use std::path::PathBuf;

use triseme_formats::{LabelChoice, ReadOptions, TierChoice, read_alignment_file};

fn main() -> std::process::ExitCode {
    let mut options = ReadOptions::default();
    let mut files = Vec::new();
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        let mut value = || args.next().unwrap_or_default();
        match a.as_str() {
            "--tier" => options.tier = TierChoice::Exact(value()),
            "--speaker" => options.tier = TierChoice::Speaker(value()),
            "--utterance" => options.utterance = Some(value()),
            "--labels" => match value().parse::<LabelChoice>() {
                Ok(l) => options.labels = l,
                Err(e) => {
                    eprintln!("{e}");
                    return std::process::ExitCode::FAILURE;
                }
            },
            _ => files.push(PathBuf::from(a)),
        }
    }
    let mut failed = 0;
    for f in &files {
        match read_alignment_file(f, &options) {
            Ok(r) => println!(
                "ok   {}: {} phones, {:.3} s; {}",
                f.display(),
                r.phones.len(),
                r.phones.end(),
                r.note()
            ),
            Err(e) => {
                failed += 1;
                println!("FAIL {e}");
            }
        }
    }
    println!("{} of {} read", files.len() - failed, files.len());
    std::process::ExitCode::SUCCESS
}
