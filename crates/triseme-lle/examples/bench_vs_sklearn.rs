//! Side-by-side benchmark: triseme-lle against scikit-learn on the star data set.
//!
//! ```text
//! cargo run --release -p triseme-lle --example bench_vs_sklearn -- [--sizes 2k,17k,50k,200k,1m]
//!     [--runs 3] [--sklearn auto|never|force] [--out DIR] [--seed 42] [--noise 0.01]
//!     [--input POINTS.npy] [--dim 8] [--branches 5]
//! ```
//!
//! With `--input`, the points come from that N × D NPY file (f64 or f32, C order) instead of
//! the star generator, and `--sizes` is ignored.
//!
//! For each size it generates the deterministic star set (`triseme-synthetic`), writes it to
//! `DIR/star-N.npy`, fits our LLE (median of `--runs` runs up to 50k points, one run above),
//! and, when `python3 -c "import sklearn"` works, runs `scripts/sklearn_lle.py` on the same
//! file (sizes above 50k only with `--sklearn force`: scikit-learn takes over 10 minutes at
//! 200k). It prints our time, scikit-learn's time, the ratio, the cosines of the principal
//! angles between the two centred embeddings, and our peak memory (`VmHWM`). Each size runs in
//! a fresh child process so that the peak memory is that size's own.
//!
//! It also times both sides as whole processes on the same NPY file (wall time from spawn to
//! exit, as seen by this parent): ours is this example's child reading the file, fitting once
//! (cold: thread pool start-up and first-touch page faults included) and writing the embedding;
//! scikit-learn's is `scripts/sklearn_lle.py` (interpreter start, imports, reading, one
//! `fit_transform`, writing). `--dim` and `--branches` change the star's ambient dimension and
//! branch count (`StarConfig::dim`, `StarConfig::branches`).

use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Instant;

use triseme_core::{Embedded, Embedding, Matrix};
use triseme_lle::{LleParams, compare};
use triseme_synthetic::star::{self, StarConfig};

fn parse_size(s: &str) -> usize {
    let s = s.trim().to_ascii_lowercase();
    let (num, mul) = if let Some(v) = s.strip_suffix('m') {
        (v, 1_000_000)
    } else if let Some(v) = s.strip_suffix('k') {
        (v, 1_000)
    } else {
        (s.as_str(), 1)
    };
    (num.parse::<f64>().expect("size") * mul as f64) as usize
}

fn arg(args: &[String], name: &str) -> Option<String> {
    args.iter().position(|a| a == name).and_then(|i| args.get(i + 1).cloned())
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let seed: u64 = arg(&args, "--seed").map_or(42, |s| s.parse().expect("seed"));
    let noise: f64 = arg(&args, "--noise").map_or(0.01, |s| s.parse().expect("noise"));
    let out = PathBuf::from(arg(&args, "--out").unwrap_or_else(|| "target/bench-lle".into()));
    std::fs::create_dir_all(&out).expect("create output directory");
    let input = arg(&args, "--input");
    let shape: (Option<usize>, Option<usize>) = (
        arg(&args, "--dim").map(|s| s.parse().expect("dim")),
        arg(&args, "--branches").map(|s| s.parse().expect("branches")),
    );
    if let Some(n) = arg(&args, "--only") {
        let runs: usize = arg(&args, "--runs").map_or(3, |s| s.parse().expect("runs"));
        let copy = !args.iter().any(|a| a == "--process");
        run_one(parse_size(&n), runs, &StarArgs { seed, noise, shape }, &out, input.as_deref(), copy);
        return;
    }
    let sizes: Vec<usize> = match &input {
        Some(path) => vec![read_npy(Path::new(path)).rows()],
        None => {
            arg(&args, "--sizes").unwrap_or_else(|| "2k,17k,50k".into()).split(',').map(parse_size).collect()
        }
    };
    let runs = arg(&args, "--runs").unwrap_or_else(|| "3".into());
    let mode = arg(&args, "--sklearn").unwrap_or_else(|| "auto".into());
    let have_sklearn = mode != "never"
        && Command::new("python3").args(["-c", "import sklearn"]).status().is_ok_and(|s| s.success());
    if !have_sklearn && mode != "never" {
        println!("scikit-learn not importable: timing triseme only");
    }
    let exe = std::env::current_exe().expect("current exe");
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scripts/sklearn_lle.py");
    println!(
        "{:>8} {:>10} {:>10} {:>8} {:>10}  {:<14} {:>11} {:>11} {:>10}  cosines (ours vs sklearn)",
        "N", "ours s", "sklearn s", "ratio", "peak MiB", "solver", "ours proc", "sklearn proc", "proc ratio"
    );
    let shape_args: Vec<String> = [("--dim", shape.0), ("--branches", shape.1)]
        .iter()
        .filter_map(|(k, v)| v.map(|v| [k.to_string(), v.to_string()]))
        .flatten()
        .collect();
    for n in sizes {
        let child = Command::new(&exe)
            .args(["--only", &n.to_string(), "--runs", &runs, "--seed", &seed.to_string()])
            .args(["--noise", &noise.to_string(), "--out", out.to_str().expect("utf-8 path")])
            .args(input.iter().flat_map(|p| ["--input".to_string(), p.clone()]))
            .args(&shape_args)
            .output()
            .expect("run child");
        let text = String::from_utf8_lossy(&child.stdout).to_string();
        let rec = text.lines().find(|l| l.starts_with("RESULT ")).unwrap_or_else(|| {
            panic!("child failed for N={n}: {}{}", text, String::from_utf8_lossy(&child.stderr))
        });
        // The child's diagnostics (run times, FitReport) go to our stderr for the record.
        eprint!("{}", String::from_utf8_lossy(&child.stderr));
        let f: Vec<&str> = rec.split_whitespace().collect();
        let (ours, peak_kib, solver) = (f[1].parse::<f64>().unwrap(), f[2].parse::<f64>().unwrap(), f[3]);
        let input = out.join(format!("star-{n}.npy"));
        let ours_path = out.join(format!("ours-{n}.npy"));
        // Our whole process on the same file: read, one cold fit, write.
        let proc_dir = out.join("process");
        std::fs::create_dir_all(&proc_dir).expect("create process directory");
        let t = Instant::now();
        let o = Command::new(&exe)
            .args([
                "--only",
                &n.to_string(),
                "--runs",
                "1",
                "--process",
                "--out",
                proc_dir.to_str().expect("utf-8 path"),
            ])
            .arg("--input")
            .arg(&input)
            .output()
            .expect("run child on the file");
        let ours_proc = t.elapsed().as_secs_f64();
        assert!(
            o.status.success(),
            "child on {} failed: {}",
            input.display(),
            String::from_utf8_lossy(&o.stderr)
        );
        let (mut sk_s, mut ratio, mut cos) = ("-".to_string(), "-".to_string(), String::new());
        let (mut sk_proc, mut proc_ratio) = ("-".to_string(), "-".to_string());
        if have_sklearn && (n <= 50_000 || mode == "force") {
            let sk_out = out.join(format!("sklearn-{n}.npy"));
            let t = Instant::now();
            let o = Command::new("python3")
                .arg(&script)
                .arg(&input)
                .arg(&sk_out)
                .output()
                .expect("run scikit-learn");
            let sk_wall = t.elapsed().as_secs_f64();
            let line = String::from_utf8_lossy(&o.stdout).to_string();
            if let Some(secs) = json_number(&line, "seconds") {
                sk_s = format!("{secs:.3}");
                ratio = format!("{:.1}x", secs / ours);
                sk_proc = format!("{sk_wall:.3}");
                proc_ratio = format!("{:.1}x", sk_wall / ours_proc);
                let a = read_npy(&ours_path);
                let b = read_npy(&sk_out);
                let c = compare::principal_cosines(&a, &b).expect("principal angles");
                cos = c.iter().map(|v| format!("{v:.5}")).collect::<Vec<_>>().join(" ");
            } else {
                sk_s = "failed".into();
                eprintln!("{}", String::from_utf8_lossy(&o.stderr));
            }
        }
        println!(
            "{n:>8} {ours:>10.3} {sk_s:>10} {ratio:>8} {:>10.0}  {solver:<14} {ours_proc:>11.3} {sk_proc:>11} {proc_ratio:>10}  {cos}",
            peak_kib / 1024.0
        );
    }
}

/// What the star generator is given besides the size.
struct StarArgs {
    seed: u64,
    noise: f64,
    /// `StarConfig::dim` and `StarConfig::branches` when given.
    shape: (Option<usize>, Option<usize>),
}

fn run_one(n: usize, runs: usize, star_args: &StarArgs, out: &Path, input: Option<&str>, copy: bool) {
    let StarArgs { seed, noise, shape } = *star_args;
    let points = match input {
        Some(path) => read_npy(Path::new(path)),
        None => {
            let mut cfg = StarConfig::new(n, seed);
            cfg.noise = noise;
            if let Some(dim) = shape.0 {
                cfg.dim = dim;
            }
            if let Some(branches) = shape.1 {
                cfg.branches = branches;
            }
            star::points(&cfg).expect("star config")
        }
    };
    if copy {
        write_npy(&out.join(format!("star-{n}.npy")), &points);
    }
    let lle = LleParams::default().validate().expect("default parameters");
    let runs = if n <= 50_000 { runs.max(1) } else { 1 };
    let mut times = Vec::new();
    let mut last = None;
    for _ in 0..runs {
        let t = Instant::now();
        let fit = lle.fit(&points).unwrap_or_else(|e| panic!("LLE failed at N={n}: {e}"));
        times.push(t.elapsed().as_secs_f64());
        last = Some(fit);
    }
    times.sort_by(f64::total_cmp);
    let fit = last.expect("one run");
    write_npy(&out.join(format!("ours-{n}.npy")), fit.coordinates());
    let r = fit.report();
    let solver = match &r.solver {
        triseme_lle::SolverUsed::Direct { .. } => "direct",
        triseme_lle::SolverUsed::Subset { .. } => "subset",
        _ => "other",
    };
    eprintln!("N={n} times {times:?} report {r:?}");
    println!("RESULT {} {} {solver}", times[times.len() / 2], peak_kib());
}

fn peak_kib() -> f64 {
    std::fs::read_to_string("/proc/self/status")
        .ok()
        .and_then(|s| {
            s.lines()
                .find(|l| l.starts_with("VmHWM:"))
                .and_then(|l| l.split_whitespace().nth(1)?.parse().ok())
        })
        .unwrap_or(f64::NAN)
}

fn json_number(line: &str, key: &str) -> Option<f64> {
    let pat = format!("\"{key}\": ");
    let start = line.find(&pat)? + pat.len();
    let rest = &line[start..];
    let end = rest.find([',', '}']).unwrap_or(rest.len());
    rest[..end].trim().parse().ok()
}

/// Minimal NPY v1.0 writer for a C-order `<f8` matrix.
fn write_npy(path: &Path, m: &Matrix) {
    let mut header =
        format!("{{'descr': '<f8', 'fortran_order': False, 'shape': ({}, {}), }}", m.rows(), m.cols());
    while (10 + header.len() + 1) % 64 != 0 {
        header.push(' ');
    }
    header.push('\n');
    let mut bytes = Vec::with_capacity(10 + header.len() + m.as_slice().len() * 8);
    bytes.extend_from_slice(b"\x93NUMPY\x01\x00");
    bytes.extend_from_slice(&(header.len() as u16).to_le_bytes());
    bytes.extend_from_slice(header.as_bytes());
    for v in m.as_slice() {
        bytes.extend_from_slice(&v.to_le_bytes());
    }
    std::fs::write(path, bytes).expect("write npy");
}

/// Minimal NPY reader for C-order `<f8` / `<f4` 2-D arrays.
fn read_npy(path: &Path) -> Matrix {
    let bytes = std::fs::read(path).expect("read npy");
    assert_eq!(&bytes[..6], b"\x93NUMPY", "not an NPY file");
    let (hlen, start) = if bytes[6] == 1 {
        (u16::from_le_bytes([bytes[8], bytes[9]]) as usize, 10)
    } else {
        (u32::from_le_bytes([bytes[8], bytes[9], bytes[10], bytes[11]]) as usize, 12)
    };
    let header = std::str::from_utf8(&bytes[start..start + hlen]).expect("header");
    assert!(header.contains("'fortran_order': False"), "C order only");
    let shape = &header[header.find("'shape': (").expect("shape") + 10..];
    let dims: Vec<usize> =
        shape[..shape.find(')').unwrap()].split(',').filter_map(|s| s.trim().parse().ok()).collect();
    let data = &bytes[start + hlen..];
    let values: Vec<f64> = if header.contains("'<f8'") {
        data.chunks_exact(8).map(|c| f64::from_le_bytes(c.try_into().unwrap())).collect()
    } else if header.contains("'<f4'") {
        data.chunks_exact(4).map(|c| f32::from_le_bytes(c.try_into().unwrap()) as f64).collect()
    } else {
        panic!("unsupported dtype in {header}")
    };
    Matrix::new(dims[0], dims[1], values).expect("npy shape")
}
