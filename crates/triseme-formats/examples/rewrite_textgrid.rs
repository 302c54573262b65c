//! Rewrites a TextGrid in the long or short layout (`--short`), e.g. to normalise a file:
//! `cargo run -p triseme-formats --example rewrite_textgrid -- in.TextGrid out.TextGrid [--short]`.

use std::path::Path;
use std::process::ExitCode;

use triseme_formats::{TextGridFormat, read_textgrid, write_textgrid};

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let short = args.iter().any(|a| a == "--short");
    let files: Vec<&String> = args.iter().filter(|a| !a.starts_with("--")).collect();
    let [input, output] = files.as_slice() else {
        eprintln!("usage: rewrite_textgrid IN OUT [--short]");
        return ExitCode::FAILURE;
    };
    let format = if short { TextGridFormat::Short } else { TextGridFormat::Long };
    match read_textgrid(Path::new(input)).and_then(|g| write_textgrid(Path::new(output), &g, format)) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("{e}");
            ExitCode::FAILURE
        }
    }
}
