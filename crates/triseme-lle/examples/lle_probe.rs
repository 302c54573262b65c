//! Probe: one LLE fit on the star set with timing and diagnostics; `cmp` compares the exact
//! direct solve with the subset route on the same points.
//!
//! `cargo run --release -p triseme-lle --example lle_probe -- N [noise] [auto|direct|subset|cmp|thin] [subset_points]`
use std::time::Instant;
use triseme_core::{Embedded, Embedding};
use triseme_lle::{EigenSolver, LleParams, compare};
use triseme_synthetic::star::{self, StarConfig};

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let n: usize = args.get(1).map_or(17_000, |s| s.parse().expect("N"));
    let noise: f64 = args.get(2).map_or(0.01, |s| s.parse().expect("noise"));
    let mode = args.get(3).map_or("auto", String::as_str);
    let subset_points: usize = args.get(4).map_or(20_000, |s| s.parse().expect("subset points"));
    let mut cfg = StarConfig::new(n, 42);
    cfg.noise = noise;
    let pts = star::points(&cfg).expect("config");
    let run = |solver| {
        let t = Instant::now();
        let lle = LleParams { solver, subset_points, ..LleParams::default() }.validate().expect("params");
        let fit = lle.fit(&pts).unwrap_or_else(|e| panic!("N={n}: {e}"));
        println!("n={n} {solver:?} total {:.3}s report {:?}", t.elapsed().as_secs_f64(), fit.report());
        fit
    };
    match mode {
        "cmp" => {
            let a = run(EigenSolver::Direct);
            let b = run(EigenSolver::Subset);
            let c = compare::principal_cosines(a.coordinates(), b.coordinates()).expect("angles");
            println!("cosines direct vs subset: {c:?}");
        }
        "thin" => {
            let grid = triseme_lle::default_thresholds(&pts, 24).expect("grid");
            let t = Instant::now();
            let curve = triseme_lle::decay_curve(&pts, &grid).expect("curve");
            let tc = t.elapsed().as_secs_f64();
            let knee = triseme_lle::knee(&curve).expect("knee");
            let t = Instant::now();
            let th = triseme_lle::thin(&pts, knee.threshold).expect("thin");
            println!(
                "n={n}: decay curve over 24 thresholds {tc:.2}s, knee {knee:?}, one thinning {:.3}s keeps {}",
                t.elapsed().as_secs_f64(),
                th.kept.len()
            );
        }
        "cmp-thin" => {
            // The subset chosen by distance thinning (threshold bisected to about
            // `subset_points` kept samples) instead of a time stride, against the exact fit.
            let a = run(EigenSolver::Direct);
            let b = run(EigenSolver::Subset);
            let c = compare::principal_cosines(a.coordinates(), b.coordinates()).expect("angles");
            println!("cosines direct vs stride subset: {c:?}");
            let t = Instant::now();
            let (mut lo, mut hi) = (0.0f64, 1.0f64);
            while triseme_lle::thin(&pts, hi).expect("thin").kept.len() > subset_points {
                hi *= 2.0;
            }
            let mut th = triseme_lle::thin(&pts, hi).expect("thin");
            for _ in 0..30 {
                let mid = 0.5 * (lo + hi);
                let t = triseme_lle::thin(&pts, mid).expect("thin");
                if t.kept.len() > subset_points {
                    lo = mid;
                } else {
                    hi = mid;
                    th = t;
                }
                if th.kept.len() * 100 >= subset_points * 99 {
                    break;
                }
            }
            let kept = th.kept_points(&pts);
            let lle =
                LleParams { solver: EigenSolver::Direct, ..LleParams::default() }.validate().expect("params");
            let fit = lle.fit(&kept).expect("thinned fit");
            let placed = fit.place_all(&pts).expect("placement");
            println!(
                "thinned subset: threshold {hi:.5}, {} kept, {:.2}s",
                th.kept.len(),
                t.elapsed().as_secs_f64()
            );
            let c = compare::principal_cosines(a.coordinates(), &placed).expect("angles");
            println!("cosines direct vs thinned subset: {c:?}");
        }
        "direct" => drop(run(EigenSolver::Direct)),
        "subset" => drop(run(EigenSolver::Subset)),
        _ => drop(run(EigenSolver::Auto)),
    }
}
