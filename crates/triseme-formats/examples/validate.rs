//! Reads each file named on the command line with the reader its extension selects and prints
//! a one-line summary or the located error, e.g.
//! `cargo run -p triseme-formats --example validate -- fixtures/grid-s1/utterances/*.TextGrid`.

use std::path::Path;
use std::process::ExitCode;

use triseme_formats::{
    FormatError, read_htk_lab, read_json_alignment, read_npy, read_obj, read_textgrid, read_timit_phn,
};

fn summary(path: &Path) -> Result<String, FormatError> {
    let ext = path.extension().and_then(|e| e.to_str()).unwrap_or("").to_ascii_lowercase();
    Ok(match ext.as_str() {
        "textgrid" => {
            let grid = read_textgrid(path)?;
            let tiers: Vec<&str> = grid.tiers.iter().map(|t| t.name()).collect();
            let phones = grid.tier("phones").map(|_| grid.phones().map(|a| a.len())).transpose()?;
            format!("TextGrid [{}, {}] tiers {tiers:?}, {} phones", grid.xmin, grid.xmax, phones.unwrap_or(0))
        }
        "lab" => format!("HTK labels, {} segments", read_htk_lab(path)?.len()),
        "phn" => format!("TIMIT phones, {} segments", read_timit_phn(path)?.len()),
        "json" => format!("JSON alignment, {} phones", read_json_alignment(path)?.phones.len()),
        "npy" => {
            let a = read_npy(path)?;
            format!("NPY {:?} {:?}", a.dtype(), a.shape)
        }
        "obj" => {
            let m = read_obj(path)?;
            format!("OBJ {} vertices, {} triangles", m.vertices.len(), m.triangles.len())
        }
        other => format!("skipped (unknown extension {other:?})"),
    })
}

fn main() -> ExitCode {
    let mut failed = false;
    for arg in std::env::args_os().skip(1) {
        let path = Path::new(&arg);
        match summary(path) {
            Ok(s) => println!("{}: {s}", path.display()),
            Err(e) => {
                failed = true;
                eprintln!("{e}");
            }
        }
    }
    if failed { ExitCode::FAILURE } else { ExitCode::SUCCESS }
}
