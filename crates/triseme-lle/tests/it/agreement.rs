//! Acceptance: our 6-D embedding spans the same centred subspace as scikit-learn's
//! `LocallyLinearEmbedding(method='standard', eigen_solver='arpack', n_neighbors=6,
//! n_components=6, reg=1e-3)` on every case of `cases::CASES` (references made by
//! `examples/make_lle_reference.rs` with `scripts/sklearn_lle.py`).

use triseme_core::{Embedded, Embedding};
use triseme_lle::{LleParams, SolverUsed, compare};

use crate::cases::CASES;
use crate::npy;

fn json_field<'a>(json: &'a str, key: &str) -> Option<&'a str> {
    let pat = format!("\"{key}\": ");
    let start = json.find(&pat)? + pat.len();
    let rest = &json[start..];
    let end = rest.find([',', '}']).unwrap_or(rest.len());
    Some(rest[..end].trim().trim_matches('"'))
}

#[test]
fn principal_angles_against_scikit_learn_reference() {
    for case in CASES {
        let (points, bytes) = case.points();
        let meta = std::fs::read_to_string(case.meta_path()).expect("reference metadata");
        let want_sha = json_field(&meta, "input_sha256").expect("input_sha256 in metadata");
        let sha = npy::sha256_hex(&bytes);
        // The generator is bit-deterministic on a given platform; the reference was made on
        // x86_64 Linux (libm's ln/cos may differ in the last bit elsewhere).
        if cfg!(all(target_arch = "x86_64", target_os = "linux")) {
            assert_eq!(
                sha, want_sha,
                "{}: the regenerated input differs from the reference's input",
                case.name
            );
        } else if sha != want_sha {
            println!(
                "{}: input differs in its bits on this platform (sha256 {sha}); comparing anyway",
                case.name
            );
        }
        let reference =
            npy::parse(&std::fs::read(case.reference_path()).expect("reference NPY")).expect("parse");
        assert_eq!(reference.rows(), points.rows());
        let lle = LleParams::default().validate().expect("defaults are valid");
        let fit = lle.fit(&points).expect("LLE fit");
        assert!(
            matches!(fit.report().solver, SolverUsed::Direct { .. }),
            "{}: expected the exact solver",
            case.name
        );
        let cos = compare::principal_cosines(fit.coordinates(), &reference).expect("principal angles");
        println!("{}: cosines {cos:?}, report {:?}", case.name, fit.report());
        assert_eq!(cos.len(), 6);
        for (i, c) in cos.iter().enumerate() {
            assert!(*c >= 0.99, "{}: principal angle cosine {i} is {c} < 0.99 (all: {cos:?})", case.name);
        }
        // scikit-learn's reconstruction_error_ is the sum of the six eigenvalues.
        let theirs: f64 = json_field(&meta, "reconstruction_error").expect("error").parse().expect("number");
        let ours: f64 = fit.report().eigenvalues.iter().sum();
        assert!(
            ((ours - theirs) / theirs).abs() < 1e-3,
            "{}: eigenvalue sum {ours:e} vs sklearn {theirs:e}",
            case.name
        );
    }
}
