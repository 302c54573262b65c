//! Regenerates the scikit-learn reference embeddings in `fixtures/reference/`.
//!
//! `cargo run --release -p triseme-lle --example make_lle_reference [-- NAME...]`
//!
//! For every agreement case (see `tests/it/cases.rs`) it writes the exact input points as f64
//! NPY to `target/lle-reference/<name>-input.npy`, runs `scripts/sklearn_lle.py` on them and
//! stores the float32 embedding and the script's JSON record (versions, timing, SHA-256 of the
//! input) as `fixtures/reference/<name>.npy` / `.json`.
#[path = "../tests/it/cases.rs"]
mod cases;
#[path = "../tests/it/npy.rs"]
mod npy;

use std::process::Command;

fn main() {
    let only: Vec<String> = std::env::args().skip(1).collect();
    let root = cases::workspace_root();
    let tmp = root.join("target/lle-reference");
    std::fs::create_dir_all(&tmp).expect("create target/lle-reference");
    std::fs::create_dir_all(cases::reference_dir()).expect("create the reference directory");
    for case in cases::CASES {
        if !only.is_empty() && !only.iter().any(|o| o == case.name) {
            continue;
        }
        let (_, bytes) = case.points();
        let input = tmp.join(format!("{}-input.npy", case.name));
        std::fs::write(&input, &bytes).expect("write input");
        println!("{}: {} input bytes, sha256 {}", case.name, bytes.len(), npy::sha256_hex(&bytes));
        let rel = |p: &std::path::Path| {
            p.strip_prefix(&root).map(|r| r.to_path_buf()).unwrap_or_else(|_| p.to_path_buf())
        };
        let status = Command::new("python3")
            .current_dir(&root)
            .arg("scripts/sklearn_lle.py")
            .arg(rel(&input))
            .arg(rel(&case.reference_path()))
            .arg("--float32")
            .arg("--meta")
            .arg(rel(&case.meta_path()))
            .status()
            .expect("run python3");
        assert!(status.success(), "scikit-learn failed for {}", case.name);
    }
}
