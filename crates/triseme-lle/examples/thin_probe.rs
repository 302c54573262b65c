//! Probe: the decay curve of an `N × D` float64 NPY, one threshold at a time, with timings:
//! `cargo run --release -p triseme-lle --example thin_probe -- POINTS.npy [count]`.
use std::time::Instant;

use triseme_core::Matrix;

fn read_npy_f64(path: &str) -> Matrix {
    let bytes = std::fs::read(path).expect("read");
    let hlen = u16::from_le_bytes([bytes[8], bytes[9]]) as usize;
    let header = std::str::from_utf8(&bytes[10..10 + hlen]).expect("header");
    assert!(header.contains("'<f8'"), "float64 only: {header}");
    let shape = &header[header.find("'shape': (").expect("shape") + 10..];
    let dims: Vec<usize> =
        shape[..shape.find(')').expect("shape")].split(',').filter_map(|s| s.trim().parse().ok()).collect();
    let data: Vec<f64> =
        bytes[10 + hlen..].chunks_exact(8).map(|c| f64::from_le_bytes(c.try_into().expect("8"))).collect();
    Matrix::new(dims[0], dims[1], data).expect("matrix")
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let pts = read_npy_f64(&args[1]);
    let count: usize = args.get(2).map_or(40, |s| s.parse().expect("count"));
    let t = Instant::now();
    let th = triseme_lle::default_thresholds(&pts, count).expect("thresholds");
    println!("{} points, thresholds in {:.3}s", pts.rows(), t.elapsed().as_secs_f64());
    if std::env::var_os("PROBE_EACH").is_some() {
        for &k in &th {
            let t = Instant::now();
            let c = triseme_lle::decay_curve(&pts, &[k]).expect("curve");
            println!("k {k:.4} kept {:6} in {:.3}s", c.kept[0], t.elapsed().as_secs_f64());
        }
    }
    let t = Instant::now();
    let thinner = triseme_lle::Thinner::new(&pts, &th).expect("thinner");
    println!("prepared in {:.3}s: {thinner:?}", t.elapsed().as_secs_f64());
    let t = Instant::now();
    let c = thinner.decay_curve();
    let knee = triseme_lle::knee(&c).expect("knee");
    println!("whole curve {:.3}s, knee {:?}\n{:?}", t.elapsed().as_secs_f64(), knee, c.kept);
    let t = Instant::now();
    let thin = thinner.thin(knee.threshold).expect("thin");
    println!("thin at the knee: {} kept in {:.3}s", thin.kept.len(), t.elapsed().as_secs_f64());
}
